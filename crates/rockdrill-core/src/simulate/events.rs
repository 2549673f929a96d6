//! The events: what an impact, a release, a lift-off and the ideal valve's switch do to the
//! state and the mode, and what they tell the recorder.

use super::{BlowGauge, CycleState, Run};
use crate::metrics::WaveBlow;
use crate::model::{Event, Mode, Model, PistonMode, ValveMode, LIFT_THRESHOLD_N, N_STATES, V, W, X, Y};
use crate::wave::CoupledBlow;

/// Applies `event` of `mode` at `t` to the SI state `y`; returns the next mode.
pub(super) fn handle_event(model: &Model, run: &mut Run, t: f64, event: Event, mode: Mode, y: &mut [f64; N_STATES]) -> Mode {
    match event {
        Event::IdealValve => {
            // the ideal valve reaches the impact position
            y[Y] = model.valve.stroke;
            y[W] = 0.0;
            Mode { valve: ValveMode::IdealImpact, ..mode }
        }
        Event::Piston => {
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
    }
}

fn piston_event(model: &Model, run: &mut Run, t: f64, mode: Mode, y: &mut [f64; N_STATES]) -> PistonMode {
    let rest_or_lift = |y: &[f64; N_STATES]| if model.lift_force(y) > LIFT_THRESHOLD_N { PistonMode::Free } else { PistonMode::Resting };
    match mode.piston {
        PistonMode::Free => {
            let v_i = (-y[V]).max(0.0);
            let snap = run.snapshot(t, &mode, y);
            let before = *y;
            y[X] = 0.0;
            y[V] = 0.0;
            run.rec.on_impact(t, v_i, snap);
            if run.rec.impacts.last().is_some_and(|i| i.primary) {
                run.cycle = Some(CycleState::at_primary_impact(model, &before, mode.valve));
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;
    use crate::simulate::Options;

    /// The drill's state at the start, the piston moving forward at `v` m/s at the impact plane.
    fn striking(model: &Model, v: f64) -> [f64; N_STATES] {
        let mut y = model.initial_state();
        y[X] = -1e-9;
        y[V] = -v;
        y
    }

    fn free(valve: ValveMode) -> Mode {
        Mode { piston: PistonMode::Free, valve }
    }

    #[test]
    fn event_functions_are_indexed_by_event() {
        assert_eq!(Event::from_index(0), Some(Event::Piston));
        assert_eq!(Event::from_index(1), Some(Event::IdealValve));
        assert_eq!(Event::from_index(2), None);
        let model = Model::new(&test_drill()).unwrap();
        let mut ys = crate::model::scale(&model.initial_state());
        // a free piston 1 mm past the impact plane: the piston's function is negative; the
        // ideal valve's is positive while the piston is below the return signal
        ys[X] = -1.0;
        let g = model.event_functions(&free(ValveMode::IdealReturn), 0.0, &ys);
        assert!(g[Event::Piston as usize] < 0.0 && g[Event::IdealValve as usize] > 0.0, "{g:?}");
        // the dynamic valve has no event of its own
        assert_eq!(model.event_functions(&free(ValveMode::Dynamic), 0.0, &ys)[Event::IdealValve as usize], 1.0);
    }

    #[test]
    fn a_wave_impact_hands_the_piston_to_the_waves() {
        let model = Model::new(&test_drill()).unwrap();
        let options = Options::default();
        let mut y = striking(&model, 6.0);
        let mut run = Run::new(&model, &options, &free(ValveMode::Dynamic), &y);
        let next = handle_event(&model, &mut run, 0.01, Event::Piston, free(ValveMode::Dynamic), &mut y);
        // the oil sees the piston go on forward (rearward positive) at its impact velocity at first
        assert!(matches!(next.piston, PistonMode::Contact { t0, v0, .. } if t0 == 0.01 && v0 == -6.0), "{next:?}");
        assert_eq!(next.valve, ValveMode::Dynamic);
        assert!(run.blow.is_some());
        assert_eq!((y[X], y[V]), (0.0, 0.0));
        let impact = run.rec.impacts.last().unwrap();
        assert_eq!((impact.time_s, impact.velocity_m_s), (0.01, 6.0));
        // the impact's kinetic energy is held by the blow until the waves release the piston
        assert!((run.rec.held_energy - 0.5 * model.piston.mass * 36.0).abs() < 1e-9);
    }

    #[test]
    fn a_restitution_impact_holds_the_piston_then_returns_it() {
        let mut p = test_drill();
        p.contact_model = 1.0;
        let model = Model::new(&p).unwrap();
        let options = Options::default();
        let mut y = striking(&model, 6.0);
        let mut run = Run::new(&model, &options, &free(ValveMode::Dynamic), &y);
        let held = handle_event(&model, &mut run, 0.01, Event::Piston, free(ValveMode::Dynamic), &mut y);
        let e = model.impact.rebound_coefficient;
        let PistonMode::Held { release_time, rebound_velocity } = held.piston else { panic!("{held:?}") };
        assert!((release_time - (0.01 + model.impact.hold_time)).abs() < 1e-15);
        assert!((rebound_velocity - e * 6.0).abs() < 1e-12);
        assert!(run.blow.is_none());
        // the end of the hold (the same event function) gives the piston its rebound
        let released = handle_event(&model, &mut run, release_time, Event::Piston, held, &mut y);
        assert_eq!(released.piston, PistonMode::Free);
        assert_eq!((y[X], y[V]), (0.0, e * 6.0));
    }

    #[test]
    fn a_piston_too_slow_to_bounce_stays_on_the_shank_or_lifts() {
        let model = Model::new(&test_drill()).unwrap();
        let options = Options::default();
        let mut y = striking(&model, 0.5 * model.impact.min_bounce_velocity);
        let mut run = Run::new(&model, &options, &free(ValveMode::Dynamic), &y);
        let next = handle_event(&model, &mut run, 0.01, Event::Piston, free(ValveMode::Dynamic), &mut y);
        let expected = if model.lift_force(&y) > LIFT_THRESHOLD_N { PistonMode::Free } else { PistonMode::Resting };
        assert_eq!(next.piston, expected);
        assert!(run.blow.is_none());
        assert_eq!(run.rec.impacts.last().unwrap().rebound_velocity_m_s, 0.0);
        // lift-off from rest frees it where it lies
        let lifted = handle_event(&model, &mut run, 0.02, Event::Piston, Mode { piston: PistonMode::Resting, ..next }, &mut y);
        assert_eq!(lifted.piston, PistonMode::Free);
        assert_eq!((y[X], y[V]), (0.0, 0.0));
    }

    #[test]
    fn the_ideal_valve_switches_at_its_event_and_resets_at_impact() {
        let model = Model::new(&test_drill()).unwrap();
        let options = Options { ideal_valve: true, ..Options::default() };
        let mut y = model.initial_state();
        y[X] = model.params.return_signal_position_m;
        y[W] = 0.3;
        let mut run = Run::new(&model, &options, &free(ValveMode::IdealReturn), &y);
        let switched = handle_event(&model, &mut run, 0.005, Event::IdealValve, free(ValveMode::IdealReturn), &mut y);
        assert_eq!(switched, free(ValveMode::IdealImpact));
        assert_eq!((y[Y], y[W]), (model.valve.stroke, 0.0));
        assert!(run.rec.impacts.is_empty());
        // at the impact the spool is put back at its return position
        y[X] = -1e-9;
        y[V] = -6.0;
        let after = handle_event(&model, &mut run, 0.01, Event::Piston, switched, &mut y);
        assert_eq!(after.valve, ValveMode::IdealReturn);
        assert_eq!((y[Y], y[W]), (0.0, 0.0));
        assert_eq!(run.rec.impacts.len(), 1);
    }
}
