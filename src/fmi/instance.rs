//! One FMU instance: the FMI 2.0 state machines of co-simulation and Model Exchange, generic over
//! a [`Model`], with argument checking and logging. Every failure is an `Err(Failure)` carrying the status and the
//! message; the C entry points (`abi`) log it and return the status.

use super::c_types::*;
use super::description::{Causality, Kind, Variable};
use super::intermediate::{IntermediateUpdate, StepReporter};
use super::model::{take, Model, ModelError, ParameterValues, Value};
use crate::params::num;
use std::any::Any;
use std::ffi::CString;
use std::os::raw::c_char;

/// The log categories every FMU of this crate declares (FMI 2.0 standard names).
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    (
        "logEvents",
        "Calls into the FMU and their arguments (debug logging)",
    ),
    ("logStatusWarning", "Warnings"),
    (
        "logStatusError",
        "Errors: the rejected call, the variable, its value and what is valid",
    ),
    (
        "logStatusPending",
        "Progress of long fmi2DoStep calls (a line every few seconds; on unless disabled)",
    ),
    ("logAll", "Everything"),
];
const CATEGORY_EVENTS: usize = 0;
const CATEGORY_PENDING: usize = 4;

/// The interface an instance was instantiated for (fmi2Instantiate's fmuType).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

impl Interface {
    fn name(self) -> &'static str {
        match self {
            Interface::CoSimulation => "co-simulation",
            Interface::ModelExchange => "Model Exchange",
        }
    }
}

/// Where an instance is in the FMI 2.0 state machine (co-simulation: instantiated →
/// initialization → step mode; Model Exchange: instantiated → initialization → event mode ⇄
/// continuous-time mode; both → terminated).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    Initialization,
    StepMode,
    Terminated,
    /// A step failed or a panic was caught: only reads, state restore, reset and free remain.
    Error,
    /// Model Exchange: event mode (after initialization and after fmi2EnterEventMode).
    EventMode,
    /// Model Exchange: continuous-time mode (the importer integrates the states).
    ContinuousTimeMode,
    /// FMI 3.0 configuration mode (from instantiated, back to it): only the structural
    /// parameters may be set.
    Configuration,
}

impl Phase {
    fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "instantiated",
            Phase::Initialization => "initialization mode",
            Phase::StepMode => "step mode",
            Phase::Terminated => "terminated",
            Phase::Error => "error",
            Phase::EventMode => "event mode",
            Phase::ContinuousTimeMode => "continuous-time mode",
            Phase::Configuration => "configuration mode",
        }
    }
    fn code(self) -> u8 {
        self as u8
    }
    fn from_code(c: u8) -> Option<Phase> {
        [
            Phase::Instantiated,
            Phase::Initialization,
            Phase::StepMode,
            Phase::Terminated,
            Phase::Error,
            Phase::EventMode,
            Phase::ContinuousTimeMode,
            Phase::Configuration,
        ]
        .get(c as usize)
        .copied()
    }
}

/// A failed call: the status to return and the message to log.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    pub status: fmi2Status,
    pub message: String,
}

impl Failure {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: fmi2Status::Error,
            message: message.into(),
        }
    }
}

impl From<ModelError> for Failure {
    fn from(e: ModelError) -> Self {
        Failure::error(e.0)
    }
}

pub type Outcome<T = ()> = Result<T, Failure>;

/// Where log messages go: the FMI 2.0 callbacks (variadic logger) or the FMI 3.0 logMessage
/// callback with its instance environment.
#[derive(Clone, Copy)]
enum Sink {
    Fmi2(fmi2CallbackFunctions),
    Fmi3 {
        environment: fmi3InstanceEnvironment,
        log_message: fmi3LogMessageCallback,
    },
}

/// The importer's logger and the instance's debug-logging settings.
#[derive(Clone)]
pub struct Logger {
    sink: Sink,
    instance_name: CString,
    debug: bool,
    categories: [bool; LOG_CATEGORIES.len()],
}

/// The FMI 3.0 names of the FMI 2.0 functions the generic instance names in its messages (a
/// 3.0 importer reads the function it called); the rest only change their prefix.
const FMI3_NAMES: &[(&str, &str)] = &[
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2GetReal", "fmi3GetFloat64"),
    ("fmi2SetReal", "fmi3SetFloat64"),
    ("fmi2GetInteger", "fmi3GetInt32"),
    ("fmi2SetInteger", "fmi3SetInt32"),
    ("fmi2GetDerivatives", "fmi3GetContinuousStateDerivatives"),
    ("fmi2NewDiscreteStates", "fmi3UpdateDiscreteStates"),
    (": nx = ", ": nContinuousStates = "),
    (": ni = ", ": nEventIndicators = "),
    ("FMUstate", "FMUState"),
    ("fmi2", "fmi3"),
];

impl Logger {
    pub fn new(callbacks: fmi2CallbackFunctions, instance_name: &str, debug: bool) -> Self {
        Self::with_sink(Sink::Fmi2(callbacks), instance_name, debug)
    }

    /// The logger of an FMI 3.0 instance.
    pub fn new_fmi3(
        environment: fmi3InstanceEnvironment,
        log_message: fmi3LogMessageCallback,
        instance_name: &str,
        debug: bool,
    ) -> Self {
        Self::with_sink(
            Sink::Fmi3 {
                environment,
                log_message,
            },
            instance_name,
            debug,
        )
    }

    fn with_sink(sink: Sink, instance_name: &str, debug: bool) -> Self {
        Self {
            sink,
            instance_name: c_string(instance_name),
            debug,
            categories: [true; LOG_CATEGORIES.len()],
        }
    }

    /// Sends one message to the importer (2.0: as `"%s"` plus the text, never as a format
    /// string; 3.0: the text, with the instance name in front and the 2.0 function names the
    /// generic instance uses translated to 3.0).
    pub fn log(&self, status: fmi2Status, category: &str, message: &str) {
        let category = c_string(category);
        match self.sink {
            Sink::Fmi2(callbacks) => {
                let Some(logger) = callbacks.logger else {
                    return;
                };
                let message = c_string(message);
                // SAFETY: the importer supplied this callback for this instance's lifetime;
                // every pointer passed is a valid NUL-terminated string that outlives the call.
                unsafe {
                    logger(
                        callbacks.component_environment,
                        self.instance_name.as_ptr(),
                        status,
                        category.as_ptr(),
                        c"%s".as_ptr(),
                        message.as_ptr(),
                    );
                }
            }
            Sink::Fmi3 {
                environment,
                log_message,
            } => {
                let Some(log_message) = log_message else {
                    return;
                };
                let mut text = message.to_string();
                for (from, to) in FMI3_NAMES {
                    text = text.replace(from, to);
                }
                let text = c_string(&format!("{}: {text}", self.instance_name.to_string_lossy()));
                // SAFETY: as above, for the 3.0 callback.
                unsafe {
                    log_message(environment, status.into(), category.as_ptr(), text.as_ptr());
                }
            }
        }
    }

