//! `rockdrill._core`: the Python face of rockdrill-core. Values cross as plain lists/dicts and
//! NumPy arrays; simulations run with the GIL released; a panic never crosses the boundary.

use numpy::IntoPyArray;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use rockdrill_core::metrics::{energy::Audit, series::DERIVED, BLOW_FIELDS};
use rockdrill_core::model::{self, Mode, Model, PistonMode, ValveMode, N_STATES, POWER_TERMS};
use rockdrill_core::outputs::{EnergyKind, OutputSpec};
use rockdrill_core::parts::line::FlowLaw;
use rockdrill_core::simulate::SUMMARY_METRICS;
use rockdrill_core::simulate::{CycleState, Options, Outcome, Phase};
use rockdrill_core::solve::Method;
use rockdrill_core::{Error, ParamError, Params, SPECS};
use std::panic::{catch_unwind, AssertUnwindSafe};

pyo3::create_exception!(_core, CoreParameterError, PyValueError, "args: (message, name, value, rule)");
pyo3::create_exception!(_core, CoreSimulationError, PyRuntimeError, "args: (message, time_s, state)");

fn param_err(e: &ParamError) -> PyErr {
    CoreParameterError::new_err((e.to_string(), e.name.clone(), e.value, e.rule.clone()))
}

fn core_err(e: Error) -> PyErr {
    match e {
        Error::Param(p) => param_err(&p),
        Error::Simulation(s) => CoreSimulationError::new_err((s.to_string(), s.time_s, s.state)),
    }
}

fn guarded<T>(what: &str, f: impl FnOnce() -> Result<T, Error>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(core_err),
        Err(panic) => {
            let msg = panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default();
            Err(CoreSimulationError::new_err((format!("internal error in {what}: {msg}"), f64::NAN, Vec::<f64>::new())))
        }
    }
}

fn params_from(values: Vec<f64>) -> PyResult<Params> {
    Params::from_slice(&values).map_err(|e| param_err(&e))
}

/// Metadata of every parameter, in order: list of dicts.
#[pyfunction]
fn parameter_specs(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let list = PyList::empty(py);
    for s in SPECS {
        let d = PyDict::new(py);
        d.set_item("name", s.name)?;
        d.set_item("unit", s.unit)?;
        d.set_item("display_unit", s.display_unit)?;
        d.set_item("symbol", s.symbol)?;
        d.set_item("group", s.group)?;
        d.set_item("min", s.min)?;
        d.set_item("max", s.max)?;
        d.set_item("min_exclusive", s.min_exclusive)?;
        d.set_item("rule", s.rule())?;
        d.set_item("description", s.description)?;
        d.set_item("options", s.options.to_vec())?;
        d.set_item("integer", s.integer)?;
        list.append(d)?;
    }
    Ok(list)
}

/// Checks a full parameter vector (ranges and geometry); raises CoreParameterError.
#[pyfunction]
fn validate(values: Vec<f64>) -> PyResult<()> {
    let p = params_from(values)?;
    guarded("validate", || Model::new(&p).map(|_| ()).map_err(Error::from))
}

/// Names and units of the states, the power terms and the time-series columns.
#[pyfunction]
fn layout(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("states", model::STATE_NAMES.to_vec())?;
    d.set_item("state_units", model::STATE_UNITS.to_vec())?;
    d.set_item("powers", POWER_TERMS.iter().map(|t| t.0).collect::<Vec<_>>())?;
    d.set_item("series", rockdrill_core::metrics::series::columns())?;
    d.set_item("blow_fields", BLOW_FIELDS.iter().map(|s| (s.key, s.unit)).collect::<Vec<_>>())?;
    Ok(d)
}

fn spec_list<'py>(py: Python<'py>, specs: &[OutputSpec]) -> PyResult<Bound<'py, PyList>> {
    let list = PyList::empty(py);
    for s in specs {
        let d = PyDict::new(py);
        d.set_item("name", s.name)?;
        d.set_item("unit", s.unit)?;
        d.set_item("key", s.key)?;
        d.set_item("display_unit", s.display_unit)?;
        d.set_item("factor", s.factor)?;
        d.set_item("format", s.format)?;
        d.set_item("label", s.label)?;
        d.set_item("description", s.description)?;
        list.append(d)?;
    }
    Ok(list)
}

