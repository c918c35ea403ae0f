//! Multiple time stepping (docs/md-mts.md) and the adaptive time step (docs/md-adaptive-step.md):
//! energy of the elastic charged gas with MTS against k = 1; T, ⟨δq²⟩ and B at t* = 20 over three
//! seeds against k = 1; the adaptive step's determinism (thread count, save/restore), its
//! growth as the gas cools, exact landing on `advance_to` targets; the fixed step unchanged.

use chargedgas::analysis::{AnalysisParams, Analyzer, Request, Snapshot};
use chargedgas::md::coulomb::{Accelerations, ChargeSet, CoulombSolver};
use chargedgas::md::simulation::{adaptive_time_step, auto_mts_interval, MAX_AUTO_MTS_INTERVAL};
use chargedgas::md::{
    default_time_step, CoulombFactory, CoulombSetup, MdError, MdParams, Simulation,
};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The elastic charged gas: the default start with fixed charges ±1 on random halves (K = 1,
/// C_dq = 0), Ewald at 1e-6 (at 1e-4 the truncated real-space sum adds a random walk,
/// docs/md-integrator.md).
fn elastic_charged(n: usize, mts_interval: u32, threads: usize) -> Simulation {
    let p = MdParams {
        n_particles: n,
        dissipative_strength: 0.0,
        coulomb_strength: 1.0,
        coulomb_accuracy: 1e-6,
        charge_exchange: 0.0,
        seed: 11,
        threads,
        mts_interval,
        ..Default::default()
    };
    let particles = chargedgas::md::start::charged_start(&p, 1.0, 11).unwrap();
    Simulation::with_particles(&p, particles).unwrap()
}

/// Worst relative energy error over `calls` × 100 steps.
fn worst_energy_error(sim: &mut Simulation, calls: usize) -> f64 {
    let e0 = sim.total_energy();
    let mut worst: f64 = 0.0;
    for _ in 0..calls {
        sim.run_steps(100);
        worst = worst.max((sim.total_energy() / e0 - 1.0).abs());
    }
    worst
}

fn bits(sim: &Simulation) -> Vec<u64> {
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    [x, y, z, vx, vy, vz, sim.charges()]
        .iter()
        .flat_map(|c| c.iter().map(|v| v.to_bits()))
        .chain([sim.time().to_bits(), sim.time_step().to_bits()])
        .collect()
}

#[test]
fn elastic_charged_gas_energy_with_mts_stays_as_bounded_as_without() {
    // Measured (docs/md-mts.md): N = 500, 4000 steps: k = 1 → 7.5e-5 class, automatic k (4 at
    // the start) barely more; k = 16 an order of magnitude more.
    let (n, calls) = (500, 40);
    let [(w1, k1, _, c1), (wk, kk, pk, ck)] = [1u32, 0].map(|k| {
        let mut sim = elastic_charged(n, k, 2);
        let worst = worst_energy_error(&mut sim, calls);
        let p = sim.total_momentum();
        let p = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        (worst, sim.mts_interval(), p, sim.collisions())
    });
    println!(
        "{} steps: k = 1: worst {w1:.2e} ({c1} collisions); automatic k = {kk}: worst {wk:.2e} \
         ({ck} collisions), |P| = {pk:.1e}",
        calls * 100
    );
    assert_eq!(k1, 1);
    assert!(
        kk >= 2,
        "the automatic interval should exceed 1 here, got {kk}"
    );
    assert!(c1 > n as u64 && ck > n as u64);
    assert!(wk < 3e-4, "MTS energy error {wk:.2e}");
    assert!(
        wk < 2.0 * w1.max(2e-5),
        "MTS {wk:.2e} against k = 1 {w1:.2e}"
    );
    assert!(pk < 1e-9, "momentum {pk}");
}

/// T, ⟨δq²⟩ and B at `t` of the default (charging) scene with the paper's C_Δq = 0.1, analysed
/// as the FMU does (flow cells of 10 d0).
fn observables_at(seed: u64, mts_interval: u32, t: f64) -> ([f64; 3], u32) {
    let mut sim = Simulation::new(&MdParams {
        n_particles: 1000,
        charge_exchange: 0.1,
        seed,
        mts_interval,
        threads: 1,
        ..Default::default()
    })
    .unwrap();
    let mut max_k = 0;
    let mut now = 0.0;
    while now < t {
        now += 1.0;
        sim.advance_to(now).unwrap();
        max_k = max_k.max(sim.mts_interval());
    }
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    let snap = Snapshot {
        x,
        y,
        z,
        vx,
        vy,
        vz,
        q: sim.charges(),
        box_len: sim.box_length(),
    };
    let request = Request {
        local_flow: true,
        ..Request::POPULATION
    };
    let o = Analyzer::new(AnalysisParams::default())
        .unwrap()
        .analyze(&snap, &request)
        .unwrap();
    let temperature = o.flow.temperature.unwrap();
    ([temperature, o.charge_variance, o.bjerrum.unwrap()], max_k)
}

fn mean_and_variance(x: &[f64]) -> (f64, f64) {
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let v = x.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64;
    (m, v)
}

#[test]
fn temperature_charge_variance_and_b_at_t20_match_k1_within_seed_scatter() {
    let seeds = [1u64, 2, 3];
    // Two simulations at a time, one thread each (the runs are independent).
    let results: Vec<([f64; 3], u32)> = std::thread::scope(|scope| {
        let jobs: Vec<(u64, u32)> = [1u32, 0]
            .iter()
            .flat_map(|&k| seeds.iter().map(move |&s| (s, k)))
            .collect();
        let mut out = Vec::new();
        for pair in jobs.chunks(2) {
            let handles: Vec<_> = pair
                .iter()
                .map(|&(s, k)| scope.spawn(move || observables_at(s, k, 20.0)))
                .collect();
            out.extend(handles.into_iter().map(|h| h.join().unwrap()));
        }
        out
    });
    let (plain, mts) = results.split_at(seeds.len());
    assert!(plain.iter().all(|r| r.1 == 1));
    assert!(
        mts.iter().all(|r| r.1 >= 2),
        "the automatic interval never exceeded 1: {mts:?}"
    );
    for (i, name) in ["T", "<dq2>", "B"].iter().enumerate() {
        let a: Vec<f64> = plain.iter().map(|r| r.0[i]).collect();
        let b: Vec<f64> = mts.iter().map(|r| r.0[i]).collect();
        let ((ma, va), (mb, vb)) = (mean_and_variance(&a), mean_and_variance(&b));
        // Three standard errors of the difference of the two means.
        let allowed = 3.0 * ((va + vb) / seeds.len() as f64).sqrt();
        println!("{name}: k = 1 {a:?} (mean {ma:.4}), automatic k {b:?} (mean {mb:.4}), |Δ| allowed {allowed:.4}");
        assert!(ma > 0.0 && mb > 0.0);
        assert!((ma - mb).abs() <= allowed, "{name}: {ma} vs {mb}");
    }
}

#[test]
fn automatic_interval_follows_the_documented_criterion() {
    // k·h·v_max ≤ 0.025·ℓ: ℓ = 2, h = 0.005, v_max = 2 → k = 5.
    assert_eq!(auto_mts_interval(Some(2.0), 2.0, 0.005), 5);
    assert_eq!(
        auto_mts_interval(Some(2.0), 0.0, 0.005),
        MAX_AUTO_MTS_INTERVAL
    );
    assert_eq!(auto_mts_interval(Some(2.0), 100.0, 0.005), 1);
    assert_eq!(auto_mts_interval(None, 2.0, 0.005), 1);
    // Without charges there is nothing to split: MTS is off for K = 0.
    let neutral = Simulation::new(&MdParams {
        coulomb_strength: 0.0,
        mts_interval: 0,
        ..Default::default()
    })
    .unwrap();
    assert!(!neutral.multiple_time_stepping());
}

#[test]
fn mts_and_adaptive_runs_are_thread_count_independent_and_restore_bit_for_bit() {
    let p = |threads| MdParams {
        n_particles: 600,
        phi: 0.2,
        charge_exchange: 0.1,
        seed: 9,
        threads,
        mts_interval: 0,
        adaptive_time_step: true,
        time_step: None,
        ..Default::default()
    };
    let run = |threads| {
        let mut sim = Simulation::new(&p(threads)).unwrap();
        let mut steps = Vec::new();
        for i in 1..=8 {
            sim.advance_to(0.05 * f64::from(i)).unwrap();
            steps.push((
                sim.time_step().to_bits(),
                sim.steps_taken(),
                sim.mts_interval(),
            ));
        }
        (bits(&sim), steps)
    };
    let (one, two) = (run(1), run(2));
    assert!(
        one.1.iter().any(|s| s.2 >= 2),
        "MTS never engaged: {:?}",
        one.1
    );
    assert_eq!(one, two);
    // Save mid-run (after an advance_to that ended on a shortened step), restore, continue.
    let mut sim = Simulation::new(&p(2)).unwrap();
    sim.advance_to(0.1234).unwrap();
    let text = serde_json::to_string(sim.state()).unwrap();
    let mut restored = Simulation::from_state(serde_json::from_str(&text).unwrap()).unwrap();
    assert_eq!(bits(&sim), bits(&restored));
    for t in [0.2, 0.31, 0.4] {
        sim.advance_to(t).unwrap();
        restored.advance_to(t).unwrap();
    }
    sim.run_steps(7);
    restored.run_steps(7);
    assert_eq!(bits(&sim), bits(&restored));
    assert_eq!(sim.collisions(), restored.collisions());
    assert_eq!(
        sim.coulomb_energy().to_bits(),
        restored.coulomb_energy().to_bits()
    );
}

#[test]
fn adaptive_step_lands_exactly_and_grows_as_the_gas_cools() {
    let p = MdParams {
        n_particles: 1000,
        phi: 0.3,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        seed: 4,
        threads: 2,
        adaptive_time_step: true,
        ..Default::default()
    };
    let mut sim = Simulation::new(&p).unwrap();
    let (h0, t0) = (sim.time_step(), sim.temperature());
    let mut last_h = h0;
    let mut previous_steps = 0;
    for i in 1..=40 {
        let t = 0.25 * f64::from(i);
        sim.advance_to(t).unwrap();
        assert_eq!(sim.time(), t, "advance_to lands exactly");
        let h = sim.time_step();
        // Growth at most 10 % per change, one change per 16 steps.
        let steps = sim.steps_taken() - previous_steps;
        let changes = steps.div_ceil(16) + 1;
        assert!(h <= last_h * 1.1f64.powi(changes as i32) * (1.0 + 1e-12));
        (last_h, previous_steps) = (h, sim.steps_taken());
        // Never above the target of the current state.
        let [vx, vy, vz] = sim.velocities();
        let v_max = (0..vx.len())
            .map(|k| (vx[k] * vx[k] + vy[k] * vy[k] + vz[k] * vz[k]).sqrt())
            .fold(0.0f64, f64::max);
        assert!(h <= 1.1 * adaptive_time_step(p.elastic_strength, 0.0, v_max, 0.0));
    }
    let (h1, t1) = (sim.time_step(), sim.temperature());
    println!(
        "T {t0:.4} → {t1:.4}, h {h0:.5} → {h1:.5} ({} steps to t* = 10; fixed default h = {:.5})",
        sim.steps_taken(),
        default_time_step(&p)
    );
    assert!(t1 < 0.2 * t0, "the gas did not cool: {t1}");
    // τ_H ∝ v^{-1/5}: T down 5× gives at least 5^{1/10} ≈ 1.17 (max speeds fall less than v_rms).
    assert!(h1 > 1.12 * h0, "{h0} → {h1}");
    // Fewer steps than the fixed default would take.
    assert!((sim.steps_taken() as f64) < 10.0 / default_time_step(&p));
    // Advancing to the current time (to rounding) is a no-op; an earlier time is an error.
    let steps = sim.steps_taken();
    sim.advance_to(10.0 * (1.0 - 1e-15)).unwrap();
    assert_eq!(sim.steps_taken(), steps);
    assert!(matches!(sim.advance_to(9.0), Err(MdError::Param(e)) if e.name == "t"));
}

#[test]
fn fixed_step_is_unchanged_and_bad_combinations_are_typed_errors() {
    let p = MdParams {
        n_particles: 500,
        phi: 0.2,
        seed: 3,
        ..Default::default()
    };
    let mut sim = Simulation::new(&p).unwrap();
    assert_eq!(sim.time_step(), default_time_step(&p));
    sim.advance_to(0.5).unwrap();
    assert_eq!(sim.time_step(), default_time_step(&p));
    assert_eq!(sim.time(), sim.steps_taken() as f64 * sim.time_step());
    let mut given = Simulation::new(&MdParams {
        time_step: Some(0.004),
        ..p
    })
    .unwrap();
    given.run_steps(30);
    assert_eq!(given.time_step(), 0.004);
    assert_eq!(given.time(), 30.0 * 0.004);
    for (bad, name) in [
        (
            MdParams {
                adaptive_time_step: true,
                time_step: Some(0.004),
                ..p
            },
            "dt",
        ),
        (
            MdParams {
                mts_interval: 65,
                ..p
            },
            "mts_interval",
        ),
    ] {
        match Simulation::new(&bad) {
            Err(MdError::Param(e)) => assert_eq!(e.name, name),
            other => panic!("{name}: {other:?}"),
        }
    }
}

/// A solver without forces that counts its short- and long-range evaluations.
#[derive(Debug)]
struct Counting {
    short: Arc<AtomicUsize>,
    long: Arc<AtomicUsize>,
}

impl CoulombSolver for Counting {
    fn add_short_range(
        &mut self,
        _particles: ChargeSet<'_>,
        _prefactor: f64,
        _acc: Accelerations<'_>,
        _pool: &rayon::ThreadPool,
    ) -> f64 {
        self.short.fetch_add(1, Ordering::SeqCst);
        0.0
    }

    fn add_long_range(
        &mut self,
        _particles: ChargeSet<'_>,
        _prefactor: f64,
        _acc: Accelerations<'_>,
        _pool: &rayon::ThreadPool,
    ) -> f64 {
        self.long.fetch_add(1, Ordering::SeqCst);
        0.0
    }

    fn long_range_length(&self) -> Option<f64> {
        Some(2.0)
    }
}

#[test]
fn the_long_range_part_runs_once_per_outer_step_and_every_call_ends_one() {
    let count = |mts_interval: u32, calls: &[u64]| {
        let (short, long) = (Arc::new(AtomicUsize::new(0)), Arc::new(AtomicUsize::new(0)));
        let (s, l) = (short.clone(), long.clone());
        let factory: CoulombFactory = Arc::new(move |_: &CoulombSetup| {
            Ok(Box::new(Counting {
                short: s.clone(),
                long: l.clone(),
            }) as Box<dyn CoulombSolver>)
        });
        let p = MdParams {
            n_particles: 200,
            charge_exchange: 0.0,
            mts_interval,
            ..Default::default()
        };
        let particles = chargedgas::md::start::charged_start(&p, 1.0, 1).unwrap();
        let mut sim = Simulation::with_particles_and_coulomb(&p, particles, factory).unwrap();
        for &n in calls {
            sim.run_steps(n);
        }
        (short.load(Ordering::SeqCst), long.load(Ordering::SeqCst))
    };
    // Without MTS both parts run at every step (and once at the start).
    assert_eq!(count(1, &[100]), (101, 101));
    // k = 4: 100 steps are 25 outer steps; 10 + 10 steps are 3 + 3 (the last one of 2 steps).
    assert_eq!(count(4, &[100]), (101, 26));
    assert_eq!(count(4, &[10, 10]), (21, 7));
}
