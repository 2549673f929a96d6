//! The steady stop's test: a run may stop once the estimated remaining drift of the mean of
//! its last blows is below the tolerance. Blows alike to each other are not enough: the drill
//! approaches its limit cycle geometrically, blow by blow, and a slow mode (the supply side
//! settling) still drifts when successive blows agree to 0.2 % (24 such blows were up to 0.31 %
//! from the full window). The test estimates what is left of that drift.
//!
//! Over a window of `2h` blows with means `M1` (older half) and `M2` (newer half), an approach
//! `m_k = L + a rho^k` gives `M2 - M1 = (r - 1) A` with `r = rho^h`, and the window's mean is
//! off its limit `L` by `(M1 - M2) (1 + r) / (2 (1 - r))`. The contraction `rho` is measured
//! from the window (successive differences regressed on the ones before), but never taken
//! below [`CONTRACTION_FLOOR`]: in a nearly settled run the blows' scatter hides the slow
//! mode from that measurement, and the slow mode's measured contraction is 0.8-0.9
//! (`benchmarks/steady.py --contraction`).

use crate::fluid::P_ATM;
use crate::metrics::{detect_steady, Blow, Steady};

/// The smallest blow-to-blow contraction the test assumes.
pub const CONTRACTION_FLOOR: f64 = 0.8;
/// The largest it uses (a contraction of 1 is no approach at all).
const CONTRACTION_CAP: f64 = 0.95;

/// What the test watches in each blow: the impact power (it moves with the square of the
/// impact velocity and the interval), the interval, the stroke and the chamber and supply
/// pressures (absolute, so that a pressure near zero gauge has a scale), which settle last.
fn watched(b: &Blow) -> [f64; 6] {
    [b.impact_power_W, b.interval_s, b.stroke_m, b.peak_front_pressure_Pa + P_ATM, b.peak_rear_pressure_Pa + P_ATM, b.min_supply_pressure_Pa + P_ATM]
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The blow-to-blow contraction of `v`: successive differences regressed on the ones before.
fn contraction(v: &[f64]) -> f64 {
    let d: Vec<f64> = v.windows(2).map(|w| w[1] - w[0]).collect();
    let (num, den) = d.windows(2).fold((0.0, 0.0), |(n, s), w| (n + w[1] * w[0], s + w[0] * w[0]));
    if den > 0.0 { num / den } else { 0.0 }
}

/// The estimated drift still ahead of the mean of `v` (an even number of blows), relative.
pub fn remaining_drift(v: &[f64]) -> f64 {
    let h = v.len() / 2;
    let (m1, m2) = (mean(&v[..v.len() - h]), mean(&v[v.len() - h..]));
    let r = contraction(v).clamp(CONTRACTION_FLOOR, CONTRACTION_CAP).powi(h as i32);
    (m1 - m2).abs() * (1.0 + r) / (2.0 * (1.0 - r)) / mean(v).abs()
}

/// The last `count` blows if their mean has settled to `tol` in every watched quantity (a
/// quantity no blow has, NaN in all, is not watched). The window's period is 2 if its blows
/// alternate by the steady window's rule (`alike_tol`, [`detect_steady`]), else 1.
pub fn settled(blows: &[Blow], tol: f64, count: usize, alike_tol: f64) -> Option<Steady> {
    if blows.len() < count || count < 4 {
        return None;
    }
    let window = &blows[blows.len() - count..];
    for i in 0..watched(&window[0]).len() {
        let v: Vec<f64> = window.iter().map(|b| watched(b)[i]).collect();
        if v.iter().all(|x| x.is_nan()) {
            continue;
        }
        if !(remaining_drift(&v) <= tol) {
            return None;
        }
    }
    let period = detect_steady(window, alike_tol, 4).map_or(1, |s| s.period);
    Some(Steady { first: blows.len() - count, count, period })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blows(v: impl Fn(usize) -> f64, n: usize) -> Vec<Blow> {
        (0..n).map(|i| Blow::example(i, v(i), 0.025)).collect()
    }

    #[test]
    fn a_geometric_approach_is_extrapolated_to_its_limit() {
        // m_k = 1 + a rho^k with rho = 0.9 (above the floor): the estimate is the exact
        // offset of the window's mean from the limit 1
        let (rho, a) = (0.9f64, 0.05);
        let v: Vec<f64> = (10..18).map(|k| 1.0 + a * rho.powi(k)).collect();
        let offset = mean(&v) - 1.0;
        assert!((remaining_drift(&v) * mean(&v) - offset).abs() < 1e-12 * offset, "{} vs {offset}", remaining_drift(&v) * mean(&v));
        // a fast approach (rho 0.5) is judged as if it were at the floor's pace: more drift
        // than it really has left, never less
        let fast: Vec<f64> = (4..12).map(|k| 1.0 + a * 0.5f64.powi(k)).collect();
        assert!(remaining_drift(&fast) * mean(&fast) > mean(&fast) - 1.0);
    }

    #[test]
    fn blows_alike_to_each_other_but_still_drifting_have_not_settled() {
        // each blow 0.15 % above the next (alike to 0.2 %), drifting 1.5 % over ten blows
        let drifting = blows(|i| 6.0 * (1.0 - 0.0015 * i as f64), 10);
        assert!(detect_steady(&drifting, 2e-3, 8).is_some());
        assert!(settled(&drifting, 2e-3, 8, 5e-3).is_none());
        // the same blows without the drift have
        let flat = blows(|i| 6.0 * (1.0 + 1e-4 * (i % 3) as f64), 10);
        let s = settled(&flat, 2e-3, 8, 5e-3).unwrap();
        assert_eq!((s.first, s.count, s.period), (2, 8, 1));
    }

    #[test]
    fn alternating_blows_settle_as_period_two() {
        let alternating = blows(|i| if i % 2 == 0 { 6.0 } else { 6.6 }, 12);
        let s = settled(&alternating, 2e-3, 8, 5e-3).unwrap();
        assert_eq!((s.first, s.count, s.period), (4, 8, 2));
    }

    #[test]
    fn too_few_blows_or_a_quantity_missing_in_some_blows_have_not_settled() {
        assert!(settled(&blows(|_| 6.0, 5), 2e-3, 8, 5e-3).is_none());
        // a watched quantity NaN in some blows only is not settled
        let mut b = blows(|_| 6.0, 8);
        b[3].stroke_m = f64::NAN;
        assert!(settled(&b, 2e-3, 8, 5e-3).is_none());
    }
}
