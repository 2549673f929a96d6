//! Values with units as the CLI reads them ("28.5 mm", "6MPa", "140 L/min"), converted once to
//! the parameter's SI unit. The units are those of `python/rockdrill/units.py`'s `KNOWN` (the
//! display units and the usual ways of writing them; a test checks the two tables are equal);
//! the CLI hands any other unit to pint, which the browser does not have.

use crate::error::{Raw, TextError};

/// Python's litre, `0.1 ** 3` (a cubic decimetre in floating point), to the last bit.
const LITRE: f64 = 0.0010000000000000002;

/// unit as written -> (SI unit, factor to SI)
pub static KNOWN: &[(&str, &str, f64)] = &[
    ("m", "m", 1.0), ("cm", "m", 1e-2), ("mm", "m", 1e-3), ("um", "m", 1e-6), ("µm", "m", 1e-6),
    ("m^2", "m^2", 1.0), ("cm^2", "m^2", 1e-4), ("mm^2", "m^2", 1e-6),
    ("m^3", "m^3", 1.0), ("L", "m^3", LITRE), ("l", "m^3", LITRE), ("mL", "m^3", 1e-3 * LITRE),
    ("ml", "m^3", 1e-3 * LITRE), ("cm^3", "m^3", 1e-3 * LITRE), ("cc", "m^3", 1e-3 * LITRE),
    ("m^3/s", "m^3/s", 1.0), ("L/min", "m^3/s", LITRE / 60.0), ("l/min", "m^3/s", LITRE / 60.0), ("L/s", "m^3/s", LITRE),
    ("Pa", "Pa", 1.0), ("kPa", "Pa", 1e3), ("MPa", "Pa", 1e6), ("GPa", "Pa", 1e9), ("bar", "Pa", 1e5),
    ("N", "N", 1.0), ("kN", "N", 1e3),
    ("N/m", "N/m", 1.0), ("kN/m", "N/m", 1e3), ("MN/m", "N/m", 1e6), ("GN/m", "N/m", 1e9), ("N/mm", "N/m", 1e3),
    ("kg", "kg", 1.0), ("g", "kg", 1e-3),
    ("kg/m^3", "kg/m^3", 1.0),
    ("Pa*s", "Pa*s", 1.0), ("mPa*s", "Pa*s", 1e-3),
    ("m/s", "m/s", 1.0), ("s/m", "s/m", 1.0),
    ("s", "s", 1.0), ("ms", "s", 1e-3),
    ("deg", "deg", 1.0),
];

fn known(unit: &str) -> Option<(&'static str, f64)> {
    KNOWN.iter().find(|k| k.0 == unit).map(|k| (k.1, k.2))
}

/// The factor from `unit` to `si_unit`, if both are known and of one kind.
pub fn factor(unit: &str, si_unit: &str) -> Option<f64> {
    if unit == si_unit {
        return Some(1.0);
    }
    known(unit).filter(|k| k.0 == si_unit).map(|k| k.1)
}

fn dimension_name(unit: &str) -> String {
    let name = match unit {
        "m" => "a length", "Pa" => "a pressure", "kg" => "a mass", "m^3" => "a volume", "m^3/s" => "a volume flow",
        "m/s" => "a velocity", "s" => "a time", "N/m" => "a stiffness", "Pa*s" => "a dynamic viscosity",
        "kg/m^3" => "a density", "deg" => "an angle", "s/m" => "an inverse velocity",
        other => return format!("in {other}"),
    };
    name.into()
}

/// Python's `float(text)`: surrounding blanks, a sign, inf/nan, and underscores between digits.
pub fn py_float(text: &str) -> Option<f64> {
    let t = text.trim();
    let bytes = t.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        if b == b'_' && !(i > 0 && bytes[i - 1].is_ascii_digit() && bytes.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            return None;
        }
    }
    let plain: String = t.chars().filter(|&c| c != '_').collect();
    let unsigned = plain.trim_start_matches(['+', '-']);
    if plain.len() - unsigned.len() > 1 {
        return None;
    }
    let word = unsigned.to_ascii_lowercase();
    if matches!(word.as_str(), "inf" | "infinity" | "nan") {
        return plain.parse().ok();
    }
    // Rust would also read "infinity" spelled otherwise and hex-free forms alike; what is left
    // is digits, a point and an exponent, as Python reads them
    if unsigned.is_empty() || !unsigned.bytes().all(|b| b.is_ascii_digit() || matches!(b, b'.' | b'e' | b'E' | b'+' | b'-')) {
        return None;
    }
    plain.parse().ok()
}

/// '28.5 mm' and '28.5mm' -> ("28.5", "mm"); '28.5' -> ("28.5", ""); None if `text` does not
/// start with a number (units.py `number_and_unit`).
pub fn number_and_unit(text: &str) -> Option<(String, String)> {
    let text = text.trim();
    let mut parts = text.splitn(2, char::is_whitespace);
    if let Some(first) = parts.next().filter(|p| !p.is_empty()) {
        if py_float(first).is_some() {
            return Some((first.to_string(), parts.next().unwrap_or("").trim().to_string()));
        }
    }
    glued(text)
}