/// Every output, declared once in the core (`outputs!`): the blow fields, the steady metrics,
/// the derived time-series columns (each: name, unit, key, display_unit, factor, format,
/// label, description), and the energy terms (key, kind, description).
#[pyfunction]
fn output_specs(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("blow", spec_list(py, BLOW_FIELDS)?)?;
    d.set_item("summary", spec_list(py, SUMMARY_METRICS)?)?;
    d.set_item("series", spec_list(py, DERIVED)?)?;
    let energy = PyList::empty(py);
    for (key, kind, description) in POWER_TERMS {
        let kind = match kind {
            EnergyKind::Input => "input",
            EnergyKind::Loss => "loss",
            EnergyKind::Storage => "storage",
        };
        energy.append((key, kind, description))?;
    }
    d.set_item("energy", energy)?;
    Ok(d)
}

fn parse_mode(mode: &str) -> PyResult<Mode> {
    let piston = match mode {
        "free" => PistonMode::Free,
        "held" => PistonMode::Held { release_time: 0.0, rebound_velocity: 0.0 },
        "contact" => PistonMode::Contact { t0: 0.0, v0: 0.0, accel: 0.0, now: 0.0 },
        "resting" => PistonMode::Resting,
        _ => return Err(PyValueError::new_err(format!("mode '{mode}': must be one of free, held, contact, resting"))),
    };
    Ok(Mode { piston, valve: ValveMode::Dynamic })
}

fn state_array(state: Vec<f64>) -> PyResult<[f64; N_STATES]> {
    state.try_into().map_err(|v: Vec<f64>| PyValueError::new_err(format!("state has {} values: must have {N_STATES}", v.len())))
}

/// Right-hand side dy/dt (SI) and the power terms at an SI state: for independent checks.
#[pyfunction]
#[pyo3(signature = (values, state, mode="free"))]
fn evaluate(values: Vec<f64>, state: Vec<f64>, mode: &str) -> PyResult<(Vec<f64>, Vec<f64>)> {
    let p = params_from(values)?;
    let y = state_array(state)?;
    let mode = parse_mode(mode)?;
    guarded("evaluate", || {
        let m = Model::new(&p)?;
        let e = m.evaluate(&mode, &y);
        Ok((e.dydt.to_vec(), e.powers.to_vec()))
    })
}

/// Derived constants of a parameter set (areas, rebound coefficient, hold time, ...).
#[pyfunction]
fn derived(py: Python<'_>, values: Vec<f64>) -> PyResult<Bound<'_, PyDict>> {
    let p = params_from(values)?;
    let m = guarded("derived", || Model::new(&p).map_err(Error::from))?;
    let d = PyDict::new(py);
    d.set_item("front_area_m2", m.piston.area_front)?;
    d.set_item("rear_area_m2", m.piston.area_rear)?;
    d.set_item("middle_area_m2", m.piston.area_middle)?;
    d.set_item("spool_net_area_m2", m.valve.net_area)?;
    d.set_item("control_area_m2", m.valve.control_area)?;
    d.set_item("cushion_damping_N_s_m", m.valve.cushion_coefficient)?;
    d.set_item("rebound_coefficient", m.impact.rebound_coefficient)?;
    d.set_item("hold_time_s", m.impact.hold_time)?;
    d.set_item("rock_beta", m.impact.beta)?;
    d.set_item("line_inertance_kg_m4", m.hp_line.inertance)?;
    // the HP accumulator line's loss dp = turbulent Q|Q| + laminar Q
    let FlowLaw::Constant { turbulent, laminar } = m.hp_line.law else { unreachable!("accumulator lines use the constant law") };
    d.set_item("line_turbulent_Pa_s2_m6", turbulent)?;
    d.set_item("line_laminar_Pa_s_m3", laminar)?;
    // the piston's four fits (front rod, front collar, rear collar, rear rod) and two rod seals
    d.set_item("fit_shear_N_s_m", m.piston.fits.iter().map(|f| f.shear).collect::<Vec<_>>())?;
    d.set_item("fit_clamped_area_m2", m.piston.fits.iter().map(|f| f.clamped_area).collect::<Vec<_>>())?;
    d.set_item("seal_area_m2", m.piston.seal_areas.to_vec())?;
    d.set_item("initial_state", m.initial_state().to_vec())?;
    Ok(d)
}

fn audit_dict<'py>(py: Python<'py>, a: &Audit) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("start_s", a.start_s)?;
    d.set_item("end_s", a.end_s)?;
    d.set_item("input_J", a.input_J)?;
    d.set_item("tool_J", a.tool_J)?;
    d.set_item("losses", a.losses.clone())?;
    d.set_item("storage", a.storage.clone())?;
    d.set_item("residual_J", a.residual_J)?;
    d.set_item("closure_error", a.closure_error)?;
    Ok(d)
}

