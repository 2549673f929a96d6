//! Sharp-edged orifice: `Q = C_d A sqrt(2/rho) dp / (dp^2 + p_tr^2)^(1/4)`.
//!
//! Turbulent (square-root) law for |dp| >> p_tr, linear (laminar-like) below, smooth throughout
//! (Modelica `regRoot` family). The transition pressure follows the critical Reynolds number at
//! the opening's hydraulic diameter, `p_cr = (rho/2) (Re_cr nu / (C_d D_h))^2`, plus a numerical
//! floor; since `p_cr` grows as the area closes, the flow vanishes smoothly as `A^1.5`.
//! `D_h = sqrt(4A/pi)` for a round opening; for an annular slot of opening `s` round a spool of
//! diameter `D` (width `pi D`), `D_h = 2 s = 2 A / (pi D)` (docs/model/fluid.md, "Sharp-edged orifices"), so a closing
//! spool edge turns laminar far earlier than a round hole of the same area.

use super::Oil;
use crate::real::Real;

/// Transition pressure of an opening of area `area` (m^2), Pa.
#[inline]
pub fn transition_pressure<T: Real>(area: T, oil: &Oil) -> T {
    // D_h^2 = 4A/pi, so p_cr = rho/2 Re^2 nu^2 pi / (4 C_d^2 A).
    let nu = oil.kinematic_viscosity();
    let k = 0.5 * oil.density * (oil.critical_reynolds * nu).powi(2) * std::f64::consts::PI
        / (4.0 * oil.discharge_coefficient.powi(2));
    (area + 1e-18).recip() * k + oil.min_transition_pressure
}

/// Transition pressure of an annular slot of area `area` and width `width` (m), Pa.
#[inline]
pub fn slot_transition_pressure<T: Real>(area: T, width: f64, oil: &Oil) -> T {
    // D_h = 2 A / width, so p_cr = rho/2 (Re nu width / (2 C_d A))^2.
    let k = oil.critical_reynolds * oil.kinematic_viscosity() * width / (2.0 * oil.discharge_coefficient);
    let inv = (area + 1e-18).recip() * k;
    inv * inv * (0.5 * oil.density) + oil.min_transition_pressure
}

/// Volume flow (m^3/s) from the high side to the low side for `dp = p_from - p_to`.
#[inline]
pub fn orifice_flow<T: Real>(area: T, dp: T, oil: &Oil) -> T {
    regularised_flow(area, dp, transition_pressure(area, oil), oil)
}

/// As [`orifice_flow`] for an annular slot of width `width` (a spool's metering edge).
#[inline]
pub fn slot_flow<T: Real>(area: T, width: f64, dp: T, oil: &Oil) -> T {
    regularised_flow(area, dp, slot_transition_pressure(area, width, oil), oil)
}

#[inline]
fn regularised_flow<T: Real>(area: T, dp: T, p_tr: T, oil: &Oil) -> T {
    let root = (dp * dp + p_tr * p_tr).sqrt().sqrt();
    area * (oil.discharge_coefficient * (2.0 / oil.density).sqrt()) * dp / root
}

/// Purely turbulent flow, for hand checks: `C_d A sqrt(2 |dp| / rho) sign(dp)`.
pub fn turbulent_flow(area: f64, dp: f64, oil: &Oil) -> f64 {
    oil.discharge_coefficient * area * (2.0 * dp.abs() / oil.density).sqrt() * dp.signum()
}

