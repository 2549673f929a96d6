//! The FMU's variables and their value references, in one table that both the C API and the
//! model description read: the two inputs, the outputs, and every drill parameter of
//! `rockdrill_core::SPECS` (value reference `FIRST_PARAMETER + index`).

use rockdrill_core::model::{PC1, PF, PR, PS, V, X, Y};
use rockdrill_core::stepper::Stepper;
use rockdrill_core::SPECS;

#[derive(Debug, Clone, Copy)]
pub struct Port {
    pub vr: u32,
    pub name: &'static str,
    /// SI unit in the core's spelling ("" for none).
    pub unit: &'static str,
    pub description: &'static str,
}

/// FMI 3.0's independent variable (FMI 2.0 has none).
pub const TIME: Port = Port { vr: 0, name: "time", unit: "s", description: "Simulation time" };

pub const SUPPLY_FLOW: Port = Port {
    vr: 1,
    name: "supply_flow_m3_s",
    unit: "m^3/s",
    description: "Flow the carrier's pump delivers into the drill's supply port; start value: the drill's own constant-flow source (pump_flow_m3_s)",
};
pub const BACK_PRESSURE: Port = Port {
    vr: 2,
    name: "back_pressure_Pa",
    unit: "Pa",
    description: "Gauge pressure at the end of the return line; start value: return_back_pressure_Pa",
};
pub const INPUTS: [Port; 2] = [SUPPLY_FLOW, BACK_PRESSURE];

/// A real output and how it is read from the running drill.
pub struct Output {
    pub port: Port,
    pub value: fn(&Stepper) -> f64,
}

const fn out(vr: u32, name: &'static str, unit: &'static str, description: &'static str, value: fn(&Stepper) -> f64) -> Output {
    Output { port: Port { vr, name, unit, description }, value }
}

fn blow(s: &Stepper, f: fn(&rockdrill_core::metrics::Blow) -> f64) -> f64 {
    s.last_blow().map_or(0.0, f)
}

pub const REAL_OUTPUTS: [Output; 11] = [
    out(10, "supply_pressure_Pa", "Pa", "Gauge pressure at the supply (inlet) port", |s| s.state()[PS]),
    out(11, "piston_position_m", "m", "Piston travel from the impact position (rearward positive)", |s| s.state()[X]),
    out(12, "piston_velocity_m_s", "m/s", "Piston velocity (rearward positive)", |s| s.state()[V]),
    out(13, "front_pressure_Pa", "Pa", "Gauge pressure in the front chamber", |s| s.state()[PF]),
    out(14, "rear_pressure_Pa", "Pa", "Gauge pressure in the rear chamber", |s| s.state()[PR]),
    out(15, "control_pressure_Pa", "Pa", "Gauge pressure in the valve's control chamber (the return-signal pilot)", |s| s.state()[PC1]),
    out(16, "spool_position_m", "m", "Reversing-valve spool travel from its return position", |s| s.state()[Y]),
    out(17, "impact_velocity_m_s", "m/s", "Impact velocity of the last complete blow cycle (0 before the first)", |s| blow(s, |b| b.impact_velocity_m_s)),
    out(18, "impact_energy_J", "J", "Impact energy of the last complete blow cycle (0 before the first)", |s| blow(s, |b| b.impact_energy_J)),
    out(19, "impact_power_W", "W", "Running impact power: the last blow's impact energy over its blow interval (0 before the first)", |s| blow(s, |b| b.impact_power_W)),
    out(20, "blow_frequency_Hz", "Hz", "Blow frequency: one over the last blow's interval (0 before the first)", |s| blow(s, |b| b.frequency_Hz)),
];

/// The one integer output.
pub const BLOW_COUNT: Port = Port { vr: 30, name: "blow_count", unit: "", description: "Blows struck so far (primary impacts)" };

pub const FIRST_PARAMETER: u32 = 100;

/// Index into `SPECS` of a parameter's value reference.
pub fn parameter_index(vr: u32) -> Option<usize> {
    let i = vr.checked_sub(FIRST_PARAMETER)? as usize;
    (i < SPECS.len()).then_some(i)
}

pub fn real_output(vr: u32) -> Option<&'static Output> {
    REAL_OUTPUTS.iter().find(|o| o.port.vr == vr)
}

/// Identifies this variable layout (FMI 2.0 guid, FMI 3.0 instantiationToken): an FMU whose
/// description was written for another layout is refused at instantiation.
pub fn token() -> String {
    // FNV-1a over everything a host binds to: names, value references, units
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    let mut feed = |s: &str| {
        for b in s.bytes().chain([0u8]) {
            h ^= b as u128;
            h = h.wrapping_mul(0x0000000001000000000000000000013B);
        }
    };
    feed(env!("CARGO_PKG_VERSION"));
    let ports = [TIME].into_iter().chain(INPUTS).chain(REAL_OUTPUTS.iter().map(|o| o.port)).chain([BLOW_COUNT]);
    for p in ports {
        feed(p.name);
        feed(&p.vr.to_string());
        feed(p.unit);
    }
    for (i, s) in SPECS.iter().enumerate() {
        feed(s.name);
        feed(&(FIRST_PARAMETER as usize + i).to_string());
        feed(s.unit);
    }
    let x = format!("{h:032x}");
    format!("{{{}-{}-{}-{}-{}}}", &x[0..8], &x[8..12], &x[12..16], &x[16..20], &x[20..32])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn value_references_and_names_are_unique() {
        let mut vrs: Vec<u32> = [TIME].iter().chain(&INPUTS).map(|p| p.vr).chain(REAL_OUTPUTS.iter().map(|o| o.port.vr)).chain([BLOW_COUNT.vr]).collect();
        let mut names: Vec<&str> = [TIME].iter().chain(&INPUTS).map(|p| p.name).chain(REAL_OUTPUTS.iter().map(|o| o.port.name)).chain([BLOW_COUNT.name]).collect();
        assert!(vrs.iter().all(|&v| v < FIRST_PARAMETER));
        names.extend(SPECS.iter().map(|s| s.name));
        let (nv, nn) = (vrs.len(), names.len());
        vrs.sort();
        vrs.dedup();
        names.sort();
        names.dedup();
        assert_eq!((vrs.len(), names.len()), (nv, nn));
        assert_eq!(parameter_index(FIRST_PARAMETER + SPECS.len() as u32), None);
        assert_eq!(parameter_index(FIRST_PARAMETER), Some(0));
    }

    #[test]
    fn token_is_a_braced_uuid() {
        let t = token();
        assert_eq!(t.len(), 38);
        assert!(t.starts_with('{') && t.ends_with('}'));
        assert_eq!(t, token());
    }
}
