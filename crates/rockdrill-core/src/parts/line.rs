//! A short hydraulic line (an accumulator's connection, a drilled passage): a column of oil with
//! inertance `rho l / A` (its flow is a state), a turbulent loss `(Lambda l/d + zeta) rho u^2 / 2`
//! and the laminar loss `128 mu l Q / (pi d^4)` (Hagen-Poiseuille), so that
//! `I dQ/dt = p_in - p_out - loss(Q)` (physics-notes §3.7, §3.11; the passages of §1.1a).

use crate::real::Real;
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy)]
pub struct Line {
    pub area: f64,
    pub inertance: f64,
    /// dp = turbulent * Q |Q| + laminar * Q.
    pub turbulent: f64,
    pub laminar: f64,
}

impl Line {
    pub fn new(diameter: f64, length: f64, friction_factor: f64, minor_loss: f64, density: f64, viscosity: f64) -> Self {
        let area = PI / 4.0 * diameter * diameter;
        let k = friction_factor * length / diameter + minor_loss;
        Line {
            area,
            inertance: density * length / area,
            turbulent: k * density / (2.0 * area * area),
            laminar: 128.0 * viscosity * length / (PI * diameter.powi(4)),
        }
    }

    /// Pressure lost (Pa) at flow `q`.
    #[inline]
    pub fn loss<T: Real>(&self, q: T) -> T {
        q * q.abs() * self.turbulent + q * self.laminar
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_passage_numbers() {
        // d = 10 mm, l = 100 mm, Lambda = 0.1, zeta = 1, rho 850, mu 0.03893
        let line = Line::new(0.01, 0.1, 0.1, 1.0, 850.0, 0.03893);
        // inertance rho l / A = 850 0.1 / 7.854e-5 = 1.0823e6 kg/m^4
        assert!((line.inertance / 1.0823e6 - 1.0).abs() < 1e-4, "{}", line.inertance);
        // 340 L/min: u = 72.15 m/s, (0.1 * 10 + 1) 850 u^2 / 2 = 4.425 MPa turbulent, plus
        // 128 mu l Q / (pi d^4) = 128 0.03893 0.1 5.667e-3 / (pi 1e-8) = 0.090 MPa laminar
        let q = 340.0 / 60_000.0;
        let u = q / line.area;
        assert!((u - 72.15).abs() < 0.05, "{u}");
        let expected = 2.0 * 850.0 * u * u / 2.0 + 128.0 * 0.03893 * 0.1 * q / (PI * 1e-8);
        assert!((line.loss(q) / expected - 1.0).abs() < 1e-12);
        assert!((line.loss(q) / 4.515e6 - 1.0).abs() < 0.002, "{}", line.loss(q));
        assert_eq!(line.loss(-q), -line.loss(q));
    }
}
