//! The integrator as the driver sees it: one small trait, so the solver crate stays behind a
//! single file (`diffsol_backend.rs`) and can be swapped or upgraded there alone.

mod dense_lu;
mod diffsol_backend;
pub mod newton_lu;

pub use diffsol_backend::{with_integrator, with_integrator_from, History};

use crate::model::Event;

/// Implicit methods on offer (both from diffsol).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Variable-order BDF (orders 1-5), the default.
    Bdf,
    /// Third-order ESDIRK (Jørgensen et al. 2018), the cross-check.
    Esdirk34,
}

impl Method {
    pub fn parse(name: &str) -> Option<Method> {
        match name {
            "bdf" => Some(Method::Bdf),
            "esdirk34" => Some(Method::Esdirk34),
            _ => None,
        }
    }
}

/// What one call to [`Integrator::step`] ended with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// An accepted internal step to [`Integrator::t`].
    Step,
    /// The event's function crossed zero at this time (inside the last step).
    Event(f64, Event),
    /// The stop time was reached.
    Done,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Stats {
    pub steps: usize,
    pub error_test_failures: usize,
    pub newton_iterations: usize,
    pub newton_failures: usize,
    pub jacobian_setups: usize,
    /// Jacobians computed (the model's dual pass; a setup may reuse the last one).
    pub jacobian_evaluations: usize,
}

/// Solver settings (tolerances act on the scaled states).
#[derive(Debug, Clone)]
pub struct SolverSettings {
    pub method: Method,
    pub rtol: f64,
    pub atol: Vec<f64>,
    pub max_steps: usize,
    pub first_step: f64,
}

/// A running integration of the model (scaled states).
pub trait Integrator {
    fn t(&self) -> f64;
    /// Current scaled state.
    fn state(&self, y: &mut [f64]);
    fn step(&mut self) -> Result<StepOutcome, String>;
    /// Scaled state at `t` inside the last step.
    fn interpolate(&self, t: f64, y: &mut [f64]) -> Result<(), String>;
    /// Move the solver back to `t` inside the last step (to an event).
    fn move_back_to(&mut self, t: f64) -> Result<(), String>;
    /// Replace the state at the current time (after an event) and restart the method there.
    fn restart_with(&mut self, y: &[f64], dydt: &[f64]);
    fn stats(&self) -> Stats;
}
