//! Random call-sequence fuzzer of the FMI 2.0 C entry points of both FMUs (issue 8).
//!
//! Each case is a random sequence of fmi2* calls (drawn from a seed) on one fresh instance,
//! driven through the crate's own importer ([`chargedgas::fmi::importer`]), i.e. through the
//! exported C functions and their panic barriers. A shadow model of the FMI 2.0 co-simulation
//! state machine is the oracle: a call illegal in the current phase must be refused and change
//! nothing; a step refused for its arguments must leave phase and time as they were; a failed
//! step must enter the error phase; every Real output read with fmi2OK must be finite; a
//! bit-flipped or truncated serialized state must be refused, an intact one accepted; a restored
//! state brings back its phase and time; the last successful time always matches the shadow;
//! no call may take longer than `CALL_LIMIT`, log an internal error (a caught panic) or return
//! fmi2Fatal. A violated property is a finding; its sequence is minimised (greedy removal of
//! calls while the finding persists) and printed as a reproducer.
//!
//! The parent runs batches of cases in child processes (this binary with `--child`), so an
//! abort or a crash ends one batch, not the run, and is reported with its seed.
//!
//! ```text
//! fuzz_fmi [--seconds S] [--seed N] [--batch K] [--fmu kinetic|md|both]
//! fuzz_fmi --child --seed N --cases K --fmu kinetic|md     (one batch, in-process)
//! fuzz_fmi --replay --seed N --fmu kinetic|md              (one case, verbose)
//! fuzz_fmi --canary …       (adds a false property, to show findings are caught and minimised)
//! ```
//! The last line of a run is `TOTAL cases=… calls=… corrupted_states=… findings=…
//! crashed_batches=…`; the exit status is 0 exactly when there were no findings and no crashes.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::description::{Causality, Kind, ModelDescription};
use chargedgas::fmi::importer::{Importer, State};
use chargedgas::fmus::{kinetic, md, FMU_TYPES};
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

