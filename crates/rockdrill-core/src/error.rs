//! Errors the core reports: an invalid parameter (name, value, rule) or a failed simulation
//! (time, state, reason). Nothing in the core panics on user input.

use std::fmt;

#[derive(Debug, Clone, PartialEq)]
pub struct ParamError {
    pub name: String,
    pub value: f64,
    pub rule: String,
}

impl ParamError {
    pub fn new(name: &str, value: f64, rule: String) -> Self {
        Self { name: name.to_string(), value, rule }
    }
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter '{}' = {}: {}", self.name, self.value, self.rule)
    }
}

impl std::error::Error for ParamError {}

/// A simulation that could not finish: where it stopped, in what state, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationError {
    pub time_s: f64,
    /// State in SI units, named as in [`crate::model::STATE_NAMES`].
    pub state: Vec<f64>,
    pub reason: String,
}

impl fmt::Display for SimulationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "simulation stopped at t = {:.6} s: {}", self.time_s, self.reason)
    }
}

impl std::error::Error for SimulationError {}

#[derive(Debug, Clone, PartialEq)]
pub enum Error {
    Param(ParamError),
    Simulation(SimulationError),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Param(e) => e.fmt(f),
            Error::Simulation(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for Error {}

impl From<ParamError> for Error {
    fn from(e: ParamError) -> Self {
        Error::Param(e)
    }
}

impl From<SimulationError> for Error {
    fn from(e: SimulationError) -> Self {
        Error::Simulation(e)
    }
}
