//! Random call-sequence fuzzer of the FMI 2.0 and FMI 3.0 C entry points of both FMUs (issue 8),
//! co-simulation and, for the kinetic FMU, Model Exchange.
//!
//! Each case is a random sequence of calls (drawn from a seed) on one fresh instance of one API
//! (`fmi2`, `fmi2-me`, `fmi3`, `fmi3-me`), driven through the crate's own importers
//! ([`chargedgas::fmi::importer`], [`chargedgas::fmi::importer3`]), i.e. through the exported C
//! functions and their panic barriers. A shadow model of the FMI state machines (co-simulation:
//! step mode; Model Exchange: event mode ⇄ continuous-time mode) is the oracle: a call illegal in
//! the current phase or on the interface must be refused and change nothing; a step refused for
//! its arguments must leave phase and time as they were; a failed step must enter the error
//! phase; every Real output, state, derivative and nominal read with OK must be finite; a
//! refused fmi*SetContinuousStates leaves the states bit for bit, an accepted one holds exactly
//! what was set; an event update reports nothing to do; a bit-flipped or truncated serialized
//! state must be refused, an intact one accepted; a restored state brings back its phase and
//! time; the instance time (2.0: the last successful time, 3.0: the variable `time`) always
//! matches the shadow; no call may take longer than `CALL_LIMIT`, log an internal error (a
//! caught panic) or return Fatal. A violated property is a finding; its sequence is minimised
//! (greedy removal of calls while the finding persists) and printed as a reproducer.
//!
//! The parent runs batches of cases in child processes (this binary with `--child`), so an
//! abort or a crash ends one batch, not the run, and is reported with its seed.
//!
//! ```text
//! fuzz_fmi [--seconds S] [--seed N] [--batch K] [--fmu kinetic|md|both] [--api A|all]
//! fuzz_fmi --child --seed N --cases K --fmu kinetic|md --api A     (one batch, in-process)
//! fuzz_fmi --replay --seed N --fmu kinetic|md --api A              (one case, verbose)
//! A: fmi2 | fmi2-me | fmi3 | fmi3-me (Model Exchange: kinetic only); default all, each FMU
//! with each API it offers, batches in turn.
//! fuzz_fmi --canary …       (adds a false property, "no step or set time moves the time", to
//!                            show findings are caught and minimised)
//! ```
//! The last line of a run is `TOTAL cases=… calls=… corrupted_states=… findings=…
//! crashed_batches=…`; the exit status is 0 exactly when there were no findings and no crashes.

use chargedgas::fmi::c_types::{fmi2Status, fmi3Status};
use chargedgas::fmi::description::{Causality, Kind, ModelDescription};
use chargedgas::fmi::importer::{Importer, State};
use chargedgas::fmi::importer3::{Importer3, State3};
use chargedgas::fmus::{kinetic, md, FMU_TYPES};
use std::ffi::c_void;
use std::process::Command;
use std::time::{Duration, Instant};

/// Longest any single call may take before it counts as a finding (an unbounded call).
const CALL_LIMIT: Duration = Duration::from_secs(20);

/// SplitMix64: small, seedable, good enough for test generation.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len())]
    }
    fn chance(&mut self, percent: u64) -> bool {
        self.next() % 100 < percent
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Fmu {
    Kinetic,
    Md,
}

impl Fmu {
    fn description(self) -> &'static ModelDescription {
        match self {
            Fmu::Kinetic => &kinetic::DESCRIPTION,
            Fmu::Md => &md::DESCRIPTION,
        }
    }
    fn name(self) -> &'static str {
        match self {
            Fmu::Kinetic => "kinetic",
            Fmu::Md => "md",
        }
    }
    fn parse(s: &str) -> Option<Fmu> {
        match s {
            "kinetic" => Some(Fmu::Kinetic),
            "md" => Some(Fmu::Md),
            _ => None,
        }
    }
    /// Communication step sizes to try: ordinary ones, and the hostile ones of issue 8.
    fn step_sizes(self) -> &'static [f64] {
        match self {
            Fmu::Kinetic => &[
                0.0478,
                0.0478,
                0.478,
                4.78,
                1e-3,
                1e-310,
                1e300,
                1e30,
                0.0,
                -1.0,
                f64::NAN,
                f64::INFINITY,
            ],
            Fmu::Md => &[
                1e-4,
                1e-3,
                1e-3,
                4.78e-3,
                1e-310,
                1e30,
                1e6,
                0.0,
                -1.0,
                f64::NAN,
            ],
        }
    }
}

/// The C API a case drives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Api {
    Fmi2,
    Fmi2Me,
    Fmi3,
    Fmi3Me,
}

impl Api {
    const ALL: [Api; 4] = [Api::Fmi2, Api::Fmi2Me, Api::Fmi3, Api::Fmi3Me];
    fn name(self) -> &'static str {
        match self {
            Api::Fmi2 => "fmi2",
            Api::Fmi2Me => "fmi2-me",
            Api::Fmi3 => "fmi3",
            Api::Fmi3Me => "fmi3-me",
        }
    }
    fn parse(s: &str) -> Option<Api> {
        Api::ALL.into_iter().find(|a| a.name() == s)
    }
    fn model_exchange(self) -> bool {
        matches!(self, Api::Fmi2Me | Api::Fmi3Me)
    }
    /// Whether `fmu` offers this API (Model Exchange: the kinetic FMU only).
    fn offered_by(self, fmu: Fmu) -> bool {
        !self.model_exchange() || fmu.description().model_exchange
    }
}

/// An FMI 3.0 status as the FMI 2.0 status of the same number (3.0 has no Pending).
fn status2(s: fmi3Status) -> fmi2Status {
    match s {
        fmi3Status::OK => fmi2Status::OK,
        fmi3Status::Warning => fmi2Status::Warning,
        fmi3Status::Discard => fmi2Status::Discard,
        fmi3Status::Error => fmi2Status::Error,
        fmi3Status::Fatal => fmi2Status::Fatal,
    }
}

/// An FMU state handed out by either API (both are an opaque pointer).
struct Handle(*mut c_void);

/// One instance under test, behind the API of its case; every call returns the 2.0 status of
/// the same meaning.
enum Driver {
    V2(Importer),
    /// FMI 3.0 folds fmi2SetupExperiment into fmi3EnterInitializationMode: `pending` holds the
    /// start and stop time of the last `Setup` op for the next enter.
    V3 {
        f: Importer3,
        pending: (f64, Option<f64>),
    },
}

