//! Tests of the generic layer through its C entry points, with a toy model (y' = −k·y) that
//! knows nothing of the physics. The FMPy suite (tests/fmpy) covers the real FMUs.

use super::abi::*;
use super::c_types::*;
use super::description::*;
use super::model::*;
use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_void};

struct Decay {
    k: f64,
    y: f64,
    t: f64,
}

const K: u32 = 0;
const Y0: u32 = 1;
const Y: u32 = 2;

static RATE: RealType = RealType {
    name: "Rate",
    quantity: "Rate",
    unit: "1/s",
    description: "a rate",
};

static NUMBER: RealType = RealType {
    name: "Number",
    quantity: "Number",
    unit: "1",
    description: "a number",
};

static VARIABLES: [Variable; 3] = [
    Variable::real_parameter("k", 1.0, &RATE, Bounds::min(0.0), "rate (k = 13 panics)"),
    Variable::real_parameter("y0", 1.0, &NUMBER, Bounds::NONE, "initial value"),
    Variable::real_output("y", &NUMBER, "y(t) = y0 exp(-k t)"),
];

static DESCRIPTION: ModelDescription = ModelDescription {
    model_name: "Decay",
    author: "toy",
    copyright: "none",
    license: "none",
    model_identifier: "Decay",
    guid: "{toy-decay}",
    description: "toy",
    version: "1",
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.0,
        tolerance: Some(1e-6),
        step_size: 0.1,
    },
    units: &[
        UnitDefinition {
            name: "1/s",
            kg: 0,
            m: 0,
            s: -1,
            a: 0,
            display_units: &[],
        },
        UnitDefinition {
            name: "1",
            kg: 0,
            m: 0,
            s: 0,
            a: 0,
            display_units: &[],
        },
    ],
    enum_types: &[],
    variables: &VARIABLES,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    model_exchange: false,
    intermediate_update: false,
};

impl Model for Decay {
    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }
    fn validate(p: &ParameterValues) -> Result<(), ModelError> {
        let k = p.real(K);
        if k > 0.0 {
            Ok(())
        } else {
            Err(ModelError(format!(
                "variable k = {k} is invalid; valid: k > 0"
            )))
        }
    }
    fn new(p: &ParameterValues, t0: f64) -> Result<Self, ModelError> {
        Ok(Decay {
            k: p.real(K),
            y: p.real(Y0),
            t: t0,
        })
    }
    fn advance_to(&mut self, t_end: f64, _: &mut dyn StepControl) -> Result<f64, ModelError> {
        if self.k == 13.0 {
            panic!("unlucky k");
        }
        self.y *= (-self.k * (t_end - self.t)).exp();
        self.t = t_end;
        Ok(t_end)
    }
    fn check_times(&self, _start: f64, time: f64) -> Result<(), ModelError> {
        if self.t == time {
            Ok(())
        } else {
            Err(ModelError(format!("model time {} vs {time}", self.t)))
        }
    }
    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        match vr {
            Y => Ok(self.y),
            _ => Err(ModelError(format!("no output {vr}"))),
        }
    }
    fn save(&self) -> Result<Vec<u8>, ModelError> {
        Ok([self.y, self.t]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect())
    }
    fn restore(p: &ParameterValues, b: &[u8]) -> Result<Self, ModelError> {
        if b.len() != 16 {
            return Err(ModelError("bad blob".into()));
        }
        let f = |i: usize| f64::from_le_bytes(b[i..i + 8].try_into().unwrap_or([0; 8]));
        Ok(Decay {
            k: p.real(K),
            y: f(0),
            t: f(8),
        })
    }
}

static TYPES: [FmuType; 1] = [FmuType::of::<Decay>()];

/// Collects log messages. The importer's logger is variadic; this test logger reads the one
/// `"%s"` argument as a sixth pointer argument, which is how the x86-64 System V and AArch64
/// Linux calling conventions pass it.
#[derive(Default)]
struct Log {
    messages: Vec<(fmi2Status, String, String)>,
}

