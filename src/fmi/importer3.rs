//! A minimal FMI 3.0 importer in Rust over this crate's own C entry points, co-simulation and
//! Model Exchange: the 3.0 twin of [`super::importer`], for the regression tests and the
//! call-sequence fuzzer (`src/bin/fuzz_fmi.rs`). Every call goes through the exported `fmi3*`
//! functions and their panic barriers; every logged message is recorded.

use super::abi::FmuType;
use super::abi3::*;
use super::abi3_me::*;
use super::c_types::*;
use super::description::TIME_VALUE_REFERENCE;
use std::ffi::{c_void, CStr, CString};

/// The messages the instance logged: (status, category, text).
#[derive(Default, Debug)]
pub struct Log3 {
    pub messages: Vec<(fmi3Status, String, String)>,
}

unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    if env.is_null() || category.is_null() || message.is_null() {
        return;
    }
    let log = &mut *(env as *mut Log3);
    log.messages.push((
        status,
        CStr::from_ptr(category).to_string_lossy().into_owned(),
        CStr::from_ptr(message).to_string_lossy().into_owned(),
    ));
}

/// The out-arguments of fmi3UpdateDiscreteStates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscreteStatesUpdate {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_of_continuous_states_changed: bool,
    pub values_of_continuous_states_changed: bool,
    pub next_event_time_defined: bool,
    pub next_event_time: f64,
}

/// An FMU state handed out by the instance (free it with [`Importer3::free_state`]).
pub struct State3(pub fmi3FMUState);

impl State3 {
    pub fn is_null(&self) -> bool {
        self.0.is_null()
    }
}

/// One FMI 3.0 instance of one of `types`.
pub struct Importer3 {
    c: fmi3Instance,
    log: Box<Log3>,
}

fn flag(b: fmi3Boolean) -> bool {
    b != 0
}

impl Importer3 {
    /// fmi3InstantiateCoSimulation (no event mode, no intermediate variables); `None` if it
    /// returned null.
    pub fn co_simulation(types: &[FmuType], token: &str) -> Option<Importer3> {
        Self::instantiate(types, token, false)
    }

    /// fmi3InstantiateModelExchange; `None` if it returned null.
    pub fn model_exchange(types: &[FmuType], token: &str) -> Option<Importer3> {
        Self::instantiate(types, token, true)
    }

    /// Instantiates and, on refusal, hands back what was logged.
    pub fn try_instantiate(
        types: &[FmuType],
        token: &str,
        model_exchange: bool,
    ) -> Result<Importer3, Log3> {
        let mut log = Box::<Log3>::default();
        let name = CString::new("importer3").unwrap_or_default();
        let token = CString::new(token).unwrap_or_default();
        let env = &mut *log as *mut Log3 as *mut c_void;
        // SAFETY: valid strings; the log outlives the instance (both are owned here).
        let c = unsafe {
            if model_exchange {
                instantiate_model_exchange(
                    types,
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    FMI3_FALSE,
                    FMI3_FALSE,
                    env,
                    Some(record),
                )
            } else {
                instantiate_co_simulation(
                    types,
                    name.as_ptr(),
                    token.as_ptr(),
                    std::ptr::null(),
                    FMI3_FALSE,
                    FMI3_FALSE,
                    FMI3_FALSE,
                    FMI3_FALSE,
                    std::ptr::null(),
                    0,
                    env,
                    Some(record),
                    None,
                )
            }
        };
        if c.is_null() {
            Err(*log)
        } else {
            Ok(Importer3 { c, log })
        }
    }

    fn instantiate(types: &[FmuType], token: &str, model_exchange: bool) -> Option<Importer3> {
        Self::try_instantiate(types, token, model_exchange).ok()
    }

