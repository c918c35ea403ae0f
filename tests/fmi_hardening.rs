//! Regression tests for the findings of issue 8 (hardening), each through the C entry points
//! with the crate's own importer: bounded work per call, states with integrity, no non-finite
//! output with fmi2OK, argument errors that leave the instance as it was, validation in one
//! place.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::description::{Causality, Kind};
use chargedgas::fmi::importer::Importer;
use chargedgas::fmi::instance::checksum;
use chargedgas::fmus::{kinetic, md, FMU_TYPES};
use std::time::{Duration, Instant};

const OK: fmi2Status = fmi2Status::OK;
const ERROR: fmi2Status = fmi2Status::Error;

fn kinetic_fmu() -> Importer {
    Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).expect("instantiate kinetic")
}

/// A small MD instance (N = 8, no Coulomb unless set): cheap steps.
fn md_fmu() -> Importer {
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("instantiate MD");
    assert_eq!(f.set_integer(&[md::Var::N as u32], &[8]), OK);
    f
}

/// The default experiment's communication step of the kinetic FMU (s).
fn kinetic_step() -> f64 {
    kinetic::DESCRIPTION.default_experiment.step_size
}

fn timed<T>(f: impl FnOnce() -> T) -> (T, Duration) {
    let t = Instant::now();
    let r = f();
    (r, t.elapsed())
}

// ---- 1. bounded work per call ------------------------------------------------------------

#[test]
fn kinetic_first_step_is_fast_for_extreme_valid_contact_constants() {
    // Each of these used to make the first fmi2DoStep run for minutes (the exact restitution
    // law integrated numerically in every right-hand-side call).
    for (e, d) in [(278.0, 3000.0), (278.0, 1e6), (0.001, 27.8), (1e-6, 1e12)] {
        let f = kinetic_fmu();
        assert_eq!(
            f.set_real(&[kinetic::Var::E as u32, kinetic::Var::D as u32], &[e, d]),
            OK,
            "{}",
            f.last_message()
        );
        assert_eq!(f.initialize(None), OK);
        let (status, took) = timed(|| f.do_step(0.0, kinetic_step()));
        assert_eq!(status, OK, "E = {e}, D = {d}: {}", f.last_message());
        // The target is <= 1 s (docs/reliability.md has the grid); 5 s allows a loaded CI box.
        assert!(took < Duration::from_secs(5), "E = {e}, D = {d}: {took:?}");
        let (s, v) = f.get_real(&[kinetic::Var::T as u32, kinetic::Var::N as u32]);
        assert_eq!(s, OK, "{}", f.last_message());
        assert!(v.iter().all(|x| x.is_finite()), "{v:?}");
    }
}

#[test]
fn kinetic_huge_step_returns_at_once() {
    let f = kinetic_fmu();
    assert_eq!(f.initialize(None), OK);
    let (status, took) = timed(|| f.do_step(0.0, 1e300));
    assert!(took < Duration::from_secs(3), "{took:?}");
    if status != OK {
        // Refused for its argument: the instance is as it was and steps on.
        assert_eq!(status, ERROR);
        assert!(f.last_message().contains("1e300"), "{}", f.last_message());
        assert_eq!(f.do_step(0.0, kinetic_step()), OK, "{}", f.last_message());
    }
}

#[test]
fn absurd_scales_are_refused_at_once_naming_the_variable_compactly() {
    for (vr, x, name) in [
        (kinetic::Var::E, 1e-300, "E"),
        (kinetic::Var::T0Star, 1e300, "T0_star"),
        (kinetic::Var::K, 1e300, "K"),
        (kinetic::Var::D, 1e300, "D"),
        (kinetic::Var::VRef, 1e300, "v_ref"),
    ] {
        let f = kinetic_fmu();
        let (status, took) = timed(|| f.set_real(&[vr as u32], &[x]));
        assert_eq!(status, ERROR, "{name} = {x} accepted");
        assert!(took < Duration::from_millis(500), "{took:?}");
        let msg = f.last_message();
        assert!(msg.contains(&format!("parameter {name} = {x:e}")), "{msg}");
        assert!(msg.contains("valid"), "{msg}");
        assert!(msg.len() < 300, "not compact: {msg}");
    }
}

