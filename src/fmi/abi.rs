//! The FMI 2.0 C entry points. Every function of the standard is exported (importers such as
//! FMPy load them all); co-simulation for every FMU, Model Exchange for those whose description
//! declares it; what an FMU or interface does not support returns fmi2Error with a message. Each entry checks its pointers, catches panics, and logs failures.
//!
//! `fmi2Instantiate` needs the list of FMUs this library serves, so it is generated in the
//! adapter layer by [`export_fmi2_instantiate!`](crate::export_fmi2_instantiate).

#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::c_types::*;
use super::description::ModelDescription;
use super::instance::{str_arg, Failure, FmuInstance, Instance, Interface, Logger, Outcome};
use super::model::{Model, ModelError, ParameterValues};
use std::any::Any;
use std::cell::UnsafeCell;
use std::os::raw::{c_char, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

/// One FMU this library can instantiate, selected by its GUID.
pub struct FmuType {
    pub description: fn() -> &'static ModelDescription,
    /// What fmi2Set accepts: every parameter inside its table row's bounds, then the model's
    /// validation of the combination (for tools and tests that check the table's ranges).
    pub validate: fn(&ParameterValues) -> Result<(), ModelError>,
    pub create: fn(Logger, Interface) -> Box<dyn FmuInstance>,
}

impl FmuType {
    pub const fn of<M: Model>() -> Self {
        Self {
            description: M::description,
            validate: super::instance::validate::<M>,
            create: |logger, interface| Box::new(Instance::<M>::new(logger, interface)),
        }
    }
}

/// What an FMI instance handle points to. `busy` is set while an FMI call runs on the
/// instance, so that a call into the same instance from inside one of its callbacks (the 3.0
/// intermediate update, the logger) or from a second thread meanwhile is refused with an error
/// instead of aliasing the running call's instance (the standard allows neither).
pub(super) struct Component {
    busy: AtomicBool,
    /// A copy of the instance's logger as it was at instantiation, for the message of a refused
    /// overlapping call (the instance's own logger belongs to the running call then).
    logger: Logger,
    instance: UnsafeCell<Box<dyn FmuInstance>>,
}

impl Component {
    /// The handle an instantiation returns for `instance` (freed by fmi2FreeInstance).
    pub(super) fn into_handle(instance: Box<dyn FmuInstance>) -> *mut c_void {
        let component = Component {
            busy: AtomicBool::new(false),
            logger: instance.logger().clone(),
            instance: UnsafeCell::new(instance),
        };
        Box::into_raw(Box::new(component)) as *mut c_void
    }

    /// Marks the instance busy; false (and the refusal logged) if it already was.
    fn enter(&self, function: &str) -> bool {
        if self.busy.swap(true, Ordering::Acquire) {
            self.logger.log_failure(
                function,
                &Failure::error(
                    "called while another FMI call on this instance is running (from inside \
                     one of its callbacks, or from a second thread); the standard allows \
                     neither: refused, the running call goes on unaffected",
                ),
            );
            return false;
        }
        true
    }
}
type State = Box<dyn Any + Send>;

/// fmi2Instantiate for the FMUs in `types`.
///
/// # Safety
/// Pointer arguments must be null or valid as the FMI 2.0 standard requires.
#[allow(clippy::too_many_arguments)]
pub unsafe fn instantiate(
    types: &[FmuType],
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() {
        return std::ptr::null_mut();
    }
    let result = catch_unwind(AssertUnwindSafe(|| {
        let callbacks = *functions;
        let name = str_arg(instance_name).unwrap_or_default();
        let logger = Logger::new(callbacks, &name, logging_on != 0);
        let fail = |msg: String| {
            logger.log_failure("fmi2Instantiate", &Failure::error(msg));
            std::ptr::null_mut()
        };
        if instance_name.is_null() || name.is_empty() {
            return fail("instanceName is null or empty".into());
        }
        let interface = match fmu_type {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE => Interface::ModelExchange,
            _ => {
                return fail(format!(
                    "fmuType = {fmu_type} is not an fmi2Type; valid: fmi2ModelExchange \
                     ({FMI2_MODEL_EXCHANGE}), fmi2CoSimulation ({FMI2_CO_SIMULATION})"
                ))
            }
        };
        let Some(guid) = str_arg(guid) else {
            return fail("fmuGUID is null".into());
        };
        let ty = match find_type(types, &guid) {
            Ok(ty) => ty,
            Err(msg) => return fail(format!("fmuGUID {msg}")),
        };
        let d = (ty.description)();
        if interface == Interface::ModelExchange && !d.model_exchange {
            return fail(format!(
                "fmuType = fmi2ModelExchange ({FMI2_MODEL_EXCHANGE}) is not supported by {}; \
                 it is co-simulation only (fmi2CoSimulation = {FMI2_CO_SIMULATION})",
                d.model_name
            ));
        }
        Component::into_handle((ty.create)(logger, interface)) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// The FMU of `types` whose GUID (FMI 3.0: instantiation token) is `guid`; the refusal names
/// the FMUs this binary serves.
pub(super) fn find_type<'a>(types: &'a [FmuType], guid: &str) -> Result<&'a FmuType, String> {
    types
        .iter()
        .find(|t| (t.description)().guid == guid)
        .ok_or_else(|| {
            let known: Vec<String> = types
                .iter()
                .map(|t| {
                    let d = (t.description)();
                    format!("{} {}", d.model_name, d.guid)
                })
                .collect();
            format!(
                "{guid} does not match this binary; it serves: {}",
                known.join(", ")
            )
        })
}

/// Runs `f` on the instance behind `c`: null check, panic barrier, failure logging.
pub(super) unsafe fn with_instance(
    c: fmi2Component,
    function: &str,
    f: impl FnOnce(&mut dyn FmuInstance) -> Outcome,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Status::Error;
    }
    let component = &*(c as *const Component);
    if !component.enter(function) {
        return fmi2Status::Error;
    }
    // SAFETY: `enter` made this the only call using the instance until `busy` is cleared.
    let status = run_on(&mut **component.instance.get(), function, f);
    component.busy.store(false, Ordering::Release);
    status
}

/// The panic barrier and failure logging of [`with_instance`].
fn run_on(
    instance: &mut dyn FmuInstance,
    function: &str,
    f: impl FnOnce(&mut dyn FmuInstance) -> Outcome,
) -> fmi2Status {
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *instance)));
    match result {
        Ok(Ok(())) => fmi2Status::OK,
        Ok(Err(failure)) => {
            instance.logger().log_failure(function, &failure);
            failure.status
        }
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            instance.poison();
            instance.logger().log_failure(
                function,
                &Failure::error(format!(
                    "internal error ({what}); the instance is now in the error phase"
                )),
            );
            fmi2Status::Error
        }
    }
}

