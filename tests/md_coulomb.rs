//! The engine with periodic Coulomb forces (Ewald, `src/md/coulomb/`): energy conservation of the
//! elastic charged gas, momentum and exact charge conservation, the sign and size of the force,
//! no Coulomb work at all for K = 0 or a neutral gas, and thread-count independence.

use chargedgas::md::coulomb::{Accelerations, ChargeSet, CoulombSolver};
use chargedgas::md::{CoulombFactory, CoulombSetup, MdParams, Particles, Simulation};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The default start state with fixed charges ±q on random halves (C_dq = 0 keeps them fixed),
/// with the default Coulomb solver (mesh, shifted-force real space) at the default accuracy.
fn charged_gas(n: usize, phi: f64, d: f64, q: f64, threads: usize) -> Simulation {
    let p = MdParams {
        n_particles: n,
        phi,
        dissipative_strength: d,
        coulomb_strength: 1.0,
        charge_exchange: 0.0,
        seed: 11,
        threads,
        ..Default::default()
    };
    let particles = chargedgas::md::start::charged_start(&p, q, 11).unwrap();
    Simulation::with_particles(&p, particles).unwrap()
}

/// Particles in the energy test: the N = 1000 (≈ 63 s for the 1e4 steps at Ewald 1e-6
/// with 2 threads on the quiet 2-core VM; worst relative energy error 1.9e-5 without MTS, 3.6e-5
/// with the default automatic MTS, docs/md-mts.md);
/// `MD_COULOMB_TEST_N` overrides it (docs/md-integrator.md).
fn energy_test_size() -> usize {
    std::env::var("MD_COULOMB_TEST_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1000)
}

#[test]
fn elastic_charged_gas_conserves_energy_and_momentum() {
    let mut sim = charged_gas(energy_test_size(), 0.076, 0.0, 0.5, 2);
    let e0 = sim.total_energy();
    assert!(sim.coulomb_energy() != 0.0);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        sim.run_steps(500);
        worst = worst.max((sim.total_energy() / e0 - 1.0).abs());
    }
    let p = sim.total_momentum();
    let p_norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    println!(
        "10^4 steps, {} collisions: E0 = {e0}, U_coulomb = {}, worst relative energy error \
         {worst:.2e}, |P| = {p_norm:.2e}",
        sim.collisions(),
        sim.coulomb_energy()
    );
    assert!(sim.collisions() > 2 * sim.n_particles() as u64);
    assert!(worst < 4e-5, "{worst}");
    assert!(p_norm < 1e-9, "{p:?}");
    assert_eq!(sim.total_charge(), 0.0);
}

#[test]
fn charge_exchange_with_coulomb_conserves_charge_exactly() {
    let mut sim = Simulation::new(&MdParams {
        n_particles: 400,
        phi: 0.3,
        coulomb_strength: 1.0,
        charge_exchange: 0.1,
        seed: 5,
        threads: 2,
        ..Default::default()
    })
    .unwrap();
    sim.run_steps(400);
    assert!(sim.collisions() > 500);
    assert!(sim.coulomb_energy() != 0.0);
    assert_eq!(sim.total_charge(), 0.0);
}

#[test]
fn opposite_charges_attract_with_k_q1_q2_over_r_squared() {
    // Two charges ±0.5 at rest 2 apart in a box of edge 40: the periodic images change the
    // force by about −4 (r/L)³ = −0.05 %.
    let k = 2.0;
    let p = MdParams {
        n_particles: 2,
        phi: 2.0 * std::f64::consts::PI / (6.0 * 64000.0),
        coulomb_strength: k,
        charge_exchange: 0.0,
        coulomb_accuracy: 1e-6,
        ..Default::default()
    };
    let particles = Particles {
        pos: [vec![19.0, 21.0], vec![20.0; 2], vec![20.0; 2]],
        vel: [vec![0.0; 2], vec![0.0; 2], vec![0.0; 2]],
        q: vec![0.5, -0.5],
    };
    let mut sim = Simulation::with_particles(&p, particles).unwrap();
    let dt = sim.time_step();
    sim.step();
    let v = sim.velocities();
    let accel = v[0][0] / dt; // a(0) ≈ a(dt) at rest over one step
    let coulomb = k * 0.25 / 4.0;
    println!(
        "a = {accel}, K q²/r² = {coulomb}, U = {}",
        sim.coulomb_energy()
    );
    assert!((accel / coulomb - 1.0).abs() < 2e-3, "{accel} vs {coulomb}");
    assert!(v[0][1] < 0.0 && (v[0][0] + v[0][1]).abs() < 1e-15);
    assert!(sim.coulomb_energy() < 0.0);
}

