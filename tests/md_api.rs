//! The run API: typed errors for bad input, reproducibility (seed, thread count, how a run is cut
//! into calls), deep clone and serde save/restore continuing bit for bit.

use chargedgas::md::{MdError, MdParams, Particles, Simulation};

fn params() -> MdParams {
    MdParams {
        n_particles: 1200,
        phi: 0.3,
        coulomb_strength: 0.0,
        charge_exchange: 0.1,
        seed: 42,
        ..Default::default()
    }
}

fn snapshot(sim: &Simulation) -> Vec<u64> {
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    [x, y, z, vx, vy, vz, sim.charges()]
        .iter()
        .flat_map(|c| c.iter().map(|v| v.to_bits()))
        .collect()
}

#[test]
fn bad_parameters_are_typed_errors_naming_the_parameter() {
    let p = params();
    let cases: Vec<(MdParams, &str)> = vec![
        (
            MdParams {
                n_particles: 0,
                ..p
            },
            "N",
        ),
        (
            MdParams {
                n_particles: 1,
                ..p
            },
            "N",
        ),
        (MdParams { phi: 0.0, ..p }, "phi"),
        (MdParams { phi: -0.1, ..p }, "phi"),
        (MdParams { phi: 0.51, ..p }, "phi"),
        (MdParams { phi: f64::NAN, ..p }, "phi"),
        (
            MdParams {
                elastic_strength: -1.0,
                ..p
            },
            "E",
        ),
        (
            MdParams {
                elastic_strength: 0.0,
                ..p
            },
            "E",
        ),
        (
            MdParams {
                elastic_strength: f64::INFINITY,
                ..p
            },
            "E",
        ),
        (
            MdParams {
                dissipative_strength: -0.1,
                ..p
            },
            "D",
        ),
        (
            MdParams {
                dissipative_strength: f64::NAN,
                ..p
            },
            "D",
        ),
        (
            MdParams {
                coulomb_strength: -1.0,
                ..p
            },
            "K",
        ),
        (
            MdParams {
                charge_exchange: -0.1,
                ..p
            },
            "C_dq",
        ),
        (
            MdParams {
                charge_exchange_exponent: f64::NAN,
                ..p
            },
            "eta",
        ),
        (
            MdParams {
                initial_temperature: 0.0,
                ..p
            },
            "T0_star",
        ),
        (
            MdParams {
                time_step: Some(0.0),
                ..p
            },
            "dt",
        ),
        (
            MdParams {
                time_step: Some(-1e-3),
                ..p
            },
            "dt",
        ),
        (
            MdParams {
                time_step: Some(f64::NAN),
                ..p
            },
            "dt",
        ),
        (MdParams { threads: 0, ..p }, "threads"),
        (
            MdParams {
                coulomb_accuracy: 0.0,
                ..p
            },
            "coulomb_accuracy",
        ),
        // Box edge below 2 diameters.
        (
            MdParams {
                n_particles: 3,
                phi: 0.5,
                ..p
            },
            "N",
        ),
    ];
    for (bad, name) in cases {
        match Simulation::new(&bad) {
            Err(MdError::Param(e)) => {
                assert_eq!(e.name, name);
                let msg = e.to_string();
                assert!(msg.contains(name) && msg.contains("valid"), "{msg}");
            }
            other => panic!("{name}: expected a parameter error, got {other:?}"),
        }
    }
}

#[test]
fn too_dense_to_place_is_an_insertion_error() {
    // Nine spheres in a box of edge 2.11 (φ = 0.5) fit none of the start lattices.
    let p = MdParams {
        n_particles: 9,
        phi: 0.5,
        ..params()
    };
    match Simulation::new(&p) {
        Err(e @ MdError::Insertion { .. }) => {
            let msg = e.to_string();
            assert!(msg.contains("N = 9") && msg.contains("phi = 0.5"), "{msg}");
        }
        other => panic!("expected an insertion error, got {other:?}"),
    }
    // The densest allowed fill works for a meaningful N.
    let dense = Simulation::new(&MdParams {
        n_particles: 2000,
        phi: 0.5,
        ..params()
    })
    .unwrap();
    assert_eq!(dense.contacts(), 0);
}

