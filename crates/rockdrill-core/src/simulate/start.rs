//! Where a run starts: the drill at rest at its initial state, or a cycle state another run
//! took at a defined phase of its cycle (a study starts a design from the converged cycle of a
//! design near it, which saves most of the start-up transient).

use super::events::handle_event;
use super::{Options, Run};
use crate::error::ParamError;
use crate::model::{Event, Mode, Model, PistonMode, ValveMode, LIFT_THRESHOLD_N, N_STATES, STATE_NAMES, V, VH, VL, X, Y};

/// The point of the cycle a [`CycleState`] is taken at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// At a primary impact, before it is applied: the piston at the impact plane, moving
    /// forward. A run started there strikes that blow at t = 0; its first blow cycle ends at
    /// the next primary impact.
    PrimaryImpact,
}

impl Phase {
    pub const NAMES: [&'static str; 1] = ["primary_impact"];

    pub fn name(self) -> &'static str {
        match self {
            Phase::PrimaryImpact => "primary_impact",
        }
    }

    pub fn parse(name: &str) -> Option<Phase> {
        (name == "primary_impact").then_some(Phase::PrimaryImpact)
    }
}

/// The drill's continuous state (SI, by name) and its valve's discrete mode at a phase of the
/// cycle. The states carry their names, so that a snapshot taken before the model's state
/// vector changed is refused rather than misread. The accumulators' oil-side pressures are
/// kept beside their oil volumes: a drill with another accumulator (precharge, size) starts
/// with the oil its own accumulators hold at those pressures, so that the supply and return
/// nodes start where they were, not with a pressure step the accumulators take dozens of
/// blows to even out.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleState {
    pub phase: Phase,
    pub names: Vec<String>,
    pub values: Vec<f64>,
    pub valve: ValveMode,
    /// Oil-side pressure of the HP and LP accumulators (Pa, gauge).
    pub accumulator_pressures_Pa: [f64; 2],
}

impl CycleState {
    /// The state `y` of `model` at a primary impact (before it is applied), valve in `valve`.
    pub(crate) fn at_primary_impact(model: &Model, y: &[f64; N_STATES], valve: ValveMode) -> Self {
        CycleState {
            phase: Phase::PrimaryImpact,
            names: STATE_NAMES.iter().map(|s| s.to_string()).collect(),
            values: y.to_vec(),
            valve,
            accumulator_pressures_Pa: [model.hp.pressure(y[VH]), model.lp.pressure(y[VL])],
        }
    }

    /// The state vector and the mode a run of `model` with `options` starts in, or why this
    /// state cannot start one.
    fn checked(&self, model: &Model, options: &Options) -> Result<([f64; N_STATES], Mode), ParamError> {
        let bad = |value: f64, rule: String| Err(ParamError::new("start", value, rule));
        if self.names.len() != N_STATES || self.names.iter().zip(STATE_NAMES).any(|(a, b)| a != b) {
            return bad(self.names.len() as f64, format!("holds the states [{}]; this model's are [{}]", self.names.join(", "), STATE_NAMES.join(", ")));
        }
        if self.values.len() != N_STATES {
            return bad(self.values.len() as f64, format!("must hold {N_STATES} values, one per state"));
        }
        let mut y = [0.0; N_STATES];
        y.copy_from_slice(&self.values);
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return bad(y[i], format!("{} must be finite", STATE_NAMES[i]));
        }
        if let Some(p) = self.accumulator_pressures_Pa.iter().find(|p| !p.is_finite()) {
            return bad(*p, "accumulator pressures must be finite".into());
        }
        // this drill's accumulators at the snapshot's pressures, its spool within its travel
        y[VH] = model.hp.oil_at_pressure(self.accumulator_pressures_Pa[0]);
        y[VL] = model.lp.oil_at_pressure(self.accumulator_pressures_Pa[1]);
        y[Y] = y[Y].clamp(0.0, model.valve.stroke);
        // the phase: the piston at the impact plane (the event's 1 nm past it), striking
        if !(y[X] <= 1e-6 && y[X] >= -1e-6 && y[V] < 0.0) {
            return bad(y[V], format!("is not at a primary impact: piston at {} m moving at {} m/s (at the impact plane, moving forward)", y[X], y[V]));
        }
        if options.ideal_valve == (self.valve == ValveMode::Dynamic) {
            let run = if options.ideal_valve { "the ideal valve" } else { "the dynamic valve" };
            return bad(f64::NAN, format!("was taken with the other valve ({:?}); this run has {run}", self.valve));
        }
        let mode = Mode { piston: PistonMode::Free, valve: self.valve };
        if model.evaluate(&mode, &y).dydt.iter().any(|d| !d.is_finite()) {
            return bad(f64::NAN, "gives this drill a non-finite right-hand side (e.g. more oil in an accumulator than it holds)".into());
        }
        Ok((y, mode))
    }
}

