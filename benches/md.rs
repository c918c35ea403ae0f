//! MD speed beside LAMMPS (`lmp`, Debian package) on the same start configuration with the same
//! contact law (benches/lammps/*.in), at φ = 0.076, N = 5000 and 50 016 (the paper's L = 70).
//! See docs/md-benchmark.md for the protocol and the figures.
//!
//! `cargo bench --bench md` (401 s on the 2-core box at load ≈ 8; `-- quick`: N = 5000 only,
//! `-- contacts`: no Coulomb). Writes `target/md-bench/error_cost.csv` (the error-versus-cost points), plotted by
//! `benches/md_error_cost.py` into docs/md-benchmark-error-cost.png.
//!
//! Protocol:
//! - every timing window is ≥ [`MIN_WINDOW_S`] of timed steps after untimed warm-up steps, on both
//!   sides (ours: `Instant` around `run_steps` after a warm-up; LAMMPS: the "Loop time" of a second
//!   `run` after a warm-up `run`, from its own output, so set-up and warm-up are excluded);
//! - [`REPEATS`] repetitions interleaved (ours, LAMMPS, ours, …), min and median of each;
//! - 1-thread rows pinned to one core (the more idle one when the row starts, the same core for
//!   both codes: `sched_setaffinity`, inherited by `lmp`), 2-thread rows on both cores (ours:
//!   `threads = 2`; LAMMPS: `mpirun -np 2`, the Debian build has no OPENMP package);
//! - the load average is printed per row (the box is shared);
//! - Coulomb (±1 on random halves, K = 1, no charge exchange) pairs the solvers at **equal measured
//!   accuracy**: both codes' absolute RMS force errors, sqrt((1/N) Σ_i |F_i − F_i^ref|²) in
//!   K·q²/d0², against one reference (our Ewald at [`REFERENCE_ACCURACY`]) on the start
//!   configuration (no contacts there, so the forces are Coulomb only); LAMMPS's PPPM accuracy is
//!   scanned, the setting matching our measured error is found by interpolation and measured
//!   (secant refinement), and the one whose measured error is within ±5 % of ours (else the
//!   closest below ours) is timed against ours.
//!   The bench reports measured errors only, so it does not depend on what a solver's accuracy
//!   parameter means.

use chargedgas::md::coulomb::{Accelerations, ChargeSet, CoulombSolver, Ewald};
use chargedgas::md::{default_coulomb_factory, CoulombFactory, CoulombSetup};
use chargedgas::md::{CoulombMethod, MdParams, Particles, Simulation};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Two measured RMS force errors within this relative distance count as equal accuracy.
const EQUAL_ERROR_TOLERANCE: f64 = 0.05;
/// Shortest timed window of one measurement (seconds), both codes.
const MIN_WINDOW_S: f64 = 1.0;
/// Interleaved repetitions per row (min and median reported).
const REPEATS: usize = 3;
/// LAMMPS coul/long real-space cutoff (the design note: ≈ 6 d0 is optimal at this density).
const LAMMPS_COUL_CUTOFF: f64 = 6.0;
/// Relative accuracy of the reference forces (our plain Ewald, `Ewald::with_relative_accuracy`).
const REFERENCE_ACCURACY: f64 = 1e-10;
/// LAMMPS `kspace_style pppm` accuracies scanned for the error-versus-cost curve and the match.
const PPPM_SCAN: &[f64] = &[1e-4, 4e-5, 2e-5, 1e-5, 5e-6];
const PHI: f64 = 0.076;
const SEED: u64 = 2024;

/// One of our Coulomb solvers: how to build it, and the accuracy settings of its error-versus-cost
/// curve (passed as `MdParams::coulomb_accuracy`, whatever that parameter means for the solver).
/// The solver of the head-to-head rows is the first one, at `MdParams::default().coulomb_accuracy`.
struct OurSolver {
    name: &'static str,
    factory: fn() -> CoulombFactory,
    sweep: &'static [f64],
}

/// Our solvers, the default (particle-mesh Ewald) first; accuracies in K·q_rms²/d0².
const SOLVERS: &[OurSolver] = &[
    OurSolver {
        name: "PME",
        factory: mesh_factory,
        sweep: &[3e-4, 1e-4, 3e-5, 1e-5, 3e-6],
    },
    OurSolver {
        name: "Ewald",
        factory: ewald_factory,
        sweep: &[3e-4, 3e-5, 3e-6],
    },
];

