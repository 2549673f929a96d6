//! Periodic steady state: the run has settled when successive blows stop changing. Blows are
//! compared with their predecessor (period 1) and, failing that, with the blow before it
//! (period 2, period doubling). The steady set is the longest tail of blows that all pass; the
//! start-up transient before it is never averaged.

use super::Blow;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Steady {
    /// Index into the blow list of the first steady blow.
    pub first: usize,
    pub count: usize,
    /// 1 = every blow alike; 2 = alternating blows (period doubling).
    pub period: usize,
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs())
}

fn alike(a: &Blow, b: &Blow, tol: f64) -> bool {
    close(a.impact_velocity_m_s, b.impact_velocity_m_s, tol) && close(a.interval_s, b.interval_s, tol) && close(a.stroke_m, b.stroke_m, tol)
}

/// Length of the tail in which every blow is alike the one `lag` blows before it.
fn tail(blows: &[Blow], lag: usize, tol: f64) -> usize {
    let n = blows.len();
    let mut k = 0;
    while k + lag < n && alike(&blows[n - 1 - k], &blows[n - 1 - k - lag], tol) {
        k += 1;
    }
    // the oldest `lag` blows of the tail are the references of the comparisons
    if k == 0 { 0 } else { k + lag }
}

/// Finds the steady tail (at least `min_blows` long) with relative tolerance `tol`.
pub fn detect_steady(blows: &[Blow], tol: f64, min_blows: usize) -> Option<Steady> {
    let n = blows.len();
    let t1 = tail(blows, 1, tol);
    if t1 >= min_blows {
        return Some(Steady { first: n - t1, count: t1, period: 1 });
    }
    let t2 = tail(blows, 2, tol);
    if t2 >= min_blows.max(4) {
        let count = t2 - t2 % 2; // whole periods only
        return Some(Steady { first: n - count, count, period: 2 });
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blow(v: f64, dt: f64) -> Blow {
        Blow::example(0, v, dt)
    }

    #[test]
    fn transient_is_excluded() {
        let mut b: Vec<Blow> = (0..5).map(|i| blow(5.0 + i as f64, 0.03)).collect();
        b.extend((0..10).map(|_| blow(7.7, 0.0244)));
        let s = detect_steady(&b, 1e-3, 5).unwrap();
        assert_eq!((s.first, s.count, s.period), (5, 10, 1));
    }

    #[test]
    fn alternating_blows_are_period_two() {
        let b: Vec<Blow> = (0..12).map(|i| if i % 2 == 0 { blow(7.0, 0.02) } else { blow(8.0, 0.03) }).collect();
        let s = detect_steady(&b, 1e-3, 5).unwrap();
        assert_eq!(s.period, 2);
        assert_eq!(s.count % 2, 0);
        assert_eq!(s.first + s.count, 12);
    }

    #[test]
    fn drifting_run_is_not_steady() {
        let b: Vec<Blow> = (0..12).map(|i| blow(5.0 + 0.1 * i as f64, 0.03)).collect();
        assert!(detect_steady(&b, 1e-3, 5).is_none());
    }
}
