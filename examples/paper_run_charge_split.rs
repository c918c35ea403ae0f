//! How much of the aggregates' charge variance ⟨δq²⟩ (and of B) is the largest cluster's net
//! charge, from a `paper_run` checkpoint (docs/md-paper-run.md, "B and the percolating
//! cluster"): analyses the state with the FMU's default analysis (bound aggregates), then
//! advances and analyses again every Δt* = 1 up to `T_END` (default: the checkpoint's time).
//!
//! `cargo run --release --example paper_run_charge_split -- paper_run.ckpt [T_END]`

#[allow(dead_code)]
#[path = "paper_run.rs"]
mod paper_run;

use chargedgas::analysis::{AnalysisParams, Analyzer, Request};
use chargedgas::md::Simulation;

fn variance(values: impl Iterator<Item = f64> + Clone) -> f64 {
    let n = values.clone().count() as f64;
    let mean = values.clone().sum::<f64>() / n;
    values.map(|q| (q - mean).powi(2)).sum::<f64>() / n
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: paper_run_charge_split CHECKPOINT [T_END]")?;
    let checkpoint = paper_run::load_checkpoint(std::path::Path::new(path))?;
    let mut sim = Simulation::from_state(checkpoint.state).map_err(|e| e.to_string())?;
    let t_end: f64 = match args.get(2) {
        Some(s) => s.parse().map_err(|_| format!("T_END: not a number: {s}"))?,
        None => sim.time(),
    };
    let p = *sim.params();
    let mut analyzer = Analyzer::new(AnalysisParams::bound(
        p.elastic_strength,
        p.coulomb_strength,
    ))
    .map_err(|e| e.to_string())?;
    println!("t*, N_agg, largest mass, largest Q, <dq2>, largest's share, <dq2> without it, B, B without it");
    let mut t = sim.time();
    while t <= t_end + 1e-9 {
        if t > sim.time() {
            sim.advance_to(t).map_err(|e| e.to_string())?;
        }
        let snapshot = paper_run::snapshot(&sim);
        let request = Request {
            size_distribution: false,
            ..Request::ALL
        };
        let o = analyzer
            .analyze(&snapshot, &request)
            .map_err(|e| e.to_string())?;
        let ag = analyzer.aggregates();
        let n = ag.mass.len();
        let largest = (0..n).max_by_key(|&k| ag.mass[k]).ok_or("no aggregates")?;
        let all = variance(ag.charge.iter().copied());
        let rest = variance((0..n).filter(|&k| k != largest).map(|k| ag.charge[k]));
        let mean = ag.charge.iter().sum::<f64>() / n as f64;
        let share = (ag.charge[largest] - mean).powi(2) / n as f64 / all;
        let b = o.bjerrum.unwrap_or(f64::NAN);
        println!(
            "{:.1}, {n}, {}, {:.3}, {all:.4e}, {:.0} %, {rest:.4e}, {b:.3}, {:.3}",
            sim.time(),
            ag.mass[largest],
            ag.charge[largest],
            100.0 * share,
            b * rest / all
        );
        t += 1.0;
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("paper_run_charge_split: {e}");
        std::process::exit(1);
    }
}
