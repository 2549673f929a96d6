//! A run between solver steps: what the driver does at each accepted step (output rows, the
//! energy books, the recorder, the waves of a blow under way) and at each event (move the
//! solver back, apply it, restart the method).

use super::events::handle_event;
use super::{BlowGauge, CycleState, Options, Series};
use crate::metrics::energy::Snapshot;
use crate::metrics::quadrature::RunningIntegral;
use crate::metrics::{series, Recorder};
use crate::model::{scale, unscale, Event, Mode, Model, N_POWERS, N_STATES, X};
use crate::error::SimulationError;
use crate::solve::{Integrator, StepOutcome};
use crate::wave::CoupledBlow;
use std::cell::Cell;

/// A run between solver steps: the recorder, the time series and the power integrals. The
/// driver below and the co-simulation stepper ([`crate::stepper`]) both advance one.
pub(crate) struct Run<'m> {
    pub(crate) model: &'m Model,
    pub(super) options: &'m Options,
    pub(crate) rec: Recorder<'m>,
    pub(super) series: Option<Series>,
    next_output: f64,
    /// The scaled state after the last accepted step or event.
    pub(crate) ys: [f64; N_STATES],
    /// Integrals of the power terms (J).
    pub(crate) energy: RunningIntegral<N_POWERS>,
    /// The wave blow under way, if any.
    pub(super) blow: Option<CoupledBlow<'m>>,
    pub(super) gauges: Vec<BlowGauge>,
    /// Asked now and then during a long stretch of waves within one solver step, with the
    /// time reached: an error stops the run (Ctrl-C, the wall-time limit).
    pub(crate) keep_going: Option<Box<dyn FnMut(f64) -> Result<(), String> + 'm>>,
    /// The state at the last primary impact: where another run may start.
    pub(crate) cycle: Option<CycleState>,
}

impl<'m> Run<'m> {
    /// A run of `model` from the SI state `y0` in `mode` at t = 0.
    pub(crate) fn new(model: &'m Model, options: &'m Options, mode: &Mode, y0: &[f64; N_STATES]) -> Self {
        let mut run = Run {
            model,
            options,
            rec: Recorder::new(model),
            series: options.output_interval_s.map(|_| {
                let columns = series::columns();
                Series { time_s: Vec::new(), values: vec![Vec::new(); columns.len()], columns }
            }),
            next_output: 0.0,
            ys: scale(y0),
            energy: RunningIntegral::new(0.0, model.powers(mode, y0)),
            blow: None,
            gauges: Vec::new(),
            keep_going: None,
            cycle: None,
        };
        run.rec.on_sample(0.0, y0);
        run
    }

    pub(super) fn snapshot(&self, t: f64, mode: &Mode, y: &[f64; N_STATES]) -> Snapshot {
        Snapshot { time_s: t, integrals: self.energy.integrals, stored: self.model.stored_energy(mode, y), tool: self.rec.tool_energy, held: self.rec.held_energy }
    }

    /// Output rows for every output time up to `t_limit` inside the last step.
    fn sample(&mut self, integ: &dyn Integrator, t_limit: f64, mode: &Mode) -> Result<(), String> {
        let Some(dt) = self.options.output_interval_s else { return Ok(()) };
        let Some(series) = self.series.as_mut() else { return Ok(()) };
        let mut buf = [0.0; N_STATES];
        while self.next_output <= t_limit * (1.0 + 1e-14) {
            let t = self.next_output.min(t_limit);
            integ.interpolate(t, &mut buf)?;
            series.time_s.push(self.next_output);
            for (column, v) in series.values.iter_mut().zip(series::row(self.model, &mode.at(t), &unscale(&buf))) {
                column.push(v);
            }
            self.next_output = (series.time_s.len() as f64) * dt;
        }
        Ok(())
    }

    /// The books at the accepted state `y` at `t` in mode `m`: the power integrals, the oil's
    /// work on a piston in wave contact (it goes to the blow), the recorder.
    fn keep_books(&mut self, driven: &Model, t: f64, m: &Mode, y: &[f64; N_STATES]) {
        let e = driven.evaluate(&m.at(t), y);
        self.energy.advance(t, e.powers);
        if let Some(blow) = self.blow.as_mut() {
            self.rec.held_energy += blow.oil_work_to(y[X], e.piston.total);
        }
        self.rec.on_sample(t, y);
    }