#[test]
fn md_long_step_is_refused_up_front_saying_how_to_proceed() {
    let f = md_fmu();
    assert_eq!(f.initialize(None), OK);
    let (status, took) = timed(|| f.do_step(0.0, 1e6));
    assert_eq!(status, ERROR);
    assert!(took < Duration::from_secs(2), "{took:?}");
    let msg = f.last_message();
    assert!(
        msg.contains("split it into at least") && msg.contains("unchanged"),
        "{msg}"
    );
    // The instance was not harmed: a legal step follows.
    assert_eq!(f.do_step(0.0, 1e-3), OK, "{}", f.last_message());
}

#[test]
fn md_steps_below_the_cap_run_in_chunks_to_the_same_state() {
    // One call of 400 MD steps and 4 calls of 100 reach the same bits (the engine's internal
    // batches are invisible). With the fixed step and without multiple time stepping: with
    // MTS, or the adaptive step landing on each communication point, where calls end is part
    // of the trajectory by design (docs/md-mts.md, docs/md-adaptive-step.md).
    let plain = || {
        let f = md_fmu();
        let fixed = chargedgas::md::default_time_step(&chargedgas::md::MdParams::default());
        assert_eq!(f.set_real(&[md::Var::TimeStep as u32], &[fixed]), OK);
        assert_eq!(f.set_integer(&[md::Var::MtsInterval as u32], &[1]), OK);
        f
    };
    let one = plain();
    let four = plain();
    assert_eq!(one.initialize(None), OK);
    assert_eq!(four.initialize(None), OK);
    let (_, dt) = one.get_real(&[md::Var::TimeStepUsed as u32]);
    let h = 100.0 * dt[0];
    assert_eq!(one.do_step(0.0, 4.0 * h), OK, "{}", one.last_message());
    let mut t = 0.0;
    for _ in 0..4 {
        assert_eq!(four.do_step(t, h), OK, "{}", four.last_message());
        t += h;
    }
    let vrs = [md::Var::TemperatureStar as u32, md::Var::Dq2Star as u32];
    assert_eq!(one.get_real(&vrs).1, four.get_real(&vrs).1);
}

// ---- 3. no non-finite output after fmi2OK -------------------------------------------------

#[test]
fn md_coulomb_strength_has_a_physical_upper_bound() {
    let f = md_fmu();
    assert_eq!(f.set_real(&[md::Var::K as u32], &[1e300]), ERROR);
    assert!(
        f.last_message().contains("K = 1e300"),
        "{}",
        f.last_message()
    );
    // At the largest valid K, every output read after an OK step is finite or refused.
    assert_eq!(
        f.set_real(&[md::Var::K as u32, md::Var::CDq as u32], &[1e6, 1.0]),
        OK
    );
    assert_eq!(f.initialize(None), OK);
    let mut t = 0.0;
    for _ in 0..5 {
        if f.do_step(t, 1e-3) != OK {
            break;
        }
        t += 1e-3;
        for var in md::Var::ALL {
            let v = &md::VARIABLES[*var as usize];
            if matches!(v.kind, Kind::Real { .. }) && v.causality != Causality::Parameter {
                let (s, x) = f.get_real(&[*var as u32]);
                assert!(s != OK || x[0].is_finite(), "{} = {} with OK", v.name, x[0]);
            }
        }
    }
}

// ---- 4. arguments vs failures ---------------------------------------------------------------

#[test]
fn kinetic_denormal_step_from_zero_is_not_fatal() {
    let f = kinetic_fmu();
    assert_eq!(f.initialize(None), OK);
    let status = f.do_step(0.0, 1e-310);
    let (_, t) = f.last_successful_time();
    // Accepted (the clock moves, the state cannot) or refused as an argument: never fatal.
    let t_now = if status == OK { 1e-310 } else { 0.0 };
    assert_eq!(t, t_now);
    assert_eq!(f.do_step(t_now, kinetic_step()), OK, "{}", f.last_message());
}

