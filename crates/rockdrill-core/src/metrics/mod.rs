//! What a run reports: every impact, one row per blow cycle, the periodic steady state and its
//! summary, and the energy audit.

pub mod energy;
pub mod quadrature;
pub mod recorder;
pub mod series;
pub mod steady;
#[cfg(test)]
mod recorder_tests;

pub use energy::{Audit, Snapshot};
pub use recorder::Recorder;
pub use steady::{detect_steady, Steady};

use crate::outputs::outputs;

/// One impact of the piston on the shank (primary or secondary).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactEvent {
    pub time_s: f64,
    pub velocity_m_s: f64,
    pub rebound_velocity_m_s: f64,
    /// `m (v_i^2 - v_b^2) / 2`.
    pub delivered_energy_J: f64,
    /// false for a secondary impact (the piston did not reach the return signal since the last one).
    pub primary: bool,
}

outputs! {
    /// One blow cycle: from the previous primary impact to this blow's primary impact, with the
    /// valve reset and secondary impacts that follow this blow. `BLOW_FIELDS` holds each field's
    /// table column (`key`), unit and meaning.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Blow in BLOW_FIELDS [] {
        index: usize, "" => "index", "" * 1.0, "{:.0f}", "blow"; "Blow number, from 0 (the first cycle after the first primary impact)"
        time_s: f64, "s" => "time", "s" * 1.0, "{:.4f}", "time"; "Time of this blow's primary impact"
        impact_velocity_m_s: f64, "m/s" => "impact_velocity", "m/s" * 1.0, "{:.3f}", "impact velocity"; "Piston velocity at the primary impact"
        rebound_velocity_m_s: f64, "m/s" => "rebound_velocity", "m/s" * 1.0, "{:.3f}", "rebound velocity"; "Piston velocity back from the shank after the impact"
        impact_energy_J: f64, "J" => "impact_energy", "J" * 1.0, "{:.1f}", "impact energy"; "Kinetic energy of the piston at impact, m v_i^2 / 2"
        interval_s: f64, "s" => "interval", "ms" * 1e3, "{:.2f}", "interval"; "Time since the previous primary impact"
        frequency_Hz: f64, "Hz" => "frequency", "Hz" * 1.0, "{:.2f}", "frequency"; "1 / interval"
        impact_power_W: f64, "W" => "impact_power", "kW" * 1e-3, "{:.2f}", "impact power"; "Impact energy / interval"
        stroke_m: f64, "m" => "stroke", "mm" * 1e3, "{:.2f}", "stroke"; "Largest piston displacement of the cycle"
        valve_switch_return_s: f64, "s" => "valve_switch_return", "ms" * 1e3, "{:.2f}", "valve switch, return stroke"; "Return signal opening to the spool's arrival at the impact position (95 % of its travel)"
        valve_switch_impact_s: f64, "s" => "valve_switch_impact", "ms" * 1e3, "{:.2f}", "valve switch, impact stroke"; "Stroke signal opening (before this impact) to the spool's arrival at the return position (95 % of its travel)"
        valve_cushion_return_s: f64, "s" => "valve_cushion_return", "ms" * 1e3, "{:.2f}", "valve to cushion, return stroke"; "Return signal opening to the spool's entry into its end cushion at the impact position"
        valve_cushion_impact_s: f64, "s" => "valve_cushion_impact", "ms" * 1e3, "{:.2f}", "valve to cushion, impact stroke"; "Stroke signal opening (before this impact) to the spool's entry into its end cushion at the return position"
        peak_front_pressure_Pa: f64, "Pa" => "peak_front_pressure", "MPa" * 1e-6, "{:.2f}", "peak front pressure"; "Highest front chamber pressure of the cycle"
        peak_rear_pressure_Pa: f64, "Pa" => "peak_rear_pressure", "MPa" * 1e-6, "{:.2f}", "peak rear pressure"; "Highest rear chamber pressure of the cycle"
        peak_return_signal_pressure_Pa: f64, "Pa" => "peak_return_signal_pressure", "MPa" * 1e-6, "{:.2f}", "peak return signal pressure"; "Highest pressure of the return signal line (control chamber 1)"
        peak_stroke_signal_pressure_Pa: f64, "Pa" => "peak_stroke_signal_pressure", "MPa" * 1e-6, "{:.2f}", "peak stroke signal pressure"; "Highest pressure of the stroke signal line (control chamber 2)"
        peak_supply_pressure_Pa: f64, "Pa" => "peak_supply_pressure", "MPa" * 1e-6, "{:.2f}", "peak supply pressure"; "Highest supply pressure of the cycle"
        min_supply_pressure_Pa: f64, "Pa" => "min_supply_pressure", "MPa" * 1e-6, "{:.2f}", "lowest supply pressure"; "Lowest supply pressure of the cycle"
        front_peak_time_s: f64, "s" => "front_peak_time", "ms" * 1e3, "{:.2f}", "front peak time"; "Time from the cycle's start (previous impact) to the front pressure peak"
        rear_peak_time_s: f64, "s" => "rear_peak_time", "ms" * 1e3, "{:.2f}", "rear peak time"; "Time from the cycle's start (previous impact) to the rear pressure peak"
        peak_hp_line_flow_m3_s: f64, "m^3/s" => "peak_hp_line_flow", "L/min" * 6e4, "{:.1f}", "peak HP line flow"; "Largest flow (signed) in the HP accumulator line"
        min_chamber_pressure_Pa: f64, "Pa" => "min_chamber_pressure", "MPa" * 1e-6, "{:.2f}", "lowest chamber pressure"; "Lowest front or rear chamber pressure of the cycle"
        front_vacuum_time_s: f64, "s" => "front_vacuum_time", "ms" * 1e3, "{:.2f}", "front chamber at vacuum"; "Time of the cycle the front chamber spent near vacuum (below 10 kPa absolute: cavitation)"
        rear_vacuum_time_s: f64, "s" => "rear_vacuum_time", "ms" * 1e3, "{:.2f}", "rear chamber at vacuum"; "Time of the cycle the rear chamber spent near vacuum (below 10 kPa absolute: cavitation)"
        secondary_impacts: usize, "" => "secondary_impacts", "" * 1.0, "{:.0f}", "secondary impacts"; "Impacts after this blow before the piston reached the return signal"
        casing_strikes: usize, "" => "casing_strikes", "" * 1.0, "{:.0f}", "casing strikes"; "Times the piston struck the casing (passed its maximum stroke S_max) in the cycle"
        casing_strike_velocity_m_s: f64, "m/s" => "casing_strike_velocity", "m/s" * 1.0, "{:.3f}", "casing strike velocity"; "Piston velocity at the cycle's fastest casing strike (0 without one)"
        secondary_energy_J: f64, "J" => "secondary_energy", "J" * 1.0, "{:.1f}", "secondary energy"; "Energy the secondary impacts delivered"
        energy_to_rock_J: f64, "J" => "energy_to_rock", "J" * 1.0, "{:.1f}", "energy to rock"; "Work on the rock of this blow's primary impact (wave contact; NaN with restitution)"
        transfer_efficiency: f64, "" => "transfer_efficiency", "" * 1.0, "{:.1%}", "transfer efficiency"; "Energy to rock / impact energy (Lundberg)"
        transfer_efficiency_with_rebound: f64, "" => "transfer_efficiency_with_rebound", "" * 1.0, "{:.1%}", "with rebound"; "(Energy to rock + the rebound's kinetic energy) / impact energy (Lundberg)"
        penetration_m: f64, "m" => "penetration", "mm" * 1e3, "{:.3f}", "penetration"; "Permanent penetration of the bit by the blow"
        peak_shank_stress_Pa: f64, "Pa" => "peak_shank_stress", "MPa" * 1e-6, "{:.0f}", "peak shank stress"; "Largest compressive stress in the shank during the blow"
        contact_time_s: f64, "s" => "contact_time", "ms" * 1e3, "{:.3f}", "contact time"; "Time the piston's striking face carried force"
        blow_hydraulic_work_J: f64, "J" => "blow_hydraulic_work", "J" * 1.0, "{:.2f}", "oil's work in the blow"; "Work of the oil on the piston during the blow (it goes to the blow's energy)"
        blow_coupling_error_J: f64, "J" => "blow_coupling_error", "J" * 1.0, "{:.3f}", "coupling error"; "The waves' rear-face work of the oil's force minus the oil's work on the piston's centre of mass"
    }
}