    /// Errors and warnings are always logged; call traces only with debug logging on.
    pub fn log_failure(&self, function: &str, f: &Failure) {
        let category = if f.status >= fmi2Status::Error {
            "logStatusError"
        } else {
            "logStatusWarning"
        };
        self.log(f.status, category, &format!("{function}: {}", f.message));
    }

    /// A progress line of a long call (category logStatusPending, status OK): logged unless
    /// that category was switched off.
    pub fn progress(&self, message: &str) {
        if self.categories[CATEGORY_PENDING] {
            self.log(fmi2Status::OK, "logStatusPending", message);
        }
    }

    pub fn trace(&self, message: impl FnOnce() -> String) {
        if self.debug && self.categories[CATEGORY_EVENTS] {
            self.log(fmi2Status::OK, "logEvents", &message());
        }
    }

    fn set_debug(&mut self, on: bool, categories: &[String]) -> Outcome {
        if categories.is_empty() {
            self.debug = on;
            self.categories = [on; LOG_CATEGORIES.len()];
            return Ok(());
        }
        // With categories named, logging on enables exactly those; logging off disables them.
        let mut enabled = if on {
            [false; LOG_CATEGORIES.len()]
        } else {
            self.categories
        };
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(name, _)| name == c) {
                Some(i) => enabled[i] = on,
                None => {
                    return Err(Failure::error(format!(
                        "unknown log category \"{c}\"; valid: {}",
                        LOG_CATEGORIES
                            .iter()
                            .map(|(n, _)| *n)
                            .collect::<Vec<_>>()
                            .join(", ")
                    )))
                }
            }
        }
        if categories.iter().any(|c| c == "logAll") {
            enabled = [on; LOG_CATEGORIES.len()];
        }
        self.categories = enabled;
        self.debug = on || enabled.iter().any(|&e| e);
        Ok(())
    }
}

// SAFETY: the logger only hands the importer's own environment pointer back to the importer's own
// callback; FMI lets an importer drive an instance from any thread (one at a time).
unsafe impl Send for Logger {}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "\u{FFFD}")).unwrap_or_default()
}

/// The object-safe face of an instance, used by the C entry points.
pub trait FmuInstance: Send {
    fn logger(&self) -> &Logger;
    /// The interface the instance was instantiated for.
    fn instantiated_for(&self) -> Interface;
    /// The variable table of the instance's FMU.
    fn description(&self) -> &'static super::description::ModelDescription;
    /// Puts the instance into the error phase (after a caught panic).
    fn poison(&mut self);
    fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Outcome;
    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Outcome;
    fn enter_initialization_mode(&mut self) -> Outcome;
    fn exit_initialization_mode(&mut self) -> Outcome;
    /// FMI 3.0: the importer's intermediateUpdate callback (kept across fmi3Reset), called
    /// during steps of a model whose description declares `intermediate_update`.
    fn set_intermediate_update(&mut self, callback: IntermediateUpdate);
    fn terminate(&mut self) -> Outcome;
    fn reset(&mut self) -> Outcome;
    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Outcome;
    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Outcome;
    fn get_boolean(&mut self, vrs: &[u32], out: &mut [fmi2Boolean]) -> Outcome;
    /// FMI 3.0 UInt64 (the structural parameters).
    fn get_uint64(&mut self, vrs: &[u32], out: &mut [u64]) -> Outcome;
    fn set_uint64(&mut self, vrs: &[u32], values: &[u64]) -> Outcome;
    /// FMI 3.0: how many values variable `vr` has (1 for a scalar, the current value of its
    /// structural parameter for an array); `None` for an unknown value reference.
    fn element_count(&self, vr: u32) -> Option<usize>;
    /// FMI 3.0: the values of array output `vr`, exactly `element_count(vr)` of them.
    fn get_real_array(&mut self, vr: u32, out: &mut [f64]) -> Outcome;
    /// FMI 3.0 configuration mode: entered from instantiated (only by an FMU with structural
    /// parameters), left back to it.
    fn enter_configuration_mode(&mut self) -> Outcome;
    fn exit_configuration_mode(&mut self) -> Outcome;
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Outcome;
    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Outcome;
    fn set_boolean(&mut self, vrs: &[u32], values: &[fmi2Boolean]) -> Outcome;
    fn do_step(&mut self, current: f64, h: f64) -> Outcome;
    /// The time of the last successful step (for fmi2GetRealStatus).
    fn time(&self) -> f64;
    fn phase(&self) -> Phase;
    fn get_state(&mut self) -> Outcome<Box<dyn Any + Send>>;
    fn set_state(&mut self, state: &(dyn Any + Send)) -> Outcome;
    fn serialize_state(&self, state: &(dyn Any + Send)) -> Outcome<Vec<u8>>;
    fn deserialize_state(&self, bytes: &[u8]) -> Outcome<Box<dyn Any + Send>>;
    // Model Exchange.
    fn set_time(&mut self, t: f64) -> Outcome;
    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome;
    fn get_continuous_states(&mut self, x: &mut [f64]) -> Outcome;
    fn get_derivatives(&mut self, dx: &mut [f64]) -> Outcome;
    fn get_nominals(&mut self, x: &mut [f64]) -> Outcome;
    fn get_event_indicators(&mut self, z: &mut [f64]) -> Outcome;
    fn enter_event_mode(&mut self) -> Outcome;
    fn new_discrete_states(&mut self) -> Outcome<fmi2EventInfo>;
    fn enter_continuous_time_mode(&mut self) -> Outcome;
    /// fmi2CompletedIntegratorStep: (enterEventMode, terminateSimulation).
    fn completed_integrator_step(&mut self) -> Outcome<(bool, bool)>;
}

/// The FMI part of an instance's state: phase, parameters, times.
#[derive(Clone, Debug, PartialEq)]
struct Core {
    interface: Interface,
    phase: Phase,
    params: ParameterValues,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
}