impl Driver {
    fn new(fmu: Fmu, api: Api) -> Option<Driver> {
        let guid = fmu.description().guid;
        Some(match api {
            Api::Fmi2 => Driver::V2(Importer::new(&FMU_TYPES, guid)?),
            Api::Fmi2Me => Driver::V2(Importer::model_exchange(&FMU_TYPES, guid)?),
            Api::Fmi3 => Driver::V3 {
                f: Importer3::co_simulation(&FMU_TYPES, guid)?,
                pending: (0.0, None),
            },
            Api::Fmi3Me => Driver::V3 {
                f: Importer3::model_exchange(&FMU_TYPES, guid)?,
                pending: (0.0, None),
            },
        })
    }
    fn last_message(&self) -> String {
        match self {
            Driver::V2(f) => f.last_message(),
            Driver::V3 { f, .. } => f.last_message(),
        }
    }
    /// A logged internal error (a caught panic) or Fatal status, if any.
    fn internal_error(&self) -> Option<String> {
        let bad = |status_fatal: bool, text: &str| status_fatal || text.contains("internal error");
        match self {
            Driver::V2(f) => f
                .messages()
                .iter()
                .find(|m| bad(m.0 == fmi2Status::Fatal, &m.2))
                .map(|m| format!("{m:?}")),
            Driver::V3 { f, .. } => f
                .messages()
                .iter()
                .find(|m| bad(m.0 == fmi3Status::Fatal, &m.2))
                .map(|m| format!("{m:?}")),
        }
    }
    /// fmi2SetupExperiment; 3.0: only recorded for the next enter (`None`, no call).
    fn setup(&mut self, start: f64, stop: Option<f64>) -> Option<fmi2Status> {
        match self {
            Driver::V2(f) => Some(f.setup_experiment(start, stop)),
            Driver::V3 { pending, .. } => {
                *pending = (start, stop);
                None
            }
        }
    }
    fn enter_init(&self) -> fmi2Status {
        match self {
            Driver::V2(f) => f.enter_initialization_mode(),
            Driver::V3 { f, pending } => status2(f.enter_initialization_mode(pending.0, pending.1)),
        }
    }
    fn exit_init(&self) -> fmi2Status {
        match self {
            Driver::V2(f) => f.exit_initialization_mode(),
            Driver::V3 { f, .. } => status2(f.exit_initialization_mode()),
        }
    }
    fn terminate(&self) -> fmi2Status {
        match self {
            Driver::V2(f) => f.terminate(),
            Driver::V3 { f, .. } => status2(f.terminate()),
        }
    }
    fn reset(&self) -> fmi2Status {
        match self {
            Driver::V2(f) => f.reset(),
            Driver::V3 { f, .. } => status2(f.reset()),
        }
    }
    fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        match self {
            Driver::V2(f) => f.do_step(t, h),
            Driver::V3 { f, .. } => status2(f.do_step(t, h).0),
        }
    }
    /// The instance time: 2.0 fmi2GetRealStatus(fmi2LastSuccessfulTime), 3.0 the variable
    /// `time`.
    fn time(&self) -> (fmi2Status, f64) {
        match self {
            Driver::V2(f) => f.last_successful_time(),
            Driver::V3 { f, .. } => {
                let (s, t) = f.time();
                (status2(s), t)
            }
        }
    }
    fn set_real(&self, vrs: &[u32], xs: &[f64]) -> fmi2Status {
        match self {
            Driver::V2(f) => f.set_real(vrs, xs),
            Driver::V3 { f, .. } => status2(f.set_float64(vrs, xs)),
        }
    }
    /// 3.0: an enumeration through fmi3SetInt64, an Integer through fmi3SetInt32.
    fn set_integer(&self, vr: u32, x: i32, enumeration: bool) -> fmi2Status {
        match self {
            Driver::V2(f) => f.set_integer(&[vr], &[x]),
            Driver::V3 { f, .. } if enumeration => status2(f.set_int64(&[vr], &[i64::from(x)])),
            Driver::V3 { f, .. } => status2(f.set_int32(&[vr], &[x])),
        }
    }
    fn set_boolean(&self, vr: u32, x: bool) -> fmi2Status {
        match self {
            Driver::V2(f) => f.set_boolean(&[vr], &[x]),
            Driver::V3 { f, .. } => status2(f.set_boolean(&[vr], &[x])),
        }
    }
    fn get_real(&self, vrs: &[u32]) -> (fmi2Status, Vec<f64>) {
        match self {
            Driver::V2(f) => f.get_real(vrs),
            Driver::V3 { f, .. } => {
                let (s, x) = f.get_float64(vrs);
                (status2(s), x)
            }
        }
    }
    /// 3.0: fmi3GetInt64 when every vr is an enumeration, fmi3GetInt32 otherwise.
    fn get_integer(&self, vrs: &[u32], enumerations: bool) -> fmi2Status {
        match self {
            Driver::V2(f) => f.get_integer(vrs).0,
            Driver::V3 { f, .. } if enumerations => status2(f.get_int64(vrs).0),
            Driver::V3 { f, .. } => status2(f.get_int32(vrs).0),
        }
    }
    fn set_time(&self, t: f64) -> fmi2Status {
        match self {
            Driver::V2(f) => f.set_time(t),
            Driver::V3 { f, .. } => status2(f.set_time(t)),
        }
    }
    fn set_states(&self, x: &[f64]) -> fmi2Status {
        match self {
            Driver::V2(f) => f.set_continuous_states(x),
            Driver::V3 { f, .. } => status2(f.set_continuous_states(x)),
        }
    }
    /// One of the Model Exchange array reads with `n` slots.
    fn read_array(&self, what: ArrayRead, n: usize) -> (fmi2Status, Vec<f64>) {
        match (self, what) {
            (Driver::V2(f), ArrayRead::States) => f.get_continuous_states(n),
            (Driver::V2(f), ArrayRead::Derivatives) => f.get_derivatives(n),
            (Driver::V2(f), ArrayRead::Nominals) => f.get_nominals(n),
            (Driver::V2(f), ArrayRead::EventIndicators) => f.get_event_indicators(n),
            (Driver::V3 { f, .. }, what) => {
                let (s, x) = match what {
                    ArrayRead::States => f.get_continuous_states(n),
                    ArrayRead::Derivatives => f.get_derivatives(n),
                    ArrayRead::Nominals => f.get_nominals(n),
                    ArrayRead::EventIndicators => f.get_event_indicators(n),
                };
                (status2(s), x)
            }
        }
    }
    fn enter_event_mode(&self) -> fmi2Status {
        match self {
            Driver::V2(f) => f.enter_event_mode(),
            Driver::V3 { f, .. } => status2(f.enter_event_mode()),
        }
    }
    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates: (status, whether any flag is set).
    fn update_discrete_states(&self) -> (fmi2Status, bool) {
        match self {
            Driver::V2(f) => {
                let (s, i) = f.new_discrete_states();
                let any = i.new_discrete_states_needed != 0
                    || i.terminate_simulation != 0
                    || i.nominals_of_continuous_states_changed != 0
                    || i.values_of_continuous_states_changed != 0
                    || i.next_event_time_defined != 0;
                (s, any)
            }
            Driver::V3 { f, .. } => {
                let (s, u) = f.update_discrete_states();
                let any = u.discrete_states_need_update
                    || u.terminate_simulation
                    || u.nominals_of_continuous_states_changed
                    || u.values_of_continuous_states_changed
                    || u.next_event_time_defined;
                (status2(s), any)
            }
        }
    }
    fn enter_continuous_time_mode(&self) -> fmi2Status {
        match self {
            Driver::V2(f) => f.enter_continuous_time_mode(),
            Driver::V3 { f, .. } => status2(f.enter_continuous_time_mode()),
        }
    }
    fn completed_integrator_step(&self) -> (fmi2Status, bool, bool) {
        match self {
            Driver::V2(f) => f.completed_integrator_step(),
            Driver::V3 { f, .. } => {
                let (s, e, t) = f.completed_integrator_step();
                (status2(s), e, t)
            }
        }
    }
    /// fmi3GetNumberOfContinuousStates (3.0 only; `None` for 2.0).
    fn number_of_states(&self) -> Option<(fmi2Status, usize)> {
        match self {
            Driver::V2(_) => None,
            Driver::V3 { f, .. } => {
                let (s, n) = f.number_of_continuous_states();
                Some((status2(s), n))
            }
        }
    }
    fn get_state(&self) -> (fmi2Status, Handle) {
        match self {
            Driver::V2(f) => {
                let (s, st) = f.get_state();
                (s, Handle(st.0))
            }
            Driver::V3 { f, .. } => {
                let (s, st) = f.get_state();
                (status2(s), Handle(st.0))
            }
        }
    }
    fn set_state(&self, h: &Handle) -> fmi2Status {
        match self {
            Driver::V2(f) => f.set_state(&State(h.0)),
            Driver::V3 { f, .. } => status2(f.set_state(&State3(h.0))),
        }
    }
    fn free_state(&self, h: Handle) -> fmi2Status {
        match self {
            Driver::V2(f) => f.free_state(State(h.0)),
            Driver::V3 { f, .. } => status2(f.free_state(State3(h.0))),
        }
    }
    fn serialize(&self, h: &Handle) -> (fmi2Status, Vec<u8>) {
        match self {
            Driver::V2(f) => f.serialize(&State(h.0)),
            Driver::V3 { f, .. } => {
                let (s, b) = f.serialize(&State3(h.0));
                (status2(s), b)
            }
        }
    }
    fn deserialize(&self, bytes: &[u8]) -> (fmi2Status, Handle) {
        match self {
            Driver::V2(f) => {
                let (s, st) = f.deserialize(bytes);
                (s, Handle(st.0))
            }
            Driver::V3 { f, .. } => {
                let (s, st) = f.deserialize(bytes);
                (status2(s), Handle(st.0))
            }
        }
    }
}

