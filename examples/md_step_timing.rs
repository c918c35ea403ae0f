//! Wall time per step of the contacts-only bench scene (φ = 0.076, seed 2024, K = 0, as in
//! `cargo bench --bench md`): 20 warm-up steps, then `reps` runs of `steps` steps, each from a
//! clone of the warmed-up state; prints the minimum and median ms/step and the list builds.
//! For A/B comparisons of engine changes without LAMMPS (docs/md-neighbour-list.md):
//!
//! `taskset -c 1 cargo run --release --example md_step_timing -- 5000 1 30 200`

use chargedgas::md::{MdError, MdParams, Simulation};
use std::time::Instant;

/// The i-th command-line argument as a number, or `default` when absent.
fn arg<T: std::str::FromStr>(i: usize, name: &str, default: T) -> Result<T, String> {
    match std::env::args().nth(i) {
        None => Ok(default),
        Some(s) => s
            .parse()
            .map_err(|_| format!("{name}: not a number: {s:?}")),
    }
}

fn run() -> Result<(), String> {
    let n: usize = arg(1, "N", 5000)?;
    let threads: usize = arg(2, "threads", 1)?;
    let reps: usize = arg(3, "reps", 10)?.max(1);
    let steps: u64 = arg(4, "steps", 200)?;
    // φ = 0.076 is the default.
    let params = MdParams {
        n_particles: n,
        coulomb_strength: 0.0,
        threads,
        seed: 2024,
        ..Default::default()
    };
    let md = |e: MdError| e.to_string();
    let mut sim = Simulation::new(&params).map_err(md)?;
    sim.run_steps(20);
    let mut ms = Vec::with_capacity(reps);
    let mut builds = 0;
    for _ in 0..reps {
        let mut s = sim.try_clone().map_err(md)?;
        let before = s.neighbour_list_builds();
        let t = Instant::now();
        s.run_steps(steps);
        ms.push(t.elapsed().as_secs_f64() * 1e3 / steps.max(1) as f64);
        builds = s.neighbour_list_builds() - before;
    }
    ms.sort_by(f64::total_cmp);
    println!(
        "N {n} threads {threads}: ms/step min {:.4} median {:.4} ({reps} x {steps} steps; {builds} builds)",
        ms[0],
        ms[ms.len() / 2]
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("md_step_timing: {e}");
        std::process::exit(2);
    }
}