/// The production factory with the solver forced to `method`.
fn factory_for(method: CoulombMethod) -> CoulombFactory {
    let inner = default_coulomb_factory();
    std::sync::Arc::new(move |setup: &CoulombSetup| {
        inner(&CoulombSetup {
            method,
            ..setup.clone()
        })
    })
}

fn mesh_factory() -> CoulombFactory {
    factory_for(CoulombMethod::Mesh)
}

fn ewald_factory() -> CoulombFactory {
    factory_for(CoulombMethod::Ewald)
}

/// Engine modes of the cost-per-t* table: a name and how it changes the parameters. The first
/// (every force every step, fixed dt) is also the mode of the head-to-head per-step rows and of
/// the error-versus-cost points; the others are the engine's speed-ups per unit t*
/// (docs/md-mts.md, docs/md-adaptive-step.md), costed as t* advanced per wall second.
type ModeFn = fn(&mut MdParams);
const ENGINE_MODES: &[(&str, ModeFn)] = &[
    ("plain, fixed dt", |p| p.mts_interval = 1),
    ("MTS auto, fixed dt", |p| p.mts_interval = 0),
    ("MTS + adaptive dt", |p| {
        p.mts_interval = 0;
        p.time_step = None;
        p.adaptive_time_step = true;
    }),
];

#[derive(Clone, Copy, PartialEq)]
enum Scene {
    Contacts,
    Coulomb,
}

impl Scene {
    fn name(self) -> &'static str {
        match self {
            Scene::Contacts => "contacts",
            Scene::Coulomb => "coulomb",
        }
    }
    /// Untimed warm-up steps (plain Ewald at N = 50 016 costs ≈ 1 s per step).
    fn warmup(self, n: usize) -> u64 {
        match (self, n > 10_000) {
            (Scene::Contacts, _) => 100,
            (Scene::Coulomb, false) => 2,
            (Scene::Coulomb, true) => 1,
        }
    }
}

// ---- machine -----------------------------------------------------------------------------------

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// The 1-minute load average.
fn load1() -> String {
    load_average()
        .split_whitespace()
        .next()
        .unwrap_or("?")
        .to_string()
}

/// CPUs online (not the affinity mask, which the bench narrows for 1-thread rows).
fn online_cpus() -> usize {
    // SAFETY: sysconf has no preconditions.
    let n = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) };
    usize::try_from(n).unwrap_or(1).max(1)
}

/// (busy, total) jiffies per CPU from /proc/stat.
fn cpu_times() -> Vec<(u64, u64)> {
    let stat = std::fs::read_to_string("/proc/stat").unwrap_or_default();
    stat.lines()
        .filter(|l| l.starts_with("cpu") && !l.starts_with("cpu "))
        .map(|l| {
            let v: Vec<u64> = l
                .split_whitespace()
                .skip(1)
                .filter_map(|x| x.parse().ok())
                .collect();
            let total: u64 = v.iter().sum();
            let idle = v.get(3).copied().unwrap_or(0) + v.get(4).copied().unwrap_or(0);
            (total - idle, total)
        })
        .collect()
}

/// Busy fraction of each CPU over the next 300 ms (before a row starts: the other jobs' share).
fn busy_fractions() -> Vec<f64> {
    let a = cpu_times();
    std::thread::sleep(std::time::Duration::from_millis(300));
    let b = cpu_times();
    a.iter()
        .zip(&b)
        .map(|(a, b)| {
            let (busy, total) = (b.0.saturating_sub(a.0), b.1.saturating_sub(a.1));
            busy as f64 / total.max(1) as f64
        })
        .collect()
}

/// Pins the calling thread (and the threads and processes it starts from now on) to `cpus`.
fn pin(cpus: &[usize]) {
    // SAFETY: cpu_set_t is plain data; CPU_ZERO/CPU_SET write inside it; the call only reads it.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_ZERO(&mut set);
        for &c in cpus {
            libc::CPU_SET(c, &mut set);
        }
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            eprintln!("note: sched_setaffinity({cpus:?}) failed; running unpinned");
        }
    }
}

/// CPUs of a row, and how busy they were just before it (other jobs: the bench is idle then):
/// one CPU, the more idle one, for 1 thread; the first `threads` otherwise.
fn cpus_for(threads: usize) -> (Vec<usize>, f64) {
    let busy = busy_fractions();
    let cpus: Vec<usize> = if threads == 1 {
        let idle = busy
            .iter()
            .enumerate()
            .min_by(|x, y| x.1.total_cmp(y.1))
            .map_or(0, |(i, _)| i);
        vec![idle]
    } else {
        (0..threads.min(online_cpus())).collect()
    };
    let b = cpus.iter().filter_map(|&c| busy.get(c)).sum::<f64>() / cpus.len() as f64;
    (cpus, b)
}