/// An FMU state (fmi2GetFMUstate): plain data only — the FMI part and the model's own blob — so
/// taking one never builds a second live model (an MD copy would need its own thread pool and
/// Coulomb solver); the model is rebuilt from the blob on fmi2SetFMUstate.
struct Snapshot {
    /// The GUID of the FMU that took it (a state of another FMU type is refused).
    guid: &'static str,
    core: Core,
    model: Option<Vec<u8>>,
}

/// The generic instance.
pub struct Instance<M: Model> {
    logger: Logger,
    s: Core,
    model: Option<M>,
    intermediate: Option<IntermediateUpdate>,
}

/// Magic bytes and layout version of serialized FMU states. Bump the version whenever the
/// layout of the FMI part or of any model's blob changes.
const STATE_MAGIC: &[u8; 8] = b"CGASFMU\0";
const STATE_FORMAT_VERSION: u32 = 6;

/// 64-bit FNV-1a of `bytes`: the checksum that ends every serialized FMU state (it catches
/// corruption in storage or transport, not a deliberate forgery; the cross-checks of
/// [`Instance::check_snapshot`] catch states whose parts disagree).
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Where Model Exchange reads (states, derivatives, event indicators) are allowed.
const ME_READ_PHASES: &[Phase] = &[
    Phase::Initialization,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// Where variables may be read (fmi2Get*, fmi3Get*).
const GET_PHASES: &[Phase] = &[
    Phase::Initialization,
    Phase::StepMode,
    Phase::EventMode,
    Phase::ContinuousTimeMode,
    Phase::Terminated,
    Phase::Error,
];

/// Relative tolerance for matching communication points and the stop time (FMPy compares
/// times with `math.isclose`, relative 1e-9).
const TIME_RTOL: f64 = 1e-9;

fn times_match(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= TIME_RTOL * a.abs().max(b.abs()).max(scale.abs()).max(f64::MIN_POSITIVE)
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, interface: Interface) -> Self {
        Self {
            logger,
            s: Self::fresh(interface),
            model: None,
            intermediate: None,
        }
    }

    fn fresh(interface: Interface) -> Core {
        Core {
            interface,
            phase: Phase::Instantiated,
            params: ParameterValues::defaults(M::description()),
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
        }
    }

    fn require(&self, function: &str, allowed: &[Phase]) -> Outcome {
        if allowed.contains(&self.s.phase) {
            Ok(())
        } else {
            Err(Failure::error(format!(
                "{function} is not allowed in {}; allowed in: {}",
                self.s.phase.name(),
                allowed
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", ")
            )))
        }
    }

    /// Refuses a function of the other interface.
    fn interface(&self, function: &str, wanted: Interface) -> Outcome {
        if self.s.interface == wanted {
            Ok(())
        } else {
            Err(Failure::error(format!(
                "{function} is a {} function; this instance was instantiated for {}",
                wanted.name(),
                self.s.interface.name()
            )))
        }
    }

    /// A Model Exchange function allowed in `allowed`.
    fn me(&self, function: &str, allowed: &[Phase]) -> Outcome {
        self.interface(function, Interface::ModelExchange)?;
        self.require(function, allowed)
    }

    /// Refuses an array length that is not the number of continuous states.
    fn check_state_count(function: &str, argument: &str, n: usize) -> Outcome {
        let states = M::description().states();
        if n == states.len() {
            return Ok(());
        }
        let names: Vec<&str> = states
            .iter()
            .filter_map(|&(x, _)| M::description().variable(x).map(|v| v.name))
            .collect();
        Err(Failure::error(format!(
            "{function}: {argument} = {n} does not match the {} continuous states of this FMU \
             ({})",
            states.len(),
            names.join(", ")
        )))
    }

    /// Copies model values into an importer's array, refusing a non-finite one (naming the
    /// variable of row `vrs[i]`).
    fn hand_out(values: &[f64], vrs: &[u32], what: &str, out: &mut [f64]) -> Outcome {
        if values.len() != out.len() {
            return Err(Failure::error(format!(
                "internal: the model gave {} {what} for {} slots",
                values.len(),
                out.len()
            )));
        }
        for (i, &v) in values.iter().enumerate() {
            if !v.is_finite() {
                let name = vrs
                    .get(i)
                    .and_then(|&vr| M::description().variable(vr))
                    .map_or("?", |v| v.name);
                return Err(Failure::error(format!(
                    "{what} {name} = {v} is not finite: the model cannot represent this state"
                )));
            }
        }
        out.copy_from_slice(values);
        Ok(())
    }

    /// The model, built from the current parameters if it does not exist yet (initialization
    /// mode reads outputs before the model is final).
    fn model(&mut self) -> Outcome<&mut M> {
        if self.model.is_none() {
            self.model = Some(M::new(&self.s.params, self.s.start_time)?);
        }
        self.model
            .as_mut()
            .ok_or_else(|| Failure::error("internal: model missing"))
    }

    /// Sets parameters: every value is checked (type, finiteness, enumeration item), then the
    /// whole new set is validated by the model once, then committed — or the call is refused
    /// and nothing changes.
    ///
    /// Before fmi2ExitInitializationMode parameters and inputs may be set (the model is rebuilt
    /// from them on its next use); afterwards only inputs (co-simulation step mode, Model
    /// Exchange event and continuous-time mode), handed to the running model by
    /// [`Model::set_inputs`], which may refuse them and then keeps its state.
    fn set_values(&mut self, vrs: &[u32], values: &[Value], type_name: &str) -> Outcome {
        const BEFORE_RUN: &[Phase] = &[Phase::Instantiated, Phase::Initialization];
        const RUNNING: &[Phase] = &[Phase::StepMode, Phase::EventMode, Phase::ContinuousTimeMode];
        let running = RUNNING.contains(&self.s.phase);
        let configuring = self.s.phase == Phase::Configuration;
        if !running && !configuring {
            self.require("fmi2Set", BEFORE_RUN).map_err(|f| {
                Failure::error(format!(
                    "{}; parameters are fixed after fmi2ExitInitializationMode, inputs may be \
                     set in step mode, event mode and continuous-time mode too",
                    f.message
                ))
            })?;
        }
        let description = M::description();
        let mut candidate = self.s.params.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let var = description.variable(vr).ok_or_else(|| {
                Failure::error(format!(
                    "unknown value reference {vr} (valid: 0..{})",
                    description.variables.len()
                ))
            })?;
            if !var.is_settable() {
                return Err(Failure::error(format!(
                    "variable {} (vr {vr}) is not a parameter or an input and cannot be set",
                    var.name
                )));
            }
            // FMI 3.0: structural parameters only in configuration mode, and nothing else there.
            if var.is_structural() != configuring {
                return Err(Failure::error(if configuring {
                    format!(
                        "variable {} (vr {vr}) cannot be set in configuration mode: only \
                         structural parameters can (call fmi3ExitConfigurationMode first)",
                        var.name
                    )
                } else {
                    format!(
                        "structural parameter {} (vr {vr}) can only be set in configuration \
                         mode (FMI 3.0: fmi3EnterConfigurationMode after instantiation or \
                         fmi3Reset, then fmi3ExitConfigurationMode); now in {}",
                        var.name,
                        self.s.phase.name()
                    )
                }));
            }
            if running && !var.is_input() {
                return Err(Failure::error(format!(
                    "parameter {} (vr {vr}) is fixed in {}: parameters are set before \
                     fmi2ExitInitializationMode; only inputs may be set now",
                    var.name,
                    self.s.phase.name()
                )));
            }
            let matches = matches!(
                (var.kind, value),
                (Kind::Real { .. }, Value::Real(_))
                    | (Kind::Integer { .. }, Value::Integer(_))
                    | (Kind::Enumeration { .. }, Value::Integer(_))
                    | (Kind::Boolean { .. }, Value::Boolean(_))
                    | (Kind::UInt64 { .. }, Value::UInt64(_))
            );
            if !matches {
                return Err(Failure::error(format!(
                    "variable {} (vr {vr}) is of type {}, not {type_name}",
                    var.name,
                    var.type_name()
                )));
            }
            check_value(var, value).map_err(Failure::error)?;
            if !candidate.set(vr, value) {
                return Err(Failure::error(format!(
                    "internal: variable {} has no value slot",
                    var.name
                )));
            }
            self.logger
                .trace(|| format!("set {} = {value:?}", var.name));
        }
        M::validate(&candidate).map_err(|e| {
            let set: Vec<String> = vrs
                .iter()
                .zip(values)
                .filter_map(|(&vr, v)| {
                    let name = description.variable(vr)?.name;
                    Some(match v {
                        Value::Real(x) => format!("{name} = {}", num(*x)),
                        Value::Integer(i) => format!("{name} = {i}"),
                        Value::Boolean(b) => format!("{name} = {b}"),
                        Value::UInt64(x) => format!("{name} = {x}"),
                    })
                })
                .collect();
            Failure::error(format!("{} (refused: {})", e.0, set.join(", ")))
        })?;
        if running {
            self.model()?
                .set_inputs(&candidate)
                .map_err(|e| Failure::error(format!("{}; the instance keeps its state", e.0)))?;
        } else {
            self.model = None;
        }
        self.s.params = candidate;
        Ok(())
    }

    fn get_values<T>(
        &mut self,
        vrs: &[u32],
        out: &mut [T],
        type_name: &str,
        of_type: impl Fn(&Kind, Causality) -> bool,
        read: impl Fn(&mut Self, u32) -> Outcome<T>,
    ) -> Outcome {
        self.require("fmi2Get", GET_PHASES)?;
        // Every value reference is checked before any output is computed.
        for &vr in vrs {
            let Some(var) = M::description().variable(vr) else {
                return Err(Failure::error(format!(
                    "unknown value reference {vr} (valid: 0..{})",
                    M::description().variables.len()
                )));
            };
            if !of_type(&var.kind, var.causality) {
                return Err(Failure::error(format!(
                    "variable {} (vr {vr}) is of type {}, not {type_name}",
                    var.name,
                    var.type_name()
                )));
            }
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            *slot = read(self, vr)?;
        }
        Ok(())
    }

    fn read_real(&mut self, vr: u32) -> Outcome<f64> {
        let var = M::description()
            .variable(vr)
            .ok_or_else(|| Failure::error(format!("unknown value reference {vr}")))?;
        match (var.causality, var.kind) {
            (Causality::Parameter | Causality::Input, Kind::Real { .. }) => {
                Ok(self.s.params.real(vr))
            }
            (_, Kind::Real { .. }) if var.dimension.is_some() => Err(Failure::error(format!(
                "variable {} (vr {vr}) is an array of {} values: FMI 3.0 only, read it with \
                 fmi3GetFloat64 with nValues counting its elements (FMI 2.0 has no arrays)",
                var.name,
                self.element_count(vr).unwrap_or(0)
            ))),
            (_, Kind::Real { .. }) => {
                let x = self.model()?.get_real(vr)?;
                if x.is_finite() {
                    Ok(x)
                } else {
                    Err(Failure::error(format!(
                        "output {} = {x} is not finite: the model cannot represent this state \
                         (restore a saved FMU state or call fmi2Reset)",
                        var.name
                    )))
                }
            }
            _ => Err(Failure::error(format!(
                "variable {} (vr {vr}) is of type {}, not Real",
                var.name,
                var.type_name()
            ))),
        }
    }

    fn read_integer(&mut self, vr: u32) -> Outcome<i32> {
        let var = M::description()
            .variable(vr)
            .ok_or_else(|| Failure::error(format!("unknown value reference {vr}")))?;
        match (var.causality, var.kind) {
            (Causality::Parameter, Kind::Integer { .. } | Kind::Enumeration { .. }) => {
                Ok(self.s.params.integer(vr))
            }
            (_, Kind::Integer { .. } | Kind::Enumeration { .. }) => {
                Ok(self.model()?.get_integer(vr)?)
            }
            _ => Err(Failure::error(format!(
                "variable {} (vr {vr}) is of type {}, not Integer",
                var.name,
                var.type_name()
            ))),
        }
    }

    fn read_uint64(&mut self, vr: u32) -> Outcome<u64> {
        Ok(self.s.params.uint64(vr))
    }

    fn read_boolean(&mut self, vr: u32) -> Outcome<fmi2Boolean> {
        let var = M::description()
            .variable(vr)
            .ok_or_else(|| Failure::error(format!("unknown value reference {vr}")))?;
        match (var.causality, var.kind) {
            (Causality::Parameter, Kind::Boolean { .. }) => {
                Ok(fmi2Boolean::from(self.s.params.boolean(vr)))
            }
            (_, Kind::Boolean { .. }) => Ok(fmi2Boolean::from(self.model()?.get_boolean(vr)?)),
            _ => Err(Failure::error(format!(
                "variable {} (vr {vr}) is of type {}, not Boolean",
                var.name,
                var.type_name()
            ))),
        }
    }

    /// Cross-checks every part of a state that another part repeats or implies: the parameters
    /// are valid, the times are consistent, and the model agrees with the FMI part on the start
    /// time and the current time (its own clock, its own copy of the parameters and derived
    /// values are checked by [`Model::restore`] and [`Model::check_times`]).
    fn check_snapshot(core: &Core, model: Option<&M>) -> Outcome {
        M::validate(&core.params)
            .map_err(|e| Failure::error(format!("the FMU state's parameters: {}", e.0)))?;
        let phase_fits = match core.phase {
            Phase::StepMode => core.interface == Interface::CoSimulation,
            Phase::EventMode | Phase::ContinuousTimeMode => {
                core.interface == Interface::ModelExchange
            }
            Phase::Configuration => core.interface == Interface::CoSimulation,
            _ => true,
        };
        if !phase_fits {
            return Err(Failure::error(format!(
                "the FMU state is in {} but was taken by a {} instance",
                core.phase.name(),
                core.interface.name()
            )));
        }
        let (start, time) = (core.start_time, core.time);
        // A Model Exchange integrator may evaluate the model past the stop time (CVode
        // overshoots its output point and interpolates back), so only co-simulation keeps
        // time <= stop.
        let times_valid = start.is_finite()
            && time.is_finite()
            && time >= start
            && core.stop_time.map_or(true, |stop| {
                stop.is_finite()
                    && stop >= start
                    && (core.interface == Interface::ModelExchange
                        || time <= stop + TIME_RTOL * stop.abs())
            });
        if !times_valid {
            return Err(Failure::error(format!(
                "the FMU state has inconsistent times (start {}, current {}, stop {})",
                num(start),
                num(time),
                core.stop_time.map_or("none".into(), num)
            )));
        }
        match model {
            Some(m) => m.check_times(start, time).map_err(|e| {
                Failure::error(format!(
                    "the FMU state's model disagrees with its FMI part: {}",
                    e.0
                ))
            }),
            None if time == start => Ok(()),
            None => Err(Failure::error(format!(
                "the FMU state has no model but its time {} is not its start time {}",
                num(time),
                num(start)
            ))),
        }
    }

    fn snapshot_of(state: &(dyn Any + Send)) -> Outcome<&Snapshot> {
        state
            .downcast_ref::<Snapshot>()
            .filter(|s| s.guid == M::description().guid)
            .ok_or_else(|| {
                Failure::error(format!(
                    "the FMU state was not created by a {} instance",
                    M::description().model_name
                ))
            })
    }
}

