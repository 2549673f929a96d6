//! rockdrill in the browser: the core compiled to WebAssembly for the explorer page. The
//! parameters are the core's declarations; they are given, checked and refused by the CLI's
//! rules with the CLI's messages ([`drill`], [`drill_file`]), and a run reports what
//! `rockdrill simulate` does ([`outcome`]). Errors reach JavaScript as plain objects
//! (`{kind, message, name, value, rule, source}`), never as a panic.

// Units are part of names (impact_energy_J): keep their SI spelling.
#![allow(non_snake_case)]

pub mod convert;
pub mod drill;
pub mod drill_file;
pub mod error;
pub mod names;
mod outcome;
pub mod pyfmt;
pub mod units;

use drill::{Drill, GivenAs};
use error::TextError;
use js_sys::{Function, Object, Reflect};
use rockdrill_core::metrics::{series::DERIVED, BLOW_FIELDS};
use rockdrill_core::model::POWER_TERMS;
use rockdrill_core::outputs::{EnergyKind, OutputSpec};
use rockdrill_core::simulate::{Options, SUMMARY_METRICS};
use rockdrill_core::solve::Method;
use rockdrill_core::{Error, SPECS};
use serde::Serialize;
use std::cell::RefCell;
use wasm_bindgen::prelude::*;

thread_local! {
    /// The built-in sets (name, TOML text), as the site carries them.
    static BUILTINS: RefCell<Vec<(String, String)>> = const { RefCell::new(Vec::new()) };
    /// The message of a panic, for the page to show after the trap that follows it.
    static LAST_PANIC: RefCell<String> = const { RefCell::new(String::new()) };
}

fn js<T: Serialize + ?Sized>(value: &T) -> JsValue {
    value.serialize(&serde_wasm_bindgen::Serializer::json_compatible()).expect("plain data serialises")
}

fn text_error(e: &TextError) -> JsValue {
    #[derive(Serialize)]
    struct Shown<'a> {
        kind: &'static str,
        message: String,
        name: &'a str,
        value: String,
        rule: &'a str,
        source: Option<&'a str>,
    }
    js(&Shown { kind: "parameter", message: e.to_string(), name: &e.name, value: e.value.repr(), rule: &e.rule, source: e.source.as_deref() })
}

fn core_error(e: Error) -> JsValue {
    match e {
        Error::Param(p) => {
            let value = error::Raw::Float(p.value);
            text_error(&TextError::new(&p.name, value, p.rule, None))
        }
        Error::Simulation(s) => {
            #[derive(Serialize)]
            struct Failed {
                kind: &'static str,
                message: String,
                time_s: f64,
            }
            js(&Failed { kind: "simulation", message: s.to_string(), time_s: s.time_s })
        }
    }
}

/// Installs the panic hook that keeps the message for [`last_panic`].
#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| LAST_PANIC.with(|p| *p.borrow_mut() = info.to_string())));
}

/// The message of the last panic (the run that trapped), or "".
#[wasm_bindgen]
pub fn last_panic() -> String {
    LAST_PANIC.with(|p| p.borrow().clone())
}

/// Every parameter's declaration, in the core's order (as `rockdrill params --json` lists them).
#[wasm_bindgen]
pub fn parameter_specs() -> JsValue {
    #[derive(Serialize)]
    struct Spec {
        name: &'static str,
        unit: &'static str,
        display_unit: &'static str,
        symbol: &'static str,
        group: &'static str,
        min: f64,
        max: f64,
        min_exclusive: bool,
        rule: String,
        description: &'static str,
        options: &'static [&'static str],
        /// The range in the display unit, as a bare number there reads.
        display_min: f64,
        display_max: f64,
    }
    let specs: Vec<Spec> = SPECS
        .iter()
        .map(|s| Spec {
            name: s.name, unit: s.unit, display_unit: s.display_unit, symbol: s.symbol, group: s.group, min: s.min, max: s.max,
            min_exclusive: s.min_exclusive, rule: s.rule(), description: s.description, options: s.options,
            display_min: convert::display_value(s.min, s), display_max: convert::display_value(s.max, s),
        })
        .collect();
    js(&specs)
}

