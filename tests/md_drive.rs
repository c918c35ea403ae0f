//! The MD drive of issue 9 (docs/md-coupling-drive.md): charge relaxation (exact exponential,
//! neutral), dilution (n = n₀e^{−rt}, T ∝ e^{−(2/3)rt}, Coulomb accuracy on the rescaled and the
//! rebuilt box), the monomer source (N = N₀ + S·V·t, no overlap, momentum), heating (energy
//! gain N·heating per time, momentum), the dissipation total, bit-identical restore and thread
//! counts with every drive on, and refusals that keep the state.

use chargedgas::md::coulomb::{rms_force_error, Accelerations, ChargeSet, CoulombSolver, Ewald};
use chargedgas::md::drive::DRIVE_PHI_MAX;
use chargedgas::md::{Drive, MdError, MdParams, Simulation};

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
}

/// A neutral dilute gas without Coulomb and without charge exchange.
fn gas(n: usize, phi: f64) -> MdParams {
    MdParams {
        n_particles: n,
        phi,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        ..MdParams::default()
    }
}

fn variance(q: &[f64]) -> f64 {
    let n = q.len() as f64;
    let mean = q.iter().sum::<f64>() / n;
    q.iter().map(|q| (q - mean).powi(2)).sum::<f64>() / n
}

fn momentum_norm(sim: &Simulation) -> f64 {
    sim.total_momentum()
        .iter()
        .map(|p| p * p)
        .sum::<f64>()
        .sqrt()
}

#[test]
fn initial_charges_have_the_requested_variance_and_no_net_charge() {
    for (n, var) in [(500, 1.0), (1999, 0.03)] {
        let p = MdParams {
            initial_charge_variance: var,
            ..gas(n, 0.05)
        };
        let sim = Simulation::new(&p).expect("sim");
        assert_eq!(sim.total_charge(), 0.0, "N = {n}");
        let v = variance(sim.charges());
        assert!(
            (v / var - 1.0).abs() < 1e-8,
            "N = {n}: variance {v} for {var}"
        );
        // Reproducible from the seed, different for another seed.
        let again = Simulation::new(&p).expect("sim");
        assert_eq!(sim.charges(), again.charges());
        let other = Simulation::new(&MdParams { seed: 2, ..p }).expect("sim");
        assert_ne!(sim.charges(), other.charges());
    }
    // The default start is uncharged, as before.
    let sim = Simulation::new(&gas(100, 0.05)).expect("sim");
    assert!(sim.charges().iter().all(|&q| q == 0.0));
}

#[test]
fn charge_relaxation_is_the_exact_exponential_and_keeps_the_box_neutral() {
    for k in [0.0, 1.0] {
        let p = MdParams {
            coulomb_strength: k,
            initial_charge_variance: 0.5,
            mts_interval: 1,
            ..gas(600, 0.05)
        };
        let mut sim = Simulation::new(&p).expect("sim");
        let v0 = variance(sim.charges());
        let r = 0.7;
        sim.set_drive(Drive {
            charge_relaxation: r,
            ..Drive::default()
        })
        .expect("drive");
        sim.advance_to(1.5).expect("run");
        let t = sim.time();
        let v = variance(sim.charges());
        let expected = v0 * (-2.0 * r * t).exp();
        assert!(
            (v / expected - 1.0).abs() < 1e-6,
            "K = {k}: <dq^2> = {v}, closed form {expected}"
        );
        assert_eq!(sim.total_charge(), 0.0, "K = {k}");
    }
}

