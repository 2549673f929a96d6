//! What a run is asked for: its window, accuracy and limits, checked before it starts; the
//! solver settings and per-state tolerances they give.

use super::CycleState;
use crate::error::ParamError;
use crate::model::{Coordinate, Model, COORDINATES, N_STATES, VH, VL};
use crate::solve::{Method, SolverSettings};

#[derive(Debug, Clone)]
pub struct Options {
    pub duration_s: f64,
    /// Time-series output interval; `None` records no time series.
    pub output_interval_s: Option<f64>,
    pub method: Method,
    pub rtol: f64,
    /// Absolute tolerance on the solver coordinates (mm, m/s, relative pressure, L/s).
    pub atol: f64,
    pub max_steps: usize,
    pub max_wall_time_s: f64,
    /// The steady state a full window averages: the longest tail of at least `steady_min_blows`
    /// blows each alike the one before to `steady_tolerance` ([`crate::metrics::detect_steady`]).
    pub steady_tolerance: f64,
    pub steady_min_blows: usize,
    /// Stop as soon as the mean of the last `stop_min_blows` blows has settled: its remaining
    /// drift, estimated from the blow-to-blow contraction, is below `stop_tolerance`
    /// ([`super::settled`]). A run that never gets there runs its whole duration and is judged
    /// by the window's rule.
    pub stop_at_steady: bool,
    pub stop_tolerance: f64,
    pub stop_min_blows: usize,
    /// Replace the spool's dynamics by the constant-pressure theory's ideal valve (see
    /// [`crate::model::ValveMode`]), for comparison with that theory.
    pub ideal_valve: bool,
    /// Keep the virtual strain gauge's trace of every wave blow ([`super::Outcome::gauges`]).
    pub record_gauge: bool,
    /// Start from this cycle state (another run's [`super::Outcome::cycle`]) instead of rest.
    pub start: Option<CycleState>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            duration_s: 3.0,
            output_interval_s: None,
            method: Method::Bdf,
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            max_steps: 5_000_000,
            max_wall_time_s: 600.0,
            steady_tolerance: 5e-3,
            steady_min_blows: 8,
            stop_at_steady: false,
            stop_tolerance: STOP_TOLERANCE,
            stop_min_blows: STOP_MIN_BLOWS,
            ideal_valve: false,
            record_gauge: false,
            start: None,
        }
    }
}

/// Default accuracy, chosen by the convergence study (README "Accuracy").
pub const DEFAULT_RTOL: f64 = 1e-4;
pub const DEFAULT_ATOL: f64 = 1e-3;

/// The steady stop's default rule, from the study of the stopped metrics against the full 3 s
/// window's (`benchmarks/steady.py`, docs/speed.md): the mean of 8 blows whose remaining drift
/// is estimated below 0.2 %. (The rule before it, 24 blows each alike the one before to 0.2 %,
/// took 34 blows from rest and was up to 0.31 % off.)
pub const STOP_TOLERANCE: f64 = 2e-3;
pub const STOP_MIN_BLOWS: usize = 8;

/// The loosest "alike": at 5 % the reference drill's window already takes in the last start-up
/// blows (its impact velocity 1.1 % below the full window's; at 10 %, 2.6 %).
pub const MAX_STEADY_TOLERANCE: f64 = 0.05;