impl<M: Model> FmuInstance for Instance<M> {
    fn logger(&self) -> &Logger {
        &self.logger
    }

    fn instantiated_for(&self) -> Interface {
        self.s.interface
    }

    fn description(&self) -> &'static super::description::ModelDescription {
        M::description()
    }

    fn poison(&mut self) {
        self.s.phase = Phase::Error;
    }

    fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Outcome {
        self.logger.set_debug(on, categories)
    }

    fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Outcome {
        self.require("fmi2SetupExperiment", &[Phase::Instantiated])?;
        if !start.is_finite() {
            return Err(Failure::error(format!("startTime = {start} is not finite")));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return Err(Failure::error(format!(
                    "stopTime = {stop} is invalid; valid: finite and >= startTime = {start}"
                )));
            }
        }
        if let Some(tol) = tolerance {
            // The model's own tolerance parameter (e.g. rtol) is authoritative; the importer's
            // tolerance is only reported.
            self.logger.trace(|| {
                format!("importer tolerance {tol} noted; the FMU uses its own rtol parameter")
            });
        }
        self.s.start_time = start;
        self.s.time = start;
        self.s.stop_time = stop;
        self.model = None;
        Ok(())
    }

    fn enter_initialization_mode(&mut self) -> Outcome {
        self.require("fmi2EnterInitializationMode", &[Phase::Instantiated])?;
        self.s.phase = Phase::Initialization;
        Ok(())
    }

    fn exit_initialization_mode(&mut self) -> Outcome {
        self.require("fmi2ExitInitializationMode", &[Phase::Initialization])?;
        self.model()?;
        self.s.phase = match self.s.interface {
            Interface::CoSimulation => Phase::StepMode,
            Interface::ModelExchange => Phase::EventMode,
        };
        Ok(())
    }

    fn set_intermediate_update(&mut self, callback: IntermediateUpdate) {
        self.intermediate = Some(callback);
    }

    fn terminate(&mut self) -> Outcome {
        self.require(
            "fmi2Terminate",
            &[
                Phase::StepMode,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Error,
            ],
        )?;
        self.s.phase = Phase::Terminated;
        Ok(())
    }

    fn reset(&mut self) -> Outcome {
        self.s = Self::fresh(self.s.interface);
        self.model = None;
        Ok(())
    }

    fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Outcome {
        self.get_values(
            vrs,
            out,
            "Real",
            |k, _| matches!(k, Kind::Real { .. }),
            Self::read_real,
        )
    }

    fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Outcome {
        self.get_values(
            vrs,
            out,
            "Integer",
            |k, _| matches!(k, Kind::Integer { .. } | Kind::Enumeration { .. }),
            Self::read_integer,
        )
    }

    fn get_boolean(&mut self, vrs: &[u32], out: &mut [fmi2Boolean]) -> Outcome {
        self.get_values(
            vrs,
            out,
            "Boolean",
            |k, _| matches!(k, Kind::Boolean { .. }),
            Self::read_boolean,
        )
    }

    fn get_uint64(&mut self, vrs: &[u32], out: &mut [u64]) -> Outcome {
        self.get_values(
            vrs,
            out,
            "UInt64",
            |k, _| matches!(k, Kind::UInt64 { .. }),
            Self::read_uint64,
        )
    }

    fn set_uint64(&mut self, vrs: &[u32], values: &[u64]) -> Outcome {
        let v: Vec<Value> = values.iter().map(|&x| Value::UInt64(x)).collect();
        self.set_values(vrs, &v, "UInt64")
    }

    fn element_count(&self, vr: u32) -> Option<usize> {
        let var = M::description().variable(vr)?;
        Some(match var.dimension {
            None => 1,
            Some(size) => usize::try_from(self.s.params.uint64(size)).unwrap_or(usize::MAX),
        })
    }

    fn get_real_array(&mut self, vr: u32, out: &mut [f64]) -> Outcome {
        self.require("fmi2Get", GET_PHASES)?;
        let var = M::description()
            .variable(vr)
            .ok_or_else(|| Failure::error(format!("unknown value reference {vr}")))?;
        if var.dimension.is_none() || !matches!(var.kind, Kind::Real { .. }) {
            return Err(Failure::error(format!(
                "internal: variable {} (vr {vr}) is no Real array",
                var.name
            )));
        }
        if self.element_count(vr) != Some(out.len()) {
            return Err(Failure::error(format!(
                "internal: {} slots for the array {}",
                out.len(),
                var.name
            )));
        }
        self.model()?.get_real_array(vr, out)?;
        if let Some(i) = out.iter().position(|x| !x.is_finite()) {
            return Err(Failure::error(format!(
                "output {}[{i}] = {} is not finite: the model cannot represent this state \
                 (restore a saved FMU state or call fmi2Reset)",
                var.name, out[i]
            )));
        }
        Ok(())
    }

    fn enter_configuration_mode(&mut self) -> Outcome {
        if !M::description()
            .variables
            .iter()
            .any(Variable::is_structural)
        {
            return Err(Failure::error(format!(
                "{} has no structural parameters, so no configuration mode",
                M::description().model_name
            )));
        }
        self.interface("fmi3EnterConfigurationMode", Interface::CoSimulation)?;
        self.require("fmi3EnterConfigurationMode", &[Phase::Instantiated])
            .map_err(|f| {
                Failure::error(format!(
                    "{} (the structural parameters are fixed: no reconfiguration mode once \
                     initialized; fmi3Reset returns to instantiated)",
                    f.message
                ))
            })?;
        self.s.phase = Phase::Configuration;
        Ok(())
    }

    fn exit_configuration_mode(&mut self) -> Outcome {
        self.require("fmi3ExitConfigurationMode", &[Phase::Configuration])?;
        self.s.phase = Phase::Instantiated;
        Ok(())
    }

    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Outcome {
        let v: Vec<Value> = values.iter().map(|&x| Value::Real(x)).collect();
        self.set_values(vrs, &v, "Real")
    }

    fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Outcome {
        let v: Vec<Value> = values.iter().map(|&x| Value::Integer(x)).collect();
        self.set_values(vrs, &v, "Integer")
    }

    fn set_boolean(&mut self, vrs: &[u32], values: &[fmi2Boolean]) -> Outcome {
        let v: Vec<Value> = values.iter().map(|&x| Value::Boolean(x != 0)).collect();
        self.set_values(vrs, &v, "Boolean")
    }

    fn do_step(&mut self, current: f64, h: f64) -> Outcome {
        self.interface("fmi2DoStep", Interface::CoSimulation)?;
        self.require("fmi2DoStep", &[Phase::StepMode])?;
        // Argument errors first: each leaves the instance exactly as it was.
        if !current.is_finite() {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {current} is not finite"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Failure::error(format!(
                "communicationStepSize = {} is invalid; valid: finite and > 0",
                num(h)
            )));
        }
        if !times_match(current, self.s.time, h) {
            return Err(Failure::error(format!(
                "currentCommunicationPoint = {} does not match the instance time {} \
                 (relative tolerance {TIME_RTOL:e})",
                num(current),
                num(self.s.time)
            )));
        }
        let t_end = current + h;
        if !t_end.is_finite() || t_end <= self.s.time {
            return Err(Failure::error(format!(
                "communicationStepSize = {} does not advance t = {} in double precision \
                 (t + h = {}); the instance is unchanged",
                num(h),
                num(current),
                num(t_end)
            )));
        }
        if let Some(stop) = self.s.stop_time {
            if t_end > stop && !times_match(t_end, stop, h) {
                return Err(Failure::error(format!(
                    "a step to t = {} would pass the stop time {} set in fmi2SetupExperiment",
                    num(t_end),
                    num(stop)
                )));
            }
        }
        self.logger
            .trace(|| format!("fmi2DoStep from t = {} by h = {}", num(current), num(h)));
        self.model()?;
        let Self {
            logger,
            model,
            s,
            intermediate,
        } = self;
        let Some(model) = model.as_mut() else {
            return Err(Failure::error("internal: model missing"));
        };
        model.check_step(t_end).map_err(|e| {
            Failure::error(format!(
                "the step from t = {} by h = {} is refused: {}; the instance is unchanged",
                num(current),
                num(h),
                e.0
            ))
        })?;
        let intermediate = intermediate.filter(|_| M::description().intermediate_update);
        let mut control = StepReporter::new(logger, intermediate, current, t_end);
        let result = model.advance_to(t_end, &mut control);
        match result {
            // The end, or the time an early-return request asked for (docs/fmi.md, "FMI 3.0").
            Ok(reached) if reached == control.stop().unwrap_or(t_end) => {
                s.time = reached;
                if let Some(warning) = model.take_warning() {
                    logger.log(fmi2Status::Warning, "logStatusWarning", &warning);
                }
                Ok(())
            }
            Ok(reached) => {
                s.phase = Phase::Error;
                Err(Failure::error(format!(
                    "internal: the step from t = {} to {} ended at {}, not where it was asked \
                     to; the instance is now in the error phase",
                    num(current),
                    num(t_end),
                    num(reached)
                )))
            }
            Err(e) => {
                s.phase = Phase::Error;
                Err(Failure::error(format!(
                    "the step from t = {} to {} failed: {}; the instance is now in the error \
                     phase (restore a saved FMU state or call fmi2Reset)",
                    num(current),
                    num(t_end),
                    e.0
                )))
            }
        }
    }

    fn time(&self) -> f64 {
        self.s.time
    }

    fn phase(&self) -> Phase {
        self.s.phase
    }

    fn get_state(&mut self) -> Outcome<Box<dyn Any + Send>> {
        if !M::description().can_get_and_set_fmu_state {
            return Err(Failure::error("this FMU cannot get and set its state"));
        }
        let model = self.model.as_ref().map(M::save).transpose()?;
        Ok(Box::new(Snapshot {
            guid: M::description().guid,
            core: self.s.clone(),
            model,
        }))
    }

    fn set_state(&mut self, state: &(dyn Any + Send)) -> Outcome {
        if !M::description().can_get_and_set_fmu_state {
            return Err(Failure::error("this FMU cannot get and set its state"));
        }
        let snapshot = Self::snapshot_of(state)?;
        if snapshot.core.interface != self.s.interface {
            return Err(Failure::error(format!(
                "the FMU state was taken by a {} instance; this one was instantiated for {}",
                snapshot.core.interface.name(),
                self.s.interface.name()
            )));
        }
        let model = match &snapshot.model {
            Some(blob) => Some(M::restore(&snapshot.core.params, blob)?),
            None => None,
        };
        Self::check_snapshot(&snapshot.core, model.as_ref())?;
        self.s = snapshot.core.clone();
        self.model = model;
        Ok(())
    }

    fn serialize_state(&self, state: &(dyn Any + Send)) -> Outcome<Vec<u8>> {
        if !M::description().can_serialize_fmu_state {
            return Err(Failure::error("this FMU cannot serialize its state"));
        }
        let snapshot = Self::snapshot_of(state)?;
        let s = &snapshot.core;
        let mut out = Vec::new();
        out.extend_from_slice(STATE_MAGIC);
        out.extend_from_slice(&STATE_FORMAT_VERSION.to_le_bytes());
        let guid = M::description().guid.as_bytes();
        out.extend_from_slice(&(guid.len() as u32).to_le_bytes());
        out.extend_from_slice(guid);
        out.push(match s.interface {
            Interface::CoSimulation => 0,
            Interface::ModelExchange => 1,
        });
        out.push(s.phase.code());
        out.extend_from_slice(&s.start_time.to_le_bytes());
        out.push(u8::from(s.stop_time.is_some()));
        out.extend_from_slice(&s.stop_time.unwrap_or(0.0).to_le_bytes());
        out.extend_from_slice(&s.time.to_le_bytes());
        s.params.write_bytes(&mut out);
        match &snapshot.model {
            None => out.push(0),
            Some(blob) => {
                out.push(1);
                out.extend_from_slice(&(blob.len() as u64).to_le_bytes());
                out.extend_from_slice(blob);
            }
        }
        let sum = checksum(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        Ok(out)
    }

    fn deserialize_state(&self, bytes: &[u8]) -> Outcome<Box<dyn Any + Send>> {
        if !M::description().can_serialize_fmu_state {
            return Err(Failure::error("this FMU cannot serialize its state"));
        }
        let malformed = || Failure::error("the serialized FMU state is truncated or malformed");
        let mut b = bytes;
        if take(&mut b, 8) != Some(STATE_MAGIC.as_slice()) {
            return Err(Failure::error(
                "the bytes are not a serialized chargedgas FMU state (bad magic)",
            ));
        }
        let version = u32::from_le_bytes(
            take(&mut b, 4)
                .ok_or_else(malformed)?
                .try_into()
                .map_err(|_| malformed())?,
        );
        if version != STATE_FORMAT_VERSION {
            return Err(Failure::error(format!(
                "serialized FMU state has format version {version}; this build reads version \
                 {STATE_FORMAT_VERSION} only (version 6 added the kinetic parameter \
                 oblique_contacts, version 5 the MD's structural parameter \
                 size_bins and configuration mode, version 4 the input values; save the state \
                 again with this build)"
            )));
        }
        // The checksum over everything before it, checked before any field is trusted.
        let Some(body_len) = bytes.len().checked_sub(8) else {
            return Err(malformed());
        };
        let (body, sum) = bytes.split_at(body_len);
        let stored = u64::from_le_bytes(sum.try_into().map_err(|_| malformed())?);
        if stored != checksum(body) {
            return Err(Failure::error(format!(
                "the serialized FMU state is truncated or malformed: checksum {stored:#018x} \
                 stored, {:#018x} computed over its {body_len} bytes",
                checksum(body)
            )));
        }
        let mut b = body.get(12..).ok_or_else(malformed)?;
        let len = read_u32(&mut b).ok_or_else(malformed)? as usize;
        let guid = take(&mut b, len).ok_or_else(malformed)?;
        if guid != M::description().guid.as_bytes() {
            return Err(Failure::error(format!(
                "serialized FMU state belongs to GUID {}, not to this FMU ({})",
                String::from_utf8_lossy(guid),
                M::description().guid
            )));
        }
        let interface = match take(&mut b, 1).ok_or_else(malformed)?[0] {
            0 => Interface::CoSimulation,
            1 => Interface::ModelExchange,
            _ => return Err(malformed()),
        };
        let phase =
            Phase::from_code(take(&mut b, 1).ok_or_else(malformed)?[0]).ok_or_else(malformed)?;
        let start_time = read_f64(&mut b).ok_or_else(malformed)?;
        let has_stop = take(&mut b, 1).ok_or_else(malformed)?[0] != 0;
        let stop = read_f64(&mut b).ok_or_else(malformed)?;
        let time = read_f64(&mut b).ok_or_else(malformed)?;
        let params = ParameterValues::read_bytes(&mut b).ok_or_else(malformed)?;
        if !params.same_layout(&ParameterValues::defaults(M::description())) {
            return Err(malformed());
        }
        M::validate(&params)?;
        let mut restored = None;
        let model = match take(&mut b, 1).ok_or_else(malformed)?[0] {
            0 => None,
            _ => {
                let len = u64::from_le_bytes(
                    take(&mut b, 8)
                        .ok_or_else(malformed)?
                        .try_into()
                        .map_err(|_| malformed())?,
                ) as usize;
                let blob = take(&mut b, len).ok_or_else(malformed)?;
                // Refuse a blob the model cannot read now, not at fmi2SetFMUstate.
                restored = Some(M::restore(&params, blob)?);
                Some(blob.to_vec())
            }
        };
        if !b.is_empty() {
            return Err(malformed());
        }
        let core = Core {
            interface,
            phase,
            params,
            start_time,
            stop_time: has_stop.then_some(stop),
            time,
        };
        Self::check_snapshot(&core, restored.as_ref())?;
        Ok(Box::new(Snapshot {
            guid: M::description().guid,
            core,
            model,
        }))
    }

    fn set_time(&mut self, t: f64) -> Outcome {
        self.me(
            "fmi2SetTime",
            &[Phase::EventMode, Phase::ContinuousTimeMode],
        )?;
        if !t.is_finite() || t < self.s.start_time {
            return Err(Failure::error(format!(
                "time = {} is invalid; valid: finite and >= the start time {}",
                num(t),
                num(self.s.start_time)
            )));
        }
        self.model()?.set_time(t).map_err(|e| {
            Failure::error(format!(
                "time = {} is refused: {}; the instance is unchanged",
                num(t),
                e.0
            ))
        })?;
        self.s.time = t;
        Ok(())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Outcome {
        self.me("fmi2SetContinuousStates", &[Phase::ContinuousTimeMode])?;
        Self::check_state_count("fmi2SetContinuousStates", "nx", x.len())?;
        self.model()?
            .set_continuous_states(x)
            .map_err(|e| Failure::error(format!("{}; the states are unchanged", e.0)))?;
        Ok(())
    }

    fn get_continuous_states(&mut self, x: &mut [f64]) -> Outcome {
        self.me("fmi2GetContinuousStates", ME_READ_PHASES)?;
        Self::check_state_count("fmi2GetContinuousStates", "nx", x.len())?;
        let values = self.model()?.continuous_states()?;
        let vrs: Vec<u32> = M::description().states().iter().map(|s| s.0).collect();
        Self::hand_out(&values, &vrs, "continuous state", x)
    }

    fn get_derivatives(&mut self, dx: &mut [f64]) -> Outcome {
        self.me("fmi2GetDerivatives", ME_READ_PHASES)?;
        Self::check_state_count("fmi2GetDerivatives", "nx", dx.len())?;
        let values = self.model()?.derivatives()?;
        let vrs: Vec<u32> = M::description().states().iter().map(|s| s.1).collect();
        Self::hand_out(&values, &vrs, "derivative", dx)
    }

    fn get_nominals(&mut self, x: &mut [f64]) -> Outcome {
        let mut allowed = vec![Phase::Instantiated];
        allowed.extend_from_slice(ME_READ_PHASES);
        self.me("fmi2GetNominalsOfContinuousStates", &allowed)?;
        Self::check_state_count("fmi2GetNominalsOfContinuousStates", "nx", x.len())?;
        let values = self.model()?.nominals()?;
        if let Some(bad) = values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(Failure::error(format!(
                "internal: nominal {bad} is not finite and > 0"
            )));
        }
        let vrs: Vec<u32> = M::description().states().iter().map(|s| s.0).collect();
        Self::hand_out(&values, &vrs, "nominal of", x)
    }

    fn get_event_indicators(&mut self, z: &mut [f64]) -> Outcome {
        self.me("fmi2GetEventIndicators", ME_READ_PHASES)?;
        if !z.is_empty() {
            return Err(Failure::error(format!(
                "ni = {} but this FMU has 0 event indicators (numberOfEventIndicators = 0)",
                z.len()
            )));
        }
        Ok(())
    }

    fn enter_event_mode(&mut self) -> Outcome {
        self.me(
            "fmi2EnterEventMode",
            &[Phase::EventMode, Phase::ContinuousTimeMode],
        )?;
        self.s.phase = Phase::EventMode;
        Ok(())
    }

    fn new_discrete_states(&mut self) -> Outcome<fmi2EventInfo> {
        self.me("fmi2NewDiscreteStates", &[Phase::EventMode])?;
        // No discrete states, no time events, no state events: nothing changes at an event.
        Ok(fmi2EventInfo {
            new_discrete_states_needed: FMI2_FALSE,
            terminate_simulation: FMI2_FALSE,
            nominals_of_continuous_states_changed: FMI2_FALSE,
            values_of_continuous_states_changed: FMI2_FALSE,
            next_event_time_defined: FMI2_FALSE,
            next_event_time: 0.0,
        })
    }

    fn enter_continuous_time_mode(&mut self) -> Outcome {
        self.me("fmi2EnterContinuousTimeMode", &[Phase::EventMode])?;
        self.s.phase = Phase::ContinuousTimeMode;
        Ok(())
    }

    fn completed_integrator_step(&mut self) -> Outcome<(bool, bool)> {
        self.me("fmi2CompletedIntegratorStep", &[Phase::ContinuousTimeMode])?;
        Ok((false, false))
    }
}