#[test]
fn dilution_scales_density_and_temperature_exactly_in_a_dilute_elastic_gas() {
    for r in [0.4, -0.4] {
        let p = MdParams {
            dissipative_strength: 0.0,
            ..gas(1000, 0.001)
        };
        let mut sim = Simulation::new(&p).expect("sim");
        let (n0, l0, t0) = (sim.n_particles(), sim.box_length(), sim.temperature());
        sim.set_drive(Drive {
            dilution: r,
            ..Drive::default()
        })
        .expect("drive");
        sim.advance_to(2.0).expect("run");
        let t = sim.time();
        assert_eq!(sim.n_particles(), n0);
        let density_ratio = (l0 / sim.box_length()).powi(3);
        assert!(
            (density_ratio / (-r * t).exp() - 1.0).abs() < 1e-12,
            "r = {r}: n/n0 = {density_ratio}, e^(-rt) = {}",
            (-r * t).exp()
        );
        assert!(
            (sim.filling_fraction() / (0.001 * (-r * t).exp()) - 1.0).abs() < 1e-12,
            "phi {}",
            sim.filling_fraction()
        );
        let temp_ratio = sim.temperature() / t0;
        let adiabatic = (-2.0 / 3.0 * r * t).exp();
        // Elastic contacts only store energy for a contact's duration (rare at phi = 0.001).
        assert!(
            (temp_ratio / adiabatic - 1.0).abs() < 2e-3,
            "r = {r}: T/T0 = {temp_ratio}, e^(-2rt/3) = {adiabatic}"
        );
        assert!(momentum_norm(&sim) < 1e-10, "{:?}", sim.total_momentum());
        // Every position lies in the new box.
        let l = sim.box_length();
        assert!(sim
            .positions()
            .iter()
            .all(|x| x.iter().all(|&x| (0.0..l).contains(&x))));
    }
}

/// The simulation's Coulomb accelerations (MTS off, elastic contacts subtracted: those of a
/// K = 0 twin at the same positions) against tight plain Ewald at the current box: the RMS
/// force error in K·q_rms²/d0².
fn coulomb_error(sim: &Simulation) -> f64 {
    assert_eq!(
        sim.params().dissipative_strength,
        0.0,
        "contacts must not see velocities"
    );
    let n = sim.n_particles();
    let mut got = sim.accelerations().map(|a| a.to_vec());
    if sim.contacts() > 0 {
        let twin_params = MdParams {
            coulomb_strength: 0.0,
            phi: sim.filling_fraction(),
            ..*sim.params()
        };
        let [x, y, z] = sim.positions();
        let [vx, vy, vz] = sim.velocities();
        let twin = Simulation::with_particles(
            &twin_params,
            chargedgas::md::Particles {
                pos: [x.to_vec(), y.to_vec(), z.to_vec()],
                vel: [vx.to_vec(), vy.to_vec(), vz.to_vec()],
                q: sim.charges().to_vec(),
            },
        )
        .expect("twin");
        assert_eq!(twin.contacts(), sim.contacts());
        for (g, c) in got.iter_mut().zip(twin.accelerations()) {
            g.iter_mut().zip(c).for_each(|(g, c)| *g -= c);
        }
    }
    let [x, y, z] = sim.positions();
    let mut reference = Ewald::new(sim.box_length(), n, 1e-9).expect("reference");
    let mut r = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let [ax, ay, az] = &mut r;
    reference.add_accelerations(
        ChargeSet {
            x,
            y,
            z,
            q: sim.charges(),
        },
        sim.params().coulomb_strength,
        Accelerations { ax, ay, az },
        &pool(2),
    );
    rms_force_error(&got, &r, sim.charges()) / sim.params().coulomb_strength
}