/// The Model Exchange reads of a state-sized (or indicator-sized) array.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ArrayRead {
    States,
    Derivatives,
    Nominals,
    EventIndicators,
}

/// One call of a sequence (indices into the instance's list of states are taken modulo its
/// length, so a sequence stays meaningful when calls are removed from it).
#[derive(Clone, Debug)]
enum Op {
    Setup {
        start: f64,
        stop: Option<f64>,
    },
    EnterInit,
    ExitInit,
    SetReal(Vec<(u32, f64)>),
    SetInteger(u32, i32),
    SetBoolean(u32, bool),
    GetReal(Vec<u32>),
    GetInteger(Vec<u32>),
    /// A step from the current time (or off it by `offset`) by h.
    DoStep {
        h: f64,
        offset: f64,
    },
    Terminate,
    Reset,
    GetState,
    SetState(usize),
    FreeState(usize),
    /// Serialize state i and deserialize it back (intact).
    RoundTrip(usize),
    /// Serialize state i, flip `flips` random bits (positions from `seed`) or truncate.
    Corrupt {
        state: usize,
        seed: u64,
        truncate: bool,
    },
    // Model Exchange (refused by a co-simulation instance).
    SetTime(f64),
    /// Sets state j to (the current state j mod 4) × factor j, for as many states as factors
    /// (a count other than 4 must be refused).
    SetStates(Vec<f64>),
    /// A read of an array with this many slots.
    Read(ArrayRead, usize),
    EnterEventMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    /// fmi3GetNumberOfContinuousStates (no call in 2.0).
    NumberOfStates,
}

/// A Model Exchange call: mostly along the legal path with plausible values, the rest hostile.
fn model_exchange_op(rng: &mut Rng) -> Op {
    match rng.below(100) {
        0..=14 => Op::SetTime(rng.pick(&[
            0.0,
            1e-3,
            0.01,
            0.1,
            0.478,
            4.78,
            47.8,
            1.5,
            -1.0,
            f64::NAN,
            f64::INFINITY,
            1e300,
            1e-310,
        ])),
        15..=34 => {
            let n = rng.pick(&[4, 4, 4, 4, 4, 3, 5, 0]);
            let factors = (0..n)
                .map(|_| {
                    if rng.chance(75) {
                        rng.pick(&[1.0, 1.0, 0.999, 1.001, 0.99, 0.9, 0.5, 1.1, 1.0 + 1.5e-8])
                    } else {
                        rng.pick(&[0.0, -1.0, -0.0, f64::NAN, f64::INFINITY, 2.0, 1e300, 1e-300])
                    }
                })
                .collect();
            Op::SetStates(factors)
        }
        35..=64 => {
            let what = rng.pick(&[
                ArrayRead::Derivatives,
                ArrayRead::Derivatives,
                ArrayRead::States,
                ArrayRead::Nominals,
                ArrayRead::EventIndicators,
            ]);
            let n = if what == ArrayRead::EventIndicators {
                rng.pick(&[0, 0, 1])
            } else {
                rng.pick(&[4, 4, 4, 0, 3, 5])
            };
            Op::Read(what, n)
        }
        65..=74 => Op::EnterEventMode,
        75..=82 => Op::UpdateDiscreteStates,
        83..=91 => Op::EnterContinuousTimeMode,
        92..=97 => Op::CompletedIntegratorStep,
        _ => Op::NumberOfStates,
    }
}

