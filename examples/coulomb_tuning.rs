//! The Coulomb re-tuning on a real configuration (docs/md-coulomb-mesh.md, "Tuning to the
//! workload"): loads a `paper_run` checkpoint, measures its workload, calibrates the mesh
//! solver for it, and prints both choices — the uniform-gas choice and the calibrated one —
//! with their RMS force errors measured against plain Ewald at relative 1e-10 and the process
//! CPU time per MD step of each (interleaved repetitions, one thread by default).
//!
//! ```sh
//! cargo run --release --example coulomb_tuning -- paper_run.ckpt [steps per repetition] [threads]
//! ```

#[allow(dead_code)]
#[path = "paper_run.rs"]
mod paper_run;

use chargedgas::md::coulomb::{
    rms_force_error, Accelerations, ChargeSet, CoulombSolver, Ewald, Pme, Workload,
};
use chargedgas::md::simulation::auto_mts_rate;
use chargedgas::md::{CoulombFactory, CoulombSetup, Simulation};
use std::sync::Arc;

fn cpu_seconds() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    u.ru_utime.tv_sec as f64 + u.ru_utime.tv_usec as f64 * 1e-6
}

fn forces(
    solver: &mut dyn CoulombSolver,
    set: ChargeSet<'_>,
    pool: &rayon::ThreadPool,
) -> [Vec<f64>; 3] {
    let n = set.q.len();
    let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let [ax, ay, az] = &mut f;
    solver.add_accelerations(set, 1.0, Accelerations { ax, ay, az }, pool);
    f
}

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().collect();
    let path = args
        .get(1)
        .ok_or("usage: coulomb_tuning CHECKPOINT [steps] [threads]")?;
    let steps: u64 = args
        .get(2)
        .map_or(Ok(200), |s| s.parse())
        .map_err(|e| format!("steps: {e}"))?;
    let threads: usize = args
        .get(3)
        .map_or(Ok(1), |s| s.parse())
        .map_err(|e| format!("threads: {e}"))?;
    let ck = paper_run::load_checkpoint(std::path::Path::new(path))?;
    let sim = Simulation::from_state(ck.state.with_threads(threads)).map_err(|e| e.to_string())?;
    let (l, n, target) = (
        sim.box_length(),
        sim.n_particles(),
        sim.params().coulomb_accuracy,
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| e.to_string())?;
    let [x, y, z] = sim.positions();
    let set = ChargeSet {
        x,
        y,
        z,
        q: sim.charges(),
    };
    let [vx, vy, vz] = sim.velocities();
    let v_max = (0..n)
        .map(|i| (vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i]).sqrt())
        .fold(0.0, f64::max);
    let rate = auto_mts_rate(v_max, sim.time_step());
    println!("checkpoint t* = {:.3}, N = {n}, L = {l:.3}, target {target:.1e}, v_max {v_max:.3}, load {}", sim.time(), std::fs::read_to_string("/proc/loadavg").unwrap_or_default().trim());
    let workload = Workload::measure([x, y, z], l, rate, &pool);
    let density = n as f64 / l.powi(3);
    for r in [1.0, 2.0, 3.0, 4.0, 5.5] {
        println!(
            "  partners within r = {r}: {:.1} (uniform gas {:.1})",
            workload.neighbours_within(r, density),
            Workload::uniform().neighbours_within(r, density)
        );
    }
    let uniform = Pme::new(l, n, target).map_err(|e| e.to_string())?;
    let t0 = std::time::Instant::now();
    let calibrated = uniform
        .tune(set, &workload, target, &pool)
        .ok_or("no candidate met the target")?;
    println!(
        "calibration {:.1} s: real-space error scale {:.2}, mesh error scale {:.2}",
        t0.elapsed().as_secs_f64(),
        calibrated.real_error_scale,
        calibrated.mesh_error_scale
    );
    let tuned = Pme::for_workload(l, n, target, &calibrated).map_err(|e| e.to_string())?;
    let t0 = std::time::Instant::now();
    let mut ewald = Ewald::with_relative_accuracy(l, n, 1e-10).map_err(|e| e.to_string())?;
    let exact = forces(&mut ewald, set, &pool);
    println!(
        "Ewald reference (relative 1e-10) {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    // The solver the run itself was using at the checkpoint (its last re-tune's workload).
    let in_use = match sim.coulomb_workload() {
        Some(w) => Pme::for_workload(l, n, target, w).map_err(|e| e.to_string())?,
        None => Pme::new(l, n, target).map_err(|e| e.to_string())?,
    };
    for (name, solver) in [
        ("in use", &in_use),
        ("uniform", &uniform),
        ("calibrated", &tuned),
    ] {
        let p = *solver.parameters();
        let err = rms_force_error(
            &forces(
                &mut Pme::with_parameters(l, n, p).map_err(|e| e.to_string())?,
                set,
                &pool,
            ),
            &exact,
            set.q,
        );
        println!("  {name:10} r_c {:.2} alpha {:.3} mesh {} order {}, MTS k {}: measured {err:.3e} ({:.2} of target), modelled cost {:.3e}", p.r_cut, p.alpha, p.mesh, p.order, rate.interval(Some(1.0 / p.alpha)), err / target, p.modelled_cost(l, n, &workload));
    }
    // Per-step cost: the same state advanced with each solver kept fixed (the factory ignores
    // the workload, so no re-tuning happens within the window).
    let fixed = |w: Workload| -> CoulombFactory {
        Arc::new(move |s: &CoulombSetup| {
            Pme::for_workload(s.box_length, s.n_particles, s.accuracy, &w)
                .map(|p| Box::new(p) as Box<dyn CoulombSolver>)
                .map_err(|e| e.to_string())
        })
    };
    let state = sim.state().clone();
    println!("CPU time per step over {steps} steps (after 16 warm-up steps), {threads} thread(s):");
    for rep in 0..2 {
        for (name, w) in [
            ("uniform", Workload::uniform()),
            ("calibrated", calibrated.clone()),
        ] {
            let mut run = Simulation::from_state_with_coulomb(state.clone(), fixed(w))
                .map_err(|e| e.to_string())?;
            run.run_steps(16);
            let (c0, t0) = (cpu_seconds(), std::time::Instant::now());
            run.run_steps(steps);
            let (c, t) = (cpu_seconds() - c0, t0.elapsed().as_secs_f64());
            println!(
                "  rep {rep} {name:10}: {:.1} ms CPU, {:.1} ms wall per step, k {}, load {}",
                c / steps as f64 * 1e3,
                t / steps as f64 * 1e3,
                run.mts_interval(),
                std::fs::read_to_string("/proc/loadavg")
                    .unwrap_or_default()
                    .trim()
            );
        }
    }
    Ok(())
}