/// A number as Python writes it with a unit glued on ("26mm", "1e-3m"): the unit starts with a
/// letter or %, not with an exponent's e (units.py `_GLUED`).
fn glued(text: &str) -> Option<(String, String)> {
    let c: Vec<char> = text.chars().collect();
    let mut i = 0;
    if i < c.len() && (c[i] == '+' || c[i] == '-') {
        i += 1;
    }
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < c.len() && c[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - s
    };
    let whole = digits(&mut i);
    if whole > 0 {
        if i < c.len() && c[i] == '.' {
            i += 1;
            digits(&mut i);
        }
    } else {
        if !(i < c.len() && c[i] == '.') {
            return None;
        }
        i += 1;
        if digits(&mut i) == 0 {
            return None;
        }
    }
    let exponent_at = |j: usize| {
        let mut k = j;
        if k < c.len() && (c[k] == 'e' || c[k] == 'E') {
            k += 1;
            if k < c.len() && (c[k] == '+' || c[k] == '-') {
                k += 1;
            }
            let s = k;
            while k < c.len() && c[k].is_ascii_digit() {
                k += 1;
            }
            if k > s {
                return Some(k);
            }
        }
        None
    };
    if let Some(k) = exponent_at(i) {
        i = k;
    }
    let number: String = c[..i].iter().collect();
    while i < c.len() && c[i].is_whitespace() {
        i += 1;
    }
    if exponent_at(i).is_some() {
        return None;
    }
    let first = *c.get(i)?;
    if !(first == '%' || (first.is_alphabetic() && first != '_')) {
        return None;
    }
    Some((number, c[i..].iter().collect::<String>().trim().to_string()))
}

/// The SI value of `value` given for `name` (units.py `to_si`): a bare number is in
/// `bare_unit`; `example` is shown when text is not a number.
pub fn to_si(name: &str, value: &Raw, si_unit: &str, bare_unit: &str, source: Option<&str>, example: &str) -> Result<f64, TextError> {
    let err = |rule: String| TextError::new(name, value.clone(), rule, source);
    let (magnitude, unit) = match value {
        Raw::Bool(_) => return Err(err("must be a number, optionally with a unit (not true/false)".into())),
        Raw::Int(i) => (*i as f64, bare_unit.to_string()),
        Raw::Float(x) => (*x, bare_unit.to_string()),
        Raw::Text(text) => match py_float(text) {
            Some(x) => (x, bare_unit.to_string()),
            None => match number_and_unit(text.trim()) {
                Some((n, u)) => (py_float(&n).expect("a number"), u),
                None => return Err(err(format!("must be a number, optionally followed by a unit, e.g. '{example}'"))),
            },
        },
        _ => return Err(err("must be a number, optionally with a unit".into())),
    };
    if !magnitude.is_finite() {
        return Err(err("must be a finite number".into()));
    }
    if si_unit.is_empty() {
        return match unit.as_str() {
            "" | "1" | "dimensionless" => Ok(magnitude),
            "%" => Ok(magnitude / 100.0),
            _ => Err(err("is dimensionless: give a plain number (or %)".into())),
        };
    }
    if let Some(f) = factor(&unit, si_unit) {
        return Ok(magnitude * f);
    }
    if known(&unit).is_some() || unit.is_empty() {
        return Err(err(format!("unit '{unit}' is not {} (expected a unit convertible to {si_unit})", dimension_name(si_unit))));
    }
    Err(err(format!("unknown unit '{unit}' (expected a unit convertible to {si_unit})")))
}

/// An SI value in `unit` (a known unit of the same kind).
pub fn from_si(value: f64, si_unit: &str, unit: &str) -> Option<f64> {
    if si_unit.is_empty() || unit == si_unit {
        return Some(value);
    }
    factor(unit, si_unit).map(|f| value / f)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn si(text: &str, unit: &str, bare: &str) -> Result<f64, String> {
        to_si("x", &Raw::Text(text.into()), unit, bare, None, "28.5 mm").map_err(|e| e.rule)
    }

    #[test]
    fn numbers_and_units_split_as_the_cli_splits_them() {
        let split = |t: &str| number_and_unit(t).map(|(a, b)| (a, b));
        assert_eq!(split("28.5 mm"), Some(("28.5".into(), "mm".into())));
        assert_eq!(split("26mm"), Some(("26".into(), "mm".into())));
        assert_eq!(split("1e-3m"), Some(("1e-3".into(), "m".into())));
        assert_eq!(split("6:8:3MPa"), None);
        assert_eq!(split("28.5.3 mm"), None);
        assert_eq!(split("1e-3.5m"), None);
        assert_eq!(split("2GB"), Some(("2".into(), "GB".into())));
        assert_eq!(split("5 %"), Some(("5".into(), "%".into())));
    }

    #[test]
    fn values_convert_to_si() {
        assert_eq!(si("28.5", "m", "mm"), Ok(28.5e-3));
        assert_eq!(si("140 L/min", "m^3/s", "L/min"), Ok(140.0 * LITRE / 60.0));
        assert_eq!(si("6MPa", "Pa", "MPa"), Ok(6e6));
        assert_eq!(si("1_000", "Pa", "Pa"), Ok(1000.0));
        assert_eq!(si("10 %", "", ""), Ok(0.1));
        assert!(si("6 MPa", "m", "mm").unwrap_err().starts_with("unit 'MPa' is not a length"));
        assert!(si("6 furlong", "m", "mm").unwrap_err().starts_with("unknown unit 'furlong'"));
        assert!(si("inf", "m", "mm").unwrap_err().contains("finite"));
        assert!(si("abc", "m", "mm").unwrap_err().contains("e.g. '28.5 mm'"));
        assert!(si("3 mm", "", "").unwrap_err().contains("dimensionless"));
    }
}