unsafe extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    format: fmi2String,
    arg: *const c_char,
) {
    let log = &mut *(env as *mut Log);
    let fmt = CStr::from_ptr(format).to_string_lossy();
    assert_eq!(fmt, "%s", "messages must be passed as a %s argument");
    log.messages.push((
        status,
        CStr::from_ptr(category).to_string_lossy().into_owned(),
        CStr::from_ptr(arg).to_string_lossy().into_owned(),
    ));
}

struct Fmu {
    c: fmi2Component,
    log: Box<Log>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

impl Fmu {
    fn new() -> Fmu {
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
        let name = CString::new("toy").unwrap();
        let guid = CString::new(DESCRIPTION.guid).unwrap();
        let c = unsafe {
            instantiate(
                &TYPES,
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                std::ptr::null(),
                &*callbacks,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Fmu {
            c,
            log,
            _callbacks: callbacks,
        }
    }
    fn set(&self, vr: u32, x: f64) -> fmi2Status {
        unsafe { fmi2SetReal(self.c, &vr, 1, &x) }
    }
    fn get(&self, vr: u32) -> (fmi2Status, f64) {
        let mut x = f64::NAN;
        let s = unsafe { fmi2GetReal(self.c, &vr, 1, &mut x) };
        (s, x)
    }
    fn init(&self, stop: Option<f64>) {
        unsafe {
            assert_eq!(
                fmi2SetupExperiment(
                    self.c,
                    0,
                    0.0,
                    0.0,
                    stop.is_some() as i32,
                    stop.unwrap_or(0.0)
                ),
                fmi2Status::OK
            );
            assert_eq!(fmi2EnterInitializationMode(self.c), fmi2Status::OK);
            assert_eq!(fmi2ExitInitializationMode(self.c), fmi2Status::OK);
        }
    }
    fn step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { fmi2DoStep(self.c, t, h, 0) }
    }
    fn last_error(&self) -> String {
        self.log
            .messages
            .last()
            .map(|m| m.2.clone())
            .unwrap_or_default()
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { fmi2FreeInstance(self.c) }
    }
}

#[test]
fn a_simulation_runs_and_matches_the_model() {
    let f = Fmu::new();
    assert_eq!(f.set(K, 2.0), fmi2Status::OK);
    f.init(Some(1.0));
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(f.step(t, 0.1), fmi2Status::OK);
        t += 0.1;
    }
    let (s, y) = f.get(Y);
    assert_eq!(s, fmi2Status::OK);
    assert!((y - (-2.0f64).exp()).abs() < 1e-12);
}

#[test]
fn bad_values_are_refused_with_a_message_and_change_nothing() {
    let f = Fmu::new();
    assert_eq!(f.set(K, -1.0), fmi2Status::Error);
    assert!(f.last_error().contains("k = -1"), "{}", f.last_error());
    assert_eq!(f.set(K, f64::NAN), fmi2Status::Error);
    assert!(f.last_error().contains("not finite"));
    assert_eq!(f.set(99, 1.0), fmi2Status::Error);
    assert!(f.last_error().contains("unknown value reference 99"));
    assert_eq!(f.set(Y, 1.0), fmi2Status::Error);
    assert!(f.last_error().contains("not a parameter"));
    let mut b = 1;
    assert_eq!(unsafe { fmi2SetBoolean(f.c, &K, 1, &b) }, fmi2Status::Error);
    assert!(f.last_error().contains("type Real"));
    assert_eq!(
        unsafe { fmi2SetReal(f.c, std::ptr::null(), 1, &1.0) },
        fmi2Status::Error
    );
    assert!(f.last_error().contains("argument vr is null"));
    // Still usable, with the original k.
    f.init(None);
    assert_eq!(f.get(K), (fmi2Status::OK, 1.0));
    b = 0;
    let _ = b;
}

#[test]
fn call_order_communication_point_stop_time_and_step_size_are_checked() {
    let f = Fmu::new();
    assert_eq!(f.step(0.0, 0.1), fmi2Status::Error);
    assert!(f.last_error().contains("not allowed in instantiated"));
    f.init(Some(1.0));
    assert_eq!(f.set(K, 3.0), fmi2Status::Error);
    assert!(f.last_error().contains("fixed"));
    assert_eq!(f.step(0.5, 0.1), fmi2Status::Error);
    assert!(f.last_error().contains("does not match the instance time"));
    assert_eq!(f.step(0.0, 0.0), fmi2Status::Error);
    assert!(f.last_error().contains("communicationStepSize = 0"));
    assert_eq!(f.step(0.0, f64::NAN), fmi2Status::Error);
    assert_eq!(f.step(0.0, 1.5), fmi2Status::Error);
    assert!(f.last_error().contains("stop time"));
    // Nothing of that changed the instance: it still steps from t = 0.
    assert_eq!(f.step(0.0, 1.0), fmi2Status::OK);
}

#[test]
fn a_panic_in_the_model_becomes_an_error_status() {
    let f = Fmu::new();
    f.set(K, 13.0);
    f.init(None);
    assert_eq!(f.step(0.0, 0.1), fmi2Status::Error);
    assert!(f.last_error().contains("internal error (unlucky k)"));
    assert_eq!(f.step(0.0, 0.1), fmi2Status::Error);
    assert!(f.last_error().contains("not allowed in error"));
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2Status::OK);
    f.init(None);
    assert_eq!(f.step(0.0, 0.1), fmi2Status::OK);
}

