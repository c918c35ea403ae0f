//! Auto against Rodas5P on random scenes of the kinetic model's parameter space
//! (docs/kinetic-integration.md, "Why Auto"): per scene the accepted steps, the DOP853 steps, the
//! switches and the f evaluations of each (3 per finite-difference Jacobian counted), the largest
//! relative deviation between the two, and the CPU time of each (Rodas5P run once before, so
//! that both find the lazily built rate tables ready). Prints the scenes where Auto takes ≥ 1.5×
//! Rodas5P's steps, then the totals. `tests/kinetic_integration.rs` runs the first 60 scenes.
//!
//! Run: `cargo run --release --example kinetic_integrator_scan -- [--scenes N]` (default 200).

use chargedgas::kinetic::{KineticIntegrator, KineticParams, KineticSim, Variant};
use chargedgas::ode::Stats;

/// Scenes drawn across the valid parameter space (a fixed linear congruential sequence): φ
/// 0.005 … 0.45, K 0 or 0.05 … 20, C_Δq 1e-3 … 30, η 0.5 … 1.2, E 10 … 3000, D 1 … 300 (log-uniform
/// where it spans decades), both variants, one in seven without aggregation.
pub fn random_scenes(count: usize) -> Vec<KineticParams> {
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut uniform = move || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let log_uniform = |lo: f64, hi: f64, u: f64| (lo.ln() + u * (hi / lo).ln()).exp();
    (0..count)
        .map(|i| KineticParams {
            phi: log_uniform(0.005, 0.45, uniform()),
            coulomb_strength: if i % 10 == 3 {
                0.0
            } else {
                log_uniform(0.05, 20.0, uniform())
            },
            charge_exchange: log_uniform(1e-3, 30.0, uniform()),
            charge_exchange_exponent: 0.5 + 0.7 * uniform(),
            elastic_strength: log_uniform(10.0, 3000.0, uniform()),
            dissipative_strength: log_uniform(1.0, 300.0, uniform()),
            variant: if i % 2 == 0 {
                Variant::Integrals
            } else {
                Variant::Table
            },
            aggregation: i % 7 != 5,
            ..Default::default()
        })
        .collect()
}

/// `count` log-spaced output times 1e-2 … 1e4.
pub fn output_times(count: usize) -> Vec<f64> {
    (0..count)
        .map(|i| 1e-2 * 1e6_f64.powf(i as f64 / (count - 1) as f64))
        .collect()
}

/// One run of `p` with `integrator`, landing on every time: the states there and the work.
pub fn run_scene(
    p: &KineticParams,
    integrator: KineticIntegrator,
    times: &[f64],
) -> Result<(Vec<[f64; 3]>, Stats), String> {
    let mut sim =
        KineticSim::new(&KineticParams { integrator, ..*p }, 0.0).map_err(|e| e.to_string())?;
    let mut states = Vec::with_capacity(times.len());
    for &t in times {
        sim.advance_to(t)
            .map_err(|e| format!("{integrator:?} at t = {t}: {e}"))?;
        states.push(sim.state());
    }
    Ok((states, sim.stats()))
}

/// f evaluations of a run, the finite-difference Jacobians' included.
pub fn evaluations(stats: &Stats) -> u64 {
    stats.rhs_evals + 3 * stats.jac_evals
}

/// The largest relative deviation of `a` from `b` over times and components.
pub fn max_deviation(a: &[[f64; 3]], b: &[[f64; 3]]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| (0..3).map(move |k| (x[k] - y[k]).abs() / y[k].abs().max(1e-300)))
        .fold(0.0, f64::max)
}

fn main() {
    let mut count = 200;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--scenes" => {
                count = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("--scenes N")
            }
            other => panic!("unknown argument {other}"),
        }
    }
    let times = output_times(30);
    let timed = |p: &KineticParams, integrator| {
        let start = std::time::Instant::now();
        let run = run_scene(p, integrator, &times);
        (run, start.elapsed().as_secs_f64())
    };
    let (mut work, mut cpu, mut worst, mut slow) = ([0u64; 2], [0.0; 2], 0.0f64, 0);
    for (i, p) in random_scenes(count).iter().enumerate() {
        let _ = timed(p, KineticIntegrator::Rodas5P);
        let (auto, cpu_auto) = timed(p, KineticIntegrator::Auto);
        let (rodas, cpu_rodas) = timed(p, KineticIntegrator::Rodas5P);
        let ((ya, sa), (yr, sr)) = match (auto, rodas) {
            (Ok(a), Ok(r)) => (a, r),
            (a, r) => {
                println!("scene {i}: Auto {:?}, Rodas5P {:?}", a.err(), r.err());
                continue;
            }
        };
        worst = worst.max(max_deviation(&ya, &yr));
        work[0] += evaluations(&sa);
        work[1] += evaluations(&sr);
        cpu[0] += cpu_auto;
        cpu[1] += cpu_rodas;
        if sa.steps as f64 >= 1.5 * sr.steps as f64 {
            slow += 1;
            println!(
                "scene {i}: Auto {} steps ({} DOP853, {} switches, {:.2} ms), Rodas5P {} ({:.2} ms); \
                 {:?} phi {:.4} K {:.4} C_dq {:.3} eta {:.3} E {:.0} D {:.1}",
                sa.steps,
                sa.explicit_steps,
                sa.switches,
                1e3 * cpu_auto,
                sr.steps,
                1e3 * cpu_rodas,
                p.variant,
                p.phi,
                p.coulomb_strength,
                p.charge_exchange,
                p.charge_exchange_exponent,
                p.elastic_strength,
                p.dissipative_strength
            );
        }
    }
    println!(
        "{count} scenes: {slow} with Auto at >= 1.5x Rodas5P's steps; largest deviation {worst:.2e}; \
         f evaluations Auto {}, Rodas5P {}; CPU Auto {:.1} ms, Rodas5P {:.1} ms",
        work[0],
        work[1],
        1e3 * cpu[0],
        1e3 * cpu[1]
    );
}