/// Area of a circle of diameter `d`.
pub fn circle_area(d: f64) -> f64 {
    std::f64::consts::PI * d * d / 4.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fluid::Oil;

    pub fn paper_oil() -> Oil {
        Oil {
            density: 850.0,
            viscosity: 3.893e-2,
            bulk_modulus: 700e6,
            air_fraction: 0.0,
            discharge_coefficient: 0.6,
            critical_reynolds: 12.0,
            min_transition_pressure: 1e4,
        }
    }

    const LPM: f64 = 1.0 / 60_000.0;

    #[test]
    fn turbulent_numbers_of_reference_section_i() {
        // by hand, C_d A sqrt(2 dp / rho): d = 10 mm, dp = 0.5 / 1 / 2 MPa -> 97.0 / 137.2 / 194.0 L/min;
        // d = 3 mm, dp = 1 / 10 MPa -> 12.34 / 39.03 L/min.
        let oil = paper_oil();
        let cases = [(10e-3, 0.5e6, 97.0), (10e-3, 1e6, 137.2), (10e-3, 2e6, 194.0), (3e-3, 1e6, 12.34), (3e-3, 10e6, 39.03)];
        for (d, dp, expect_lpm) in cases {
            let a = circle_area(d);
            let q = orifice_flow::<f64>(a, dp, &oil) / LPM;
            assert!((q / expect_lpm - 1.0).abs() < 1e-3, "d={d} dp={dp}: {q} L/min vs {expect_lpm}");
            let qt = turbulent_flow(a, dp, &oil) / LPM;
            assert!((qt / expect_lpm - 1.0).abs() < 1e-3);
        }
    }

    #[test]
    fn transition_pressure_of_reference_section_i() {
        // p_cr for D = 10 mm: Re 12 -> 3.6 Pa, Re 100 -> 248 Pa; D = 3 mm: 39.6 Pa, 2.75 kPa.
        let mut oil = paper_oil();
        oil.min_transition_pressure = 1e-30;
        for (d, re, expect) in [(10e-3, 12.0, 3.6), (10e-3, 100.0, 248.0), (3e-3, 12.0, 39.6), (3e-3, 100.0, 2750.0)] {
            oil.critical_reynolds = re;
            let p: f64 = transition_pressure(circle_area(d), &oil);
            assert!((p / expect - 1.0).abs() < 0.01, "D={d} Re={re}: {p} vs {expect}");
        }
    }

    #[test]
    fn a_slot_has_the_hydraulic_diameter_of_twice_its_opening() {
        // 1 mm^2 round a 37 mm spool: s = 8.6 um, D_h = 17.2 um (a round hole: 1.13 mm), so
        // p_cr = 425 (12 4.58e-5 / (0.6 1.72e-5))^2 = 1.21 MPa against 279 Pa
        let mut oil = paper_oil();
        oil.min_transition_pressure = 1e-30;
        let (a, width) = (1e-6, std::f64::consts::PI * 0.037);
        let d_h = 2.0 * a / width;
        let hand = 0.5 * 850.0 * (12.0 * oil.kinematic_viscosity() / (0.6 * d_h)).powi(2);
        let p: f64 = slot_transition_pressure(a, width, &oil);
        assert!((p / hand - 1.0).abs() < 1e-9 && (p / 1.21e6 - 1.0).abs() < 0.01, "{p}");
        assert!(transition_pressure(a, &oil) < 300.0);
        // at working pressure differences both are turbulent: the same flow
        let oil = paper_oil();
        let q_slot: f64 = slot_flow(50e-6, width, 10e6, &oil);
        assert!((q_slot / orifice_flow(50e-6, 10e6, &oil) - 1.0).abs() < 1e-6);
    }

    #[test]
    fn regularised_law_is_odd_linear_near_zero_and_closes_with_area() {
        let oil = paper_oil();
        let a = circle_area(5e-3);
        assert_eq!(orifice_flow(a, -2e5_f64, &oil), -orifice_flow(a, 2e5_f64, &oil));
        let p_tr = transition_pressure(a, &oil);
        let g = orifice_flow(a, 1.0_f64, &oil); // conductance near zero: C_d A sqrt(2/rho)/sqrt(p_tr)
        let expect = 0.6 * a * (2.0f64 / 850.0).sqrt() / p_tr.sqrt();
        assert!((g / expect - 1.0).abs() < 1e-6);
        assert!(orifice_flow(0.0_f64, 1e6, &oil).abs() < 1e-12);
    }
}
