//! MD speed: ms per step and ns per particle-step at φ = 0.076, contacts only and contacts +
//! Coulomb (fixed charges ±1 on random halves, K = 1, relative force accuracy 1e-4: our Ewald
//! against LAMMPS coul/long + PPPM), 1 and 2 threads, beside LAMMPS (`lmp`, Debian package) running
//! the same start configuration with the same contact law (benches/lammps/*.in) in the same run.
//! See docs/md-benchmark.md.
//!
//! `cargo bench --bench md` (add `-- quick` for N = 5000 only, `-- contacts` to skip Coulomb).
//! LAMMPS is skipped with a note when `lmp` is not on PATH; 2 "threads" for LAMMPS are 2 MPI ranks
//! (the Debian build has no OPENMP package).

use chargedgas::md::{MdParams, Particles, Simulation};
use std::fmt::Write as _;
use std::process::Command;
use std::time::Instant;

const STEPS: u64 = 200;
const WARMUP: u64 = 20;
/// Each configuration runs this many times, alternating ours and LAMMPS; the best time of each
/// is reported (the machine is shared, so the minimum is the least disturbed measurement).
const REPEATS: usize = 3;
/// LAMMPS coul/long real-space cutoff (the design note: ≈ 6 d0 is optimal at this density).
const LAMMPS_COUL_CUTOFF: f64 = 6.0;

/// The two scenes.
#[derive(Clone, Copy, PartialEq)]
enum Scene {
    Contacts,
    /// Fixed charges ±1, K = 1, Coulomb accuracy 1e-4.
    Coulomb,
}

impl Scene {
    /// (warm-up, timed) steps: plain Ewald is O(N^{3/2}) and slow at N = 50 000.
    fn steps(self, n: usize) -> (u64, u64) {
        match (self, n > 10_000) {
            (Scene::Contacts, _) => (WARMUP, STEPS),
            (Scene::Coulomb, false) => (2, 10),
            (Scene::Coulomb, true) => (1, 2),
        }
    }
}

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

/// The start state of a scene: the default start, with charges ±1 on random halves and no
/// exchange for the Coulomb scene.
fn build(scene: Scene, n: usize, threads: usize) -> Simulation {
    let p = params(n, threads);
    let sim = Simulation::new(&p).expect("valid bench parameters");
    if scene == Scene::Contacts {
        return sim;
    }
    let p = MdParams {
        coulomb_strength: 1.0,
        charge_exchange: 0.0,
        coulomb_accuracy: 1e-4,
        ..p
    };
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    let particles = Particles {
        pos: [x.to_vec(), y.to_vec(), z.to_vec()],
        vel: [vx.to_vec(), vy.to_vec(), vz.to_vec()],
        q: chargedgas::md::start::random_halves(n, 1.0, 2024),
    };
    Simulation::with_particles(&p, particles).expect("valid bench parameters")
}

/// Our engine: seconds per step after a warm-up.
fn ours(scene: Scene, n: usize, threads: usize) -> f64 {
    let (warmup, steps) = scene.steps(n);
    let mut sim = build(scene, n, threads);
    sim.run_steps(warmup);
    let t = Instant::now();
    sim.run_steps(steps);
    t.elapsed().as_secs_f64() / steps as f64
}

/// Writes the start state as a LAMMPS `atom_style sphere` (or `hybrid sphere charge`) data file
/// (mass 1: density 6/π).
fn lammps_data(sim: &Simulation, charged: bool) -> String {
    let l = sim.box_length();
    let n = sim.n_particles();
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    let mut s = format!(
        "chargedgas start state\n\n{n} atoms\n1 atom types\n\n0 {l} xlo xhi\n0 {l} ylo yhi\n\
         0 {l} zlo zhi\n\nAtoms # {}\n\n",
        if charged { "hybrid" } else { "sphere" }
    );
    let density = 6.0 / std::f64::consts::PI;
    let q = sim.charges();
    for i in 0..n {
        let _ = if charged {
            writeln!(
                s,
                "{} 1 {} {} {} 1.0 {density} {}",
                i + 1,
                x[i],
                y[i],
                z[i],
                q[i]
            )
        } else {
            writeln!(s, "{} 1 1.0 {density} {} {} {}", i + 1, x[i], y[i], z[i])
        };
    }
    s.push_str("\nVelocities\n\n");
    for i in 0..n {
        let _ = writeln!(s, "{} {} {} {} 0 0 0", i + 1, vx[i], vy[i], vz[i]);
    }
    s
}

