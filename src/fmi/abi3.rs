//! The FMI 3.0 C entry points: co-simulation here, Model Exchange in [`super::abi3_me`]
//! (docs/fmi.md, "FMI 3.0"). They drive the same generic instance ([`FmuInstance`]) as the FMI
//! 2.0 entry points of [`super::abi`], with the same checks, panic barrier and logging; every
//! other function of the 3.0 API is exported and returns fmi3Error with a logged message
//! (Scheduled Execution instantiation returns null, after a message). No physics here.
//!
//! `fmi3InstantiateCoSimulation` and `fmi3InstantiateModelExchange` need the list of FMUs this
//! library serves, so they are generated in the adapter layer by
//! [`export_fmi3_instantiate!`](crate::export_fmi3_instantiate).

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use super::abi::{
    deserialize_fmu_state, find_type, free_fmu_state, get_fmu_state, serialize_fmu_state,
    serialized_fmu_state_size, set_fmu_state, slice_arg, slice_arg_mut, unsupported, with_instance,
    Component, FmuType,
};
use super::c_types::*;
use super::description::{Kind, TIME_VALUE_REFERENCE};
use super::instance::{str_arg, Failure, FmuInstance, Interface, Logger, Outcome};
use super::intermediate::IntermediateUpdate;
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Runs `f` on the instance (see [`with_instance`]) and returns the 3.0 status.
pub(super) unsafe fn with3(
    c: fmi3Instance,
    function: &str,
    f: impl FnOnce(&mut dyn FmuInstance) -> Outcome,
) -> fmi3Status {
    with_instance(c, function, f).into()
}

/// 3.0 passes the number of values beside the number of value references (for arrays); the
/// functions other than fmi3GetFloat64 take scalars only, so the two must agree.
fn scalar_count(n_vr: usize, n_values: usize) -> Outcome {
    if n_vr == n_values {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "nValues = {n_values} differs from nValueReferences = {n_vr}; the variables of \
             this type are scalars (one value per value reference; the array outputs are \
             Float64, read with fmi3GetFloat64)"
        )))
    }
}

/// The number of values of each of `vrs` (1 for scalars and `time`, the array size for an
/// array), refusing an unknown value reference and a total that is not `n_values` (the
/// standard: nValues counts the serialized values of all value references together).
fn element_counts(inst: &dyn FmuInstance, vrs: &[u32], n_values: usize) -> Outcome<Vec<usize>> {
    let d = inst.description();
    let mut counts = Vec::with_capacity(vrs.len());
    for &vr in vrs {
        counts.push(if vr == TIME_VALUE_REFERENCE {
            1
        } else {
            inst.element_count(vr).ok_or_else(|| {
                Failure::error(format!(
                    "unknown value reference {vr} (valid: 0..{} and {TIME_VALUE_REFERENCE} for \
                     time)",
                    d.variables.len()
                ))
            })?
        });
    }
    let total = counts.iter().try_fold(0usize, |a, &c| a.checked_add(c));
    if total != Some(n_values) {
        let arrays: Vec<String> = vrs
            .iter()
            .zip(&counts)
            .filter_map(|(&vr, &c)| {
                let v = d.variable(vr).filter(|v| v.dimension.is_some())?;
                Some(format!("{} has {c}", v.name))
            })
            .collect();
        return Err(Failure::error(format!(
            "nValues = {n_values} but the {} value references have {} values together \
             (one per scalar{}{})",
            vrs.len(),
            total.map_or("too many".to_string(), |t| t.to_string()),
            if arrays.is_empty() { "" } else { "; " },
            arrays.join(", ")
        )));
    }
    Ok(counts)
}