#[test]
fn the_coulomb_force_stays_accurate_while_the_box_expands_and_shrinks() {
    let accuracy = 1e-4;
    for r in [3.0, -3.0] {
        let p = MdParams {
            coulomb_strength: 1.0,
            dissipative_strength: 0.0,
            initial_charge_variance: 0.05,
            initial_temperature: 1e-4,
            coulomb_accuracy: accuracy,
            mts_interval: 1,
            ..gas(400, 0.01)
        };
        let mut sim = Simulation::new(&p).expect("sim");
        let l0 = sim.box_length();
        let before = coulomb_error(&sim);
        sim.set_drive(Drive {
            dilution: r,
            ..Drive::default()
        })
        .expect("drive");
        // 0.6 % in L: on the rescaled box of the solver built at the start.
        sim.advance_to(0.006).expect("run");
        assert_eq!(sim.coulomb_box_length(), l0, "r = {r}: not rebuilt yet");
        assert_ne!(sim.box_length(), l0);
        let scaled = coulomb_error(&sim);
        // 4 % in L: rebuilt at least once for a newer box.
        sim.advance_to(0.04).expect("run");
        assert_ne!(sim.coulomb_box_length(), l0, "r = {r}: rebuilt");
        let rebuilt = coulomb_error(&sim);
        println!("r = {r}: RMS force error {before:.3e} at the start, {scaled:.3e} rescaled, {rebuilt:.3e} rebuilt (target {accuracy:e})");
        // The solver's own error at the start (its estimate is not exact for this small dilute
        // scene) is the baseline: the rescaled box may add (L_built/L)² ≤ 1.0201, the cold gas
        // moves a little.
        let baseline = before.max(accuracy);
        for e in [scaled, rebuilt] {
            assert!(
                e < 1.1 * baseline,
                "r = {r}: error {e}, baseline {baseline}"
            );
        }
        assert!(before < 1.5 * accuracy, "r = {r}: start error {before}");
    }
}

#[test]
fn the_source_inserts_s_v_t_monomers_without_overlap_and_keeps_the_momentum() {
    let p = gas(300, 0.01);
    let mut sim = Simulation::new(&p).expect("sim");
    let (n0, v) = (sim.n_particles(), sim.box_length().powi(3));
    let s = 2e-3; // S·V = 31 monomers per unit time
    sim.set_drive(Drive {
        monomer_source: s,
        source_temperature: 0.5,
        ..Drive::default()
    })
    .expect("drive");
    let mut checked = 0;
    while sim.time() < 2.0 {
        let before = sim.n_particles();
        sim.run_steps(1);
        let n = sim.n_particles();
        let [x, y, z] = sim.positions();
        let l = sim.box_length();
        for i in before..n {
            checked += 1;
            for j in 0..n {
                if i == j {
                    continue;
                }
                let d = [x[i] - x[j], y[i] - y[j], z[i] - z[j]].map(|d| d - l * (d / l).round());
                let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                assert!(r2 >= 1.0, "inserted {i} overlaps {j}: r = {}", r2.sqrt());
            }
        }
        let expected = n0 as f64 + s * v * sim.time();
        assert!(
            (n as f64 - expected).abs() <= 1.0,
            "t = {}: N = {n}, N0 + S·V·t = {expected}",
            sim.time()
        );
    }
    assert!(checked >= 60, "{checked} insertions");
    assert_eq!(sim.drive_totals().inserted as usize, sim.n_particles() - n0);
    assert!(momentum_norm(&sim) < 1e-10, "{:?}", sim.total_momentum());
    // The inserted monomers are neutral and every per-particle array grew.
    assert_eq!(sim.charges().len(), sim.n_particles());
    assert!(sim.charges().iter().all(|&q| q == 0.0));
}