/// A C array argument as a slice (`n` may be 0 with a null pointer).
pub(super) unsafe fn slice_arg<'a, T>(p: *const T, n: usize, name: &str) -> Outcome<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Failure::error(format!(
            "argument {name} is null but its length is {n}"
        )))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

pub(super) unsafe fn slice_arg_mut<'a, T>(p: *mut T, n: usize, name: &str) -> Outcome<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Failure::error(format!(
            "argument {name} is null but its length is {n}"
        )))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}

/// Hands an FMU state to the importer: a new object when `*state` is null, else the importer's
/// earlier one is reused, as the standard allows.
///
/// # Safety
/// `state` must be non-null; `*state` null or a state this library made.
pub(super) unsafe fn store_state(state: *mut fmi2FMUstate, snapshot: State) {
    if (*state).is_null() {
        *state = Box::into_raw(Box::new(snapshot)) as fmi2FMUstate;
    } else {
        *((*state) as *mut State) = snapshot;
    }
}

pub(super) fn unsupported(what: &str) -> Outcome {
    Err(Failure::error(format!(
        "{what} is not supported by this FMU"
    )))
}

/// The body of fmi2GetFMUstate and its FMI 3.0 twin (`function` names the entry for the log).
pub(super) unsafe fn get_fmu_state(
    function: &str,
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, function, |i| {
        if state.is_null() {
            return Err(Failure::error("argument FMUstate is null"));
        }
        store_state(state, i.get_state()?);
        Ok(())
    })
}

/// The body of fmi2SetFMUstate and its FMI 3.0 twin (`function` names the entry for the log).
pub(super) unsafe fn set_fmu_state(
    function: &str,
    c: fmi2Component,
    state: fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, function, |i| {
        if state.is_null() {
            return Err(Failure::error("argument FMUstate is null"));
        }
        i.set_state(&**(state as *const State))
    })
}

/// The body of fmi2FreeFMUstate and its FMI 3.0 twin (`function` names the entry for the log).
pub(super) unsafe fn free_fmu_state(
    function: &str,

    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, function, |_| {
        if state.is_null() || (*state).is_null() {
            return Ok(());
        }
        drop(Box::from_raw((*state) as *mut State));
        *state = std::ptr::null_mut();
        Ok(())
    })
}

/// The body of fmi2SerializedFMUstateSize and its FMI 3.0 twin (`function` names the entry for the log).
pub(super) unsafe fn serialized_fmu_state_size(
    function: &str,

    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance(c, function, |i| {
        if state.is_null() || size.is_null() {
            return Err(Failure::error("argument FMUstate or size is null"));
        }
        *size = i.serialize_state(&**(state as *const State))?.len();
        Ok(())
    })
}

