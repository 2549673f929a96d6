//! The driver: integrates the model, hands each accepted step and event to the run
//! ([`run`], [`events`]), and at the end finds the steady state, summarises it ([`summary`])
//! and audits the energy.

mod events;
mod options;
mod run;
mod settled;
mod start;
mod summary;

pub use options::{Options, DEFAULT_ATOL, DEFAULT_RTOL, STOP_MIN_BLOWS, STOP_TOLERANCE};
pub(crate) use options::solver_settings;
pub(crate) use run::{failure, Run};
pub use settled::{remaining_drift, settled, CONTRACTION_FLOOR};
pub use start::{CycleState, Phase};
pub(crate) use start::{begin, initial};
pub use summary::{Summary, SUMMARY_METRICS};

use crate::error::{Error, SimulationError};
use crate::metrics::energy::Audit;
use crate::metrics::{Blow, ImpactEvent};
use crate::model::{scale, unscale, Model};
use crate::params::Params;
use crate::solve::{with_integrator, Stats, StepOutcome};
use crate::wave::gauge::Gauge;
use std::cell::{Cell, RefCell};
use crate::clock::Instant;

/// The strain gauge's trace through one wave blow.
#[derive(Debug, Clone)]
pub struct BlowGauge {
    pub impact_time_s: f64,
    pub primary: bool,
    pub gauge: Gauge,
}

#[derive(Debug, Clone)]
pub struct Series {
    pub time_s: Vec<f64>,
    pub columns: Vec<(&'static str, &'static str)>,
    /// One vector per column, in the order of `columns`, one value per time: a column is
    /// handed on (to NumPy, pandas, Parquet) as it is, without a transposed copy.
    pub values: Vec<Vec<f64>>,
}

#[derive(Debug, Clone)]
pub struct Outcome {
    pub impacts: Vec<ImpactEvent>,
    pub blows: Vec<Blow>,
    pub summary: Summary,
    /// Over the averaged blows (whole cycles).
    pub audit_steady: Option<Audit>,
    /// Over the whole run.
    pub audit_run: Audit,
    pub series: Option<Series>,
    /// One trace per wave blow, if [`Options::record_gauge`].
    pub gauges: Vec<BlowGauge>,
    pub stats: Stats,
    pub end_time_s: f64,
    /// The run ended when its blows met the stop's rule ([`Options::stop_at_steady`]).
    pub stopped_at_steady: bool,
    /// The state at the last primary impact, from which another run may start
    /// ([`Options::start`]).
    pub cycle: Option<CycleState>,
    pub wall_time_s: f64,
    pub rhs_evaluations: usize,
    pub warnings: Vec<String>,
}

/// Simulates the drill described by `params`.
pub fn simulate(params: &Params, options: &Options) -> Result<Outcome, Error> {
    simulate_with_progress(params, options, &mut |_| true)
}

/// Steps between calls of the progress callback.
const PROGRESS_EVERY: usize = 4096;

