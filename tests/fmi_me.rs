//! FMI 2.0 Model Exchange of the kinetic FMU through the C entry points (the crate's own
//! importer): the derivatives are the library's right-hand side, the outputs follow the states,
//! the ME state machine refuses calls out of order, bad states are refused naming the state and
//! change nothing, the table variant's pole is a documented refusal, FMU states round-trip, and
//! the MD FMU (co-simulation only) refuses Model Exchange.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::importer::Importer;
use chargedgas::fmi::{Model, ParameterValues, Value};
use chargedgas::fmus::{kinetic, md, FMU_TYPES};
use chargedgas::kinetic::{KineticParams, KineticRhs, KineticSim, Variant};
use chargedgas::ode::OdeSystem;
use chargedgas::units::ReferenceScales;

const OK: fmi2Status = fmi2Status::OK;
const ERROR: fmi2Status = fmi2Status::Error;
const NX: usize = 4;

/// t_ref = d0/v_ref of the FMU defaults (s).
fn t_ref() -> f64 {
    let s = ReferenceScales {
        d0: chargedgas::units::DEFAULT_D0,
        m0: chargedgas::units::DEFAULT_M0,
        v_ref: chargedgas::units::DEFAULT_V_REF,
        coulomb_strength: 1.0,
    };
    s.time()
}

fn me_fmu() -> Importer {
    Importer::model_exchange(&FMU_TYPES, kinetic::DESCRIPTION.guid).expect("instantiate ME")
}

/// Instantiated → initialization → event mode (with the initial event update) → continuous-time
/// mode, as FMPy does.
fn me_in_continuous_time(f: &Importer) {
    assert_eq!(f.initialize(Some(47.8)), OK, "{}", f.last_message());
    let (s, info) = f.new_discrete_states();
    assert_eq!(s, OK, "{}", f.last_message());
    assert_eq!(
        (
            info.new_discrete_states_needed,
            info.terminate_simulation,
            info.nominals_of_continuous_states_changed,
            info.values_of_continuous_states_changed,
            info.next_event_time_defined
        ),
        (0, 0, 0, 0, 0)
    );
    assert_eq!(f.enter_continuous_time_mode(), OK, "{}", f.last_message());
}

fn set_scene(f: &Importer, variant: i32, aggregation: bool) {
    assert_eq!(
        f.set_integer(&[kinetic::Var::Variant as u32], &[variant]),
        OK
    );
    assert_eq!(
        f.set_boolean(&[kinetic::Var::Aggregation as u32], &[aggregation]),
        OK
    );
}

fn params(variant: Variant, aggregation: bool) -> KineticParams {
    KineticParams {
        variant,
        aggregation,
        ..KineticParams::default()
    }
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()) || a == b
}

