//! Effective bulk modulus of oil with entrained free air (series compliance):
//!   1/beta_e = 1/beta + x_a / (kappa_a p_abs),   x_a = x_a0 (p_atm / p_abs)^(1/kappa_a)
//! (physics-notes §3.3). The air term collapses beta_e as the absolute pressure falls, which
//! bounds cavitation without a switch: a chamber cannot be driven far below vacuum.

use super::{Oil, P_ATM};
use crate::real::{smax0, Real};

/// Adiabatic exponent of the entrained air (fast cycles).
const AIR_KAPPA: f64 = 1.4;
/// Absolute pressure below which the air law is not followed further (keeps beta_e > 0).
const P_ABS_FLOOR: f64 = 1e3;

/// Effective bulk modulus (Pa) at gauge pressure `p`.
#[inline]
pub fn effective_bulk_modulus<T: Real>(p: T, oil: &Oil) -> T {
    if oil.air_fraction == 0.0 {
        return T::from(oil.bulk_modulus);
    }
    let p_abs = smax0(p + (P_ATM - P_ABS_FLOOR), 1e3) + P_ABS_FLOOR;
    let x_a = (p_abs * (1.0 / P_ATM)).powf(-1.0 / AIR_KAPPA) * oil.air_fraction;
    let compliance = x_a / (p_abs * AIR_KAPPA) + 1.0 / oil.bulk_modulus;
    compliance.recip()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oil(xa: f64) -> Oil {
        Oil { density: 850.0, viscosity: 0.0389, bulk_modulus: 700e6, air_fraction: xa, discharge_coefficient: 0.6, critical_reynolds: 12.0, min_transition_pressure: 1e4 }
    }

    #[test]
    fn no_air_gives_the_oil_modulus() {
        assert_eq!(effective_bulk_modulus(3e6_f64, &oil(0.0)), 700e6);
    }

    #[test]
    fn air_softens_at_low_pressure_only() {
        let o = oil(0.001);
        // hand value at 1.5 MPa gauge: p_abs = 1.601325e6, x_a = 1e-3 (0.0633)^(1/1.4) = 1.394e-4,
        // 1/beta_e = 1/700e6 + 1.394e-4/(1.4*1.601e6) = 1.4286e-9 + 6.22e-11 -> 670.8 MPa
        let b = effective_bulk_modulus(1.5e6_f64, &o);
        assert!((b / 670.8e6 - 1.0).abs() < 2e-3, "{b}");
        assert!(effective_bulk_modulus(20e6_f64, &o) > 0.995 * 700e6);
        assert!(effective_bulk_modulus(-0.1e6_f64, &o) < 1e6);
        assert!(effective_bulk_modulus(-1e6_f64, &o) > 0.0);
    }
}
