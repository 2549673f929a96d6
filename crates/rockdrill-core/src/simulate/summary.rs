//! The steady blows' summary: which blows are averaged (the steady window, or the last blows
//! with a warning), and their means.

use super::{settled, Options};
use crate::metrics::energy::Audit;
use crate::metrics::{detect_steady, Blow, Steady};
use crate::model::Model;
use crate::outputs::outputs;

outputs! {
    /// Averages over the steady blows. `SUMMARY_METRICS` holds each metric's key in
    /// `rockdrill simulate --json` (display unit in the name), its units and meaning.
    #[derive(Debug, Clone, PartialEq)]
    pub struct Summary in SUMMARY_METRICS [ steady: Option<Steady>; averaged: usize; ] {
        impact_velocity_m_s: f64, "m/s" => "impact_velocity_m_s", "m/s" * 1.0, "{:.3f}", "impact velocity"; "Mean piston velocity at the primary impacts"
        impact_energy_J: f64, "J" => "impact_energy_J", "J" * 1.0, "{:.1f}", "impact energy"; "Mean kinetic energy of the piston at impact"
        frequency_Hz: f64, "Hz" => "frequency_Hz", "Hz" * 1.0, "{:.2f}", "frequency"; "Blow frequency: 1 / the mean interval"
        impact_power_W: f64, "W" => "impact_power_kW", "kW" * 1e-3, "{:.2f}", "impact power"; "Mean impact energy / mean interval"
        stroke_m: f64, "m" => "stroke_mm", "mm" * 1e3, "{:.2f}", "total stroke"; "Mean largest piston displacement of a cycle"
        rebound_velocity_m_s: f64, "m/s" => "rebound_velocity_m_s", "m/s" * 1.0, "{:.3f}", "rebound velocity"; "Mean piston velocity back from the shank"
        valve_switch_return_s: f64, "s" => "valve_switch_return_ms", "ms" * 1e3, "{:.2f}", "valve switch, return stroke"; "Mean time from the return signal opening to the spool's arrival at the impact position (95 % of its travel, as the paper's switching time)"
        valve_switch_impact_s: f64, "s" => "valve_switch_impact_ms", "ms" * 1e3, "{:.2f}", "valve switch, impact stroke"; "Mean time from the stroke signal opening to the spool's arrival at the return position (95 % of its travel)"
        valve_cushion_return_s: f64, "s" => "valve_cushion_return_ms", "ms" * 1e3, "{:.2f}", "valve to cushion, return stroke"; "Mean time from the return signal opening to the spool's entry into its end cushion (its free travel)"
        valve_cushion_impact_s: f64, "s" => "valve_cushion_impact_ms", "ms" * 1e3, "{:.2f}", "valve to cushion, impact stroke"; "Mean time from the stroke signal opening to the spool's entry into its end cushion"
        peak_front_pressure_Pa: f64, "Pa" => "peak_front_pressure_MPa", "MPa" * 1e-6, "{:.2f}", "peak front pressure"; "Mean of each cycle's highest front chamber pressure"
        peak_rear_pressure_Pa: f64, "Pa" => "peak_rear_pressure_MPa", "MPa" * 1e-6, "{:.2f}", "peak rear pressure"; "Mean of each cycle's highest rear chamber pressure"
        peak_return_signal_pressure_Pa: f64, "Pa" => "peak_signal_pressure_MPa", "MPa" * 1e-6, "{:.2f}", "peak signal pressure"; "Mean of each cycle's highest return signal pressure"
        mean_supply_pressure_Pa: f64, "Pa" => "mean_supply_pressure_MPa", "MPa" * 1e-6, "{:.2f}", "mean supply pressure"; "Hydraulic input power / pump flow over the averaged cycles"
        front_vacuum_fraction: f64, "" => "front_vacuum_fraction", "" * 1.0, "{:.1%}", "front chamber at vacuum"; "Share of the cycle the front chamber spends near vacuum (below 10 kPa absolute: cavitation), mean time / mean interval"
        rear_vacuum_fraction: f64, "" => "rear_vacuum_fraction", "" * 1.0, "{:.1%}", "rear chamber at vacuum"; "Share of the cycle the rear chamber spends near vacuum (below 10 kPa absolute: cavitation), mean time / mean interval"
        peak_hp_line_flow_m3_s: f64, "m^3/s" => "peak_hp_line_flow_L_min", "L/min" * 6e4, "{:.1f}", "peak HP line flow"; "Mean of each cycle's largest HP accumulator line flow"
        hydraulic_input_power_W: f64, "W" => "hydraulic_input_power_kW", "kW" * 1e-3, "{:.2f}", "hydraulic input power"; "Pump power (supply pressure x pump flow) over the averaged cycles"
        efficiency: f64, "" => "efficiency", "" * 1.0, "{:.1%}", "efficiency (impact/input)"; "Impact power / hydraulic input power"
        front_peak_time_s: f64, "s" => "front_peak_time_ms", "ms" * 1e3, "{:.2f}", "front pressure peak time"; "Mean time from a cycle's start (the previous impact) to its front pressure peak"
        rear_peak_time_s: f64, "s" => "rear_peak_time_ms", "ms" * 1e3, "{:.2f}", "rear pressure peak time"; "Mean time from a cycle's start (the previous impact) to its rear pressure peak"
        secondary_impacts_per_blow: f64, "" => "secondary_impacts_per_blow", "" * 1.0, "{:.2f}", "secondary impacts per blow"; "Mean number of secondary impacts after a blow"
        casing_strikes_per_blow: f64, "" => "casing_strikes_per_blow", "" * 1.0, "{:.2f}", "casing strikes per blow"; "Mean number of times a cycle's piston struck the casing (passed S_max)"
        casing_strike_velocity_m_s: f64, "m/s" => "casing_strike_velocity_m_s", "m/s" * 1.0, "{:.3f}", "casing strike velocity"; "Mean of each cycle's fastest casing strike (0 for a cycle without one)"
        energy_to_rock_J: f64, "J" => "energy_to_rock_J", "J" * 1.0, "{:.1f}", "energy to rock per blow"; "Mean work on the rock per blow (wave contact; NaN with restitution)"
        transfer_efficiency: f64, "" => "transfer_efficiency", "" * 1.0, "{:.1%}", "transfer efficiency (rock/impact)"; "Mean energy to rock / impact energy (Lundberg)"
        transfer_efficiency_with_rebound: f64, "" => "transfer_efficiency_with_rebound", "" * 1.0, "{:.1%}", "  with the rebound recovered"; "Mean (energy to rock + rebound kinetic energy) / impact energy (Lundberg)"
        penetration_m: f64, "m" => "penetration_mm", "mm" * 1e3, "{:.3f}", "penetration per blow"; "Mean permanent penetration of the bit per blow"
        peak_shank_stress_Pa: f64, "Pa" => "peak_shank_stress_MPa", "MPa" * 1e-6, "{:.0f}", "peak shank stress"; "Mean of each blow's largest compressive stress in the shank"
        contact_time_s: f64, "s" => "contact_time_ms", "ms" * 1e3, "{:.3f}", "contact time"; "Mean time the striking face carried force per blow"
        blow_hydraulic_work_J: f64, "J" => "blow_hydraulic_work_J", "J" * 1.0, "{:.2f}", "oil's work in the blow"; "Mean work of the oil on the piston during a blow"
        blow_coupling_error_J: f64, "J" => "blow_coupling_error_J", "J" * 1.0, "{:.3f}", "coupling error per blow"; "Mean of the waves' rear-face work minus the oil's work on the piston's centre of mass"
    }
}

