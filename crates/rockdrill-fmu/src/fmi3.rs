//! The FMI 3.0 co-simulation API (signatures as in the standard's fmi3FunctionTypes.h). A host
//! may bind every function of the standard, so each one is exported; those this FMU does not
//! offer log and return `fmi3Error`. Calls run guarded as in [`crate::fmi2`].

use crate::ffi::{guarded, resource_dir, slice, slice_mut, text};
use crate::instance::{Instance, Phase};
use crate::variables::token;
use std::ffi::{c_char, c_int, c_void, CString};

type Status = c_int;
const OK: Status = 0;
const ERROR: Status = 3;

type LogMessage = unsafe extern "C" fn(env: *mut c_void, status: Status, category: *const c_char, message: *const c_char);

struct Component {
    instance: Instance,
    log_message: Option<LogMessage>,
    environment: *mut c_void,
}

fn log(log_message: Option<LogMessage>, env: *mut c_void, status: Status, message: &str) {
    if let Some(f) = log_message {
        let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the host gave this callback for this environment; the strings are NUL-terminated
        unsafe { f(env, status, c"logStatusError".as_ptr(), message.as_ptr()) };
    }
}

fn call(c: *mut c_void, function: &str, f: impl FnOnce(&mut Component) -> Result<(), String>) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null instance is one fmi3InstantiateCoSimulation returned, not yet freed
    let comp = unsafe { &mut *(c as *mut Component) };
    match guarded(|| f(comp)) {
        Ok(()) => OK,
        Err(message) => {
            if message.starts_with("internal error") {
                comp.instance.phase = Phase::Failed;
            }
            log(comp.log_message, comp.environment, ERROR, &format!("{function}: {message}"));
            ERROR
        }
    }
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi3SetDebugLogging(c: *mut c_void, _logging_on: bool, _n: usize, _categories: *const *const c_char) -> Status {
    call(c, "fmi3SetDebugLogging", |_| Ok(()))
}

/// # Safety
/// Arguments as the FMI 3.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    _instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate_variables: *const u32,
    _n_required_intermediate_variables: usize,
    environment: *mut c_void,
    log_message: Option<LogMessage>,
    _intermediate_update: *const c_void,
) -> *mut c_void {
    let made = guarded(|| {
        if event_mode_used {
            return Err("this FMU has no event mode (hasEventMode=\"false\"): events are handled inside each step".into());
        }
        let (given, expected) = (text(instantiation_token), token());
        if given != expected {
            return Err(format!("instantiation token {given} does not match this binary's {expected}: the model description was written for another version"));
        }
        Instance::new(&resource_dir(&text(resource_path))?)
    });
    match made {
        Ok(instance) => Box::into_raw(Box::new(Component { instance, log_message, environment })) as *mut c_void,
        Err(message) => {
            log(log_message, environment, ERROR, &format!("fmi3InstantiateCoSimulation: {message}"));
            std::ptr::null_mut()
        }
    }
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    environment: *mut c_void,
    log_message: Option<LogMessage>,
) -> *mut c_void {
    log(log_message, environment, ERROR, "fmi3InstantiateModelExchange: this FMU is for co-simulation only");
    std::ptr::null_mut()
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    environment: *mut c_void,
    log_message: Option<LogMessage>,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> *mut c_void {
    log(log_message, environment, ERROR, "fmi3InstantiateScheduledExecution: this FMU is for co-simulation only");
    std::ptr::null_mut()
}

/// # Safety
/// `c` is null or an instance from fmi3InstantiateCoSimulation, freed only once.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        let _ = guarded(|| {
            drop(Box::from_raw(c as *mut Component));
            Ok(())
        });
    }
}

#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(c: *mut c_void, tolerance_defined: bool, tolerance: f64, start_time: f64, stop_time_defined: bool, stop_time: f64) -> Status {
    call(c, "fmi3EnterInitializationMode", |comp| {
        comp.instance.enter_initialization(start_time, stop_time_defined.then_some(stop_time), tolerance_defined.then_some(tolerance))
    })
}

