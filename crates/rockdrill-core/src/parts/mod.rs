//! The parts of the machine, each a small unit with the physics of one component.

pub mod accumulator;
pub mod contact;
pub mod control;
pub mod line;
pub mod piston;
pub mod signal;
pub mod stop;
pub mod supply;
pub mod valve;

/// Opening smoothing of a metering edge (m), the valve's and the control ports': the closed-edge
/// leak it implies stands in for the leakage across an overlapped land.
pub const EDGE_SMOOTHING: f64 = 5e-6;
