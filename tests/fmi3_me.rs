//! FMI 3.0 Model Exchange of the kinetic FMU through the exported `fmi3*` entry points
//! (docs/fmi.md, "FMI 3.0"): the same instance machinery as FMI 2.0 Model Exchange, so the
//! states, derivatives, nominals and outputs equal the 2.0 ones bit for bit; the 3.0 state
//! machine refuses calls out of order or on the wrong interface, wrong array lengths and bad
//! states with messages naming the 3.0 function and argument, and changes nothing; FMU states
//! round-trip (also between 2.0 and 3.0); an importer's RK4 loop lands on the 2.0 loop's values.

use chargedgas::fmi::c_types::{fmi2Status, fmi3Status};
use chargedgas::fmi::importer::Importer;
use chargedgas::fmi::importer3::Importer3;
use chargedgas::fmus::{kinetic, md, FMU_TYPES};

const OK: fmi3Status = fmi3Status::OK;
const ERROR: fmi3Status = fmi3Status::Error;
const NX: usize = 4;
const GUID: &str = kinetic::DESCRIPTION.guid;

fn me3() -> Importer3 {
    Importer3::model_exchange(&FMU_TYPES, GUID).expect("fmi3InstantiateModelExchange")
}

fn me2() -> Importer {
    Importer::model_exchange(&FMU_TYPES, GUID).expect("fmi2Instantiate(fmi2ModelExchange)")
}

/// Instantiated → initialization → event mode (one discrete-state update, nothing to do) →
/// continuous-time mode, as an FMI 3.0 importer does.
fn into_continuous_time3(f: &Importer3) {
    assert_eq!(f.initialize(Some(47.8)), OK, "{}", f.last_message());
    let (s, u) = f.update_discrete_states();
    assert_eq!(s, OK, "{}", f.last_message());
    assert!(
        !(u.discrete_states_need_update
            || u.terminate_simulation
            || u.nominals_of_continuous_states_changed
            || u.values_of_continuous_states_changed
            || u.next_event_time_defined),
        "{u:?}"
    );
    assert_eq!(f.enter_continuous_time_mode(), OK, "{}", f.last_message());
}

/// The same for the 2.0 instance.
fn into_continuous_time2(f: &Importer) {
    assert_eq!(f.initialize(Some(47.8)), fmi2Status::OK);
    assert_eq!(f.new_discrete_states().0, fmi2Status::OK);
    assert_eq!(f.enter_continuous_time_mode(), fmi2Status::OK);
}

/// Every Real output, derivative and calculated parameter of the kinetic table.
fn real_readouts() -> Vec<u32> {
    use chargedgas::fmi::description::{Causality, Kind};
    (0..kinetic::DESCRIPTION.variables.len() as u32)
        .filter(|&vr| {
            let v = &kinetic::DESCRIPTION.variables[vr as usize];
            matches!(v.kind, Kind::Real { .. })
                && matches!(
                    v.causality,
                    Causality::Output | Causality::CalculatedParameter | Causality::Local
                )
        })
        .collect()
}