#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(c: *mut c_void) -> Status {
    call(c, "fmi3ExitInitializationMode", |comp| comp.instance.exit_initialization())
}

#[no_mangle]
pub extern "C" fn fmi3Terminate(c: *mut c_void) -> Status {
    call(c, "fmi3Terminate", |comp| comp.instance.terminate())
}

#[no_mangle]
pub extern "C" fn fmi3Reset(c: *mut c_void) -> Status {
    call(c, "fmi3Reset", |comp| {
        comp.instance.reset();
        Ok(())
    })
}

fn scalars(n_vr: usize, n_values: usize) -> Result<(), String> {
    if n_vr == n_values { Ok(()) } else { Err(format!("{n_values} values for {n_vr} value references: this FMU has scalar variables only")) }
}

/// # Safety
/// `vr` holds `n_vr` elements and `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(c: *mut c_void, vr: *const u32, n_vr: usize, values: *mut f64, n_values: usize) -> Status {
    call(c, "fmi3GetFloat64", |comp| {
        scalars(n_vr, n_values)?;
        for (r, v) in slice(vr, n_vr).iter().zip(slice_mut(values, n_values)) {
            *v = comp.instance.get_real(*r)?;
        }
        Ok(())
    })
}

/// # Safety
/// `vr` holds `n_vr` elements and `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(c: *mut c_void, vr: *const u32, n_vr: usize, values: *const f64, n_values: usize) -> Status {
    call(c, "fmi3SetFloat64", |comp| {
        scalars(n_vr, n_values)?;
        for (r, v) in slice(vr, n_vr).iter().zip(slice(values, n_values)) {
            comp.instance.set_real(*r, *v)?;
        }
        Ok(())
    })
}

/// # Safety
/// `vr` holds `n_vr` elements and `values` `n_values`.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(c: *mut c_void, vr: *const u32, n_vr: usize, values: *mut i32, n_values: usize) -> Status {
    call(c, "fmi3GetInt32", |comp| {
        scalars(n_vr, n_values)?;
        for (r, v) in slice(vr, n_vr).iter().zip(slice_mut(values, n_values)) {
            *v = i32::try_from(comp.instance.get_integer(*r)?).unwrap_or(i32::MAX);
        }
        Ok(())
    })
}

/// # Safety
/// The pointers as the FMI 3.0 standard defines them.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: *mut c_void,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> Status {
    call(c, "fmi3DoStep", |comp| {
        let result = comp.instance.do_step(current_communication_point, communication_step_size);
        for flag in [event_handling_needed, terminate_simulation, early_return] {
            if let Some(f) = flag.as_mut() {
                *f = false;
            }
        }
        if let Some(t) = last_successful_time.as_mut() {
            *t = comp.instance.time();
        }
        result
    })
}

macro_rules! not_offered {
    ($($name:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub extern "C" fn $name(c: *mut c_void, $($arg: $ty),*) -> Status {
            $(let _ = $arg;)*
            call(c, stringify!($name), |_| Err("not offered by this FMU".into()))
        }
    )*};
}

/// Getters and setters of the types this FMU has no variable of.
macro_rules! no_variables {
    ($($get:ident, $set:ident: $ty:ty;)*) => {$(
        not_offered! {
            $get(vr: *const u32, n_vr: usize, values: *mut $ty, n_values: usize);
            $set(vr: *const u32, n_vr: usize, values: *const $ty, n_values: usize);
        }
    )*};
}

no_variables! {
    fmi3GetFloat32, fmi3SetFloat32: f32;
    fmi3GetInt8, fmi3SetInt8: i8;
    fmi3GetUInt8, fmi3SetUInt8: u8;
    fmi3GetInt16, fmi3SetInt16: i16;
    fmi3GetUInt16, fmi3SetUInt16: u16;
    fmi3GetUInt32, fmi3SetUInt32: u32;
    fmi3GetInt64, fmi3SetInt64: i64;
    fmi3GetUInt64, fmi3SetUInt64: u64;
    fmi3GetBoolean, fmi3SetBoolean: bool;
    fmi3GetString, fmi3SetString: *const c_char;
}