#[test]
fn derivatives_are_the_library_rhs_at_the_start_state_and_at_a_set_state() {
    for (variant, code, aggregation) in [
        (Variant::Integrals, 1, true),
        (Variant::Integrals, 1, false),
        (Variant::Table, 2, true),
    ] {
        let f = me_fmu();
        set_scene(&f, code, aggregation);
        me_in_continuous_time(&f);
        let p = params(variant, aggregation);
        let rhs = KineticRhs::new(&p).unwrap();
        // The start state is the simulation's (monomers at T0, neutral).
        let sim = KineticSim::new(&p, 0.0).unwrap();
        let (s, x) = f.get_continuous_states(NX);
        assert_eq!(s, OK, "{}", f.last_message());
        assert_eq!(x[..3], sim.state(), "{variant:?}");
        // The fourth state, the total monomer density, starts at n0.
        assert_eq!(x[3], rhs.initial_number_density());
        for (a, b) in x.iter().zip(rhs.initial_state()) {
            assert!(close(*a, b, 1e-15), "{x:?}");
        }
        let y = [x[0], x[1], x[2]];
        let expected = rhs.rhs(0.0, &y).unwrap().map(|v| v / t_ref());
        let (s, dx) = f.get_derivatives(NX);
        assert_eq!(s, OK, "{}", f.last_message());
        assert_eq!(dx[..3], expected, "{variant:?} aggregation {aggregation}");
        // No source, no dilution: the monomer density stays.
        assert_eq!(dx[3], 0.0);
        // Rates that could be wrong: T falls, the charge grows; neutral monomers do not
        // aggregate yet (integrals variant).
        assert!(dx[1] < 0.0 && dx[2] > 0.0, "{dx:?}");
        if variant == Variant::Integrals {
            assert_eq!(dx[0], 0.0, "{dx:?}");
        }
        // The same numbers through the derivative variables of the table.
        let ders = [
            kinetic::Var::DerNStar as u32,
            kinetic::Var::DerTStar as u32,
            kinetic::Var::DerDq2Star as u32,
            kinetic::Var::DerMonomerDensityStar as u32,
        ];
        let (s, via_vr) = f.get_real(&ders);
        assert_eq!(s, OK);
        assert_eq!(via_vr, dx);

        // Another state, set by the importer: the derivatives and outputs follow it exactly.
        let y = [0.5 * y[0], 0.05, 0.004];
        let n0 = rhs.initial_number_density();
        assert_eq!(f.set_time(1.25), OK, "{}", f.last_message());
        assert_eq!(
            f.set_continuous_states(&[y[0], y[1], y[2], n0]),
            OK,
            "{}",
            f.last_message()
        );
        assert_eq!(f.get_continuous_states(NX).1, vec![y[0], y[1], y[2], n0]);
        let expected = rhs.rhs(0.0, &y).unwrap().map(|v| v / t_ref());
        let dx = f.get_derivatives(NX).1;
        assert_eq!(dx[..3], expected);
        // Charged aggregates aggregate (integrals variant), unless aggregation is off.
        if variant == Variant::Integrals {
            assert_eq!(dx[0] < 0.0, aggregation, "{dx:?}");
            assert_eq!(dx[0] == 0.0, !aggregation, "{dx:?}");
        }
        let (s, out) = f.get_real(&[
            kinetic::Var::NStar as u32,
            kinetic::Var::TemperatureStar as u32,
            kinetic::Var::Dq2Star as u32,
            kinetic::Var::B as u32,
            kinetic::Var::DStar as u32,
            kinetic::Var::MStar as u32,
            kinetic::Var::TStar as u32,
        ]);
        assert_eq!(s, OK);
        assert_eq!(
            &out[..6],
            &[
                y[0],
                y[1],
                y[2],
                rhs.bjerrum(&y),
                rhs.diameter(y[0]),
                rhs.aggregate_mass(y[0])
            ]
        );
        assert!(close(out[6], 1.25 / t_ref(), 1e-15), "t_star {}", out[6]);
    }
}

#[test]
fn nominals_are_the_start_scales_and_there_are_no_event_indicators() {
    let f = me_fmu();
    // Allowed from instantiated on (with the parameters set so far).
    assert_eq!(f.set_real(&[kinetic::Var::K as u32], &[4.0]), OK);
    let (s, nominal) = f.get_nominals(NX);
    assert_eq!(s, OK, "{}", f.last_message());
    let p = KineticParams {
        coulomb_strength: 4.0,
        ..KineticParams::default()
    };
    assert_eq!(
        nominal,
        vec![
            p.initial_number_density(),
            p.initial_temperature,
            p.initial_temperature / 4.0,
            p.initial_number_density()
        ]
    );
    me_in_continuous_time(&f);
    assert_eq!(f.get_event_indicators(0).0, OK);
    let (s, _) = f.get_event_indicators(1);
    assert_eq!(s, ERROR);
    assert!(
        f.last_message().contains("0 event indicators"),
        "{}",
        f.last_message()
    );
    // K = 0: no charge scale, nominal 1 for dq2_star.
    let f = me_fmu();
    assert_eq!(f.set_real(&[kinetic::Var::K as u32], &[0.0]), OK);
    assert_eq!(f.get_nominals(NX).1[2], 1.0);
}