/// Bit patterns, so that -0.0 and 0.0 differ and NaN equals itself.
fn bits(x: &[f64]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

/// Asserts that the 2.0 and the 3.0 instance give the same states, derivatives, nominals and
/// readouts, bit for bit.
fn same_numbers(f2: &Importer, f3: &Importer3, what: &str) {
    let (s2, x2) = f2.get_continuous_states(NX);
    let (s3, x3) = f3.get_continuous_states(NX);
    assert_eq!(
        (s2, s3),
        (fmi2Status::OK, OK),
        "{what}: {}",
        f3.last_message()
    );
    assert_eq!(bits(&x2), bits(&x3), "{what}: states");
    let (s2, dx2) = f2.get_derivatives(NX);
    let (s3, dx3) = f3.get_derivatives(NX);
    assert_eq!((s2, s3), (fmi2Status::OK, OK), "{what}");
    assert_eq!(bits(&dx2), bits(&dx3), "{what}: derivatives");
    assert!(dx3.iter().any(|&v| v != 0.0), "{what}: {dx3:?}");
    assert_eq!(
        bits(&f2.get_nominals(NX).1),
        bits(&f3.get_nominals(NX).1),
        "{what}: nominals"
    );
    let vrs = real_readouts();
    let (s2, r2) = f2.get_real(&vrs);
    let (s3, r3) = f3.get_float64(&vrs);
    assert_eq!(
        (s2, s3),
        (fmi2Status::OK, OK),
        "{what}: {}",
        f3.last_message()
    );
    assert_eq!(bits(&r2), bits(&r3), "{what}: outputs");
}

#[test]
fn derivatives_equal_the_fmi2_ones_bit_for_bit_at_the_start_and_at_a_set_state() {
    let variant = kinetic::Var::Variant as u32;
    let aggregation = kinetic::Var::Aggregation as u32;
    // The scenes of tests/fmi_me.rs: integrals, restitution only, the paper's table.
    for (code, agg) in [(1, true), (1, false), (2, true)] {
        let (f2, f3) = (me2(), me3());
        assert_eq!(f2.set_integer(&[variant], &[code]), fmi2Status::OK);
        assert_eq!(f2.set_boolean(&[aggregation], &[agg]), fmi2Status::OK);
        // FMI 3.0 sets an enumeration as Int64.
        assert_eq!(f3.set_int64(&[variant], &[i64::from(code)]), OK);
        assert_eq!(f3.set_boolean(&[aggregation], &[agg]), OK);
        into_continuous_time2(&f2);
        into_continuous_time3(&f3);
        let scene = format!("variant {code}, aggregation {agg}");
        same_numbers(&f2, &f3, &format!("{scene}, start state"));
        let x0 = f3.get_continuous_states(NX).1;
        let y = [0.5 * x0[0], 0.05, 0.004, x0[3]];
        assert_eq!(f2.set_time(1.25), fmi2Status::OK);
        assert_eq!(f2.set_continuous_states(&y), fmi2Status::OK);
        assert_eq!(f3.set_time(1.25), OK, "{}", f3.last_message());
        assert_eq!(f3.set_continuous_states(&y), OK, "{}", f3.last_message());
        assert_eq!(f3.get_continuous_states(NX).1, y.to_vec());
        assert_eq!(f3.time(), (OK, 1.25));
        same_numbers(&f2, &f3, &format!("{scene}, set state"));
        // The derivative rows read as Float64 are the derivatives.
        let ders = kinetic::DESCRIPTION
            .states()
            .iter()
            .map(|s| s.1)
            .collect::<Vec<_>>();
        assert_eq!(f3.get_float64(&ders).1, f3.get_derivatives(NX).1);
    }
}

#[test]
fn counts_nominals_and_event_indicators() {
    let f = me3();
    // The counts in every phase of a Model Exchange instance.
    assert_eq!(f.number_of_continuous_states(), (OK, NX));
    assert_eq!(f.number_of_event_indicators(), (OK, 0));
    assert_eq!(f.get_nominals(NX).0, OK, "{}", f.last_message());
    into_continuous_time3(&f);
    assert_eq!(f.number_of_continuous_states(), (OK, NX));
    assert_eq!(f.number_of_event_indicators(), (OK, 0));
    assert_eq!(f.get_event_indicators(0).0, OK);
    assert_eq!(f.get_event_indicators(1).0, ERROR);
    let m = f.last_message();
    assert!(
        m.contains("fmi3GetEventIndicators") && m.contains("nEventIndicators = 1"),
        "{m}"
    );
    let (s, nominal) = f.get_nominals(NX);
    assert_eq!(s, OK);
    assert!(
        nominal.iter().all(|&v| v.is_finite() && v > 0.0),
        "{nominal:?}"
    );
    assert_eq!(f.completed_integrator_step(), (OK, false, false));
}

#[test]
fn the_fmi3_model_exchange_state_machine_refuses_calls_out_of_order() {
    let f = me3();
    let refused = |s: fmi3Status, function: &str| {
        assert_eq!(s, ERROR, "{function} was accepted");
        let m = f.last_message();
        assert!(
            m.contains(function) && m.contains("not allowed in"),
            "{function}: {m}"
        );
        assert!(!m.contains("fmi2"), "a 2.0 name in a 3.0 message: {m}");
    };
    // Instantiated.
    refused(f.set_time(0.0), "fmi3SetTime");
    refused(f.get_derivatives(NX).0, "fmi3GetContinuousStateDerivatives");
    refused(f.enter_event_mode(), "fmi3EnterEventMode");
    refused(
        f.enter_continuous_time_mode(),
        "fmi3EnterContinuousTimeMode",
    );
    refused(f.update_discrete_states().0, "fmi3UpdateDiscreteStates");
    assert_eq!(f.initialize(None), OK, "{}", f.last_message());
    // Event mode (fmi3ExitInitializationMode of Model Exchange ends there).
    let x0 = f.get_continuous_states(NX).1;
    refused(f.set_continuous_states(&x0), "fmi3SetContinuousStates");
    refused(
        f.completed_integrator_step().0,
        "fmi3CompletedIntegratorStep",
    );
    assert_eq!(f.set_time(0.0), OK);
    assert_eq!(f.do_step(0.0, 0.1).0, ERROR);
    let m = f.last_message();
    assert!(m.contains("fmi3DoStep is a co-simulation function"), "{m}");
    assert_eq!(f.enter_continuous_time_mode(), OK);
    // Continuous-time mode.
    refused(f.update_discrete_states().0, "fmi3UpdateDiscreteStates");
    refused(
        f.enter_continuous_time_mode(),
        "fmi3EnterContinuousTimeMode",
    );
    assert_eq!(
        f.set_float64(&[kinetic::Var::Phi as u32], &[0.1]),
        ERROR,
        "a parameter in continuous-time mode"
    );
    assert!(f.last_message().contains("phi"), "{}", f.last_message());
    assert_eq!(f.enter_event_mode(), OK);
    assert_eq!(f.update_discrete_states().0, OK);
    assert_eq!(f.terminate(), OK);
    // Terminated: reads remain, the transitions do not.
    assert_eq!(f.get_derivatives(NX).0, OK);
    refused(f.set_time(1.0), "fmi3SetTime");
    refused(f.enter_event_mode(), "fmi3EnterEventMode");
    // Reset goes back to instantiated, still Model Exchange.
    assert_eq!(f.reset(), OK);
    into_continuous_time3(&f);
    // Array lengths are the number of states, named with their 3.0 argument.
    assert_eq!(f.get_derivatives(2).0, ERROR);
    let m = f.last_message();
    assert!(
        m.contains("fmi3GetContinuousStateDerivatives")
            && m.contains("nContinuousStates = 2")
            && m.contains("n_star, T_star, dq2_star, monomer_density_star"),
        "{m}"
    );
    let x = f.get_continuous_states(NX).1;
    assert_eq!(f.set_continuous_states(&[1.0; 5]), ERROR);
    assert_eq!(f.get_nominals(3).0, ERROR);
    assert_eq!(f.get_continuous_states(NX).1, x);
    // Times before the start, or not finite, are refused; the time stays.
    for t in [-1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(f.set_time(t), ERROR, "t = {t}");
        assert!(f.last_message().contains("time = "), "{}", f.last_message());
        assert_eq!(f.time(), (OK, 0.0));
    }
}

#[test]
fn model_exchange_functions_are_refused_by_co_simulation_and_by_the_md_fmu() {
    let cs = Importer3::co_simulation(&FMU_TYPES, GUID).unwrap();
    assert_eq!(cs.initialize(None), OK);
    let calls: [(&dyn Fn() -> fmi3Status, &str); 7] = [
        (&|| cs.set_time(0.0), "fmi3SetTime"),
        (
            &|| cs.get_derivatives(NX).0,
            "fmi3GetContinuousStateDerivatives",
        ),
        (
            &|| cs.get_continuous_states(NX).0,
            "fmi3GetContinuousStates",
        ),
        (
            &|| cs.set_continuous_states(&[1.0; NX]),
            "fmi3SetContinuousStates",
        ),
        (
            &|| cs.get_nominals(NX).0,
            "fmi3GetNominalsOfContinuousStates",
        ),
        (
            &|| cs.number_of_continuous_states().0,
            "fmi3GetNumberOfContinuousStates",
        ),
        (
            &|| cs.completed_integrator_step().0,
            "fmi3CompletedIntegratorStep",
        ),
    ];
    for (call, name) in calls {
        assert_eq!(call(), ERROR, "{name}");
        let m = cs.last_message();
        assert!(
            m.contains(name) && m.contains("is a Model Exchange function"),
            "{m}"
        );
    }
    // Event mode does not exist in this co-simulation.
    assert_eq!(cs.enter_event_mode(), ERROR);
    assert!(cs.last_message().contains("hasEventMode = false"));
    assert_eq!(cs.update_discrete_states().0, ERROR);
    assert!(cs.last_message().contains("hasEventMode = false"));
    // It still steps.
    assert_eq!(cs.do_step(0.0, 0.0478), (OK, 0.0478));
    // The MD FMU declares no ModelExchange: instantiation refuses it with a message.
    let log = Importer3::try_instantiate(&FMU_TYPES, md::DESCRIPTION.guid, true)
        .err()
        .expect("MD Model Exchange refused");
    assert!(
        log.messages.iter().any(|(s, _, m)| *s == ERROR
            && m.contains("fmi3InstantiateModelExchange")
            && m.contains("ChargedGasMD")
            && m.contains("co-simulation only")),
        "{log:?}"
    );
    assert!(Importer3::co_simulation(&FMU_TYPES, md::DESCRIPTION.guid).is_some());
    // An unknown token is refused naming the known ones.
    let log = Importer3::try_instantiate(&FMU_TYPES, "{nope}", true)
        .err()
        .expect("refused");
    assert!(
        log.messages.iter().any(|(_, _, m)| m.contains(GUID)),
        "{log:?}"
    );
}

#[test]
fn a_bad_state_is_refused_naming_it_and_changes_nothing() {
    let f = me3();
    into_continuous_time3(&f);
    let x0 = f.get_continuous_states(NX).1;
    let dx0 = f.get_derivatives(NX).1;
    for (x, name) in [
        ([x0[0], -1.0, x0[2], x0[3]], "T_star"),
        ([f64::NAN, x0[1], x0[2], x0[3]], "n_star"),
        ([x0[0], x0[1], -1e-3, x0[3]], "dq2_star"),
        ([x0[0], x0[1], x0[2], 0.0], "monomer_density_star"),
    ] {
        assert_eq!(f.set_continuous_states(&x), ERROR, "{x:?}");
        let m = f.last_message();
        assert!(
            m.contains("fmi3SetContinuousStates")
                && m.contains(&format!("continuous state {name}"))
                && m.contains("valid: "),
            "{m}"
        );
        assert_eq!(f.get_continuous_states(NX), (OK, x0.clone()));
        assert_eq!(f.get_derivatives(NX), (OK, dx0.clone()));
    }
    // Still usable: a good state is taken.
    let y = [x0[0], 0.5 * x0[1], x0[2], x0[3]];
    assert_eq!(f.set_continuous_states(&y), OK, "{}", f.last_message());
}

#[test]
fn fmu_states_round_trip_in_fmi3_and_between_fmi2_and_fmi3_model_exchange() {
    let f = me3();
    into_continuous_time3(&f);
    let y = [0.1, 0.2, 0.003, 0.15];
    assert_eq!(f.set_time(2.5), OK);
    assert_eq!(f.set_continuous_states(&y), OK);
    let (s, state) = f.get_state();
    assert_eq!(s, OK, "{}", f.last_message());
    let (s, bytes) = f.serialize(&state);
    assert_eq!(s, OK);
    assert_eq!(f.set_continuous_states(&[0.05, 0.1, 0.004, 0.15]), OK);
    assert_eq!(f.set_state(&state), OK, "{}", f.last_message());
    assert_eq!(f.get_continuous_states(NX).1, y.to_vec());
    assert_eq!(f.time(), (OK, 2.5));
    // Into a fresh 3.0 instance: the same states, derivatives, phase (continuous time).
    let g = me3();
    let (s, restored) = g.deserialize(&bytes);
    assert_eq!(s, OK, "{}", g.last_message());
    assert_eq!(g.set_state(&restored), OK, "{}", g.last_message());
    assert_eq!(g.get_continuous_states(NX).1, y.to_vec());
    assert_eq!(g.get_derivatives(NX).1, f.get_derivatives(NX).1);
    assert_eq!(g.completed_integrator_step().0, OK);
    // The blob is the 2.0 one: a 2.0 Model Exchange instance continues from it, and back.
    let h = me2();
    let (s, for2) = h.deserialize(&bytes);
    assert_eq!(s, fmi2Status::OK, "{}", h.last_message());
    assert_eq!(h.set_state(&for2), fmi2Status::OK);
    assert_eq!(
        bits(&h.get_derivatives(NX).1),
        bits(&g.get_derivatives(NX).1)
    );
    let (_, from2) = h.get_state();
    let (_, bytes2) = h.serialize(&from2);
    assert_eq!(bytes2, bytes);
    // A co-simulation instance refuses a Model Exchange state.
    let cs = Importer3::co_simulation(&FMU_TYPES, GUID).unwrap();
    let (s, for_cs) = cs.deserialize(&bytes);
    assert_eq!(s, OK);
    assert_eq!(cs.set_state(&for_cs), ERROR);
    assert!(
        cs.last_message()
            .contains("taken by a Model Exchange instance"),
        "{}",
        cs.last_message()
    );
    for s in [state, restored] {
        f.free_state(s);
    }
    cs.free_state(for_cs);
    h.free_state(for2);
    h.free_state(from2);
}

/// Classical RK4 to `t_end` on a mesh graded towards t = 0 (t_i = t_end (i/N)^4; the neutral
/// start is not smooth, tests/fmi_me.rs), with `rate(t, x)` the importer's derivative call.
fn rk4(mut rate: impl FnMut(f64, &[f64]) -> Vec<f64>, x0: Vec<f64>, t_end: f64) -> Vec<f64> {
    let steps = 500;
    let axpy = |x: &[f64], a: f64, k: &[f64]| -> Vec<f64> {
        x.iter().zip(k).map(|(x, k)| x + a * k).collect()
    };
    let mesh = |i: usize| t_end * (i as f64 / steps as f64).powi(4);
    let mut x = x0;
    for i in 0..steps {
        let (t, h) = (mesh(i), mesh(i + 1) - mesh(i));
        let k1 = rate(t, &x);
        let k2 = rate(t + h / 2.0, &axpy(&x, h / 2.0, &k1));
        let k3 = rate(t + h / 2.0, &axpy(&x, h / 2.0, &k2));
        let k4 = rate(t + h, &axpy(&x, h, &k3));
        for j in 0..x.len() {
            x[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
    }
    x
}

#[test]
fn an_rk4_loop_through_the_fmi3_c_api_lands_on_the_fmi2_loops_values() {
    let t_end = 0.478; // t* = 100 at the default scales
    let f2 = me2();
    into_continuous_time2(&f2);
    let x2 = rk4(
        |t, x| {
            assert_eq!(f2.set_time(t), fmi2Status::OK);
            assert_eq!(f2.set_continuous_states(x), fmi2Status::OK);
            f2.get_derivatives(NX).1
        },
        f2.get_continuous_states(NX).1,
        t_end,
    );
    let f3 = me3();
    into_continuous_time3(&f3);
    let x0 = f3.get_continuous_states(NX).1;
    let x3 = rk4(
        |t, x| {
            assert_eq!(f3.set_time(t), OK, "{}", f3.last_message());
            assert_eq!(f3.set_continuous_states(x), OK, "{}", f3.last_message());
            assert_eq!(f3.completed_integrator_step().0, OK);
            let (s, dx) = f3.get_derivatives(NX);
            assert_eq!(s, OK, "{}", f3.last_message());
            dx
        },
        x0.clone(),
        t_end,
    );
    assert_eq!(bits(&x3), bits(&x2));
    // It moved: T fell, charge appeared, aggregates formed.
    assert!(
        x3[1] < 0.6 * x0[1] && x3[2] > 0.0 && x3[0] < 0.9 * x0[0],
        "{x0:?} -> {x3:?}"
    );
}
