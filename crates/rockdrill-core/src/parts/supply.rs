//! Pump (ideal constant-flow source), relief valve and return line.
//!
//! Relief: a linear pressure-flow characteristic from the cracking pressure, passing the whole
//! pump flow at `cracking + override` (physics-notes §3.12), with a smooth corner. Return line:
//! a turbulent resistance sized by its drop at the pump flow, ending at a back pressure.

use crate::fluid::orifice::orifice_flow;
use crate::fluid::Oil;
use crate::real::{smax0, Real};

#[derive(Debug, Clone, Copy)]
pub struct Supply {
    pub pump_flow: f64,
    pub relief_pressure: f64,
    pub relief_gain: f64,
    /// Equivalent orifice area of the return line (turbulent law).
    pub return_area: f64,
    /// Conductance of the return line (m^3/s/Pa, laminar law); None: the turbulent law.
    pub return_conductance: Option<f64>,
    pub back_pressure: f64,
}

/// Width of the relief valve's smoothed corner (Pa).
pub const RELIEF_CORNER: f64 = 2e4;

impl Supply {
    pub fn new(pump_flow: f64, relief_pressure: f64, relief_override: f64, return_drop: f64, laminar_return: bool, back_pressure: f64, oil: &Oil) -> Self {
        Supply {
            pump_flow,
            relief_pressure,
            relief_gain: pump_flow / relief_override,
            return_area: pump_flow / (oil.discharge_coefficient * (2.0 * return_drop / oil.density).sqrt()),
            return_conductance: laminar_return.then_some(pump_flow / return_drop),
            back_pressure,
        }
    }

    /// Flow through the relief valve to tank (m^3/s).
    #[inline]
    pub fn relief_flow<T: Real>(&self, p_supply: T) -> T {
        smax0(p_supply - self.relief_pressure, RELIEF_CORNER) * self.relief_gain
    }

    /// Flow from the return node to tank (m^3/s).
    #[inline]
    pub fn return_flow<T: Real>(&self, p_return: T, oil: &Oil) -> T {
        let dp = p_return - self.back_pressure;
        match self.return_conductance {
            Some(g) => dp * g,
            None => orifice_flow(T::from(self.return_area), dp, oil),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oil() -> Oil {
        Oil { density: 850.0, viscosity: 0.0389, bulk_modulus: 700e6, air_fraction: 0.0, discharge_coefficient: 0.6, critical_reynolds: 12.0, min_transition_pressure: 1e4 }
    }

    #[test]
    fn relief_characteristic() {
        let q = 140.0 / 60_000.0;
        let s = Supply::new(q, 20e6, 1.5e6, 2e6, false, 0.0, &oil());
        // closed: only the smoothed corner's leak, far below the pump flow
        assert!(s.relief_flow(15e6_f64) < 1e-4 * q);
        assert!((s.relief_flow(21.5e6) / q - 1.0).abs() < 1e-3);
        assert!((s.relief_flow(20.75e6) / (0.5 * q) - 1.0).abs() < 1e-3);
    }

    #[test]
    fn return_line_passes_pump_flow_at_its_rated_drop() {
        let q = 140.0 / 60_000.0;
        for laminar in [false, true] {
            let s = Supply::new(q, 20e6, 1.5e6, 2e6, laminar, 0.3e6, &oil());
            assert!((s.return_flow(2.3e6, &oil()) / q - 1.0).abs() < 1e-3);
            // at half the drop: 1/sqrt(2) of the flow if turbulent, half if laminar
            let half = s.return_flow(1.3e6, &oil()) / q;
            let expected = if laminar { 0.5 } else { 0.5_f64.sqrt() };
            assert!((half - expected).abs() < 2e-3, "{laminar}: {half}");
        }
    }
}