#[test]
fn the_model_exchange_state_machine_refuses_calls_out_of_order() {
    let f = me_fmu();
    let refused = |s: fmi2Status, what: &str| {
        assert_eq!(s, ERROR, "{what} was accepted");
        let m = f.last_message();
        assert!(m.contains("not allowed in"), "{what}: {m}");
    };
    // Instantiated.
    refused(f.set_time(0.0), "fmi2SetTime before initialization");
    refused(
        f.get_derivatives(NX).0,
        "fmi2GetDerivatives before initialization",
    );
    refused(
        f.enter_event_mode(),
        "fmi2EnterEventMode before initialization",
    );
    refused(
        f.enter_continuous_time_mode(),
        "fmi2EnterContinuousTimeMode before initialization",
    );
    assert_eq!(f.initialize(None), OK, "{}", f.last_message());
    // Event mode (fmi2ExitInitializationMode of Model Exchange ends there).
    let x0 = f.get_continuous_states(NX).1;
    refused(
        f.set_continuous_states(&x0),
        "fmi2SetContinuousStates in event mode",
    );
    refused(
        f.completed_integrator_step().0,
        "fmi2CompletedIntegratorStep in event mode",
    );
    assert_eq!(f.set_time(0.0), OK);
    assert_eq!(f.do_step(0.0, 0.1), ERROR);
    assert!(
        f.last_message().contains("co-simulation function"),
        "{}",
        f.last_message()
    );
    assert_eq!(f.enter_continuous_time_mode(), OK);
    // Continuous-time mode.
    refused(
        f.new_discrete_states().0,
        "fmi2NewDiscreteStates in continuous-time mode",
    );
    refused(
        f.enter_continuous_time_mode(),
        "fmi2EnterContinuousTimeMode in continuous-time mode",
    );
    assert_eq!(f.set_real(&[kinetic::Var::Phi as u32], &[0.1]), ERROR);
    let (s, event, stop) = f.completed_integrator_step();
    assert_eq!((s, event, stop), (OK, false, false));
    assert_eq!(f.enter_event_mode(), OK);
    assert_eq!(f.new_discrete_states().0, OK);
    assert_eq!(f.terminate(), OK);
    // Terminated: reads remain, the ME transitions do not.
    assert_eq!(f.get_derivatives(NX).0, OK);
    refused(f.set_time(1.0), "fmi2SetTime after fmi2Terminate");
    refused(
        f.enter_event_mode(),
        "fmi2EnterEventMode after fmi2Terminate",
    );
    // Reset goes back to instantiated, still Model Exchange.
    assert_eq!(f.reset(), OK);
    me_in_continuous_time(&f);

    // Array lengths are the number of states.
    let (s, _) = f.get_derivatives(2);
    assert_eq!(s, ERROR);
    let m = f.last_message();
    assert!(
        m.contains("nx = 2") && m.contains("n_star, T_star, dq2_star"),
        "{m}"
    );
    assert_eq!(f.set_continuous_states(&[1.0; 5]), ERROR);
    // Times before the start, or not finite, are refused.
    for t in [-1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(f.set_time(t), ERROR, "t = {t}");
        assert!(f.last_message().contains("time = "), "{}", f.last_message());
    }
}

#[test]
fn model_exchange_calls_are_refused_by_co_simulation_and_by_the_md_fmu() {
    let cs = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).unwrap();
    assert_eq!(cs.initialize(None), OK);
    let calls: [(&dyn Fn() -> fmi2Status, &str); 4] = [
        (&|| cs.set_time(0.0), "fmi2SetTime"),
        (&|| cs.get_derivatives(NX).0, "fmi2GetDerivatives"),
        (
            &|| cs.get_continuous_states(NX).0,
            "fmi2GetContinuousStates",
        ),
        (&|| cs.enter_event_mode(), "fmi2EnterEventMode"),
    ];
    for (call, name) in calls {
        assert_eq!(call(), ERROR, "{name}");
        let m = cs.last_message();
        assert!(
            m.contains(name) && m.contains("is a Model Exchange function"),
            "{m}"
        );
    }
    // A co-simulation instance still steps.
    assert_eq!(cs.do_step(0.0, 0.0478), OK);
    // The MD FMU declares no ModelExchange: fmi2Instantiate refuses it.
    assert!(Importer::model_exchange(&FMU_TYPES, md::DESCRIPTION.guid).is_none());
    assert!(Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).is_some());
    // Neither a valid nor an unknown fmuType value is taken for another.
    assert!(Importer::with_type(&FMU_TYPES, kinetic::DESCRIPTION.guid, 2).is_none());
}

