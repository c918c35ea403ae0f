//! Measurements behind docs/md-mts.md and docs/md-adaptive-step.md (not a test: it prints).
//!
//! `cargo run --release --example md_mts_cost -- energy N STEPS K...`
//!   elastic charged gas (D = 0, C_dq = 0, ±1 on random halves, K = 1, Ewald 1e-4), worst
//!   relative energy error over STEPS steps (checked every 100 steps) for each MTS interval K
//!   (0 = automatic), and the wall time.
//! `cargo run --release --example md_mts_cost -- cost N T_END`
//!   the same scene but viscoelastic (D = 27.8): wall seconds per unit t* from t* = 0 to T_END
//!   for k = 1 and the automatic k, fixed and adaptive step.
//! `cargo run --release --example md_mts_cost -- cooling N T_END [K C_dq EVERY]`
//!   the charging scene (defaults K = 1, C_dq = 0.1) at N from the default start: fixed against
//!   adaptive step, k = 1 against automatic k (K = 0: the step only): cost per t*, steps, the
//!   final step; a progress line every EVERY units of t*.
//!
//! Timings are wall clock on one thread; run it under `taskset -c 1` on a shared machine.

use chargedgas::md::{MdParams, Particles, Simulation};
use std::time::Instant;

fn charged(n: usize, d: f64, mts: u32, adaptive: bool, seed: u64) -> Simulation {
    let p = MdParams {
        n_particles: n,
        phi: 0.076,
        dissipative_strength: d,
        coulomb_strength: 1.0,
        coulomb_accuracy: std::env::var("ACCURACY")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(1e-4),
        charge_exchange: 0.0,
        seed,
        threads: 1,
        mts_interval: mts,
        adaptive_time_step: adaptive,
        ..Default::default()
    };
    let neutral = Simulation::new(&MdParams {
        coulomb_strength: 0.0,
        ..p
    })
    .expect("valid parameters");
    let [x, y, z] = neutral.positions();
    let [vx, vy, vz] = neutral.velocities();
    let particles = Particles {
        pos: [x.to_vec(), y.to_vec(), z.to_vec()],
        vel: [vx.to_vec(), vy.to_vec(), vz.to_vec()],
        q: chargedgas::md::start::random_halves(n, 1.0, seed),
    };
    Simulation::with_particles(&p, particles).expect("valid parameters")
}

fn arg<T: std::str::FromStr>(args: &[String], i: usize, default: T) -> T {
    args.get(i).and_then(|s| s.parse().ok()).unwrap_or(default)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let what = args.first().map(String::as_str).unwrap_or("energy");
    match what {
        "energy" => {
            let n = arg(&args, 1, 1000usize);
            let steps = arg(&args, 2, 5000u64);
            let ks: Vec<u32> = args.iter().skip(3).filter_map(|s| s.parse().ok()).collect();
            let ks = if ks.is_empty() { vec![1, 0] } else { ks };
            let probe = charged(n, 0.0, 1, false, 11);
            if let Ok(e) = chargedgas::md::coulomb::Ewald::new(
                probe.box_length(),
                n,
                probe.params().coulomb_accuracy,
            ) {
                println!(
                    "Ewald: {:?}, 1/alpha = {:.3}",
                    e.parameters(),
                    1.0 / e.parameters().alpha
                );
            }
            for k in ks {
                let mut sim = charged(n, 0.0, k, false, 11);
                let e0 = sim.total_energy();
                let mut worst: f64 = 0.0;
                let start = Instant::now();
                for _ in 0..steps / 100 {
                    sim.run_steps(100);
                    worst = worst.max((sim.total_energy() / e0 - 1.0).abs());
                }
                println!(
                    "N = {n}, mts_interval = {k} (last k {}), {steps} steps at h = {:.5}: worst \
                     relative energy error {worst:.2e}, final {:.2e}, {:.2} ms/step",
                    sim.mts_interval(),
                    sim.time_step(),
                    sim.total_energy() / e0 - 1.0,
                    1e3 * start.elapsed().as_secs_f64() / steps as f64
                );
            }
        }
        "cost" => {
            let n = arg(&args, 1, 5000usize);
            let t_end = arg(&args, 2, 2.0f64);
            for (k, adaptive) in [(1, false), (0, false), (1, true), (0, true)] {
                let mut sim = charged(n, 27.8, k, adaptive, 2024);
                let start = Instant::now();
                sim.advance_to(t_end).expect("t_end > 0");
                let wall = start.elapsed().as_secs_f64();
                println!(
                    "N = {n}, mts_interval = {k} (last k {}), adaptive = {adaptive}: {} steps to \
                     t* = {:.3}, final h = {:.5}, T = {:.4}, {:.2} s per unit t*",
                    sim.mts_interval(),
                    sim.steps_taken(),
                    sim.time(),
                    sim.time_step(),
                    sim.temperature(),
                    wall / sim.time()
                );
            }
        }
        "cooling" => {
            let n = arg(&args, 1, 5000usize);
            let t_end = arg(&args, 2, 20.0f64);
            let k_coulomb = arg(&args, 3, 1.0f64);
            let c_dq = arg(&args, 4, 0.1f64);
            let every = arg(&args, 5, 5u64);
            let runs: &[(u32, bool)] = if k_coulomb > 0.0 {
                &[(1, false), (0, false), (1, true), (0, true)]
            } else {
                &[(1, false), (1, true)]
            };
            for &(k, adaptive) in runs {
                let mut sim = Simulation::new(&MdParams {
                    n_particles: n,
                    seed: 2024,
                    coulomb_strength: k_coulomb,
                    charge_exchange: c_dq,
                    mts_interval: k,
                    adaptive_time_step: adaptive,
                    ..Default::default()
                })
                .expect("valid parameters");
                let start = Instant::now();
                let mut t = 0.0;
                while t < t_end {
                    t += 1.0;
                    sim.advance_to(t).expect("t > 0");
                    if (t as u64) % every == 0 {
                        println!(
                            "  t* = {t}: T = {:.5}, h = {:.5}, k = {}, steps {}, wall {:.1} s",
                            sim.temperature(),
                            sim.time_step(),
                            sim.mts_interval(),
                            sim.steps_taken(),
                            start.elapsed().as_secs_f64()
                        );
                    }
                }
                let wall = start.elapsed().as_secs_f64();
                println!(
                    "N = {n}, mts_interval = {k}, adaptive = {adaptive}: {} steps to t* = {t_end}, \
                     final h = {:.5}, {:.2} s per unit t*",
                    sim.steps_taken(),
                    sim.time_step(),
                    wall / t_end
                );
            }
        }
        other => eprintln!("unknown measurement {other}: energy | cost | cooling"),
    }
}