fn outcome_dict<'py>(py: Python<'py>, mut o: Outcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let blows: Vec<Vec<f64>> = o.blows.iter().map(|b| b.values()).collect();
    d.set_item("blows", blows)?;
    let impacts: Vec<(f64, f64, f64, f64, bool)> =
        o.impacts.iter().map(|i| (i.time_s, i.velocity_m_s, i.rebound_velocity_m_s, i.delivered_energy_J, i.primary)).collect();
    d.set_item("impacts", impacts)?;
    let s = &o.summary;
    let sm = PyDict::new(py);
    sm.set_item("steady", s.steady.is_some())?;
    sm.set_item("steady_first_blow", s.steady.map(|x| x.first))?;
    sm.set_item("period", s.steady.map(|x| x.period))?;
    sm.set_item("averaged", s.averaged)?;
    for (spec, v) in SUMMARY_METRICS.iter().zip(s.values()) {
        sm.set_item(spec.name, v)?;
    }
    d.set_item("summary", sm)?;
    d.set_item("audit_steady", o.audit_steady.as_ref().map(|a| audit_dict(py, a)).transpose()?)?;
    d.set_item("audit_run", audit_dict(py, &o.audit_run)?)?;
    if let Some(series) = o.series {
        // each column moves into its NumPy array as it is: no copy, no transposition
        let columns = PyList::empty(py);
        for column in series.values {
            columns.append(column.into_pyarray(py))?;
        }
        d.set_item("series_time", series.time_s.into_pyarray(py))?;
        d.set_item("series_data", columns)?;
        d.set_item("series_columns", series.columns)?;
    }
    if !o.gauges.is_empty() {
        // one table for all blows, a vector per column: the blow's impact time, whether it is
        // primary, then time in the blow, the force and strain at the gauge and its two waves;
        // each blow's trace is let go once copied (a 30 s run holds 2.7 million rows)
        d.set_item("gauge_position_m", o.gauges[0].gauge.position_m)?;
        d.set_item("gauge_impedance_N_s_m", o.gauges[0].gauge.impedance)?;
        let n: usize = o.gauges.iter().map(|g| g.gauge.time_s.len()).sum();
        let mut primary: Vec<bool> = Vec::with_capacity(n);
        let mut columns: [Vec<f64>; 6] = std::array::from_fn(|_| Vec::with_capacity(n));
        for g in o.gauges.drain(..) {
            let gauge = &g.gauge;
            for i in 0..gauge.time_s.len() {
                primary.push(g.primary);
                let row = [g.impact_time_s, gauge.time_s[i], gauge.force_N(i), gauge.strain(i), gauge.forward_N[i], gauge.backward_N[i]];
                for (column, v) in columns.iter_mut().zip(row) {
                    column.push(v);
                }
            }
        }
        let list = PyList::empty(py);
        let [impact_time, rest @ ..] = columns;
        list.append(impact_time.into_pyarray(py))?;
        list.append(primary.into_pyarray(py))?;
        for column in rest {
            list.append(column.into_pyarray(py))?;
        }
        d.set_item("gauge_data", list)?;
    }
    let st = PyDict::new(py);
    st.set_item("steps", o.stats.steps)?;
    st.set_item("error_test_failures", o.stats.error_test_failures)?;
    st.set_item("newton_iterations", o.stats.newton_iterations)?;
    st.set_item("newton_failures", o.stats.newton_failures)?;
    st.set_item("jacobian_setups", o.stats.jacobian_setups)?;
    st.set_item("jacobian_evaluations", o.stats.jacobian_evaluations)?;
    st.set_item("rhs_evaluations", o.rhs_evaluations)?;
    st.set_item("wall_time_s", o.wall_time_s)?;
    st.set_item("end_time_s", o.end_time_s)?;
    st.set_item("stopped_at_steady", o.stopped_at_steady)?;
    d.set_item("stats", st)?;
    d.set_item("cycle", o.cycle.as_ref().map(|c| cycle_dict(py, c)).transpose()?)?;
    d.set_item("warnings", o.warnings)?;
    Ok(d)
}

