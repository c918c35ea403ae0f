//! Conservation laws in the engine: total charge exactly, momentum to round-off, energy of the
//! elastic gas; the charge exchange acting once per collision (not once per time step).

use chargedgas::md::contact::CHARGE_QUANTUM;
use chargedgas::md::{MdParams, Particles, Simulation};

fn momentum_norm(sim: &Simulation) -> f64 {
    sim.total_momentum()
        .iter()
        .map(|p| p * p)
        .sum::<f64>()
        .sqrt()
}

#[test]
fn charge_is_conserved_exactly_and_momentum_to_round_off_through_many_collisions() {
    let mut sim = Simulation::new(&MdParams {
        n_particles: 1000,
        phi: 0.3,
        coulomb_strength: 0.0,
        charge_exchange: 0.1,
        seed: 7,
        threads: 2,
        ..Default::default()
    })
    .unwrap();
    sim.run_steps(3000);
    println!("collisions: {}", sim.collisions());
    assert!(sim.collisions() > 5000);
    let q = sim.charges();
    let spread = (q.iter().map(|q| q * q).sum::<f64>() / q.len() as f64).sqrt();
    assert!(spread > 0.05, "charges did not spread: {spread}");
    // Every charge is on the 2^-32 grid, so sums are exact in any order.
    assert!(q.iter().all(|&q| (q / CHARGE_QUANTUM).fract() == 0.0));
    assert_eq!(sim.total_charge(), 0.0);
    assert_eq!(q.iter().rev().sum::<f64>(), 0.0);
    // Momentum: pair forces are equal and opposite bit for bit; only the sums round.
    let scale = (2.0 * sim.kinetic_energy()).sqrt();
    assert!(
        momentum_norm(&sim) < 1e-12 * scale.max(1.0),
        "{:?}",
        sim.total_momentum()
    );
}

#[test]
fn elastic_neutral_gas_conserves_energy() {
    let mut sim = Simulation::new(&MdParams {
        n_particles: 1000,
        phi: 0.076,
        dissipative_strength: 0.0,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        seed: 3,
        threads: 2,
        ..Default::default()
    })
    .unwrap();
    let e0 = sim.total_energy();
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        sim.run_steps(500);
        worst = worst.max((sim.total_energy() / e0 - 1.0).abs());
    }
    println!(
        "10^4 steps, {} collisions, worst relative energy error {worst:.2e}",
        sim.collisions()
    );
    assert!(sim.collisions() > 1000);
    assert!(worst < 1e-4, "{worst}");
}

/// A head-on collision of two particles with charges q, at relative speed g, time step dt.
fn charged_pair(q: [f64; 2], g: f64, dt: f64, seed: u64) -> Simulation {
    let p = MdParams {
        n_particles: 2,
        phi: 2.0 * std::f64::consts::PI / (6.0 * 216.0),
        coulomb_strength: 0.0,
        charge_exchange: 0.1,
        charge_exchange_exponent: 0.8,
        time_step: Some(dt),
        seed,
        ..Default::default()
    };
    let gap = 0.3 * g * dt;
    let particles = Particles {
        pos: [
            vec![2.5 - gap / 2.0, 3.5 + gap / 2.0],
            vec![3.0; 2],
            vec![3.0; 2],
        ],
        vel: [vec![g / 2.0, -g / 2.0], vec![0.0; 2], vec![0.0; 2]],
        q: q.to_vec(),
    };
    let mut sim = Simulation::with_particles(&p, particles).unwrap();
    while sim.collisions() == 0 || sim.contacts() > 0 {
        sim.step();
    }
    sim
}

#[test]
fn charge_exchange_happens_once_per_collision_with_the_onset_speed() {
    let g: f64 = 0.8;
    let expected = 0.1 * g.powf(0.8);
    for dt in [1e-3, 4e-3] {
        // Unequal charges: the more positive partner gains.
        let sim = charged_pair([0.25, -0.5], g, dt, 1);
        let dq = sim.charges()[0] - 0.25;
        println!(
            "dt = {dt}: Δq = {dq}, expected {expected} ({} steps)",
            sim.steps_taken()
        );
        assert!(sim.steps_taken() > 50, "the contact spans many steps");
        // The approach speed is read at the first step in contact, within O(dt) of onset.
        assert!((dq / expected - 1.0).abs() < 1e-6, "{dq} vs {expected}");
        assert_eq!(sim.charges()[1], -0.5 - dq);
        assert_eq!(sim.total_charge(), -0.25);
    }
}

#[test]
fn equal_charges_pick_a_seeded_random_sign() {
    let signs: Vec<bool> = (0..40)
        .map(|seed| charged_pair([0.0, 0.0], 0.5, 2e-3, seed).charges()[0] > 0.0)
        .collect();
    let positive = signs.iter().filter(|&&s| s).count();
    assert!((8..=32).contains(&positive), "{positive} of 40");
    let again: Vec<bool> = (0..40)
        .map(|seed| charged_pair([0.0, 0.0], 0.5, 2e-3, seed).charges()[0] > 0.0)
        .collect();
    assert_eq!(signs, again);
    for seed in 0..5 {
        let sim = charged_pair([0.0, 0.0], 0.5, 2e-3, seed);
        assert_eq!(sim.charges()[0], -sim.charges()[1]);
        assert!(sim.charges()[0].abs() > 0.0);
    }
}