/// A value to set a Real parameter to: ordinary, on its bounds, just outside, hostile.
fn real_value(rng: &mut Rng, fmu: Fmu, var: &chargedgas::fmi::Variable) -> f64 {
    let Kind::Real { start, bounds, .. } = var.kind else {
        return 0.0;
    };
    let start = start.unwrap_or(1.0);
    // Keep MD work per step small: no tiny explicit time steps, no extreme stiffness.
    if fmu == Fmu::Md && (var.name == "dt_star" || var.name == "E") {
        return rng.pick(&[start, start, 0.0, 1e-7, -1.0, 1e-3, 5e-3, 1.0, 1e3]);
    }
    // …and no extreme scales, which turn a millisecond into millions of MD steps (valid, and
    // refused only past the cap: the cap's own tests are in tests/fmi_hardening.rs).
    if fmu == Fmu::Md && ["d0", "v_ref", "T0_star", "m0"].contains(&var.name) {
        return rng.pick(&[start, start * 0.5, start * 2.0, 0.0, -1.0, f64::NAN, 1e300]);
    }
    // MD inputs (docs/coupling.md, "MD FMU"): mostly values the engine takes at the default
    // scales (t_ref = 4.78 ms), so that driven steps run; the bounds and hostile values below
    // in the rest (the engine's range at these scales is narrower than the XML's: refused in
    // step mode naming the input).
    if fmu == Fmu::Md && var.causality == Causality::Input && rng.chance(60) {
        return match var.name {
            "heating" => rng.pick(&[0.0, 1.0, 100.0, 1e4, 1e9]),
            "charge_relaxation" => rng.pick(&[0.0, 1.0, 50.0, 1e3, 1e5]),
            "dilution" => rng.pick(&[0.0, -200.0, -20.0, 20.0, 200.0, 5e3]),
            _ => rng.pick(&[0.0, 1e6, 1e9, 1e11, 1e15]),
        };
    }
    match rng.below(10) {
        0..=2 => start * rng.pick(&[0.5, 1.0, 2.0, 10.0, 0.1]),
        3 => bounds.min.unwrap_or(-1.0),
        4 => bounds.max.unwrap_or(1e300),
        5 => bounds.min.map_or(-1.0, |m| m - m.abs().max(1e-300) * 1e-6),
        6 => bounds.max.map_or(1e300, |m| m * (1.0 + 1e-6)),
        _ => rng.pick(&[
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            1e300,
            -1e300,
            1e-310,
            1e-300,
            0.0,
            -0.0,
            -1.0,
        ]),
    }
}

fn integer_value(rng: &mut Rng, fmu: Fmu, name: &str) -> i32 {
    match (fmu, name) {
        // Small systems only: the fuzzer tests the contract, not the MD's speed.
        (Fmu::Md, "N") => rng.pick(&[2, 3, 4, 8, 1, 0, -1, i32::MIN]),
        (Fmu::Md, "threads") => rng.pick(&[1, 1, 2, 0, -3, 5000]),
        _ => rng.pick(&[0, 1, 2, 3, 4, -1, 10, 1000, i32::MAX, i32::MIN]),
    }
}

fn generate(fmu: Fmu, api: Api, seed: u64) -> Vec<Op> {
    let mut rng = Rng(seed ^ 0x005e_ed0f_f00d);
    let d = fmu.description();
    let n_vars = d.variables.len() as u32;
    let params: Vec<u32> = (0..n_vars)
        .filter(|&vr| d.variables[vr as usize].is_settable())
        .collect();
    let by_kind = |k: fn(&Kind) -> bool| -> Vec<u32> {
        params
            .iter()
            .copied()
            .filter(|&vr| k(&d.variables[vr as usize].kind))
            .collect()
    };
    let reals = by_kind(|k| matches!(k, Kind::Real { .. }));
    let ints = by_kind(|k| matches!(k, Kind::Integer { .. } | Kind::Enumeration { .. }));
    let bools = by_kind(|k| matches!(k, Kind::Boolean { .. }));
    let len = 8 + rng.below(30);
    let mut ops = Vec::with_capacity(len + 4);
    if fmu == Fmu::Md {
        // Start small: N = 4, no Coulomb in half of the cases.
        if let Some(vr) = d.value_reference("N") {
            ops.push(Op::SetInteger(vr, 4));
        }
        if rng.chance(50) {
            if let Some(vr) = d.value_reference("K") {
                ops.push(Op::SetReal(vec![(vr, 0.0)]));
            }
        }
    }
    // Most sequences start along the legal path, so the deeper phases are reached.
    if rng.chance(85) {
        ops.push(Op::Setup {
            start: rng.pick(&[0.0, 0.0, 1.5, -2.0]),
            stop: rng.pick(&[None, None, Some(100.0), Some(0.01)]),
        });
        ops.push(Op::EnterInit);
        if rng.chance(80) {
            ops.push(Op::ExitInit);
            // Model Exchange: the initial event update, then continuous time.
            if api.model_exchange() && rng.chance(80) {
                ops.push(Op::UpdateDiscreteStates);
                ops.push(Op::EnterContinuousTimeMode);
            }
        }
    }
    let any_vr = |rng: &mut Rng| -> u32 {
        if rng.chance(5) {
            rng.pick(&[n_vars, n_vars + 7, 9999, u32::MAX])
        } else {
            rng.below(n_vars as usize) as u32
        }
    };
    for _ in 0..len {
        // Model Exchange calls: often in a Model Exchange case, now and then in the others
        // (where they must be refused).
        let me_share = if api.model_exchange() { 50 } else { 4 };
        if rng.chance(me_share) {
            ops.push(model_exchange_op(&mut rng));
            continue;
        }
        let op = match rng.below(100) {
            0..=11 => {
                let k = 1 + rng.below(3);
                let mut set = Vec::with_capacity(k);
                for _ in 0..k {
                    let vr = if rng.chance(5) {
                        any_vr(&mut rng)
                    } else {
                        rng.pick(&reals)
                    };
                    let x = match d.variables.get(vr as usize) {
                        Some(v) => real_value(&mut rng, fmu, v),
                        None => 1.0,
                    };
                    set.push((vr, x));
                }
                // Sometimes the same value reference twice (issue 8: vr = [7, 7]).
                if rng.chance(20) {
                    if let Some(&(vr, _)) = set.first() {
                        let x = d
                            .variables
                            .get(vr as usize)
                            .map_or(1.0, |v| real_value(&mut rng, fmu, v));
                        set.push((vr, x));
                    }
                }
                Op::SetReal(set)
            }
            12..=16 if !ints.is_empty() => {
                let vr = rng.pick(&ints);
                Op::SetInteger(
                    vr,
                    integer_value(&mut rng, fmu, d.variables[vr as usize].name),
                )
            }
            17..=18 if !bools.is_empty() => Op::SetBoolean(rng.pick(&bools), rng.chance(50)),
            19..=30 => {
                let k = 1 + rng.below(4);
                Op::GetReal((0..k).map(|_| any_vr(&mut rng)).collect())
            }
            31..=34 => {
                let k = 1 + rng.below(3);
                Op::GetInteger((0..k).map(|_| any_vr(&mut rng)).collect())
            }
            35..=57 => Op::DoStep {
                h: rng.pick(fmu.step_sizes()),
                offset: if rng.chance(8) {
                    rng.pick(&[1.0, -1e-3, 1e-12, f64::NAN])
                } else {
                    0.0
                },
            },
            58..=60 => Op::Terminate,
            61..=63 => Op::Reset,
            64..=69 => Op::GetState,
            70..=74 => Op::SetState(rng.below(4)),
            75..=77 => Op::FreeState(rng.below(4)),
            78..=82 => Op::RoundTrip(rng.below(4)),
            83..=92 => Op::Corrupt {
                state: rng.below(4),
                seed: rng.next(),
                truncate: rng.chance(20),
            },
            93..=95 => Op::EnterInit,
            96..=97 => Op::ExitInit,
            _ => Op::Setup {
                start: rng.pick(&[0.0, 1.0, f64::NAN]),
                stop: rng.pick(&[None, Some(-1.0), Some(10.0)]),
            },
        };
        ops.push(op);
    }
    ops
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialization,
    StepMode,
    Terminated,
    Error,
    /// Model Exchange.
    EventMode,
    ContinuousTimeMode,
}