fn read_u32(b: &mut &[u8]) -> Option<u32> {
    Some(u32::from_le_bytes(take(b, 4)?.try_into().ok()?))
}

fn read_f64(b: &mut &[u8]) -> Option<f64> {
    Some(f64::from_le_bytes(take(b, 8)?.try_into().ok()?))
}

/// Reads a C string argument; `None` for a null pointer.
///
/// # Safety
/// `p` must be null or point to a NUL-terminated string.
pub unsafe fn str_arg(p: *const c_char) -> Option<String> {
    if p.is_null() {
        None
    } else {
        Some(std::ffi::CStr::from_ptr(p).to_string_lossy().into_owned())
    }
}

/// The check of one parameter value on its own: finite, inside the table row's bounds, an item
/// of its enumeration (the type itself is checked by the caller). fmi2Set runs it for every value
/// it is given, [`validate`] for every parameter of a set.
pub fn check_value(var: &Variable, value: Value) -> Result<(), String> {
    let bounds = match var.kind {
        Kind::Real { bounds, .. } | Kind::Integer { bounds, .. } | Kind::UInt64 { bounds, .. } => {
            Some(bounds)
        }
        _ => None,
    };
    let number = match value {
        Value::Real(x) => Some(x),
        Value::Integer(i) => Some(f64::from(i)),
        // Exact below 2^53, which every bound of a UInt64 row is.
        Value::UInt64(u) => Some(u as f64),
        Value::Boolean(_) => None,
    };
    if let (Some(b), Some(x)) = (bounds, number) {
        if !(x.is_finite() && b.contains(x)) {
            return Err(format!(
                "{} {} = {} is {}; valid: {}",
                if var.is_input() {
                    "input"
                } else if var.is_structural() {
                    "structural parameter"
                } else {
                    "parameter"
                },
                var.name,
                match value {
                    Value::Integer(i) => i.to_string(),
                    Value::UInt64(u) => u.to_string(),
                    _ => num(x),
                },
                if x.is_finite() {
                    "invalid"
                } else {
                    "not finite"
                },
                b.describe(
                    var.name,
                    matches!(var.kind, Kind::Integer { .. } | Kind::UInt64 { .. })
                ),
            ));
        }
    }
    if let (Kind::Enumeration { ty, .. }, Value::Integer(i)) = (var.kind, value) {
        if i < 1 || i as usize > ty.items.len() {
            return Err(format!(
                "variable {} = {i} is not an item of {}; valid: {}",
                var.name,
                ty.name,
                ty.items
                    .iter()
                    .enumerate()
                    .map(|(k, (n, _))| format!("{} ({n})", k + 1))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    Ok(())
}

/// What fmi2Set accepts for a whole parameter and input set: every value on its own
/// ([`check_value`]), then the combination ([`Model::validate`]).
pub fn validate<M: Model>(p: &ParameterValues) -> Result<(), ModelError> {
    for (vr, var) in M::description().variables.iter().enumerate() {
        if !var.is_settable() {
            continue;
        }
        let value = p
            .get(vr as u32)
            .ok_or_else(|| ModelError(format!("internal: parameter {} has no value", var.name)))?;
        check_value(var, value).map_err(ModelError)?;
    }
    M::validate(p)
}
