//! Effective bulk modulus of oil with entrained free air (series compliance; docs/model/fluid.md, "Effective bulk modulus with free air"):
//!   1/beta_e = 1/beta + x_a p_atm / (p_abs (p_abs + p_c))
//! Above p_c the air is isothermal (`x_a p_atm / p_abs` of volume, compliance `x_a p_atm / p_abs^2`:
//! small bubbles exchange heat with the oil within the cycle). Below p_c (near vacuum) the
//! compliance grows only as `1/p_abs`, so `beta_e ~ p_abs`: a chamber pulled toward vacuum
//! stays just above it and refills within milliseconds once oil flows in again, instead of
//! an isothermal cavity growing without bound. A trace of air (`MIN_AIR`, dissolved air that
//! comes out near vacuum) is always present so that even "pure" oil cannot be driven below
//! vacuum. The model's pressure coordinate (ln p_abs) keeps p_abs > 0.

use super::{Oil, P_ATM};
use crate::real::Real;

/// Absolute pressure below which the free air stops expanding isothermally (Pa).
pub const P_CAVITY: f64 = 1e4;
/// Air fraction always present (dissolved air released near vacuum).
pub const MIN_AIR: f64 = 1e-5;

/// Effective bulk modulus (Pa) at gauge pressure `p` (> -p_atm).
#[inline]
pub fn effective_bulk_modulus<T: Real>(p: T, oil: &Oil) -> T {
    let p_abs = p + P_ATM;
    p_abs / log_capacity(p_abs, oil)
}

/// `p_abs / beta_e = p_abs / beta + x_a p_atm / (p_abs + p_c)`: finite and positive at every
/// p_abs >= 0 (the volume a chamber needs per unit of `ln p_abs`, per unit volume).
#[inline]
fn log_capacity<T: Real>(p_abs: T, oil: &Oil) -> T {
    let air = oil.air_fraction.max(MIN_AIR) * P_ATM;
    (p_abs + P_CAVITY).recip() * air + p_abs * (1.0 / oil.bulk_modulus)
}

/// Rate of `ln p_abs` of a chamber of volume `vol` with net inflow `net` (inflows minus the
/// rate of volume change): `net / (vol p_abs / beta_e)`. It never divides by the pressure, so it
/// stays finite when a chamber is pulled to vacuum; there a very negative `ln p_abs` records the
/// cavity's volume until inflow has refilled it.
#[inline]
pub fn log_pressure_rate<T: Real>(p: T, net: T, vol: T, oil: &Oil) -> T {
    // the capacity over the common denominator (p_abs + p_c): one division instead of two
    let p_abs = p + P_ATM;
    let q = p_abs + P_CAVITY;
    let air = oil.air_fraction.max(MIN_AIR) * P_ATM;
    net * q / (vol * (q * p_abs * (1.0 / oil.bulk_modulus) + air))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn oil(xa: f64) -> Oil {
        Oil { density: 850.0, viscosity: 0.0389, bulk_modulus: 700e6, air_fraction: xa, discharge_coefficient: 0.6, critical_reynolds: 12.0, min_transition_pressure: 1e4 }
    }

    #[test]
    fn no_air_gives_the_oil_modulus_above_vacuum() {
        // only the trace of dissolved air remains: 1e-5 101325 / (3.1e6 3.11e6) vs 1/700e6 -> 7e-5
        let b = effective_bulk_modulus(3e6_f64, &oil(0.0));
        assert!((b / 700e6 - 1.0).abs() < 1e-4);
    }

    #[test]
    fn air_softens_at_low_pressure_only() {
        let o = oil(0.001);
        // hand value at 1.5 MPa gauge: p_abs = 1.601325e6, air term 1e-3 101325 / (p_abs (p_abs + 1e4))
        // = 3.927e-11, 1/beta_e = 1.42857e-9 + 3.927e-11 -> 681.3 MPa
        let b = effective_bulk_modulus(1.5e6_f64, &o);
        assert!((b / 681.3e6 - 1.0).abs() < 1e-3, "{b}");
        assert!(effective_bulk_modulus(20e6_f64, &o) > 0.995 * 700e6);
        assert!(effective_bulk_modulus(-0.1e6_f64, &o) < 1e6);
    }

    #[test]
    fn near_vacuum_the_modulus_vanishes_linearly() {
        // beta_e / p_abs stays bounded: p_c / (x_a p_atm)
        let o = oil(0.001);
        for p_abs in [1e-3, 1.0, 100.0] {
            let b = effective_bulk_modulus(p_abs - P_ATM, &o);
            let ratio = b / p_abs;
            assert!(ratio > 0.0 && ratio < 1.01 * P_CAVITY / (1e-3 * P_ATM), "{p_abs}: {ratio}");
        }
        assert!(effective_bulk_modulus(1.0 - P_ATM, &oil(0.0)) / 1.0 < 1.01 * P_CAVITY / (MIN_AIR * P_ATM));
    }
}