/// What the shadow expects of the instance.
#[derive(Clone, Copy, Debug)]
struct Shadow {
    phase: Phase,
    start: f64,
    stop: Option<f64>,
    time: f64,
}

impl Shadow {
    fn fresh() -> Self {
        Shadow {
            phase: Phase::Instantiated,
            start: 0.0,
            stop: None,
            time: 0.0,
        }
    }
}

/// Totals of a run.
#[derive(Default, Debug, Clone, Copy)]
struct Totals {
    cases: u64,
    calls: u64,
    corrupted: u64,
    findings: u64,
}

/// Runs one case; `Err` is the first violated property. `canary` adds a false property ("no
/// step or fmi*SetTime ever moves the time") so that a run can show that findings are caught, minimised
/// and reported.
fn run_case(
    fmu: Fmu,
    api: Api,
    ops: &[Op],
    totals: &mut Totals,
    verbose: bool,
    canary: bool,
) -> Result<(), String> {
    let mut f = Driver::new(fmu, api).ok_or("the instantiation returned null")?;
    let mut shadow = Shadow::fresh();
    // States handed out, each with the shadow at the time it was taken.
    let mut states: Vec<(Handle, Shadow)> = Vec::new();
    let mut result = Ok(());
    for (i, op) in ops.iter().enumerate() {
        totals.calls += 1;
        let before = shadow;
        let t0 = Instant::now();
        let outcome = step(&mut f, fmu, api, op, &mut shadow, &mut states, totals);
        let took = t0.elapsed();
        if verbose {
            println!(
                "#{i} {op:?} -> {:?} [{:?}] {:?}",
                outcome,
                took,
                f.last_message()
            );
        }
        let fail = |why: String| {
            Err(format!(
                "call #{i} {op:?}: {why} (shadow before: {before:?})"
            ))
        };
        if let Err(why) = outcome {
            result = fail(why);
            break;
        }
        if canary && matches!(op, Op::DoStep { .. } | Op::SetTime(_)) && shadow.time != before.time
        {
            result = fail("canary: a step or a set time moved the time".into());
            break;
        }
        if took > CALL_LIMIT {
            result = fail(format!("took {took:?}"));
            break;
        }
        if let Some(m) = f.internal_error() {
            result = fail(format!("logged {m}"));
            break;
        }
        let (s, t) = f.time();
        if s == fmi2Status::OK && t != shadow.time {
            result = fail(format!(
                "last successful time {t} but the shadow says {}",
                shadow.time
            ));
            break;
        }
    }
    for (s, _) in states {
        f.free_state(s);
    }
    result
}

fn allowed(phase: Phase, phases: &[Phase]) -> bool {
    phases.contains(&phase)
}

