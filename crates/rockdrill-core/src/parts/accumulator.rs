//! Diaphragm gas accumulator on a short line.
//!
//! Gas side polytropic, `p_g = p0 (V0 / (V0 - V_oil))^kappa` (physics-notes §3.11). Below the
//! pre-charge the diaphragm rests on its screen and the oil behind it is stiff (`beta /
//! V_screen`); beyond the smallest gas volume the diaphragm is fully stretched and equally
//! stiff. Both contacts engage with a stiffness that ramps up over a small volume (C1, so the
//! Newton iterations see no kink) and are critically damped against the line's inertance (the
//! diaphragm closing the port), so the oil column does not ring on the screen. The oil-side
//! pressure has the exact potential `U(V) = integral of p dV` (gas energy
//! `(p_g V_g - p0 V0)/(kappa - 1)` plus the contact energies) for the energy audit. The line to the accumulator is a
//! [`super::line::Line`].

use crate::real::{c, step01, Real};

/// Pressure over which a contact's stiffness ramps to its full value (Pa).
pub const CONTACT_RAMP_PRESSURE: f64 = 1e5;

#[derive(Debug, Clone, Copy)]
pub struct Accumulator {
    pub precharge: f64,
    pub volume: f64,
    pub kappa: f64,
    /// Oil volume at which the gas reaches its smallest volume.
    pub max_oil: f64,
    pub screen_stiffness: f64,
    /// Volume over which a contact's stiffness ramps up.
    pub ramp_volume: f64,
}

impl Accumulator {
    pub fn new(precharge: f64, volume: f64, kappa: f64, min_gas_fraction: f64, screen_stiffness: f64) -> Self {
        Accumulator {
            precharge, volume, kappa, max_oil: volume * (1.0 - min_gas_fraction), screen_stiffness,
            ramp_volume: 2.0 * CONTACT_RAMP_PRESSURE / screen_stiffness,
        }
    }

    /// Contact pressure for penetration `d` (m^3) into the screen or the full-stretch limit:
    /// stiffness rising linearly over `ramp_volume`, then constant.
    #[inline]
    fn contact<T: Real>(&self, d: T) -> T {
        let (k, dc) = (self.screen_stiffness, self.ramp_volume);
        if d <= 0.0 {
            c(0.0)
        } else if d < dc {
            d * d * (k / (2.0 * dc))
        } else {
            (d - 0.5 * dc) * k
        }
    }

    fn contact_energy(&self, d: f64) -> f64 {
        let (k, dc) = (self.screen_stiffness, self.ramp_volume);
        if d <= 0.0 {
            0.0
        } else if d < dc {
            k * d * d * d / (6.0 * dc)
        } else {
            k * dc * dc / 6.0 + 0.5 * k * (d * d - dc * d)
        }
    }

    /// How far a contact is engaged, 0..1 (scales the contact's damping).
    #[inline]
    pub fn contact_engagement<T: Real>(&self, oil: T) -> T {
        step01(-oil, self.ramp_volume) + step01(oil - self.max_oil, self.ramp_volume)
    }

    /// Gas pressure at oil volume `oil` (the gas law, extended below empty as expansion).
    #[inline]
    fn gas_pressure<T: Real>(&self, oil: T) -> T {
        ((-oil + self.volume) * (1.0 / self.volume)).powf(-self.kappa) * self.precharge
    }

    /// Oil-side pressure (Pa) at stored oil volume `oil` (m^3).
    #[inline]
    pub fn pressure<T: Real>(&self, oil: T) -> T {
        self.gas_pressure(oil) - self.contact(-oil) + self.contact(oil - self.max_oil)
    }

    /// Stored energy (J) relative to the pre-charged, empty accumulator.
    pub fn potential(&self, oil: f64) -> f64 {
        let vg = self.volume - oil;
        let gas = (self.gas_pressure(oil) * vg - self.precharge * self.volume) / (self.kappa - 1.0);
        gas + self.contact_energy(-oil) + self.contact_energy(oil - self.max_oil)
    }

    /// Oil volume at which the oil-side pressure equals `p` (the initial condition).
    pub fn oil_at_pressure(&self, p: f64) -> f64 {
        // the pressure is monotonic in the oil volume: bisect
        let (mut lo, mut hi) = (-self.volume, self.max_oil + 0.05 * (self.volume - self.max_oil));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.pressure(mid) < p { lo = mid } else { hi = mid }
        }
        0.5 * (lo + hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hp() -> Accumulator {
        Accumulator::new(6e6, 208e-6, 1.4, 0.1, 700e6 / 1e-6)
    }

    #[test]
    fn contacts_are_stiff_and_c1() {
        let a = hp();
        // on the screen: the oil-side pressure falls at the screen stiffness
        let v = -2.0 * a.ramp_volume;
        let k = (a.pressure(v + 1e-12) - a.pressure(v - 1e-12)) / 2e-12;
        assert!((k / a.screen_stiffness - 1.0).abs() < 0.01);
        // no kink at the start of contact
        let h = 1e-7 * a.ramp_volume;
        let left = (a.pressure(0.0) - a.pressure(-h)) / h;
        let right = (a.pressure(h) - a.pressure(0.0)) / h;
        assert!((left / right - 1.0_f64).abs() < 0.01);
        assert!(a.pressure(-1e-6) < 0.0);
    }

    #[test]
    fn reference_section_h_table() {
        // line pressure -> gas volume, oil stored, local stiffness kappa p / V_g
        let a = hp();
        for (p, vg_ml, oil_ml, k_mpa_ml) in [(8e6, 169.0, 39.0, 0.066), (10e6, 144.0, 64.0, 0.097), (14e6, 114.0, 94.0, 0.173), (18e6, 95.0, 113.0, 0.266)] {
            let oil = a.oil_at_pressure(p);
            assert!((oil * 1e6 - oil_ml).abs() < 0.6, "{p}: oil {}", oil * 1e6);
            assert!(((a.volume - oil) * 1e6 - vg_ml).abs() < 0.6);
            assert!((a.pressure(oil) / p - 1.0).abs() < 1e-12);
            let h = 1e-9;
            let k = (a.pressure(oil + h) - a.pressure(oil - h)) / (2.0 * h) * 1e-6 * 1e-6;
            assert!((k / k_mpa_ml - 1.0).abs() < 0.01, "{p}: stiffness {k}");
        }
    }

    #[test]
    fn potential_is_the_integral_of_pressure() {
        let a = hp();
        for &(v0, v1) in &[(-1e-9, 0.0), (0.0, 90e-6), (50e-6, 187.5e-6), (-1e-9, 187.0e-6)] {
            let n = 20000;
            let h = (v1 - v0) / n as f64;
            let integral: f64 = (0..n).map(|i| a.pressure(v0 + (i as f64 + 0.5) * h) * h).sum();
            let du = a.potential(v1) - a.potential(v0);
            assert!((integral - du).abs() < 1e-6 * du.abs().max(1e-3), "{v0}..{v1}: {integral} vs {du}");
        }
    }
}