    /// Everything logged so far.
    pub fn messages(&self) -> &[(fmi3Status, String, String)] {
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

    pub fn enter_initialization_mode(&self, start: f64, stop: Option<f64>) -> fmi3Status {
        // SAFETY: plain values.
        unsafe {
            fmi3EnterInitializationMode(
                self.c,
                FMI3_FALSE,
                0.0,
                start,
                u8::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn exit_initialization_mode(&self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { fmi3ExitInitializationMode(self.c) }
    }
    /// Enter (start 0) and exit initialization mode; the first status that is not OK.
    pub fn initialize(&self, stop: Option<f64>) -> fmi3Status {
        match self.enter_initialization_mode(0.0, stop) {
            fmi3Status::OK => self.exit_initialization_mode(),
            s => s,
        }
    }
    /// fmi3DoStep: (status, lastSuccessfulTime).
    pub fn do_step(&self, t: f64, h: f64) -> (fmi3Status, f64) {
        let (mut event, mut stop, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        // SAFETY: valid out pointers.
        let s = unsafe {
            fmi3DoStep(
                self.c, t, h, FMI3_FALSE, &mut event, &mut stop, &mut early, &mut last,
            )
        };
        (s, last)
    }
    pub fn terminate(&self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { fmi3Terminate(self.c) }
    }
    pub fn reset(&self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { fmi3Reset(self.c) }
    }
    /// The instance time, read through the independent variable `time`.
    pub fn time(&self) -> (fmi3Status, f64) {
        let (s, t) = self.get_float64(&[TIME_VALUE_REFERENCE]);
        (s, t[0])
    }

    pub fn get_float64(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        // SAFETY: v has vrs.len() slots.
        let s = unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }
    pub fn set_float64(&self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        let n = vrs.len().min(values.len());
        // SAFETY: both slices hold at least n elements.
        unsafe { fmi3SetFloat64(self.c, vrs.as_ptr(), n, values.as_ptr(), n) }
    }
    pub fn get_int32(&self, vrs: &[u32]) -> (fmi3Status, Vec<i32>) {
        let mut v = vec![i32::MIN; vrs.len()];
        // SAFETY: as above.
        let s = unsafe { fmi3GetInt32(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }
    pub fn set_int32(&self, vrs: &[u32], values: &[i32]) -> fmi3Status {
        let n = vrs.len().min(values.len());
        // SAFETY: as above.
        unsafe { fmi3SetInt32(self.c, vrs.as_ptr(), n, values.as_ptr(), n) }
    }
    pub fn get_int64(&self, vrs: &[u32]) -> (fmi3Status, Vec<i64>) {
        let mut v = vec![i64::MIN; vrs.len()];
        // SAFETY: as above.
        let s = unsafe { fmi3GetInt64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }
    pub fn set_int64(&self, vrs: &[u32], values: &[i64]) -> fmi3Status {
        let n = vrs.len().min(values.len());
        // SAFETY: as above.
        unsafe { fmi3SetInt64(self.c, vrs.as_ptr(), n, values.as_ptr(), n) }
    }
    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> fmi3Status {
        let v: Vec<fmi3Boolean> = values.iter().map(|&b| u8::from(b)).collect();
        let n = vrs.len().min(v.len());
        // SAFETY: as above.
        unsafe { fmi3SetBoolean(self.c, vrs.as_ptr(), n, v.as_ptr(), n) }
    }

    // ---- Model Exchange.
    pub fn set_time(&self, t: f64) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { fmi3SetTime(self.c, t) }
    }
    pub fn set_continuous_states(&self, x: &[f64]) -> fmi3Status {
        // SAFETY: x holds x.len() values.
        unsafe { fmi3SetContinuousStates(self.c, x.as_ptr(), x.len()) }
    }
    /// fmi3GetContinuousStates with `n` slots.
    pub fn get_continuous_states(&self, n: usize) -> (fmi3Status, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        // SAFETY: x has n slots.
        let s = unsafe { fmi3GetContinuousStates(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }
    /// fmi3GetContinuousStateDerivatives with `n` slots.
    pub fn get_derivatives(&self, n: usize) -> (fmi3Status, Vec<f64>) {
        let mut dx = vec![f64::NAN; n];
        // SAFETY: dx has n slots.
        let s = unsafe { fmi3GetContinuousStateDerivatives(self.c, dx.as_mut_ptr(), n) };
        (s, dx)
    }
    /// fmi3GetNominalsOfContinuousStates with `n` slots.
    pub fn get_nominals(&self, n: usize) -> (fmi3Status, Vec<f64>) {
        let mut x = vec![f64::NAN; n];
        // SAFETY: x has n slots.
        let s = unsafe { fmi3GetNominalsOfContinuousStates(self.c, x.as_mut_ptr(), n) };
        (s, x)
    }
    /// fmi3GetEventIndicators with `n` slots.
    pub fn get_event_indicators(&self, n: usize) -> (fmi3Status, Vec<f64>) {
        let mut z = vec![f64::NAN; n];
        // SAFETY: z has n slots.
        let s = unsafe { fmi3GetEventIndicators(self.c, z.as_mut_ptr(), n) };
        (s, z)
    }
    pub fn number_of_continuous_states(&self) -> (fmi3Status, usize) {
        let mut n = usize::MAX;
        // SAFETY: n is a valid out pointer.
        let s = unsafe { fmi3GetNumberOfContinuousStates(self.c, &mut n) };
        (s, n)
    }
    pub fn number_of_event_indicators(&self) -> (fmi3Status, usize) {
        let mut n = usize::MAX;
        // SAFETY: n is a valid out pointer.
        let s = unsafe { fmi3GetNumberOfEventIndicators(self.c, &mut n) };
        (s, n)
    }
    pub fn enter_event_mode(&self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { fmi3EnterEventMode(self.c) }
    }
    pub fn update_discrete_states(&self) -> (fmi3Status, DiscreteStatesUpdate) {
        let mut b = [7u8; 5];
        let mut next = f64::NAN;
        let [b0, b1, b2, b3, b4] = &mut b;
        // SAFETY: valid out pointers.
        let s = unsafe { fmi3UpdateDiscreteStates(self.c, b0, b1, b2, b3, b4, &mut next) };
        (
            s,
            DiscreteStatesUpdate {
                discrete_states_need_update: flag(b[0]),
                terminate_simulation: flag(b[1]),
                nominals_of_continuous_states_changed: flag(b[2]),
                values_of_continuous_states_changed: flag(b[3]),
                next_event_time_defined: flag(b[4]),
                next_event_time: next,
            },
        )
    }
    pub fn enter_continuous_time_mode(&self) -> fmi3Status {
        // SAFETY: a live instance.
        unsafe { fmi3EnterContinuousTimeMode(self.c) }
    }
    /// fmi3CompletedIntegratorStep: (status, enterEventMode, terminateSimulation).
    pub fn completed_integrator_step(&self) -> (fmi3Status, bool, bool) {
        let (mut event, mut stop) = (7u8, 7u8);
        // SAFETY: valid out pointers.
        let s = unsafe { fmi3CompletedIntegratorStep(self.c, FMI3_TRUE, &mut event, &mut stop) };
        (s, flag(event), flag(stop))
    }

    // ---- FMU state.
    /// A new FMU state (fmi3GetFMUState with a null state pointer).
    pub fn get_state(&self) -> (fmi3Status, State3) {
        let mut p: fmi3FMUState = std::ptr::null_mut();
        // SAFETY: p is a valid out pointer.
        let s = unsafe { fmi3GetFMUState(self.c, &mut p) };
        (s, State3(p))
    }
    pub fn set_state(&self, state: &State3) -> fmi3Status {
        // SAFETY: the state came from this library.
        unsafe { fmi3SetFMUState(self.c, state.0) }
    }
    pub fn free_state(&self, mut state: State3) -> fmi3Status {
        // SAFETY: as above; the pointer is nulled by the call.
        unsafe { fmi3FreeFMUState(self.c, &mut state.0) }
    }
    pub fn serialize(&self, state: &State3) -> (fmi3Status, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: as above; size is a valid out pointer.
        let s = unsafe { fmi3SerializedFMUStateSize(self.c, state.0, &mut size) };
        if s != fmi3Status::OK {
            return (s, Vec::new());
        }
        let mut bytes = vec![0u8; size];
        // SAFETY: bytes holds size bytes.
        let s = unsafe { fmi3SerializeFMUState(self.c, state.0, bytes.as_mut_ptr(), size) };
        (s, bytes)
    }
    pub fn deserialize(&self, bytes: &[u8]) -> (fmi3Status, State3) {
        let mut p: fmi3FMUState = std::ptr::null_mut();
        // SAFETY: bytes is a valid slice; p a valid out pointer.
        let s = unsafe { fmi3DeserializeFMUState(self.c, bytes.as_ptr(), bytes.len(), &mut p) };
        (s, State3(p))
    }
}

impl Drop for Importer3 {
    fn drop(&mut self) {
        // SAFETY: the instance is live and freed once.
        unsafe { fmi3FreeInstance(self.c) }
    }
}