fn min_median(v: &[f64]) -> (f64, f64) {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    let median = if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    };
    (s[0], median)
}

// ---- scenes ------------------------------------------------------------------------------------

fn params(n: usize, threads: usize, scene: Scene, accuracy: f64) -> MdParams {
    MdParams {
        n_particles: n,
        phi: PHI,
        coulomb_strength: if scene == Scene::Coulomb { 1.0 } else { 0.0 },
        charge_exchange: 0.0,
        coulomb_accuracy: accuracy,
        threads,
        seed: SEED,
        ..Default::default()
    }
}

/// The start configuration of size `n`: the default start (seeded), charges ±1 on random halves.
fn start_particles(n: usize) -> Particles {
    let sim = Simulation::new(&params(n, 1, Scene::Contacts, 1e-4)).expect("valid bench scene");
    assert_eq!(sim.contacts(), 0, "the start state has no overlaps");
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    Particles {
        pos: [x.to_vec(), y.to_vec(), z.to_vec()],
        vel: [vx.to_vec(), vy.to_vec(), vz.to_vec()],
        q: chargedgas::md::start::random_halves(n, 1.0, SEED),
    }
}

/// Our side of one measurement.
struct Ours<'a> {
    scene: Scene,
    particles: &'a Particles,
    threads: usize,
    accuracy: f64,
    factory: CoulombFactory,
    mode: ModeFn,
}

/// A timed window: seconds per step, and wall seconds per unit of simulated time.
#[derive(Clone, Copy)]
struct Timing {
    per_step: f64,
    per_time: f64,
}

fn time_ours(o: &Ours<'_>) -> Timing {
    let n = o.particles.q.len();
    let mut p = params(n, o.threads, o.scene, o.accuracy);
    (o.mode)(&mut p);
    let mut parts = o.particles.clone();
    if o.scene == Scene::Contacts {
        parts.q.iter_mut().for_each(|q| *q = 0.0);
    }
    let mut sim = Simulation::with_particles_and_coulomb(&p, parts, o.factory.clone())
        .expect("valid bench scene");
    let warm = o.scene.warmup(n);
    let t = Instant::now();
    sim.run_steps(warm);
    let warm_per_step = t.elapsed().as_secs_f64() / warm as f64;
    // Chunks of ≈ 0.1 s, so checking the clock costs nothing.
    let chunk = ((0.1 / warm_per_step) as u64).max(1);
    let (step0, time0) = (sim.steps_taken(), sim.time());
    let t = Instant::now();
    while t.elapsed().as_secs_f64() < MIN_WINDOW_S {
        sim.run_steps(chunk);
    }
    let wall = t.elapsed().as_secs_f64();
    Timing {
        per_step: wall / (sim.steps_taken() - step0) as f64,
        per_time: wall / (sim.time() - time0),
    }
}

// ---- LAMMPS ------------------------------------------------------------------------------------

