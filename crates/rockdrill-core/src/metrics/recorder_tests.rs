//! The recorder on scripted trajectories (no solver): the piston rises past the return
//! signal and falls back through the stroke signal to an impact, the spool ramps across
//! its stroke a fixed time after each signal. Every expected number follows from the script.

use super::energy::Snapshot;
use super::{detect_steady, Recorder};
use crate::fluid::P_ATM;
use super::recorder::ARRIVAL_SHARE;
use crate::model::{Model, StoredEnergy, N_POWERS, N_STATES, PF, PR, PS, V, X, Y};
use crate::params::test_drill;

const DT: f64 = 10e-6;
/// Spool: starts moving this long after its signal and crosses its stroke in RAMP (so that
/// it is back at the return position before the impact).
const DELAY: f64 = 0.3e-3;
const RAMP: f64 = 0.8e-3;

/// An impact at `t` at `v_i` returning the piston at `v_b` (the recorder's impact API in one
/// place), as the restitution contact drives it: the last rebound released to the piston first.
fn impact(rec: &mut Recorder, t: f64, v_i: f64, v_b: f64) {
    rec.on_release();
    rec.on_impact(t, v_i, snapshot(t));
    rec.on_rebound(v_b, None, true);
}

fn snapshot(t: f64) -> Snapshot {
    let stored = StoredEnergy { piston_kinetic: 0.0, spool_kinetic: 0.0, accumulators: 0.0, line_kinetic: 0.0, stops: 0.0, gravity: 0.0 };
    Snapshot { time_s: t, integrals: [0.0; N_POWERS], stored, tool: 0.0, held: 0.0 }
}

/// The spool position (m) at time `t` of a ramp from `from` to `to` starting at `start`.
fn ramp(t: f64, start: f64, from: f64, to: f64) -> f64 {
    let s = ((t - start) / RAMP).clamp(0.0, 1.0);
    from + (to - from) * s
}

/// One cycle from `t0` of length `period`: x = amplitude sin(pi phase), front pressure
/// peaking at 0.3 of the cycle and pulled to vacuum (0 absolute) from 0.6 to 0.7 of it. A signal the piston does not reach opens at infinity: the
/// spool stays where it is.
fn cycle(rec: &mut Recorder, model: &Model, t0: f64, period: f64, amplitude: f64, peak_front: f64) {
    let (s_r, s_s, stroke) = (model.params.return_signal_position_m, model.params.stroke_signal_position_m, model.valve.stroke);
    let phase_at = |level: f64| (level < amplitude).then(|| (level / amplitude).asin() / std::f64::consts::PI);
    let rise = phase_at(s_r).map_or(f64::INFINITY, |p| t0 + period * p);
    let fall = phase_at(s_s).map_or(f64::INFINITY, |p| t0 + period * (1.0 - p));
    let n = (period / DT).round() as usize;
    for k in 1..=n {
        let t = t0 + k as f64 * DT;
        let phase = (t - t0) / period;
        let mut y = [0.0; N_STATES];
        let w = std::f64::consts::PI / period;
        y[X] = amplitude * (std::f64::consts::PI * phase).sin().max(0.0);
        y[V] = amplitude * w * (std::f64::consts::PI * phase).cos();
        // the spool goes to the impact position after the return signal, back after the stroke signal
        y[Y] = if t < fall + DELAY { ramp(t, rise + DELAY, 0.0, stroke) } else { ramp(t, fall + DELAY, stroke, 0.0) };
        y[PF] = if (0.6..0.7).contains(&phase) { -P_ATM } else { peak_front * (-((phase - 0.3) / 0.05).powi(2)).exp() };
        y[PR] = 1e6;
        y[PS] = 18e6;
        rec.on_sample(t, &y);
    }
}