    /// The solver accepted a step: output rows, the books; a piston in wave contact gets its
    /// motion for the next step.
    /// `driven` is the model being integrated (the stepper changes its inputs between steps).
    fn accept_step(&mut self, driven: &Model, integ: &dyn Integrator, mode: &Cell<Mode>) -> Result<(), String> {
        let t = integ.t();
        let m = mode.get();
        self.sample(integ, t, &m)?;
        integ.state(&mut self.ys);
        let y = unscale(&self.ys);
        if y.iter().any(|v| !v.is_finite()) {
            return Err("state became non-finite".into());
        }
        self.keep_books(driven, t, &m, &y);
        if let Some(blow) = self.blow.as_mut() {
            mode.set(Mode { piston: blow.follow(t, &m.piston, y[X]), ..m });
        }
        Ok(())
    }

    /// One solver step, handled: an accepted step ([`Run::on_step`]) or an event
    /// ([`Run::on_event`]). Also returns the time the solver's step reached, which is later
    /// than `integ.t()` if the end of a blow moved the solver back.
    pub(crate) fn advance(&mut self, driven: &Model, integ: &mut dyn Integrator, mode: &Cell<Mode>) -> Result<(StepOutcome, f64), String> {
        let outcome = integ.step().map_err(|e| format!("solver failed: {e}"))?;
        let reached = integ.t();
        match outcome {
            StepOutcome::Step | StepOutcome::Done => self.on_step(driven, integ, mode, outcome == StepOutcome::Done)?,
            StepOutcome::Event(te, event) => self.on_event(driven, integ, te, event, mode)?,
        }
        Ok((outcome, reached))
    }

    /// The solver accepted a step: the waves of a blow under way are stepped up to it, and if
    /// the blow ended on the way the piston is released there instead; at the solver's stop
    /// time (`at_stop`), which the solver must not be moved back from, at its end.
    fn on_step(&mut self, driven: &Model, integ: &mut dyn Integrator, mode: &Cell<Mode>, at_stop: bool) -> Result<(), String> {
        let t = integ.t();
        match self.advance_blow(driven, &*integ, t, &mode.get())? {
            Some(t_end) if !at_stop => self.accept_event(driven, integ, t_end, Event::Piston, mode),
            Some(_) => {
                self.accept_step(driven, &*integ, mode)?;
                self.accept_event(driven, integ, t, Event::Piston, mode)
            }
            None => self.accept_step(driven, &*integ, mode),
        }
    }

    /// Event `index` at `te` inside the last step, after the waves of a blow under way (which
    /// may end first: then the release comes first, and the solver finds the event again).
    fn on_event(&mut self, driven: &Model, integ: &mut dyn Integrator, te: f64, event: Event, mode: &Cell<Mode>) -> Result<(), String> {
        if let Some(t_end) = self.advance_blow(driven, &*integ, te, &mode.get())? {
            return self.accept_event(driven, integ, t_end, Event::Piston, mode);
        }
        self.accept_event(driven, integ, te, event, mode)
    }

    /// Steps the waves of a blow under way up to `t` (inside the last step), with the oil's
    /// force on the piston there; the blow's end time if it ended on the way.
    fn advance_blow(&mut self, driven: &Model, integ: &dyn Integrator, t: f64, m: &Mode) -> Result<Option<f64>, String> {
        let Some(blow) = self.blow.as_mut() else { return Ok(None) };
        let mut ys = [0.0; N_STATES];
        integ.interpolate(t, &mut ys)?;
        let force = driven.evaluate(&m.at(t), &unscale(&ys)).piston.total;
        let keep_going = &mut self.keep_going;
        blow.advance_to(t, force, &mut |tw| keep_going.as_mut().map_or(Ok(()), |k| k(tw)))
    }

    /// Event `index` was found at `te` inside the last step: moves the solver back to it,
    /// applies the event and restarts the method from the new state and mode.
    pub(crate) fn accept_event(&mut self, driven: &Model, integ: &mut dyn Integrator, te: f64, event: Event, mode: &Cell<Mode>) -> Result<(), String> {
        let m = mode.get();
        self.sample(integ, te, &m)?;
        integ.move_back_to(te)?;
        integ.state(&mut self.ys);
        let mut y = unscale(&self.ys);
        self.keep_books(driven, te, &m, &y);
        let new_mode = handle_event(driven, self, te, event, m.at(te), &mut y).at(te);
        mode.set(new_mode);
        let ys = scale(&y);
        // the power terms jump with the state and mode: a new smooth piece
        self.energy.restart(te, driven.powers(&new_mode, &y));
        let mut dydt = [0.0; N_STATES];
        driven.rhs_scaled(&new_mode, &ys, &mut dydt);
        integ.restart_with(&ys, &dydt);
        Ok(())
    }
}

/// The run failed where the solver is: its time and state, and why.
pub(crate) fn failure(integ: &dyn Integrator, reason: String) -> SimulationError {
    let mut ys = [0.0; N_STATES];
    integ.state(&mut ys);
    SimulationError { time_s: integ.t(), state: unscale(&ys).to_vec(), reason }
}
