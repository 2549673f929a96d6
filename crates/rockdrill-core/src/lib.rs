//! rockdrill-core: the impact mechanism of a hydraulic rock drill with alternating front and
//! rear return chambers — parameters, component laws, the assembled model, the solver wrapper
//! and the blow metrics. Pure Rust, SI units throughout.

// Units are part of names (impact_energy_J, pressure_Pa): keep their SI spelling.
#![allow(non_snake_case)]

mod clock;
pub mod error;
pub mod fluid;
pub mod metrics;
pub mod model;
pub mod outputs;
pub mod params;
pub mod parts;
pub mod real;
pub mod simulate;
pub mod solve;
pub mod sparsity;
pub mod stepper;
pub mod wave;

pub use error::{Error, ParamError, SimulationError};
pub use model::{Mode, Model, PistonMode, ValveMode};
pub use params::{Params, ParamSpec, SPECS};
pub use simulate::{simulate, simulate_with_progress, Options, Outcome};