/// Time from its signal to the scripted spool crossing `level` (m) of its stroke.
fn switching_time(level: f64, stroke: f64, rising: bool) -> f64 {
    let fraction = if rising { level / stroke } else { 1.0 - level / stroke };
    DELAY + fraction * RAMP
}

#[test]
fn primary_impacts_split_the_run_into_blows() {
    let model = Model::new(&test_drill()).unwrap();
    let mut rec = Recorder::new(&model);
    let (period, v_i, v_b) = (25e-3, 8.0, 1.5);
    rec.on_sample(0.0, &[0.0; N_STATES]);
    let mut t = 0.0;
    for _ in 0..5 {
        cycle(&mut rec, &model, t, period, 0.040, 30e6);
        t += period;
        impact(&mut rec, t, v_i, v_b);
    }
    let m = model.piston.mass;
    assert_eq!(rec.impacts.len(), 5);
    assert!(rec.impacts.iter().all(|i| i.primary));
    // the first impact only starts the first cycle: five impacts, four blows
    assert_eq!(rec.blows.len(), 4);
    assert_eq!(rec.snapshots.len(), 5);
    let (stroke, cushion) = (model.valve.stroke, model.valve.cushion_length);
    for (k, b) in rec.blows.iter().enumerate() {
        assert_eq!(b.index, k);
        assert!((b.time_s - (k + 2) as f64 * period).abs() < 1e-12);
        assert!((b.interval_s - period).abs() < 1e-12 && (b.frequency_Hz - 40.0).abs() < 1e-9);
        assert!((b.impact_energy_J - 0.5 * m * v_i * v_i).abs() < 1e-9);
        assert!((b.impact_power_W - 0.5 * m * v_i * v_i / period).abs() < 1e-6);
        assert!((b.stroke_m - 0.040).abs() < 1e-6, "{}", b.stroke_m);
        assert!((b.peak_front_pressure_Pa - 30e6).abs() < 1e3 && (b.front_peak_time_s - 0.3 * period).abs() < 2.0 * DT);
        // switching times: signal to 95 % of the spool's travel; to its entry into the cushion
        let want_return = switching_time(ARRIVAL_SHARE * stroke, stroke, true);
        let want_impact = switching_time((1.0 - ARRIVAL_SHARE) * stroke, stroke, false);
        assert!((b.valve_switch_return_s - want_return).abs() < 1e-7, "{} {want_return}", b.valve_switch_return_s);
        assert!((b.valve_switch_impact_s - want_impact).abs() < 1e-7, "{} {want_impact}", b.valve_switch_impact_s);
        let want_return = switching_time(stroke - cushion, stroke, true);
        let want_impact = switching_time(cushion, stroke, false);
        assert!((b.valve_cushion_return_s - want_return).abs() < 1e-7, "{} {want_return}", b.valve_cushion_return_s);
        assert!((b.valve_cushion_impact_s - want_impact).abs() < 1e-7, "{} {want_impact}", b.valve_cushion_impact_s);
        assert!(b.valve_cushion_return_s < b.valve_switch_return_s);
        assert_eq!((b.casing_strikes, b.casing_strike_velocity_m_s), (0, 0.0));
        assert_eq!(b.secondary_impacts, 0);
        // the front chamber at vacuum a tenth of the cycle (its entry and exit placed between
        // samples), the rear never
        assert!((b.front_vacuum_time_s - 0.1 * period).abs() < DT, "{}", b.front_vacuum_time_s);
        assert!(b.min_chamber_pressure_Pa == -P_ATM && b.rear_vacuum_time_s == 0.0);
    }
    // the tool received every impact's energy; the last rebound is held until release
    assert!((rec.tool_energy - 5.0 * 0.5 * m * (v_i * v_i - v_b * v_b)).abs() < 1e-9);
    assert!((rec.held_energy - 0.5 * m * v_b * v_b).abs() < 1e-12);
    rec.on_release();
    assert_eq!(rec.held_energy, 0.0);
    // identical cycles: all steady, period 1
    let s = detect_steady(&rec.blows, 5e-3, 3).unwrap();
    assert_eq!((s.first, s.count, s.period), (0, 4, 1));
}

