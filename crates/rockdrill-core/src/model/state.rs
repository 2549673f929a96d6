//! The state vector: indices, names, SI units, and the solver's coordinates (states scaled to
//! O(1), pressures as `ln(p_abs / 1 MPa)`) with the maps between the two.

use crate::fluid::P_ATM;
use crate::real::{c, Dual64, Real};

pub const N_STATES: usize = 18;
pub const X: usize = 0;
pub const V: usize = 1;
pub const Y: usize = 2;
pub const W: usize = 3;
pub const PS: usize = 4;
pub const PF: usize = 5;
pub const PR: usize = 6;
/// The control chamber (differential topology) or pilot 1 (double pilot).
pub const PC1: usize = 7;
/// Pilot 2 (double pilot only; constant otherwise).
pub const PC2: usize = 8;
pub const PT: usize = 9;
/// Valve chamber P2, feeding the front chamber.
pub const PA: usize = 10;
/// Valve chamber P4, feeding the rear chamber.
pub const PB: usize = 11;
pub const VH: usize = 12;
pub const QH: usize = 13;
pub const VL: usize = 14;
pub const QL: usize = 15;
/// Passage flow from P2 to the front chamber.
pub const QA: usize = 16;
/// Passage flow from P4 to the rear chamber.
pub const QB: usize = 17;
/// The pressure nodes, contiguous from PS.
pub const N_PRESSURES: usize = 8;

pub const STATE_NAMES: [&str; N_STATES] = [
    "piston_position", "piston_velocity", "spool_position", "spool_velocity",
    "supply_pressure", "front_pressure", "rear_pressure", "control_pressure",
    "pilot2_pressure", "return_pressure", "front_valve_chamber_pressure", "rear_valve_chamber_pressure",
    "hp_oil_volume", "hp_line_flow", "lp_oil_volume", "lp_line_flow", "front_passage_flow", "rear_passage_flow",
];
pub const STATE_UNITS: [&str; N_STATES] = [
    "m", "m/s", "m", "m/s", "Pa", "Pa", "Pa", "Pa", "Pa", "Pa", "Pa", "Pa", "m^3", "m^3/s", "m^3", "m^3/s", "m^3/s", "m^3/s",
];
/// How the solver sees a state: scaled to O(1) (`state / scale`: mm, m/s, mL, L/s), or, for the
/// pressures, as `ln(p_abs / 1 MPa)`: every solver value is then a physical (positive absolute)
/// pressure, so no overshoot can leave a chamber below vacuum, and the tolerance on a pressure
/// is relative to its absolute value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Coordinate {
    Scaled(f64),
    LogPressure,
}

pub const COORDINATES: [Coordinate; N_STATES] = {
    use Coordinate::{LogPressure as P, Scaled as S};
    [S(1e-3), S(1.0), S(1e-3), S(1.0), P, P, P, P, P, P, P, P, S(1e-6), S(1e-3), S(1e-6), S(1e-3), S(1e-3), S(1e-3)]
};

/// Reference pressure of the log-pressure coordinate (Pa, absolute).
pub const P_REF: f64 = 1e6;

pub(super) fn dual_direction(ys: &[f64], dir: &[f64]) -> [Dual64; N_STATES] {
    let mut y = [Dual64::from(0.0); N_STATES];
    for i in 0..N_STATES {
        y[i] = Dual64::new(ys[i], dir[i]);
    }
    y
}

/// Solver coordinates to SI (gauge pressures).
#[inline]
pub fn unscale<T: Real>(ys: &[T]) -> [T; N_STATES] {
    let mut y = [c(0.0); N_STATES];
    for i in 0..N_STATES {
        y[i] = unscale_one(ys[i], i);
    }
    y
}

/// Solver coordinate `i` (value `v`) to SI.
#[inline]
pub fn unscale_one<T: Real>(v: T, i: usize) -> T {
    match COORDINATES[i] {
        Coordinate::Scaled(s) => v * s,
        Coordinate::LogPressure => v.exp() * P_REF - P_ATM,
    }
}

/// SI state to solver coordinates. A pressure must be above vacuum.
pub fn scale(y: &[f64; N_STATES]) -> [f64; N_STATES] {
    let mut ys = [0.0; N_STATES];
    for i in 0..N_STATES {
        ys[i] = match COORDINATES[i] {
            Coordinate::Scaled(s) => y[i] / s,
            Coordinate::LogPressure => ((y[i] + P_ATM).max(1e-3) / P_REF).ln(),
        };
    }
    ys
}

/// Time derivatives in solver coordinates.
#[inline]
pub(super) fn rate_to_solver<T: Real>(e: &super::Eval<T>, out: &mut [T]) {
    for i in 0..N_STATES {
        out[i] = match COORDINATES[i] {
            Coordinate::Scaled(s) => e.dydt[i] * (1.0 / s),
            Coordinate::LogPressure => e.dlnp[i - PS],
        };
    }
}