/// The body of fmi2SerializeFMUstate and its FMI 3.0 twin (`function` names the entry for the log).
pub(super) unsafe fn serialize_fmu_state(
    function: &str,

    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    with_instance(c, function, |i| {
        if state.is_null() {
            return Err(Failure::error("argument FMUstate is null"));
        }
        let blob = i.serialize_state(&**(state as *const State))?;
        if blob.len() != size {
            return Err(Failure::error(format!(
                "size = {size} does not match the serialized size {} \
                 (ask the serialized size first)",
                blob.len()
            )));
        }
        let out = slice_arg_mut(bytes as *mut u8, size, "serializedState")?;
        out.copy_from_slice(&blob);
        Ok(())
    })
}

/// The body of fmi2DeSerializeFMUstate and its FMI 3.0 twin (`function` names the entry for the log).
pub(super) unsafe fn deserialize_fmu_state(
    function: &str,

    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, function, |i| {
        if state.is_null() {
            return Err(Failure::error("argument FMUstate is null"));
        }
        let blob = slice_arg(bytes as *const u8, size, "serializedState")?;
        store_state(state, i.deserialize_state(blob)?);
        Ok(())
    })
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
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n_categories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2SetDebugLogging", |inst| {
        let cats = slice_arg(categories, n_categories, "categories")?;
        let mut names = Vec::with_capacity(cats.len());
        for &p in cats {
            names.push(str_arg(p).ok_or_else(|| Failure::error("a category name is null"))?);
        }
        inst.set_debug_logging(logging_on != 0, &names)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    if !(*(c as *const Component)).enter("fmi2FreeInstance") {
        // Freed from inside one of its own calls: the instance stays (freeing it would pull it
        // from under the running call).
        return;
    }
    let boxed = Box::from_raw(c as *mut Component);
    // Dropping a model must not unwind into the host either.
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: fmi2Real,
    start_time: fmi2Real,
    stop_time_defined: fmi2Boolean,
    stop_time: fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2SetupExperiment", |inst| {
        inst.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterInitializationMode", |i| {
        i.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2ExitInitializationMode", |i| {
        i.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Terminate", |i| i.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Reset", |i| i.reset())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2GetReal", |i| {
        let vrs = slice_arg(vr, nvr, "vr")?;
        let out = slice_arg_mut(value, nvr, "value")?;
        i.get_real(vrs, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, "fmi2GetInteger", |i| {
        let vrs = slice_arg(vr, nvr, "vr")?;
        let out = slice_arg_mut(value, nvr, "value")?;
        i.get_integer(vrs, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2GetBoolean", |i| {
        let vrs = slice_arg(vr, nvr, "vr")?;
        let out = slice_arg_mut(value, nvr, "value")?;
        i.get_boolean(vrs, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2GetString", |_| {
        if nvr == 0 {
            Ok(())
        } else {
            Err(Failure::error("this FMU has no String variables"))
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2SetReal", |i| {
        let vrs = slice_arg(vr, nvr, "vr")?;
        let values = slice_arg(value, nvr, "value")?;
        i.set_real(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    with_instance(c, "fmi2SetInteger", |i| {
        let vrs = slice_arg(vr, nvr, "vr")?;
        let values = slice_arg(value, nvr, "value")?;
        i.set_integer(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2SetBoolean", |i| {
        let vrs = slice_arg(vr, nvr, "vr")?;
        let values = slice_arg(value, nvr, "value")?;
        i.set_boolean(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    nvr: usize,
    _value: *const fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2SetString", |_| {
        if nvr == 0 {
            Ok(())
        } else {
            Err(Failure::error("this FMU has no String variables"))
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    get_fmu_state("fmi2GetFMUstate", c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    set_fmu_state("fmi2SetFMUstate", c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    free_fmu_state("fmi2FreeFMUstate", c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    serialized_fmu_state_size("fmi2SerializedFMUstateSize", c, state, size)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    serialize_fmu_state("fmi2SerializeFMUstate", c, state, bytes, size)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    deserialize_fmu_state("fmi2DeSerializeFMUstate", c, bytes, size, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _unknown: *const fmi2ValueReference,
    _n_unknown: usize,
    _known: *const fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const fmi2Real,
    _dv_unknown: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2GetDirectionalDerivative", |_| {
        unsupported("fmi2GetDirectionalDerivative")
    })
}

// ---- Model Exchange (FMUs that declare it; the others refuse at fmi2Instantiate, and a
// co-simulation instance refuses each of these with a message).

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterEventMode", |i| i.enter_event_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    info: *mut fmi2EventInfo,
) -> fmi2Status {
    with_instance(c, "fmi2NewDiscreteStates", |i| {
        if info.is_null() {
            return Err(Failure::error("argument fmi2eventInfo is null"));
        }
        *info = i.new_discrete_states()?;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterContinuousTimeMode", |i| {
        i.enter_continuous_time_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _no_set_prior: fmi2Boolean,
    enter_event_mode: *mut fmi2Boolean,
    terminate: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2CompletedIntegratorStep", |i| {
        if enter_event_mode.is_null() || terminate.is_null() {
            return Err(Failure::error(
                "argument enterEventMode or terminateSimulation is null",
            ));
        }
        let (event, stop) = i.completed_integrator_step()?;
        *enter_event_mode = fmi2Boolean::from(event);
        *terminate = fmi2Boolean::from(stop);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    with_instance(c, "fmi2SetTime", |i| i.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, "fmi2SetContinuousStates", |i| {
        let x = slice_arg(x, nx, "x")?;
        i.set_continuous_states(x)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    dx: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, "fmi2GetDerivatives", |i| {
        let dx = slice_arg_mut(dx, nx, "derivatives")?;
        i.get_derivatives(dx)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    indicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    with_instance(c, "fmi2GetEventIndicators", |i| {
        let z = slice_arg_mut(indicators, ni, "eventIndicators")?;
        i.get_event_indicators(z)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, "fmi2GetContinuousStates", |i| {
        let x = slice_arg_mut(x, nx, "x")?;
        i.get_continuous_states(x)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    with_instance(c, "fmi2GetNominalsOfContinuousStates", |i| {
        let x = slice_arg_mut(x_nominal, nx, "x_nominal")?;
        i.get_nominals(x)
    })
}

// ---- Co-Simulation.

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2SetRealInputDerivatives", |_| {
        unsupported("fmi2SetRealInputDerivatives")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2GetRealOutputDerivatives", |_| {
        unsupported("fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder = 0)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    current_communication_point: fmi2Real,
    communication_step_size: fmi2Real,
    _no_set_fmu_state_prior: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2DoStep", |i| {
        i.do_step(current_communication_point, communication_step_size)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2CancelStep", |_| {
        unsupported("fmi2CancelStep (steps are synchronous)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    with_instance(c, "fmi2GetStatus", |_| {
        unsupported("fmi2GetStatus (steps are synchronous)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    with_instance(c, "fmi2GetRealStatus", |i| {
        if value.is_null() {
            return Err(Failure::error("argument value is null"));
        }
        if kind != FMI2_LAST_SUCCESSFUL_TIME {
            return Err(Failure::error(format!(
                "status kind {kind} is not a Real status; valid: fmi2LastSuccessfulTime \
                 ({FMI2_LAST_SUCCESSFUL_TIME})"
            )));
        }
        *value = i.time();
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    with_instance(c, "fmi2GetIntegerStatus", |_| {
        unsupported("fmi2GetIntegerStatus")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2GetBooleanStatus", |_| {
        if value.is_null() {
            return Err(Failure::error("argument value is null"));
        }
        if kind != FMI2_TERMINATED {
            return Err(Failure::error(format!(
                "status kind {kind} is not a Boolean status; valid: fmi2Terminated \
                 ({FMI2_TERMINATED})"
            )));
        }
        // fmi2Terminated asks whether the slave wants the simulation to end; this one never
        // does on its own (a failed step returns fmi2Error instead).
        *value = FMI2_FALSE;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    _kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    with_instance(c, "fmi2GetStringStatus", |_| {
        unsupported("fmi2GetStringStatus")
    })
}

/// Defines the exported `fmi2Instantiate` for the FMUs listed (an expression of type
/// `&[FmuType]`). Invoke exactly once, in the adapter layer.
#[macro_export]
macro_rules! export_fmi2_instantiate {
    ($types:expr) => {
        /// fmi2Instantiate: selects the FMU by GUID.
        ///
        /// # Safety
        /// Called by FMI importers with arguments as the FMI 2.0 standard defines.
        #[no_mangle]
        pub unsafe extern "C" fn fmi2Instantiate(
            instance_name: $crate::fmi::c_types::fmi2String,
            fmu_type: $crate::fmi::c_types::fmi2Type,
            guid: $crate::fmi::c_types::fmi2String,
            resource_location: $crate::fmi::c_types::fmi2String,
            functions: *const $crate::fmi::c_types::fmi2CallbackFunctions,
            visible: $crate::fmi::c_types::fmi2Boolean,
            logging_on: $crate::fmi::c_types::fmi2Boolean,
        ) -> $crate::fmi::c_types::fmi2Component {
            $crate::fmi::abi::instantiate(
                $types,
                instance_name,
                fmu_type,
                guid,
                resource_location,
                functions,
                visible,
                logging_on,
            )
        }
    };
}