not_offered! {
    fmi3SetInt32(vr: *const u32, n_vr: usize, values: *const i32, n_values: usize);
    fmi3GetBinary(vr: *const u32, n_vr: usize, sizes: *mut usize, values: *mut *const u8, n_values: usize);
    fmi3SetBinary(vr: *const u32, n_vr: usize, sizes: *const usize, values: *const *const u8, n_values: usize);
    fmi3GetClock(vr: *const u32, n_vr: usize, values: *mut bool);
    fmi3SetClock(vr: *const u32, n_vr: usize, values: *const bool);
    fmi3EnterEventMode();
    fmi3GetNumberOfVariableDependencies(vr: u32, n: *mut usize);
    fmi3GetVariableDependencies(dependent: u32, element_dependent: *mut usize, independents: *mut u32, element_independents: *mut usize, kinds: *mut c_int, n: usize);
    fmi3GetFMUState(state: *mut *mut c_void);
    fmi3SetFMUState(state: *mut c_void);
    fmi3FreeFMUState(state: *mut *mut c_void);
    fmi3SerializedFMUStateSize(state: *mut c_void, size: *mut usize);
    fmi3SerializeFMUState(state: *mut c_void, bytes: *mut u8, size: usize);
    fmi3DeserializeFMUState(bytes: *const u8, size: usize, state: *mut *mut c_void);
    fmi3GetDirectionalDerivative(unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize);
    fmi3GetAdjointDerivative(unknowns: *const u32, n_unknowns: usize, knowns: *const u32, n_knowns: usize, seed: *const f64, n_seed: usize, sensitivity: *mut f64, n_sensitivity: usize);
    fmi3EnterConfigurationMode();
    fmi3ExitConfigurationMode();
    fmi3GetIntervalDecimal(vr: *const u32, n_vr: usize, intervals: *mut f64, qualifiers: *mut c_int);
    fmi3GetIntervalFraction(vr: *const u32, n_vr: usize, counters: *mut u64, resolutions: *mut u64, qualifiers: *mut c_int);
    fmi3GetShiftDecimal(vr: *const u32, n_vr: usize, shifts: *mut f64);
    fmi3GetShiftFraction(vr: *const u32, n_vr: usize, counters: *mut u64, resolutions: *mut u64);
    fmi3SetIntervalDecimal(vr: *const u32, n_vr: usize, intervals: *const f64);
    fmi3SetIntervalFraction(vr: *const u32, n_vr: usize, counters: *const u64, resolutions: *const u64);
    fmi3SetShiftDecimal(vr: *const u32, n_vr: usize, shifts: *const f64);
    fmi3SetShiftFraction(vr: *const u32, n_vr: usize, counters: *const u64, resolutions: *const u64);
    fmi3EvaluateDiscreteStates();
    fmi3UpdateDiscreteStates(update_needed: *mut bool, terminate: *mut bool, nominals_changed: *mut bool, values_changed: *mut bool, next_event_time_defined: *mut bool, next_event_time: *mut f64);
    fmi3EnterContinuousTimeMode();
    fmi3CompletedIntegratorStep(no_set_prior: bool, enter_event_mode: *mut bool, terminate: *mut bool);
    fmi3SetTime(time: f64);
    fmi3SetContinuousStates(states: *const f64, n: usize);
    fmi3GetContinuousStateDerivatives(derivatives: *mut f64, n: usize);
    fmi3GetEventIndicators(indicators: *mut f64, n: usize);
    fmi3GetContinuousStates(states: *mut f64, n: usize);
    fmi3GetNominalsOfContinuousStates(nominals: *mut f64, n: usize);
    fmi3GetNumberOfEventIndicators(n: *mut usize);
    fmi3GetNumberOfContinuousStates(n: *mut usize);
    fmi3EnterStepMode();
    fmi3GetOutputDerivatives(vr: *const u32, n_vr: usize, orders: *const i32, values: *mut f64, n_values: usize);
    fmi3ActivateModelPartition(clock: u32, activation_time: f64);
}
