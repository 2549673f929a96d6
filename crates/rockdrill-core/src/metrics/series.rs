//! Time-series columns: every state and the derived quantities worth plotting (flows, port
//! areas, forces), computed from the model's own evaluation at each output time.

use crate::model::{Mode, Model, PistonMode, N_STATES, STATE_NAMES, STATE_UNITS};

const DERIVED: [(&str, &str); 25] = [
    ("port_area_p_front", "m^2"), ("port_area_front_tank", "m^2"), ("port_area_p_rear", "m^2"), ("port_area_rear_tank", "m^2"),
    ("flow_p_front", "m^3/s"), ("flow_front_tank", "m^3/s"), ("flow_p_rear", "m^3/s"), ("flow_rear_tank", "m^3/s"),
    ("signal_area_return", "m^2"), ("signal_area_return_drain", "m^2"), ("signal_area_stroke", "m^2"), ("signal_area_stroke_drain", "m^2"),
    ("relief_flow", "m^3/s"), ("return_line_flow", "m^3/s"),
    ("hp_accumulator_pressure", "Pa"), ("lp_accumulator_pressure", "Pa"),
    ("piston_pressure_force", "N"), ("piston_friction_force", "N"), ("piston_stop_force", "N"), ("piston_net_force", "N"),
    ("spool_pressure_force", "N"), ("spool_flow_force", "N"), ("spool_net_force", "N"), ("input_power", "W"), ("piston_mode", ""),
];

/// (name, unit) of every column after time.
pub fn columns() -> Vec<(&'static str, &'static str)> {
    let mut c: Vec<_> = STATE_NAMES.iter().copied().zip(STATE_UNITS.iter().copied()).collect();
    c.extend(DERIVED.iter().copied());
    c
}

/// Mode as a number: 0 flying, 1 held against the shank (or in wave contact with it), 2 resting on it.
pub fn mode_code(mode: &PistonMode) -> f64 {
    match *mode {
        PistonMode::Free => 0.0,
        PistonMode::Held { .. } | PistonMode::Contact { .. } => 1.0,
        PistonMode::Resting => 2.0,
    }
}

/// One row (same order as [`columns`]) for SI state `y`.
pub fn row(model: &Model, mode: &Mode, y: &[f64; N_STATES]) -> Vec<f64> {
    let e = model.evaluate(mode, y);
    let mut r: Vec<f64> = y.to_vec();
    r[crate::model::V] = match mode.piston {
        PistonMode::Free => y[crate::model::V],
        // the centre of mass's velocity the oil sees in wave contact
        PistonMode::Contact { t0, v0, accel, now } => v0 + accel * (now - t0),
        _ => 0.0,
    };
    let f = &e.piston;
    r.extend_from_slice(&[
        e.ports.p_to_front, e.ports.front_to_tank, e.ports.p_to_rear, e.ports.rear_to_tank,
        e.port_flows[0], e.port_flows[1], e.port_flows[2], e.port_flows[3],
        e.signal_areas[0], e.signal_areas[1], e.signal_areas[2], e.signal_areas[3],
        e.relief_flow, e.return_flow, e.hp_pressure, e.lp_pressure,
        f.pressure, f.fit_shear + f.seal_friction + f.clamping_friction, f.stop, f.total,
        e.valve.pressure, e.valve.flow, e.valve.total, e.powers[crate::model::P_INPUT], mode_code(&mode.piston),
    ]);
    r
}
