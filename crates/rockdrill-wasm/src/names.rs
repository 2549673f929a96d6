//! A parameter by name or paper symbol (params.py `resolve_name`), with the CLI's hint for a
//! misspelt one: the closest name as Python's `difflib.get_close_matches(key, names, 1, 0.6)`
//! finds it.

use crate::error::{Raw, TextError};
use rockdrill_core::{ParamSpec, SPECS};

pub fn spec(name: &str) -> Option<&'static ParamSpec> {
    SPECS.iter().find(|s| s.name == name)
}

/// The canonical name of `key`; an unknown key is refused with the value given under it.
pub fn resolve(key: &str, source: Option<&str>, value: Option<&Raw>) -> Result<&'static str, TextError> {
    if let Some(s) = spec(key) {
        return Ok(s.name);
    }
    if let Some(s) = SPECS.iter().find(|s| !s.symbol.is_empty() && s.symbol == key) {
        return Ok(s.name);
    }
    let names = SPECS.iter().map(|s| s.name).chain(SPECS.iter().map(|s| s.symbol).filter(|s| !s.is_empty()));
    let hint = match close_match(key, names, 0.6) {
        Some(m) => format!("; did you mean {m}?"),
        None => "; `rockdrill params` lists them".into(),
    };
    let shown = value.cloned().unwrap_or_else(|| Raw::Text(key.to_string()));
    Err(TextError::new(key, shown, format!("unknown parameter{hint}"), source))
}

/// The best of `candidates` whose similarity ratio to `word` reaches `cutoff` (ties: the
/// greater string, as `heapq.nlargest` orders them).
pub fn close_match<'a>(word: &str, candidates: impl Iterator<Item = &'a str>, cutoff: f64) -> Option<&'a str> {
    let b: Vec<char> = word.chars().collect();
    let mut best: Option<(f64, &str)> = None;
    for x in candidates {
        let a: Vec<char> = x.chars().collect();
        let r = ratio(&a, &b);
        if r >= cutoff && best.is_none_or(|(br, bx)| (r, x) > (br, bx)) {
            best = Some((r, x));
        }
    }
    best.map(|(_, x)| x)
}

/// `SequenceMatcher(None, a, b).ratio()`: 2 M / T over the matching blocks (no junk: the
/// names are far shorter than the 200 characters of difflib's automatic junk rule).
fn ratio(a: &[char], b: &[char]) -> f64 {
    let total = a.len() + b.len();
    if total == 0 {
        return 1.0;
    }
    2.0 * matching(a, b, 0, a.len(), 0, b.len()) as f64 / total as f64
}

fn matching(a: &[char], b: &[char], alo: usize, ahi: usize, blo: usize, bhi: usize) -> usize {
    let (i, j, k) = longest_match(a, b, alo, ahi, blo, bhi);
    if k == 0 {
        return 0;
    }
    let mut n = k;
    if alo < i && blo < j {
        n += matching(a, b, alo, i, blo, j);
    }
    if i + k < ahi && j + k < bhi {
        n += matching(a, b, i + k, ahi, j + k, bhi);
    }
    n
}

/// The longest common block of a[alo..ahi] and b[blo..bhi]: earliest in a, then in b.
fn longest_match(a: &[char], b: &[char], alo: usize, ahi: usize, blo: usize, bhi: usize) -> (usize, usize, usize) {
    let (mut besti, mut bestj, mut bestsize) = (alo, blo, 0);
    let mut prev = vec![0usize; b.len() + 1];
    for i in alo..ahi {
        let mut cur = vec![0usize; b.len() + 1];
        for j in blo..bhi {
            if a[i] == b[j] {
                let k = if j > 0 { prev[j - 1] } else { 0 } + 1;
                cur[j] = k;
                if k > bestsize {
                    (besti, bestj, bestsize) = (i + 1 - k, j + 1 - k, k);
                }
            }
        }
        prev = cur;
    }
    (besti, bestj, bestsize)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(a: &str, b: &str) -> f64 {
        ratio(&a.chars().collect::<Vec<_>>(), &b.chars().collect::<Vec<_>>())
    }

    #[test]
    fn ratios_are_difflibs() {
        // difflib.SequenceMatcher(None, a, b).ratio() in Python 3.11
        assert!((r("abcd", "bcde") - 0.75).abs() < 1e-15);
        assert!((r("S_R", "S_Q") - 2.0 * 2.0 / 6.0).abs() < 1e-15);
        assert!((r("qabxcd", "abycdf") - 2.0 * 4.0 / 12.0).abs() < 1e-15);
    }

    #[test]
    fn misspelt_names_get_a_hint() {
        let e = resolve("pump_flow", None, Some(&Raw::Text("3".into()))).unwrap_err();
        assert_eq!(e.rule, "unknown parameter; did you mean pump_flow_m3_s?");
        assert_eq!(resolve("S_R", None, None).unwrap(), "return_signal_position_m");
        assert!(resolve("zzzzzzzz", None, None).unwrap_err().rule.ends_with("lists them"));
    }
}
