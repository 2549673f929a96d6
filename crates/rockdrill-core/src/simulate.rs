//! The driver: integrates the model, handles the impact events, samples the time series and
//! hands everything to the recorder; then finds the steady state and audits the energy.

use crate::error::{Error, SimulationError};
use crate::metrics::energy::{Audit, Snapshot};
use crate::metrics::quadrature::RunningIntegral;
use crate::metrics::{detect_steady, series, Blow, ImpactEvent, Recorder, Steady, WaveBlow};
use crate::model::{scale, unscale, Coordinate, Mode, Model, PistonMode, ValveMode, COORDINATES, LIFT_THRESHOLD_N, N_POWERS, N_STATES, V, VH, VL, W, X, Y};
use crate::params::Params;
use crate::solve::{with_integrator, Integrator, Method, SolverSettings, Stats, StepOutcome};
use crate::wave::gauge::Gauge;
use crate::wave::CoupledBlow;
use std::cell::Cell;
use std::time::Instant;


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
    /// Stop as soon as the steady state holds for `steady_min_blows` blows.
    pub stop_at_steady: bool,
    pub steady_tolerance: f64,
    pub steady_min_blows: usize,
    /// Replace the spool's dynamics by the constant-pressure theory's ideal valve (see
    /// [`ValveMode`]), for comparison with that theory.
    pub ideal_valve: bool,
    /// Keep the virtual strain gauge's trace of every wave blow ([`Outcome::gauges`]).
    pub record_gauge: bool,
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
            stop_at_steady: false,
            steady_tolerance: 5e-3,
            steady_min_blows: 8,
            ideal_valve: false,
            record_gauge: false,
        }
    }
}

/// Default accuracy, chosen by the convergence study (README "Accuracy").
pub const DEFAULT_RTOL: f64 = 1e-4;
pub const DEFAULT_ATOL: f64 = 1e-3;

impl Options {
    pub fn check(&self) -> Result<(), crate::error::ParamError> {
        use crate::error::ParamError as E;
        let bad = |n: &str, v: f64, r: &str| Err(E::new(n, v, r.to_string()));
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
        if !(self.steady_tolerance.is_finite() && self.steady_tolerance > 0.0 && self.steady_tolerance < 1.0) {
            return bad("steady_tolerance", self.steady_tolerance, "must be in (0, 1)");
        }
        if self.steady_min_blows < 2 {
            return bad("steady_min_blows", self.steady_min_blows as f64, "must be at least 2");
        }
        Ok(())
    }
}

/// Averages over the steady blows.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub steady: Option<Steady>,
    /// Blows averaged (the steady ones, or the last few if no steady state was found).
    pub averaged: usize,
    pub impact_velocity_m_s: f64,
    pub impact_energy_J: f64,
    pub frequency_Hz: f64,
    pub impact_power_W: f64,
    pub stroke_m: f64,
    pub rebound_velocity_m_s: f64,
    pub peak_front_pressure_Pa: f64,
    pub peak_rear_pressure_Pa: f64,
    pub peak_signal_pressure_Pa: f64,
    pub mean_supply_pressure_Pa: f64,
    pub hydraulic_input_power_W: f64,
    pub efficiency: f64,
    pub valve_switch_impact_s: f64,
    pub valve_switch_return_s: f64,
    pub peak_hp_line_flow_m3_s: f64,
    pub front_peak_time_s: f64,
    pub rear_peak_time_s: f64,
    pub secondary_impacts_per_blow: f64,
    /// The waves' results averaged over the blows (NaN with the restitution contact).
    pub wave: WaveBlow,
}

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
    /// Row-major: one row per time, in the order of `columns`.
    pub values: Vec<f64>,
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
    pub wall_time_s: f64,
    pub rhs_evaluations: usize,
    pub warnings: Vec<String>,
}