/// The outputs as the core declares them: blow fields, steady metrics, derived series columns
/// (each: name, unit, key, display_unit, factor, format, label, description) and the energy
/// terms (key, kind, description).
#[wasm_bindgen]
pub fn output_specs() -> JsValue {
    #[derive(Serialize)]
    struct Out {
        name: &'static str,
        unit: &'static str,
        key: &'static str,
        display_unit: &'static str,
        factor: f64,
        format: &'static str,
        label: &'static str,
        description: &'static str,
    }
    let list = |specs: &[OutputSpec]| -> Vec<Out> {
        specs.iter().map(|s| Out { name: s.name, unit: s.unit, key: s.key, display_unit: s.display_unit, factor: s.factor, format: s.format, label: s.label, description: s.description }).collect()
    };
    let energy: Vec<(&str, &str, &str)> = POWER_TERMS
        .iter()
        .map(|(k, kind, d)| (*k, match kind { EnergyKind::Input => "input", EnergyKind::Loss => "loss", EnergyKind::Storage => "storage" }, *d))
        .collect();
    #[derive(Serialize)]
    struct All {
        blow: Vec<Out>,
        summary: Vec<Out>,
        series: Vec<Out>,
        energy: Vec<(&'static str, &'static str, &'static str)>,
    }
    js(&All { blow: list(BLOW_FIELDS), summary: list(SUMMARY_METRICS), series: list(DERIVED), energy })
}

/// The units a value may carry here: [unit, SI unit, factor to SI].
#[wasm_bindgen]
pub fn known_units() -> JsValue {
    js(units::KNOWN)
}

/// Registers the built-in sets: an object {name: TOML text}.
#[wasm_bindgen]
pub fn set_builtin_sets(sets: JsValue) -> Result<(), JsValue> {
    let sets: Vec<(String, String)> = serde_wasm_bindgen::from_value::<std::collections::BTreeMap<String, String>>(sets)
        .map_err(|e| JsValue::from_str(&format!("built-in sets: {e}")))?
        .into_iter()
        .collect();
    BUILTINS.with(|b| *b.borrow_mut() = sets);
    Ok(())
}

/// The SI value of `text` given for `name` in `si_unit` (a bare number in `bare_unit`): for the
/// page's run options (`duration`).
#[wasm_bindgen]
pub fn quantity(name: &str, text: &str, si_unit: &str, bare_unit: &str) -> Result<f64, JsValue> {
    units::to_si(name, &error::Raw::Text(text.into()), si_unit, bare_unit, None, &format!("1 {si_unit}")).map_err(|e| text_error(&e))
}

/// A drill description: a built-in set or a drill file, changed by name or symbol.
#[wasm_bindgen]
pub struct ExplorerDrill {
    inner: Drill,
}

#[wasm_bindgen]
impl ExplorerDrill {
    /// A built-in set by name (after [`set_builtin_sets`]).
    pub fn builtin(name: &str) -> Result<ExplorerDrill, JsValue> {
        BUILTINS.with(|b| drill_file::builtin(name, &b.borrow())).map(|inner| ExplorerDrill { inner }).map_err(|e| text_error(&e))
    }

    /// A drill file's text, named `file_name` in messages.
    pub fn from_file(text: &str, file_name: &str) -> Result<ExplorerDrill, JsValue> {
        BUILTINS.with(|b| drill_file::read(text, file_name, &b.borrow())).map(|inner| ExplorerDrill { inner }).map_err(|e| text_error(&e))
    }

    /// A new drill with `changes` ([[key, text], ...]) applied. `given_as`: "--set" words the
    /// messages as the CLI's `--set`; none: as the page's controls (a value's message names no
    /// source, a cross-parameter one names the changes).
    pub fn with_changes(&self, changes: JsValue, given_as: Option<String>) -> Result<ExplorerDrill, JsValue> {
        let changes: Vec<(String, String)> = serde_wasm_bindgen::from_value(changes).map_err(|e| JsValue::from_str(&format!("changes must be [[name, text], ...]: {e}")))?;
        let how = match given_as.as_deref() {
            Some("--set") => GivenAs::Set,
            Some(other) => GivenAs::Named(other),
            None => GivenAs::Controls,
        };
        self.inner.with_changes(&changes, how).map(|inner| ExplorerDrill { inner }).map_err(|e| text_error(&e))
    }

    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.inner.name.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn title(&self) -> String {
        self.inner.title.clone()
    }

    #[wasm_bindgen(getter)]
    pub fn source(&self) -> String {
        self.inner.source.clone()
    }

    /// Every entry, in the core's order: {name, value (SI), display (in the display unit, or
    /// the option's name), provenance, note, given}.
    pub fn entries(&self) -> JsValue {
        #[derive(Serialize)]
        struct Row<'a> {
            name: &'static str,
            value: f64,
            display: String,
            provenance: &'a str,
            note: &'a str,
            given: &'a str,
        }
        let rows: Vec<Row> = SPECS
            .iter()
            .zip(&self.inner.entries)
            .map(|(s, e)| Row {
                name: s.name, value: e.value,
                display: s.option(e.value).map(str::to_string).unwrap_or_else(|| pyfmt::general(convert::display_value(e.value, s), 15)),
                provenance: &e.provenance, note: &e.note, given: &e.given,
            })
            .collect();
        js(&rows)
    }

    /// SI values in the core's order.
    pub fn values(&self) -> Vec<f64> {
        self.inner.values()
    }

    /// The drill as a TOML file `rockdrill` loads.
    pub fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// Runs the drill. `options`: {duration_s, output_interval_s, method, rtol, atol,
    /// stop_at_steady, record_gauge, max_wall_time_s}, each optional; `progress(t)` is called
    /// every few thousand steps with the simulated time, and a `false` from it stops the run
    /// ("interrupted").
    pub fn simulate(&self, options: JsValue, progress: Option<Function>) -> Result<Object, JsValue> {
        let o = run_options(&options)?;
        let p = self.inner.params().map_err(|e| text_error(&e))?;
        let mut check = |t: f64| match &progress {
            // a callback that throws stops the run too
            Some(f) => f.call1(&JsValue::NULL, &JsValue::from_f64(t)).is_ok_and(|v| v != JsValue::FALSE),
            None => true,
        };
        let outcome = rockdrill_core::simulate_with_progress(&p, &o, &mut check).map_err(|e| core_error(e))?;
        Ok(outcome::to_js(&outcome, &self.inner.name))
    }
}