const VALVE_MODES: [(&str, ValveMode); 3] =
    [("dynamic", ValveMode::Dynamic), ("ideal_return", ValveMode::IdealReturn), ("ideal_impact", ValveMode::IdealImpact)];

/// A cycle state as a dict of plain values: phase, names, values (SI), valve.
fn cycle_dict<'py>(py: Python<'py>, c: &CycleState) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("phase", c.phase.name())?;
    d.set_item("names", c.names.clone())?;
    d.set_item("values", c.values.clone())?;
    d.set_item("valve", VALVE_MODES.iter().find(|(_, m)| *m == c.valve).map(|(n, _)| *n).unwrap_or("dynamic"))?;
    d.set_item("accumulator_pressures_Pa", c.accumulator_pressures_Pa.to_vec())?;
    Ok(d)
}

fn cycle_from(d: &Bound<'_, PyDict>) -> PyResult<CycleState> {
    let item = |key: &str| d.get_item(key)?.ok_or_else(|| PyValueError::new_err(format!("start: missing '{key}'")));
    let bad = |rule: String| CoreParameterError::new_err((format!("start: {rule}"), "start", f64::NAN, rule.clone()));
    let phase: String = item("phase")?.extract()?;
    let valve: String = item("valve")?.extract()?;
    Ok(CycleState {
        phase: Phase::parse(&phase).ok_or_else(|| bad(format!("phase {phase:?} must be one of {}", Phase::NAMES.join(", "))))?,
        names: item("names")?.extract()?,
        values: item("values")?.extract()?,
        valve: VALVE_MODES.iter().find(|(n, _)| *n == valve).map(|(_, m)| *m)
            .ok_or_else(|| bad(format!("valve {valve:?} must be one of dynamic, ideal_return, ideal_impact")))?,
        accumulator_pressures_Pa: item("accumulator_pressures_Pa")?.extract::<[f64; 2]>()?,
    })
}

fn options_from(opts: &Bound<'_, PyDict>) -> PyResult<Options> {
    let mut o = Options::default();
    for (k, v) in opts.iter() {
        let key: String = k.extract()?;
        match key.as_str() {
            "duration_s" => o.duration_s = v.extract()?,
            "output_interval_s" => o.output_interval_s = v.extract()?,
            "method" => {
                let name: String = v.extract()?;
                o.method = Method::parse(&name)
                    .ok_or_else(|| CoreParameterError::new_err((format!("option 'method' = {name}: must be bdf or esdirk34"), "method", f64::NAN, "must be bdf or esdirk34")))?;
            }
            "rtol" => o.rtol = v.extract()?,
            "atol" => o.atol = v.extract()?,
            "max_steps" => o.max_steps = v.extract()?,
            "max_wall_time_s" => o.max_wall_time_s = v.extract()?,
            "stop_at_steady" => o.stop_at_steady = v.extract()?,
            "steady_tolerance" => o.steady_tolerance = v.extract()?,
            "steady_min_blows" => o.steady_min_blows = v.extract()?,
            "stop_tolerance" => o.stop_tolerance = v.extract()?,
            "stop_min_blows" => o.stop_min_blows = v.extract()?,
            "ideal_valve" => o.ideal_valve = v.extract()?,
            "record_gauge" => o.record_gauge = v.extract()?,
            "start" => o.start = if v.is_none() { None } else { Some(cycle_from(&v.extract()?)?) },
            other => return Err(PyValueError::new_err(format!("unknown simulation option '{other}'"))),
        }
    }
    Ok(o)
}

