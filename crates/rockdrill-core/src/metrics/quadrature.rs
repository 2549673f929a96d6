//! Running integrals of the power terms over the solver's accepted steps, for the energy audit.
//!
//! Each step [t1, t2] is integrated with the quadratic through the power values at the last
//! three accepted times t0 < t1 < t2 (the variable-step third-order Adams-Moulton weights),
//! which needs one evaluation of the power terms per accepted step. Right after a restart (the
//! start, an impact, a release: the powers jump there) or when the step grows so much that the
//! quadratic would extrapolate from a tiny interval, the step falls back to the trapezoid rule.

/// Largest step ratio `h1 / h0` for which the quadratic rule is used.
const MAX_RATIO: f64 = 4.0;

#[derive(Debug, Clone)]
pub struct RunningIntegral<const N: usize> {
    /// Integrals since t = 0.
    pub integrals: [f64; N],
    /// The last two accepted times and values, newest last; `None` before the first point
    /// after a restart.
    previous: Option<(f64, [f64; N])>,
    last: (f64, [f64; N]),
}

impl<const N: usize> RunningIntegral<N> {
    pub fn new(t: f64, values: [f64; N]) -> Self {
        Self { integrals: [0.0; N], previous: None, last: (t, values) }
    }

    /// Starts a new smooth piece at `t` (the integrand may jump here): forgets the history.
    pub fn restart(&mut self, t: f64, values: [f64; N]) {
        self.previous = None;
        self.last = (t, values);
    }

    /// Adds the step from the last time to `t`, where the integrand is `values`.
    pub fn advance(&mut self, t: f64, values: [f64; N]) {
        let (t1, p1) = self.last;
        let h1 = t - t1;
        if h1 <= 0.0 {
            self.last = (t, values);
            return;
        }
        match self.previous {
            Some((t0, p0)) if t1 - t0 > 0.0 && h1 <= MAX_RATIO * (t1 - t0) => {
                let h0 = t1 - t0;
                let w0 = -h1 * h1 * h1 / (6.0 * h0 * (h0 + h1));
                let w1 = h1 * (h1 + 3.0 * h0) / (6.0 * h0);
                let w2 = h1 * (2.0 * h1 + 3.0 * h0) / (6.0 * (h0 + h1));
                for i in 0..N {
                    self.integrals[i] += w0 * p0[i] + w1 * p1[i] + w2 * values[i];
                }
            }
            _ => {
                for i in 0..N {
                    self.integrals[i] += 0.5 * h1 * (p1[i] + values[i]);
                }
            }
        }
        self.previous = Some(self.last);
        self.last = (t, values);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn integrate(f: impl Fn(f64) -> f64, times: &[f64]) -> f64 {
        let mut q = RunningIntegral::<1>::new(times[0], [f(times[0])]);
        for &t in &times[1..] {
            q.advance(t, [f(t)]);
        }
        q.integrals[0]
    }

    #[test]
    fn quadratics_are_exact_on_uneven_steps_after_the_first() {
        let f = |t: f64| 3.0 * t * t - 2.0 * t + 1.0;
        let times = [0.0, 0.1, 0.15, 0.33, 0.4, 0.55, 1.0]; // step ratios up to 3.6
        // the first step is a trapezoid: its error is h^3 f''/12 = 0.1^3 * 6 / 12
        let exact = 1.0 - 1.0 + 1.0;
        let got = integrate(f, &times);
        assert!((got - (exact + 0.1f64.powi(3) * 0.5)).abs() < 1e-12, "{got}");
    }

    #[test]
    fn third_order_on_a_smooth_integrand() {
        let f = |t: f64| (3.0 * t).sin();
        let exact = (1.0 - 3.0f64.cos()) / 3.0;
        let err = |n: usize| {
            let times: Vec<f64> = (0..=n).map(|k| k as f64 / n as f64).collect();
            (integrate(f, &times) - exact).abs()
        };
        // the one trapezoid step keeps the total third order: errors fall about 8x per halving
        let (e1, e2) = (err(100), err(200));
        assert!(e1 < 1e-5 && e1 / e2 > 7.0, "{e1:e} {e2:e}");
    }

    #[test]
    fn a_restart_drops_the_history() {
        let mut q = RunningIntegral::<1>::new(0.0, [1.0]);
        q.advance(1.0, [1.0]);
        q.restart(1.0, [5.0]);
        q.advance(2.0, [5.0]);
        assert!((q.integrals[0] - 6.0).abs() < 1e-15);
    }
}