#[test]
fn reset_restores_defaults_and_time() {
    let f = Fmu::new();
    f.set(K, 5.0);
    f.init(None);
    f.step(0.0, 0.3);
    assert_eq!(unsafe { fmi2Reset(f.c) }, fmi2Status::OK);
    f.init(None);
    assert_eq!(f.get(K).1, 1.0);
    assert_eq!(f.get(Y).1, 1.0);
    assert_eq!(f.step(0.0, 0.1), fmi2Status::OK);
}

#[test]
fn state_round_trips_through_get_set_and_serialization() {
    let f = Fmu::new();
    f.set(K, 0.7);
    f.init(None);
    f.step(0.0, 0.25);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut state), fmi2Status::OK);
        let mut size = 0usize;
        assert_eq!(
            fmi2SerializedFMUstateSize(f.c, state, &mut size),
            fmi2Status::OK
        );
        let mut bytes = vec![0 as c_char; size];
        assert_eq!(
            fmi2SerializeFMUstate(f.c, state, bytes.as_mut_ptr(), size),
            fmi2Status::OK
        );
        f.step(0.25, 0.5);
        let ahead = f.get(Y).1;
        // Rollback in the same instance.
        assert_eq!(fmi2SetFMUstate(f.c, state), fmi2Status::OK);
        f.step(0.25, 0.5);
        assert_eq!(f.get(Y).1.to_bits(), ahead.to_bits());
        assert_eq!(fmi2FreeFMUstate(f.c, &mut state), fmi2Status::OK);
        assert!(state.is_null());
        // A fresh instance continues from the blob.
        let g = Fmu::new();
        let mut restored: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size, &mut restored),
            fmi2Status::OK
        );
        assert_eq!(fmi2SetFMUstate(g.c, restored), fmi2Status::OK);
        assert_eq!(g.get(K).1, 0.7);
        assert_eq!(g.step(0.25, 0.5), fmi2Status::OK);
        assert_eq!(g.get(Y).1.to_bits(), ahead.to_bits());
        fmi2FreeFMUstate(g.c, &mut restored);
        // Damaged blobs are refused with a reason.
        let mut bad = bytes.clone();
        bad[8] = 99; // format version
        let mut s2: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bad.as_ptr(), size, &mut s2),
            fmi2Status::Error
        );
        assert!(g.last_error().contains("format version 99"));
        assert_eq!(
            fmi2DeSerializeFMUstate(g.c, bytes.as_ptr(), size - 3, &mut s2),
            fmi2Status::Error
        );
        assert!(g.last_error().contains("truncated or malformed"));
        assert!(s2.is_null());
    }
}