/// The blows the summary averages: the steady state's (by the stop's rule if the run stopped
/// on it, else by the window's), or, when there is none, the last `steady_min_blows` with a
/// warning that says so.
pub(crate) struct Window {
    pub steady: Option<Steady>,
    pub first: usize,
    pub count: usize,
    pub warning: Option<String>,
}

pub(crate) fn window(blows: &[Blow], options: &Options, stopped_at_steady: bool, end_time_s: f64) -> Window {
    let steady = if stopped_at_steady {
        settled(blows, options.stop_tolerance, options.stop_min_blows, options.steady_tolerance)
    } else {
        detect_steady(blows, options.steady_tolerance, options.steady_min_blows)
    };
    match steady {
        Some(s) => Window { steady, first: s.first, count: s.count, warning: None },
        None => {
            let count = blows.len().min(options.steady_min_blows);
            let warning = format!(
                "no periodic steady state within {:.3} s ({} blows): the summary averages the last blows, which may still be changing",
                end_time_s, blows.len()
            );
            Window { steady, first: blows.len() - count, count, warning: Some(warning) }
        }
    }
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = values.filter(|v| v.is_finite()).fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { f64::NAN } else { s / n as f64 }
}

pub(crate) fn summarise(model: &Model, blows: &[Blow], steady: Option<Steady>, audit: Option<&Audit>) -> Summary {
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
        peak_return_signal_pressure_Pa: m(|b| b.peak_return_signal_pressure_Pa),
        mean_supply_pressure_Pa: mean_ps,
        hydraulic_input_power_W: input_power,
        efficiency: power / input_power,
        valve_switch_impact_s: m(|b| b.valve_switch_impact_s),
        valve_switch_return_s: m(|b| b.valve_switch_return_s),
        valve_cushion_impact_s: m(|b| b.valve_cushion_impact_s),
        valve_cushion_return_s: m(|b| b.valve_cushion_return_s),
        peak_hp_line_flow_m3_s: m(|b| b.peak_hp_line_flow_m3_s),
        front_vacuum_fraction: m(|b| b.front_vacuum_time_s) / interval,
        rear_vacuum_fraction: m(|b| b.rear_vacuum_time_s) / interval,
        front_peak_time_s: m(|b| b.front_peak_time_s),
        rear_peak_time_s: m(|b| b.rear_peak_time_s),
        secondary_impacts_per_blow: m(|b| b.secondary_impacts as f64),
        casing_strikes_per_blow: m(|b| b.casing_strikes as f64),
        casing_strike_velocity_m_s: m(|b| b.casing_strike_velocity_m_s),
        energy_to_rock_J: m(|b| b.energy_to_rock_J),
        transfer_efficiency: m(|b| b.transfer_efficiency),
        transfer_efficiency_with_rebound: m(|b| b.transfer_efficiency_with_rebound),
        penetration_m: m(|b| b.penetration_m),
        peak_shank_stress_Pa: m(|b| b.peak_shank_stress_Pa),
        contact_time_s: m(|b| b.contact_time_s),
        blow_hydraulic_work_J: m(|b| b.blow_hydraulic_work_J),
        blow_coupling_error_J: m(|b| b.blow_coupling_error_J),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::test_drill;

    fn blow(index: usize, v_i: f64, interval_s: f64) -> Blow {
        Blow::example(index, v_i, interval_s)
    }

    fn audit(start_s: f64, end_s: f64, input_J: f64) -> Audit {
        Audit { start_s, end_s, input_J, tool_J: 0.0, losses: vec![], storage: vec![], residual_J: 0.0, closure_error: 0.0 }
    }

    #[test]
    fn power_is_the_mean_energy_over_the_mean_interval_not_the_mean_of_the_powers() {
        let model = Model::new(&test_drill()).unwrap();
        // two unlike blows: 36 J in 20 ms and 64 J in 30 ms
        let blows = [blow(0, 6.0, 0.020), blow(1, 8.0, 0.030)];
        let s = summarise(&model, &blows, None, None);
        assert_eq!(s.averaged, 2);
        assert!((s.impact_energy_J - 50.0).abs() < 1e-12);
        assert!((s.impact_power_W - 50.0 / 0.025).abs() < 1e-9, "{}", s.impact_power_W);
        // the mean of the blows' own powers would be (1800 + 2133.3) / 2 = 1966.7 W
        assert!((s.impact_power_W - 0.5 * (blows[0].impact_power_W + blows[1].impact_power_W)).abs() > 30.0);
        assert!((s.frequency_Hz - 40.0).abs() < 1e-9);
        assert!((s.impact_velocity_m_s - 7.0).abs() < 1e-12);
        assert!((s.secondary_impacts_per_blow - 0.5).abs() < 1e-12);
        // at vacuum 2 ms of the first cycle and 3 ms of the second: 2.5 ms of the 25 ms cycle
        assert!((s.front_vacuum_fraction - 0.1).abs() < 1e-12 && s.rear_vacuum_fraction == 0.0);
        // without an audit there is no input power
        assert!(s.hydraulic_input_power_W.is_nan() && s.efficiency.is_nan() && s.mean_supply_pressure_Pa.is_nan());
    }

    #[test]
    fn input_power_and_supply_pressure_come_from_the_audit_window() {
        let model = Model::new(&test_drill()).unwrap();
        let blows = [blow(0, 6.0, 0.025), blow(1, 6.0, 0.025)];
        // 1000 J over the 50 ms of the two blows: 20 kW
        let s = summarise(&model, &blows, None, Some(&audit(0.1, 0.15, 1000.0)));
        assert!((s.hydraulic_input_power_W - 20e3).abs() < 1e-6);
        assert!((s.mean_supply_pressure_Pa - 20e3 / model.params.pump_flow_m3_s).abs() < 1e-3);
        assert!((s.efficiency - (36.0 / 0.025) / 20e3).abs() < 1e-12);
        // an empty window gives no input power
        assert!(summarise(&model, &blows, None, Some(&audit(0.1, 0.1, 0.0))).hydraulic_input_power_W.is_nan());
    }

    #[test]
    fn a_metric_no_blow_has_is_nan_and_one_some_blows_have_is_their_mean() {
        let model = Model::new(&test_drill()).unwrap();
        let mut blows = [blow(0, 6.0, 0.025), blow(1, 6.0, 0.025), blow(2, 6.0, 0.025)];
        let s = summarise(&model, &blows, None, None);
        assert!(s.energy_to_rock_J.is_nan() && s.valve_switch_impact_s.is_nan());
        blows[1].energy_to_rock_J = 10.0;
        blows[2].energy_to_rock_J = 20.0;
        assert!((summarise(&model, &blows, None, None).energy_to_rock_J - 15.0).abs() < 1e-12);
        let none = summarise(&model, &[], None, None);
        assert_eq!(none.averaged, 0);
        assert!(none.impact_velocity_m_s.is_nan() && none.frequency_Hz.is_nan());
    }

    #[test]
    fn the_window_is_the_steady_tail_or_the_last_blows_with_a_warning() {
        let options = Options::default();
        // a start-up transient of 5 rising blows, then 12 alike
        let blows: Vec<Blow> = (0..17).map(|i| blow(i, if i < 5 { 4.0 + i as f64 * 0.3 } else { 6.0 }, 0.025)).collect();
        let w = window(&blows, &options, false, 0.5);
        assert_eq!((w.first, w.count), (5, 12));
        assert!(w.steady.is_some() && w.warning.is_none());
        // a drifting run: the last steady_min_blows, said
        let drifting: Vec<Blow> = (0..12).map(|i| blow(i, 4.0 + i as f64 * 0.2, 0.025)).collect();
        let w = window(&drifting, &options, false, 0.3);
        assert_eq!((w.first, w.count), (12 - options.steady_min_blows, options.steady_min_blows));
        assert!(w.steady.is_none() && w.warning.as_deref().is_some_and(|m| m.contains("12 blows")));
        // fewer blows than that: all of them
        let w = window(&drifting[..3], &options, false, 0.1);
        assert_eq!((w.first, w.count), (0, 3));
    }

    #[test]
    fn a_run_stopped_at_its_steady_state_averages_the_window_that_met_the_stops_rule() {
        let options = Options::default();
        // a transient, then 30 blows alike: the full window averages all 30 alike blows, the
        // stopped run the last stop_min_blows, which settled
        let blows: Vec<Blow> = (0..35).map(|i| blow(i, if i < 5 { 4.0 + 0.3 * i as f64 } else { 6.0 }, 0.025)).collect();
        let full = window(&blows, &options, false, 1.0);
        assert_eq!((full.first, full.count), (5, 30));
        let stopped = window(&blows, &options, true, 1.0);
        assert_eq!((stopped.first, stopped.count), (35 - options.stop_min_blows, options.stop_min_blows));
        assert!(stopped.steady.is_some() && stopped.warning.is_none());
    }
}