/// Performs one call and checks it against the shadow (which it updates).
fn step(
    f: &mut Driver,
    fmu: Fmu,
    api: Api,
    op: &Op,
    sh: &mut Shadow,
    states: &mut Vec<(Handle, Shadow)>,
    totals: &mut Totals,
) -> Result<(), String> {
    use Phase::*;
    let ok = fmi2Status::OK;
    let d = fmu.description();
    let expect_refused = |s: fmi2Status, what: &str| {
        if s == ok {
            Err(format!("{what} was accepted"))
        } else if s == fmi2Status::Fatal || s == fmi2Status::Pending {
            Err(format!("{what} returned {s:?}"))
        } else {
            Ok(())
        }
    };
    match op {
        Op::Setup { start, stop } => {
            // 3.0: no call, the times go with the next fmi3EnterInitializationMode.
            let Some(s) = f.setup(*start, *stop) else {
                return Ok(());
            };
            let legal = sh.phase == Instantiated && setup_is_legal(*start, *stop);
            if legal {
                if s != ok {
                    return Err(format!("a legal setup was refused: {}", f.last_message()));
                }
                sh.start = *start;
                sh.time = *start;
                sh.stop = *stop;
            } else {
                expect_refused(s, "an illegal fmi2SetupExperiment")?;
            }
        }
        Op::EnterInit => {
            let s = f.enter_init();
            // 3.0 sets up the experiment here: an illegal start or stop is refused.
            let pending = match f {
                Driver::V3 { pending, .. } => Some(*pending),
                Driver::V2(_) => None,
            };
            if sh.phase == Instantiated && pending.is_some_and(|(a, b)| !setup_is_legal(a, b)) {
                expect_refused(
                    s,
                    "fmi3EnterInitializationMode with an illegal start or stop",
                )?;
            } else if sh.phase == Instantiated {
                if s != ok {
                    return Err(format!("refused: {}", f.last_message()));
                }
                if let Some((start, stop)) = pending {
                    sh.start = start;
                    sh.time = start;
                    sh.stop = stop;
                }
                sh.phase = Initialization;
            } else {
                expect_refused(s, "fmi2EnterInitializationMode out of phase")?;
            }
        }
        Op::ExitInit => {
            let s = f.exit_init();
            if sh.phase == Initialization {
                // Building the model may fail (e.g. no start state at phi = 0.5): then the
                // instance stays in initialization mode.
                if s == ok {
                    sh.phase = if api.model_exchange() {
                        EventMode
                    } else {
                        StepMode
                    };
                }
            } else {
                expect_refused(s, "fmi2ExitInitializationMode out of phase")?;
            }
        }
        Op::SetReal(set) => {
            let (vrs, xs): (Vec<u32>, Vec<f64>) = set.iter().copied().unzip();
            let s = f.set_real(&vrs, &xs);
            let per_value_ok = set
                .iter()
                .all(|&(vr, x)| match d.variables.get(vr as usize) {
                    Some(v) => match v.kind {
                        Kind::Real { bounds, .. } => {
                            v.is_settable() && x.is_finite() && bounds.contains(x)
                        }
                        _ => false,
                    },
                    None => false,
                });
            // Inputs may also be set while running (step mode); parameters only before.
            let all_inputs = set.iter().all(|&(vr, _)| {
                d.variables
                    .get(vr as usize)
                    .is_some_and(|v| v.causality == Causality::Input)
            });
            let running = allowed(sh.phase, &[StepMode, EventMode, ContinuousTimeMode]);
            let phase_ok =
                allowed(sh.phase, &[Instantiated, Initialization]) || (all_inputs && running);
            if !phase_ok || !per_value_ok {
                expect_refused(s, "an out-of-phase or out-of-range fmi2SetReal")?;
            } else if running && s != ok {
                // The MD engine bounds its inputs more narrowly than the XML at the instance's
                // scales (and refuses a compression or source above phi = 0.3): a refusal must
                // then name the input and what is valid.
                let m = f.last_message();
                let named = set.iter().any(|&(vr, _)| {
                    d.variables
                        .get(vr as usize)
                        .is_some_and(|v| m.contains(&format!("input {} =", v.name)))
                });
                if !(fmu == Fmu::Md && named && m.contains("valid")) {
                    return Err(format!("a valid input set in step mode was refused: {m}"));
                }
            }
        }
        Op::SetInteger(vr, x) => {
            let enumeration = d
                .variables
                .get(*vr as usize)
                .is_some_and(|v| matches!(v.kind, Kind::Enumeration { .. }));
            let s = f.set_integer(*vr, *x, enumeration);
            if !allowed(sh.phase, &[Instantiated, Initialization]) {
                expect_refused(s, "an out-of-phase fmi2SetInteger")?;
            }
        }
        Op::SetBoolean(vr, x) => {
            let s = f.set_boolean(*vr, *x);
            if !allowed(sh.phase, &[Instantiated, Initialization]) {
                expect_refused(s, "an out-of-phase fmi2SetBoolean")?;
            }
        }
        Op::GetReal(vrs) => {
            let (s, xs) = f.get_real(vrs);
            let known = vrs.iter().all(|&vr| {
                d.variables
                    .get(vr as usize)
                    .is_some_and(|v| matches!(v.kind, Kind::Real { .. }))
            });
            if sh.phase == Instantiated || !known {
                expect_refused(s, "an out-of-phase or unknown fmi2GetReal")?;
            } else if s == ok {
                if let Some((vr, x)) = vrs.iter().zip(&xs).find(|(_, x)| !x.is_finite()) {
                    return Err(format!("fmi2GetReal returned {x} for vr {vr} with fmi2OK"));
                }
            }
        }
        Op::GetInteger(vrs) => {
            let kind_of = |vr: u32| d.variables.get(vr as usize).map(|v| v.kind);
            let all =
                |k: fn(&Kind) -> bool| vrs.iter().all(|&vr| kind_of(vr).is_some_and(|x| k(&x)));
            let enumerations = all(|k| matches!(k, Kind::Enumeration { .. }));
            let s = f.get_integer(vrs, enumerations);
            // 3.0 reads Integer as Int32 and enumerations as Int64, never mixed.
            let known = match f {
                Driver::V2(_) => {
                    all(|k| matches!(k, Kind::Integer { .. } | Kind::Enumeration { .. }))
                }
                Driver::V3 { .. } => enumerations || all(|k| matches!(k, Kind::Integer { .. })),
            };
            if sh.phase == Instantiated || !known {
                expect_refused(s, "an out-of-phase or unknown fmi2GetInteger")?;
            }
        }
        Op::DoStep { h, offset } => {
            let t = sh.time + offset;
            let s = f.do_step(t, *h);
            if sh.phase != StepMode {
                return expect_refused(s, "fmi2DoStep out of step mode");
            }
            let bad_args = !(h.is_finite() && *h > 0.0) || *offset != 0.0;
            let tolerated = offset.abs() < 1e-9 * sh.time.abs().max(*h);
            if bad_args && s == ok && !tolerated {
                return Err("a step with a bad argument was accepted".into());
            }
            if s == ok {
                sh.time = t + h;
            } else if f.last_message().contains("error phase") {
                if bad_args {
                    return Err(format!(
                        "a bad argument put the instance into the error phase: {}",
                        f.last_message()
                    ));
                }
                sh.phase = Error;
            }
            // Otherwise refused as an argument: phase and time as they were (checked after
            // every call through the last successful time, and by the next calls).
        }
        Op::Terminate => {
            let s = f.terminate();
            if allowed(sh.phase, &[StepMode, EventMode, ContinuousTimeMode, Error]) {
                if s != ok {
                    return Err(format!("refused: {}", f.last_message()));
                }
                sh.phase = Terminated;
            } else {
                expect_refused(s, "fmi2Terminate out of phase")?;
            }
        }
        Op::Reset => {
            if f.reset() != ok {
                return Err(format!("fmi2Reset refused: {}", f.last_message()));
            }
            *sh = Shadow::fresh();
        }
        Op::GetState => {
            let (s, st) = f.get_state();
            if s != ok {
                // Only a model broken by a failed step may have nothing to save.
                if sh.phase != Error {
                    return Err(format!("get FMU state refused: {}", f.last_message()));
                }
                return Ok(());
            }
            states.push((st, *sh));
        }
        Op::SetState(i) => {
            if states.is_empty() {
                return Ok(());
            }
            let (st, saved) = &states[i % states.len()];
            let s = f.set_state(st);
            if s == ok {
                *sh = *saved;
            } else {
                return Err(format!("a valid state was refused: {}", f.last_message()));
            }
        }
        Op::FreeState(i) => {
            if states.is_empty() {
                return Ok(());
            }
            let (st, _) = states.remove(i % states.len());
            if f.free_state(st) != ok {
                return Err("free FMU state refused".into());
            }
        }
        Op::RoundTrip(i) => {
            if states.is_empty() {
                return Ok(());
            }
            let k = i % states.len();
            let (s, bytes) = f.serialize(&states[k].0);
            if s != ok {
                return Err(format!("serialization refused: {}", f.last_message()));
            }
            let (s, back) = f.deserialize(&bytes);
            if s != ok {
                return Err(format!("an intact state was refused: {}", f.last_message()));
            }
            let saved = states[k].1;
            states.push((back, saved));
        }
        Op::Corrupt {
            state,
            seed,
            truncate,
        } => {
            if states.is_empty() {
                return Ok(());
            }
            let k = state % states.len();
            let (s, mut bytes) = f.serialize(&states[k].0);
            if s != ok || bytes.is_empty() {
                return Err(format!("serialization refused: {}", f.last_message()));
            }
            let mut rng = Rng(*seed);
            if *truncate {
                let n = rng.below(bytes.len());
                bytes.truncate(n);
            } else {
                for _ in 0..1 + rng.below(3) {
                    let at = rng.below(bytes.len());
                    bytes[at] ^= 1 << rng.below(8);
                }
            }
            totals.corrupted += 1;
            let (s, back) = f.deserialize(&bytes);
            if s == ok {
                // Flips can cancel (the same bit twice): only then may it be accepted.
                let (_, intact) = f.serialize(&states[k].0);
                if bytes != intact {
                    f.free_state(back);
                    return Err("a corrupted serialized state was accepted".into());
                }
                states.push((back, states[k].1));
            } else if !back.0.is_null() {
                return Err("a refused deserialization handed out a state".into());
            }
        }
        Op::SetTime(t) => {
            let s = f.set_time(*t);
            let phase_ok =
                api.model_exchange() && allowed(sh.phase, &[EventMode, ContinuousTimeMode]);
            if !(phase_ok && t.is_finite() && *t >= sh.start) {
                expect_refused(s, "an out-of-phase or invalid set time")?;
            } else if s == ok {
                sh.time = *t;
            } else if !f.last_message().contains("time = ") {
                // The model may refuse a time it cannot represent, naming it.
                return Err(format!(
                    "a refused time names no time: {}",
                    f.last_message()
                ));
            }
        }
        Op::SetStates(factors) => {
            let (s0, current) = f.read_array(ArrayRead::States, 4);
            let base = if s0 == ok {
                current.clone()
            } else {
                vec![1.0; 4]
            };
            let x: Vec<f64> = factors
                .iter()
                .enumerate()
                .map(|(j, m)| base[j % 4] * m)
                .collect();
            let s = f.set_states(&x);
            let phase_ok = api.model_exchange() && sh.phase == ContinuousTimeMode;
            if !phase_ok || x.len() != 4 || x.iter().any(|v| !v.is_finite()) {
                expect_refused(s, "an out-of-phase, wrongly sized or non-finite state")?;
            }
            if s0 == ok {
                let (_, after) = f.read_array(ArrayRead::States, 4);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                let want = if s == ok { &x } else { &current };
                if bits(&after) != bits(want) {
                    return Err(format!(
                        "the states are {after:?} after a set of {x:?} answered {s:?} (before: \
                         {current:?})"
                    ));
                }
            }
        }
        Op::Read(what, n) => {
            let (s, x) = f.read_array(*what, *n);
            let size = if *what == ArrayRead::EventIndicators {
                0
            } else {
                4
            };
            if !api.model_exchange() || *n != size {
                expect_refused(s, "a read on co-simulation or of the wrong size")?;
            } else if allowed(sh.phase, &[StepMode])
                || (sh.phase == Instantiated && *what != ArrayRead::Nominals)
            {
                expect_refused(s, "an out-of-phase read")?;
            } else if s == ok {
                if let Some(v) = x.iter().find(|v| !v.is_finite()) {
                    return Err(format!("{what:?} returned {v} with OK"));
                }
                if *what == ArrayRead::Nominals && x.iter().any(|&v| v <= 0.0) {
                    return Err(format!("nominals {x:?} not > 0"));
                }
            }
        }
        Op::EnterEventMode => {
            let s = f.enter_event_mode();
            if api.model_exchange() && allowed(sh.phase, &[EventMode, ContinuousTimeMode]) {
                if s != ok {
                    return Err(format!("refused: {}", f.last_message()));
                }
                sh.phase = EventMode;
            } else {
                expect_refused(s, "an out-of-phase enter event mode")?;
            }
        }
        Op::UpdateDiscreteStates => {
            let (s, any) = f.update_discrete_states();
            if api.model_exchange() && sh.phase == EventMode {
                if s != ok || any {
                    return Err(format!(
                        "an event update answered {s:?} with a flag set: {any}: {}",
                        f.last_message()
                    ));
                }
            } else {
                expect_refused(s, "an out-of-phase event update")?;
            }
        }
        Op::EnterContinuousTimeMode => {
            let s = f.enter_continuous_time_mode();
            if api.model_exchange() && sh.phase == EventMode {
                if s != ok {
                    return Err(format!("refused: {}", f.last_message()));
                }
                sh.phase = ContinuousTimeMode;
            } else {
                expect_refused(s, "an out-of-phase enter continuous-time mode")?;
            }
        }
        Op::CompletedIntegratorStep => {
            let (s, event, stop) = f.completed_integrator_step();
            if api.model_exchange() && sh.phase == ContinuousTimeMode {
                if (s, event, stop) != (ok, false, false) {
                    return Err(format!(
                        "completed integrator step answered {s:?}, {event}, {stop}"
                    ));
                }
            } else {
                expect_refused(s, "an out-of-phase completed integrator step")?;
            }
        }
        Op::NumberOfStates => {
            let Some((s, n)) = f.number_of_states() else {
                return Ok(());
            };
            if api.model_exchange() {
                if (s, n) != (ok, 4) {
                    return Err(format!("the number of states answered {s:?}, {n}"));
                }
            } else {
                expect_refused(s, "the number of states of a co-simulation instance")?;
            }
        }
    }
    Ok(())
}

