//! What a run reports: every impact, one row per blow cycle, the periodic steady state and its
//! summary, and the energy audit.

pub mod energy;
pub mod quadrature;
pub mod recorder;
pub mod series;
pub mod steady;

pub use energy::{Audit, Snapshot};
pub use recorder::Recorder;
pub use steady::{detect_steady, Steady};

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

/// One blow cycle: from the previous primary impact to this blow's primary impact, with the
/// valve reset and secondary impacts that follow this blow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blow {
    pub index: usize,
    pub time_s: f64,
    pub impact_velocity_m_s: f64,
    pub rebound_velocity_m_s: f64,
    pub impact_energy_J: f64,
    pub interval_s: f64,
    pub frequency_Hz: f64,
    pub impact_power_W: f64,
    pub stroke_m: f64,
    /// Return signal opening to the spool's arrival at the impact position (this cycle).
    pub valve_switch_return_s: f64,
    /// Stroke signal opening (before this impact) to the spool's arrival at the return position.
    pub valve_switch_impact_s: f64,
    pub peak_front_pressure_Pa: f64,
    pub peak_rear_pressure_Pa: f64,
    pub peak_return_signal_pressure_Pa: f64,
    pub peak_stroke_signal_pressure_Pa: f64,
    pub peak_supply_pressure_Pa: f64,
    pub min_supply_pressure_Pa: f64,
    /// Time from the cycle's start (previous impact) to the front / rear pressure peak.
    pub front_peak_time_s: f64,
    pub rear_peak_time_s: f64,
    pub peak_hp_line_flow_m3_s: f64,
    pub min_chamber_pressure_Pa: f64,
    pub secondary_impacts: usize,
    pub secondary_energy_J: f64,
    /// What the waves say of this blow's primary impact (NaN with the restitution contact).
    pub wave: WaveBlow,
}

/// The stress-wave results of one blow (Lundberg's efficiencies: work on the rock over the
/// impact energy, and the same with the rebound's kinetic energy counted as recovered).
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

/// Field names and units of [`Blow`], in the order of [`Blow::values`].
pub const BLOW_FIELDS: [(&str, &str); 31] = [
    ("index", ""), ("time", "s"), ("impact_velocity", "m/s"), ("rebound_velocity", "m/s"),
    ("impact_energy", "J"), ("interval", "s"), ("frequency", "Hz"), ("impact_power", "W"),
    ("stroke", "m"), ("valve_switch_return", "s"), ("valve_switch_impact", "s"),
    ("peak_front_pressure", "Pa"), ("peak_rear_pressure", "Pa"), ("peak_return_signal_pressure", "Pa"),
    ("peak_stroke_signal_pressure", "Pa"), ("peak_supply_pressure", "Pa"), ("min_supply_pressure", "Pa"),
    ("front_peak_time", "s"), ("rear_peak_time", "s"), ("peak_hp_line_flow", "m^3/s"),
    ("min_chamber_pressure", "Pa"), ("secondary_impacts", ""), ("secondary_energy", "J"),
    ("energy_to_rock", "J"), ("transfer_efficiency", ""), ("transfer_efficiency_with_rebound", ""), ("penetration", "m"),
    ("peak_shank_stress", "Pa"), ("contact_time", "s"), ("blow_hydraulic_work", "J"), ("blow_coupling_error", "J"),
];

impl Blow {
    pub fn values(&self) -> [f64; 31] {
        let w = &self.wave;
        [
            self.index as f64, self.time_s, self.impact_velocity_m_s, self.rebound_velocity_m_s,
            self.impact_energy_J, self.interval_s, self.frequency_Hz, self.impact_power_W, self.stroke_m,
            self.valve_switch_return_s, self.valve_switch_impact_s, self.peak_front_pressure_Pa,
            self.peak_rear_pressure_Pa, self.peak_return_signal_pressure_Pa, self.peak_stroke_signal_pressure_Pa,
            self.peak_supply_pressure_Pa, self.min_supply_pressure_Pa, self.front_peak_time_s, self.rear_peak_time_s,
            self.peak_hp_line_flow_m3_s, self.min_chamber_pressure_Pa, self.secondary_impacts as f64, self.secondary_energy_J,
            w.energy_to_rock_J, w.transfer_efficiency, w.transfer_efficiency_with_rebound, w.penetration_m,
            w.peak_shank_stress_Pa, w.contact_time_s, w.hydraulic_work_J, w.coupling_error_J,
        ]
    }
}
