//! The servo as an FMI 2.0 Co-Simulation FMU: the C functions of the standard
//! (`fmi2Functions.h`) over one [`instance::Instance`] each.
//!
//! The instance ([`instance`]) holds the variables ([`variables`]), FMI's state machine
//! and the run; this file only crosses the C boundary: it checks every pointer, turns a
//! refusal into `fmi2Error` with its words sent to the host's logger (category
//! `logStatusError`), and catches any panic so that it is `fmi2Fatal` and never unwinds
//! into the host. No FMI crate of the ecosystem exports an FMU (the `fmi` crate imports
//! them), so the interface is written here from the standard's header.

// The C interface of the standard: raw pointers from the host, checked before use.
#![allow(unsafe_code)]

pub mod instance;
pub mod variables;

use std::ffi::{CStr, CString, c_char, c_int, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

use instance::{Instance, Refusal};

/// fmi2Status.
type FmiStatus = c_int;
const OK: FmiStatus = 0;
const WARNING: FmiStatus = 1;
const DISCARD: FmiStatus = 2;
const ERROR: FmiStatus = 3;
const FATAL: FmiStatus = 4;

/// fmi2Boolean.
type Boolean = c_int;

/// The host's logger: `(environment, instance, status, category, format, ...)`.
type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, FmiStatus, *const c_char, *const c_char, ...);

/// fmi2CallbackFunctions.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, FmiStatus)>,
    component_environment: *mut c_void,
}

/// One instance as the host holds it.
struct Component {
    name: CString,
    callbacks: CallbackFunctions,
    logging: bool,
    instance: Instance,
}

impl Component {
    /// Sends `message` to the host's logger.
    fn log(&self, status: FmiStatus, category: &str, message: &str) {
        let Some(logger) = self.callbacks.logger else {
            return;
        };
        let (Ok(category), Ok(message)) = (
            CString::new(category),
            CString::new(message.replace('\0', " ")),
        ) else {
            return;
        };
        // SAFETY: the logger is the host's, called as the standard defines it; the
        // message goes through "%s", so no '%' in it is read as a format.
        unsafe {
            logger(
                self.callbacks.component_environment,
                self.name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }

    /// `fmi2Error` with its words logged, or `fmi2OK`.
    fn status(&mut self, result: Result<(), Refusal>) -> FmiStatus {
        match result {
            Ok(()) => OK,
            Err(why) => {
                self.log(ERROR, "logStatusError", &why.to_string());
                ERROR
            }
        }
    }
}

/// Runs `f` on the component behind `c`: `fmi2Error` for a null component, `fmi2Fatal`
/// (logged) for a panic.
fn with(c: *mut c_void, f: impl FnOnce(&mut Component) -> FmiStatus) -> FmiStatus {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null component is one fmi2Instantiate returned and the host has not
    // freed (the standard's contract); the host calls an instance from one thread at a
    // time.
    let component = unsafe { &mut *c.cast::<Component>() };
    if let Ok(status) = catch_unwind(AssertUnwindSafe(|| f(component))) {
        status
    } else {
        component.instance.fail();
        component.log(
            FATAL,
            "logStatusFatal",
            "internal error (a panic): the FMU stopped",
        );
        FATAL
    }
}

/// `n` values at `p`, or none for a null pointer with n = 0.
///
/// # Safety
/// `p` must point to `n` valid values when it is not null.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    // SAFETY: as the caller promises.
    (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts(p, n) })
}