/// As [`simulate`], calling `progress(t)` every few thousand steps with the simulated time
/// reached; returning false stops the run with a SimulationError ("interrupted").
pub fn simulate_with_progress(params: &Params, options: &Options, progress: &mut dyn FnMut(f64) -> bool) -> Result<Outcome, Error> {
    options.check()?;
    let model = Model::new(params)?;
    let started = Instant::now();
    let (y0, initial_mode) = initial(&model, options)?;
    let settings = solver_settings(&model, options);
    // shared by the loop below and the run, which asks it within a long stretch of waves
    let progress = RefCell::new(progress);
    let keep_going = |t: f64| -> Result<(), String> {
        if started.elapsed().as_secs_f64() > options.max_wall_time_s {
            return Err(format!("wall-time limit of {} s reached", options.max_wall_time_s));
        }
        if !(progress.borrow_mut())(t) {
            return Err("interrupted".into());
        }
        Ok(())
    };
    let mut run = Run::new(&model, options, &initial_mode, &y0);
    run.keep_going = Some(Box::new(keep_going));
    let start_snapshot = run.snapshot(0.0, &initial_mode, &y0);
    let mut y_first = y0;
    let mode = Cell::new(begin(&model, &mut run, options, &mut y_first, initial_mode));

    let mut stopped_at_steady = false;
    let result = with_integrator(&model, &mode, &scale(&y_first), options.duration_s, &settings, |integ| -> Result<(), SimulationError> {
        let mut n = 0usize;
        let mut blows_checked = 0usize;
        let stopped = &mut stopped_at_steady;
        loop {
            n += 1;
            if n.is_multiple_of(256) && started.elapsed().as_secs_f64() > options.max_wall_time_s {
                return Err(failure(integ, format!("wall-time limit of {} s reached", options.max_wall_time_s)));
            }
            if n.is_multiple_of(PROGRESS_EVERY) && !(progress.borrow_mut())(integ.t()) {
                return Err(failure(integ, "interrupted".into()));
            }
            match run.advance(&model, integ, &mode).map_err(|e| failure(integ, e))?.0 {
                StepOutcome::Done => return Ok(()),
                StepOutcome::Step if options.stop_at_steady && run.rec.blows.len() > blows_checked => {
                    blows_checked = run.rec.blows.len();
                    if settled(&run.rec.blows, options.stop_tolerance, options.stop_min_blows, options.steady_tolerance).is_some() {
                        *stopped = true;
                        return Ok(());
                    }
                }
                _ => {}
            }
        }
    });
    let (stats, end_time, rhs_evaluations) = match result {
        Ok((Ok(()), stats, t, nf)) => (stats, t, nf),
        Ok((Err(e), _, _, _)) => return Err(e.into()),
        Err(e) => return Err(SimulationError { time_s: 0.0, state: y0.to_vec(), reason: format!("solver setup failed: {e}") }.into()),
    };
    let end_mode = mode.get();
    let end_state = unscale(&run.ys);
    let end_snapshot = run.snapshot(end_time, &end_mode, &end_state);
    let audit_run = Audit::between(&start_snapshot, &end_snapshot);
    let rec = run.rec;
    let mut warnings = Vec::new();
    let w = summary::window(&rec.blows, options, stopped_at_steady, end_time);
    warnings.extend(w.warning);
    // blow k ends at primary impact k+1; the window starts at primary impact `first`
    let audit_steady = if w.count > 0 { Some(Audit::between(&rec.snapshots[w.first], &rec.snapshots[w.first + w.count])) } else { None };
    let summary = summary::summarise(&model, &rec.blows[w.first..w.first + w.count], w.steady, audit_steady.as_ref());
    if rec.blows.is_empty() {
        warnings.push("the piston completed no blow cycle".into());
    }
    let wall_time_s = started.elapsed().as_secs_f64();
    Ok(Outcome {
        impacts: rec.impacts,
        blows: rec.blows,
        summary,
        audit_steady,
        audit_run,
        series: run.series,
        gauges: run.gauges,
        stats,
        end_time_s: end_time,
        stopped_at_steady,
        cycle: run.cycle,
        wall_time_s,
        rhs_evaluations,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;
    use crate::wave::{strike, BlowSettings, Steel, SteelKind};

    fn run(p: &Params, duration_s: f64) -> Outcome {
        simulate(p, &Options { duration_s, ..Options::default() }).unwrap()
    }

    #[test]
    fn the_wave_contact_closes_the_audit_and_gives_each_blow_its_waves() {
        let o = run(&test_drill(), 0.3);
        assert!(o.blows.len() >= 5, "{} blows", o.blows.len());
        assert!(o.audit_run.closure_error < 1e-3, "{:?}", o.audit_run);
        for b in &o.blows {
            // the rebound comes out of the waves: the stepped piston on the 50 mm shank returns
            // about half its velocity (the restitution closed form says 0.20)
            let e = b.rebound_velocity_m_s / b.impact_velocity_m_s;
            assert!(e > 0.3 && e < 0.7, "rebound ratio {e}");
            assert!(b.energy_to_rock_J > 0.2 * b.impact_energy_J && b.energy_to_rock_J < b.impact_energy_J, "{b:?}");
            assert!(b.penetration_m > 0.0 && b.contact_time_s > 0.0 && b.peak_shank_stress_Pa > 1e8, "{b:?}");
            // the waves' and the oil's books of the oil's force agree to 0.2 % of the blow
            assert!(b.blow_coupling_error_J.abs() < 2e-3 * b.impact_energy_J, "{b:?}");
        }
    }

    #[test]
    fn the_oil_keeps_acting_on_the_piston_during_the_blow() {
        // the same impact with no oil force: the rebound and the rock's share move by far more
        // than the 0.1 % the issue allows for freezing the hydraulics
        let p = test_drill();
        let o = run(&p, 0.3);
        let b = o.blows.last().unwrap();
        let steel = Steel::from_params(&p, SteelKind::Drill).unwrap();
        let alone = strike(&steel, b.impact_velocity_m_s, &BlowSettings { record_gauge: false, ..BlowSettings::default() });
        let rebound_change = (b.rebound_velocity_m_s - alone.rebound_velocity_m_s) / alone.rebound_velocity_m_s;
        assert!(rebound_change.abs() > 1e-2, "rebound {} vs {} alone", b.rebound_velocity_m_s, alone.rebound_velocity_m_s);
        // the oil pushes the piston forward: it returns slower than alone
        assert!(b.rebound_velocity_m_s < alone.rebound_velocity_m_s);
        assert!(b.blow_hydraulic_work_J.abs() > 1e-3 * b.impact_energy_J);
    }

    #[test]
    fn restitution_stays_a_named_option_with_its_closed_form() {
        let mut p = test_drill();
        p.contact_model = 1.0;
        let o = run(&p, 0.3);
        let e = Model::new(&p).unwrap().impact.rebound_coefficient;
        assert!(o.audit_run.closure_error < 1e-3);
        for b in &o.blows {
            assert!((b.rebound_velocity_m_s - e * b.impact_velocity_m_s).abs() < 1e-12);
            assert!(b.energy_to_rock_J.is_nan());
        }
        assert!(o.summary.energy_to_rock_J.is_nan());
    }

    #[test]
    fn gauge_traces_are_kept_when_asked() {
        let p = test_drill();
        let o = simulate(&p, &Options { duration_s: 0.15, record_gauge: true, ..Options::default() }).unwrap();
        let primary = o.impacts.iter().filter(|i| i.primary).count();
        assert!(o.gauges.iter().filter(|g| g.primary).count() >= primary - 1);
        let g = &o.gauges.last().unwrap().gauge;
        // the incident wave carries at least the energy that reached the rock
        assert!(g.incident_energy_J() > o.blows.last().unwrap().energy_to_rock_J);
        assert!(run(&p, 0.15).gauges.is_empty());
    }
}