/// Writes the start state as a LAMMPS `atom_style sphere` (or `hybrid sphere charge`) data file
/// (diameter 1, density 6/π: mass 1).
fn lammps_data(p: &Particles, box_len: f64, charged: bool) -> String {
    let l = box_len;
    let n = p.q.len();
    let [x, y, z] = &p.pos;
    let [vx, vy, vz] = &p.vel;
    let mut s = format!(
        "chargedgas start state\n\n{n} atoms\n1 atom types\n\n0 {l} xlo xhi\n0 {l} ylo yhi\n\
         0 {l} zlo zhi\n\nAtoms # {}\n\n",
        if charged { "hybrid" } else { "sphere" }
    );
    let density = 6.0 / std::f64::consts::PI;
    for i in 0..n {
        let _ = if charged {
            writeln!(
                s,
                "{} 1 {} {} {} 1.0 {density} {}",
                i + 1,
                x[i],
                y[i],
                z[i],
                p.q[i]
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

/// One LAMMPS scene on disk: the data file of a size and charge state.
struct LammpsScene {
    dir: PathBuf,
    data: PathBuf,
    scene: Scene,
    n: usize,
    dt: f64,
    params: MdParams,
}

impl LammpsScene {
    fn new(scene: Scene, particles: &Particles) -> Result<Self, String> {
        let n = particles.q.len();
        let p = params(n, 1, scene, 1e-4);
        let dir = std::env::temp_dir().join(format!(
            "chargedgas-bench-{}-{}-{n}",
            std::process::id(),
            scene.name()
        ));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let data = dir.join("start.data");
        let text = lammps_data(particles, p.box_length(), scene == Scene::Coulomb);
        std::fs::write(&data, text).map_err(|e| e.to_string())?;
        let dt = chargedgas::md::default_time_step(&p);
        Ok(Self {
            dir,
            data,
            scene,
            n,
            dt,
            params: p,
        })
    }
}

impl Drop for LammpsScene {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// What one LAMMPS invocation returned.
struct LammpsRun {
    /// Timed window (the second run's "Loop time") and its steps.
    window: f64,
    steps: u64,
    /// PPPM's chosen G and grid, when Coulomb.
    pppm: Option<String>,
    /// Forces at step 0 (sorted by atom id), when asked for.
    forces: Option<[Vec<f64>; 3]>,
}

fn which(bin: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {bin}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Runs LAMMPS: `run 0` (optionally dumping forces), `run warm`, `run steps` (timed).
fn lammps_once(
    s: &LammpsScene,
    ranks: usize,
    acc: f64,
    steps: u64,
    dump: bool,
) -> Result<LammpsRun, String> {
    let charged = s.scene == Scene::Coulomb;
    let script = if charged {
        concat!(env!("CARGO_MANIFEST_DIR"), "/benches/lammps/coulomb.in")
    } else {
        concat!(env!("CARGO_MANIFEST_DIR"), "/benches/lammps/contacts.in")
    };
    let dump_file = s.dir.join("forces.dump");
    let screen = s.dir.join("screen.txt");
    let mut vars = vec![
        ("data", s.data.display().to_string()),
        ("dt", s.dt.to_string()),
        ("warm", s.scene.warmup(s.n).to_string()),
        ("steps", steps.to_string()),
        ("kn", (2.0 * s.params.elastic_strength).to_string()),
        ("gn", (4.0 * s.params.dissipative_strength).to_string()),
    ];
    if charged {
        vars.push(("eps", "1".into())); // dielectric 1/K, K = 1
        vars.push(("rc", LAMMPS_COUL_CUTOFF.to_string()));
        vars.push(("acc", acc.to_string()));
        vars.push(("dumpit", u8::from(dump).to_string()));
        vars.push(("dump", dump_file.display().to_string()));
    }
    let mut cmd = if ranks == 1 {
        Command::new("lmp")
    } else {
        let mut c = Command::new("mpirun");
        c.args([
            "--allow-run-as-root",
            "--oversubscribe",
            "--bind-to",
            "core",
            // Yield instead of spinning while waiting: fairer on a shared box, ~free on an idle one.
            "--mca",
            "mpi_yield_when_idle",
            "1",
            "-np",
            &ranks.to_string(),
            "lmp",
        ]);
        c
    };
    cmd.args(["-in", script, "-log", "none", "-screen"])
        .arg(&screen);
    for (k, v) in &vars {
        cmd.args(["-var", k, v]);
    }
    let out = cmd.output().map_err(|e| format!("cannot run lmp: {e}"))?;
    let text = std::fs::read_to_string(&screen).unwrap_or_default();
    if !out.status.success() {
        let why = text
            .lines()
            .rfind(|l| l.contains("ERROR"))
            .or(text.lines().last())
            .unwrap_or("");
        return Err(format!("lmp failed: {why}"));
    }
    // "Loop time of 1.234 on 1 procs for 220 steps with 5000 atoms": the last one is the timed run.
    let window: f64 = text
        .lines()
        .filter_map(|l| l.strip_prefix("Loop time of "))
        .next_back()
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .ok_or("no 'Loop time' line in the LAMMPS output")?;
    let pppm = charged.then(|| {
        let g = text
            .lines()
            .find_map(|l| l.trim().strip_prefix("G vector (1/distance) = "))
            .unwrap_or("?");
        let grid = text
            .lines()
            .find_map(|l| l.trim().strip_prefix("grid = "))
            .unwrap_or("?");
        format!(
            "g={:.4} grid={}",
            g.parse::<f64>().unwrap_or(f64::NAN),
            grid.replace(' ', "x")
        )
    });
    let forces = if dump {
        Some(read_dump_forces(&dump_file, s.n)?)
    } else {
        None
    };
    Ok(LammpsRun {
        window,
        steps,
        pppm,
        forces,
    })
}

/// Runs LAMMPS with a window of at least [`MIN_WINDOW_S`], starting from a guess of its time per
/// step (updated), redoing a run whose window came out short.
fn lammps(
    s: &LammpsScene,
    ranks: usize,
    acc: f64,
    per_step_guess: &mut f64,
    dump: bool,
) -> Result<LammpsRun, String> {
    let mut dump = dump;
    let mut forces = None;
    for _ in 0..4 {
        let steps = ((1.25 * MIN_WINDOW_S / *per_step_guess).ceil() as u64).max(1);
        let mut run = lammps_once(s, ranks, acc, steps, dump)?;
        *per_step_guess = run.window / run.steps as f64;
        if run.forces.is_some() {
            forces = run.forces.take();
            dump = false;
        }
        if run.window >= MIN_WINDOW_S {
            run.forces = forces;
            return Ok(run);
        }
    }
    Err("LAMMPS window stayed below the minimum".into())
}

/// Forces from a `write_dump … custom id fx fy fz modify sort id` file.
fn read_dump_forces(path: &Path, n: usize) -> Result<[Vec<f64>; 3], String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("LAMMPS dump: {e}"))?;
    let body = text
        .split("ITEM: ATOMS id fx fy fz")
        .nth(1)
        .ok_or("LAMMPS dump without atoms")?;
    let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    let mut seen = 0;
    for line in body.lines().filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().map_err(|_| format!("LAMMPS dump line '{line}'")))
            .collect::<Result<_, _>>()?;
        let id = v[0] as usize;
        if v.len() != 4 || id == 0 || id > n {
            return Err(format!("LAMMPS dump line '{line}'"));
        }
        for c in 0..3 {
            f[c][id - 1] = v[c + 1];
        }
        seen += 1;
    }
    if seen != n {
        return Err(format!("LAMMPS dump has {seen} atoms, expected {n}"));
    }
    Ok(f)
}

// ---- accuracy ----------------------------------------------------------------------------------

fn coulomb_forces(solver: &mut dyn CoulombSolver, p: &Particles) -> [Vec<f64>; 3] {
    let n = p.q.len();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(online_cpus())
        .build()
        .expect("thread pool");
    let (mut ax, mut ay, mut az) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    solver.add_accelerations(
        ChargeSet {
            x: &p.pos[0],
            y: &p.pos[1],
            z: &p.pos[2],
            q: &p.q,
        },
        1.0,
        Accelerations {
            ax: &mut ax,
            ay: &mut ay,
            az: &mut az,
        },
        &pool,
    );
    [ax, ay, az]
}

/// Absolute RMS force error sqrt((1/N) Σ_i |F_i − F_i^ref|²).
fn rms_error(f: &[Vec<f64>; 3], reference: &[Vec<f64>; 3]) -> f64 {
    let n = f[0].len();
    let s: f64 = (0..3)
        .map(|c| {
            f[c].iter()
                .zip(&reference[c])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<f64>()
        })
        .sum();
    (s / n as f64).sqrt()
}

fn our_error(
    s: &OurSolver,
    p: &Particles,
    box_len: f64,
    acc: f64,
    reference: &[Vec<f64>; 3],
) -> Result<f64, String> {
    let setup = CoulombSetup {
        box_length: box_len,
        n_particles: p.q.len(),
        accuracy: acc,
        // The factory of `s` overrides it.
        method: CoulombMethod::Mesh,
        workload: chargedgas::md::coulomb::Workload::uniform(),
    };
    let mut solver = ((s.factory)())(&setup)?;
    Ok(rms_error(&coulomb_forces(solver.as_mut(), p), reference))
}

/// One point of the error-versus-cost plot.
struct Point {
    n: usize,
    code: String,
    setting: f64,
    error: f64,
    ms_per_step: f64,
    note: String,
    /// 1-minute load average when the point was measured.
    load: String,
}

// ---- main --------------------------------------------------------------------------------------

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    let contacts_only = std::env::args().any(|a| a == "contacts");
    let sizes: &[usize] = if quick { &[5000] } else { &[5000, 50_016] };
    let have_lammps = which("lmp");
    let have_mpirun = which("mpirun");
    let cpus = online_cpus();
    let t_bench = Instant::now();
    println!(
        "MD benchmark, phi = {PHI}, E = 278, D = 27.8, dt = {:.6}; windows >= {MIN_WINDOW_S} s after \
         warm-up, {REPEATS} interleaved repetitions (min / median); {cpus} CPUs online; load \
         average at start {}",
        chargedgas::md::default_time_step(&MdParams::default()),
        load_average()
    );
    if !have_lammps {
        println!("note: `lmp` is not on PATH: LAMMPS columns are skipped");
    }
    let default_acc = MdParams::default().coulomb_accuracy;
    let mut points: Vec<Point> = Vec::new();
    let mut rows: Vec<String> = Vec::new();
    // (scene, n, threads) → (ours per step, ours per t*, LAMMPS per step)
    let mut costs: Vec<(Scene, usize, usize, f64, f64, Option<f64>)> = Vec::new();
    let header = format!(
        "{:>8} {:>6} {:>3} {:>19} {:>19} {:>6} {:>14} {:>12} {:>8} {:>5} {:>5}",
        "scene",
        "N",
        "thr",
        "ours ms/step",
        "LAMMPS ms/step",
        "ratio",
        "ours error",
        "LAMMPS error",
        "pppm",
        "load",
        "busy"
    );
    for &n in sizes {
        let particles = start_particles(n);
        let box_len = params(n, 1, Scene::Coulomb, default_acc).box_length();
        let scenes: &[Scene] = if contacts_only {
            &[Scene::Contacts]
        } else {
            &[Scene::Contacts, Scene::Coulomb]
        };
        for &scene in scenes {
            let lscene = if have_lammps {
                match LammpsScene::new(scene, &particles) {
                    Ok(s) => Some(s),
                    Err(e) => {
                        println!("note: LAMMPS data file: {e}");
                        None
                    }
                }
            } else {
                None
            };
            // Coulomb: accuracy of both codes, the match, and the error-versus-cost points.
            let mut pppm_acc = 1e-4;
            let mut lmp_guess: HashMap<usize, f64> = HashMap::new();
            let (mut our_err, mut lmp_err, mut pppm_note) = (f64::NAN, f64::NAN, String::new());
            if scene == Scene::Coulomb {
                let t = Instant::now();
                let mut reference_solver =
                    Ewald::with_relative_accuracy(box_len, n, REFERENCE_ACCURACY)
                        .expect("reference Ewald");
                let reference = coulomb_forces(&mut reference_solver, &particles);
                println!(
                    "N = {n}: reference forces (Ewald, accuracy parameter {REFERENCE_ACCURACY:e}) \
                     in {:.1} s",
                    t.elapsed().as_secs_f64()
                );
                let (one, _) = cpus_for(1);
                pin(&one);
                for (k, s) in SOLVERS.iter().enumerate() {
                    let mut settings = s.sweep.to_vec();
                    if k == 0 && !settings.contains(&default_acc) {
                        settings.push(default_acc);
                    }
                    for acc in settings {
                        // A setting outside the solver's range (e.g. after a change of what the
                        // parameter means) is reported and skipped, not fatal.
                        let error = match our_error(s, &particles, box_len, acc, &reference) {
                            Ok(e) => e,
                            Err(e) => {
                                println!("  ours {} setting {acc:e}: skipped ({e})", s.name);
                                continue;
                            }
                        };
                        let timing = time_ours(&Ours {
                            scene,
                            particles: &particles,
                            threads: 1,
                            accuracy: acc,
                            factory: (s.factory)(),
                            mode: ENGINE_MODES[0].1,
                        });
                        println!(
                            "  ours {:<6} setting {acc:>8.1e}: RMS force error {error:.3e}, \
                             {:.2} ms/step (1 thread, cpu {})",
                            s.name,
                            timing.per_step * 1e3,
                            one[0]
                        );
                        points.push(Point {
                            n,
                            code: s.name.into(),
                            setting: acc,
                            error,
                            ms_per_step: timing.per_step * 1e3,
                            note: String::new(),
                            load: load1(),
                        });
                        if k == 0 && acc == default_acc {
                            our_err = error;
                        }
                    }
                }
                if let Some(ls) = &lscene {
                    let mut guess = 0.01 * (n as f64 / 5000.0);
                    let mut scan: Vec<(f64, f64)> = Vec::new();
                    let run_scan = |acc: f64, guess: &mut f64, points: &mut Vec<Point>| match lammps(
                        ls, 1, acc, guess, true,
                    ) {
                        Ok(run) => {
                            let forces = run.forces.as_ref().expect("dumped forces");
                            let error = rms_error(forces, &reference);
                            let ms = run.window / run.steps as f64 * 1e3;
                            let note = run.pppm.clone().unwrap_or_default();
                            println!(
                                "  LAMMPS pppm {acc:>8.2e}: RMS force error {error:.3e}, \
                                     {ms:.2} ms/step (1 rank) {note}"
                            );
                            points.push(Point {
                                n,
                                code: "LAMMPS PPPM".into(),
                                setting: acc,
                                error,
                                ms_per_step: ms,
                                note: note.clone(),
                                load: load1(),
                            });
                            Some((error, note))
                        }
                        Err(e) => {
                            println!("  LAMMPS pppm {acc:e}: {e}");
                            None
                        }
                    };
                    for &acc in PPPM_SCAN {
                        if let Some((e, _)) = run_scan(acc, &mut guess, &mut points) {
                            scan.push((acc, e));
                        }
                    }
                    // Interpolate log(error) against log(acc) to our error and verify by
                    // measuring, refining by the secant up to twice; pair with the measured
                    // setting nearest to our error within EQUAL_ERROR_TOLERANCE, else with the
                    // closest one below it (more accurate than ours: flatters LAMMPS' cost).
                    let mut candidates: Vec<(f64, f64)> = scan.clone();
                    if our_err.is_finite() {
                        let mut bracket = scan
                            .windows(2)
                            .find(|w| (w[0].1 - our_err) * (w[1].1 - our_err) <= 0.0)
                            .map(|w| (w[0], w[1]));
                        for _ in 0..3 {
                            let Some(((a0, e0), (a1, e1))) = bracket else {
                                break;
                            };
                            let (la0, le0, la1, le1) = (a0.ln(), e0.ln(), a1.ln(), e1.ln());
                            let a = (la0 + (our_err.ln() - le0) * (la1 - la0) / (le1 - le0)).exp();
                            let a = format!("{a:.3e}").parse().unwrap_or(a);
                            let Some((e, _)) = run_scan(a, &mut guess, &mut points) else {
                                break;
                            };
                            candidates.push((a, e));
                            if (e / our_err - 1.0).abs() <= EQUAL_ERROR_TOLERANCE {
                                break;
                            }
                            // Keep the new point and the old one on the other side of ours.
                            bracket = Some(if (e - our_err) * (e0 - our_err) <= 0.0 {
                                ((a0, e0), (a, e))
                            } else {
                                ((a, e), (a1, e1))
                            });
                        }
                    }
                    let distance = |c: &&(f64, f64)| (c.1 / our_err).ln().abs();
                    let equal = candidates
                        .iter()
                        .filter(|c| (c.1 / our_err - 1.0).abs() <= EQUAL_ERROR_TOLERANCE)
                        .min_by(|x, y| distance(x).total_cmp(&distance(y)));
                    let below = candidates
                        .iter()
                        .filter(|c| c.1 <= our_err)
                        .max_by(|x, y| x.1.total_cmp(&y.1));
                    let chosen = equal
                        .or(below)
                        .or_else(|| candidates.iter().min_by(|x, y| x.1.total_cmp(&y.1)));
                    if let Some(&(a, e)) = chosen {
                        pppm_acc = a;
                        lmp_err = e;
                        pppm_note = points
                            .iter()
                            .rfind(|p| p.n == n && p.code == "LAMMPS PPPM" && p.setting == a)
                            .map(|p| p.note.clone())
                            .unwrap_or_default();
                        if let Some(p) = points
                            .iter()
                            .rfind(|p| p.n == n && p.code == "LAMMPS PPPM" && p.setting == a)
                        {
                            lmp_guess.insert(1, p.ms_per_step * 1e-3);
                            lmp_guess.insert(2, 0.5 * p.ms_per_step * 1e-3);
                        }
                    }
                    println!(
                        "  equal measured accuracy: ours {} {default_acc:e} ({our_err:.3e}) against \
                         pppm {pppm_acc:.3e} ({lmp_err:.3e}) {pppm_note}",
                        SOLVERS[0].name
                    );
                }
            }
            // Head-to-head rows, interleaved.
            for threads in [1usize, 2] {
                if threads > cpus {
                    continue;
                }
                let (row_cpus, busy) = cpus_for(threads);
                pin(&row_cpus);
                let load = load1();
                let (mut ours_t, mut ours_pt, mut lmp_t) = (Vec::new(), Vec::new(), Vec::new());
                let mut note = String::new();
                let mut guess = lmp_guess.get(&threads).copied().unwrap_or(1e-3);
                for _ in 0..REPEATS {
                    let t = time_ours(&Ours {
                        scene,
                        particles: &particles,
                        threads,
                        accuracy: default_acc,
                        factory: (SOLVERS[0].factory)(),
                        mode: ENGINE_MODES[0].1,
                    });
                    ours_t.push(t.per_step);
                    ours_pt.push(t.per_time);
                    if let Some(ls) = &lscene {
                        if threads > 1 && !have_mpirun {
                            note = "no mpirun".into();
                            continue;
                        }
                        match lammps(ls, threads, pppm_acc, &mut guess, false) {
                            Ok(r) => lmp_t.push(r.window / r.steps as f64),
                            Err(e) => note = e,
                        }
                    }
                }
                let (o_min, o_med) = min_median(&ours_t);
                let lmp = (!lmp_t.is_empty()).then(|| min_median(&lmp_t));
                let errs = if scene == Scene::Coulomb {
                    (
                        format!("{} {our_err:.2e}", SOLVERS[0].name),
                        format!("{lmp_err:.2e}"),
                        format!("{pppm_acc:.2e}"),
                    )
                } else {
                    ("-".into(), "-".into(), "-".into())
                };
                let row = format!(
                    "{:>8} {n:>6} {threads:>3} {:>19} {:>19} {:>6} {:>14} {:>12} {:>8} {:>5} {:>4.0}%",
                    scene.name(),
                    format!("{:.3} / {:.3}", o_min * 1e3, o_med * 1e3),
                    lmp.map_or(note.clone(), |(m, d)| format!(
                        "{:.3} / {:.3}",
                        m * 1e3,
                        d * 1e3
                    )),
                    lmp.map_or("-".into(), |(m, _)| format!("{:.2}", o_min / m)),
                    errs.0,
                    errs.1,
                    errs.2,
                    load,
                    busy * 100.0,
                );
                println!("{header}\n{row}   (cpus {row_cpus:?})");
                rows.push(row);
                costs.push((
                    scene,
                    n,
                    threads,
                    o_min,
                    min_median(&ours_pt).0,
                    lmp.map(|l| l.0),
                ));
            }
            pin(&(0..cpus).collect::<Vec<_>>());
        }
    }
    println!(
        "\nSummary (ms/step min / median; ratio = ours/LAMMPS of the minima, < 1: we are faster; \
         errors: absolute RMS Coulomb force error in K q^2/d0^2 against one reference; pppm: the \
         LAMMPS accuracy setting matched to ours; load: 1-min load average at the row's start; \
         busy: how busy the row's cores were just before it, i.e. other jobs)"
    );
    println!("{header}");
    for r in &rows {
        println!("{r}");
    }
    // Cost per unit t*: the user's figure.
    println!("\nCost per unit t* (wall seconds per t*, best of the repetitions; LAMMPS at its fixed dt; projected t* = 0 -> 1000 at the start state's cost)");
    println!(
        "{:>8} {:>6} {:>3} {:>18} {:>10} {:>10} {:>10} {:>11}",
        "scene", "N", "thr", "ours mode", "ours s/t*", "LAMMPS", "ours 1000", "LAMMPS 1000"
    );
    let dt = chargedgas::md::default_time_step(&MdParams::default());
    for &(scene, n, threads, _, per_t, lmp) in &costs {
        for (k, (mode, f)) in ENGINE_MODES.iter().enumerate() {
            let per_t = if k == 0 {
                per_t
            } else {
                let p = Particles::clone(&start_particles(n));
                time_ours(&Ours {
                    scene,
                    particles: &p,
                    threads,
                    accuracy: default_acc,
                    factory: (SOLVERS[0].factory)(),
                    mode: *f,
                })
                .per_time
            };
            println!(
                "{:>8} {n:>6} {threads:>3} {mode:>18} {per_t:>10.3} {:>10} {:>9.2}h {:>11}",
                scene.name(),
                lmp.map_or("-".into(), |l| format!("{:.3}", l / dt)),
                per_t * 1000.0 / 3600.0,
                lmp.map_or("-".into(), |l| format!("{:.2}h", l / dt * 1000.0 / 3600.0)),
            );
        }
    }
    if !points.is_empty() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/md-bench");
        let file = dir.join("error_cost.csv");
        let mut csv = String::from("n,code,setting,rms_force_error,ms_per_step,note,load\n");
        for p in &points {
            let _ = writeln!(
                csv,
                "{},{},{:e},{:e},{:.4},{},{}",
                p.n, p.code, p.setting, p.error, p.ms_per_step, p.note, p.load
            );
        }
        match std::fs::create_dir_all(&dir).and_then(|_| std::fs::write(&file, csv)) {
            Ok(()) => println!("\nerror-versus-cost points: {}", file.display()),
            Err(e) => println!("\nnote: could not write {}: {e}", file.display()),
        }
    }
    println!(
        "bench wall time {:.0} s; load average at end {}",
        t_bench.elapsed().as_secs_f64(),
        load_average()
    );
}