fn generate(fmu: Fmu, seed: u64) -> Vec<Op> {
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
/// step ever advances the time") so that a run can show that findings are caught, minimised
/// and reported.
fn run_case(
    fmu: Fmu,
    ops: &[Op],
    totals: &mut Totals,
    verbose: bool,
    canary: bool,
) -> Result<(), String> {
    let d = fmu.description();
    let f = Importer::new(&FMU_TYPES, d.guid).ok_or("fmi2Instantiate returned null")?;
    let mut shadow = Shadow::fresh();
    // States handed out, each with the shadow at the time it was taken.
    let mut states: Vec<(State, Shadow)> = Vec::new();
    let mut result = Ok(());
    for (i, op) in ops.iter().enumerate() {
        totals.calls += 1;
        let before = shadow;
        let t0 = Instant::now();
        let outcome = step(&f, fmu, op, &mut shadow, &mut states, totals);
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
        if canary && matches!(op, Op::DoStep { .. }) && shadow.time != before.time {
            result = fail("canary: a step advanced the time".into());
            break;
        }
        if took > CALL_LIMIT {
            result = fail(format!("took {took:?}"));
            break;
        }
        if let Some(m) = f
            .messages()
            .iter()
            .find(|m| m.2.contains("internal error") || m.0 == fmi2Status::Fatal)
        {
            result = fail(format!("logged {m:?}"));
            break;
        }
        let (s, t) = f.last_successful_time();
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
    f: &Importer,
    fmu: Fmu,
    op: &Op,
    sh: &mut Shadow,
    states: &mut Vec<(State, Shadow)>,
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
            let s = f.setup_experiment(*start, *stop);
            let legal = sh.phase == Instantiated
                && start.is_finite()
                && stop.map_or(true, |x| x.is_finite() && x >= *start);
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
            let s = f.enter_initialization_mode();
            if sh.phase == Instantiated {
                if s != ok {
                    return Err(format!("refused: {}", f.last_message()));
                }
                sh.phase = Initialization;
            } else {
                expect_refused(s, "fmi2EnterInitializationMode out of phase")?;
            }
        }
        Op::ExitInit => {
            let s = f.exit_initialization_mode();
            if sh.phase == Initialization {
                // Building the model may fail (e.g. no start state at phi = 0.5): then the
                // instance stays in initialization mode.
                if s == ok {
                    sh.phase = StepMode;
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
            let phase_ok = allowed(sh.phase, &[Instantiated, Initialization])
                || (all_inputs && sh.phase == StepMode);
            if !phase_ok || !per_value_ok {
                expect_refused(s, "an out-of-phase or out-of-range fmi2SetReal")?;
            } else if sh.phase == StepMode && s != ok {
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
            let s = f.set_integer(&[*vr], &[*x]);
            if !allowed(sh.phase, &[Instantiated, Initialization]) {
                expect_refused(s, "an out-of-phase fmi2SetInteger")?;
            }
        }
        Op::SetBoolean(vr, x) => {
            let s = f.set_boolean(&[*vr], &[*x]);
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
            let (s, _) = f.get_integer(vrs);
            let known = vrs.iter().all(|&vr| {
                d.variables.get(vr as usize).is_some_and(|v| {
                    matches!(v.kind, Kind::Integer { .. } | Kind::Enumeration { .. })
                })
            });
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
            if allowed(sh.phase, &[StepMode, Error]) {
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
                    return Err(format!("fmi2GetFMUstate refused: {}", f.last_message()));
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
                return Err("fmi2FreeFMUstate refused".into());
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
            } else if !back.is_null() {
                return Err("a refused deserialization handed out a state".into());
            }
        }
    }
    Ok(())
}

/// Removes calls from a failing sequence while it keeps failing (greedy, one call at a time).
fn minimise(fmu: Fmu, ops: &[Op], canary: bool) -> Vec<Op> {
    let mut ops = ops.to_vec();
    let mut scratch = Totals::default();
    let mut i = 0;
    while i < ops.len() {
        let mut shorter = ops.clone();
        shorter.remove(i);
        if run_case(fmu, &shorter, &mut scratch, false, canary).is_err() {
            ops = shorter;
        } else {
            i += 1;
        }
    }
    ops
}

fn child(fmu: Fmu, seed: u64, cases: u64, canary: bool) -> Totals {
    let mut totals = Totals::default();
    for c in 0..cases {
        let case_seed = seed.wrapping_mul(1_000_003).wrapping_add(c);
        let ops = generate(fmu, case_seed);
        totals.cases += 1;
        if let Err(why) = run_case(fmu, &ops, &mut totals, false, canary) {
            totals.findings += 1;
            let small = minimise(fmu, &ops, canary);
            println!(
                "FINDING fmu={} case_seed={case_seed}: {why}\n  reproducer ({} calls): {small:?}",
                fmu.name(),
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
    if args.iter().any(|a| a == "--child") {
        let Some(fmu) = Fmu::parse(&fmu_arg) else {
            eprintln!("--fmu kinetic|md");
            std::process::exit(2);
        };
        let t = child(fmu, seed, arg(&args, "--cases").unwrap_or(10), canary);
        println!(
            "BATCH cases={} calls={} corrupted_states={} findings={}",
            t.cases, t.calls, t.corrupted, t.findings
        );
        return;
    }
    if args.iter().any(|a| a == "--replay") {
        let fmu = Fmu::parse(&fmu_arg).unwrap_or(Fmu::Kinetic);
        let ops = generate(fmu, seed);
        let r = run_case(fmu, &ops, &mut Totals::default(), true, canary);
        println!("{r:?}");
        return;
    }
    let seconds: f64 = arg(&args, "--seconds").unwrap_or(10.0);
    let batch: u64 = arg(&args, "--batch").unwrap_or(20);
    let fmus: Vec<Fmu> = match fmu_arg.as_str() {
        "both" => vec![Fmu::Kinetic, Fmu::Md],
        other => Fmu::parse(other).into_iter().collect(),
    };
    let exe = std::env::current_exe().expect("own path");
    let begun = Instant::now();
    let mut totals = Totals::default();
    let mut crashed = 0u64;
    let mut b = 0u64;
    while begun.elapsed().as_secs_f64() < seconds || b < fmus.len() as u64 {
        let fmu = fmus[(b % fmus.len() as u64) as usize];
        let batch_seed = seed.wrapping_mul(7919).wrapping_add(b);
        b += 1;
        let mut cmd = Command::new(&exe);
        cmd.args([
            "--child",
            "--fmu",
            fmu.name(),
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
                    "CRASH fmu={} batch_seed={batch_seed}: {:?}; stderr: {}",
                    fmu.name(),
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
         seconds={:.1} fmus={fmu_arg} seed={seed}",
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
