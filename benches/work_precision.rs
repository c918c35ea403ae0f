//! Work-precision benchmark of the Rosenbrock integrator (`chargedgas::ode`): global error
//! against a reference versus CPU time, rtol = 1e-3 … 1e-12, on the scenes of
//! `work_precision/scenes.rs` with 100 output times each. Prints a table and writes CSV files
//! that `benches/work_precision.py` (SciPy on the same compiled RHS, table, plot) reads.
//!
//! Run: `cargo bench --bench work_precision [-- --out DIR]` (DIR defaults to
//! target/work_precision). With `--features bench-diffsol`, diffsol's solvers run too.
//! The whole report: `.venv/bin/python benches/work_precision.py`.

#[path = "work_precision/scenes.rs"]
mod scenes;
#[cfg(feature = "bench-diffsol")]
#[path = "work_precision/with_diffsol.rs"]
mod with_diffsol;

use chargedgas::ode::{Integrator, Method, Settings, Tolerances};
use scenes::{Scene, N};
use std::fmt::Write as _;
use std::path::PathBuf;

pub const RTOLS: [f64; 10] = [
    1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12,
];

/// Process CPU time in seconds.
pub fn cpu_time() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into the valid pointer it is given.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_PROCESS_CPUTIME_ID) failed");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Minimum CPU time of `run` over repetitions: at least 3, and until 0.2 s have been spent.
pub fn min_cpu_time(mut run: impl FnMut()) -> f64 {
    let mut best = f64::INFINITY;
    let mut spent = 0.0;
    let mut reps = 0;
    while reps < 3 || (spent < 0.2 && reps < 10_000) {
        let t0 = cpu_time();
        run();
        let dt = cpu_time() - t0;
        best = best.min(dt);
        spent += dt;
        reps += 1;
    }
    best
}

/// max over outputs and components of |obs − ref| / (|ref| + error_floor), on the observed
/// state (`Scene::observe` of the integrated `ys`; `reference` is observed already).
pub fn global_error(scene: &Scene, ys: &[[f64; N]], reference: &[[f64; N]]) -> f64 {
    let scale = scene.spec().error_floor;
    let mut worst: f64 = 0.0;
    for (y, r) in ys.iter().zip(reference) {
        let y = scene.observe(y);
        for i in 0..N {
            let e = (y[i] - r[i]).abs() / (r[i].abs() + scale[i]);
            worst = worst.max(if e.is_nan() { f64::INFINITY } else { e });
        }
    }
    worst
}

pub fn tolerances(scene: &Scene, rtol: f64) -> Tolerances<N> {
    let scale = scene.spec().scale;
    Tolerances::new(rtol, scale.map(|s| rtol * s)).expect("benchmark tolerances are valid")
}

/// One run of `method` through the scene's output times: landing on each (`interpolated` false:
/// what KineticSim and its FMU do at every communication point) or landing on the last only and
/// interpolating the others with the method's continuous extension
/// (`Integrator::solve_at_interpolated`, as SciPy's `t_eval`).
fn run_method(
    scene: &Scene,
    method: Method,
    rtol: f64,
    interpolated: bool,
) -> Result<(Vec<[f64; N]>, u64, u64), String> {
    let spec = scene.spec();
    let settings = Settings {
        method,
        ..Settings::default()
    };
    let mut ig = Integrator::with_settings(0.0, spec.y0, tolerances(scene, rtol), settings)
        .map_err(|e| e.to_string())?;
    let times = scene.integration_output_times();
    let ys = if interpolated {
        ig.solve_at_interpolated(scene, &times)
    } else {
        ig.solve_at(scene, &times)
    }
    .map_err(|e| e.to_string())?;
    Ok((
        ys,
        ig.stats().steps,
        ig.stats().rhs_evals + ig.stats().jac_evals * N as u64,
    ))
}

pub struct Row {
    pub solver: String,
    pub scene: &'static str,
    pub rtol: f64,
    pub error: f64,
    pub cpu_s: f64,
    pub steps: u64,
    pub rhs_evals: u64,
}

