//! FMI 3.0 co-simulation through the exported `fmi3*` C entry points (docs/fmi.md, "FMI 3.0"):
//! the 3.0 FMUs give the 2.0 FMUs' numbers bit for bit (kinetic; MD at small N), their FMU
//! state survives get/set and serialization, `fmi3DoStep` sets its out-arguments honestly, and
//! bad calls are refused with fmi3Error and a message.

use chargedgas::fmi::abi3::*;
use chargedgas::fmi::abi3_me::{fmi3EnterEventMode, fmi3GetNumberOfContinuousStates};
use chargedgas::fmi::c_types::*;
use chargedgas::fmi::description::{Causality, TIME_VALUE_REFERENCE};
use chargedgas::fmi::importer::Importer;
use chargedgas::fmi::ModelDescription;
use chargedgas::fmus::{
    fmi3InstantiateCoSimulation, fmi3InstantiateModelExchange, kinetic, md, FMU_TYPES,
};
use std::ffi::{c_void, CStr, CString};
use std::os::raw::c_char;

type Log = Vec<(fmi3Status, String)>;

/// An instance's environment: what it logged and the intermediate updates it sent. `repr(C)`
/// with the log first, so that the environment pointer is also a pointer to its log (`record`
/// reads it as one).
#[derive(Default)]
#[repr(C)]
struct Env {
    log: Log,
    updates: Vec<Update>,
    /// The earlyReturnTime the next intermediate update requests (once).
    request: Option<f64>,
    /// An instance the next intermediate update calls into (fmi3GetFloat64, then
    /// fmi3FreeInstance), which the standard forbids; the statuses of the get go to `nested`.
    reenter: Option<fmi3Instance>,
    nested: Vec<fmi3Status>,
}

/// The arguments of one intermediateUpdate call.
#[derive(Clone, Copy, Debug)]
struct Update {
    time: f64,
    set_requested: bool,
    get_allowed: bool,
    step_finished: bool,
    can_return_early: bool,
}

unsafe extern "C" fn record(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    _category: fmi3String,
    message: fmi3String,
) {
    if env.is_null() || message.is_null() {
        return;
    }
    let log = &mut *(env as *mut Log);
    log.push((
        status,
        CStr::from_ptr(message).to_string_lossy().into_owned(),
    ));
}

/// The importer's intermediateUpdate: records the call and requests the early return of
/// `Env::request`, if any.
#[allow(clippy::too_many_arguments)]
unsafe extern "C" fn intermediate_update(
    env: fmi3InstanceEnvironment,
    time: fmi3Float64,
    set_requested: fmi3Boolean,
    get_allowed: fmi3Boolean,
    step_finished: fmi3Boolean,
    can_return_early: fmi3Boolean,
    early_return_requested: *mut fmi3Boolean,
    early_return_time: *mut fmi3Float64,
) {
    let env = &mut *(env as *mut Env);
    env.updates.push(Update {
        time,
        set_requested: set_requested != 0,
        get_allowed: get_allowed != 0,
        step_finished: step_finished != 0,
        can_return_early: can_return_early != 0,
    });
    if let Some(t) = env.request.take() {
        *early_return_requested = FMI3_TRUE;
        *early_return_time = t;
    }
    if let Some(c) = env.reenter.take() {
        let env: *mut Env = env;
        // No borrow of the environment across the calls: their refusals are logged into it.
        let mut value = f64::NAN;
        let vr = md::Var::TStar as u32;
        let status = fmi3GetFloat64(c, &vr, 1, &mut value, 1);
        fmi3FreeInstance(c);
        (*env).nested.push(status);
    }
}

/// One FMI 3.0 co-simulation instance and what it logged and sent.
struct Fmu3 {
    c: fmi3Instance,
    env: Box<Env>,
}

/// The out-arguments of fmi3DoStep.
#[derive(Debug, PartialEq)]
struct StepOut {
    event_handling_needed: bool,
    terminate: bool,
    early_return: bool,
    last_successful_time: f64,
}

impl Fmu3 {
    fn try_new(token: &str, event_mode_used: bool, required: &[u32]) -> (Option<Fmu3>, Log) {
        Self::instantiate(token, event_mode_used, required, false, None)
    }

