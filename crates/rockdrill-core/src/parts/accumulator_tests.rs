use super::*;
use crate::real::Dual64;

fn oil() -> Oil {
    Oil { density: 850.0, viscosity: 0.0389, bulk_modulus: 700e6, air_fraction: 1e-3, discharge_coefficient: 0.6, critical_reynolds: 12.0,
          min_transition_pressure: 1e4 }
}

/// The reference drill's HP unit: 6 MPa in 208 mL, 10 % smallest gas volume, a 1 mL pocket, a
/// line of inertance 1e7 kg/m^4.
fn hp() -> Accumulator {
    Accumulator::new(6e6, 208e-6, 1.4, 0.1, 1e-6, &oil(), 1e7)
}

fn slope(a: &Accumulator, v: f64) -> f64 {
    a.pressure(Dual64::new(v, 1.0)).eps
}

/// The whole travel: from a pocket drawn far into its cavity (a whole gas volume out of a 1 mL
/// pocket), across the screen contact, the free gas and the full-stretch stop, to 0.5 mL beyond.
fn travel(a: &Accumulator, n: usize) -> Vec<f64> {
    let mut v: Vec<f64> = (0..n).map(|i| -a.volume * (-(i as f64) / n as f64 * 30.0).exp()).collect(); // log-spaced below 0
    v.extend((0..=n).map(|i| a.max_oil * i as f64 / n as f64));
    v.extend((1..=n).map(|i| a.max_oil + 0.5e-6 * (i as f64 / n as f64).powi(3)));
    v.extend([-1e-12, -1e-10, -3e-10, -1e-9, a.max_oil + 1e-12, a.max_oil + 1e-9]);
    v.sort_by(f64::total_cmp);
    v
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
        let k = slope(&a, oil) * 1e-6 * 1e-6;
        assert!((k / k_mpa_ml - 1.0).abs() < 0.01, "{p}: stiffness {k}");
    }
}

#[test]
fn on_the_screen_the_pocket_is_as_stiff_as_oil_and_never_reaches_vacuum() {
    let a = hp();
    let ramp = a.seated.ramp;
    // the ramp ends 0.1 MPa below the pre-charge, where the pocket's stiffness is beta_e / V_s:
    // 1 / beta_e = 1 / 700 MPa + 1e-3 p_atm / (q (q + p_c)) at q = 6.001325 MPa abs -> 698.63 MPa
    assert!((a.pressure(-ramp) - 5.9e6).abs() < 1e-6);
    assert!((a.screen_stiffness / 698.6265e12 - 1.0).abs() < 1e-6, "{}", a.screen_stiffness);
    // hand value: from there, 9.3654e-9 m^3 more bring the pocket to 1 atm absolute (0 gauge),
    // V_s (F(q_ref) - F(p_atm)), F(q) = q / beta + (a / p_c) ln(q / (q + p_c)); 3.2852e-8 to 1 kPa
    assert!(a.pressure(-ramp - 9.36538e-9).abs() < 30.0, "{}", a.pressure(-ramp - 9.36538e-9));
    assert!((a.pressure(-ramp - 3.28517e-8) + P_ATM - 1e3).abs() < 0.1);
    // the linear law of pure oil would be at -P_ATM after 8.5e-9: the pocket is still above vacuum
    // at every depth, its stiffness the chambers' beta_e(p) / V_s
    for v in travel(&a, 400).into_iter().filter(|&v| v < -ramp) {
        let p = a.pressure(v);
        assert!(p + P_ATM >= 0.0 && p < 5.9e6, "{v}: {p}");
        if p + P_ATM > 10.0 {
            // (closer to vacuum, p + P_ATM loses the absolute pressure's digits)
            let k = effective_bulk_modulus(p, &oil()) / 1e-6;
            assert!((slope(&a, v) / k - 1.0).abs() < 1e-8, "{v}: {} vs {k}", slope(&a, v));
        }
    }
    assert!(a.pressure(-a.volume) + P_ATM < 1e-100);
    // the gas keeps its pre-charge on the screen
    assert!((a.gas_pressure_abs(-1e-6) / (6e6 + P_ATM) - 1.0).abs() < 1e-14);
}

