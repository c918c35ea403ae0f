//! The kinetic model integrated in time (paper Eqs. 5–8 through `KineticSim`): Haff's closed
//! form, the hard cases of the design note (`../shared/design/kinetic-model.md`), tolerance
//! proportionality, exact stops, save/restore, typed errors. How the model is integrated and
//! the measured numbers: `docs/kinetic-integration.md`.

use chargedgas::kinetic::{KineticError, KineticIntegrator, KineticParams, KineticSim, Variant};
use std::f64::consts::PI;

#[allow(dead_code)]
#[path = "../examples/kinetic_integrator_scan.rs"]
mod scan;

/// `count` log-spaced times from 1e-2 to `t_end` (the dynamics span decades).
fn log_times(count: usize, t_end: f64) -> Vec<f64> {
    (0..count)
        .map(|i| 1e-2 * (t_end / 1e-2_f64).powf(i as f64 / (count - 1) as f64))
        .map(|t| t.min(t_end))
        .collect()
}

/// Runs to each time, checking the exact landing, finiteness and B in the variant's domain;
/// returns (n, T, ⟨δq²⟩, B) at each time.
fn run(params: &KineticParams, times: &[f64]) -> Vec<[f64; 4]> {
    let mut sim = KineticSim::new(params, 0.0).expect("valid parameters");
    let mut out = Vec::new();
    for &t in times {
        sim.advance_to(t)
            .unwrap_or_else(|e| panic!("{params:?} failed at t = {t}: {e}"));
        assert_eq!(sim.time(), t, "the simulation must land exactly on t");
        let o = sim.observables();
        for (name, x) in [
            ("n", o.n),
            ("T", o.temperature),
            ("dq2", o.dq2),
            ("B", o.bjerrum),
            ("d", o.diameter),
            ("m", o.mass),
        ] {
            assert!(x.is_finite(), "{name} = {x} at t = {t}");
        }
        assert!(o.n > 0.0 && o.temperature > 0.0 && o.dq2 >= 0.0 && o.bjerrum >= 0.0);
        if params.variant == Variant::Table && params.aggregation {
            assert!(
                o.bjerrum < 1.0,
                "table variant stepped past the g5 pole: B = {}",
                o.bjerrum
            );
        }
        out.push([o.n, o.temperature, o.dq2, o.bjerrum]);
    }
    out
}