#[test]
fn bad_states_are_refused_naming_the_state_and_change_nothing() {
    let f = me_fmu();
    me_in_continuous_time(&f);
    let x0 = f.get_continuous_states(NX).1;
    let n0 = KineticParams::default().initial_number_density();
    for (x, name, what) in [
        ([f64::NAN, x0[1], x0[2], x0[3]], "n_star", "not finite"),
        ([x0[0], -1.0, x0[2], x0[3]], "T_star", "= -1 is invalid"),
        ([x0[0], 0.0, x0[2], x0[3]], "T_star", "= 0 is invalid"),
        ([x0[0], x0[1], -1e-3, x0[3]], "dq2_star", "is invalid"),
        (
            [x0[0], x0[1], f64::INFINITY, x0[3]],
            "dq2_star",
            "not finite",
        ),
        ([-0.1, x0[1], x0[2], x0[3]], "n_star", "invalid"),
        ([n0 * 1.01, x0[1], x0[2], x0[3]], "n_star", "invalid"),
        // n_star above the monomer density: aggregates lighter than a monomer.
        ([x0[0], x0[1], x0[2], 0.9 * n0], "n_star", "invalid"),
        (
            [x0[0], x0[1], x0[2], -1.0],
            "monomer_density_star",
            "invalid",
        ),
        (
            [x0[0], x0[1], x0[2], f64::NAN],
            "monomer_density_star",
            "not finite",
        ),
    ] {
        assert_eq!(f.set_continuous_states(&x), ERROR, "{x:?}");
        let m = f.last_message();
        assert!(
            m.contains(&format!("continuous state {name}")) && m.contains(what),
            "{x:?}: {m}"
        );
        assert!(m.contains("valid: "), "{m}");
        assert_eq!(f.get_continuous_states(NX), (OK, x0.clone()), "{x:?}");
        let (s, dx) = f.get_derivatives(NX);
        assert!(s == OK && dx.iter().all(|v| v.is_finite()));
    }
    // An importer's difference quotient just above n0 (√ε relative) is evaluated.
    assert_eq!(
        f.set_continuous_states(&[x0[0] * (1.0 + 1.5e-8), x0[1], x0[2], x0[3]]),
        OK,
        "{}",
        f.last_message()
    );
    assert!(f.get_derivatives(NX).1.iter().all(|v| v.is_finite()));
}

#[test]
fn the_table_variant_refuses_states_at_or_past_its_pole() {
    let f = me_fmu();
    set_scene(&f, 2, true);
    me_in_continuous_time(&f);
    let x0 = f.get_continuous_states(NX).1;
    let rhs = KineticRhs::new(&params(Variant::Table, true)).unwrap();
    // B = K dq2/(T d): dq2 for B = 0.999 (accepted) and B = 1, 1.5 (refused).
    let dq2_for = |b: f64| b * x0[1] * rhs.diameter(x0[0]) / 1.0;
    let below = [x0[0], x0[1], dq2_for(0.999), x0[3]];
    assert!(rhs.bjerrum(&[below[0], below[1], below[2]]) < 1.0);
    assert_eq!(f.set_continuous_states(&below), OK, "{}", f.last_message());
    let (s, dx) = f.get_derivatives(NX);
    assert!(s == OK && dx.iter().all(|v| v.is_finite()), "{dx:?}");
    for b in [1.0, 1.5] {
        let y = [x0[0], x0[1], dq2_for(b) * (1.0 + 1e-12), x0[3]];
        assert_eq!(f.set_continuous_states(&y), ERROR);
        let m = f.last_message();
        assert!(m.contains("B = ") && m.contains("pole at B = 1"), "{m}");
        assert_eq!(f.get_continuous_states(NX).1, below.to_vec());
    }
    // The integrals variant is defined there.
    let f = me_fmu();
    me_in_continuous_time(&f);
    assert_eq!(
        f.set_continuous_states(&[x0[0], x0[1], dq2_for(1.5), x0[3]]),
        OK,
        "{}",
        f.last_message()
    );
    assert!(f.get_derivatives(NX).1.iter().all(|v| v.is_finite()));
}

