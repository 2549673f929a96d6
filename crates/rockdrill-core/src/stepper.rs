//! Resumable integration for co-simulation (the FMU): advances the drill from one communication
//! point to the next with its inputs, the pump flow and the return back pressure, held over
//! each step. A step whose inputs are those of the step before continues the integrator where
//! it stopped (its BDF order and history); after a change of the inputs the integrator restarts
//! from the saved state, as the driver does after an event: the right-hand side jumps there, so
//! a new smooth piece begins. Accepted steps and events inside a step go through the driver's
//! own [`Run`].

use crate::error::{ParamError, SimulationError};
use crate::metrics::Blow;
use crate::model::{unscale, Mode, Model, N_STATES};
use crate::simulate::{begin, failure, initial, solver_settings, Options, Run};
use crate::solve::{with_integrator_from, History, SolverSettings, StepOutcome};
use std::cell::Cell;
use crate::clock::Instant;

/// What the rig around the drill sets: held constant over a communication step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Flow delivered by the carrier's pump into the supply node (m^3/s).
    pub supply_flow_m3_s: f64,
    /// Pressure at the end of the return line (Pa, gauge).
    pub back_pressure_Pa: f64,
}

impl Inputs {
    /// The drill's own: its constant-flow pump and the back pressure of its parameter set.
    pub fn of(model: &Model) -> Self {
        Inputs { supply_flow_m3_s: model.params.pump_flow_m3_s, back_pressure_Pa: model.params.return_back_pressure_Pa }
    }

    pub fn check(&self, model: &Model) -> Result<(), ParamError> {
        let q = self.supply_flow_m3_s;
        if !(q.is_finite() && (0.0..=1.0).contains(&q)) {
            return Err(ParamError::new("supply_flow_m3_s", q, "must be in [0, 1] m^3/s".into()));
        }
        let p = self.back_pressure_Pa;
        let relief = model.params.relief_pressure_Pa;
        if !(p.is_finite() && p >= 0.0 && p < relief) {
            return Err(ParamError::new("back_pressure_Pa", p, format!("must be in [0, {relief}) Pa: at least tank pressure, below the relief pressure")));
        }
        Ok(())
    }
}

pub struct Stepper<'m> {
    /// The model integrated: the drill with the current inputs applied.
    driven: Model,
    run: Run<'m>,
    mode: Mode,
    settings: SolverSettings,
    options: &'m Options,
    time_s: f64,
    /// Last full (not end-clipped) accepted step: a restart begins with it.
    last_step_s: f64,
    /// Where the integrator stopped, while the inputs stay as they were.
    history: Option<History>,
    primary_impacts: usize,
    last_blow: Option<Blow>,
    pub solver_steps: usize,
    pub rhs_evaluations: usize,
}

impl<'m> Stepper<'m> {
    /// The drill `model` at t = 0 where [`crate::simulate`] starts it (at rest, or at
    /// `options.start`), with its own inputs.
    pub fn new(model: &'m Model, options: &'m Options) -> Result<Self, ParamError> {
        options.check()?;
        let (mut y, mode) = initial(model, options)?;
        let mut run = Run::new(model, options, &mode, &y);
        let mode = begin(model, &mut run, options, &mut y, mode);
        Ok(Stepper {
            driven: model.clone(),
            run,
            mode,
            settings: solver_settings(model, options),
            options,
            time_s: 0.0,
            last_step_s: 1e-7,
            history: None,
            primary_impacts: 0,
            last_blow: None,
            solver_steps: 0,
            rhs_evaluations: 0,
        })
    }

    /// Holds `inputs` from now on (until the next call).
    pub fn set_inputs(&mut self, inputs: Inputs) -> Result<(), ParamError> {
        inputs.check(&self.driven)?;
        let held = Inputs { supply_flow_m3_s: self.driven.params.pump_flow_m3_s, back_pressure_Pa: self.driven.supply.back_pressure };
        if inputs != held {
            self.history = None;
        }
        // the delivered flow only: the relief and return-line characteristics stay sized by
        // the parameter set's pump flow
        self.driven.params.pump_flow_m3_s = inputs.supply_flow_m3_s;
        self.driven.supply.pump_flow = inputs.supply_flow_m3_s;
        self.driven.supply.back_pressure = inputs.back_pressure_Pa;
        Ok(())
    }

    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The state (SI) at the current time.
    pub fn state(&self) -> [f64; N_STATES] {
        unscale(&self.run.ys)
    }

    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The drill as integrated: its parameters and the current inputs.
    pub fn model(&self) -> &Model {
        &self.driven
    }

    /// Primary impacts so far: the blows struck.
    pub fn blow_count(&self) -> usize {
        self.primary_impacts
    }

    /// The last complete blow cycle (from the second primary impact on).
    pub fn last_blow(&self) -> Option<&Blow> {
        self.last_blow.as_ref()
    }