/// A run between solver steps: the recorder, the time series and the power integrals. The
/// driver below and the co-simulation stepper ([`crate::stepper`]) both advance one.
pub(crate) struct Run<'m> {
    pub(crate) model: &'m Model,
    options: &'m Options,
    pub(crate) rec: Recorder<'m>,
    series: Option<Series>,
    next_output: f64,
    /// The scaled state after the last accepted step or event.
    pub(crate) ys: [f64; N_STATES],
    /// Integrals of the power terms (J).
    pub(crate) energy: RunningIntegral<N_POWERS>,
    /// The wave blow under way, if any.
    blow: Option<CoupledBlow<'m>>,
    gauges: Vec<BlowGauge>,
}

/// The discrete state a run starts in.
pub(crate) fn initial_mode(model: &Model, options: &Options, y0: &[f64; N_STATES]) -> Mode {
    let piston = if model.lift_force(y0) > LIFT_THRESHOLD_N { PistonMode::Free } else { PistonMode::Resting };
    let valve = if options.ideal_valve { ValveMode::IdealReturn } else { ValveMode::Dynamic };
    Mode { piston, valve }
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

impl<'m> Run<'m> {
    /// A run of `model` from the SI state `y0` in `mode` at t = 0.
    pub(crate) fn new(model: &'m Model, options: &'m Options, mode: &Mode, y0: &[f64; N_STATES]) -> Self {
        let mut run = Run {
            model,
            options,
            rec: Recorder::new(model),
            series: options.output_interval_s.map(|_| Series { time_s: Vec::new(), columns: series::columns(), values: Vec::new() }),
            next_output: 0.0,
            ys: scale(y0),
            energy: RunningIntegral::new(0.0, model.powers(mode, y0)),
            blow: None,
            gauges: Vec::new(),
        };
        run.rec.on_sample(0.0, y0);
        run
    }

    fn snapshot(&self, t: f64, mode: &Mode, y: &[f64; N_STATES]) -> Snapshot {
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
            series.values.extend(series::row(self.model, &mode.at(t), &unscale(&buf)));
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

    /// The solver accepted a step: the waves of a blow under way are stepped up to it, and if
    /// the blow ended on the way the piston is released there instead; at the solver's stop
    /// time (`at_stop`), which the solver must not be moved back from, at its end.
    pub(crate) fn on_step(&mut self, driven: &Model, integ: &mut dyn Integrator, mode: &Cell<Mode>, at_stop: bool) -> Result<(), String> {
        let t = integ.t();
        match self.advance_blow(driven, &*integ, t, &mode.get())? {
            Some(t_end) if !at_stop => self.accept_event(driven, integ, t_end, PISTON_EVENT, mode),
            Some(_) => {
                self.accept_step(driven, &*integ, mode)?;
                self.accept_event(driven, integ, t, PISTON_EVENT, mode)
            }
            None => self.accept_step(driven, &*integ, mode),
        }
    }

    /// Event `index` at `te` inside the last step, after the waves of a blow under way (which
    /// may end first: then the release comes first, and the solver finds the event again).
    pub(crate) fn on_event(&mut self, driven: &Model, integ: &mut dyn Integrator, te: f64, index: usize, mode: &Cell<Mode>) -> Result<(), String> {
        if let Some(t_end) = self.advance_blow(driven, &*integ, te, &mode.get())? {
            return self.accept_event(driven, integ, t_end, PISTON_EVENT, mode);
        }
        self.accept_event(driven, integ, te, index, mode)
    }

    /// Steps the waves of a blow under way up to `t` (inside the last step), with the oil's
    /// force on the piston there; the blow's end time if it ended on the way.
    fn advance_blow(&mut self, driven: &Model, integ: &dyn Integrator, t: f64, m: &Mode) -> Result<Option<f64>, String> {
        let Some(blow) = self.blow.as_mut() else { return Ok(None) };
        let mut ys = [0.0; N_STATES];
        integ.interpolate(t, &mut ys)?;
        let force = driven.evaluate(&m.at(t), &unscale(&ys)).piston.total;
        Ok(blow.advance_to(t, force))
    }

    /// Event `index` was found at `te` inside the last step: moves the solver back to it,
    /// applies the event and restarts the method from the new state and mode.
    pub(crate) fn accept_event(&mut self, driven: &Model, integ: &mut dyn Integrator, te: f64, index: usize, mode: &Cell<Mode>) -> Result<(), String> {
        let m = mode.get();
        self.sample(integ, te, &m)?;
        integ.move_back_to(te)?;
        integ.state(&mut self.ys);
        let mut y = unscale(&self.ys);
        self.keep_books(driven, te, &m, &y);
        let new_mode = handle_event(driven, self, te, index, m.at(te), &mut y).at(te);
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
    let y0 = model.initial_state();
    let initial_mode = initial_mode(&model, options, &y0);
    let mode = Cell::new(initial_mode);
    let settings = solver_settings(&model, options);
    let mut run = Run::new(&model, options, &initial_mode, &y0);
    let start_snapshot = run.snapshot(0.0, &initial_mode, &y0);

    let result = with_integrator(&model, &mode, &scale(&y0), options.duration_s, &settings, |integ| -> Result<(), SimulationError> {
        let fail = |integ: &dyn Integrator, reason: String| {
            let mut ys = [0.0; N_STATES];
            integ.state(&mut ys);
            SimulationError { time_s: integ.t(), state: unscale(&ys).to_vec(), reason }
        };
        let mut n = 0usize;
        let mut blows_checked = 0usize;
        loop {
            n += 1;
            if n.is_multiple_of(256) && started.elapsed().as_secs_f64() > options.max_wall_time_s {
                return Err(fail(integ, format!("wall-time limit of {} s reached", options.max_wall_time_s)));
            }
            if n.is_multiple_of(PROGRESS_EVERY) && !progress(integ.t()) {
                return Err(fail(integ, "interrupted".into()));
            }
            let outcome = integ.step().map_err(|e| fail(integ, format!("solver failed: {e}")))?;
            match outcome {
                StepOutcome::Step | StepOutcome::Done => {
                    run.on_step(&model, integ, &mode, outcome == StepOutcome::Done).map_err(|e| fail(integ, e))?;
                    if outcome == StepOutcome::Done {
                        return Ok(());
                    }
                    if options.stop_at_steady && run.rec.blows.len() > blows_checked {
                        blows_checked = run.rec.blows.len();
                        if detect_steady(&run.rec.blows, options.steady_tolerance, options.steady_min_blows).is_some() {
                            return Ok(());
                        }
                    }
                }
                StepOutcome::Event(te, index) => {
                    run.on_event(&model, integ, te, index, &mode).map_err(|e| fail(integ, e))?;
                }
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
    let steady = detect_steady(&rec.blows, options.steady_tolerance, options.steady_min_blows);
    let (first, count) = match steady {
        Some(s) => (s.first, s.count),
        None => {
            warnings.push(format!(
                "no periodic steady state within {:.3} s ({} blows): the summary averages the last blows, which may still be changing",
                end_time, rec.blows.len()
            ));
            let k = rec.blows.len().min(options.steady_min_blows);
            (rec.blows.len() - k, k)
        }
    };
    // blow k ends at primary impact k+1; the window starts at primary impact `first`
    let audit_steady = if count > 0 { Some(Audit::between(&rec.snapshots[first], &rec.snapshots[first + count])) } else { None };
    let summary = summarise(&model, &rec.blows[first..first + count], steady, audit_steady.as_ref());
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
        wall_time_s,
        rhs_evaluations,
        warnings,
    })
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

/// Index of the piston's event function (impact, release, lift-off) and of the ideal valve's.
const PISTON_EVENT: usize = 0;
const IDEAL_VALVE_EVENT: usize = 1;

/// Applies event `index` of `mode` at `t` to the SI state `y`; returns the next mode.
fn handle_event(model: &Model, run: &mut Run, t: f64, index: usize, mode: Mode, y: &mut [f64; N_STATES]) -> Mode {
    if index == IDEAL_VALVE_EVENT {
        // the ideal valve reaches the impact position
        y[Y] = model.valve.stroke;
        y[W] = 0.0;
        return Mode { valve: ValveMode::IdealImpact, ..mode };
    }
    let valve = if mode.valve == ValveMode::Dynamic {
        ValveMode::Dynamic
    } else if matches!(mode.piston, PistonMode::Free) {
        // ... and back to the return position at impact
        y[Y] = 0.0;
        y[W] = 0.0;
        ValveMode::IdealReturn
    } else {
        mode.valve
    };
    Mode { piston: piston_event(model, run, t, mode, y), valve }
}

fn piston_event(model: &Model, run: &mut Run, t: f64, mode: Mode, y: &mut [f64; N_STATES]) -> PistonMode {
    let rest_or_lift = |y: &[f64; N_STATES]| if model.lift_force(y) > LIFT_THRESHOLD_N { PistonMode::Free } else { PistonMode::Resting };
    match mode.piston {
        PistonMode::Free => {
            let v_i = (-y[V]).max(0.0);
            let snap = run.snapshot(t, &mode, y);
            y[X] = 0.0;
            y[V] = 0.0;
            run.rec.on_impact(t, v_i, snap);
            if v_i < model.impact.min_bounce_velocity {
                run.rec.on_rebound(0.0, None, false);
                rest_or_lift(y)
            } else if let Some(steel) = run.model.steel.as_ref() {
                // the waves take the blow; the oil keeps pushing on the piston's rear face
                let piston = CoupledBlow::first_motion(t, v_i);
                let oil_force = model.evaluate(&Mode { piston, ..mode }, y).piston.total;
                run.blow = Some(CoupledBlow::new(steel, v_i, t, y[X], oil_force, run.options.record_gauge));
                piston
            } else {
                let v_b = model.impact.rebound_coefficient * v_i;
                run.rec.on_rebound(v_b, None, true);
                PistonMode::Held { release_time: t + model.impact.hold_time, rebound_velocity: v_b }
            }
        }
        PistonMode::Contact { .. } => {
            let Some(blow) = run.blow.take() else { return rest_or_lift(y) };
            release_from_waves(blow, run, y).unwrap_or_else(|| rest_or_lift(y))
        }
        PistonMode::Held { rebound_velocity, .. } => {
            run.rec.on_release();
            y[X] = 0.0;
            if rebound_velocity > 0.0 {
                y[V] = rebound_velocity;
                PistonMode::Free
            } else {
                y[V] = 0.0;
                rest_or_lift(y)
            }
        }
        PistonMode::Resting => {
            y[X] = 0.0;
            y[V] = 0.0;
            PistonMode::Free
        }
    }
}

/// The waves are done with a blow: the piston's momentum goes back to the rigid body where the
/// oil has it (behind the impact plane), the blow's results to the recorder. Returns the
/// piston's mode if it flies off, None if it stays on the shank.
fn release_from_waves(blow: CoupledBlow, run: &mut Run, y: &mut [f64; N_STATES]) -> Option<PistonMode> {
    let separated = blow.run.finished == Some(true);
    let v_b = -blow.run.piston_velocity_m_s;
    let impact_time_s = blow.start_s;
    let (hydraulic_work_J, coupling_error_J) = (blow.oil_work_J, blow.coupling_error_J());
    let o = blow.outcome();
    let wave = WaveBlow {
        energy_to_rock_J: o.energy_to_rock_J,
        transfer_efficiency: o.transfer_efficiency,
        transfer_efficiency_with_rebound: o.transfer_efficiency_with_rebound,
        penetration_m: o.penetration_m,
        peak_shank_stress_Pa: o.peak_shank_stress_Pa,
        contact_time_s: o.contact_time_s,
        hydraulic_work_J,
        coupling_error_J,
    };
    let flies = separated && v_b > 0.0;
    run.rec.on_rebound(if flies { v_b } else { 0.0 }, Some(wave), false);
    if run.options.record_gauge {
        let primary = run.rec.impacts.last().is_some_and(|i| i.primary);
        run.gauges.push(BlowGauge { impact_time_s, primary, gauge: o.gauge });
    }
    if flies {
        // the oil's piston follows the waves' to within microns: off the event surface
        y[X] = y[X].max(0.0);
        y[V] = v_b;
        Some(PistonMode::Free)
    } else {
        y[X] = 0.0;
        y[V] = 0.0;
        None
    }
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.filter(|v| v.is_finite()).fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

fn summarise(model: &Model, blows: &[Blow], steady: Option<Steady>, audit: Option<&Audit>) -> Summary {
    let m = |f: fn(&Blow) -> f64| mean(blows.iter().map(f));
    let energy = m(|b| b.impact_energy_J);
    let interval = m(|b| b.interval_s);
    let (input_power, mean_ps) = match audit {
        Some(a) if a.end_s > a.start_s => {
            let p = a.input_J / (a.end_s - a.start_s);
            (p, p / model.params.pump_flow_m3_s)
        }
        _ => (f64::NAN, f64::NAN),
    };
    let power = energy / interval;
    Summary {
        steady,
        averaged: blows.len(),
        impact_velocity_m_s: m(|b| b.impact_velocity_m_s),
        impact_energy_J: energy,
        frequency_Hz: 1.0 / interval,
        impact_power_W: power,
        stroke_m: m(|b| b.stroke_m),
        rebound_velocity_m_s: m(|b| b.rebound_velocity_m_s),
        peak_front_pressure_Pa: m(|b| b.peak_front_pressure_Pa),
        peak_rear_pressure_Pa: m(|b| b.peak_rear_pressure_Pa),
        peak_signal_pressure_Pa: m(|b| b.peak_return_signal_pressure_Pa),
        mean_supply_pressure_Pa: mean_ps,
        hydraulic_input_power_W: input_power,
        efficiency: power / input_power,
        valve_switch_impact_s: m(|b| b.valve_switch_impact_s),
        valve_switch_return_s: m(|b| b.valve_switch_return_s),
        peak_hp_line_flow_m3_s: m(|b| b.peak_hp_line_flow_m3_s),
        front_peak_time_s: m(|b| b.front_peak_time_s),
        rear_peak_time_s: m(|b| b.rear_peak_time_s),
        secondary_impacts_per_blow: m(|b| b.secondary_impacts as f64),
        wave: WaveBlow {
            energy_to_rock_J: m(|b| b.wave.energy_to_rock_J),
            transfer_efficiency: m(|b| b.wave.transfer_efficiency),
            transfer_efficiency_with_rebound: m(|b| b.wave.transfer_efficiency_with_rebound),
            penetration_m: m(|b| b.wave.penetration_m),
            peak_shank_stress_Pa: m(|b| b.wave.peak_shank_stress_Pa),
            contact_time_s: m(|b| b.wave.contact_time_s),
            hydraulic_work_J: m(|b| b.wave.hydraulic_work_J),
            coupling_error_J: m(|b| b.wave.coupling_error_J),
        },
    }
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
            let w = &b.wave;
            // the rebound comes out of the waves: the stepped piston on the 50 mm shank returns
            // about half its velocity (the restitution closed form says 0.20)
            let e = b.rebound_velocity_m_s / b.impact_velocity_m_s;
            assert!(e > 0.3 && e < 0.7, "rebound ratio {e}");
            assert!(w.energy_to_rock_J > 0.2 * b.impact_energy_J && w.energy_to_rock_J < b.impact_energy_J, "{w:?}");
            assert!(w.penetration_m > 0.0 && w.contact_time_s > 0.0 && w.peak_shank_stress_Pa > 1e8, "{w:?}");
            // the oil's piston follows the waves': both sides see the same work to 0.2 %
            assert!(w.coupling_error_J.abs() < 2e-3 * b.impact_energy_J, "{w:?}");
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
        assert!(b.wave.hydraulic_work_J.abs() > 1e-3 * b.impact_energy_J);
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
            assert!(b.wave.energy_to_rock_J.is_nan());
        }
        assert!(o.summary.wave.energy_to_rock_J.is_nan());
    }

    #[test]
    fn gauge_traces_are_kept_when_asked() {
        let p = test_drill();
        let o = simulate(&p, &Options { duration_s: 0.15, record_gauge: true, ..Options::default() }).unwrap();
        let primary = o.impacts.iter().filter(|i| i.primary).count();
        assert!(o.gauges.iter().filter(|g| g.primary).count() >= primary - 1);
        let g = &o.gauges.last().unwrap().gauge;
        // the incident wave carries at least the energy that reached the rock
        assert!(g.incident_energy_J() > o.blows.last().unwrap().wave.energy_to_rock_J);
        assert!(run(&p, 0.15).gauges.is_empty());
    }
}