#[test]
fn model_exchange_fmu_states_round_trip_and_stay_model_exchange() {
    let f = me_fmu();
    me_in_continuous_time(&f);
    let y = [0.1, 0.2, 0.003, 0.15];
    assert_eq!(f.set_time(2.5), OK);
    assert_eq!(f.set_continuous_states(&y), OK);
    let (s, state) = f.get_state();
    assert_eq!(s, OK, "{}", f.last_message());
    let (s, bytes) = f.serialize(&state);
    assert_eq!(s, OK, "{}", f.last_message());
    // Move on, then restore in place.
    assert_eq!(f.set_continuous_states(&[0.05, 0.1, 0.004, 0.15]), OK);
    assert_eq!(f.set_state(&state), OK, "{}", f.last_message());
    assert_eq!(f.get_continuous_states(NX).1, y.to_vec());
    assert_eq!(f.last_successful_time().1, 2.5);
    // Deserialized into a fresh ME instance: same states, derivatives, phase (continuous time).
    let g = me_fmu();
    let (s, restored) = g.deserialize(&bytes);
    assert_eq!(s, OK, "{}", g.last_message());
    assert_eq!(g.set_state(&restored), OK, "{}", g.last_message());
    assert_eq!(g.get_continuous_states(NX).1, y.to_vec());
    assert_eq!(g.get_derivatives(NX).1, f.get_derivatives(NX).1);
    assert_eq!(g.completed_integrator_step().0, OK);
    // A co-simulation instance refuses a Model Exchange state, and the reverse.
    let cs = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).unwrap();
    let (_, for_cs) = cs.deserialize(&bytes);
    assert_eq!(cs.set_state(&for_cs), ERROR);
    assert!(
        cs.last_message()
            .contains("taken by a Model Exchange instance"),
        "{}",
        cs.last_message()
    );
    let (_, cs_state) = cs.get_state();
    assert_eq!(g.set_state(&cs_state), ERROR);
    // A tampered ME part (a negative T_star) with a fixed checksum is refused naming T_star.
    assert!(tampered_temperature_is_refused(&g, &bytes));
    for s in [state, restored] {
        f.free_state(s);
    }
    cs.free_state(for_cs);
    cs.free_state(cs_state);
}

/// Rewrites T_star in the ME part of a serialized state to -1 (found by its bytes), fixes the
/// checksum, and checks that deserialization refuses it naming T_star.
fn tampered_temperature_is_refused(f: &Importer, bytes: &[u8]) -> bool {
    let t = 0.2f64.to_le_bytes();
    let Some(at) = bytes.windows(8).position(|w| w == t) else {
        return false;
    };
    let mut b = bytes.to_vec();
    b[at..at + 8].copy_from_slice(&(-1.0f64).to_le_bytes());
    let n = b.len() - 8;
    let sum = chargedgas::fmi::instance::checksum(&b[..n]);
    b[n..].copy_from_slice(&sum.to_le_bytes());
    let (s, state) = f.deserialize(&b);
    let refused = s == ERROR && f.last_message().contains("T_star");
    if !state.is_null() {
        f.free_state(state);
    }
    refused
}

