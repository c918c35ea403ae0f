//! Tolerance proportionality of the kinetic integration (docs/kinetic-integration.md): the max
//! relative error over the output times and over n, T, ⟨δq²⟩ of `KineticSim` at rtol
//! 1e-4 … 1e-12 against an rtol 1e-13 run, on the default scene (integrals variant), with the
//! ratio per 100× rtol. `--integrator rodas5p` runs KineticSim with Rodas5P instead of its
//! default (Auto); `--physical-time` repeats it for the former scheme (the same system and
//! tolerances stepped in t with Rodas5P instead of KineticSim's log time).
//!
//! Run: `cargo run --release --example kinetic_proportionality -- [--outputs N]
//! [--integrator auto|rodas5p] [--physical-time]` (N log-spaced outputs 1e-2 … 1e4, default 40).

use chargedgas::kinetic::sim::{LogCoordinates, DQ2_ATOL_PER_RTOL};
use chargedgas::kinetic::{KineticIntegrator, KineticParams, KineticRhs, KineticSim};
use chargedgas::ode::{Integrator, Tolerances};

fn log_times(count: usize) -> Vec<f64> {
    (0..count)
        .map(|i| 1e-2 * 1e6_f64.powf(i as f64 / (count - 1) as f64))
        .map(|t| t.min(1e4))
        .collect()
}

/// (n, T, ⟨δq²⟩) at each time, and the number of accepted steps.
fn run(
    rtol: f64,
    times: &[f64],
    physical_time: bool,
    integrator: KineticIntegrator,
) -> (Vec<[f64; 3]>, u64) {
    let params = KineticParams {
        rtol,
        integrator,
        ..Default::default()
    };
    if physical_time {
        let rhs = KineticRhs::new(&params).expect("valid parameters");
        let tolerances = Tolerances::new(rtol, [rtol, rtol, rtol * DQ2_ATOL_PER_RTOL])
            .expect("valid tolerances");
        let z0 = LogCoordinates::to_z(&rhs.initial_state());
        let mut ig = Integrator::new(0.0, z0, tolerances).expect("valid start");
        let zs = ig
            .solve_at(&LogCoordinates(&rhs), times)
            .expect("integration");
        (
            zs.iter().map(LogCoordinates::from_z).collect(),
            ig.stats().steps,
        )
    } else {
        let mut sim = KineticSim::new(&params, 0.0).expect("valid parameters");
        let ys = times
            .iter()
            .map(|&t| {
                sim.advance_to(t).expect("integration");
                sim.state()
            })
            .collect();
        (ys, sim.stats().steps)
    }
}

fn main() {
    let mut outputs = 40;
    let mut physical_time = false;
    let mut integrator = KineticIntegrator::Auto;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--outputs" => {
                outputs = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|&n: &usize| n >= 2)
                    .expect("--outputs N (N >= 2)")
            }
            "--physical-time" => physical_time = true,
            "--integrator" => {
                integrator = match args.next().as_deref() {
                    Some("auto") => KineticIntegrator::Auto,
                    Some("rodas5p") => KineticIntegrator::Rodas5P,
                    _ => panic!("--integrator auto|rodas5p"),
                }
            }
            other => panic!("unknown argument {other}"),
        }
    }
    let times = log_times(outputs);
    let (reference, _) = run(1e-13, &times, physical_time, integrator);
    println!(
        "default scene, {outputs} log-spaced outputs 1e-2 … 1e4, stepping in {}; reference rtol 1e-13",
        if physical_time {
            "t (Rodas5P)".to_string()
        } else {
            format!("log time (KineticSim, {integrator:?})")
        }
    );
    println!(
        "{:>7} {:>9} {:>9} {:>9} {:>9} {:>12} {:>6}",
        "rtol", "err n", "err T", "err dq2", "max", "÷ at 100×", "steps"
    );
    let rtols = [1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12];
    let mut maxima = Vec::new();
    for (i, &rtol) in rtols.iter().enumerate() {
        let (ys, steps) = run(rtol, &times, physical_time, integrator);
        let mut err = [0.0f64; 3];
        for (y, r) in ys.iter().zip(&reference) {
            for k in 0..3 {
                err[k] = err[k].max(((y[k] - r[k]) / r[k]).abs());
            }
        }
        let max = err.iter().copied().fold(0.0, f64::max);
        maxima.push(max);
        let ratio = if i >= 2 {
            format!("{:.0}×", maxima[i - 2] / max)
        } else {
            "".into()
        };
        println!(
            "{rtol:>7.0e} {:>9.2e} {:>9.2e} {:>9.2e} {max:>9.2e} {ratio:>12} {steps:>6}",
            err[0], err[1], err[2]
        );
    }
}
