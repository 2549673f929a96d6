//! The FMI 2.0 co-simulation API (signatures as in the standard's fmi2FunctionTypes.h).
//! Every call runs guarded: a refusal or a panic is logged with status Error and returned as
//! `fmi2Error`; nothing unwinds into the host.

use crate::ffi::{guarded, resource_dir, slice, slice_mut, text};
use crate::instance::{Instance, Phase};
use crate::variables::token;
use std::ffi::{c_char, c_int, c_void, CString};

type Status = c_int;
const OK: Status = 0;
const ERROR: Status = 3;
const CO_SIMULATION: c_int = 1;

type Logger = unsafe extern "C" fn(env: *mut c_void, instance_name: *const c_char, status: Status, category: *const c_char, message: *const c_char, ...);

#[repr(C)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: *const c_void,
    free_memory: *const c_void,
    step_finished: *const c_void,
    environment: *mut c_void,
}

struct Component {
    instance: Instance,
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    /// The experiment fmi2SetupExperiment gave: start time, stop time and tolerance if defined.
    experiment: (f64, Option<f64>, Option<f64>),
}

/// The message is a printf format for the host: a '%' in it must be doubled.
fn log(logger: Option<Logger>, env: *mut c_void, name: &CString, status: Status, message: &str) {
    if let Some(logger) = logger {
        let format = CString::new(message.replace('%', "%%").replace('\0', " ")).unwrap_or_default();
        // SAFETY: the host gave this logger for this environment; all strings are NUL-terminated
        unsafe { logger(env, name.as_ptr(), status, c"logStatusError".as_ptr(), format.as_ptr()) };
    }
}

/// Runs `f` on the component behind `c`; an `Err` or a panic is logged and returns Error.
fn call(c: *mut c_void, function: &str, f: impl FnOnce(&mut Component) -> Result<(), String>) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component is one fmi2Instantiate returned and fmi2FreeInstance has not freed
    let comp = unsafe { &mut *(c as *mut Component) };
    match guarded(|| f(comp)) {
        Ok(()) => OK,
        Err(message) => {
            if message.starts_with("internal error") {
                comp.instance.phase = Phase::Failed;
            }
            log(comp.logger, comp.environment, &comp.name, ERROR, &format!("{function}: {message}"));
            ERROR
        }
    }
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(c: *mut c_void, _logging_on: c_int, _n: usize, _categories: *const *const c_char) -> Status {
    // errors are always logged; there are no debug messages to switch on
    call(c, "fmi2SetDebugLogging", |_| Ok(()))
}

/// # Safety
/// Arguments as the FMI 2.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    _logging_on: c_int,
) -> *mut c_void {
    let (logger, environment) = match functions.as_ref() {
        Some(f) => (f.logger, f.environment),
        None => (None, std::ptr::null_mut()),
    };
    let name = CString::new(text(instance_name)).unwrap_or_default();
    let made = guarded(|| {
        if fmu_type != CO_SIMULATION {
            return Err("this FMU is for co-simulation only (fmuType must be fmi2CoSimulation)".into());
        }
        let (given, expected) = (text(guid), token());
        if given != expected {
            return Err(format!("GUID {given} does not match this binary's {expected}: the model description was written for another version"));
        }
        Instance::new(&resource_dir(&text(resource_location))?)
    });
    match made {
        Ok(instance) => Box::into_raw(Box::new(Component { instance, name, logger, environment, experiment: (0.0, None, None) })) as *mut c_void,
        Err(message) => {
            log(logger, environment, &name, ERROR, &format!("fmi2Instantiate: {message}"));
            std::ptr::null_mut()
        }
    }
}

/// # Safety
/// `c` is null or a component from fmi2Instantiate, freed only once.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        let _ = guarded(|| {
            drop(Box::from_raw(c as *mut Component));
            Ok(())
        });
    }
}

#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(c: *mut c_void, tolerance_defined: c_int, tolerance: f64, start_time: f64, stop_time_defined: c_int, stop_time: f64) -> Status {
    // checked when initialization is entered, as fmi3 does (the drill integrates to its own
    // accuracy, the convergence study's tolerances)
    call(c, "fmi2SetupExperiment", |comp| {
        comp.experiment = (start_time, (stop_time_defined != 0).then_some(stop_time), (tolerance_defined != 0).then_some(tolerance));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    call(c, "fmi2EnterInitializationMode", |comp| {
        let (start, stop, tolerance) = comp.experiment;
        comp.instance.enter_initialization(start, stop, tolerance)
    })
}

#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    call(c, "fmi2ExitInitializationMode", |comp| comp.instance.exit_initialization())
}

#[no_mangle]
pub extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    call(c, "fmi2Terminate", |comp| comp.instance.terminate())
}

#[no_mangle]
pub extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    call(c, "fmi2Reset", |comp| {
        comp.instance.reset();
        comp.experiment = (0.0, None, None);
        Ok(())
    })
}