#[test]
fn md_huge_step_is_an_argument_error_not_a_model_failure() {
    let f = md_fmu();
    assert_eq!(f.initialize(None), OK);
    assert_eq!(f.do_step(0.0, 1e30), ERROR);
    assert!(
        f.last_message().contains("unchanged"),
        "{}",
        f.last_message()
    );
    assert_eq!(f.do_step(0.0, 1e-3), OK, "{}", f.last_message());
    // Non-finite and non-advancing steps are argument errors too.
    assert_eq!(f.do_step(1e-3, f64::NAN), ERROR);
    assert_eq!(f.do_step(1e-3, 1e-30), ERROR);
    assert!(
        f.last_message().contains("does not advance"),
        "{}",
        f.last_message()
    );
    assert_eq!(f.do_step(1e-3, 1e-3), OK, "{}", f.last_message());
}

// ---- 5. validation in one place -------------------------------------------------------------

#[test]
fn a_repeated_value_reference_is_checked_per_value() {
    let f = kinetic_fmu();
    let d0 = kinetic::Var::D0 as u32;
    assert_eq!(f.set_real(&[d0, d0], &[-1.0, 0.001]), ERROR);
    assert!(f.last_message().contains("d0 = -1"), "{}", f.last_message());
    assert_eq!(f.setup_experiment(0.0, None), OK);
    assert_eq!(f.enter_initialization_mode(), OK);
    let (_, v) = f.get_real(&[d0]);
    assert_eq!(
        v[0],
        chargedgas::units::DEFAULT_D0,
        "the refused call changed d0"
    );
}

#[test]
fn md_tiny_phi_is_refused_naming_phi() {
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("MD");
    assert_eq!(f.set_real(&[md::Var::Phi as u32], &[1e-300]), ERROR);
    assert!(
        f.last_message().contains("phi = 1e-300"),
        "{}",
        f.last_message()
    );
}

#[test]
fn get_real_checks_every_value_reference_before_computing() {
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("MD");
    assert_eq!(f.initialize(None), OK);
    // D_f needs the full cluster analysis of N = 2000; an unknown vr after it must be refused
    // before any of that work.
    let ((status, _), took) =
        timed(|| f.get_real(&[md::Var::FractalDimension as u32, md::Var::T as u32, 9999]));
    assert_eq!(status, ERROR);
    assert!(f.last_message().contains("unknown value reference 9999"));
    let (_, again) = timed(|| f.get_real(&[md::Var::FractalDimension as u32]));
    assert!(
        took < again / 2 || took < Duration::from_millis(5),
        "refusal took {took:?}, a real read {again:?}"
    );
}

#[test]
fn every_bounded_parameter_is_refused_just_outside_its_table_bounds() {
    // The table's bounds are what fmi2Set enforces per value (the one place ranges live),
    // for parameters and inputs alike.
    for ty in &FMU_TYPES {
        let d = (ty.description)();
        for (vr, v) in d.variables.iter().enumerate() {
            let Kind::Real { bounds, .. } = v.kind else {
                continue;
            };
            if !v.is_settable() {
                continue;
            }
            let mut outside = vec![f64::NAN, f64::INFINITY];
            if let Some(lo) = bounds.min {
                outside.push(lo - lo.abs().max(1e-300) * 1e-9);
            }
            if let Some(hi) = bounds.max {
                outside.push(hi + hi.abs() * 1e-9);
            }
            for x in outside {
                let f = Importer::new(&FMU_TYPES, d.guid).expect("instantiate");
                assert_eq!(
                    f.set_real(&[vr as u32], &[x]),
                    ERROR,
                    "{} {} = {x} accepted",
                    d.model_name,
                    v.name
                );
                let what = if v.is_input() { "input" } else { "parameter" };
                assert!(
                    f.last_message().contains(&format!("{what} {}", v.name)),
                    "{}",
                    f.last_message()
                );
            }
        }
    }
}

// ---- 2. states with integrity ---------------------------------------------------------------