#[test]
fn bad_particle_data_and_times_are_typed_errors() {
    let p = MdParams {
        n_particles: 2,
        phi: 0.005,
        ..params()
    };
    let good = Particles {
        pos: [vec![1.0, 3.0], vec![1.0, 1.0], vec![1.0, 1.0]],
        vel: [vec![0.1, -0.1], vec![0.0, 0.0], vec![0.0, 0.0]],
        q: vec![0.0, 0.0],
    };
    let mut short = good.clone();
    short.q.pop();
    let mut nan = good.clone();
    nan.vel[1][0] = f64::NAN;
    let mut fast = good.clone();
    fast.vel[0][0] = 1e9;
    for bad in [short, nan, fast] {
        assert!(matches!(
            Simulation::with_particles(&p, bad),
            Err(MdError::State { .. })
        ));
    }
    let mut sim = Simulation::with_particles(&p, good).unwrap();
    sim.advance_to(1.0).unwrap();
    for t in [f64::NAN, f64::INFINITY, 0.5] {
        match sim.advance_to(t) {
            Err(MdError::Param(e)) => assert_eq!(e.name, "t"),
            other => panic!("t = {t}: {other:?}"),
        }
    }
}

#[test]
fn same_seed_same_numbers_other_seed_other_numbers() {
    let run = |seed| {
        let mut sim = Simulation::new(&MdParams { seed, ..params() }).unwrap();
        sim.run_steps(200);
        snapshot(&sim)
    };
    assert_eq!(run(42), run(42));
    assert_ne!(run(42), run(43));
}

#[test]
fn one_and_two_threads_give_bit_identical_trajectories() {
    let run = |threads| {
        let mut sim = Simulation::new(&MdParams {
            threads,
            ..params()
        })
        .unwrap();
        sim.run_steps(400);
        assert!(
            sim.collisions() > 100,
            "too few collisions to mean anything"
        );
        assert!(sim.charges().iter().any(|&q| q != 0.0));
        (
            snapshot(&sim),
            sim.collisions(),
            sim.contact_energy().to_bits(),
        )
    };
    assert_eq!(run(1), run(2));
}

#[test]
fn a_run_does_not_depend_on_how_it_is_cut_into_calls() {
    let mut once = Simulation::new(&params()).unwrap();
    once.advance_to(1.0).unwrap();
    let mut pieces = Simulation::new(&params()).unwrap();
    for k in 1..=10 {
        pieces.advance_to(0.1 * k as f64).unwrap();
    }
    assert_eq!(once.steps_taken(), pieces.steps_taken());
    assert!((once.time() - 1.0).abs() <= 0.5 * once.time_step());
    assert_eq!(snapshot(&once), snapshot(&pieces));
}

#[test]
fn clone_and_serde_restore_continue_bit_for_bit() {
    let mut sim = Simulation::new(&params()).unwrap();
    sim.run_steps(150);
    let text = serde_json::to_string(sim.state()).unwrap();
    let mut restored = Simulation::from_state(serde_json::from_str(&text).unwrap()).unwrap();
    let mut cloned = sim.try_clone().unwrap();
    sim.run_steps(150);
    restored.run_steps(150);
    cloned.run_steps(150);
    assert_eq!(snapshot(&sim), snapshot(&restored));
    assert_eq!(snapshot(&sim), snapshot(&cloned));
    assert_eq!(sim.collisions(), restored.collisions());
    // The copies are independent.
    cloned.run_steps(1);
    assert_ne!(cloned.steps_taken(), sim.steps_taken());
}

#[test]
fn start_state_is_the_design_notes() {
    let p = MdParams {
        n_particles: 800,
        phi: 0.076,
        ..params()
    };
    let sim = Simulation::new(&p).unwrap();
    let l = sim.box_length();
    assert!((800.0 * std::f64::consts::PI / (6.0 * l.powi(3)) - 0.076).abs() < 1e-12);
    assert_eq!(sim.contacts(), 0);
    assert!(sim.charges().iter().all(|&q| q == 0.0));
    assert!(sim.total_momentum().iter().all(|p| p.abs() < 1e-10));
    assert!((sim.temperature() - 1.0 / 3.0).abs() < 1e-12);
    assert!(sim
        .positions()
        .iter()
        .all(|c| c.iter().all(|&x| (0.0..l).contains(&x))));
}