/// max over times and over n, T, ⟨δq²⟩ of the relative deviation from `reference`.
fn max_relative_error(got: &[[f64; 4]], reference: &[[f64; 4]]) -> f64 {
    got.iter()
        .zip(reference)
        .flat_map(|(g, r)| (0..3).map(move |k| ((g[k] - r[k]) / r[k]).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn table_without_charge_follows_haff_closed_form_to_1e_9() {
    // K = 0: B = 0 for all t, so (3/2)dT/dt = −n0² T^{8/5} g2(0) with g2(0) = (π/2)C^T_res and
    // T(t) = [T0^{−3/5} + (π/5) C^T_res n0² t]^{−5/3}; C^T_res = 80·2^{1/5} C_ε/(21√π) (Table I,
    // monomers m = d = 1). Charge exchange stays on (⟨δq²⟩ grows, B does not).
    let p = KineticParams {
        coulomb_strength: 0.0,
        variant: Variant::Table,
        rtol: 1e-12,
        ..Default::default()
    };
    let sim = KineticSim::new(&p, 0.0).unwrap();
    let c_res = 80.0 * 2f64.powf(0.2) * sim.series_coefficient() / (21.0 * PI.sqrt());
    let n0 = p.initial_number_density();
    let haff = |t: f64| {
        (p.initial_temperature.powf(-0.6) + PI / 5.0 * c_res * n0 * n0 * t).powf(-5.0 / 3.0)
    };
    // Many times over [0, 1e4]: log-spaced from 1e-2 plus an equidistant grid, merged.
    let mut times = log_times(80, 1e4);
    times.extend((1..=40).map(|k| 250.0 * k as f64));
    times.sort_by(f64::total_cmp);
    times.dedup();
    let got = run(&p, &times);
    let mut worst = 0.0f64;
    for (t, g) in times.iter().zip(&got) {
        worst = worst.max((g[1] / haff(*t) - 1.0).abs());
        assert_eq!(g[3], 0.0, "B must stay 0 without Coulomb");
        assert!((g[0] / n0 - 1.0).abs() <= 1e-12, "n must stay n0: {}", g[0]);
    }
    assert!(worst <= 1e-9, "worst relative error of T {worst:e}");
    // The closed form of the model itself agrees with the one derived here.
    let rhs = chargedgas::kinetic::KineticRhs::new(&p).unwrap();
    for &t in &[0.0, 1.0, 1e4] {
        let model = rhs.haff_temperature(t).unwrap();
        assert!((model / haff(t) - 1.0).abs() <= 1e-14, "t = {t}");
    }
}

#[test]
fn hard_cases_run_to_1e4_without_nan_and_inside_the_domain() {
    let times = log_times(100, 1e4);
    let cases = [
        // Stiff approach to the g5 pole (B → 1 from below).
        KineticParams {
            variant: Variant::Table,
            charge_exchange: 30.0,
            ..Default::default()
        },
        // Strong charging, integrals variant.
        KineticParams {
            charge_exchange: 30.0,
            coulomb_strength: 5.0,
            ..Default::default()
        },
        KineticParams {
            aggregation: false,
            charge_exchange: 3.0,
            ..Default::default()
        },
        // The defaults of both variants start at exactly B = 0 and ⟨δq²⟩ = 0.
        KineticParams::default(),
        KineticParams {
            variant: Variant::Table,
            ..Default::default()
        },
    ];
    for p in cases {
        let sim = KineticSim::new(&p, 0.0).unwrap();
        assert_eq!(sim.state()[2], 0.0, "neutral start");
        assert_eq!(sim.observables().bjerrum, 0.0, "B = 0 at the start");
        let out = run(&p, &times);
        assert!(out.last().unwrap()[2] > 0.0, "the gas charges: {p:?}");
    }
}

#[test]
fn table_variant_approaches_the_g5_pole_without_crossing_it() {
    let p = KineticParams {
        variant: Variant::Table,
        charge_exchange: 30.0,
        ..Default::default()
    };
    let out = run(&p, &log_times(100, 1e4));
    let b_max = out.iter().map(|o| o[3]).fold(0.0, f64::max);
    // It gets close (the stiff part), and `run` asserts B < 1 at every output.
    assert!(b_max > 0.97 && b_max < 1.0, "B_max = {b_max}");
}

#[test]
fn strong_charging_spans_time_scales_from_1e_2_to_1e4() {
    let p = KineticParams {
        charge_exchange: 30.0,
        coulomb_strength: 5.0,
        ..Default::default()
    };
    let times = log_times(61, 1e4); // 10 per decade
    let out = run(&p, &times);
    // Relative change per decade of the fastest-moving variable, early and late: the state
    // moves by O(1) within the first decade (t = 1e-2 … 1e-1) and still moves in the last.
    let change = |a: &[f64; 4], b: &[f64; 4]| {
        (0..3)
            .map(|k| ((b[k] - a[k]) / a[k]).abs())
            .fold(0.0, f64::max)
    };
    let first_decade = change(&out[0], &out[10]);
    let last_decade = change(&out[50], &out[60]);
    assert!(
        first_decade > 0.5,
        "first decade: relative change {first_decade}"
    );
    assert!(
        last_decade > 0.1,
        "last decade: relative change {last_decade}"
    );
}

#[test]
fn restitution_only_table_crosses_b_equal_2() {
    let p = KineticParams {
        variant: Variant::Table,
        aggregation: false,
        charge_exchange: 1.0,
        ..Default::default()
    };
    let out = run(&p, &log_times(100, 1e4));
    let b_end = out.last().unwrap()[3];
    assert!(b_end > 2.0, "B reached only {b_end}");
    assert!(out.iter().all(|o| o[0] == out[0][0]), "n must stay fixed");
}

#[test]
fn tightening_rtol_by_100_shrinks_the_global_error_by_30_on_average() {
    // Default scene (integrals), 40 log-spaced outputs 1e-2 … 1e4, reference rtol 1e-13. The
    // measured table (and why 1e-4 → 1e-6 is excluded) is in docs/kinetic-integration.md.
    let times = log_times(40, 1e4);
    let with_rtol = |rtol: f64| KineticParams {
        rtol,
        ..Default::default()
    };
    let reference = run(&with_rtol(1e-13), &times);
    let errors: Vec<(f64, f64)> = [1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
        .iter()
        .map(|&rtol| {
            (
                rtol,
                max_relative_error(&run(&with_rtol(rtol), &times), &reference),
            )
        })
        .collect();
    eprintln!("default scene, 40 outputs: (rtol, max relative error) = {errors:?}");
    // DOP853's error at one rtol depends on where its step-size control happens to land (the
    // 100× ratios of docs/kinetic-integration.md run from 8× to 714×), so each pair is held to
    // ≥ 10× and the four decades 1e-6 → 1e-10 to ≥ 1000×, i.e. 30× per 100× on average.
    let (first, last) = (errors[0].1, errors[4].1);
    assert!(
        first / last >= 1000.0,
        "rtol 1e-6 → 1e-10: error {first:e} → {last:e} (all: {errors:?})"
    );
    for pair in [(0, 2), (1, 3), (2, 4)] {
        let ((loose, e_loose), (tight, e_tight)) = (errors[pair.0], errors[pair.1]);
        assert!(
            e_loose / e_tight >= 10.0,
            "rtol {loose:e} → {tight:e}: error {e_loose:e} → {e_tight:e} (all: {errors:?})"
        );
        // And the error stays within a small multiple of rtol (it is controlled, not lucky).
        assert!(e_tight <= 10.0 * tight, "rtol {tight:e}: error {e_tight:e}");
    }
}

#[test]
fn lands_exactly_on_requested_times_and_repeated_calls_are_no_ops() {
    let p = KineticParams::default();
    let mut sim = KineticSim::new(&p, 2.5).unwrap();
    assert_eq!(sim.time(), 2.5);
    for t in [2.5, 2.5 + 1e-9, 3.0, 7.123456789, 1e3 / 3.0, 1e4] {
        sim.advance_to(t).unwrap();
        assert_eq!(sim.time(), t);
        let before = sim.state();
        sim.advance_to(t).unwrap();
        assert_eq!(
            sim.state(),
            before,
            "advance_to(current time) must not move"
        );
    }
    // Starting later is the same gas, shifted in time (Eqs. 5–7 are autonomous).
    let mut late = KineticSim::new(&p, 100.0).unwrap();
    late.advance_to(110.0).unwrap();
    let mut early = KineticSim::new(&p, 0.0).unwrap();
    early.advance_to(10.0).unwrap();
    for k in 0..3 {
        let (a, b) = (late.state()[k], early.state()[k]);
        assert!(((a - b) / b).abs() < 1e-6, "component {k}: {a} vs {b}");
    }
}

#[test]
fn save_and_restore_continue_bit_identically() {
    let p = KineticParams::default();
    let mut a = KineticSim::new(&p, 0.0).unwrap();
    a.advance_to(50.0).unwrap();
    let blob = a.save().unwrap();
    a.advance_to(500.0).unwrap();
    let mut b = KineticSim::restore(&p, &blob).unwrap();
    assert_eq!(b.time(), 50.0);
    b.advance_to(500.0).unwrap();
    assert_eq!(a.time(), b.time());
    assert_eq!(a.state().map(f64::to_bits), b.state().map(f64::to_bits));
    assert_eq!(a.stats(), b.stats());
    // Unusable blobs and mismatching parameters are errors, not panics.
    assert!(matches!(
        KineticSim::restore(&p, &blob[..blob.len() - 1]),
        Err(KineticError::State(_))
    ));
    assert!(matches!(
        KineticSim::restore(&p, &[]),
        Err(KineticError::State(_))
    ));
    let other_rtol = KineticParams { rtol: 1e-6, ..p };
    assert!(matches!(
        KineticSim::restore(&other_rtol, &blob),
        Err(KineticError::State(_))
    ));
    let other_phi = KineticParams { phi: 0.2, ..p };
    assert!(matches!(
        KineticSim::restore(&other_phi, &blob),
        Err(KineticError::State(_))
    ));
}

#[test]
fn bad_parameters_are_typed_errors_naming_the_parameter() {
    // The one list of bad inputs (src/kinetic/params.rs), generated from the ranges table.
    let d = KineticParams::default;
    for (p, name) in chargedgas::kinetic::params::invalid_examples() {
        match KineticSim::new(&p, 0.0) {
            Err(KineticError::Param(e)) => {
                assert_eq!(e.name, name);
                let msg = e.to_string();
                assert!(msg.contains(name) && msg.contains("valid"), "{msg}");
            }
            other => panic!("{name}: expected a parameter error, got {other:?}"),
        }
    }
    assert!(matches!(
        KineticSim::new(&d(), f64::NAN),
        Err(KineticError::Solve(_))
    ));
    let mut sim = KineticSim::new(&d(), 0.0).unwrap();
    sim.advance_to(1.0).unwrap();
    assert!(matches!(sim.advance_to(0.5), Err(KineticError::Solve(_))));
    assert!(matches!(
        sim.advance_to(f64::NAN),
        Err(KineticError::Solve(_))
    ));
    assert_eq!(sim.time(), 1.0, "a refused call leaves the state alone");
}

#[test]
fn trajectory_interpolates_between_steps_and_lands_on_the_last_time() {
    // Both variants (and a charged table run near the g5 pole): the interpolated outputs agree
    // with landing on every time to within the tolerance, with fewer steps, and the run ends
    // exactly on the last time.
    let times = log_times(100, 1e4);
    for params in [
        KineticParams::default(),
        KineticParams {
            variant: Variant::Table,
            charge_exchange: 30.0,
            ..Default::default()
        },
    ] {
        let landed = run(&params, &times);
        let mut landing = KineticSim::new(&params, 0.0).expect("valid");
        landing.advance_to(1e4).expect("runs");
        let mut sim = KineticSim::new(&params, 0.0).expect("valid");
        let ys = sim.trajectory(&times).expect("runs");
        assert_eq!(sim.time(), 1e4, "ends exactly on the last time");
        assert_eq!(ys[99], sim.state(), "the last output is the state");
        assert_eq!(
            sim.state(),
            landing.state(),
            "one advance to 1e4 and the trajectory take the same steps"
        );
        let got: Vec<[f64; 4]> = ys.iter().map(|y| [y[0], y[1], y[2], 0.0]).collect();
        let deviation = max_relative_error(&got, &landed);
        assert!(
            deviation < 20.0 * params.rtol,
            "{:?}: interpolated outputs deviate by {deviation:.2e} from landing",
            params.variant
        );
        let mut counted = KineticSim::new(&params, 0.0).expect("valid");
        for &t in &times {
            counted.advance_to(t).expect("runs");
        }
        assert!(
            sim.stats().steps < counted.stats().steps,
            "steps: {} interpolated, {} landing",
            sim.stats().steps,
            counted.stats().steps
        );
    }
    // The same checks as advance_to: sorted times, none before the current time.
    let mut sim = KineticSim::new(&KineticParams::default(), 0.0).expect("valid");
    sim.advance_to(1.0).expect("runs");
    for bad in [vec![2.0, 1.5], vec![0.5, 2.0], vec![2.0, f64::NAN]] {
        assert!(
            matches!(sim.trajectory(&bad), Err(KineticError::Solve(_))),
            "times {bad:?} must be refused"
        );
        assert_eq!(sim.time(), 1.0, "a refused call changes nothing");
    }
}

#[test]
fn auto_agrees_with_rodas5p_across_the_parameter_space_for_less_work() {
    // docs/kinetic-integration.md ("Why Auto"): Auto (DOP853 while not stiff, Rodas5P while
    // stiff) and Rodas5P integrate the same model at rtol 1e-8; on the first 60 scenes of
    // examples/kinetic_integrator_scan both run (none fails with one and not the other), they
    // agree to far better than 1e-6, and over all scenes Auto evaluates the right-hand side less
    // often (counting the 3 evaluations of each finite-difference Jacobian).
    let times = scan::output_times(30);
    let (mut work_auto, mut work_rodas) = (0u64, 0u64);
    for p in scan::random_scenes(60) {
        let run = |integrator| {
            scan::run_scene(&p, integrator, &times).unwrap_or_else(|e| panic!("{p:?}: {e}"))
        };
        let (auto, auto_stats) = run(KineticIntegrator::Auto);
        let (rodas, rodas_stats) = run(KineticIntegrator::Rodas5P);
        let deviation = scan::max_deviation(&auto, &rodas);
        assert!(
            deviation < 1e-6,
            "{p:?}: Auto and Rodas5P differ by {deviation:e}"
        );
        work_auto += scan::evaluations(&auto_stats);
        work_rodas += scan::evaluations(&rodas_stats);
    }
    assert!(
        work_auto < work_rodas,
        "f evaluations over the scenes: Auto {work_auto}, Rodas5P {work_rodas}"
    );
}
