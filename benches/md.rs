//! MD speed: ms per step and ns per particle-step at φ = 0.076 (contacts only), 1 and 2 threads,
//! beside LAMMPS (`lmp`, Debian package) running the same start configuration with the same
//! contact law (benches/lammps/contacts.in) in the same run. See docs/md-benchmark.md.
//!
//! `cargo bench --bench md` (add `-- quick` for N = 5000 only). LAMMPS is skipped with a note
//! when `lmp` is not on PATH; 2 "threads" for LAMMPS are 2 MPI ranks (the Debian build has no
//! OPENMP package).

use chargedgas::md::{MdParams, Simulation};
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

const STEPS: u64 = 200;
const WARMUP: u64 = 20;
/// Each configuration runs this many times, alternating ours and LAMMPS; the best time of each
/// is reported (the machine is shared, so the minimum is the least disturbed measurement).
const REPEATS: usize = 3;

fn params(n: usize, threads: usize) -> MdParams {
    MdParams {
        n_particles: n,
        phi: 0.076,
        coulomb_strength: 0.0,
        threads,
        seed: 2024,
        ..Default::default()
    }
}

/// Our engine: seconds per step after a warm-up.
fn ours(n: usize, threads: usize) -> f64 {
    let mut sim = Simulation::new(&params(n, threads)).expect("valid bench parameters");
    sim.run_steps(WARMUP);
    let t = Instant::now();
    sim.run_steps(STEPS);
    t.elapsed().as_secs_f64() / STEPS as f64
}

/// Writes the start state as a LAMMPS `atom_style sphere` data file (mass 1: density 6/π).
fn lammps_data(sim: &Simulation) -> String {
    let l = sim.box_length();
    let n = sim.n_particles();
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    let mut s = format!(
        "chargedgas start state\n\n{n} atoms\n1 atom types\n\n0 {l} xlo xhi\n0 {l} ylo yhi\n\
         0 {l} zlo zhi\n\nAtoms # sphere\n\n"
    );
    let density = 6.0 / std::f64::consts::PI;
    for i in 0..n {
        let _ = writeln!(s, "{} 1 1.0 {density} {} {} {}", i + 1, x[i], y[i], z[i]);
    }
    s.push_str("\nVelocities\n\n");
    for i in 0..n {
        let _ = writeln!(s, "{} {} {} {} 0 0 0", i + 1, vx[i], vy[i], vz[i]);
    }
    s
}

/// LAMMPS seconds per step ("Loop time"), or why not.
fn lammps(n: usize, ranks: usize) -> Result<f64, String> {
    let p = params(n, 1);
    let sim = Simulation::new(&p).map_err(|e| e.to_string())?;
    let dir = std::env::temp_dir().join(format!("chargedgas-bench-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let data = dir.join("start.data");
    std::fs::write(&data, lammps_data(&sim)).map_err(|e| e.to_string())?;
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/lammps/contacts.in");
    let steps = (STEPS + WARMUP).to_string();
    let vars = [
        ("data", data.display().to_string()),
        ("dt", sim.time_step().to_string()),
        ("steps", steps),
        ("kn", (2.0 * p.elastic_strength).to_string()),
        ("gn", (4.0 * p.dissipative_strength).to_string()),
    ];
    let mut cmd = if ranks == 1 {
        Command::new("lmp")
    } else {
        let mut c = Command::new("mpirun");
        c.args([
            "--allow-run-as-root",
            "--oversubscribe",
            "-np",
            &ranks.to_string(),
            "lmp",
        ]);
        c
    };
    cmd.args(["-in", script, "-log", "none", "-screen"])
        .arg(dir.join("screen.txt"));
    for (k, v) in &vars {
        cmd.args(["-var", k, v]);
    }
    let status = cmd.status().map_err(|e| format!("cannot run lmp: {e}"))?;
    let screen = std::fs::read_to_string(dir.join("screen.txt")).unwrap_or_default();
    let _ = std::fs::remove_dir_all(&dir);
    if !status.success() {
        return Err(format!(
            "lmp failed: {}",
            screen.lines().last().unwrap_or("")
        ));
    }
    // "Loop time of 1.234 on 1 procs for 220 steps with 5000 atoms"
    let loop_time: f64 = screen
        .lines()
        .find_map(|l| l.strip_prefix("Loop time of "))
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .ok_or("no 'Loop time' line in the LAMMPS output")?;
    Ok(loop_time / (STEPS + WARMUP) as f64)
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let sizes: &[usize] = if quick { &[5000] } else { &[5000, 50000] };
    println!(
        "MD benchmark, phi = 0.076, E = 278, D = 27.8, contacts only, {STEPS} timed steps, \
         best of {REPEATS}"
    );
    println!(
        "{:>7} {:>8} {:>12} {:>14} {:>14} {:>14} {:>8}",
        "N",
        "threads",
        "ours ms/step",
        "ours ns/p-step",
        "LAMMPS ms/step",
        "LAMMPS ns/p-st",
        "ratio"
    );
    for &n in sizes {
        for threads in [1, 2] {
            let (mut t, mut lt, mut note) = (f64::INFINITY, None::<f64>, String::new());
            for _ in 0..REPEATS {
                t = t.min(ours(n, threads));
                match lammps(n, threads) {
                    Ok(x) => lt = Some(lt.map_or(x, |y| y.min(x))),
                    Err(e) => note = e,
                }
            }
            let per = |s: f64| s * 1e9 / n as f64;
            match lt {
                Some(lt) => println!(
                    "{n:>7} {threads:>8} {:>12.3} {:>14.1} {:>14.3} {:>14.1} {:>8.2}",
                    t * 1e3,
                    per(t),
                    lt * 1e3,
                    per(lt),
                    t / lt
                ),
                None => println!(
                    "{n:>7} {threads:>8} {:>12.3} {:>14.1}   LAMMPS: {note}",
                    t * 1e3,
                    per(t)
                ),
            }
        }
    }
    println!("ratio = ours / LAMMPS time per step (< 1: we are faster)");
}