/// `n` writable values at `p`.
///
/// # Safety
/// `p` must point to `n` writable values when it is not null.
unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    // SAFETY: as the caller promises.
    (!p.is_null()).then(|| unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// `fmi2GetTypesPlatform`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: a Co-Simulation instance, or null (logged) for another type or
/// GUID.
///
/// # Safety
/// The strings must be null or valid C strings; `functions` null or a valid
/// fmi2CallbackFunctions.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    _resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: Boolean,
    logging_on: Boolean,
) -> *mut c_void {
    let result = catch_unwind(|| {
        // SAFETY: as the function's contract says.
        let text = |p: *const c_char| {
            (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
        };
        let callbacks = if functions.is_null() {
            CallbackFunctions {
                logger: None,
                allocate_memory: None,
                free_memory: None,
                step_finished: None,
                component_environment: std::ptr::null_mut(),
            }
        } else {
            // SAFETY: a valid struct, as the contract says; copied, not kept.
            unsafe { *functions }
        };
        let component = Component {
            name: CString::new(text(instance_name).unwrap_or_else(|| "hydroservo".into()))
                .unwrap_or_default(),
            callbacks,
            logging: logging_on != 0,
            instance: Instance::new(),
        };
        let refusal = if fmu_type != 1 {
            Some(format!(
                "fmuType {fmu_type}: this FMU is for Co-Simulation (1) only"
            ))
        } else if text(guid).as_deref() != Some(variables::GUID) {
            Some(format!(
                "GUID {:?} is not this FMU's {} (a modelDescription.xml of another build?)",
                text(guid).unwrap_or_default(),
                variables::GUID
            ))
        } else {
            None
        };
        if let Some(why) = refusal {
            component.log(ERROR, "logStatusError", &why);
            return std::ptr::null_mut();
        }
        Box::into_raw(Box::new(component)).cast::<c_void>()
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` must be null or an instance of `fmi2Instantiate` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: as the contract says; the box is dropped once.
        drop(unsafe { Box::from_raw(c.cast::<Component>()) });
    }
}

/// `fmi2SetDebugLogging`: turns the FMU's informational messages on or off (refusals are
/// always logged).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    logging_on: Boolean,
    _n: usize,
    _categories: *const *const c_char,
) -> FmiStatus {
    with(c, |c| {
        c.logging = logging_on != 0;
        OK
    })
}

/// `fmi2SetupExperiment`: the start time (the tolerance and stop time do not change an
/// exact method).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: Boolean,
    _stop_time: f64,
) -> FmiStatus {
    with(c, |c| {
        let r = c.instance.setup(start_time);
        c.status(r)
    })
}

/// `fmi2EnterInitializationMode`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> FmiStatus {
    with(c, |c| {
        let r = c.instance.enter_initialization();
        c.status(r)
    })
}

/// `fmi2ExitInitializationMode`: the loop built from the parameters; a bad parameter is
/// `fmi2Error` with the core's words.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> FmiStatus {
    with(c, |c| {
        let r = c.instance.exit_initialization();
        if r.is_err() {
            c.instance.fail();
        } else if c.logging {
            c.log(
                OK,
                "logEvents",
                "initialised: the loop is released from x0 at rest",
            );
        }
        c.status(r)
    })
}

/// `fmi2Terminate`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Terminate(c: *mut c_void) -> FmiStatus {
    with(c, |c| {
        let r = c.instance.terminate();
        c.status(r)
    })
}

/// `fmi2Reset`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2Reset(c: *mut c_void) -> FmiStatus {
    with(c, |c| {
        c.instance.reset();
        OK
    })
}

macro_rules! getter {
    ($name:ident, $ty:ty, $get:ident, $to:expr) => {
        /// Reads values by value reference.
        ///
        /// # Safety
        /// `vr` and `value` must hold `n` values each.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: *mut c_void,
            vr: *const u32,
            n: usize,
            value: *mut $ty,
        ) -> FmiStatus {
            with(c, |c| {
                // SAFETY: as the contract says.
                let (Some(vr), Some(value)) =
                    (unsafe { slice(vr, n) }, unsafe { slice_mut(value, n) })
                else {
                    return c.status(Err(Refusal::Value("a null array of values".into())));
                };
                for (r, v) in vr.iter().zip(value.iter_mut()) {
                    match c.instance.$get(*r) {
                        Ok(x) => *v = $to(x),
                        Err(why) => return c.status(Err(why)),
                    }
                }
                OK
            })
        }
    };
}

macro_rules! setter {
    ($name:ident, $ty:ty, $set:ident, $from:expr) => {
        /// Sets values by value reference.
        ///
        /// # Safety
        /// `vr` and `value` must hold `n` values each.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: *mut c_void,
            vr: *const u32,
            n: usize,
            value: *const $ty,
        ) -> FmiStatus {
            with(c, |c| {
                // SAFETY: as the contract says.
                let (Some(vr), Some(value)) = (unsafe { slice(vr, n) }, unsafe { slice(value, n) })
                else {
                    return c.status(Err(Refusal::Value("a null array of values".into())));
                };
                for (r, v) in vr.iter().zip(value) {
                    let r = c.instance.$set(*r, $from(*v));
                    if r.is_err() {
                        return c.status(r);
                    }
                }
                OK
            })
        }
    };
}

getter!(fmi2GetReal, f64, get_real, |x: f64| x);
getter!(fmi2GetInteger, c_int, get_integer, |x: i32| x);
getter!(fmi2GetBoolean, Boolean, get_boolean, |x: bool| {
    Boolean::from(x)
});
setter!(fmi2SetReal, f64, set_real, |x: f64| x);
setter!(fmi2SetInteger, c_int, set_integer, |x: c_int| x);
setter!(fmi2SetBoolean, Boolean, set_boolean, |x: Boolean| x != 0);

/// `fmi2GetString`: the FMU has no String variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetString(
    c: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *mut *const c_char,
) -> FmiStatus {
    with(c, |c| {
        if n == 0 {
            OK
        } else {
            c.status(Err(Refusal::Value(
                "the FMU has no String variables".into(),
            )))
        }
    })
}

/// `fmi2SetString`: the FMU has no String variables.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *const *const c_char,
) -> FmiStatus {
    with(c, |c| {
        if n == 0 {
            OK
        } else {
            c.status(Err(Refusal::Value(
                "the FMU has no String variables".into(),
            )))
        }
    })
}

/// `fmi2DoStep`: the exact run advanced over the step, the input held.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2DoStep(
    c: *mut c_void,
    current: f64,
    step: f64,
    _no_set_prior_state: Boolean,
) -> FmiStatus {
    with(c, |c| {
        // A divergence or a refused resumption stops the instance (do_step says so); a
        // refused step size does not.
        let r = c.instance.do_step(current, step);
        c.status(r)
    })
}

/// `fmi2CancelStep`: steps are synchronous, there is nothing to cancel.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2CancelStep(c: *mut c_void) -> FmiStatus {
    with(c, |c| {
        c.status(Err(Refusal::Value(
            "fmi2CancelStep: the FMU's steps are synchronous".into(),
        )))
    })
}

/// The FMI calls this FMU does not provide (its capability flags say so): each an
/// `fmi2Error` with its name logged.
macro_rules! unsupported {
    ($($name:ident($($arg:ident: $ty:ty),*)),* $(,)?) => {$(
        /// Not provided (see the capability flags of modelDescription.xml).
        #[unsafe(no_mangle)]
        pub extern "C" fn $name(c: *mut c_void, $($arg: $ty),*) -> FmiStatus {
            $(let _ = $arg;)*
            with(c, |c| c.status(Err(Refusal::Value(concat!(stringify!($name), " is not provided by this FMU").into()))))
        }
    )*};
}

/// `fmi2FreeFMUstate`: the FMU makes no states, so there is none to free; freeing none
/// (a null state) is allowed.
///
/// # Safety
/// `s` must be null or point to a state pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, s: *mut *mut c_void) -> FmiStatus {
    with(c, |c| {
        // SAFETY: as the contract says.
        if s.is_null() || unsafe { (*s).is_null() } {
            OK
        } else {
            c.status(Err(Refusal::Value(
                "fmi2FreeFMUstate: this FMU makes no states".into(),
            )))
        }
    })
}

unsupported!(
    fmi2GetFMUstate(s: *mut *mut c_void),
    fmi2SetFMUstate(s: *mut c_void),
    fmi2SerializedFMUstateSize(s: *mut c_void, size: *mut usize),
    fmi2SerializeFMUstate(s: *mut c_void, bytes: *mut c_char, size: usize),
    fmi2DeSerializeFMUstate(bytes: *const c_char, size: usize, s: *mut *mut c_void),
    fmi2GetDirectionalDerivative(u: *const u32, nu: usize, z: *const u32, nz: usize, dv: *const f64, dz: *mut f64),
    fmi2SetRealInputDerivatives(vr: *const u32, n: usize, order: *const c_int, value: *const f64),
    fmi2GetRealOutputDerivatives(vr: *const u32, n: usize, order: *const c_int, value: *mut f64),
);

/// fmi2StatusKind's fmi2LastSuccessfulTime.
const LAST_SUCCESSFUL_TIME: c_int = 2;

/// `fmi2GetStatus`: steps are synchronous; nothing is pending.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, _value: *mut FmiStatus) -> FmiStatus {
    with(c, |_| DISCARD)
}

/// `fmi2GetRealStatus`: the last successful time.
///
/// # Safety
/// `value` must be null or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: *mut c_void,
    kind: c_int,
    value: *mut f64,
) -> FmiStatus {
    with(c, |c| {
        if kind != LAST_SUCCESSFUL_TIME || value.is_null() {
            return DISCARD;
        }
        // SAFETY: as the contract says.
        unsafe { *value = c.instance.time() };
        OK
    })
}

/// `fmi2GetIntegerStatus`: none.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetIntegerStatus(
    c: *mut c_void,
    _kind: c_int,
    _value: *mut c_int,
) -> FmiStatus {
    with(c, |_| DISCARD)
}

/// `fmi2GetBooleanStatus`: none (the FMU never terminates a run of its own accord).
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetBooleanStatus(
    c: *mut c_void,
    _kind: c_int,
    _value: *mut Boolean,
) -> FmiStatus {
    with(c, |_| DISCARD)
}

/// `fmi2GetStringStatus`: none.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetStringStatus(
    c: *mut c_void,
    _kind: c_int,
    _value: *mut *const c_char,
) -> FmiStatus {
    with(c, |_| DISCARD)
}

// WARNING is part of fmi2Status; the FMU never returns it.
const _: FmiStatus = WARNING;