fn option(options: &JsValue, key: &str) -> Option<JsValue> {
    Reflect::get(options, &JsValue::from_str(key)).ok().filter(|v| !v.is_undefined() && !v.is_null())
}

fn run_options(options: &JsValue) -> Result<Options, JsValue> {
    let mut o = Options::default();
    if options.is_undefined() || options.is_null() {
        return Ok(o);
    }
    let bad = |name: &str, rule: &str| text_error(&TextError::new(name, error::Raw::Other(format!("{options:?}")), rule, None));
    let number = |key: &str| option(options, key).map(|v| v.as_f64().ok_or_else(|| bad(key, "must be a number")));
    let flag = |key: &str| option(options, key).map(|v| v.as_bool().ok_or_else(|| bad(key, "must be true or false")));
    if let Some(v) = number("duration_s") { o.duration_s = v?; }
    if let Some(v) = number("output_interval_s") { o.output_interval_s = Some(v?); }
    if let Some(v) = number("rtol") { o.rtol = v?; }
    if let Some(v) = number("atol") { o.atol = v?; }
    if let Some(v) = number("max_wall_time_s") { o.max_wall_time_s = v?; }
    if let Some(v) = flag("stop_at_steady") { o.stop_at_steady = v?; }
    if let Some(v) = flag("record_gauge") { o.record_gauge = v?; }
    if let Some(v) = option(options, "method") {
        let name = v.as_string().unwrap_or_default();
        o.method = Method::parse(&name).ok_or_else(|| bad("method", "must be bdf or esdirk34"))?;
    }
    let known = ["duration_s", "output_interval_s", "rtol", "atol", "max_wall_time_s", "stop_at_steady", "record_gauge", "method"];
    for key in Object::keys(&Object::from(options.clone())).iter().filter_map(|k| k.as_string()) {
        if !known.contains(&key.as_str()) {
            return Err(bad(&key, &format!("is not a run option (one of {})", known.join(", "))));
        }
    }
    Ok(o)
}