fn main() {
    let mut out = PathBuf::from("target/work_precision");
    let mut only: Option<Vec<String>> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        if a == "--out" {
            out = PathBuf::from(args.next().expect("--out DIR"));
        } else if a == "--only" {
            let names = args.next().expect("--only NAME[,NAME…]");
            only = Some(names.split(',').map(str::to_owned).collect());
        }
    }
    std::fs::create_dir_all(&out).expect("create the output directory");

    let mut scenes_csv = String::from(
        "index,scene,t_end,y0_0,y0_1,y0_2,scale_0,scale_1,scale_2,floor_0,floor_1,floor_2,\
         tightest_rtol\n",
    );
    let mut rows: Vec<Row> = Vec::new();
    let mut f_cost: Vec<(&'static str, f64)> = Vec::new();
    for (index, scene) in Scene::all().iter().enumerate() {
        let spec = scene.spec();
        if only
            .as_ref()
            .is_some_and(|o| !o.iter().any(|n| n == spec.name))
        {
            continue;
        }
        let times = scene.output_times();
        let reference: Vec<[f64; N]> = match scene.exact(0.0) {
            Some(_) => times
                .iter()
                .map(|&t| scene.exact(t).expect("exact"))
                .collect(),
            None => run_method(scene, Method::Rodas5P, spec.reference_rtol, false)
                .expect("reference run")
                .0
                .iter()
                .map(|y| scene.observe(y))
                .collect(),
        };
        let _ = writeln!(
            scenes_csv,
            "{index},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
            spec.name,
            spec.t_end,
            spec.y0[0],
            spec.y0[1],
            spec.y0[2],
            spec.scale[0],
            spec.scale[1],
            spec.scale[2],
            spec.error_floor[0],
            spec.error_floor[1],
            spec.error_floor[2],
            spec.tightest_rtol
        );
        if let Scene::Kinetic(k) = scene {
            // Cost of one f evaluation, averaged over the reference trajectory's states.
            let states: Vec<[f64; N]> = reference
                .iter()
                .map(chargedgas::kinetic::sim::LogCoordinates::to_z)
                .collect();
            let cpu = min_cpu_time(|| {
                for z in &states {
                    let _ = std::hint::black_box(chargedgas::ode::OdeSystem::rhs(
                        scene,
                        0.0,
                        std::hint::black_box(z),
                    ));
                }
            });
            f_cost.push((k.name, cpu / states.len() as f64));
        }
        // t: output time; t_int: the solvers' independent variable there (log time for the
        // kinetic scenes); y: the observed reference state.
        let mut ref_csv = String::from("t,t_int,y0,y1,y2\n");
        for (t, r) in times.iter().zip(&reference) {
            let t_int = scene.integration_time(*t);
            let _ = writeln!(ref_csv, "{t:e},{t_int:e},{:e},{:e},{:e}", r[0], r[1], r[2]);
        }
        std::fs::write(out.join(format!("reference_{}.csv", spec.name)), ref_csv).expect("write");

        for (method, interpolated, name) in [
            (Method::Auto, false, "auto"),
            (Method::Auto, true, "auto-dense"),
            (Method::Rodas5P, false, "rodas5p"),
            (Method::Rodas5P, true, "rodas5p-dense"),
            (Method::Rodas4, false, "rodas4"),
        ] {
            for rtol in RTOLS.into_iter().filter(|&r| r >= spec.tightest_rtol) {
                let run = run_method(scene, method, rtol, interpolated);
                let (error, steps, rhs_evals) = match run {
                    Ok((ys, steps, evals)) => (global_error(scene, &ys, &reference), steps, evals),
                    Err(e) => {
                        eprintln!("{name} {} rtol {rtol:e}: {e}", spec.name);
                        (f64::INFINITY, 0, 0)
                    }
                };
                let cpu_s = min_cpu_time(|| {
                    let _ = std::hint::black_box(run_method(scene, method, rtol, interpolated));
                });
                rows.push(Row {
                    solver: name.into(),
                    scene: spec.name,
                    rtol,
                    error,
                    cpu_s,
                    steps,
                    rhs_evals,
                });
            }
        }
        #[cfg(feature = "bench-diffsol")]
        rows.extend(with_diffsol::rows(scene, &reference));
    }
    std::fs::write(out.join("scenes.csv"), scenes_csv).expect("write scenes.csv");

    let mut csv = String::from("solver,scene,rtol,error,cpu_s,steps,rhs_evals\n");
    println!(
        "{:<10} {:<16} {:>7} {:>10} {:>11} {:>7} {:>8}",
        "scene", "solver", "rtol", "error", "cpu [µs]", "steps", "f evals"
    );
    for r in &rows {
        let _ = writeln!(
            csv,
            "{},{},{:e},{:e},{:e},{},{}",
            r.solver, r.scene, r.rtol, r.error, r.cpu_s, r.steps, r.rhs_evals
        );
        println!(
            "{:<10} {:<16} {:>7.0e} {:>10.2e} {:>11.1} {:>7} {:>8}",
            r.scene,
            r.solver,
            r.rtol,
            r.error,
            r.cpu_s * 1e6,
            r.steps,
            r.rhs_evals
        );
    }
    std::fs::write(out.join("rust.csv"), csv).expect("write rust.csv");
    println!("\nTarget: t = 0 → 1e4 with 100 outputs at rtol 1e-8 in < 1 ms (3 components):");
    for r in rows
        .iter()
        .filter(|r| r.rtol == 1e-8 && r.solver.starts_with("rodas5p"))
    {
        println!(
            "  {:<10} {:<14} {:>8.1} µs  {}",
            r.scene,
            r.solver,
            r.cpu_s * 1e6,
            if r.cpu_s < 1e-3 { "met" } else { "NOT met" }
        );
    }
    for (name, cost) in &f_cost {
        println!(
            "  f evaluation ({name}, mean over the reference states): {:.2} µs",
            cost * 1e6
        );
    }
    println!("CSV written to {}", out.display());
}