#[test]
fn heating_feeds_n_heating_per_time_and_conserves_momentum() {
    let heating = 0.1;
    let p = MdParams {
        dissipative_strength: 0.0,
        ..gas(1000, 0.05)
    };
    let mut sim = Simulation::new(&p).expect("sim");
    let e0 = sim.total_energy();
    sim.set_drive(Drive {
        heating,
        ..Drive::default()
    })
    .expect("drive");
    sim.advance_to(5.0).expect("run");
    let (n, t) = (sim.n_particles() as f64, sim.time());
    let gained = sim.total_energy() - e0;
    let injected = sim.drive_totals().heating_energy;
    let expected = n * heating * t;
    // Fluctuation of Σ v·Δv over the run: √(N·steps)·v_rms/√3·σ per component, 3 components.
    let steps = sim.steps_taken() as f64;
    let sigma = (2.0 * heating * sim.time_step() / 3.0).sqrt();
    let v_rms = (3.0 * sim.temperature()).sqrt();
    let spread = (3.0 * n * steps).sqrt() * v_rms / 3f64.sqrt() * sigma;
    println!(
        "gained {gained:.2}, injected {injected:.2}, N·heating·t = {expected:.2} ± {spread:.2}"
    );
    assert!(
        (injected - expected).abs() < 5.0 * spread,
        "injected {injected}, expected {expected} ± {spread}"
    );
    // Elastic gas: the energy gained is what the kicks put in, up to the integrator's error.
    assert!(
        (gained - injected).abs() < 1e-3 * injected,
        "gained {gained}, injected {injected}"
    );
    assert!(momentum_norm(&sim) < 1e-10, "{:?}", sim.total_momentum());
}

#[test]
fn the_dissipation_total_is_the_energy_the_contacts_lost() {
    let mut sim = Simulation::new(&gas(1000, 0.1)).expect("sim");
    let e0 = sim.total_energy();
    sim.advance_to(10.0).expect("run");
    let lost = e0 - sim.total_energy();
    let dissipated = sim.drive_totals().dissipated_energy;
    println!("lost {lost:.4}, dissipated {dissipated:.4}");
    assert!(sim.collisions() > 1000, "{} collisions", sim.collisions());
    assert!(lost > 0.05 * e0, "lost {lost} of {e0}");
    assert!(
        (dissipated / lost - 1.0).abs() < 1e-2,
        "dissipated {dissipated}, lost {lost}"
    );
}

fn all_drives() -> (MdParams, Drive) {
    let p = MdParams {
        n_particles: 400,
        phi: 0.05,
        initial_charge_variance: 0.01,
        adaptive_time_step: true,
        threads: 2,
        ..MdParams::default()
    };
    let d = Drive {
        heating: 0.05,
        charge_relaxation: 0.2,
        dilution: 0.3,
        monomer_source: 5e-3,
        source_temperature: 0.5,
    };
    (p, d)
}

#[test]
fn every_drive_on_restores_bit_for_bit_and_does_not_depend_on_the_thread_count() {
    let (p, d) = all_drives();
    let mut two = Simulation::new(&p).expect("sim");
    two.set_drive(d).expect("drive");
    two.advance_to(0.5).expect("run");
    let saved = bincode::serialize(two.state()).expect("serialize");
    two.advance_to(1.2).expect("run");

    let state: chargedgas::md::MdState = bincode::deserialize(&saved).expect("deserialize");
    let mut one = Simulation::from_state(state.with_threads(1)).expect("restore");
    assert_eq!(one.drive(), &d);
    one.advance_to(1.2).expect("run");

    let (a, b) = (two.state(), one.state());
    assert_eq!(a.clone().with_threads(1), *b, "restored run differs");
    // The same calls on one thread without a restore.
    let mut plain = Simulation::new(&MdParams { threads: 1, ..p }).expect("sim");
    plain.set_drive(d).expect("drive");
    plain.advance_to(0.5).expect("run");
    plain.advance_to(1.2).expect("run");
    assert_eq!(plain.state(), b, "1 thread differs from 2");
    // Every drive did something.
    assert!(two.n_particles() > 400, "N = {}", two.n_particles());
    assert!(two.box_length() > p.box_length());
    assert!(two.drive_totals().heating_energy > 0.0);
    assert!(two.drive_totals().dissipated_energy > 0.0);
    assert_ne!(two.coulomb_box_length(), p.box_length());
}