/// Refuses the value references among `vrs` whose table row is not of the 3.0 type `type3`:
/// Int32 is the table's Integer, Int64 its Enumeration (FMI 3.0 accesses enumerations as Int64).
fn check_kinds(inst: &dyn FmuInstance, vrs: &[u32], type3: &str) -> Outcome {
    let d = inst.description();
    for &vr in vrs {
        let ok = match d.variable(vr).map(|v| v.kind) {
            Some(Kind::Integer { .. }) => type3 == "Int32",
            Some(Kind::Enumeration { .. }) => type3 == "Int64",
            // Unknown vrs and the other types are refused by the instance, with their message.
            _ => true,
        };
        if !ok {
            let v = d.variable(vr).map_or("?", |v| v.name);
            return Err(Failure::error(format!(
                "value reference {vr} ({v}) is not an {type3} variable (FMI 3.0: Integer \
                 variables are Int32, enumerations Int64)"
            )));
        }
    }
    Ok(())
}

/// The logger of an instance-to-be, for refusals at instantiation.
pub(super) unsafe fn instantiation_logger(
    instance_name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    logging_on: fmi3Boolean,
) -> Logger {
    let name = str_arg(instance_name).unwrap_or_default();
    Logger::new_fmi3(environment, log_message, &name, logging_on != 0)
}

/// The FMU of `types` that an instantiation asks for by its token, after checking the
/// instance name; the refusal's message otherwise.
///
/// # Safety
/// Both pointers must be null or NUL-terminated strings.
pub(super) unsafe fn instantiated_type(
    types: &[FmuType],
    instance_name: fmi3String,
    instantiation_token: fmi3String,
) -> Result<&FmuType, String> {
    if str_arg(instance_name).unwrap_or_default().is_empty() {
        return Err("instanceName is null or empty".into());
    }
    let token = str_arg(instantiation_token).ok_or("instantiationToken is null")?;
    find_type(types, &token).map_err(|msg| format!("instantiationToken {msg}"))
}