/// The stress-wave results of one blow as the coupled run hands them to the recorder (Lundberg's
/// efficiencies: work on the rock over the impact energy, and the same with the rebound's
/// kinetic energy counted as recovered).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaveBlow {
    pub energy_to_rock_J: f64,
    pub transfer_efficiency: f64,
    pub transfer_efficiency_with_rebound: f64,
    pub penetration_m: f64,
    pub peak_shank_stress_Pa: f64,
    pub contact_time_s: f64,
    /// Work of the oil on the piston during the blow (J).
    pub hydraulic_work_J: f64,
    /// The waves' rear-face work minus the oil's (J): the coupling's error.
    pub coupling_error_J: f64,
}

impl WaveBlow {
    pub const NONE: WaveBlow = WaveBlow {
        energy_to_rock_J: f64::NAN, transfer_efficiency: f64::NAN, transfer_efficiency_with_rebound: f64::NAN,
        penetration_m: f64::NAN, peak_shank_stress_Pa: f64::NAN, contact_time_s: f64::NAN, hydraulic_work_J: f64::NAN, coupling_error_J: f64::NAN,
    };
}

#[cfg(test)]
impl Blow {
    /// A blow for tests: a 2 kg piston striking at `v_i` m/s `interval_s` after the last blow,
    /// a stroke of 40 mm, pressures of a running drill, one secondary impact every other blow;
    /// the wave fields NaN (restitution).
    pub(crate) fn example(index: usize, v_i: f64, interval_s: f64) -> Blow {
        let energy = 0.5 * 2.0 * v_i * v_i;
        let nan = f64::NAN;
        Blow {
            index, time_s: index as f64 * interval_s, impact_velocity_m_s: v_i, rebound_velocity_m_s: 0.2 * v_i,
            impact_energy_J: energy, interval_s, frequency_Hz: 1.0 / interval_s, impact_power_W: energy / interval_s,
            stroke_m: 0.04, valve_switch_return_s: 2e-3, valve_switch_impact_s: nan, valve_cushion_return_s: 1.5e-3, valve_cushion_impact_s: nan,
            peak_front_pressure_Pa: 20e6, peak_rear_pressure_Pa: 18e6, peak_return_signal_pressure_Pa: 17e6,
            peak_stroke_signal_pressure_Pa: 17e6, peak_supply_pressure_Pa: 19e6, min_supply_pressure_Pa: 16e6,
            front_peak_time_s: 5e-3, rear_peak_time_s: 15e-3, peak_hp_line_flow_m3_s: 1e-3, min_chamber_pressure_Pa: 0.5e6,
            front_vacuum_time_s: 0.1 * interval_s, rear_vacuum_time_s: 0.0, secondary_impacts: index % 2, secondary_energy_J: 0.0,
            casing_strikes: 0, casing_strike_velocity_m_s: 0.0,
            energy_to_rock_J: nan, transfer_efficiency: nan, transfer_efficiency_with_rebound: nan, penetration_m: nan,
            peak_shank_stress_Pa: nan, contact_time_s: nan, blow_hydraulic_work_J: nan, blow_coupling_error_J: nan,
        }
    }
}

impl Blow {
    /// The waves' results into the blow's row.
    pub fn set_wave(&mut self, w: &WaveBlow) {
        self.energy_to_rock_J = w.energy_to_rock_J;
        self.transfer_efficiency = w.transfer_efficiency;
        self.transfer_efficiency_with_rebound = w.transfer_efficiency_with_rebound;
        self.penetration_m = w.penetration_m;
        self.peak_shank_stress_Pa = w.peak_shank_stress_Pa;
        self.contact_time_s = w.contact_time_s;
        self.blow_hydraulic_work_J = w.hydraulic_work_J;
        self.blow_coupling_error_J = w.coupling_error_J;
    }
}