    /// Integrates to `t_end`, handling every event on the way.
    pub fn step_to(&mut self, t_end: f64) -> Result<(), SimulationError> {
        let t0 = self.time_s;
        let ys = self.run.ys;
        let fail_here = |reason: String| SimulationError { time_s: t0, state: unscale(&ys).to_vec(), reason };
        if !(t_end.is_finite() && t_end > t0) {
            return Err(fail_here(format!("the step must end after the current time {t0} s (asked for {t_end} s)")));
        }
        let started = Instant::now();
        let max_wall = self.options.max_wall_time_s;
        let mode = Cell::new(self.mode);
        let settings = SolverSettings { first_step: self.last_step_s.min(t_end - t0), ..self.settings.clone() };
        let (run, driven) = (&mut self.run, &self.driven);
        let mut last_step = self.last_step_s;
        let resume = self.history.take();
        let result = with_integrator_from(driven, &mode, &ys, t0, t_end, &settings, resume.as_ref(), |integ| -> Result<(), SimulationError> {
            let mut n = 0usize;
            let mut t_prev = t0;
            loop {
                n += 1;
                if n.is_multiple_of(256) && started.elapsed().as_secs_f64() > max_wall {
                    return Err(failure(integ, format!("wall-time limit of {max_wall} s reached within one communication step")));
                }
                let (outcome, reached) = run.advance(driven, integ, &mode).map_err(|e| failure(integ, e))?;
                match outcome {
                    StepOutcome::Done => return Ok(()),
                    // a whole step (not cut short by the end of a blow) sets the next first step
                    StepOutcome::Step if integ.t() == reached => last_step = integ.t() - t_prev,
                    _ => {}
                }
                t_prev = integ.t();
            }
        });
        match result {
            Ok((Ok(()), stats, t, nf, history)) => {
                self.solver_steps += stats.steps;
                self.rhs_evaluations += nf;
                self.time_s = t;
                self.history = history;
            }
            Ok((Err(e), ..)) => return Err(e),
            Err(e) => return Err(fail_here(format!("solver setup failed: {e}"))),
        }
        self.mode = mode.get();
        self.last_step_s = last_step;
        self.collect_blows();
        Ok(())
    }

    /// Takes the new impacts and blows from the recorder, keeping only what the recorder reads
    /// again (its last blow), so that a long co-simulation does not grow without bound.
    fn collect_blows(&mut self) {
        let rec = &mut self.run.rec;
        self.primary_impacts += rec.impacts.drain(..).filter(|i| i.primary).count();
        rec.snapshots.clear();
        if let Some(b) = rec.blows.last() {
            self.last_blow = Some(*b);
        }
        let n = rec.blows.len();
        if n > 1 {
            rec.blows.drain(..n - 1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::PS;
    use crate::params::test_drill;
    use crate::simulate::simulate;

    fn options(duration_s: f64) -> Options {
        Options { duration_s, ..Options::default() }
    }

    /// Steps of `dt` to `duration`; returns the stepper's last blow.
    fn stepped(model: &Model, opts: &Options, dt: f64, duration: f64) -> (Blow, usize) {
        let mut s = Stepper::new(model, opts).unwrap();
        let n = (duration / dt).round() as usize;
        for k in 1..=n {
            s.step_to(k as f64 * dt).unwrap();
        }
        assert!((s.time_s() - duration).abs() < 1e-12);
        (*s.last_blow().unwrap(), s.blow_count())
    }

    #[test]
    fn stepping_reproduces_the_driver() {
        let model = Model::new(&test_drill()).unwrap();
        let duration = 0.3;
        let opts = options(duration);
        let native = simulate(&test_drill(), &opts).unwrap();
        let primary = native.impacts.iter().filter(|i| i.primary).count();
        let last = native.blows.last().unwrap();
        for dt in [1e-2, 1e-4] {
            let (blow, count) = stepped(&model, &opts, dt, duration);
            assert_eq!(count, primary, "dt {dt}");
            for (a, b, what) in [(blow.impact_velocity_m_s, last.impact_velocity_m_s, "impact velocity"), (blow.interval_s, last.interval_s, "interval")] {
                assert!((a / b - 1.0).abs() < 1e-3, "dt {dt}: {what} {a} vs native {b}");
            }
        }
    }

    #[test]
    fn pump_flow_input_feeds_the_supply_node() {
        // from rest, more pump flow raises the supply pressure faster
        let model = Model::new(&test_drill()).unwrap();
        let opts = options(1.0);
        let rise = |q: f64| {
            let mut s = Stepper::new(&model, &opts).unwrap();
            s.set_inputs(Inputs { supply_flow_m3_s: q, ..Inputs::of(&model) }).unwrap();
            s.step_to(2e-3).unwrap();
            s.state()[PS]
        };
        let q = model.params.pump_flow_m3_s;
        assert!(rise(1.5 * q) > 1.2 * rise(q), "{} vs {}", rise(1.5 * q), rise(q));
    }

    #[test]
    fn bad_inputs_and_steps_are_refused() {
        let model = Model::new(&test_drill()).unwrap();
        let opts = options(1.0);
        let mut s = Stepper::new(&model, &opts).unwrap();
        let e = s.set_inputs(Inputs { supply_flow_m3_s: -1e-3, ..Inputs::of(&model) }).unwrap_err();
        assert_eq!(e.name, "supply_flow_m3_s");
        let e = s.set_inputs(Inputs { back_pressure_Pa: 30e6, ..Inputs::of(&model) }).unwrap_err();
        assert!(e.rule.contains("relief"), "{}", e.rule);
        assert!(s.step_to(0.0).unwrap_err().reason.contains("must end after"));
    }
}