#[test]
fn instantiate_refuses_wrong_guid_and_model_exchange() {
    let name = CString::new("x").unwrap();
    let guid = CString::new("{other}").unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    unsafe {
        let c = instantiate(
            &TYPES,
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(c.is_null());
        let good = CString::new(DESCRIPTION.guid).unwrap();
        let c = instantiate(
            &TYPES,
            name.as_ptr(),
            FMI2_MODEL_EXCHANGE,
            good.as_ptr(),
            std::ptr::null(),
            &callbacks,
            0,
            0,
        );
        assert!(c.is_null());
        let c = instantiate(
            &TYPES,
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            good.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        );
        assert!(c.is_null());
        assert_eq!(
            fmi2DoStep(std::ptr::null_mut(), 0.0, 1.0, 0),
            fmi2Status::Error
        );
    }
}

#[test]
fn debug_logging_is_honoured() {
    let mut f = Fmu::new();
    f.init(None);
    f.step(0.0, 0.1);
    assert!(f.log.messages.is_empty());
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(f.c, 1, 0, std::ptr::null()),
            fmi2Status::OK
        );
    }
    f.step(0.1, 0.1);
    assert!(f
        .log
        .messages
        .iter()
        .any(|m| m.1 == "logEvents" && m.2.contains("fmi2DoStep")));
    f.log.messages.clear();
    let cat = CString::new("logNoSuchThing").unwrap();
    let cats = [cat.as_ptr()];
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(f.c, 1, 1, cats.as_ptr()),
            fmi2Status::Error
        );
    }
    assert!(f.last_error().contains("unknown log category"));
}

#[test]
fn xml_lists_every_variable_with_its_value_reference() {
    let xml = DESCRIPTION.to_xml("test");
    let doc = roxmltree::Document::parse(&xml).expect("well-formed XML");
    let vars: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("ScalarVariable"))
        .collect();
    assert_eq!(vars.len(), VARIABLES.len());
    for (i, v) in vars.iter().enumerate() {
        assert_eq!(v.attribute("valueReference"), Some(i.to_string().as_str()));
        assert_eq!(v.attribute("name"), Some(VARIABLES[i].name));
    }
}

#[test]
fn a_refused_multi_value_set_changes_none_of_its_values() {
    let f = Fmu::new();
    let vrs = [Y0, K];
    let values = [5.0, -1.0];
    assert_eq!(
        unsafe { fmi2SetReal(f.c, vrs.as_ptr(), 2, values.as_ptr()) },
        fmi2Status::Error
    );
    f.init(None);
    assert_eq!(f.get(Y0).1, 1.0, "y0 of the refused call must not be kept");
    assert_eq!(f.get(K).1, 1.0);
}

#[test]
fn naming_a_log_category_enables_only_that_one() {
    let mut f = Fmu::new();
    f.init(None);
    let cat = CString::new("logStatusError").unwrap();
    let cats = [cat.as_ptr()];
    unsafe {
        assert_eq!(
            fmi2SetDebugLogging(f.c, 1, 1, cats.as_ptr()),
            fmi2Status::OK
        );
    }
    f.step(0.0, 0.1);
    assert!(
        f.log.messages.iter().all(|m| m.1 != "logEvents"),
        "call traces must stay off: {:?}",
        f.log.messages
    );
    f.log.messages.clear();
    let ev = CString::new("logEvents").unwrap();
    let evs = [ev.as_ptr()];
    unsafe {
        assert_eq!(fmi2SetDebugLogging(f.c, 1, 1, evs.as_ptr()), fmi2Status::OK);
    }
    f.step(0.1, 0.1);
    assert!(f.log.messages.iter().any(|m| m.1 == "logEvents"));
}

#[test]
fn get_fmu_state_reuses_the_importers_earlier_state_object() {
    let f = Fmu::new();
    f.init(None);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    unsafe {
        assert_eq!(fmi2GetFMUstate(f.c, &mut state), fmi2Status::OK);
        let first = state;
        f.step(0.0, 0.5);
        let at_half = f.get(Y).1;
        assert_eq!(fmi2GetFMUstate(f.c, &mut state), fmi2Status::OK);
        assert_eq!(state, first, "the same object must be reused");
        f.step(0.5, 0.5);
        assert_eq!(fmi2SetFMUstate(f.c, state), fmi2Status::OK);
        assert_eq!(
            f.get(Y).1.to_bits(),
            at_half.to_bits(),
            "it holds the newer state"
        );
        assert_eq!(fmi2FreeFMUstate(f.c, &mut state), fmi2Status::OK);
    }
}
