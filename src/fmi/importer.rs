//! A minimal FMI 2.0 importer in Rust over this crate's own C entry points: what the regression
//! tests, the call-sequence fuzzer (`src/bin/fuzz_fmi.rs`) and the soak runs use to drive an FMU
//! exactly as a C importer would (every call goes through the exported `fmi2*` functions and
//! their panic barriers). It records every logged message.

use super::abi::*;
use super::c_types::*;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};

/// The messages the instance logged: (status, category, text).
#[derive(Default, Debug)]
pub struct Log {
    pub messages: Vec<(fmi2Status, String, String)>,
}

/// The logger callback. The importer's logger is variadic; this one reads the single `"%s"`
/// argument as a sixth pointer argument, which is how the x86-64 System V and AArch64 Linux
/// calling conventions pass it (the FMUs always log as `"%s"` plus one string).
unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    if env.is_null() || category.is_null() || format.is_null() || arg.is_null() {
        return;
    }
    let log = &mut *(env as *mut Log);
    let fmt = CStr::from_ptr(format).to_string_lossy();
    let text = if fmt == "%s" {
        CStr::from_ptr(arg).to_string_lossy().into_owned()
    } else {
        format!("(format string {fmt:?} is not \"%s\")")
    };
    log.messages.push((
        status,
        CStr::from_ptr(category).to_string_lossy().into_owned(),
        text,
    ));
}