#[test]
fn at_full_stretch_the_gas_holds_and_the_oil_in_the_accumulator_is_compressed() {
    let a = hp();
    let full = 6e6 * 10f64.powf(1.4); // the gas at 10 % of its volume: 150.7 MPa
    assert!((a.pressure(a.max_oil) / full - 1.0).abs() < 1e-12);
    assert!((a.gas_pressure_abs(a.max_oil + 1e-7) / a.gas_pressure_abs(a.max_oil) - 1.0).abs() < 1e-14);
    // past the ramp, 188.2 mL of oil at beta_e: 1 uL more raises it by 1e-9 700e6 / 188.2e-6 Pa
    let past = a.max_oil + a.stretched.ramp;
    let k = effective_bulk_modulus(a.pressure(past), &oil()) / (a.max_oil + 1e-6);
    assert!((slope(&a, past) / k - 1.0).abs() < 1e-9);
    assert!((k / (700e6 / 188.2e-6) - 1.0).abs() < 1e-3, "{k}");
}

#[test]
fn the_law_is_c1_and_monotonic_over_the_whole_travel() {
    let a = hp();
    // the slope on both sides of each edge, a billionth of its ramp away, and the pressure
    for (edge, ramp) in [(0.0, a.seated.ramp), (-a.seated.ramp, a.seated.ramp), (a.max_oil, a.stretched.ramp),
                         (a.max_oil + a.stretched.ramp, a.stretched.ramp)] {
        let h = 1e-9 * ramp;
        let (left, right) = (slope(&a, edge - h), slope(&a, edge + h));
        assert!((left / right - 1.0).abs() < 1e-4, "kink at {edge}: {left} vs {right}");
        let jump = (a.pressure(edge + h) - a.pressure(edge - h)).abs();
        assert!(jump <= 4.0 * h * left.max(right) + 1e-14 * a.pressure(edge).abs(), "step at {edge}: {jump}");
    }
    let v = travel(&a, 300);
    for w in v.windows(2) {
        assert!(a.pressure(w[1]) >= a.pressure(w[0]), "{} -> {}", w[0], w[1]);
        assert!(slope(&a, w[0]) >= 0.0 && slope(&a, w[0]).is_finite());
    }
}

#[test]
fn no_oil_volume_gives_a_negative_absolute_pressure_for_any_design() {
    // pre-charges, volumes and pockets over their parameter ranges, down to a whole volume out
    for &(p0, v0, f, vs) in &[(1.1e4, 1e-7, 0.9, 1e-9), (1e8, 1.0, 0.01, 1e-3), (6e6, 208e-6, 0.1, 1e-6), (1.5e6, 208e-6, 0.5, 1e-8)] {
        let a = Accumulator::new(p0, v0, 1.4, f, vs, &oil(), 1e7);
        for v in travel(&a, 200) {
            let p = a.pressure(v);
            assert!(p.is_finite() && p + P_ATM >= 0.0, "{p0} {v0}: {v} -> {p}");
            assert!(a.gas_pressure_abs(v) >= p0 + P_ATM);
        }
    }
}

#[test]
fn the_pocket_inverts_its_volume_law_to_round_off() {
    let pocket = OilPocket::new(1e-6, &oil(), 6e6);
    for inflow in [-1e-3, -1e-6, -3e-8, -1e-8, -1e-12, 0.0, 1e-12, 1e-9, 1e-7] {
        let u = pocket.log_pressure(inflow);
        let back = pocket.volume * (pocket.f(u) - pocket.f_ref);
        assert!((back - inflow).abs() <= 1e-12 * inflow.abs().max(1e-9), "{inflow}: {back}");
    }
}

#[test]
fn potential_is_the_integral_of_pressure_over_the_whole_travel() {
    let a = hp();
    let v = travel(&a, 400);
    for w in v.windows(2) {
        // Simpson's rule on each short interval (the pressure is smooth within one)
        let (v0, v1) = (w[0], w[1]);
        let n = 64;
        let h = (v1 - v0) / n as f64;
        let integral: f64 = (0..=n).map(|i| {
            let weight = if i == 0 || i == n { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
            weight * a.pressure(v0 + i as f64 * h)
        }).sum::<f64>() * h / 3.0;
        let du = a.potential(v1) - a.potential(v0);
        assert!((integral - du).abs() < 1e-7 * du.abs() + 1e-12, "{v0}..{v1}: {integral} vs {du}");
    }
    assert!(a.potential(0.0).abs() < 1e-9);
}
