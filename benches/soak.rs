//! Soak runs (issue 8): long runs that must stay finite, conserve what they conserve and not grow
//! in memory.
//!
//! `cargo bench --bench soak [-- --md-steps N --kinetic-steps M]` (defaults 1e6 each):
//! - MD: the engine at N = 8 monomers with Coulomb (K = 1) and charge exchange, N MD steps in
//!   chunks of 10 000: every position, velocity and charge finite after each chunk, the total
//!   charge (exchange conserves it: exactly 0 up to rounding) and the resident memory tracked;
//! - kinetic: the FMU through its C entry points, M communication steps of the default
//!   experiment's step (47.8 ms): n, T, dq2 finite after every step, the aggregate mass
//!   n·m (conserved by Eq. 8) and the resident memory tracked.
//!
//! Exits non-zero on a non-finite value, a charge drift above 1e-9, a mass drift above 1e-9 or
//! RSS growth of more than 8 MiB after the first tenth of a run.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::importer::Importer;
use chargedgas::fmus::{kinetic, FMU_TYPES};
use chargedgas::md::{MdParams, Simulation};
use std::time::Instant;

/// Resident set size of this process in KiB (Linux /proc; 0 elsewhere).
fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(default, |v| v as u64)
}

fn md(steps: u64) -> bool {
    let params = MdParams {
        n_particles: 8,
        ..MdParams::default()
    };
    let mut sim = match Simulation::new(&params) {
        Ok(s) => s,
        Err(e) => {
            println!("MD: cannot start: {e}");
            return false;
        }
    };
    let t = Instant::now();
    let chunk = 10_000.min(steps.max(1));
    let (mut max_charge, mut rss_after_warmup, mut rss_max) = (0.0f64, 0u64, 0u64);
    let mut done = 0;
    while done < steps {
        let n = chunk.min(steps - done);
        sim.run_steps(n);
        done += n;
        let [x, y, z] = sim.positions();
        let [vx, vy, vz] = sim.velocities();
        let finite = [x, y, z, vx, vy, vz, sim.charges()]
            .iter()
            .all(|v| v.iter().all(|a| a.is_finite()));
        if !finite {
            println!("MD: non-finite state at step {done}");
            return false;
        }
        max_charge = max_charge.max(sim.total_charge().abs());
        let rss = rss_kib();
        if done <= steps / 10 {
            rss_after_warmup = rss;
        }
        rss_max = rss_max.max(rss);
    }
    let growth = rss_max.saturating_sub(rss_after_warmup);
    println!(
        "MD soak: N = 8, K = 1, {done} steps (t* = {:.1}) in {:.1} s; collisions {}; \
         max |total charge| {max_charge:.3e} (q_ref); T* = {:.3e}; RSS after 10 %: {rss_after_warmup} KiB, \
         max: {rss_max} KiB (growth {growth} KiB)",
        sim.time(),
        t.elapsed().as_secs_f64(),
        sim.collisions(),
        sim.temperature()
    );
    max_charge <= 1e-9 && growth <= 8 * 1024
}

fn kinetic(steps: u64) -> bool {
    let Some(f) = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid) else {
        println!("kinetic: cannot instantiate");
        return false;
    };
    if f.initialize(None) != fmi2Status::OK {
        println!("kinetic: {}", f.last_message());
        return false;
    }
    let h = kinetic::DESCRIPTION.default_experiment.step_size;
    let vrs = [
        kinetic::Var::NStar as u32,
        kinetic::Var::MStar as u32,
        kinetic::Var::TemperatureStar as u32,
        kinetic::Var::Dq2Star as u32,
        kinetic::Var::B as u32,
    ];
    let (_, v0) = f.get_real(&vrs);
    let mass0 = v0[0] * v0[1];
    let t = Instant::now();
    let (mut max_mass_drift, mut rss_after_warmup, mut rss_max) = (0.0f64, 0u64, 0u64);
    let mut last = v0;
    for k in 0..steps {
        if f.do_step(k as f64 * h, h) != fmi2Status::OK {
            println!("kinetic: step {k} failed: {}", f.last_message());
            return false;
        }
        let (s, v) = f.get_real(&vrs);
        if s != fmi2Status::OK || !v.iter().all(|x| x.is_finite()) {
            println!("kinetic: step {k}: {s:?} {v:?} {}", f.last_message());
            return false;
        }
        max_mass_drift = max_mass_drift.max((v[0] * v[1] / mass0 - 1.0).abs());
        if k % 10_000 == 0 {
            let rss = rss_kib();
            if k <= steps / 10 {
                rss_after_warmup = rss;
            }
            rss_max = rss_max.max(rss);
        }
        last = v;
    }
    let growth = rss_max.saturating_sub(rss_after_warmup);
    println!(
        "kinetic soak: {steps} communication steps of {h} s (t* = {:.3e}) in {:.1} s; \
         n* = {:.3e}, T* = {:.3e}, dq2* = {:.3e}, B = {:.3e}; max |n m / n0 - 1| = \
         {max_mass_drift:.3e}; RSS after 10 %: {rss_after_warmup} KiB, max: {rss_max} KiB \
         (growth {growth} KiB)",
        steps as f64 * h / chargedgas::units::DEFAULT_D0 * chargedgas::units::DEFAULT_V_REF,
        t.elapsed().as_secs_f64(),
        last[0],
        last[2],
        last[3],
        last[4]
    );
    max_mass_drift <= 1e-9 && growth <= 8 * 1024
}

fn main() {
    let md_ok = md(arg("--md-steps", 1_000_000));
    let kinetic_ok = kinetic(arg("--kinetic-steps", 1_000_000));
    if !(md_ok && kinetic_ok) {
        std::process::exit(1);
    }
}