/// One instance, instantiated through [`instantiate`] for one of `types`.
pub struct Importer {
    c: fmi2Component,
    log: Box<Log>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Importer {
    /// Instantiates the FMU with `guid` (co-simulation); `None` if instantiation failed.
    pub fn new(types: &[FmuType], guid: &str) -> Option<Importer> {
        Self::with_type(types, guid, FMI2_CO_SIMULATION)
    }

    /// Instantiates the FMU with `guid` for Model Exchange; `None` if instantiation failed.
    pub fn model_exchange(types: &[FmuType], guid: &str) -> Option<Importer> {
        Self::with_type(types, guid, FMI2_MODEL_EXCHANGE)
    }

    /// Instantiates the FMU with `guid` as `fmu_type` (any fmi2Type value, valid or not).
    pub fn with_type(types: &[FmuType], guid: &str, fmu_type: fmi2Type) -> Option<Importer> {
        let mut log = Box::<Log>::default();
        // SAFETY: see `record`; the signature differs only by the variadic tail.
        let logger: fmi2CallbackLogger = unsafe {
            Some(std::mem::transmute::<
                unsafe extern "C" fn(
                    fmi2ComponentEnvironment,
                    fmi2String,
                    fmi2Status,
                    fmi2String,
                    fmi2String,
                    *const c_char,
                ),
                unsafe extern "C" fn(
                    fmi2ComponentEnvironment,
                    fmi2String,
                    fmi2Status,
                    fmi2String,
                    fmi2String,
                    ...
                ),
            >(record))
        };
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger,
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &mut *log as *mut Log as *mut c_void,
        });
        let name = CString::new("importer").ok()?;
        let guid = CString::new(guid).ok()?;
        // SAFETY: valid strings and callbacks that outlive the instance (both are owned here).
        let c = unsafe {
            instantiate(
                types,
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                std::ptr::null(),
                &*callbacks,
                0,
                0,
            )
        };
        (!c.is_null()).then_some(Importer {
            c,
            log,
            _callbacks: callbacks,
        })
    }

    /// Everything logged so far.
    pub fn messages(&self) -> &[(fmi2Status, String, String)] {
        &self.log.messages
    }
    /// The text of the last message ("" if none).
    pub fn last_message(&self) -> String {
        self.log
            .messages
            .last()
            .map(|m| m.2.clone())
            .unwrap_or_default()
    }
    pub fn clear_messages(&mut self) {
        self.log.messages.clear();
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        unsafe { fmi2SetReal(self.c, vrs.as_ptr(), n, values.as_ptr()) }
    }
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        let n = vrs.len().min(values.len());
        // SAFETY: as above.
        unsafe { fmi2SetInteger(self.c, vrs.as_ptr(), n, values.as_ptr()) }
    }
    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> fmi2Status {
        let v: Vec<fmi2Boolean> = values.iter().map(|&b| fmi2Boolean::from(b)).collect();
        let n = vrs.len().min(v.len());
        // SAFETY: as above.
        unsafe { fmi2SetBoolean(self.c, vrs.as_ptr(), n, v.as_ptr()) }
    }
    pub fn get_real(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: out has vrs.len() slots.
        let s = unsafe { fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn get_integer(&self, vrs: &[u32]) -> (fmi2Status, Vec<i32>) {
        let mut out = vec![i32::MIN; vrs.len()];
        // SAFETY: as above.
        let s = unsafe { fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn get_boolean(&self, vrs: &[u32]) -> (fmi2Status, Vec<bool>) {
        let mut out = vec![0; vrs.len()];
        // SAFETY: as above.
        let s = unsafe { fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out.into_iter().map(|b| b != 0).collect())
    }
    pub fn setup_experiment(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: plain values.
        unsafe {
            fmi2SetupExperiment(
                self.c,
                0,
                0.0,
                start,
                fmi2Boolean::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_initialization_mode(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2EnterInitializationMode(self.c) }
    }
    pub fn exit_initialization_mode(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2ExitInitializationMode(self.c) }
    }
    /// Setup (start 0), enter and exit initialization mode; the first status that is not OK.
    pub fn initialize(&self, stop: Option<f64>) -> fmi2Status {
        for s in [
            self.setup_experiment(0.0, stop),
            self.enter_initialization_mode(),
            self.exit_initialization_mode(),
        ] {
            if s != fmi2Status::OK {
                return s;
            }
        }
        fmi2Status::OK
    }
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }
    pub fn terminate(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2Terminate(self.c) }
    }
    pub fn reset(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2Reset(self.c) }
    }
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> (fmi2Status, f64) {
        let mut t = f64::NAN;
        // SAFETY: t is a valid out pointer.
        let s = unsafe { fmi2GetRealStatus(self.c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) };
        (s, t)
    }
    // ---- Model Exchange.
    pub fn set_time(&self, t: f64) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2SetTime(self.c, t) }
    }
    pub fn set_continuous_states(&self, x: &[f64]) -> fmi2Status {
        // SAFETY: x holds x.len() values.
        unsafe { fmi2SetContinuousStates(self.c, x.as_ptr(), x.len()) }
    }
    /// fmi2GetContinuousStates with `nx` slots.
    pub fn get_continuous_states(&self, nx: usize) -> (fmi2Status, Vec<f64>) {
        let mut x = vec![f64::NAN; nx];
        // SAFETY: x has nx slots.
        let s = unsafe { fmi2GetContinuousStates(self.c, x.as_mut_ptr(), nx) };
        (s, x)
    }
    /// fmi2GetDerivatives with `nx` slots.
    pub fn get_derivatives(&self, nx: usize) -> (fmi2Status, Vec<f64>) {
        let mut dx = vec![f64::NAN; nx];
        // SAFETY: dx has nx slots.
        let s = unsafe { fmi2GetDerivatives(self.c, dx.as_mut_ptr(), nx) };
        (s, dx)
    }
    /// fmi2GetNominalsOfContinuousStates with `nx` slots.
    pub fn get_nominals(&self, nx: usize) -> (fmi2Status, Vec<f64>) {
        let mut x = vec![f64::NAN; nx];
        // SAFETY: x has nx slots.
        let s = unsafe { fmi2GetNominalsOfContinuousStates(self.c, x.as_mut_ptr(), nx) };
        (s, x)
    }
    /// fmi2GetEventIndicators with `ni` slots.
    pub fn get_event_indicators(&self, ni: usize) -> (fmi2Status, Vec<f64>) {
        let mut z = vec![f64::NAN; ni];
        // SAFETY: z has ni slots.
        let s = unsafe { fmi2GetEventIndicators(self.c, z.as_mut_ptr(), ni) };
        (s, z)
    }
    pub fn enter_event_mode(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2EnterEventMode(self.c) }
    }
    pub fn new_discrete_states(&self) -> (fmi2Status, fmi2EventInfo) {
        let mut info = fmi2EventInfo {
            new_discrete_states_needed: 7,
            terminate_simulation: 7,
            nominals_of_continuous_states_changed: 7,
            values_of_continuous_states_changed: 7,
            next_event_time_defined: 7,
            next_event_time: f64::NAN,
        };
        // SAFETY: info is a valid out pointer.
        let s = unsafe { fmi2NewDiscreteStates(self.c, &mut info) };
        (s, info)
    }
    pub fn enter_continuous_time_mode(&self) -> fmi2Status {
        // SAFETY: a live instance.
        unsafe { fmi2EnterContinuousTimeMode(self.c) }
    }
    /// fmi2CompletedIntegratorStep: (status, enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&self) -> (fmi2Status, bool, bool) {
        let (mut event, mut stop) = (7, 7);
        // SAFETY: both are valid out pointers.
        let s = unsafe { fmi2CompletedIntegratorStep(self.c, 1, &mut event, &mut stop) };
        (s, event != 0, stop != 0)
    }

    /// A new FMU state (fmi2GetFMUstate with a null state pointer).
    pub fn get_state(&self) -> (fmi2Status, State) {
        let mut p: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: p is a valid out pointer.
        let s = unsafe { fmi2GetFMUstate(self.c, &mut p) };
        (s, State(p))
    }
    pub fn set_state(&self, state: &State) -> fmi2Status {
        // SAFETY: the state came from this library's fmi2GetFMUstate/fmi2DeSerializeFMUstate.
        unsafe { fmi2SetFMUstate(self.c, state.0) }
    }
    pub fn free_state(&self, mut state: State) -> fmi2Status {
        // SAFETY: as above; the pointer is nulled by the call.
        unsafe { fmi2FreeFMUstate(self.c, &mut state.0) }
    }
    pub fn serialize(&self, state: &State) -> (fmi2Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: as above; size is a valid out pointer.
        let s = unsafe { fmi2SerializedFMUstateSize(self.c, state.0, &mut size) };
        if s != fmi2Status::OK {
            return (s, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: bytes holds size bytes.
        let s = unsafe {
            fmi2SerializeFMUstate(self.c, state.0, bytes.as_mut_ptr() as *mut fmi2Byte, size)
        };
        (s, bytes)
    }
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, State) {
        let mut p: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: bytes is a valid slice; p a valid out pointer.
        let s = unsafe {
            fmi2DeSerializeFMUstate(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut p,
            )
        };
        (s, State(p))
    }
}

impl Drop for Importer {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed once.
        unsafe { fmi2FreeInstance(self.c) }
    }
}

/// An FMU state handed out by the instance (free it with [`Importer::free_state`]; a state
/// that is only dropped leaks, which the tests never do).
pub struct State(pub fmi2FMUstate);

impl State {
    pub fn is_null(&self) -> bool {
        self.0.is_null()
    }
}