/// A solver that only counts its calls.
#[derive(Debug)]
struct Counting(Arc<AtomicUsize>);

impl CoulombSolver for Counting {
    fn add_short_range(
        &mut self,
        _particles: ChargeSet<'_>,
        _prefactor: f64,
        _acc: Accelerations<'_>,
        _pool: &rayon::ThreadPool,
    ) -> f64 {
        self.0.fetch_add(1, Ordering::SeqCst);
        0.0
    }

    fn add_long_range(
        &mut self,
        _particles: ChargeSet<'_>,
        _prefactor: f64,
        _acc: Accelerations<'_>,
        _pool: &rayon::ThreadPool,
    ) -> f64 {
        0.0
    }
}

fn counting_factory(built: Arc<AtomicUsize>, calls: Arc<AtomicUsize>) -> CoulombFactory {
    Arc::new(move |_: &CoulombSetup| {
        built.fetch_add(1, Ordering::SeqCst);
        Ok(Box::new(Counting(calls.clone())) as Box<dyn CoulombSolver>)
    })
}

#[test]
fn no_coulomb_work_for_k_zero_or_a_neutral_gas() {
    let base = MdParams {
        n_particles: 300,
        phi: 0.1,
        charge_exchange: 0.0,
        ..Default::default()
    };
    let (built, calls) = (Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)));
    let factory = || counting_factory(built.clone(), calls.clone());
    // K = 0: no solver is even built.
    let mut off = Simulation::new_with_coulomb(
        &MdParams {
            coulomb_strength: 0.0,
            ..base
        },
        factory(),
    )
    .unwrap();
    off.run_steps(50);
    assert_eq!(built.load(Ordering::SeqCst), 0);
    // K > 0 but every charge zero (and no exchange): built, never called.
    let mut neutral = Simulation::new_with_coulomb(&base, factory()).unwrap();
    neutral.run_steps(50);
    assert_eq!(built.load(Ordering::SeqCst), 1);
    assert_eq!(calls.load(Ordering::SeqCst), 0);
    // Once collisions charge the gas, the solver runs every step.
    let mut charging = Simulation::new_with_coulomb(
        &MdParams {
            phi: 0.3,
            charge_exchange: 0.1,
            ..base
        },
        factory(),
    )
    .unwrap();
    charging.run_steps(200);
    assert!(charging.charges().iter().any(|&q| q != 0.0));
    assert!(calls.load(Ordering::SeqCst) > 0);
}

#[test]
fn charged_trajectories_are_bit_identical_for_one_and_two_threads() {
    let run = |threads| {
        let mut sim = Simulation::new(&MdParams {
            n_particles: 600,
            phi: 0.2,
            coulomb_strength: 1.0,
            charge_exchange: 0.1,
            seed: 9,
            threads,
            ..Default::default()
        })
        .unwrap();
        sim.run_steps(80);
        let [x, y, z] = sim.positions();
        let bits: Vec<u64> = [x, y, z, sim.charges()]
            .iter()
            .flat_map(|c| c.iter().map(|v| v.to_bits()))
            .collect();
        (bits, sim.coulomb_energy().to_bits())
    };
    assert_eq!(run(1), run(2));
}