impl Options {
    pub fn check(&self) -> Result<(), ParamError> {
        let bad = |n: &str, v: f64, r: &str| Err(ParamError::new(n, v, r.to_string()));
        if !(self.duration_s.is_finite() && self.duration_s > 0.0 && self.duration_s <= 3600.0) {
            return bad("duration", self.duration_s, "must be in (0, 3600] s");
        }
        if let Some(dt) = self.output_interval_s {
            if !(dt.is_finite() && dt > 0.0) || dt < self.duration_s * 1e-7 {
                return bad("output_interval", dt, "must be positive and give at most 1e7 samples over the duration");
            }
        }
        if !(self.rtol.is_finite() && self.rtol >= 1e-12 && self.rtol <= 1e-1) {
            return bad("rtol", self.rtol, "must be in [1e-12, 0.1]");
        }
        if !(self.atol.is_finite() && self.atol >= 1e-14 && self.atol <= 1.0) {
            return bad("atol", self.atol, "must be in [1e-14, 1]");
        }
        if self.max_steps == 0 {
            return bad("max_steps", 0.0, "must be at least 1");
        }
        if !(self.max_wall_time_s.is_finite() && self.max_wall_time_s > 0.0) {
            return bad("max_wall_time", self.max_wall_time_s, "must be positive");
        }
        for (name, tol, blows_name, blows) in [
            ("steady_tolerance", self.steady_tolerance, "steady_min_blows", self.steady_min_blows),
            ("stop_tolerance", self.stop_tolerance, "stop_min_blows", self.stop_min_blows),
        ] {
            if !(tol.is_finite() && tol > 0.0 && tol <= MAX_STEADY_TOLERANCE) {
                return bad(name, tol, "must be in (0, 0.05]: blows further apart are not a steady state");
            }
            if blows < 2 {
                return bad(blows_name, blows as f64, "must be at least 2");
            }
        }
        if self.stop_min_blows < 4 || self.stop_min_blows % 2 == 1 {
            return bad("stop_min_blows", self.stop_min_blows as f64, "must be an even number of at least 4 (the stop compares the window's two halves)");
        }
        Ok(())
    }
}

pub(crate) fn solver_settings(model: &Model, options: &Options) -> SolverSettings {
    SolverSettings {
        method: options.method,
        rtol: options.rtol,
        atol: absolute_tolerances(model, options.atol),
        max_steps: options.max_steps,
        first_step: 1e-7,
    }
}

/// Per-state absolute tolerances. `atol` applies to the solver coordinates as they are (mm, m/s,
/// relative pressure, L/s), except the accumulator oil volumes: on its screen an accumulator's
/// pressure moves `k_screen` Pa per m^3, so their tolerance is `atol` MPa over that stiffness.
fn absolute_tolerances(model: &Model, atol: f64) -> Vec<f64> {
    let mut a = vec![atol; N_STATES];
    let volume = atol * 1e6 / model.hp.screen_stiffness;
    for i in [VH, VL] {
        if let Coordinate::Scaled(s) = COORDINATES[i] {
            a[i] = volume / s;
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{unscale_one, PF, X};
    use crate::params::test_drill;

    #[test]
    fn each_bad_option_is_named() {
        let bad = [
            (Options { duration_s: 0.0, ..Options::default() }, "duration"),
            (Options { duration_s: f64::NAN, ..Options::default() }, "duration"),
            (Options { output_interval_s: Some(1e-9), ..Options::default() }, "output_interval"),
            (Options { rtol: 0.5, ..Options::default() }, "rtol"),
            (Options { atol: 0.0, ..Options::default() }, "atol"),
            (Options { max_steps: 0, ..Options::default() }, "max_steps"),
            (Options { max_wall_time_s: -1.0, ..Options::default() }, "max_wall_time"),
            (Options { steady_tolerance: 1.0, ..Options::default() }, "steady_tolerance"),
            (Options { steady_tolerance: 0.06, ..Options::default() }, "steady_tolerance"),
            (Options { steady_min_blows: 1, ..Options::default() }, "steady_min_blows"),
            (Options { stop_tolerance: 0.0, ..Options::default() }, "stop_tolerance"),
            (Options { stop_min_blows: 0, ..Options::default() }, "stop_min_blows"),
        ];
        for (o, name) in bad {
            let e = o.check().unwrap_err();
            assert_eq!(e.name, name, "{e:?}");
        }
        assert!(Options::default().check().is_ok());
    }

    #[test]
    fn the_tolerances_mean_the_same_error_in_si_on_every_state() {
        let model = Model::new(&test_drill()).unwrap();
        let a = absolute_tolerances(&model, 1e-3);
        // 1e-3 on the piston's scaled position is 1 um
        assert_eq!(a[X], 1e-3);
        assert!((unscale_one(a[X], X) - 1e-6).abs() < 1e-18);
        // a pressure's coordinate is ln(p_abs / 1 MPa): 1e-3 is 0.1 % of the pressure
        assert_eq!(a[PF], 1e-3);
        // an accumulator volume's tolerance moves its pressure on the screen by 1e-3 MPa
        for i in [VH, VL] {
            let Coordinate::Scaled(s) = COORDINATES[i] else { panic!("volume {i} is scaled") };
            assert!((a[i] * s * model.hp.screen_stiffness - 1e3).abs() < 1e-9, "{}", a[i]);
        }
    }
}