#[test]
fn the_md_model_answers_not_supported_to_every_model_exchange_method() {
    // Unreachable through the C API (fmi2Instantiate refuses fmi2ModelExchange for the MD FMU);
    // the trait's defaults still answer cleanly.
    let mut p = ParameterValues::defaults(&md::DESCRIPTION);
    assert!(p.set(md::Var::N as u32, Value::Integer(8)));
    let mut m = md::MdFmu::new(&p, 0.0).expect("a small MD model");
    let errors = [
        m.continuous_states().err(),
        m.set_continuous_states(&[1.0; 3]).err(),
        m.set_time(0.0).err(),
        m.derivatives().err(),
        m.nominals().err(),
    ];
    for e in errors {
        let e = e.expect("refused");
        assert!(
            e.0.contains("ChargedGasMD does not support Model Exchange"),
            "{}",
            e.0
        );
    }
}

#[test]
fn a_classical_runge_kutta_loop_through_the_c_api_reaches_the_co_simulation_state() {
    // The importer's side of Model Exchange in a few lines: RK4 on fmi2SetTime,
    // fmi2SetContinuousStates, fmi2GetDerivatives to t* = 100, against co-simulation at
    // rtol = 1e-12. The charge rate has a sqrt(dq2) term, so the solution is not smooth at the
    // neutral start: on a uniform mesh RK4 converges at about first order (measured deviation
    // of n_star 1.7e-5, 5.9e-6, 2.1e-6, 2.6e-7 for 1000 … 16 000 steps); the mesh is graded
    // towards t = 0 instead, t_i = t_end (i/N)^4, and converges at fourth order: largest
    // relative deviation 2.6e-8, 1.6e-9, 1.0e-10, 6.7e-12 for N = 250, 500, 1000, 2000.
    let t_end = 100.0 * t_ref();
    let steps = 2000;
    let f = me_fmu();
    me_in_continuous_time(&f);
    let mut x = f.get_continuous_states(NX).1;
    let rate = |t: f64, x: &[f64]| {
        assert_eq!(f.set_time(t), OK, "{}", f.last_message());
        assert_eq!(f.set_continuous_states(x), OK, "{}", f.last_message());
        let (s, dx) = f.get_derivatives(NX);
        assert_eq!(s, OK, "{}", f.last_message());
        dx
    };
    let axpy = |x: &[f64], a: f64, k: &[f64]| -> Vec<f64> {
        x.iter().zip(k).map(|(x, k)| x + a * k).collect()
    };
    let mesh = |i: usize| t_end * (i as f64 / steps as f64).powi(4);
    for i in 0..steps {
        let (t, h) = (mesh(i), mesh(i + 1) - mesh(i));
        let k1 = rate(t, &x);
        let k2 = rate(t + h / 2.0, &axpy(&x, h / 2.0, &k1));
        let k3 = rate(t + h / 2.0, &axpy(&x, h / 2.0, &k2));
        let k4 = rate(t + h, &axpy(&x, h, &k3));
        for j in 0..NX {
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    let cs = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).unwrap();
    assert_eq!(cs.set_real(&[kinetic::Var::Rtol as u32], &[1e-12]), OK);
    assert_eq!(cs.initialize(None), OK);
    assert_eq!(cs.do_step(0.0, t_end), OK, "{}", cs.last_message());
    let (_, reference) = cs.get_real(&[
        kinetic::Var::NStar as u32,
        kinetic::Var::TemperatureStar as u32,
        kinetic::Var::Dq2Star as u32,
        kinetic::Var::MonomerDensityStar as u32,
    ]);
    let worst = (0..NX)
        .map(|j| ((x[j] - reference[j]) / reference[j]).abs())
        .fold(0.0, f64::max);
    println!("RK4, {steps} graded steps: largest relative deviation from CS {worst:.1e}");
    for j in 0..NX {
        assert!(
            close(x[j], reference[j], 1e-9),
            "state {j}: RK4 {} vs CS {}",
            x[j],
            reference[j]
        );
    }
    // It moved: T fell from 1/3, charge appeared, aggregates formed.
    assert!(
        x[1] < 0.2 && x[2] > 0.0 && x[0] < 0.9 * f.get_nominals(NX).1[0],
        "{x:?}"
    );
}