/// Offset of the FMI time in a serialized state (layout in docs/fmi.md: magic, version, GUID,
/// interface, phase, start time, stop flag and stop time, time).
fn time_offset(guid: &str) -> usize {
    8 + 4 + 4 + guid.len() + 1 + 1 + 8 + 1 + 8
}

fn reseal(bytes: &mut [u8]) {
    let n = bytes.len() - 8;
    let sum = checksum(&bytes[..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
}

#[test]
fn corrupted_states_are_refused_and_leave_the_instance_unchanged() {
    for (f, guid, h) in [
        (kinetic_fmu(), kinetic::DESCRIPTION.guid, kinetic_step()),
        (md_fmu(), md::DESCRIPTION.guid, 1e-3),
    ] {
        assert_eq!(f.initialize(None), OK);
        assert_eq!(f.do_step(0.0, h), OK);
        let (_, state) = f.get_state();
        let (s, bytes) = f.serialize(&state);
        assert_eq!(s, OK);
        assert_eq!(f.free_state(state), OK);
        // Every single bit flip in the first and last 256 bytes and a stride through the rest.
        let positions: Vec<usize> = (0..bytes.len())
            .filter(|&i| i < 256 || i + 256 >= bytes.len() || i % 61 == 0)
            .collect();
        for &i in &positions {
            for bit in [0, 3, 7] {
                let mut b = bytes.clone();
                b[i] ^= 1 << bit;
                let (s, st) = f.deserialize(&b);
                assert_eq!(s, ERROR, "{guid}: flip of bit {bit} in byte {i} accepted");
                assert!(st.is_null());
            }
        }
        // A well-sealed state whose FMI time disagrees with its model's clock.
        let mut b = bytes.clone();
        let at = time_offset(guid);
        let t = f64::from_le_bytes(b[at..at + 8].try_into().unwrap());
        b[at..at + 8].copy_from_slice(&(t * 3.0).to_le_bytes());
        reseal(&mut b);
        let (s, _) = f.deserialize(&b);
        assert_eq!(s, ERROR, "{guid}: time mismatch accepted");
        assert!(
            f.last_message().contains("disagrees"),
            "{}",
            f.last_message()
        );
        // The intact bytes still restore, and the instance carried on throughout.
        let (s, st) = f.deserialize(&bytes);
        assert_eq!(s, OK, "{}", f.last_message());
        assert_eq!(f.do_step(h, h), OK, "{}", f.last_message());
        assert_eq!(f.set_state(&st), OK, "{}", f.last_message());
        assert_eq!(f.last_successful_time().1, h);
        assert_eq!(f.free_state(st), OK);
    }
}

#[test]
fn a_state_with_parameters_other_than_its_model_blob_is_refused() {
    // Kinetic: D appears in the FMI parameters and in the model blob; change only the former.
    let f = kinetic_fmu();
    assert_eq!(f.initialize(None), OK);
    assert_eq!(f.do_step(0.0, kinetic_step()), OK);
    let (_, state) = f.get_state();
    let (_, bytes) = f.serialize(&state);
    assert_eq!(f.free_state(state), OK);
    let d = 27.8f64.to_le_bytes();
    let at = bytes
        .windows(8)
        .position(|w| w == d)
        .expect("D in the parameter block");
    let mut b = bytes.clone();
    b[at..at + 8].copy_from_slice(&3000.0f64.to_le_bytes());
    reseal(&mut b);
    let (s, _) = f.deserialize(&b);
    assert_eq!(
        s, ERROR,
        "a state with D changed only in the FMI part was accepted"
    );
}

#[test]
fn docs_list_every_shared_range_as_the_code_has_it() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/fmi.md"))
        .expect("docs/fmi.md");
    use chargedgas::params::ranges;
    for r in ranges::ALL.iter().chain(&ranges::MD_FMU) {
        let row = format!("| {} | `{}` |", r.name, r.describe());
        assert!(docs.contains(&row), "docs/fmi.md lacks the row {row}");
    }
}

#[test]
fn a_dilute_md_box_is_bounded_in_memory_and_size() {
    // Found by the fuzzer: N = 4 in a huge box (tiny phi, flow_cell large enough to pass) made
    // the start-state cell grid ask for 25.7 GB and abort the host.
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("MD");
    let (n, phi, cell) = (
        md::Var::N as u32,
        md::Var::Phi as u32,
        md::Var::FlowCell as u32,
    );
    assert_eq!(f.set_integer(&[n], &[4]), OK);
    assert_eq!(
        f.set_real(&[phi, cell], &[1e-9, 1e3]),
        OK,
        "{}",
        f.last_message()
    );
    let (status, took) = timed(|| f.initialize(None));
    assert_eq!(status, OK, "{}", f.last_message());
    assert!(took < Duration::from_secs(5), "{took:?}");
    assert_eq!(f.do_step(0.0, 1e-3), OK, "{}", f.last_message());
    // A box past 1e6 diameters is refused, naming phi, whatever flow_cell allows.
    let g = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("MD");
    assert_eq!(g.set_integer(&[n], &[4]), OK);
    assert_eq!(g.set_real(&[cell, phi], &[1e300, 1e-300]), ERROR);
    assert!(
        g.last_message()
            .starts_with("fmi2SetReal: parameter phi = 1e-300"),
        "{}",
        g.last_message()
    );
}

#[test]
fn a_state_broken_by_a_failed_md_step_is_not_handed_out() {
    // Found by the fuzzer: at N = 2000, D = 0, eta = 10 the charges grow until the forces
    // overflow (NaN positions at MD step 12: a model failure, the error phase);
    // fmi2GetFMUstate then handed out a state that fmi2SetFMUstate refused.
    // With the fixed step, plain Ewald and no MTS, as found (the adaptive step, the default,
    // fails earlier: see below).
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("MD");
    let fixed = chargedgas::md::default_time_step(&chargedgas::md::MdParams::default());
    assert_eq!(
        f.set_real(
            &[
                md::Var::D as u32,
                md::Var::Eta as u32,
                md::Var::TimeStep as u32
            ],
            &[0.0, 10.0, fixed]
        ),
        OK
    );
    assert_eq!(
        f.set_integer(
            &[md::Var::MtsInterval as u32, md::Var::CoulombSolver as u32],
            &[1, 2]
        ),
        OK
    );
    assert_eq!(f.initialize(None), OK);
    assert_eq!(f.do_step(0.0, 1e-3), ERROR);
    assert!(
        f.last_message().contains("error phase"),
        "{}",
        f.last_message()
    );
    let (s, state) = f.get_state();
    assert_eq!(s, ERROR);
    assert!(
        f.last_message().contains("nothing to save"),
        "{}",
        f.last_message()
    );
    assert!(state.is_null());
    // Outputs of the broken state are refused, not NaN with fmi2OK.
    let (s, x) = f.get_real(&[md::Var::TemperatureStar as u32]);
    assert!(s != OK || x[0].is_finite(), "{x:?}");
}

#[test]
fn runaway_charging_with_the_adaptive_step_is_a_model_failure_not_a_crawl() {
    // The same runaway charging with the adaptive step: opposite charges of ±172 fall into
    // each other within a few steps; the overlap limit (docs/md-overlap-limit.md) stops the
    // call there, before the adaptive step would follow the ever faster contacts down (its own
    // floor, 1/1000 of the start's step, is the second line of defence).
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("MD");
    assert_eq!(
        f.set_real(&[md::Var::D as u32, md::Var::Eta as u32], &[0.0, 10.0]),
        OK
    );
    assert_eq!(f.initialize(None), OK);
    let t = std::time::Instant::now();
    assert_eq!(f.do_step(0.0, 1e-3), ERROR);
    assert!(
        f.last_message()
            .contains("Hertz contact model stops holding")
            && f.last_message().contains("lower C_dq or K"),
        "{}",
        f.last_message()
    );
    assert!(t.elapsed().as_secs_f64() < 60.0, "{:?}", t.elapsed());
}