/// fmi3InstantiateCoSimulation for the FMUs in `types`.
///
/// # Safety
/// Pointer arguments must be null or valid as the FMI 3.0 standard requires.
pub unsafe fn instantiate_co_simulation(
    types: &[FmuType],
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    instance_environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    intermediate_update: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let logger =
            instantiation_logger(instance_name, instance_environment, log_message, logging_on);
        let fail = |msg: String| {
            logger.log_failure("fmi3InstantiateCoSimulation", &Failure::error(msg));
            std::ptr::null_mut()
        };
        let ty = match instantiated_type(types, instance_name, instantiation_token) {
            Ok(ty) => ty,
            Err(msg) => return fail(msg),
        };
        if event_mode_used != 0 {
            return fail(
                "eventModeUsed = true, but this FMU has no event mode (hasEventMode = false)"
                    .into(),
            );
        }
        if n_required_intermediate_variables != 0 {
            return fail(format!(
                "nRequiredIntermediateVariables = {n_required_intermediate_variables}, but no \
                 variable of this FMU can be set or read during an intermediate update (none \
                 has intermediateUpdate = true); valid: 0"
            ));
        }
        let mut instance = (ty.create)(logger, Interface::CoSimulation);
        if let Some(callback) = IntermediateUpdate::new(
            instance_environment,
            intermediate_update,
            early_return_allowed != 0,
        ) {
            instance.set_intermediate_update(callback);
        }
        Component::into_handle(instance) as fmi3Instance
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// Refuses an interface this library does not offer in FMI 3.0, with a message.
unsafe fn refuse_instantiation(
    function: &str,
    instance_name: fmi3String,
    environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    what: &str,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        let logger = instantiation_logger(instance_name, environment, log_message, FMI3_TRUE);
        logger.log_failure(
            function,
            &Failure::error(format!(
                "{what} is not supported in FMI 3.0 by this library (FMI 3.0: co-simulation, \
                 and Model Exchange for ChargedGasKinetic3.fmu)"
            )),
        );
    }));
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: fmi3String,
    _instantiation_token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    instance_environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
    _clock_update: *const std::ffi::c_void,
    _lock_preemption: *const std::ffi::c_void,
    _unlock_preemption: *const std::ffi::c_void,
) -> fmi3Instance {
    refuse_instantiation(
        "fmi3InstantiateScheduledExecution",
        instance_name,
        instance_environment,
        log_message,
        "Scheduled Execution",
    )
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    logging_on: fmi3Boolean,
    n_categories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    with3(c, "fmi3SetDebugLogging", |inst| {
        let cats = slice_arg(categories, n_categories, "categories")?;
        let mut names = Vec::with_capacity(cats.len());
        for &p in cats {
            names.push(str_arg(p).ok_or_else(|| Failure::error("a category name is null"))?);
        }
        inst.set_debug_logging(logging_on != 0, &names)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    super::abi::fmi2FreeInstance(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    tolerance_defined: fmi3Boolean,
    tolerance: fmi3Float64,
    start_time: fmi3Float64,
    stop_time_defined: fmi3Boolean,
    stop_time: fmi3Float64,
) -> fmi3Status {
    with3(c, "fmi3EnterInitializationMode", |inst| {
        // 3.0 folds fmi2SetupExperiment into this call.
        inst.setup_experiment(
            (tolerance_defined != 0).then_some(tolerance),
            start_time,
            (stop_time_defined != 0).then_some(stop_time),
        )?;
        inst.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    with3(c, "fmi3ExitInitializationMode", |i| {
        i.exit_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    with3(c, "fmi3Terminate", |i| i.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    with3(c, "fmi3Reset", |i| i.reset())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    current_communication_point: fmi3Float64,
    communication_step_size: fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut fmi3Float64,
) -> fmi3Status {
    with3(c, "fmi3DoStep", |i| {
        if event_handling_needed.is_null()
            || terminate_simulation.is_null()
            || early_return.is_null()
            || last_successful_time.is_null()
        {
            return Err(Failure::error(
                "argument eventHandlingNeeded, terminateSimulation, earlyReturn or \
                 lastSuccessfulTime is null",
            ));
        }
        let result = i.do_step(current_communication_point, communication_step_size);
        // Honest outputs whatever happened: no events (no event mode), the FMU never asks to
        // stop on its own (a failed step is fmi3Error), and the last successful time is the
        // instance time: the step's end after success, the time an early-return request asked
        // for (then earlyReturn: only possible with earlyReturnAllowed), its start after a
        // refusal or a failure.
        let end = current_communication_point + communication_step_size;
        *event_handling_needed = FMI3_FALSE;
        *terminate_simulation = FMI3_FALSE;
        *early_return = if result.is_ok() && i.time() < end {
            FMI3_TRUE
        } else {
            FMI3_FALSE
        };
        *last_successful_time = i.time();
        result
    })
}

// ---- Getters and setters of the types this FMU has.

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3GetFloat64", |i| {
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        let counts = element_counts(i, vrs, n_values)?;
        let out = slice_arg_mut(values, n_values, "values")?;
        let d = i.description();
        let is_array = |r: u32| d.variable(r).is_some_and(|v| v.dimension.is_some());
        if !vrs
            .iter()
            .any(|&r| r == TIME_VALUE_REFERENCE || is_array(r))
        {
            return i.get_real(vrs, out);
        }
        // Every value reference is checked before any value is read, as in the all-scalar call
        // (element_counts refused the unknown ones).
        for &r in vrs.iter().filter(|&&r| r != TIME_VALUE_REFERENCE) {
            if let Some(v) = d
                .variable(r)
                .filter(|v| !matches!(v.kind, Kind::Real { .. }))
            {
                return Err(Failure::error(format!(
                    "variable {} (vr {r}) is of type {}, not Real",
                    v.name,
                    v.type_name()
                )));
            }
        }
        // The independent variable `time` is no table row: the instance time. An array fills
        // its element count of values (serialized one after another).
        let mut rest = out;
        for (&r, &count) in vrs.iter().zip(&counts) {
            let (head, tail) = std::mem::take(&mut rest).split_at_mut(count);
            rest = tail;
            if r == TIME_VALUE_REFERENCE {
                head[0] = i.time();
            } else if is_array(r) {
                i.get_real_array(r, head)?;
            } else {
                i.get_real(&[r], head)?;
            }
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Float64,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3SetFloat64", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        if vrs.contains(&TIME_VALUE_REFERENCE) {
            return Err(Failure::error(format!(
                "value reference {TIME_VALUE_REFERENCE} is the independent variable time, which \
                 cannot be set"
            )));
        }
        i.set_real(vrs, slice_arg(values, nvr, "values")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3GetInt32", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        check_kinds(i, vrs, "Int32")?;
        i.get_integer(vrs, slice_arg_mut(values, nvr, "values")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int32,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3SetInt32", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        check_kinds(i, vrs, "Int32")?;
        i.set_integer(vrs, slice_arg(values, nvr, "values")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3GetInt64", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        check_kinds(i, vrs, "Int64")?;
        let mut v = vec![0i32; nvr];
        i.get_integer(vrs, &mut v)?;
        let out = slice_arg_mut(values, nvr, "values")?;
        for (o, x) in out.iter_mut().zip(v) {
            *o = i64::from(x);
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Int64,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3SetInt64", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        check_kinds(i, vrs, "Int64")?;
        let mut v = Vec::with_capacity(nvr);
        for (&r, &x) in vrs.iter().zip(slice_arg(values, nvr, "values")?) {
            v.push(i32::try_from(x).map_err(|_| {
                Failure::error(format!(
                    "value {x} for value reference {r} is not an item of its enumeration"
                ))
            })?);
        }
        i.set_integer(vrs, &v)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3GetBoolean", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        let mut v = vec![0 as fmi2Boolean; nvr];
        i.get_boolean(vrs, &mut v)?;
        let out = slice_arg_mut(values, nvr, "values")?;
        for (o, x) in out.iter_mut().zip(v) {
            *o = if x != 0 { FMI3_TRUE } else { FMI3_FALSE };
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const fmi3Boolean,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3SetBoolean", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        let v: Vec<fmi2Boolean> = slice_arg(values, nvr, "values")?
            .iter()
            .map(|&b| fmi2Boolean::from(b != 0))
            .collect();
        i.set_boolean(vrs, &v)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetUInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *mut u64,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3GetUInt64", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        i.get_uint64(vrs, slice_arg_mut(values, nvr, "values")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetUInt64(
    c: fmi3Instance,
    vr: *const fmi3ValueReference,
    nvr: usize,
    values: *const u64,
    n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3SetUInt64", |i| {
        scalar_count(nvr, n_values)?;
        let vrs = slice_arg(vr, nvr, "valueReferences")?;
        i.set_uint64(vrs, slice_arg(values, nvr, "values")?)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: fmi3Instance) -> fmi3Status {
    with3(c, "fmi3EnterConfigurationMode", |i| {
        i.enter_configuration_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: fmi3Instance) -> fmi3Status {
    with3(c, "fmi3ExitConfigurationMode", |i| {
        i.exit_configuration_mode()
    })
}

// ---- FMU state (the same snapshots as FMI 2.0's).

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    get_fmu_state("fmi3GetFMUState", c, state).into()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    set_fmu_state("fmi3SetFMUState", c, state).into()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    free_fmu_state("fmi3FreeFMUState", c, state).into()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    serialized_fmu_state_size("fmi3SerializedFMUStateSize", c, state, size).into()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    serialize_fmu_state(
        "fmi3SerializeFMUState",
        c,
        state,
        bytes as *mut fmi2Byte,
        size,
    )
    .into()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    bytes: *const fmi3Byte,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    deserialize_fmu_state(
        "fmi3DeserializeFMUState",
        c,
        bytes as *const fmi2Byte,
        size,
        state,
    )
    .into()
}

// ---- The types this FMU has no variables of: an empty call is fine, any value reference is
// refused with a message.

macro_rules! no_variables_of_type {
    ($($get:ident, $set:ident: $t:ty, $name:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: fmi3Instance,
            _vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *mut $t,
            _n_values: usize,
        ) -> fmi3Status {
            with3(c, stringify!($get), |_| no_variables(nvr, $name))
        }

        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: fmi3Instance,
            _vr: *const fmi3ValueReference,
            nvr: usize,
            _values: *const $t,
            _n_values: usize,
        ) -> fmi3Status {
            with3(c, stringify!($set), |_| no_variables(nvr, $name))
        }
    )*};
}

fn no_variables(nvr: usize, type_name: &str) -> Outcome {
    if nvr == 0 {
        Ok(())
    } else {
        Err(Failure::error(format!(
            "this FMU has no {type_name} variables"
        )))
    }
}

no_variables_of_type! {
    fmi3GetFloat32, fmi3SetFloat32: f32, "Float32";
    fmi3GetInt8, fmi3SetInt8: i8, "Int8";
    fmi3GetUInt8, fmi3SetUInt8: u8, "UInt8";
    fmi3GetInt16, fmi3SetInt16: i16, "Int16";
    fmi3GetUInt16, fmi3SetUInt16: u16, "UInt16";
    fmi3GetUInt32, fmi3SetUInt32: u32, "UInt32";
    fmi3GetString, fmi3SetString: fmi3String, "String";
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    nvr: usize,
    _value_sizes: *mut usize,
    _values: *mut *const fmi3Byte,
    _n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3GetBinary", |_| no_variables(nvr, "Binary"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    nvr: usize,
    _value_sizes: *const usize,
    _values: *const *const fmi3Byte,
    _n_values: usize,
) -> fmi3Status {
    with3(c, "fmi3SetBinary", |_| no_variables(nvr, "Binary"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *mut fmi3Boolean,
) -> fmi3Status {
    with3(c, "fmi3GetClock", |_| no_variables(nvr, "Clock"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetClock(
    c: fmi3Instance,
    _vr: *const fmi3ValueReference,
    nvr: usize,
    _values: *const fmi3Boolean,
) -> fmi3Status {
    with3(c, "fmi3SetClock", |_| no_variables(nvr, "Clock"))
}

// ---- Functions of features this FMU does not declare: fmi3Error with a message naming the
// flag or interface that says so.

macro_rules! not_supported {
    ($($name:ident($($arg:ty),*) => $why:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: fmi3Instance $(, _: $arg)*) -> fmi3Status {
            with3(c, stringify!($name), |_| {
                unsupported(concat!(stringify!($name), " (", $why, ")"))
            })
        }
    )*};
}

not_supported! {
    fmi3EnterStepMode() => "hasEventMode = false: step mode follows initialization";
    fmi3EvaluateDiscreteStates() => "providesEvaluateDiscreteStates = false";
    fmi3GetNumberOfVariableDependencies(fmi3ValueReference, *mut usize)
        => "the dependencies are in the ModelStructure of modelDescription.xml";
    fmi3GetVariableDependencies(
        fmi3ValueReference, *mut usize, *mut fmi3ValueReference, *mut usize, *mut c_int, usize
    ) => "the dependencies are in the ModelStructure of modelDescription.xml";
    fmi3GetDirectionalDerivative(
        *const fmi3ValueReference, usize, *const fmi3ValueReference, usize,
        *const fmi3Float64, usize, *mut fmi3Float64, usize
    ) => "providesDirectionalDerivatives = false";
    fmi3GetAdjointDerivative(
        *const fmi3ValueReference, usize, *const fmi3ValueReference, usize,
        *const fmi3Float64, usize, *mut fmi3Float64, usize
    ) => "providesAdjointDerivatives = false";
    fmi3GetIntervalDecimal(*const fmi3ValueReference, usize, *mut fmi3Float64, *mut c_int)
        => "this FMU has no clocks";
    fmi3GetIntervalFraction(*const fmi3ValueReference, usize, *mut u64, *mut u64, *mut c_int)
        => "this FMU has no clocks";
    fmi3GetShiftDecimal(*const fmi3ValueReference, usize, *mut fmi3Float64)
        => "this FMU has no clocks";
    fmi3GetShiftFraction(*const fmi3ValueReference, usize, *mut u64, *mut u64)
        => "this FMU has no clocks";
    fmi3SetIntervalDecimal(*const fmi3ValueReference, usize, *const fmi3Float64)
        => "this FMU has no clocks";
    fmi3SetIntervalFraction(*const fmi3ValueReference, usize, *const u64, *const u64)
        => "this FMU has no clocks";
    fmi3SetShiftDecimal(*const fmi3ValueReference, usize, *const fmi3Float64)
        => "this FMU has no clocks";
    fmi3SetShiftFraction(*const fmi3ValueReference, usize, *const u64, *const u64)
        => "this FMU has no clocks";
    fmi3GetOutputDerivatives(
        *const fmi3ValueReference, usize, *const fmi3Int32, *mut fmi3Float64, usize
    ) => "maxOutputDerivativeOrder = 0";
    fmi3ActivateModelPartition(fmi3ValueReference, fmi3Float64)
        => "no Scheduled Execution in FMI 3.0";
}

/// Defines the exported `fmi3InstantiateCoSimulation` and `fmi3InstantiateModelExchange` for
/// the FMUs listed (an expression of type `&[FmuType]`). Invoke exactly once, in the adapter
/// layer.
#[macro_export]
macro_rules! export_fmi3_instantiate {
    ($types:expr) => {
        /// fmi3InstantiateCoSimulation: selects the FMU by instantiation token.
        ///
        /// # Safety
        /// Called by FMI importers with arguments as the FMI 3.0 standard defines.
        #[no_mangle]
        #[allow(clippy::too_many_arguments)]
        pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
            instance_name: $crate::fmi::c_types::fmi3String,
            instantiation_token: $crate::fmi::c_types::fmi3String,
            resource_path: $crate::fmi::c_types::fmi3String,
            visible: $crate::fmi::c_types::fmi3Boolean,
            logging_on: $crate::fmi::c_types::fmi3Boolean,
            event_mode_used: $crate::fmi::c_types::fmi3Boolean,
            early_return_allowed: $crate::fmi::c_types::fmi3Boolean,
            required_intermediate_variables: *const $crate::fmi::c_types::fmi3ValueReference,
            n_required_intermediate_variables: usize,
            instance_environment: $crate::fmi::c_types::fmi3InstanceEnvironment,
            log_message: $crate::fmi::c_types::fmi3LogMessageCallback,
            intermediate_update: $crate::fmi::c_types::fmi3IntermediateUpdateCallback,
        ) -> $crate::fmi::c_types::fmi3Instance {
            $crate::fmi::abi3::instantiate_co_simulation(
                $types,
                instance_name,
                instantiation_token,
                resource_path,
                visible,
                logging_on,
                event_mode_used,
                early_return_allowed,
                required_intermediate_variables,
                n_required_intermediate_variables,
                instance_environment,
                log_message,
                intermediate_update,
            )
        }

        /// fmi3InstantiateModelExchange: selects the FMU by instantiation token; an FMU
        /// without Model Exchange refuses (null, with a message).
        ///
        /// # Safety
        /// Called by FMI importers with arguments as the FMI 3.0 standard defines.
        #[no_mangle]
        pub unsafe extern "C" fn fmi3InstantiateModelExchange(
            instance_name: $crate::fmi::c_types::fmi3String,
            instantiation_token: $crate::fmi::c_types::fmi3String,
            resource_path: $crate::fmi::c_types::fmi3String,
            visible: $crate::fmi::c_types::fmi3Boolean,
            logging_on: $crate::fmi::c_types::fmi3Boolean,
            instance_environment: $crate::fmi::c_types::fmi3InstanceEnvironment,
            log_message: $crate::fmi::c_types::fmi3LogMessageCallback,
        ) -> $crate::fmi::c_types::fmi3Instance {
            $crate::fmi::abi3_me::instantiate_model_exchange(
                $types,
                instance_name,
                instantiation_token,
                resource_path,
                visible,
                logging_on,
                instance_environment,
                log_message,
            )
        }
    };
}
