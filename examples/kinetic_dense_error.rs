//! Where the interpolated outputs of `table` at C_Δq = 30 (the work-precision scene
//! `table_stiff`) lose accuracy: per output time, the relative error of landing on every time
//! (`advance_to`) and of interpolating between steps (`trajectory`) against a landing run at
//! rtol 1e-10 (the bench's reference); the last output of the interpolated run is a step end
//! (it lands there).
//!
//! Run: `cargo run --release --example kinetic_dense_error [-- --rtol 1e-8]`.

use chargedgas::kinetic::{KineticParams, KineticSim, Variant};

fn main() {
    let mut rtol = 1e-8;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--rtol" => rtol = args.next().and_then(|v| v.parse().ok()).expect("--rtol X"),
            other => panic!("unknown argument {other}"),
        }
    }
    let params = |rtol| KineticParams {
        variant: Variant::Table,
        charge_exchange: 30.0,
        rtol,
        ..KineticParams::default()
    };
    // 100 log-spaced outputs 1e-2 … 1e4, as the bench.
    let times: Vec<f64> = (0..100)
        .map(|k| 10f64.powf(-2.0 + 6.0 * k as f64 / 99.0))
        .collect();
    let landing = |rtol| {
        let mut sim = KineticSim::new(&params(rtol), 0.0).expect("valid");
        let ys: Vec<[f64; 3]> = times
            .iter()
            .map(|&t| {
                sim.advance_to(t).expect("runs");
                sim.state()
            })
            .collect();
        (ys, sim.stats().steps)
    };
    let (reference, _) = landing(1e-10);
    let (landed, landed_steps) = landing(rtol);
    let mut dense = KineticSim::new(&params(rtol), 0.0).expect("valid");
    let interpolated = dense.trajectory(&times).expect("runs");
    let error = |y: &[f64; 3], r: &[f64; 3]| {
        (0..3)
            .map(|i| (y[i] - r[i]).abs() / r[i].abs().max(1e-300))
            .fold(0.0, f64::max)
    };
    println!(
        "rtol {rtol:e}: landing {landed_steps} steps, interpolated {} steps",
        dense.stats().steps
    );
    println!("| t | B (ref) | landing error | interpolated error | worst component |");
    println!("|---|---|---|---|---|");
    let (mut worst_l, mut worst_i): (f64, f64) = (0.0, 0.0);
    for (k, &t) in times.iter().enumerate() {
        let (el, ei) = (
            error(&landed[k], &reference[k]),
            error(&interpolated[k], &reference[k]),
        );
        worst_l = worst_l.max(el);
        worst_i = worst_i.max(ei);
        let comp = (0..3)
            .max_by(|&a, &b| {
                let e = |i: usize| (interpolated[k][i] - reference[k][i]).abs() / reference[k][i];
                e(a).total_cmp(&e(b))
            })
            .unwrap_or(0);
        let r = reference[k];
        let b = dense.rhs().bjerrum(&r);
        if k % 5 == 0 || ei > 0.5 * worst_i || k + 1 == times.len() {
            println!(
                "| {t:.3e} | {b:.4} | {el:.2e} | {ei:.2e} | {} |",
                ["n", "T", "dq2"][comp]
            );
        }
    }
    println!("max: landing {worst_l:.2e}, interpolated {worst_i:.2e}");
}