    fn instantiate(
        token: &str,
        event_mode_used: bool,
        required: &[u32],
        early_return_allowed: bool,
        callback: fmi3IntermediateUpdateCallback,
    ) -> (Option<Fmu3>, Log) {
        let mut env = Box::<Env>::default();
        let name = CString::new("test3").unwrap();
        let token = CString::new(token).unwrap();
        let c = unsafe {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                FMI3_FALSE,
                FMI3_FALSE,
                u8::from(event_mode_used),
                u8::from(early_return_allowed),
                required.as_ptr(),
                required.len(),
                &mut *env as *mut Env as *mut c_void,
                Some(record),
                callback,
            )
        };
        if c.is_null() {
            (None, env.log)
        } else {
            (Some(Fmu3 { c, env }), Vec::new())
        }
    }

    /// An instance whose importer takes intermediate updates (and allows early return or not).
    fn with_intermediate_update(d: &ModelDescription, early_return_allowed: bool) -> Fmu3 {
        let (f, log) = Self::instantiate(
            d.guid,
            false,
            &[],
            early_return_allowed,
            Some(intermediate_update),
        );
        f.unwrap_or_else(|| panic!("instantiate: {log:?}"))
    }

    fn new(d: &ModelDescription) -> Fmu3 {
        let (f, log) = Self::try_new(d.guid, false, &[]);
        f.unwrap_or_else(|| panic!("instantiate: {log:?}"))
    }

    fn last_message(&self) -> String {
        self.env.log.last().map(|m| m.1.clone()).unwrap_or_default()
    }

    fn initialize(&self) -> fmi3Status {
        let s =
            unsafe { fmi3EnterInitializationMode(self.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) };
        if s != fmi3Status::OK {
            return s;
        }
        unsafe { fmi3ExitInitializationMode(self.c) }
    }

    fn do_step(&self, t: f64, h: f64) -> (fmi3Status, StepOut) {
        let (mut e, mut term, mut early, mut last) = (7u8, 7u8, 7u8, f64::NAN);
        let s = unsafe {
            fmi3DoStep(
                self.c, t, h, FMI3_FALSE, &mut e, &mut term, &mut early, &mut last,
            )
        };
        (
            s,
            StepOut {
                event_handling_needed: e != 0,
                terminate: term != 0,
                early_return: early != 0,
                last_successful_time: last,
            },
        )
    }

    fn get_f64(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; vrs.len()];
        let s = unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) };
        (s, v)
    }

    fn set_f64(&self, vrs: &[u32], values: &[f64]) -> fmi3Status {
        unsafe {
            fmi3SetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    fn set_i32(&self, vrs: &[u32], values: &[i32]) -> fmi3Status {
        unsafe {
            fmi3SetInt32(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    fn get_state(&self) -> fmi3FMUState {
        let mut state: fmi3FMUState = std::ptr::null_mut();
        assert_eq!(
            unsafe { fmi3GetFMUState(self.c, &mut state) },
            fmi3Status::OK
        );
        assert!(!state.is_null());
        state
    }

    fn serialize(&self, state: fmi3FMUState) -> Vec<u8> {
        let mut size = 0usize;
        assert_eq!(
            unsafe { fmi3SerializedFMUStateSize(self.c, state, &mut size) },
            fmi3Status::OK
        );
        let mut bytes = vec![0u8; size];
        assert_eq!(
            unsafe { fmi3SerializeFMUState(self.c, state, bytes.as_mut_ptr(), size) },
            fmi3Status::OK
        );
        bytes
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        unsafe { fmi3FreeInstance(self.c) }
    }
}

/// Every scalar Real output and calculated parameter of a table (the ones FMI 2.0 has too).
fn real_readouts(d: &ModelDescription) -> Vec<u32> {
    (0..d.variables.len() as u32)
        .filter(|&vr| {
            let v = &d.variables[vr as usize];
            v.type_name() == "Real"
                && v.in_fmi2()
                && matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter
                )
        })
        .collect()
}

/// Runs the 2.0 and the 3.0 instance side by side over `steps` steps of `h` after `setup` (on
/// both, through its own API) and asserts every Real readout bit-identical after each step, and
/// the 3.0 step outputs honest.
fn same_as_fmi2(
    d: &ModelDescription,
    h: f64,
    steps: usize,
    setup2: impl Fn(&Importer),
    setup3: impl Fn(&Fmu3),
) {
    let f2 = Importer::new(&FMU_TYPES, d.guid).expect("instantiate 2.0");
    let f3 = Fmu3::new(d);
    setup2(&f2);
    setup3(&f3);
    assert_eq!(f2.initialize(None), fmi2Status::OK, "{}", f2.last_message());
    assert_eq!(f3.initialize(), fmi3Status::OK, "{}", f3.last_message());
    let vrs = real_readouts(d);
    assert!(vrs.len() > 5);
    let mut t = 0.0;
    for _ in 0..steps {
        assert_eq!(f2.do_step(t, h), fmi2Status::OK, "{}", f2.last_message());
        let (s, out) = f3.do_step(t, h);
        assert_eq!(s, fmi3Status::OK, "{}", f3.last_message());
        t += h;
        assert_eq!(
            out,
            StepOut {
                event_handling_needed: false,
                terminate: false,
                early_return: false,
                last_successful_time: t,
            }
        );
        let (s2, v2) = f2.get_real(&vrs);
        let (s3, v3) = f3.get_f64(&vrs);
        assert_eq!((s2, s3), (fmi2Status::OK, fmi3Status::OK));
        for ((a, b), vr) in v2.iter().zip(&v3).zip(&vrs) {
            assert_eq!(
                a.to_bits(),
                b.to_bits(),
                "{} {} at t = {t}: 2.0 {a}, 3.0 {b}",
                d.model_name,
                d.variables[*vr as usize].name
            );
        }
        assert_eq!(f3.get_f64(&[TIME_VALUE_REFERENCE]).1, vec![t]);
    }
}

#[test]
fn kinetic_fmi3_equals_fmi2_bit_for_bit() {
    let d = &kinetic::DESCRIPTION;
    let h = d.default_experiment.step_size;
    same_as_fmi2(d, h, 50, |_| {}, |_| {});
}

#[test]
fn kinetic_fmi3_with_an_input_and_enum_and_boolean_parameters_equals_fmi2() {
    use kinetic::Var;
    let d = &kinetic::DESCRIPTION;
    let variant = d.value_reference("variant").unwrap();
    let aggregation = d.value_reference("aggregation").unwrap();
    same_as_fmi2(
        d,
        0.2,
        10,
        |f| {
            assert_eq!(f.set_integer(&[variant], &[2]), fmi2Status::OK);
            assert_eq!(f.set_boolean(&[aggregation], &[false]), fmi2Status::OK);
            assert_eq!(f.set_real(&[Var::Heating as u32], &[0.5]), fmi2Status::OK);
        },
        |f| {
            let mut s = unsafe { fmi3SetInt64(f.c, &variant, 1, &2i64, 1) };
            assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
            s = unsafe { fmi3SetBoolean(f.c, &aggregation, 1, &FMI3_FALSE, 1) };
            assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
            assert_eq!(f.set_f64(&[Var::Heating as u32], &[0.5]), fmi3Status::OK);
        },
    );
}

#[test]
fn md_fmi3_equals_fmi2_bit_for_bit_at_small_n() {
    let d = &md::DESCRIPTION;
    let n = md::Var::N as u32;
    let h = d.default_experiment.step_size;
    same_as_fmi2(
        d,
        h,
        2,
        |f| assert_eq!(f.set_integer(&[n], &[200]), fmi2Status::OK),
        |f| {
            assert_eq!(
                f.set_i32(&[n], &[200]),
                fmi3Status::OK,
                "{}",
                f.last_message()
            )
        },
    );
}

/// Get/set and serialize → deserialize into a fresh instance: the continuation is bit-identical
/// to the uninterrupted run.
#[test]
fn fmi3_state_get_set_and_serialize_continue_bit_identically() {
    for (d, h) in [
        (&kinetic::DESCRIPTION, 0.5),
        (
            &md::DESCRIPTION,
            md::DESCRIPTION.default_experiment.step_size,
        ),
    ] {
        let vrs = real_readouts(d);
        let small_n = |f: &Fmu3| {
            if d.guid == md::DESCRIPTION.guid {
                assert_eq!(f.set_i32(&[md::Var::N as u32], &[200]), fmi3Status::OK);
            }
        };
        let f = Fmu3::new(d);
        small_n(&f);
        assert_eq!(f.initialize(), fmi3Status::OK, "{}", f.last_message());
        assert_eq!(f.do_step(0.0, h).0, fmi3Status::OK);
        let state = f.get_state();
        let bytes = f.serialize(state);
        assert_eq!(f.do_step(h, h).0, fmi3Status::OK);
        let (_, straight) = f.get_f64(&vrs);
        // Set back in the same instance.
        assert_eq!(unsafe { fmi3SetFMUState(f.c, state) }, fmi3Status::OK);
        assert_eq!(f.get_f64(&[TIME_VALUE_REFERENCE]).1, vec![h]);
        assert_eq!(f.do_step(h, h).0, fmi3Status::OK);
        let (_, again) = f.get_f64(&vrs);
        // Deserialized into a fresh instance.
        let g = Fmu3::new(d);
        let mut restored: fmi3FMUState = std::ptr::null_mut();
        let s = unsafe { fmi3DeserializeFMUState(g.c, bytes.as_ptr(), bytes.len(), &mut restored) };
        assert_eq!(s, fmi3Status::OK, "{}", g.last_message());
        assert_eq!(unsafe { fmi3SetFMUState(g.c, restored) }, fmi3Status::OK);
        assert_eq!(g.do_step(h, h).0, fmi3Status::OK, "{}", g.last_message());
        let (_, resumed) = g.get_f64(&vrs);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&again), bits(&straight), "{}", d.model_name);
        assert_eq!(bits(&resumed), bits(&straight), "{}", d.model_name);
        // A corrupted blob is refused.
        let mut bad = bytes.clone();
        bad[bytes.len() / 2] ^= 0x40;
        let mut junk: fmi3FMUState = std::ptr::null_mut();
        let s = unsafe { fmi3DeserializeFMUState(g.c, bad.as_ptr(), bad.len(), &mut junk) };
        assert_eq!(s, fmi3Status::Error);
        assert!(junk.is_null());
        let mut st = state;
        let mut rs = restored;
        unsafe {
            assert_eq!(fmi3FreeFMUState(f.c, &mut st), fmi3Status::OK);
            assert_eq!(fmi3FreeFMUState(g.c, &mut rs), fmi3Status::OK);
        }
        assert!(st.is_null() && rs.is_null());
    }
}

#[test]
fn bad_input_is_refused_with_fmi3_error_and_a_message() {
    use kinetic::Var;
    let d = &kinetic::DESCRIPTION;
    let f = Fmu3::new(d);
    let phi = d.value_reference("phi").unwrap();
    // Out of range, named in the message; the old value stays.
    assert_eq!(f.set_f64(&[phi], &[2.0]), fmi3Status::Error);
    assert!(f.last_message().contains("phi"), "{}", f.last_message());
    assert!(
        f.last_message().contains("fmi3SetFloat64"),
        "{}",
        f.last_message()
    );
    // nValues must equal nValueReferences (no arrays).
    let s = unsafe { fmi3SetFloat64(f.c, &phi, 1, [0.1, 0.2].as_ptr(), 2) };
    assert_eq!(s, fmi3Status::Error);
    assert!(f.last_message().contains("nValues"), "{}", f.last_message());
    // An enumeration is Int64 in 3.0, not Int32; time cannot be set.
    let variant = d.value_reference("variant").unwrap();
    assert_eq!(f.set_i32(&[variant], &[1]), fmi3Status::Error);
    assert!(f.last_message().contains("Int64"), "{}", f.last_message());
    assert_eq!(
        f.set_f64(&[TIME_VALUE_REFERENCE], &[1.0]),
        fmi3Status::Error
    );
    // Types this FMU has none of.
    let mut x = 0.0f32;
    assert_eq!(
        unsafe { fmi3GetFloat32(f.c, &phi, 1, &mut x, 1) },
        fmi3Status::Error
    );
    assert_eq!(
        unsafe { fmi3GetFloat32(f.c, &phi, 0, &mut x, 0) },
        fmi3Status::OK
    );
    // A step before initialization, then a step at the wrong time: refused, lastSuccessfulTime
    // is the instance time.
    assert_eq!(f.do_step(0.0, 0.1).0, fmi3Status::Error);
    assert_eq!(f.initialize(), fmi3Status::OK, "{}", f.last_message());
    // Enumerations read as Int64, Booleans as one-byte bools (the defaults: 1, true).
    let aggregation = d.value_reference("aggregation").unwrap();
    let (mut e, mut b) = (0i64, 7u8);
    unsafe {
        assert_eq!(fmi3GetInt64(f.c, &variant, 1, &mut e, 1), fmi3Status::OK);
        assert_eq!(
            fmi3GetBoolean(f.c, &aggregation, 1, &mut b, 1),
            fmi3Status::OK
        );
    }
    assert_eq!((e, b), (1, FMI3_TRUE));
    let (s, out) = f.do_step(0.0, 0.1);
    assert_eq!(s, fmi3Status::OK);
    assert_eq!(out.last_successful_time, 0.1);
    let (s, out) = f.do_step(5.0, 0.1);
    assert_eq!(s, fmi3Status::Error);
    assert_eq!(out.last_successful_time, 0.1);
    assert!(!out.early_return && !out.terminate);
    assert!(
        f.last_message().contains("currentCommunicationPoint"),
        "{}",
        f.last_message()
    );
    // An input out of its range in step mode.
    assert_eq!(
        f.set_f64(&[Var::Dilution as u32], &[f64::NAN]),
        fmi3Status::Error
    );
    // Functions of undeclared features: fmi3Error with a message naming the flag.
    assert_eq!(unsafe { fmi3EnterEventMode(f.c) }, fmi3Status::Error);
    assert!(
        f.last_message().contains("hasEventMode"),
        "{}",
        f.last_message()
    );
    let mut n = 0usize;
    assert_eq!(
        unsafe { fmi3GetNumberOfContinuousStates(f.c, &mut n) },
        fmi3Status::Error
    );
    // Null instance: an error, no crash.
    assert_eq!(
        unsafe { fmi3Terminate(std::ptr::null_mut()) },
        fmi3Status::Error
    );
    assert_eq!(unsafe { fmi3Terminate(f.c) }, fmi3Status::OK);
    assert_eq!(unsafe { fmi3Reset(f.c) }, fmi3Status::OK);
    assert_eq!(f.initialize(), fmi3Status::OK, "{}", f.last_message());
    assert_eq!(f.get_f64(&[TIME_VALUE_REFERENCE]).1, vec![0.0]);
}

#[test]
fn instantiation_refuses_what_this_fmu_does_not_offer_with_a_message() {
    let d = &kinetic::DESCRIPTION;
    let (f, log) = Fmu3::try_new("{not-a-token}", false, &[]);
    assert!(f.is_none());
    assert!(log.iter().any(|(s, m)| *s == fmi3Status::Error
        && m.contains("instantiationToken")
        && m.contains(kinetic::DESCRIPTION.guid)));
    let (f, log) = Fmu3::try_new(d.guid, true, &[]);
    assert!(f.is_none());
    assert!(
        log.iter().any(|(_, m)| m.contains("eventModeUsed")),
        "{log:?}"
    );
    let (f, log) = Fmu3::try_new(d.guid, false, &[3]);
    assert!(f.is_none());
    assert!(
        log.iter().any(|(_, m)| m.contains("intermediate")),
        "{log:?}"
    );
    // The MD FMU has no Model Exchange (the kinetic one's: tests/fmi3_me.rs).
    let mut me_log = Log::new();
    let name = CString::new("me").unwrap();
    let token = CString::new(md::DESCRIPTION.guid).unwrap();
    let c = unsafe {
        fmi3InstantiateModelExchange(
            name.as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            FMI3_FALSE,
            FMI3_FALSE,
            &mut me_log as *mut Log as *mut c_void,
            Some(record),
        )
    };
    assert!(c.is_null());
    assert!(
        me_log.iter().any(|(_, m)| m.contains("Model Exchange")),
        "{me_log:?}"
    );
    let version = unsafe { CStr::from_ptr(fmi3GetVersion() as *const c_char) };
    assert_eq!(version.to_str(), Ok("3.0"));
}

// ---- Intermediate update and early return (docs/fmi.md, "FMI 3.0", "Intermediate update and
// early return"). The MD FMU calls the importer after the first chunk of MD steps of every
// step (one outer step: the engine's first batch) and then at most every 0.1 s, so each step
// here sees at least one update, at a time that does not depend on the machine.

/// An MD instance at small N (`dt_star` 0: adaptive, else fixed), initialized.
fn small_md(f: &Fmu3, dt_star: f64) {
    assert_eq!(f.set_i32(&[md::Var::N as u32], &[200]), fmi3Status::OK);
    assert_eq!(
        f.set_f64(&[md::Var::TimeStep as u32], &[dt_star]),
        fmi3Status::OK,
        "{}",
        f.last_message()
    );
    assert_eq!(f.initialize(), fmi3Status::OK, "{}", f.last_message());
}

/// Every Real readout of the MD FMU, as bits.
fn md_bits(f: &Fmu3) -> Vec<u64> {
    let (s, v) = f.get_f64(&real_readouts(&md::DESCRIPTION));
    assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
    v.iter().map(|x| x.to_bits()).collect()
}

/// Asserts the updates since `from` all finished, with nothing to set or get, `canReturnEarly`
/// as given, times increasing inside (t, t + h].
fn check_updates(f: &Fmu3, from: usize, t: f64, h: f64, can_return_early: bool) {
    let updates = &f.env.updates[from..];
    assert!(
        !updates.is_empty(),
        "no intermediate update in ({t}, {}]",
        t + h
    );
    let mut last = t;
    for u in updates {
        assert!(
            u.step_finished && !u.set_requested && !u.get_allowed,
            "{u:?}"
        );
        assert_eq!(u.can_return_early, can_return_early, "{u:?}");
        assert!(
            u.time > last && u.time <= t + h,
            "{u:?} after {last}, step ({t}, {})",
            t + h
        );
        last = u.time;
    }
}

/// An early return requested for a time ahead of the first update: the MD runs on to it, and
/// the instance is then exactly one that was asked to step there (rates included), continues
/// identically and serializes; with the adaptive and with a fixed MD step.
#[test]
fn md_early_return_ahead_ends_the_step_there_as_a_shorter_step_would() {
    let d = &md::DESCRIPTION;
    let h = 4.0 * d.default_experiment.step_size;
    for dt_star in [0.0, 0.02] {
        let mut f = Fmu3::with_intermediate_update(d, true);
        let g = Fmu3::new(d);
        small_md(&f, dt_star);
        small_md(&g, dt_star);
        let t_e = 0.375 * h;
        f.env.request = Some(t_e);
        let (s, out) = f.do_step(0.0, h);
        assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
        assert!(f.env.request.is_none(), "the callback was never called");
        assert!(
            f.env.updates[0].time < t_e,
            "the first update {:?} is not ahead of t_e = {t_e}",
            f.env.updates[0]
        );
        assert_eq!(
            out,
            StepOut {
                event_handling_needed: false,
                terminate: false,
                early_return: true,
                last_successful_time: t_e,
            }
        );
        check_updates(&f, 0, 0.0, t_e, true);
        assert_eq!(f.get_f64(&[TIME_VALUE_REFERENCE]).1, vec![t_e]);
        // The same as a step asked for up to t_e (0 + t_e is t_e exactly).
        assert_eq!(g.do_step(0.0, t_e).0, fmi3Status::OK);
        assert_eq!(md_bits(&f), md_bits(&g));
        // The next step starts at lastSuccessfulTime; the callback without a request changes
        // nothing; the state serializes and continues identically in a fresh instance.
        let state = f.get_state();
        let bytes = f.serialize(state);
        let seen = f.env.updates.len();
        let (s, out) = f.do_step(t_e, h);
        assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
        assert!(!out.early_return);
        assert_eq!(out.last_successful_time, t_e + h);
        check_updates(&f, seen, t_e, h, true);
        assert_eq!(g.do_step(t_e, h).0, fmi3Status::OK);
        assert_eq!(md_bits(&f), md_bits(&g));
        let r = Fmu3::new(d);
        let mut restored: fmi3FMUState = std::ptr::null_mut();
        let s = unsafe { fmi3DeserializeFMUState(r.c, bytes.as_ptr(), bytes.len(), &mut restored) };
        assert_eq!(s, fmi3Status::OK, "{}", r.last_message());
        assert_eq!(unsafe { fmi3SetFMUState(r.c, restored) }, fmi3Status::OK);
        assert_eq!(r.do_step(t_e, h).0, fmi3Status::OK, "{}", r.last_message());
        assert_eq!(md_bits(&r), md_bits(&g));
        let (mut st, mut rs) = (state, restored);
        unsafe {
            assert_eq!(fmi3FreeFMUState(f.c, &mut st), fmi3Status::OK);
            assert_eq!(fmi3FreeFMUState(r.c, &mut rs), fmi3Status::OK);
        }
    }
}

/// An early return requested for a time the MD has passed (here the step's start): the step
/// ends at the update's time. With a fixed MD step that is bit for bit a step asked for up to
/// there, and the two continue identically; with the adaptive one it agrees only to rounding
/// (the SI round trip of the time moves the other run's landing by ulps; docs/fmi.md), and the
/// runs then part like any two MD runs that differ by rounding. A request outside the step is
/// taken as "here", with a warning.
#[test]
fn md_early_return_behind_ends_the_step_at_the_update() {
    let d = &md::DESCRIPTION;
    let h = d.default_experiment.step_size;
    for dt_star in [0.02, 0.0] {
        let mut f = Fmu3::with_intermediate_update(d, true);
        let g = Fmu3::new(d);
        small_md(&f, dt_star);
        small_md(&g, dt_star);
        f.env.request = Some(0.0);
        let (s, out) = f.do_step(0.0, h);
        assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
        let t_u = f.env.updates[0].time;
        assert!(t_u > 0.0 && t_u < h, "{t_u}");
        assert!(out.early_return);
        assert_eq!(out.last_successful_time, t_u);
        assert_eq!(f.env.updates.len(), 1);
        assert_eq!(g.do_step(0.0, t_u).0, fmi3Status::OK);
        let (a, b) = (md_bits(&f), md_bits(&g));
        if dt_star > 0.0 {
            assert_eq!(a, b);
        }
        for (vr, (a, b)) in real_readouts(d).iter().zip(a.iter().zip(&b)) {
            let (a, b) = (f64::from_bits(*a), f64::from_bits(*b));
            let name = d.variables[*vr as usize].name;
            assert!(
                (a - b).abs() <= 1e-9 * a.abs().max(b.abs()),
                "{name}: {a} vs {b}"
            );
        }
        // Outside [t, t + h]: returned at the update, with a warning naming earlyReturnTime.
        for bad in [f64::NAN, 3.0 * h] {
            let t = f.get_f64(&[TIME_VALUE_REFERENCE]).1[0];
            let seen = f.env.updates.len();
            f.env.request = Some(bad);
            let (s, out) = f.do_step(t, h);
            assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
            let t_u = f.env.updates[seen].time;
            assert!(out.early_return);
            assert_eq!(out.last_successful_time, t_u);
            assert!(
                f.env
                    .log
                    .iter()
                    .any(|(s, m)| *s == fmi3Status::Warning && m.contains("earlyReturnTime")),
                "{:?}",
                f.env.log
            );
            assert_eq!(g.do_step(t, t_u - t).0, fmi3Status::OK);
            if dt_star > 0.0 {
                assert_eq!(md_bits(&f), md_bits(&g));
            }
        }
    }
}

/// With earlyReturnAllowed = false the callback is told canReturnEarly = false, its request is
/// ignored and the step completes, bit for bit as without a callback; the kinetic FMU never
/// calls it (providesIntermediateUpdate = false).
#[test]
fn early_return_not_allowed_is_ignored_and_the_kinetic_fmu_sends_no_updates() {
    let d = &md::DESCRIPTION;
    let h = d.default_experiment.step_size;
    let mut f = Fmu3::with_intermediate_update(d, false);
    let g = Fmu3::new(d);
    small_md(&f, 0.0);
    small_md(&g, 0.0);
    f.env.request = Some(0.5 * h);
    let (s, out) = f.do_step(0.0, h);
    assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
    assert!(!out.early_return);
    assert_eq!(out.last_successful_time, h);
    check_updates(&f, 0, 0.0, h, false);
    assert_eq!(g.do_step(0.0, h).0, fmi3Status::OK);
    assert_eq!(md_bits(&f), md_bits(&g));

    let k = &kinetic::DESCRIPTION;
    let mut f = Fmu3::with_intermediate_update(k, true);
    f.env.request = Some(0.0);
    assert_eq!(f.initialize(), fmi3Status::OK);
    let (s, out) = f.do_step(0.0, 10.0 * k.default_experiment.step_size);
    assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
    assert!(!out.early_return);
    assert!(f.env.updates.is_empty());
}

// ---- FMI 3.0 arrays: the MD's aggregate size distribution (docs/fmi.md, "Arrays").

/// The MD's array outputs read in the tests, in this order.
const ARRAYS: [md::Var; 6] = [
    md::Var::SizeBinCount,
    md::Var::SizeBinMonomers,
    md::Var::SizeBinChargeStar,
    md::Var::SizeBinChargeSquaredStar,
    md::Var::SizeBinCharge,
    md::Var::SizeBinChargeSquared,
];

/// Monomers of the array tests (small: each test well under a second of MD).
const ARRAY_N: i32 = 200;

impl Fmu3 {
    /// fmi3GetFloat64 with an explicit nValues (the slots it fills).
    fn get_f64_n(&self, vrs: &[u32], n_values: usize) -> (fmi3Status, Vec<f64>) {
        let mut v = vec![f64::NAN; n_values];
        let s =
            unsafe { fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), n_values) };
        (s, v)
    }

    fn set_u64(&self, vrs: &[u32], values: &[u64]) -> fmi3Status {
        unsafe {
            fmi3SetUInt64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    fn get_u64(&self, vr: u32) -> (fmi3Status, u64) {
        let mut x = u64::MAX;
        let s = unsafe { fmi3GetUInt64(self.c, &vr, 1, &mut x, 1) };
        (s, x)
    }

    fn get_i32(&self, vr: u32) -> i32 {
        let mut x = -1;
        let s = unsafe { fmi3GetInt32(self.c, &vr, 1, &mut x, 1) };
        assert_eq!(s, fmi3Status::OK, "{}", self.last_message());
        x
    }

    /// An MD instance at [`ARRAY_N`] monomers with `bins` size bins set in configuration mode
    /// (`None`: the default), initialized.
    fn md_with_bins(bins: Option<u64>) -> Fmu3 {
        Self::md_with(bins, |_| {})
    }

    /// [`Fmu3::md_with_bins`] with more parameters set by `setup` before initialization.
    fn md_with(bins: Option<u64>, setup: impl Fn(&Fmu3)) -> Fmu3 {
        let f = Fmu3::new(&md::DESCRIPTION);
        assert_eq!(f.set_i32(&[md::Var::N as u32], &[ARRAY_N]), fmi3Status::OK);
        setup(&f);
        if let Some(b) = bins {
            assert_eq!(unsafe { fmi3EnterConfigurationMode(f.c) }, fmi3Status::OK);
            let s = f.set_u64(&[md::Var::SizeBinsParam as u32], &[b]);
            assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
            assert_eq!(unsafe { fmi3ExitConfigurationMode(f.c) }, fmi3Status::OK);
        }
        assert_eq!(f.initialize(), fmi3Status::OK, "{}", f.last_message());
        f
    }

    /// The [`ARRAYS`] in one fmi3GetFloat64 call, `bins` values each.
    fn arrays(&self, bins: usize) -> Vec<Vec<f64>> {
        let vrs: Vec<u32> = ARRAYS.iter().map(|&v| v as u32).collect();
        let (s, v) = self.get_f64_n(&vrs, ARRAYS.len() * bins);
        assert_eq!(s, fmi3Status::OK, "{}", self.last_message());
        v.chunks(bins).map(<[f64]>::to_vec).collect()
    }
}

/// The engine with the FMU's defaults at [`ARRAY_N`] monomers.
fn engine() -> chargedgas::md::Simulation {
    let p = chargedgas::md::MdParams {
        n_particles: ARRAY_N as usize,
        adaptive_time_step: true,
        ..Default::default()
    };
    chargedgas::md::Simulation::new(&p).unwrap()
}

/// The size distribution computed by hand from the analysis module on the same MD state (the
/// engine driven directly through the same communication points), analysed with the FMU's
/// aggregate rule (bound), binned here by ⌊log2 m⌋ (last bin open): counts, monomers, mean
/// charge, mean squared charge per bin, and the total charge.
fn by_hand(
    sim: &chargedgas::md::Simulation,
    rule: chargedgas::analysis::AnalysisParams,
    bins: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, f64) {
    use chargedgas::analysis::{Analyzer, Request, Snapshot};
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    let snapshot = Snapshot {
        x,
        y,
        z,
        vx,
        vy,
        vz,
        q: sim.charges(),
        box_len: sim.box_length(),
    };
    let mut analyzer = Analyzer::new(rule).unwrap();
    analyzer.analyze(&snapshot, &Request::POPULATION).unwrap();
    let agg = analyzer.aggregates();
    let (mut count, mut monomers) = (vec![0.0; bins], vec![0.0; bins]);
    let (mut q, mut q2) = (vec![0.0; bins], vec![0.0; bins]);
    for (&m, &c) in agg.mass.iter().zip(agg.charge) {
        let mut b = 0;
        while b + 1 < bins && m >= 2u32 << b {
            b += 1;
        }
        count[b] += 1.0;
        monomers[b] += f64::from(m);
        q[b] += c;
        q2[b] += c * c;
    }
    for b in 0..bins {
        if count[b] > 0.0 {
            q[b] /= count[b];
            q2[b] /= count[b];
        }
    }
    (count, monomers, q, q2, sim.charges().iter().sum())
}

#[test]
fn md_size_distribution_sums_to_n_agg_and_n_and_equals_the_analysis_module() {
    use chargedgas::analysis::{AggregateRule, AnalysisParams};
    // The FMU's default aggregate rule (bound: few aggregates this early at this N), and the
    // distance rule at a cutoff of 1.5 d0 (many, in several bins): the arrays follow the rule
    // that N_agg follows.
    let bound = AnalysisParams::bound(278.0, 1.0);
    let distance = AnalysisParams {
        aggregate_rule: AggregateRule::Distance,
        cutoff: 1.5,
        ..bound
    };
    size_distribution_equals_the_analysis_module(bound, false);
    size_distribution_equals_the_analysis_module(distance, true);
}

fn size_distribution_equals_the_analysis_module(
    rule: chargedgas::analysis::AnalysisParams,
    expect_aggregates: bool,
) {
    use chargedgas::analysis::AggregateRule;
    let f = Fmu3::md_with(None, |f| {
        if rule.aggregate_rule == AggregateRule::Distance {
            let vr = md::Var::AggregateRuleParam as u32;
            assert_eq!(unsafe { fmi3SetInt64(f.c, &vr, 1, &2, 1) }, fmi3Status::OK);
            let cutoff = md::Var::ClusterCutoff as u32;
            assert_eq!(f.set_f64(&[cutoff], &[rule.cutoff]), fmi3Status::OK);
        }
    });
    let bins = md::DEFAULT_SIZE_BINS as usize;
    assert_eq!(
        f.get_u64(md::Var::SizeBinsParam as u32),
        (fmi3Status::OK, md::DEFAULT_SIZE_BINS)
    );
    let t_ref = f.get_f64(&[md::Var::TRef as u32]).1[0];
    let q_ref = f.get_f64(&[md::Var::QRef as u32]).1[0];
    // The lower edges: 2^b monomers, a calculated parameter known before the first step.
    let (s, edges) = f.get_f64_n(&[md::Var::SizeBinLowerMass as u32], bins);
    assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
    let want: Vec<f64> = (0..bins).map(|b| 2f64.powi(b as i32)).collect();
    assert_eq!(edges, want);
    let mut t = 0.0;
    let mut seen_aggregates = false;
    let mut sim = engine();
    for step in 0..3 {
        let h = 2.0 * t_ref;
        assert_eq!(f.do_step(t, h).0, fmi3Status::OK, "{}", f.last_message());
        t += h;
        let a = f.arrays(bins);
        let n_agg = f.get_i32(md::Var::NAgg as u32);
        let sum = |v: &[f64]| v.iter().sum::<f64>();
        assert_eq!(sum(&a[0]), f64::from(n_agg), "step {step}: aggregates");
        assert_eq!(sum(&a[1]), f64::from(ARRAY_N), "step {step}: monomers");
        seen_aggregates |= a[0][1..].iter().filter(|&&c| c > 0.0).count() >= 2;
        // The same numbers as the analysis module on the same state, bit for bit.
        sim.advance_to(2.0 * (step + 1) as f64).unwrap();
        let (count, monomers, q, q2, total_charge) = by_hand(&sim, rule, bins);
        assert_eq!(a[0], count, "step {step}");
        assert_eq!(a[1], monomers, "step {step}");
        assert_eq!(a[2], q, "step {step}");
        assert_eq!(a[3], q2, "step {step}");
        // SI: q_ref and q_ref² times the reduced values.
        for b in 0..bins {
            assert_eq!(a[4][b], q_ref * q[b]);
            assert_eq!(a[5][b], q2[b] * q_ref * q_ref);
        }
        // Per-bin charge sums give the total charge: 0 for the MD's charge exchange (each
        // contact moves +dq and -dq), to rounding.
        let per_bin: f64 = (0..bins).map(|b| a[0][b] * a[2][b]).sum();
        let scale: f64 = (0..bins).map(|b| a[0][b] * a[3][b].sqrt()).sum();
        assert!(scale > 0.0, "step {step}: the gas is charged");
        assert!(
            (per_bin - total_charge).abs() <= 1e-12 * scale,
            "{per_bin} vs {total_charge}"
        );
        assert!(total_charge.abs() <= 1e-12 * scale, "{total_charge}");
        // Empty bins read 0, never NaN.
        for (b, &c) in a[0].iter().enumerate() {
            if c == 0.0 {
                assert!(a[2..].iter().all(|v| v[b] == 0.0), "bin {b}");
            }
        }
        assert!(a.iter().flatten().all(|x| x.is_finite()));
        // Arrays, scalars and time in one call: nValues counts every element.
        let vrs = [
            md::Var::NStar as u32,
            md::Var::SizeBinCount as u32,
            TIME_VALUE_REFERENCE,
            md::Var::BoxLength as u32,
        ];
        let (s, mixed) = f.get_f64_n(&vrs, bins + 3);
        assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
        assert_eq!(mixed[1..=bins], a[0][..]);
        assert_eq!(mixed[bins + 1], t);
        let l_star = mixed[bins + 2] / chargedgas::units::DEFAULT_D0;
        let n_star = sum(&a[0]) / l_star.powi(3);
        assert!(
            (mixed[0] / n_star - 1.0).abs() < 1e-12,
            "{} vs {n_star}",
            mixed[0]
        );
    }
    assert!(
        seen_aggregates || !expect_aggregates,
        "aggregates in two bins or more"
    );
}

#[test]
fn md_bin_count_set_in_configuration_mode_sizes_the_arrays_and_is_part_of_the_state() {
    let wide = Fmu3::md_with_bins(None);
    let narrow = Fmu3::md_with_bins(Some(3));
    let size = md::Var::SizeBinsParam as u32;
    assert_eq!(narrow.get_u64(size), (fmi3Status::OK, 3));
    let t_ref = wide.get_f64(&[md::Var::TRef as u32]).1[0];
    for f in [&wide, &narrow] {
        assert_eq!(f.do_step(0.0, 20.0 * t_ref).0, fmi3Status::OK);
    }
    let (w, n) = (wide.arrays(16), narrow.arrays(3));
    assert!(n.iter().all(|v| v.len() == 3));
    // The last bin is open above: it holds everything of 4 monomers and more.
    assert_eq!(n[0][..2], w[0][..2]);
    assert_eq!(n[0][2], w[0][2..].iter().sum::<f64>());
    assert_eq!(n[1][2], w[1][2..].iter().sum::<f64>());
    // A mixed call checks every value reference before it reads any: an Int32 late in the
    // list is refused naming it, and no slot was written.
    let mixed = [
        md::Var::NStar as u32,
        md::Var::SizeBinCount as u32,
        md::Var::NAgg as u32,
    ];
    let (s, v) = narrow.get_f64_n(&mixed, 5);
    assert_eq!(s, fmi3Status::Error);
    let m = narrow.last_message();
    assert!(m.contains("N_agg") && m.contains("not Real"), "{m}");
    assert!(v.iter().all(|x| x.is_nan()), "{v:?}");
    // nValues must count every element: 16 for a 3-element array is refused, naming it.
    let count = md::Var::SizeBinCount as u32;
    for wrong in [1, 2, 16] {
        let (s, _) = narrow.get_f64_n(&[count], wrong);
        assert_eq!(s, fmi3Status::Error);
        let m = narrow.last_message();
        assert!(
            m.contains("nValues") && m.contains("size_bin_count has 3"),
            "{m}"
        );
    }
    // The bin count travels with the FMU state: a fresh instance (16 bins) takes 3 from it.
    let state = narrow.get_state();
    let bytes = narrow.serialize(state);
    let g = Fmu3::new(&md::DESCRIPTION);
    assert_eq!(
        g.get_u64(size).1,
        u64::MAX,
        "no reads before initialization"
    );
    let mut restored: fmi3FMUState = std::ptr::null_mut();
    let s = unsafe { fmi3DeserializeFMUState(g.c, bytes.as_ptr(), bytes.len(), &mut restored) };
    assert_eq!(s, fmi3Status::OK, "{}", g.last_message());
    assert_eq!(unsafe { fmi3SetFMUState(g.c, restored) }, fmi3Status::OK);
    assert_eq!(g.get_u64(size), (fmi3Status::OK, 3));
    assert_eq!(g.arrays(3), n);
    // Reset restores the default.
    assert_eq!(unsafe { fmi3Reset(narrow.c) }, fmi3Status::OK);
    assert_eq!(narrow.initialize(), fmi3Status::OK);
    assert_eq!(
        narrow.get_u64(size),
        (fmi3Status::OK, md::DEFAULT_SIZE_BINS)
    );
    let mut st = state;
    let mut rs = restored;
    unsafe {
        assert_eq!(fmi3FreeFMUState(narrow.c, &mut st), fmi3Status::OK);
        assert_eq!(fmi3FreeFMUState(g.c, &mut rs), fmi3Status::OK);
    }
}

#[test]
fn the_structural_parameter_is_refused_outside_configuration_mode_and_out_of_range() {
    let f = Fmu3::new(&md::DESCRIPTION);
    let size = md::Var::SizeBinsParam as u32;
    let last = |f: &Fmu3| f.last_message();
    // Instantiated, outside configuration mode.
    assert_eq!(f.set_u64(&[size], &[4]), fmi3Status::Error);
    assert!(last(&f).contains("size_bins") && last(&f).contains("configuration mode"));
    assert_eq!(unsafe { fmi3ExitConfigurationMode(f.c) }, fmi3Status::Error);
    assert_eq!(unsafe { fmi3EnterConfigurationMode(f.c) }, fmi3Status::OK);
    // Out of range: name, value and range; the value stays.
    for bad in [0, 65, u64::MAX] {
        assert_eq!(f.set_u64(&[size], &[bad]), fmi3Status::Error);
        let m = last(&f);
        assert!(
            m.contains(&format!("size_bins = {bad}")) && m.contains("1 <= size_bins <= 64"),
            "{m}"
        );
    }
    // Only structural parameters in configuration mode; no step, no initialization there.
    assert_eq!(
        f.set_i32(&[md::Var::N as u32], &[ARRAY_N]),
        fmi3Status::Error
    );
    assert!(
        last(&f).contains("only structural parameters"),
        "{}",
        last(&f)
    );
    assert_eq!(
        unsafe { fmi3EnterInitializationMode(f.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) },
        fmi3Status::Error
    );
    assert_eq!(f.set_u64(&[size], &[64]), fmi3Status::OK);
    assert_eq!(unsafe { fmi3ExitConfigurationMode(f.c) }, fmi3Status::OK);
    assert_eq!(f.set_i32(&[md::Var::N as u32], &[ARRAY_N]), fmi3Status::OK);
    // Initialization and step mode: refused; no reconfiguration mode (variability fixed).
    let s = unsafe { fmi3EnterInitializationMode(f.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) };
    assert_eq!(s, fmi3Status::OK);
    assert_eq!(f.set_u64(&[size], &[4]), fmi3Status::Error);
    assert!(last(&f).contains("initialization mode"), "{}", last(&f));
    assert_eq!(unsafe { fmi3ExitInitializationMode(f.c) }, fmi3Status::OK);
    assert_eq!(f.set_u64(&[size], &[4]), fmi3Status::Error);
    assert_eq!(
        unsafe { fmi3EnterConfigurationMode(f.c) },
        fmi3Status::Error
    );
    assert!(last(&f).contains("fixed"), "{}", last(&f));
    assert_eq!(f.get_u64(size), (fmi3Status::OK, 64));
    // It is a UInt64: Int32 access is refused, naming it.
    let mut x = 0i32;
    assert_eq!(
        unsafe { fmi3GetInt32(f.c, &size, 1, &mut x, 1) },
        fmi3Status::Error
    );
    assert!(last(&f).contains("size_bins"), "{}", last(&f));
    // The kinetic FMU has no structural parameter and no arrays.
    let k = Fmu3::new(&kinetic::DESCRIPTION);
    assert_eq!(
        unsafe { fmi3EnterConfigurationMode(k.c) },
        fmi3Status::Error
    );
    assert!(
        last(&k).contains("no structural parameters"),
        "{}",
        last(&k)
    );
    assert_eq!(k.set_u64(&[size], &[4]), fmi3Status::Error);
}

#[test]
fn fmi2_has_no_arrays_and_refuses_them_with_a_message() {
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("instantiate 2.0");
    assert_eq!(
        f.set_integer(&[md::Var::N as u32], &[ARRAY_N]),
        fmi2Status::OK
    );
    let size = md::Var::SizeBinsParam as u32;
    assert_eq!(f.set_integer(&[size], &[4]), fmi2Status::Error);
    assert!(
        f.last_message().contains("size_bins"),
        "{}",
        f.last_message()
    );
    assert_eq!(f.initialize(None), fmi2Status::OK);
    let (s, _) = f.get_real(&[md::Var::SizeBinCount as u32]);
    assert_eq!(s, fmi2Status::Error);
    let m = f.last_message();
    assert!(m.contains("size_bin_count") && m.contains("FMI 3.0"), "{m}");
}

/// An importer that calls into the instance from inside its intermediate update (forbidden by
/// the standard) gets fmi3Error with a logged message, and a fmi3FreeInstance there is ignored;
/// the running step goes on and ends as a step without the nested calls does.
#[test]
fn a_call_from_inside_the_intermediate_update_is_refused_and_the_step_goes_on() {
    let d = &md::DESCRIPTION;
    let h = 4.0 * d.default_experiment.step_size;
    let mut f = Fmu3::with_intermediate_update(d, false);
    let g = Fmu3::with_intermediate_update(d, false);
    small_md(&f, 0.0);
    small_md(&g, 0.0);
    f.env.reenter = Some(f.c);
    let (s, out) = f.do_step(0.0, h);
    assert_eq!(s, fmi3Status::OK, "{}", f.last_message());
    assert_eq!(f.env.nested, vec![fmi3Status::Error]);
    assert!(
        f.env.log.iter().any(|(s, m)| *s == fmi3Status::Error
            && m.contains("fmi3GetFloat64")
            && m.contains("another FMI call on this instance is running")
            && !m.contains("  ")),
        "{:?}",
        f.env.log
    );
    assert_eq!(g.do_step(0.0, h), (fmi3Status::OK, out));
    let vrs = [md::Var::TStar as u32, md::Var::NStar as u32];
    assert_eq!(f.get_f64(&vrs), g.get_f64(&vrs));
}