/// Start and stop times an experiment accepts.
fn setup_is_legal(start: f64, stop: Option<f64>) -> bool {
    start.is_finite() && stop.map_or(true, |x| x.is_finite() && x >= start)
}

/// Removes calls from a failing sequence while it keeps failing (greedy, one call at a time).
fn minimise(fmu: Fmu, api: Api, ops: &[Op], canary: bool) -> Vec<Op> {
    let mut ops = ops.to_vec();
    let mut scratch = Totals::default();
    let mut i = 0;
    while i < ops.len() {
        let mut shorter = ops.clone();
        shorter.remove(i);
        if run_case(fmu, api, &shorter, &mut scratch, false, canary).is_err() {
            ops = shorter;
        } else {
            i += 1;
        }
    }
    ops
}

fn child(fmu: Fmu, api: Api, seed: u64, cases: u64, canary: bool) -> Totals {
    let mut totals = Totals::default();
    for c in 0..cases {
        let case_seed = seed.wrapping_mul(1_000_003).wrapping_add(c);
        let ops = generate(fmu, api, case_seed);
        totals.cases += 1;
        if let Err(why) = run_case(fmu, api, &ops, &mut totals, false, canary) {
            totals.findings += 1;
            let small = minimise(fmu, api, &ops, canary);
            println!(
                "FINDING fmu={} api={} case_seed={case_seed}: {why}\n  reproducer ({} calls): \
                 {small:?}",
                fmu.name(),
                api.name(),
                small.len()
            );
        }
    }
    totals
}

