//! The FMI 3.0 Model Exchange entry points (docs/fmi.md, "FMI 3.0"). Each maps onto the
//! generic instance's Model Exchange methods, the same ones the FMI 2.0 entry points of
//! [`super::abi`] call, so there is one state machine and one set of checks for both versions;
//! new here are only the 3.0 argument shapes and the two counts without a 2.0 twin
//! (`fmi3GetNumberOfContinuousStates`, `fmi3GetNumberOfEventIndicators`). A co-simulation
//! instance refuses every one of them, naming the interface. No physics here.

#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

use super::abi::{slice_arg, slice_arg_mut, Component, FmuType};
use super::abi3::{instantiated_type, instantiation_logger, with3};
use super::c_types::*;
use super::instance::{Failure, FmuInstance, Interface, Outcome};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// fmi3InstantiateModelExchange for the FMUs in `types`: null, after a logged message, for an
/// FMU whose description declares no Model Exchange.
///
/// # Safety
/// Pointer arguments must be null or valid as the FMI 3.0 standard requires.
pub unsafe fn instantiate_model_exchange(
    types: &[FmuType],
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    _resource_path: fmi3String,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    instance_environment: fmi3InstanceEnvironment,
    log_message: fmi3LogMessageCallback,
) -> fmi3Instance {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let logger =
            instantiation_logger(instance_name, instance_environment, log_message, logging_on);
        let fail = |msg: String| {
            logger.log_failure("fmi3InstantiateModelExchange", &Failure::error(msg));
            std::ptr::null_mut()
        };
        let ty = match instantiated_type(types, instance_name, instantiation_token) {
            Ok(ty) => ty,
            Err(msg) => return fail(msg),
        };
        let d = (ty.description)();
        if !d.model_exchange {
            return fail(format!(
                "Model Exchange is not supported by {}: it is co-simulation only \
                 (fmi3InstantiateCoSimulation)",
                d.model_name
            ));
        }
        let instance = (ty.create)(logger, Interface::ModelExchange);
        Component::into_handle(instance) as fmi3Instance
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// Refuses a Model Exchange function without a 2.0 twin on a co-simulation instance (the
/// others are refused by the instance's own interface check).
fn model_exchange_only(inst: &dyn FmuInstance, function: &str) -> Outcome {
    match inst.instantiated_for() {
        Interface::ModelExchange => Ok(()),
        Interface::CoSimulation => Err(Failure::error(format!(
            "{function} is a Model Exchange function; this instance was instantiated for \
             co-simulation"
        ))),
    }
}

/// Null out-arguments are refused before anything happens.
fn non_null<T>(pointers: &[*mut T], names: &str) -> Outcome {
    if pointers.iter().any(|p| p.is_null()) {
        Err(Failure::error(format!("argument {names} is null")))
    } else {
        Ok(())
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(c: fmi3Instance) -> fmi3Status {
    with3(c, "fmi3EnterEventMode", |i| {
        if i.instantiated_for() == Interface::CoSimulation {
            return Err(Failure::error(
                "this co-simulation instance has no event mode (hasEventMode = false)",
            ));
        }
        i.enter_event_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: fmi3Instance,
    discrete_states_need_update: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    nominals_of_continuous_states_changed: *mut fmi3Boolean,
    values_of_continuous_states_changed: *mut fmi3Boolean,
    next_event_time_defined: *mut fmi3Boolean,
    next_event_time: *mut fmi3Float64,
) -> fmi3Status {
    with3(c, "fmi3UpdateDiscreteStates", |i| {
        if i.instantiated_for() == Interface::CoSimulation {
            return Err(Failure::error(
                "this co-simulation instance has no event mode (hasEventMode = false)",
            ));
        }
        non_null(
            &[
                discrete_states_need_update,
                terminate_simulation,
                nominals_of_continuous_states_changed,
                values_of_continuous_states_changed,
                next_event_time_defined,
            ],
            "discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged, \
             valuesOfContinuousStatesChanged or nextEventTimeDefined",
        )?;
        non_null(&[next_event_time], "nextEventTime")?;
        let info = i.new_discrete_states()?;
        let flag = |b: fmi2Boolean| if b != 0 { FMI3_TRUE } else { FMI3_FALSE };
        *discrete_states_need_update = flag(info.new_discrete_states_needed);
        *terminate_simulation = flag(info.terminate_simulation);
        *nominals_of_continuous_states_changed = flag(info.nominals_of_continuous_states_changed);
        *values_of_continuous_states_changed = flag(info.values_of_continuous_states_changed);
        *next_event_time_defined = flag(info.next_event_time_defined);
        *next_event_time = info.next_event_time;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: fmi3Instance) -> fmi3Status {
    with3(c, "fmi3EnterContinuousTimeMode", |i| {
        i.enter_continuous_time_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    c: fmi3Instance,
    _no_set_fmu_state_prior_to_current_point: fmi3Boolean,
    enter_event_mode: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
) -> fmi3Status {
    with3(c, "fmi3CompletedIntegratorStep", |i| {
        non_null(
            &[enter_event_mode, terminate_simulation],
            "enterEventMode or terminateSimulation",
        )?;
        let (event, stop) = i.completed_integrator_step()?;
        *enter_event_mode = u8::from(event);
        *terminate_simulation = u8::from(stop);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(c: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    with3(c, "fmi3SetTime", |i| i.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    c: fmi3Instance,
    continuous_states: *const fmi3Float64,
    n_continuous_states: usize,
) -> fmi3Status {
    with3(c, "fmi3SetContinuousStates", |i| {
        let x = slice_arg(continuous_states, n_continuous_states, "continuousStates")?;
        i.set_continuous_states(x)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStates(
    c: fmi3Instance,
    continuous_states: *mut fmi3Float64,
    n_continuous_states: usize,
) -> fmi3Status {
    with3(c, "fmi3GetContinuousStates", |i| {
        let x = slice_arg_mut(continuous_states, n_continuous_states, "continuousStates")?;
        i.get_continuous_states(x)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(
    c: fmi3Instance,
    derivatives: *mut fmi3Float64,
    n_continuous_states: usize,
) -> fmi3Status {
    with3(c, "fmi3GetContinuousStateDerivatives", |i| {
        let dx = slice_arg_mut(derivatives, n_continuous_states, "derivatives")?;
        i.get_derivatives(dx)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(
    c: fmi3Instance,
    nominals: *mut fmi3Float64,
    n_continuous_states: usize,
) -> fmi3Status {
    with3(c, "fmi3GetNominalsOfContinuousStates", |i| {
        let x = slice_arg_mut(nominals, n_continuous_states, "nominals")?;
        i.get_nominals(x)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    c: fmi3Instance,
    event_indicators: *mut fmi3Float64,
    n_event_indicators: usize,
) -> fmi3Status {
    with3(c, "fmi3GetEventIndicators", |i| {
        let z = slice_arg_mut(event_indicators, n_event_indicators, "eventIndicators")?;
        i.get_event_indicators(z)
    })
}

/// The number of continuous states: a constant of the description, answered in every phase of
/// a Model Exchange instance (as the Reference FMUs do; the standard lists it for Instantiated
/// and Event Mode, where it can change with structural parameters, which this FMU has none of).
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    c: fmi3Instance,
    n_continuous_states: *mut usize,
) -> fmi3Status {
    with3(c, "fmi3GetNumberOfContinuousStates", |i| {
        model_exchange_only(i, "fmi3GetNumberOfContinuousStates")?;
        non_null(&[n_continuous_states], "nContinuousStates")?;
        *n_continuous_states = i.description().states().len();
        Ok(())
    })
}

/// The number of event indicators: 0 (no state events; docs/fmi.md, "Model Exchange"), in
/// every phase of a Model Exchange instance.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    c: fmi3Instance,
    n_event_indicators: *mut usize,
) -> fmi3Status {
    with3(c, "fmi3GetNumberOfEventIndicators", |i| {
        model_exchange_only(i, "fmi3GetNumberOfEventIndicators")?;
        non_null(&[n_event_indicators], "nEventIndicators")?;
        *n_event_indicators = 0;
        Ok(())
    })
}