#[test]
fn an_impact_before_the_return_signal_is_secondary() {
    let model = Model::new(&test_drill()).unwrap();
    let mut rec = Recorder::new(&model);
    let period = 25e-3;
    rec.on_sample(0.0, &[0.0; N_STATES]);
    cycle(&mut rec, &model, 0.0, period, 0.040, 30e6);
    impact(&mut rec, period, 8.0, 1.0);
    cycle(&mut rec, &model, period, period, 0.040, 30e6);
    impact(&mut rec, 2.0 * period, 8.0, 1.0);
    // a bounce of 5 mm: the piston never reaches the return signal again
    cycle(&mut rec, &model, 2.0 * period, 4e-3, 0.005, 0.0);
    impact(&mut rec, 2.0 * period + 4e-3, 2.0, 0.0);
    assert_eq!(rec.impacts.iter().map(|i| i.primary).collect::<Vec<_>>(), [true, true, false]);
    assert_eq!(rec.blows.len(), 1, "a secondary impact is no blow");
    let b = rec.blows[0];
    assert_eq!(b.secondary_impacts, 1);
    assert!((b.secondary_energy_J - 0.5 * model.piston.mass * 4.0).abs() < 1e-12);
    // the next full cycle is the next blow, its interval from the last primary impact
    let t = 2.0 * period + 4e-3;
    cycle(&mut rec, &model, t, period, 0.040, 30e6);
    impact(&mut rec, t + period, 8.0, 1.0);
    assert_eq!(rec.blows.len(), 2);
    assert!((rec.blows[1].interval_s - (period + 4e-3)).abs() < 1e-12);
}

#[test]
fn a_start_up_transient_is_left_out_of_the_steady_blows() {
    let model = Model::new(&test_drill()).unwrap();
    let mut rec = Recorder::new(&model);
    rec.on_sample(0.0, &[0.0; N_STATES]);
    let mut t = 0.0;
    // three start-up cycles, shorter and slower, then ten alike
    for k in 0..13 {
        let (period, v_i) = if k < 3 { (20e-3 + 1e-3 * k as f64, 6.0 + 0.5 * k as f64) } else { (25e-3, 8.0) };
        cycle(&mut rec, &model, t, period, 0.040, 30e6);
        t += period;
        impact(&mut rec, t, v_i, 1.0);
    }
    assert_eq!(rec.blows.len(), 12);
    let s = detect_steady(&rec.blows, 5e-3, 5).unwrap();
    // blow k is cycle k+1 (impact k to impact k+1): blows 0 and 1 are start-up cycles, 2-11 alike
    assert_eq!((s.first, s.count, s.period), (2, 10, 1));
}

#[test]
fn a_piston_past_its_maximum_stroke_strikes_the_casing() {
    let model = Model::new(&test_drill()).unwrap();
    let mut rec = Recorder::new(&model);
    let (period, amplitude) = (25e-3, 0.060);
    rec.on_sample(0.0, &[0.0; N_STATES]);
    let mut t = 0.0;
    for _ in 0..3 {
        cycle(&mut rec, &model, t, period, amplitude, 30e6);
        t += period;
        impact(&mut rec, t, 8.0, 1.0);
    }
    // the scripted piston passes S_max = 57 mm once a cycle, at the velocity of the sine there
    let s_max = model.piston.max_stroke;
    let phase = (s_max / amplitude).asin();
    let v = amplitude * std::f64::consts::PI / period * phase.cos();
    for b in &rec.blows {
        assert_eq!(b.casing_strikes, 1);
        assert!((b.casing_strike_velocity_m_s / v - 1.0).abs() < 1e-3, "{} vs {v}", b.casing_strike_velocity_m_s);
    }
}
