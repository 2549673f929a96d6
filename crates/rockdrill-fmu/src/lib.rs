//! rockdrill-fmu: the drill as a co-simulation Functional Mock-up Unit. One shared library
//! serves FMI 2.0 (`fmi2*`) and FMI 3.0 (`fmi3*`); `rockdrill export-fmu` zips it with the
//! modelDescription.xml and start values this library writes ([`rockdrill_fmu_export_file`]),
//! so the variables, their value references and units are declared in one place.

// FMI's C names (fmi2GetReal) are the API
#![allow(non_snake_case)]

pub mod description;
mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
pub mod units;
pub mod variables;

use description::{model_description, start_values, Fmi};
use ffi::{guarded, slice, text};
use std::ffi::{c_char, c_int};

/// Writes one file of an exported FMU into `buffer` (NUL-terminated when it fits) and its
/// length without the NUL into `needed`: `which` is "modelDescription.xml" or
/// "parameters.txt", for FMI `fmi_version` (2 or 3) and the parameter `values` in `SPECS`
/// order. Returns 0, or 2 with the reason in the buffer when the values or arguments are bad.
///
/// # Safety
/// Strings are NUL-terminated, `values` holds `n_values` doubles, `buffer` has `buffer_len`
/// bytes (it may be null when `buffer_len` is 0) and `needed` points to a size_t.
#[no_mangle]
pub unsafe extern "C" fn rockdrill_fmu_export_file(
    which: *const c_char,
    fmi_version: c_int,
    values: *const f64,
    n_values: usize,
    model_name: *const c_char,
    description: *const c_char,
    buffer: *mut c_char,
    buffer_len: usize,
    needed: *mut usize,
) -> c_int {
    let made = guarded(|| {
        let values = slice(values, n_values);
        let fmi = match fmi_version {
            2 => Fmi::V2,
            3 => Fmi::V3,
            v => return Err(format!("FMI version {v}: must be 2 or 3")),
        };
        let file = text(which);
        let made = match file.as_str() {
            "modelDescription.xml" => model_description(fmi, values, &text(model_name), &text(description)),
            description::START_VALUES => start_values(values),
            _ => return Err(format!("no exported file is called '{file}'")),
        };
        made.map_err(|e| e.to_string())
    });
    let (code, content) = match made {
        Ok(s) => (0, s),
        Err(e) => (2, e),
    };
    if let Some(n) = needed.as_mut() {
        *n = content.len();
    }
    if !buffer.is_null() && content.len() < buffer_len {
        std::ptr::copy_nonoverlapping(content.as_ptr() as *const c_char, buffer, content.len());
        *buffer.add(content.len()) = 0;
    }
    code
}
