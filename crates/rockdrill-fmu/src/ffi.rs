//! What both C APIs need: strings from the host, the resource folder, and the guard that keeps
//! a Rust panic from unwinding into the host.

use std::any::Any;
use std::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

/// The host's string, or "" for a null pointer.
///
/// # Safety
/// `p` is null or a NUL-terminated string that outlives the call.
pub unsafe fn text(p: *const c_char) -> String {
    if p.is_null() { String::new() } else { CStr::from_ptr(p).to_string_lossy().into_owned() }
}

/// The host's array of `n` elements (empty for a null pointer).
///
/// # Safety
/// `p` is null or points to `n` elements that outlive the call.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> &'a [T] {
    if p.is_null() || n == 0 { &[] } else { std::slice::from_raw_parts(p, n) }
}

/// The host's array of `n` elements to write (empty for a null pointer).
///
/// # Safety
/// `p` is null or points to `n` writable elements that nothing else uses during the call.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> &'a mut [T] {
    if p.is_null() || n == 0 { &mut [] } else { std::slice::from_raw_parts_mut(p, n) }
}

/// The text of a panic, for the log.
pub fn panic_message(payload: &(dyn Any + Send)) -> String {
    payload.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| payload.downcast_ref::<String>().cloned()).unwrap_or_else(|| "panic".into())
}

/// Runs `f`; a panic becomes `Err` with its message instead of crossing the C boundary.
pub fn guarded<R>(f: impl FnOnce() -> Result<R, String>) -> Result<R, String> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|p| Err(format!("internal error: {}", panic_message(p.as_ref()))))
}

/// The folder of an FMI 2.0 resource location (a file URI: `file:///a/b`, `file:/a/b`,
/// `file://localhost/a/b`, percent-encoded) or of an FMI 3.0 resource path (a plain path).
pub fn resource_dir(location: &str) -> Result<PathBuf, String> {
    let Some(rest) = location.strip_prefix("file:") else {
        if location.is_empty() {
            return Err("the host gave no resource location (the FMU needs its resources/ folder)".into());
        }
        return Ok(PathBuf::from(location));
    };
    let path = rest.strip_prefix("//localhost").or_else(|| rest.strip_prefix("//")).unwrap_or(rest);
    let bytes = path.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(b) = hex {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    let decoded = String::from_utf8(out).map_err(|_| format!("resource location '{location}' is not UTF-8 once decoded"))?;
    Ok(PathBuf::from(decoded))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resource_locations_of_both_standards() {
        assert_eq!(resource_dir("file:///tmp/a%20b/resources").unwrap(), PathBuf::from("/tmp/a b/resources"));
        assert_eq!(resource_dir("file:/tmp/x/resources").unwrap(), PathBuf::from("/tmp/x/resources"));
        assert_eq!(resource_dir("file://localhost/tmp/x").unwrap(), PathBuf::from("/tmp/x"));
        assert_eq!(resource_dir("/tmp/x/resources/").unwrap(), PathBuf::from("/tmp/x/resources/"));
        assert!(resource_dir("").is_err());
    }

    #[test]
    fn a_panic_becomes_an_error() {
        let r: Result<(), String> = guarded(|| panic!("boom"));
        assert_eq!(r.unwrap_err(), "internal error: boom");
    }
}