/// Runs a simulation with the GIL released. Every few thousand steps it briefly takes the GIL
/// to let Ctrl-C (or another pending signal) stop the run, and calls `progress(t)` if given.
/// Returns a dict of plain values and NumPy arrays.
#[pyfunction]
#[pyo3(signature = (values, options=None, progress=None))]
fn simulate<'py>(py: Python<'py>, values: Vec<f64>, options: Option<&Bound<'py, PyDict>>, progress: Option<Py<PyAny>>) -> PyResult<Bound<'py, PyDict>> {
    let p = params_from(values)?;
    let o = match options {
        Some(d) => options_from(d)?,
        None => Options::default(),
    };
    let mut pending: Option<PyErr> = None;
    let outcome = py.detach(|| {
        let mut check = |t: f64| {
            Python::attach(|py| {
                let r = py.check_signals().and_then(|_| match &progress {
                    Some(cb) => cb.call1(py, (t,)).map(|_| ()),
                    None => Ok(()),
                });
                match r {
                    Ok(()) => true,
                    Err(e) => {
                        pending = Some(e);
                        false
                    }
                }
            })
        };
        guarded("simulate", || rockdrill_core::simulate_with_progress(&p, &o, &mut check))
    });
    if let Some(e) = pending {
        return Err(e);
    }
    outcome_dict(py, outcome?)
}

/// One blow of the drill steel at `velocity_m_s` (no hydraulics): the wave model's metrics, its
/// energy account, the strain-gauge trace and the steel it built. `classical`: the uniform
/// piston of d2 on the shank alone.
#[pyfunction]
#[pyo3(signature = (values, velocity_m_s, classical=false, max_window_s=10e-3))]
fn blow<'py>(py: Python<'py>, values: Vec<f64>, velocity_m_s: f64, classical: bool, max_window_s: f64) -> PyResult<Bound<'py, PyDict>> {
    use rockdrill_core::wave::{strike_with_progress, BlowSettings, Steel, SteelKind};
    let p = params_from(values)?;
    if !(velocity_m_s.is_finite() && velocity_m_s > 0.0 && velocity_m_s <= 100.0) {
        return Err(param_err(&ParamError::new("velocity", velocity_m_s, "must be in (0, 100] m/s".into())));
    }
    if !(max_window_s.is_finite() && max_window_s > 0.0 && max_window_s <= 1.0) {
        return Err(param_err(&ParamError::new("max_window", max_window_s, "must be in (0, 1] s".into())));
    }
    let kind = if classical { SteelKind::Classical } else { SteelKind::Drill };
    let mut pending: Option<PyErr> = None;
    let struck = py.detach(|| {
        // now and then take the GIL to let Ctrl-C (or another pending signal) stop the blow
        let mut check = |_t: f64| match Python::attach(|py| py.check_signals()) {
            Ok(()) => true,
            Err(e) => {
                pending = Some(e);
                false
            }
        };
        guarded("blow", || {
            let steel = Steel::from_params(&p, kind)?;
            let o = strike_with_progress(&steel, velocity_m_s, &BlowSettings { max_window_s, record_gauge: true }, &mut check);
            Ok(o.map(|o| (steel, o)))
        })
    })?;
    // a blow stops early only for a pending signal, which is raised here (KeyboardInterrupt)
    let Some((steel, o)) = struck else {
        return Err(pending.unwrap_or_else(|| CoreSimulationError::new_err(("internal error in blow: stopped with no signal".to_string(), f64::NAN, Vec::<f64>::new()))));
    };
    let d = PyDict::new(py);
    for (k, v) in [
        ("impact_velocity_m_s", o.impact_velocity_m_s), ("impact_energy_J", o.impact_energy_J),
        ("rebound_velocity_m_s", o.rebound_velocity_m_s), ("energy_to_rock_J", o.energy_to_rock_J),
        ("transfer_efficiency", o.transfer_efficiency), ("transfer_efficiency_with_rebound", o.transfer_efficiency_with_rebound),
        ("penetration_m", o.penetration_m), ("peak_rock_force_N", o.peak_rock_force_N), ("peak_contact_force_N", o.peak_contact_force_N),
        ("contact_time_s", o.contact_time_s), ("peak_shank_stress_Pa", o.peak_shank_stress_Pa), ("duration_s", o.duration_s),
        ("incident_energy_J", o.gauge.incident_energy_J()), ("reflected_energy_J", o.gauge.reflected_energy_J()),
    ] {
        d.set_item(k, v)?;
    }
    d.set_item("secondary_impacts", o.secondary_impacts)?;
    d.set_item("separated", o.separated)?;
    let e = PyDict::new(py);
    for (k, v) in [
        ("initial_J", o.energy.initial_J), ("external_work_J", o.energy.external_work_J), ("piston_rigid_J", o.energy.piston_rigid_J),
        ("piston_internal_J", o.energy.piston_internal_J), ("string_waves_J", o.energy.string_waves_J),
        ("bit_kinetic_J", o.energy.bit_kinetic_J), ("rock_work_J", o.energy.rock_work_J), ("residual_J", o.energy.residual_J),
    ] {
        e.set_item(k, v)?;
    }
    d.set_item("energy", e)?;
    let g = &o.gauge;
    let n = g.time_s.len();
    d.set_item("gauge_time", g.time_s.clone().into_pyarray(py))?;
    d.set_item("gauge_forward", g.forward_N.clone().into_pyarray(py))?;
    d.set_item("gauge_backward", g.backward_N.clone().into_pyarray(py))?;
    d.set_item("gauge_strain", (0..n).map(|i| g.strain(i)).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("gauge_velocity", (0..n).map(|i| g.velocity_m_s(i)).collect::<Vec<_>>().into_pyarray(py))?;
    d.set_item("gauge_position_m", g.position_m)?;
    d.set_item("gauge_area_m2", g.area_m2)?;
    let st = PyDict::new(py);
    st.set_item("cells", steel.line.len())?;
    st.set_item("piston_cells", steel.piston.len())?;
    st.set_item("time_step_s", steel.line.dt)?;
    st.set_item("piston_length_m", steel.piston_length_m())?;
    st.set_item("string_length_m", steel.string_length_m())?;
    st.set_item("closing_length_m", steel.closing_length_m)?;
    st.set_item("piston_mass_kg", steel.piston_mass_kg)?;
    st.set_item("impedance", steel.line.impedance.clone())?;
    st.set_item("bar_start", steel.line.bar_start.clone())?;
    d.set_item("steel", st)?;
    Ok(d)
}