/// The state and mode a run starts in: the given cycle state (checked against the drill),
/// or the drill at rest with the piston resting or lifting off.
pub(crate) fn initial(model: &Model, options: &Options) -> Result<([f64; N_STATES], Mode), ParamError> {
    if let Some(start) = &options.start {
        return start.checked(model, options);
    }
    let y0 = model.initial_state();
    let piston = if model.lift_force(&y0) > LIFT_THRESHOLD_N { PistonMode::Free } else { PistonMode::Resting };
    let valve = if options.ideal_valve { ValveMode::IdealReturn } else { ValveMode::Dynamic };
    Ok((y0, Mode { piston, valve }))
}

/// A run started from a cycle state strikes its blow at t = 0, before the first solver step
/// (as the driver does at an impact event): returns the state and mode the integrator starts
/// from. A run from rest starts as it is.
pub(crate) fn begin(model: &Model, run: &mut Run, options: &Options, y: &mut [f64; N_STATES], mode: Mode) -> Mode {
    match options.start.as_ref().map(|s| s.phase) {
        Some(Phase::PrimaryImpact) => {
            run.rec.assume_beyond_return_signal();
            let next = handle_event(model, run, 0.0, Event::Piston, mode, y).at(0.0);
            run.energy.restart(0.0, model.powers(&next, y));
            run.ys = crate::model::scale(y);
            next
        }
        None => mode,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;
    use crate::model::PS;
    use crate::params::test_drill;
    use crate::simulate::{simulate, Outcome};
    use crate::stepper::Stepper;

    fn run(p: &crate::params::Params, duration_s: f64, start: Option<CycleState>) -> Result<Outcome, Error> {
        simulate(p, &Options { duration_s, start, ..Options::default() })
    }

    fn refused(p: &crate::params::Params, start: CycleState) -> String {
        match run(p, 0.05, Some(start)) {
            Err(Error::Param(e)) => {
                assert_eq!(e.name, "start");
                e.rule
            }
            other => panic!("not refused: {other:?}"),
        }
    }

    #[test]
    fn a_run_from_its_own_cycle_state_is_on_its_limit_cycle_from_the_first_blow() {
        let p = test_drill();
        let from_rest = run(&p, 1.0, None).unwrap();
        let cycle = from_rest.cycle.clone().unwrap();
        assert_eq!(cycle.phase, Phase::PrimaryImpact);
        let tail = &from_rest.blows[from_rest.blows.len() - 8..];
        let v_limit = tail.iter().map(|b| b.impact_velocity_m_s).sum::<f64>() / 8.0;
        let warm = run(&p, 0.1, Some(cycle.clone())).unwrap();
        // the start strikes its blow at t = 0: a primary impact there, the first blow after it
        assert_eq!(warm.impacts[0].time_s, 0.0);
        assert!(warm.impacts[0].primary && (warm.impacts[0].velocity_m_s + cycle.values[V]).abs() < 1e-12);
        let first = &warm.blows[0];
        assert!((first.impact_velocity_m_s / v_limit - 1.0).abs() < 2e-3, "{} vs {v_limit}", first.impact_velocity_m_s);
        // from rest the first blows are far from it
        assert!((from_rest.blows[0].impact_velocity_m_s / v_limit - 1.0).abs() > 0.05);
        assert!(warm.audit_run.closure_error < 1e-3, "{:?}", warm.audit_run);
        // the co-simulation stepper starts there too
        let model = Model::new(&p).unwrap();
        let options = Options { duration_s: 1.0, start: Some(cycle), ..Options::default() };
        let mut s = Stepper::new(&model, &options).unwrap();
        s.step_to(0.1).unwrap();
        assert_eq!(s.blow_count(), warm.impacts.iter().filter(|i| i.primary).count());
    }

    #[test]
    fn another_drill_starts_with_its_own_accumulators_at_the_cycle_states_pressures() {
        let p = test_drill();
        let cycle = run(&p, 0.5, None).unwrap().cycle.unwrap();
        let mut q = p.clone();
        q.hp_precharge_Pa *= 1.2;
        let model = Model::new(&q).unwrap();
        let (y, mode) = cycle.checked(&model, &Options::default()).unwrap();
        assert_eq!(mode, Mode { piston: PistonMode::Free, valve: ValveMode::Dynamic });
        assert!((model.hp.pressure(y[VH]) - cycle.accumulator_pressures_Pa[0]).abs() < 1.0);
        assert!(y[VH] < cycle.values[VH], "a higher precharge holds less oil at the same pressure");
        assert_eq!(y[X], cycle.values[X]);
    }

    #[test]
    fn a_state_that_cannot_start_this_run_is_refused_by_name() {
        let p = test_drill();
        let cycle = run(&p, 0.3, None).unwrap().cycle.unwrap();
        let renamed = CycleState { names: cycle.names[1..].to_vec(), ..cycle.clone() };
        assert!(refused(&p, renamed).contains("this model's are"));
        let mut away = cycle.clone();
        away.values[X] = 0.02;
        assert!(refused(&p, away).contains("not at a primary impact"));
        let mut bad = cycle.clone();
        bad.values[PS] = f64::NAN;
        assert!(refused(&p, bad).contains("must be finite"));
        let e = match simulate(&p, &Options { duration_s: 0.05, ideal_valve: true, start: Some(cycle), ..Options::default() }) {
            Err(Error::Param(e)) => e.rule,
            other => panic!("{other:?}"),
        };
        assert!(e.contains("other valve"), "{e}");
    }

}
