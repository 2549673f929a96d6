//! modelDescription.xml for FMI 2.0 and 3.0, from the variable table and the parameter
//! declaration: every parameter with its SI unit, range, description and the chosen set's
//! value as start value; and the start-value resource the binary reads at instantiation.

use crate::units::base_unit;
use crate::variables::{token, Port, BACK_PRESSURE, BLOW_COUNT, FIRST_PARAMETER, INPUTS, REAL_OUTPUTS, SUPPLY_FLOW, TIME};
use rockdrill_core::{Model, ParamError, Params, SPECS};
use std::fmt::Write;

/// The binary's name in the archive (`binaries/<platform>/rockdrill.so`) and its API prefix.
pub const MODEL_IDENTIFIER: &str = "rockdrill";

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fmi {
    V2,
    V3,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Shortest text that reads back as the same double.
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// A parameter set the drill model accepts (ranges, geometry, model rules).
fn checked(values: &[f64]) -> Result<Params, ParamError> {
    let p = Params::from_slice(values)?;
    Model::new(&p)?;
    Ok(p)
}

fn unit_definitions(xml: &mut String) {
    let mut units: Vec<&str> = SPECS.iter().map(|s| s.unit).chain(all_ports().map(|p| p.unit)).filter(|u| !u.is_empty()).collect();
    units.sort();
    units.dedup();
    xml.push_str("  <UnitDefinitions>\n");
    for u in units {
        let b = base_unit(u).expect("every unit is known (tested)");
        let mut attrs = String::new();
        for (name, e) in [("kg", b.kg), ("m", b.m), ("s", b.s), ("rad", b.rad)] {
            if e != 0 {
                write!(attrs, " {name}=\"{e}\"").unwrap();
            }
        }
        if b.factor != 1.0 {
            write!(attrs, " factor=\"{}\"", num(b.factor)).unwrap();
        }
        writeln!(xml, "    <Unit name=\"{}\"><BaseUnit{attrs}/></Unit>", escape(u)).unwrap();
    }
    xml.push_str("  </UnitDefinitions>\n");
}

fn all_ports() -> impl Iterator<Item = Port> {
    [TIME].into_iter().chain(INPUTS).chain(REAL_OUTPUTS.iter().map(|o| o.port)).chain([BLOW_COUNT])
}

fn unit_attr(unit: &str) -> String {
    if unit.is_empty() { String::new() } else { format!(" unit=\"{}\"", escape(unit)) }
}

/// What every parameter's description says: its meaning and its range rule.
fn parameter_description(i: usize) -> String {
    let s = &SPECS[i];
    let mut d = format!("{}; {}", s.description, s.rule());
    if s.name == "pump_flow_m3_s" {
        d.push_str(&format!(" (in the FMU: the start of input {}; it also sizes the relief valve and return line)", SUPPLY_FLOW.name));
    } else if s.name == "return_back_pressure_Pa" {
        d.push_str(&format!(" (in the FMU: the start of input {})", BACK_PRESSURE.name));
    }
    d
}

/// The model description of the drill with parameter `values` (in `SPECS` order).
pub fn model_description(fmi: Fmi, values: &[f64], model_name: &str, description: &str) -> Result<String, ParamError> {
    let p = checked(values)?;
    let inputs = [p.pump_flow_m3_s, p.return_back_pressure_Pa];
    let mut x = String::new();
    let head = format!(
        "modelName=\"{}\" description=\"{}\" generationTool=\"rockdrill {}\" variableNamingConvention=\"flat\"",
        escape(model_name), escape(description), env!("CARGO_PKG_VERSION")
    );
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    match fmi {
        Fmi::V2 => {
            writeln!(x, "<fmiModelDescription fmiVersion=\"2.0\" {head} guid=\"{}\" numberOfEventIndicators=\"0\">", token()).unwrap();
            writeln!(x, "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" canHandleVariableCommunicationStepSize=\"true\" canNotUseMemoryManagementFunctions=\"true\" canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\"/>").unwrap();
        }
        Fmi::V3 => {
            writeln!(x, "<fmiModelDescription fmiVersion=\"3.0\" {head} instantiationToken=\"{}\">", token()).unwrap();
            writeln!(x, "  <CoSimulation modelIdentifier=\"{MODEL_IDENTIFIER}\" canHandleVariableCommunicationStepSize=\"true\" canGetAndSetFMUState=\"false\" canSerializeFMUState=\"false\" hasEventMode=\"false\" providesIntermediateUpdate=\"false\"/>").unwrap();
        }
    }
    unit_definitions(&mut x);
    x.push_str("  <LogCategories>\n    <Category name=\"logStatusError\" description=\"Refused values and failed steps\"/>\n  </LogCategories>\n");
    x.push_str("  <DefaultExperiment startTime=\"0\" stopTime=\"1\" stepSize=\"1e-3\"/>\n");
    x.push_str("  <ModelVariables>\n");
    // (value reference, FMI 2.0 index) of the outputs, for the model structure
    let mut outputs = Vec::new();
    let mut index = 0;
    let mut var = |x: &mut String, (name, vr, description): (&str, u32, &str), kind: &str, attrs: &str| {
        index += 1;
        let head = format!("name=\"{name}\" valueReference=\"{vr}\" description=\"{}\"", escape(description));
        match fmi {
            Fmi::V2 => {
                let (fmi2_type, type_attrs, var_attrs) = split_v2(kind, attrs);
                writeln!(x, "    <ScalarVariable {head}{var_attrs}><{fmi2_type}{type_attrs}/></ScalarVariable>").unwrap();
            }
            Fmi::V3 => writeln!(x, "    <{kind} {head}{attrs}/>").unwrap(),
        }
        index
    };
    let port = |p: &Port| (p.name, p.vr, p.description);
    if fmi == Fmi::V3 {
        var(&mut x, port(&TIME), "Float64", " causality=\"independent\" variability=\"continuous\" unit=\"s\"");
    }
    for (p, start) in INPUTS.iter().zip(inputs) {
        var(&mut x, port(p), "Float64", &format!(" causality=\"input\" variability=\"continuous\" start=\"{}\"{}", num(start), unit_attr(p.unit)));
    }
    for o in &REAL_OUTPUTS {
        let i = var(&mut x, port(&o.port), "Float64", &format!(" causality=\"output\" variability=\"continuous\" initial=\"calculated\"{}", unit_attr(o.port.unit)));
        outputs.push((o.port.vr, i));
    }
    let int = if fmi == Fmi::V2 { "Integer" } else { "Int32" };
    let i = var(&mut x, port(&BLOW_COUNT), int, " causality=\"output\" variability=\"discrete\" initial=\"calculated\"");
    outputs.push((BLOW_COUNT.vr, i));
    for (k, (s, v)) in SPECS.iter().zip(values).enumerate() {
        let attrs = format!(" causality=\"parameter\" variability=\"fixed\" start=\"{}\" min=\"{}\" max=\"{}\"{}", num(*v), num(s.min), num(s.max), unit_attr(s.unit));
        var(&mut x, (s.name, FIRST_PARAMETER + k as u32, &parameter_description(k)), "Float64", &attrs);
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    // no output depends directly on an input: inputs act through the integrated state
    match fmi {
        Fmi::V2 => {
            x.push_str("    <Outputs>\n");
            for (_, i) in &outputs {
                writeln!(x, "      <Unknown index=\"{i}\" dependencies=\"\"/>").unwrap();
            }
            x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
            for (_, i) in &outputs {
                writeln!(x, "      <Unknown index=\"{i}\"/>").unwrap();
            }
            x.push_str("    </InitialUnknowns>\n");
        }
        Fmi::V3 => {
            for (vr, _) in &outputs {
                writeln!(x, "    <Output valueReference=\"{vr}\" dependencies=\"\"/>").unwrap();
            }
            for (vr, _) in &outputs {
                writeln!(x, "    <InitialUnknown valueReference=\"{vr}\"/>").unwrap();
            }
        }
    }
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    Ok(x)
}

/// FMI 2.0 splits a variable's attributes between `<ScalarVariable>` (causality, variability,
/// initial) and its type element (start, unit, min, max).
fn split_v2(kind: &str, attrs: &str) -> (&'static str, String, String) {
    let fmi2_type = if kind == "Float64" { "Real" } else { "Integer" };
    let (mut on_type, mut on_var) = (String::new(), String::new());
    for a in attrs.split(' ').filter(|a| !a.is_empty()) {
        let key = a.split('=').next().unwrap_or("");
        let target = if matches!(key, "causality" | "variability" | "initial") { &mut on_var } else { &mut on_type };
        target.push(' ');
        target.push_str(a);
    }
    (fmi2_type, on_type, on_var)
}

/// Name of the start-value resource, under `resources/`.
pub const START_VALUES: &str = "parameters.txt";

/// The start-value resource: one `name = value` line per parameter, in `SPECS` order.
pub fn start_values(values: &[f64]) -> Result<String, ParamError> {
    checked(values)?;
    let mut s = String::from("# rockdrill FMU start values (SI), read at instantiation\n");
    for (spec, v) in SPECS.iter().zip(values) {
        writeln!(s, "{} = {}", spec.name, num(*v)).unwrap();
    }
    Ok(s)
}

/// Reads [`start_values`] back; every parameter must be there exactly once.
pub fn read_start_values(text: &str) -> Result<Vec<f64>, String> {
    let mut values = vec![f64::NAN; SPECS.len()];
    for (n, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#')) {
        let bad = |why: &str| format!("{START_VALUES} line {}: {why}: '{line}'", n + 1);
        let (name, value) = line.split_once('=').ok_or_else(|| bad("expected 'name = value'"))?;
        let i = SPECS.iter().position(|s| s.name == name.trim()).ok_or_else(|| bad("unknown parameter"))?;
        values[i] = value.trim().parse::<f64>().map_err(|_| bad("not a number"))?;
    }
    if let Some(i) = values.iter().position(|v| v.is_nan()) {
        return Err(format!("{START_VALUES}: no value for parameter '{}'", SPECS[i].name));
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rockdrill_core::params::test_drill;

    #[test]
    fn start_values_read_back_exactly() {
        let v = test_drill().to_vec();
        assert_eq!(read_start_values(&start_values(&v).unwrap()).unwrap(), v);
        let missing = start_values(&v).unwrap().replace("piston_mass_kg", "# piston_mass_kg");
        assert!(read_start_values(&missing).unwrap_err().contains("piston_mass_kg"));
    }

    #[test]
    fn description_declares_every_parameter_with_its_start_value() {
        let v = test_drill().to_vec();
        for fmi in [Fmi::V2, Fmi::V3] {
            let xml = model_description(fmi, &v, "test", "a & b").unwrap();
            for (s, value) in SPECS.iter().zip(&v) {
                assert!(xml.contains(&format!("name=\"{}\"", s.name)), "{}", s.name);
                assert!(xml.contains(&format!("start=\"{}\"", num(*value))), "{}", s.name);
            }
            assert!(xml.contains("a &amp; b"));
        }
    }

    #[test]
    fn bad_sets_are_refused_by_name() {
        let mut v = test_drill().to_vec();
        let i = SPECS.iter().position(|s| s.name == "piston_mass_kg").unwrap();
        v[i] = -1.0;
        assert_eq!(model_description(Fmi::V2, &v, "x", "").unwrap_err().name, "piston_mass_kg");
    }
}