/// The model's fixed smoothing and modelling constants (SI), for the NumPy reference model.
#[pyfunction]
fn constants(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    use rockdrill_core::{fluid, parts};
    let d = PyDict::new(py);
    d.set_item("cavity_pressure_Pa", fluid::bulk::P_CAVITY)?;
    d.set_item("min_air_fraction", fluid::bulk::MIN_AIR)?;
    d.set_item("edge_smoothing_m", parts::EDGE_SMOOTHING)?;
    d.set_item("relief_corner_Pa", parts::supply::RELIEF_CORNER)?;
    d.set_item("contact_ramp_pressure_Pa", parts::accumulator::CONTACT_RAMP_PRESSURE)?;
    d.set_item("cushion_chamfer", parts::valve::CUSHION_CHAMFER)?;
    d.set_item("jet_velocity_coefficient", parts::valve::JET_VELOCITY_COEFFICIENT)?;
    d.set_item("signal_min_land_m", parts::control::MIN_LAND)?;
    d.set_item("lift_threshold_N", model::LIFT_THRESHOLD_N)?;
    Ok(d)
}

/// The core's own test drill (`params::test_drill`), in the order of the parameter specs: the
/// tests check it against the shipped reference.toml.
#[pyfunction]
fn test_drill() -> Vec<f64> {
    rockdrill_core::params::test_drill().to_vec()
}

/// Default solver accuracy (for docs and tests).
#[pyfunction]
fn default_tolerances() -> (f64, f64) {
    (rockdrill_core::simulate::DEFAULT_RTOL, rockdrill_core::simulate::DEFAULT_ATOL)
}

/// The default steady-state rules: (window tolerance, window blows, stop tolerance, stop blows).
#[pyfunction]
fn steady_rules() -> (f64, usize, f64, usize) {
    let o = Options::default();
    (o.steady_tolerance, o.steady_min_blows, o.stop_tolerance, o.stop_min_blows)
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("CoreParameterError", m.py().get_type::<CoreParameterError>())?;
    m.add("CoreSimulationError", m.py().get_type::<CoreSimulationError>())?;
    m.add_function(wrap_pyfunction!(parameter_specs, m)?)?;
    m.add_function(wrap_pyfunction!(steady_rules, m)?)?;
    m.add_function(wrap_pyfunction!(validate, m)?)?;
    m.add_function(wrap_pyfunction!(layout, m)?)?;
    m.add_function(wrap_pyfunction!(output_specs, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    m.add_function(wrap_pyfunction!(derived, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(default_tolerances, m)?)?;
    m.add_function(wrap_pyfunction!(blow, m)?)?;
    m.add_function(wrap_pyfunction!(constants, m)?)?;
    m.add_function(wrap_pyfunction!(test_drill, m)?)?;
    Ok(())
}
