//! Time-series columns: every state and the derived quantities worth plotting (flows, port
//! areas, forces), computed from the model's own evaluation at each output time.

use crate::model::{Mode, Model, PistonMode, N_STATES, P_INPUT, STATE_NAMES, STATE_UNITS};
use crate::outputs::{outputs, OutputSpec};

outputs! {
    /// The derived columns of one time-series row (after the states).
    #[derive(Debug, Clone, Copy)]
    pub struct Derived in DERIVED [] {
        port_area_p_front: f64, "m^2" => "port_area_p_front", "mm^2" * 1e6, "{:.2f}", "port area P-front"; "Open area of the valve's supply-to-front-chamber edge"
        port_area_front_tank: f64, "m^2" => "port_area_front_tank", "mm^2" * 1e6, "{:.2f}", "port area front-tank"; "Open area of the valve's front-chamber-to-tank edge"
        port_area_p_rear: f64, "m^2" => "port_area_p_rear", "mm^2" * 1e6, "{:.2f}", "port area P-rear"; "Open area of the valve's supply-to-rear-chamber edge"
        port_area_rear_tank: f64, "m^2" => "port_area_rear_tank", "mm^2" * 1e6, "{:.2f}", "port area rear-tank"; "Open area of the valve's rear-chamber-to-tank edge"
        flow_p_front: f64, "m^3/s" => "flow_p_front", "L/min" * 6e4, "{:.1f}", "flow P-front"; "Flow through the supply-to-front edge"
        flow_front_tank: f64, "m^3/s" => "flow_front_tank", "L/min" * 6e4, "{:.1f}", "flow front-tank"; "Flow through the front-to-tank edge"
        flow_p_rear: f64, "m^3/s" => "flow_p_rear", "L/min" * 6e4, "{:.1f}", "flow P-rear"; "Flow through the supply-to-rear edge"
        flow_rear_tank: f64, "m^3/s" => "flow_rear_tank", "L/min" * 6e4, "{:.1f}", "flow rear-tank"; "Flow through the rear-to-tank edge"
        signal_area_return: f64, "m^2" => "signal_area_return", "mm^2" * 1e6, "{:.2f}", "return signal area"; "Open area of the return signal hole to its supply"
        signal_area_return_drain: f64, "m^2" => "signal_area_return_drain", "mm^2" * 1e6, "{:.2f}", "return signal drain area"; "Open area of the return signal hole to its drain"
        signal_area_stroke: f64, "m^2" => "signal_area_stroke", "mm^2" * 1e6, "{:.2f}", "stroke signal area"; "Open area of the stroke signal hole to its supply"
        signal_area_stroke_drain: f64, "m^2" => "signal_area_stroke_drain", "mm^2" * 1e6, "{:.2f}", "stroke signal drain area"; "Open area of the stroke signal hole to its drain"
        relief_flow: f64, "m^3/s" => "relief_flow", "L/min" * 6e4, "{:.1f}", "relief flow"; "Flow through the relief valve"
        return_line_flow: f64, "m^3/s" => "return_line_flow", "L/min" * 6e4, "{:.1f}", "return line flow"; "Flow in the return line to tank"
        hp_accumulator_pressure: f64, "Pa" => "hp_accumulator_pressure", "MPa" * 1e-6, "{:.2f}", "HP accumulator pressure"; "Gas pressure of the HP accumulator"
        lp_accumulator_pressure: f64, "Pa" => "lp_accumulator_pressure", "MPa" * 1e-6, "{:.2f}", "LP accumulator pressure"; "Gas pressure of the LP accumulator"
        piston_pressure_force: f64, "N" => "piston_pressure_force", "kN" * 1e-3, "{:.2f}", "piston pressure force"; "Pressure force on the piston (+ rearward)"
        piston_friction_force: f64, "N" => "piston_friction_force", "kN" * 1e-3, "{:.3f}", "piston friction force"; "Fit shear, seal and clamping friction on the piston"
        piston_stop_force: f64, "N" => "piston_stop_force", "kN" * 1e-3, "{:.2f}", "piston stop force"; "Force of the rear stop on the piston"
        piston_net_force: f64, "N" => "piston_net_force", "kN" * 1e-3, "{:.2f}", "piston net force"; "All forces on the piston"
        spool_pressure_force: f64, "N" => "spool_pressure_force", "N" * 1.0, "{:.1f}", "spool pressure force"; "Pressure force on the spool"
        spool_flow_force: f64, "N" => "spool_flow_force", "N" * 1.0, "{:.1f}", "spool flow force"; "Steady flow force on the spool"
        spool_net_force: f64, "N" => "spool_net_force", "N" * 1.0, "{:.1f}", "spool net force"; "All forces on the spool"
        input_power: f64, "W" => "input_power", "kW" * 1e-3, "{:.2f}", "input power"; "Hydraulic input power (supply pressure x pump flow)"
        piston_mode: f64, "" => "piston_mode", "" * 1.0, "{:.0f}", "piston mode"; "0 flying, 1 held against the shank, 2 resting on it"
    }
}

/// (name, unit) of every column after time.
pub fn columns() -> Vec<(&'static str, &'static str)> {
    let mut c: Vec<_> = STATE_NAMES.iter().copied().zip(STATE_UNITS.iter().copied()).collect();
    c.extend(DERIVED.iter().map(|s: &OutputSpec| (s.key, s.unit)));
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
    let [flow_p_front, flow_front_tank, flow_p_rear, flow_rear_tank] = e.port_flows;
    let [signal_area_return, signal_area_return_drain, signal_area_stroke, signal_area_stroke_drain] = e.signal_areas;
    let d = Derived {
        port_area_p_front: e.ports.p_to_front, port_area_front_tank: e.ports.front_to_tank,
        port_area_p_rear: e.ports.p_to_rear, port_area_rear_tank: e.ports.rear_to_tank,
        flow_p_front, flow_front_tank, flow_p_rear, flow_rear_tank,
        signal_area_return, signal_area_return_drain, signal_area_stroke, signal_area_stroke_drain,
        relief_flow: e.relief_flow, return_line_flow: e.return_flow,
        hp_accumulator_pressure: e.hp_pressure, lp_accumulator_pressure: e.lp_pressure,
        piston_pressure_force: f.pressure, piston_friction_force: f.fit_shear + f.seal_friction + f.clamping_friction,
        piston_stop_force: f.stop, piston_net_force: f.total,
        spool_pressure_force: e.valve.pressure, spool_flow_force: e.valve.flow, spool_net_force: e.valve.total,
        input_power: e.powers[P_INPUT], piston_mode: mode_code(&mode.piston),
    };
    r.extend(d.values());
    r
}