/// # Safety
/// `vr` and `value` hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const u32, n: usize, value: *mut f64) -> Status {
    call(c, "fmi2GetReal", |comp| {
        for (r, v) in slice(vr, n).iter().zip(slice_mut(value, n)) {
            *v = comp.instance.get_real(*r)?;
        }
        Ok(())
    })
}

/// # Safety
/// `vr` and `value` hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, vr: *const u32, n: usize, value: *mut c_int) -> Status {
    call(c, "fmi2GetInteger", |comp| {
        for (r, v) in slice(vr, n).iter().zip(slice_mut(value, n)) {
            *v = c_int::try_from(comp.instance.get_integer(*r)?).unwrap_or(c_int::MAX);
        }
        Ok(())
    })
}

/// # Safety
/// `vr` and `value` hold `n` elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const u32, n: usize, value: *const f64) -> Status {
    call(c, "fmi2SetReal", |comp| {
        for (r, v) in slice(vr, n).iter().zip(slice(value, n)) {
            comp.instance.set_real(*r, *v)?;
        }
        Ok(())
    })
}

fn no_variables(c: *mut c_void, function: &str, n: usize, kind: &str) -> Status {
    call(c, function, |_| if n == 0 { Ok(()) } else { Err(format!("this FMU has no {kind} variables")) })
}

#[no_mangle]
pub extern "C" fn fmi2GetBoolean(c: *mut c_void, _vr: *const u32, n: usize, _value: *mut c_int) -> Status {
    no_variables(c, "fmi2GetBoolean", n, "Boolean")
}

#[no_mangle]
pub extern "C" fn fmi2GetString(c: *mut c_void, _vr: *const u32, n: usize, _value: *mut *const c_char) -> Status {
    no_variables(c, "fmi2GetString", n, "String")
}

#[no_mangle]
pub extern "C" fn fmi2SetInteger(c: *mut c_void, _vr: *const u32, n: usize, _value: *const c_int) -> Status {
    no_variables(c, "fmi2SetInteger", n, "settable Integer")
}

#[no_mangle]
pub extern "C" fn fmi2SetBoolean(c: *mut c_void, _vr: *const u32, n: usize, _value: *const c_int) -> Status {
    no_variables(c, "fmi2SetBoolean", n, "Boolean")
}

#[no_mangle]
pub extern "C" fn fmi2SetString(c: *mut c_void, _vr: *const u32, n: usize, _value: *const *const c_char) -> Status {
    no_variables(c, "fmi2SetString", n, "String")
}

#[no_mangle]
pub extern "C" fn fmi2DoStep(c: *mut c_void, current_communication_point: f64, communication_step_size: f64, _no_set_prior: c_int) -> Status {
    call(c, "fmi2DoStep", |comp| comp.instance.do_step(current_communication_point, communication_step_size))
}

/// # Safety
/// `value` points to one fmi2Real.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> Status {
    const LAST_SUCCESSFUL_TIME: c_int = 2;
    call(c, "fmi2GetRealStatus", |comp| match (kind, value.as_mut()) {
        (LAST_SUCCESSFUL_TIME, Some(v)) => {
            *v = comp.instance.time();
            Ok(())
        }
        _ => Err("only fmi2LastSuccessfulTime is available".into()),
    })
}

/// # Safety
/// `value` points to one fmi2Boolean.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, kind: c_int, value: *mut c_int) -> Status {
    const TERMINATED: c_int = 3;
    call(c, "fmi2GetBooleanStatus", |_| match (kind, value.as_mut()) {
        (TERMINATED, Some(v)) => {
            *v = 0;
            Ok(())
        }
        _ => Err("only fmi2Terminated is available".into()),
    })
}

/// The optional functions this FMU does not offer (its model description says so): each logs
/// and returns Error.
macro_rules! not_offered {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: *mut c_void, $($arg: $ty),*) -> Status {
            $(let _ = $arg;)*
            call(c, stringify!($name), |_| Err("not offered by this FMU".into()))
        }
    )*};
}

not_offered! {
    fmi2GetFMUstate(state: *mut *mut c_void);
    fmi2SetFMUstate(state: *mut c_void);
    fmi2FreeFMUstate(state: *mut *mut c_void);
    fmi2SerializedFMUstateSize(state: *mut c_void, size: *mut usize);
    fmi2SerializeFMUstate(state: *mut c_void, bytes: *mut c_char, size: usize);
    fmi2DeSerializeFMUstate(bytes: *const c_char, size: usize, state: *mut *mut c_void);
    fmi2GetDirectionalDerivative(unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, dv_known: *const f64, dv_unknown: *mut f64);
    fmi2SetRealInputDerivatives(vr: *const u32, n: usize, order: *const c_int, value: *const f64);
    fmi2GetRealOutputDerivatives(vr: *const u32, n: usize, order: *const c_int, value: *mut f64);
    fmi2CancelStep();
    fmi2GetStatus(kind: c_int, value: *mut c_int);
    fmi2GetIntegerStatus(kind: c_int, value: *mut c_int);
    fmi2GetStringStatus(kind: c_int, value: *mut *const c_char);
}
