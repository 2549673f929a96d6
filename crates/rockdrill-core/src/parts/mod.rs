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
