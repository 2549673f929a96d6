//! What a run returns to the page: the metrics as `rockdrill simulate --json` gives them
//! (result.py `metrics`), the blow table, the energy audits, the time series (one flat
//! Float64Array, row-major) and the strain gauge through the last primary blow.

use js_sys::{Array, Float64Array, Object, Reflect};
use rockdrill_core::metrics::energy::Audit;
use rockdrill_core::simulate::{Outcome, SUMMARY_METRICS};
use wasm_bindgen::JsValue;

fn set(o: &Object, key: &str, value: impl Into<JsValue>) {
    Reflect::set(o, &JsValue::from_str(key), &value.into()).expect("setting a key of a new object");
}

/// A number, or null where Python's metrics give None (NaN and infinities).
fn finite(x: f64) -> JsValue {
    if x.is_finite() { JsValue::from_f64(x) } else { JsValue::NULL }
}

fn strings(items: impl IntoIterator<Item = String>) -> Array {
    items.into_iter().map(|s| JsValue::from_str(&s)).collect()
}

/// The `--json` metrics of `o`, run on the set named `parameter_set`.
pub fn metrics(o: &Outcome, parameter_set: &str) -> Object {
    let m = Object::new();
    for (spec, v) in SUMMARY_METRICS.iter().zip(o.summary.values()) {
        set(&m, spec.key, finite(v * spec.factor));
    }
    let audit = o.audit_steady.as_ref().unwrap_or(&o.audit_run);
    set(&m, "energy_balance_error", finite(audit.closure_error));
    set(&m, "steady_blows", o.summary.averaged as f64);
    set(&m, "steady_state", o.summary.steady.is_some());
    set(&m, "period", o.summary.steady.map_or(JsValue::NULL, |s| JsValue::from_f64(s.period as f64)));
    set(&m, "blows", o.blows.len() as f64);
    set(&m, "simulated_s", finite(o.end_time_s));
    set(&m, "stopped_at_steady", o.stopped_at_steady);
    set(&m, "wall_time_s", finite(o.wall_time_s));
    set(&m, "parameter_set", parameter_set);
    set(&m, "warnings", strings(o.warnings.iter().cloned()));
    m
}

fn audit(a: &Audit) -> Object {
    let d = Object::new();
    for (k, v) in [("start_s", a.start_s), ("end_s", a.end_s), ("input_J", a.input_J), ("tool_J", a.tool_J), ("residual_J", a.residual_J), ("closure_error", a.closure_error)] {
        set(&d, k, finite(v));
    }
    for (key, terms) in [("losses", &a.losses), ("storage", &a.storage)] {
        let t = Object::new();
        for (name, v) in terms.iter() {
            set(&t, name, finite(*v));
        }
        set(&d, key, t);
    }
    d
}

pub fn to_js(o: &Outcome, parameter_set: &str) -> Object {
    let r = Object::new();
    set(&r, "metrics", metrics(o, parameter_set));
    let rows: Array = o.blows.iter().map(|b| JsValue::from(Float64Array::from(&b.values()[..]))).collect();
    set(&r, "blows", rows);
    set(&r, "steady_first_blow", o.summary.steady.map_or(JsValue::NULL, |s| JsValue::from_f64(s.first as f64)));
    set(&r, "audit_steady", o.audit_steady.as_ref().map_or(JsValue::NULL, |a| audit(a).into()));
    set(&r, "audit_run", audit(&o.audit_run));
    if let Some(s) = &o.series {
        let series = Object::new();
        set(&series, "time", Float64Array::from(&s.time_s[..]));
        // the page reads the series row by row (values[i * columns + j]); the core keeps a vector
        // per column
        let rows = s.time_s.len();
        let flat: Vec<f64> = (0..rows).flat_map(|i| s.values.iter().map(move |c| c[i])).collect();
        set(&series, "values", Float64Array::from(&flat[..]));
        let columns: Array = s.columns.iter().map(|(n, u)| JsValue::from(strings([n.to_string(), u.to_string()]))).collect();
        set(&series, "columns", columns);
        set(&r, "series", series);
    }
    if let Some(g) = o.gauges.iter().rev().find(|g| g.primary) {
        let gauge = Object::new();
        let n = g.gauge.time_s.len();
        set(&gauge, "impact_time_s", g.impact_time_s);
        set(&gauge, "position_m", g.gauge.position_m);
        set(&gauge, "time_s", Float64Array::from(&g.gauge.time_s[..]));
        set(&gauge, "force_N", Float64Array::from(&(0..n).map(|i| g.gauge.force_N(i)).collect::<Vec<_>>()[..]));
        set(&gauge, "incident_N", Float64Array::from(&g.gauge.forward_N[..]));
        set(&gauge, "reflected_N", Float64Array::from(&g.gauge.backward_N[..]));
        set(&r, "gauge", gauge);
    }
    let stats = Object::new();
    for (k, v) in [("steps", o.stats.steps), ("newton_iterations", o.stats.newton_iterations), ("jacobian_setups", o.stats.jacobian_setups), ("rhs_evaluations", o.rhs_evaluations)] {
        set(&stats, k, v as f64);
    }
    set(&stats, "wall_time_s", o.wall_time_s);
    set(&stats, "end_time_s", o.end_time_s);
    set(&r, "stats", stats);
    r
}