#[test]
fn bad_drives_are_refused_naming_the_input_and_the_state_is_kept() {
    let mut sim = Simulation::new(&gas(200, 0.05)).expect("sim");
    let good = Drive {
        heating: 0.01,
        ..Drive::default()
    };
    sim.set_drive(good).expect("drive");
    let bad = [
        (
            "heating",
            Drive {
                heating: f64::NAN,
                ..good
            },
        ),
        (
            "heating",
            Drive {
                heating: -1.0,
                ..good
            },
        ),
        (
            "charge_relaxation",
            Drive {
                charge_relaxation: f64::INFINITY,
                ..good
            },
        ),
        (
            "dilution",
            Drive {
                dilution: 100.0,
                ..good
            },
        ),
        (
            "monomer_source",
            Drive {
                monomer_source: -1.0,
                ..good
            },
        ),
        (
            "T_source_star",
            Drive {
                monomer_source: 1e-3,
                source_temperature: -1e-9,
                ..good
            },
        ),
    ];
    for (name, d) in bad {
        match sim.set_drive(d) {
            Err(MdError::Param(e)) => {
                assert_eq!(e.name, name, "{e}");
                assert!(!e.valid.is_empty());
            }
            other => panic!("{name}: {other:?}"),
        }
        assert_eq!(sim.drive(), &good);
    }
    // A compression that would reach phi > DRIVE_PHI_MAX within the run: refused up front.
    let mut dense = Simulation::new(&gas(500, 0.25)).expect("sim");
    dense
        .set_drive(Drive {
            dilution: -1.0,
            ..Drive::default()
        })
        .expect("phi 0.25 may still be compressed a little");
    let before = dense.state().clone();
    match dense.advance_to(1.0) {
        Err(MdError::Param(e)) => {
            assert_eq!(e.name, "dilution", "{e}");
            assert!(e.valid.contains("phi"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(dense.state(), &before, "the refused run changed the state");
    // A short one fits: 0.25·e^{0.1} = 0.276.
    dense.advance_to(0.1).expect("short compression");
    assert!(dense.filling_fraction() > 0.27 && dense.filling_fraction() <= DRIVE_PHI_MAX);
    // run_steps has no error channel: it stops compressing at the maximum and counts the
    // skipped steps.
    let mut stepped = Simulation::new(&gas(500, 0.29)).expect("sim");
    stepped
        .set_drive(Drive {
            dilution: -2.0,
            ..Drive::default()
        })
        .expect("drive");
    stepped.run_steps(400);
    assert!(stepped.filling_fraction() <= DRIVE_PHI_MAX);
    assert!(stepped.filling_fraction() > 0.29);
    assert!(stepped.drive_totals().skipped_dilutions > 0);
    // An expansion beyond the largest box edge (1e6 d0) is refused up front too.
    let mut wide = Simulation::new(&gas(200, 0.05)).expect("sim");
    wide.set_drive(Drive {
        dilution: 10.0,
        ..Drive::default()
    })
    .expect("drive");
    let before = wide.state().clone();
    match wide.advance_to(10.0) {
        Err(MdError::Param(e)) => {
            assert!(e.name == "dilution" && e.valid.contains("box edge"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(wide.state(), &before);
    // Above the maximum no compression or source is accepted at all.
    let mut full = Simulation::new(&gas(500, 0.35)).expect("sim");
    for d in [
        Drive {
            dilution: -0.1,
            ..Drive::default()
        },
        Drive {
            monomer_source: 1e-3,
            ..Drive::default()
        },
    ] {
        assert!(matches!(full.set_drive(d), Err(MdError::Param(_))), "{d:?}");
    }
    full.set_drive(Drive {
        dilution: 0.1,
        ..Drive::default()
    })
    .expect("expansion is fine");
}

#[test]
fn heating_raises_the_speed_the_adaptive_step_sees() {
    use chargedgas::md::drive::heating_speed_margin;
    use chargedgas::md::simulation::adaptive_time_step;
    let p = MdParams {
        adaptive_time_step: true,
        ..gas(300, 0.05)
    };
    let heating = 50.0;
    let mut plain = Simulation::new(&p).expect("sim");
    let mut heated = Simulation::new(&p).expect("sim");
    heated
        .set_drive(Drive {
            heating,
            ..Drive::default()
        })
        .expect("drive");
    let h0 = heated.time_step();
    let [vx, vy, vz] = heated.velocities();
    let v_max = (0..300)
        .map(|i| (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]).sqrt())
        .fold(0.0, f64::max);
    plain.run_steps(1);
    heated.run_steps(1);
    // The first outer step's plan: the fastest monomer plus six deviations of one step's kick.
    let expected = adaptive_time_step(
        p.elastic_strength,
        0.0,
        v_max + heating_speed_margin(heating, h0, 1),
        0.0,
    );
    assert_eq!(heated.time_step(), expected);
    assert!(heated.time_step() < plain.time_step());
}

/// Pairs closer than one diameter, by brute force.
fn touching_pairs(sim: &Simulation) -> usize {
    let [x, y, z] = sim.positions();
    let l = sim.box_length();
    let n = sim.n_particles();
    let mut count = 0;
    for i in 0..n {
        for j in i + 1..n {
            let d = [x[i] - x[j], y[i] - y[j], z[i] - z[j]].map(|d| d - l * (d / l).round());
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < 1.0 {
                count += 1;
            }
        }
    }
    count
}

#[test]
fn a_compressed_box_misses_no_contact() {
    // The neighbour list is kept while its lowered threshold allows (docs/md-coupling-drive.md,
    // "Neighbour list"); every pair in contact must still be found.
    // φ 0.08 → 0.29: the box edge shrinks to 0.65 of its start, enough to bring pairs from
    // beyond the list range (1.5) into contact without any displacement of their own; a cold
    // gas has next to none, so only the compression term of the threshold rebuilds the list.
    let p = MdParams {
        initial_temperature: 1e-6,
        ..gas(800, 0.08)
    };
    let mut sim = Simulation::new(&p).expect("sim");
    sim.set_drive(Drive {
        dilution: -3.0,
        ..Drive::default()
    })
    .expect("drive");
    let builds = sim.neighbour_list_builds();
    let mut seen = 0;
    for k in 1..=40 {
        sim.advance_to(0.0105 * k as f64).expect("run");
        let brute = touching_pairs(&sim);
        assert_eq!(sim.contacts(), brute, "t = {}", sim.time());
        seen += brute;
    }
    assert!(seen > 20, "{seen} contacts seen");
    assert!(
        sim.filling_fraction() > 0.28,
        "phi {}",
        sim.filling_fraction()
    );
    assert!(sim.neighbour_list_builds() > builds);
}

#[test]
fn a_source_at_zero_temperature_inserts_monomers_at_rest() {
    // T_source_star = 0 is in the contract's range (ranges::T_SOURCE_STAR, one range for both
    // FMUs): the engine accepts it and inserts the monomers at rest (the momentum correction
    // of the others is then zero too).
    let p = gas(300, 0.01);
    let mut sim = Simulation::new(&p).expect("sim");
    sim.set_drive(Drive {
        monomer_source: 2e-3,
        source_temperature: 0.0,
        ..Drive::default()
    })
    .expect("T_source = 0 is accepted");
    let momentum = momentum_norm(&sim);
    let mut inserted = 0;
    while inserted == 0 {
        let before = sim.n_particles();
        sim.run_steps(1);
        let [vx, vy, vz] = sim.velocities();
        for i in before..sim.n_particles() {
            assert_eq!([vx[i], vy[i], vz[i]], [0.0; 3], "inserted monomer {i}");
            inserted += 1;
        }
        assert!(sim.time() < 5.0, "nothing inserted");
    }
    assert!((momentum_norm(&sim) - momentum).abs() < 1e-10);
}