/// LAMMPS seconds per step ("Loop time"), or why not.
fn lammps(scene: Scene, n: usize, ranks: usize) -> Result<f64, String> {
    let sim = build(scene, n, 1);
    let p = *sim.params();
    let (warmup, timed) = scene.steps(n);
    let dir = std::env::temp_dir().join(format!("chargedgas-bench-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let data = dir.join("start.data");
    let charged = scene == Scene::Coulomb;
    std::fs::write(&data, lammps_data(&sim, charged)).map_err(|e| e.to_string())?;
    let script = if charged {
        concat!(env!("CARGO_MANIFEST_DIR"), "/benches/lammps/coulomb.in")
    } else {
        concat!(env!("CARGO_MANIFEST_DIR"), "/benches/lammps/contacts.in")
    };
    let mut vars = vec![
        ("data", data.display().to_string()),
        ("dt", sim.time_step().to_string()),
        ("steps", (warmup + timed).to_string()),
        ("kn", (2.0 * p.elastic_strength).to_string()),
        ("gn", (4.0 * p.dissipative_strength).to_string()),
    ];
    if charged {
        vars.push(("eps", (1.0 / p.coulomb_strength).to_string()));
        vars.push(("rc", LAMMPS_COUL_CUTOFF.to_string()));
        vars.push(("acc", p.coulomb_accuracy.to_string()));
    }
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
    // LAMMPS times the whole run, so its warm-up steps are included (PPPM set-up is not).
    Ok(loop_time / (warmup + timed) as f64)
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let contacts_only = std::env::args().any(|a| a == "contacts");
    let sizes: &[usize] = if quick { &[5000] } else { &[5000, 50000] };
    let scenes: &[Scene] = if contacts_only {
        &[Scene::Contacts]
    } else {
        &[Scene::Contacts, Scene::Coulomb]
    };
    println!(
        "MD benchmark, phi = 0.076, E = 278, D = 27.8, best of {REPEATS}; contacts: {STEPS} timed \
         steps; coulomb (±1, K = 1, 1e-4; ours: Ewald, LAMMPS: coul/long {LAMMPS_COUL_CUTOFF} + \
         pppm): 10 steps (N = 5000), 2 steps (N = 50000)"
    );
    println!(
        "{:>8} {:>7} {:>8} {:>12} {:>14} {:>14} {:>14} {:>8}",
        "scene",
        "N",
        "threads",
        "ours ms/step",
        "ours ns/p-step",
        "LAMMPS ms/step",
        "LAMMPS ns/p-st",
        "ratio"
    );
    for &scene in scenes {
        let name = if scene == Scene::Contacts {
            "contacts"
        } else {
            "coulomb"
        };
        for &n in sizes {
            for threads in [1, 2] {
                // Plain Ewald at N = 50 000 costs seconds per step: one repetition only.
                let repeats = if scene == Scene::Coulomb && n > 10_000 {
                    1
                } else {
                    REPEATS
                };
                let (mut t, mut lt, mut note) = (f64::INFINITY, None::<f64>, String::new());
                for _ in 0..repeats {
                    t = t.min(ours(scene, n, threads));
                    match lammps(scene, n, threads) {
                        Ok(x) => lt = Some(lt.map_or(x, |y| y.min(x))),
                        Err(e) => note = e,
                    }
                }
                let per = |s: f64| s * 1e9 / n as f64;
                match lt {
                    Some(lt) => println!(
                        "{name:>8} {n:>7} {threads:>8} {:>12.3} {:>14.1} {:>14.3} {:>14.1} {:>8.2}",
                        t * 1e3,
                        per(t),
                        lt * 1e3,
                        per(lt),
                        t / lt
                    ),
                    None => println!(
                        "{name:>8} {n:>7} {threads:>8} {:>12.3} {:>14.1}   LAMMPS: {note}",
                        t * 1e3,
                        per(t)
                    ),
                }
            }
        }
    }
    println!("ratio = ours / LAMMPS time per step (< 1: we are faster)");
}