fn arg<T: std::str::FromStr>(args: &[String], name: &str) -> Option<T> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse().ok())
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let fmu_arg: String = arg(&args, "--fmu").unwrap_or_else(|| "both".into());
    let seed: u64 = arg(&args, "--seed").unwrap_or(1);
    let canary = args.iter().any(|a| a == "--canary");
    let api_arg: String = arg(&args, "--api").unwrap_or_else(|| "all".into());
    if args.iter().any(|a| a == "--child") {
        let (Some(fmu), Some(api)) = (Fmu::parse(&fmu_arg), Api::parse(&api_arg)) else {
            eprintln!("--fmu kinetic|md --api fmi2|fmi2-me|fmi3|fmi3-me");
            std::process::exit(2);
        };
        let t = child(fmu, api, seed, arg(&args, "--cases").unwrap_or(10), canary);
        println!(
            "BATCH cases={} calls={} corrupted_states={} findings={}",
            t.cases, t.calls, t.corrupted, t.findings
        );
        return;
    }
    if args.iter().any(|a| a == "--replay") {
        let fmu = Fmu::parse(&fmu_arg).unwrap_or(Fmu::Kinetic);
        let api = Api::parse(&api_arg).unwrap_or(Api::Fmi2);
        let ops = generate(fmu, api, seed);
        let r = run_case(fmu, api, &ops, &mut Totals::default(), true, canary);
        println!("{r:?}");
        return;
    }
    let seconds: f64 = arg(&args, "--seconds").unwrap_or(10.0);
    let batch: u64 = arg(&args, "--batch").unwrap_or(20);
    let fmus: Vec<Fmu> = match fmu_arg.as_str() {
        "both" => vec![Fmu::Kinetic, Fmu::Md],
        other => Fmu::parse(other).into_iter().collect(),
    };
    let apis: Vec<Api> = match api_arg.as_str() {
        "all" => Api::ALL.to_vec(),
        other => Api::parse(other).into_iter().collect(),
    };
    // Every FMU with every API it offers, in turn.
    let targets: Vec<(Fmu, Api)> = fmus
        .iter()
        .flat_map(|&f| apis.iter().map(move |&a| (f, a)))
        .filter(|&(f, a)| a.offered_by(f))
        .collect();
    if targets.is_empty() {
        eprintln!("--fmu kinetic|md|both --api fmi2|fmi2-me|fmi3|fmi3-me|all: nothing to run");
        std::process::exit(2);
    }
    let exe = std::env::current_exe().expect("own path");
    let begun = Instant::now();
    let mut totals = Totals::default();
    let mut crashed = 0u64;
    let mut b = 0u64;
    while begun.elapsed().as_secs_f64() < seconds || b < targets.len() as u64 {
        let (fmu, api) = targets[(b % targets.len() as u64) as usize];
        let batch_seed = seed.wrapping_mul(7919).wrapping_add(b);
        b += 1;
        let mut cmd = Command::new(&exe);
        cmd.args([
            "--child",
            "--fmu",
            fmu.name(),
            "--api",
            api.name(),
            "--seed",
            &batch_seed.to_string(),
            "--cases",
            &batch.to_string(),
        ]);
        if canary {
            cmd.arg("--canary");
        }
        let out = cmd.output();
        let out = match out {
            Ok(o) => o,
            Err(e) => {
                println!("could not start a child: {e}");
                crashed += 1;
                continue;
            }
        };
        let text = String::from_utf8_lossy(&out.stdout);
        for line in text.lines().filter(|l| !l.starts_with("BATCH")) {
            println!("{line}");
        }
        let batch_line = text.lines().find(|l| l.starts_with("BATCH"));
        match (out.status.success(), batch_line) {
            (true, Some(line)) => {
                let field = |name: &str| -> u64 {
                    line.split_whitespace()
                        .find_map(|kv| kv.strip_prefix(name))
                        .and_then(|v| v.parse().ok())
                        .unwrap_or(0)
                };
                totals.cases += field("cases=");
                totals.calls += field("calls=");
                totals.corrupted += field("corrupted_states=");
                totals.findings += field("findings=");
            }
            _ => {
                crashed += 1;
                println!(
                    "CRASH fmu={} api={} batch_seed={batch_seed}: {:?}; stderr: {}",
                    fmu.name(),
                    api.name(),
                    out.status,
                    String::from_utf8_lossy(&out.stderr)
                        .lines()
                        .last()
                        .unwrap_or("")
                );
            }
        }
    }
    println!(
        "TOTAL cases={} calls={} corrupted_states={} findings={} crashed_batches={crashed} \
         seconds={:.1} fmus={fmu_arg} apis={api_arg} seed={seed}",
        totals.cases,
        totals.calls,
        totals.corrupted,
        totals.findings,
        begun.elapsed().as_secs_f64()
    );
    if totals.findings > 0 || crashed > 0 {
        std::process::exit(1);
    }
}
