//! One value given under a name or symbol, checked and converted to SI as params.py `convert`
//! does: a bare number is SI under a canonical name and in the display unit under a symbol; a
//! choice parameter is given by its option's name; a value out of range is refused with the
//! range in the unit it was typed in.

use crate::error::{Raw, TextError};
use crate::names::{resolve, spec};
use crate::pyfmt::general;
use crate::units::{from_si, number_and_unit, to_si};
use rockdrill_core::ParamSpec;

pub fn convert(key: &str, raw: &Raw, source: Option<&str>) -> Result<f64, TextError> {
    let name = resolve(key, source, Some(raw))?;
    let spec = spec(name).expect("a resolved name");
    if !spec.options.is_empty() {
        return option_index(spec, raw, source);
    }
    let bare = if key != name { spec.display_unit } else { spec.unit };
    let value = to_si(name, raw, spec.unit, bare, source, "28.5 mm")?;
    let low_ok = if spec.min_exclusive { value > spec.min } else { value >= spec.min };
    if !(low_ok && value <= spec.max) {
        return Err(TextError::new(name, raw.clone(), range_rule(spec, &typed_unit(raw, bare)), source));
    }
    Ok(value)
}

/// The unit `raw` was given in: its own, else the unit of a bare number.
fn typed_unit(raw: &Raw, bare: &str) -> String {
    if let Raw::Text(t) = raw {
        if let Some((_, unit)) = number_and_unit(t).filter(|(_, u)| !u.is_empty()) {
            return unit;
        }
    }
    bare.to_string()
}

/// The range in the unit typed, then in SI as the core words it: "must be in (0, 1000] mm
/// (that is (0, 1] m)".
pub fn range_rule(spec: &ParamSpec, unit: &str) -> String {
    let rule = spec.rule();
    if spec.unit.is_empty() || unit == spec.unit {
        return rule;
    }
    let (Some(lo), Some(hi)) = (from_si(spec.min, spec.unit, unit), from_si(spec.max, spec.unit, unit)) else { return rule };
    let open = if spec.min_exclusive { "(" } else { "[" };
    format!("must be in {open}{}, {}] {unit} (that is {})", general(lo, 6), general(hi, 6), rule.strip_prefix("must be in ").unwrap_or(&rule))
}

fn option_index(spec: &ParamSpec, raw: &Raw, source: Option<&str>) -> Result<f64, TextError> {
    let text = match raw {
        Raw::Text(t) => Some(t.trim()),
        _ => None,
    };
    match text.and_then(|t| spec.options.iter().position(|o| *o == t)) {
        Some(i) => Ok(i as f64),
        None => Err(TextError::new(spec.name, raw.clone(), spec.rule(), source)),
    }
}

/// An SI value as people read it: the display value to six digits with the unit, or the option.
pub fn shown(value: f64, spec: &ParamSpec) -> String {
    if let Some(o) = spec.option(value) {
        return o.to_string();
    }
    let v = display_value(value, spec);
    let unit = if spec.display_unit.is_empty() { String::new() } else { format!(" {}", spec.display_unit) };
    format!("{}{unit}", general(v, 6))
}

/// The SI value in the display unit (in SI if the display unit were not one this table knows:
/// a test keeps every declared one known).
pub fn display_value(value: f64, spec: &ParamSpec) -> f64 {
    if spec.display_unit.is_empty() {
        return value;
    }
    from_si(value, spec.unit, spec.display_unit).unwrap_or(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(key: &str, text: &str) -> String {
        convert(key, &Raw::Text(text.into()), Some("--set")).unwrap_err().to_string()
    }

    #[test]
    fn every_display_unit_is_known() {
        for s in rockdrill_core::SPECS.iter().filter(|s| !s.display_unit.is_empty()) {
            assert!(from_si(1.0, s.unit, s.display_unit).is_some(), "{}: {} is not in units::KNOWN", s.name, s.display_unit);
        }
    }

    #[test]
    fn messages_read_as_the_clis() {
        assert_eq!(msg("S_R", "-3"), "return_signal_position_m = '-3' (in --set): must be in (0, 1000] mm (that is (0, 1] m)");
        assert_eq!(msg("valve_topology", "triple"), "valve_topology = 'triple' (in --set): must be one of differential, double_pilot");
        assert_eq!(msg("P_H", "6 mm"), "hp_precharge_Pa = '6 mm' (in --set): unit 'mm' is not a pressure (expected a unit convertible to Pa)");
        assert_eq!(convert("S_R", &Raw::Text("30.5".into()), None), Ok(30.5e-3));
        assert_eq!(convert("return_signal_position_m", &Raw::Text("0.0305".into()), None), Ok(0.0305));
        assert_eq!(convert("valve_topology", &Raw::Text(" double_pilot ".into()), None), Ok(1.0));
    }
}
