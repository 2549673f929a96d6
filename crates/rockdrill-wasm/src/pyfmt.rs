//! Numbers and text as Python shows them (`repr`, `format(x, ".6g")`), so that the browser's
//! messages read as the CLI's, character for character.

/// Python's `repr(x)` of a float: the shortest digits that read back, in exponent form below
/// 1e-4 and from 1e16 on.
pub fn float_repr(x: f64) -> String {
    if let Some(s) = special(x) {
        return s;
    }
    if x == 0.0 {
        return if x.is_sign_negative() { "-0.0" } else { "0.0" }.into();
    }
    let (negative, digits, exp) = shortest(x);
    let sign = if negative { "-" } else { "" };
    if !(-4..16).contains(&exp) {
        return format!("{sign}{}e{}{:02}", mantissa(&digits), if exp < 0 { '-' } else { '+' }, exp.abs());
    }
    format!("{sign}{}", positional(&digits, exp, true))
}

/// Python's `format(x, f".{precision}g")`.
pub fn general(x: f64, precision: usize) -> String {
    if let Some(s) = special(x) {
        return s;
    }
    let p = precision.max(1);
    if x == 0.0 {
        return if x.is_sign_negative() { "-0" } else { "0" }.into();
    }
    let sci = format!("{:.*e}", p - 1, x.abs());
    let (m, e) = sci.split_once('e').expect("exponent form");
    let exp: i32 = e.parse().expect("an exponent");
    let digits: String = m.chars().filter(char::is_ascii_digit).collect();
    let digits = digits.trim_end_matches('0');
    let digits = if digits.is_empty() { "0" } else { digits };
    let sign = if x < 0.0 { "-" } else { "" };
    if exp < -4 || exp >= p as i32 {
        return format!("{sign}{}e{}{:02}", mantissa(digits), if exp < 0 { '-' } else { '+' }, exp.abs());
    }
    format!("{sign}{}", positional(digits, exp, false))
}

/// Python's `repr(s)` of a string: single quotes unless the text holds one and no double one.
pub fn str_repr(s: &str) -> String {
    let quote = if s.contains('\'') && !s.contains('"') { '"' } else { '\'' };
    let mut out = String::with_capacity(s.len() + 2);
    out.push(quote);
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c == quote => {
                out.push('\\');
                out.push(c);
            }
            c if (c as u32) < 0x20 || c as u32 == 0x7f => out.push_str(&format!("\\x{:02x}", c as u32)),
            c => out.push(c),
        }
    }
    out.push(quote);
    out
}

fn special(x: f64) -> Option<String> {
    if x.is_nan() {
        Some("nan".into())
    } else if x.is_infinite() {
        Some(if x > 0.0 { "inf" } else { "-inf" }.into())
    } else {
        None
    }
}

/// (negative, significant digits, decimal exponent of the first digit) of the shortest
/// round-trip representation.
fn shortest(x: f64) -> (bool, String, i32) {
    let sci = format!("{:e}", x.abs());
    let (m, e) = sci.split_once('e').expect("exponent form");
    (x < 0.0, m.chars().filter(char::is_ascii_digit).collect(), e.parse().expect("an exponent"))
}

fn mantissa(digits: &str) -> String {
    if digits.len() > 1 { format!("{}.{}", &digits[..1], &digits[1..]) } else { digits.to_string() }
}

/// The digits laid out without an exponent; `point_zero`: a whole number keeps ".0" (repr).
fn positional(digits: &str, exp: i32, point_zero: bool) -> String {
    if exp < 0 {
        return format!("0.{}{}", "0".repeat((-exp - 1) as usize), digits);
    }
    let whole = exp as usize + 1;
    if digits.len() <= whole {
        let int = format!("{digits}{}", "0".repeat(whole - digits.len()));
        return if point_zero { format!("{int}.0") } else { int };
    }
    format!("{}.{}", &digits[..whole], &digits[whole..])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_read_as_python_writes_them() {
        for (x, py) in [(0.6, "0.6"), (12.0, "12.0"), (1e-5, "1e-05"), (0.0001, "0.0001"), (1e16, "1e+16"), (123456789012345.0, "123456789012345.0"),
            (-2.5e-7, "-2.5e-07"), (0.1 * 0.1 * 0.1, "0.0010000000000000002"), (1e22, "1e+22"), (1.5e300, "1.5e+300")] {
            assert_eq!(float_repr(x), py, "{x}");
        }
    }

    #[test]
    fn general_format_is_pythons() {
        for (x, p, py) in [(1000.0, 6, "1000"), (0.001, 6, "0.001"), (1e-5, 6, "1e-05"), (1e6, 6, "1e+06"), (28.5, 6, "28.5"), (123456.7, 6, "123457"),
            (0.000123456789, 6, "0.000123457"), (140.0, 15, "140"), (1.0 / 3.0, 15, "0.333333333333333"), (0.0, 6, "0"), (-3.0, 6, "-3"), (999999.5, 6, "1e+06")] {
            assert_eq!(general(x, p), py, "{x} .{p}g");
        }
    }

    #[test]
    fn strings_are_quoted_as_python_quotes_them() {
        assert_eq!(str_repr("30.5"), "'30.5'");
        assert_eq!(str_repr("it's"), "\"it's\"");
        assert_eq!(str_repr("a'b\"c"), "'a\\'b\"c'");
        assert_eq!(str_repr("x\ny\\"), "'x\\ny\\\\'");
    }
}
