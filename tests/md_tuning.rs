//! Re-tuning of the mesh Coulomb solver to the measured workload (docs/md-coulomb-mesh.md,
//! "Tuning to the workload"): it happens, it is part of the trajectory (thread count and
//! save/restore do not change it), and the energy of the elastic charged gas stays bounded
//! across the swaps.

use chargedgas::md::coulomb::{CoulombSolver, Pme};
use chargedgas::md::simulation::TUNE_INTERVAL;
use chargedgas::md::{CoulombFactory, CoulombSetup, MdParams, Simulation};
use std::sync::Arc;

fn charged(n: usize, threads: usize, mts_interval: u32, dissipative: f64) -> Simulation {
    let p = MdParams {
        n_particles: n,
        coulomb_strength: 1.0,
        charge_exchange: 0.0,
        dissipative_strength: dissipative,
        seed: 5,
        threads,
        mts_interval,
        ..Default::default()
    };
    let particles = chargedgas::md::start::charged_start(&p, 1.0, 5).unwrap();
    Simulation::with_particles(&p, particles).unwrap()
}

fn bits(sim: &Simulation) -> Vec<u64> {
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    [x, y, z, vx, vy, vz, sim.charges()]
        .iter()
        .flat_map(|c| c.iter().map(|v| v.to_bits()))
        .collect()
}

fn long_range_length(sim: &Simulation) -> f64 {
    sim.coulomb_solver()
        .and_then(|c| c.long_range_length())
        .expect("mesh solver")
}

#[test]
fn with_mts_every_8_steps_the_solver_is_retuned_and_the_run_does_not_depend_on_threads_or_restores()
{
    let n = 2000;
    let mut one = charged(n, 1, 8, 27.8);
    let uniform_length = long_range_length(&one);
    one.run_steps(TUNE_INTERVAL + 300);
    // MTS makes the mesh cheaper per step, so the tuned splitting is shorter ranged (larger α).
    let workload = one.coulomb_workload().expect("re-tuned").clone();
    assert!(long_range_length(&one) < uniform_length);
    assert!(!workload.neighbours.is_empty());

    let mut two = charged(n, 2, 8, 27.8);
    two.run_steps(400);
    let mut restored = Simulation::from_state(two.state().clone()).unwrap();
    drop(two);
    restored.run_steps(TUNE_INTERVAL - 100);
    assert_eq!(restored.coulomb_workload(), Some(&workload));
    assert_eq!(bits(&one), bits(&restored));
}

#[test]
fn without_mts_a_uniform_gas_keeps_its_solver() {
    // A fresh uniform gas with the long range every step is the workload the default choice
    // assumes (minus the excluded volume): no swap.
    let mut sim = charged(2000, 2, 1, 27.8);
    let before = long_range_length(&sim);
    sim.run_steps(10);
    assert_eq!(sim.coulomb_workload(), None);
    assert_eq!(long_range_length(&sim), before);
}

/// The same solver kind without re-tuning: the factory ignores the workload.
fn fixed_mesh() -> CoulombFactory {
    Arc::new(|s: &CoulombSetup| {
        Pme::new(s.box_length, s.n_particles, s.accuracy)
            .map(|p| Box::new(p) as Box<dyn CoulombSolver>)
            .map_err(|e| e.to_string())
    })
}

#[test]
fn elastic_charged_gas_energy_across_retunes_is_as_bounded_as_without() {
    let worst = |factory: CoulombFactory| {
        let p = MdParams {
            n_particles: 1000,
            coulomb_strength: 1.0,
            charge_exchange: 0.0,
            dissipative_strength: 0.0,
            seed: 5,
            threads: 2,
            mts_interval: 8,
            ..Default::default()
        };
        let particles = chargedgas::md::start::charged_start(&p, 1.0, 5).unwrap();
        let mut sim = Simulation::with_particles_and_coulomb(&p, particles, factory).unwrap();
        let e0 = sim.total_energy();
        let mut worst: f64 = 0.0;
        for _ in 0..30 {
            sim.run_steps(100);
            worst = worst.max((sim.total_energy() / e0 - 1.0).abs());
        }
        (worst, sim.coulomb_workload().is_some())
    };
    let (tuned, retuned) = worst(chargedgas::md::default_coulomb_factory());
    let (fixed, kept) = worst(fixed_mesh());
    println!("worst relative energy error over 3000 steps, k = 8: re-tuned {tuned:.2e}, fixed {fixed:.2e}");
    assert!(retuned && !kept);
    assert!(tuned < 1.5 * fixed + 1e-5, "{tuned} vs {fixed}");
}
