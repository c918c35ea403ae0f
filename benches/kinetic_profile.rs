//! Where a kinetic work-precision run spends its work: one scene of `work_precision/scenes.rs`
//! integrated by Rodas5P (the bench's run, 100 log-spaced outputs), repeated `--reps` times, with
//! the step count, the right-hand-side evaluations by purpose and the steps per decade of t.
//! Made for `valgrind --tool=callgrind` (instruction counts are repeatable on a shared machine).
//!
//! Run: `cargo bench --bench kinetic_profile -- --scene integrals_default --rtol 1e-8 [--reps 1]
//! [--interpolated]` (`--interpolated`: `solve_at_interpolated`, landing on the last time only;
//! prints the minimum and median wall time per run over the reps);
//! under callgrind: `valgrind --tool=callgrind --toggle-collect='*timed_runs*'
//! target/release/deps/kinetic_profile-* --scene …`.

#[path = "work_precision/scenes.rs"]
mod scenes;

use chargedgas::ode::{Integrator, OdeSystem, Settings, Tolerances};
use scenes::{Scene, N};

fn main() {
    let mut scene_name = String::from("integrals_default");
    let mut rtol = 1e-8;
    let mut reps = 1;
    let mut interpolated = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--scene" => scene_name = args.next().expect("--scene NAME"),
            "--rtol" => rtol = args.next().and_then(|v| v.parse().ok()).expect("--rtol X"),
            "--reps" => reps = args.next().and_then(|v| v.parse().ok()).expect("--reps K"),
            "--interpolated" => interpolated = true,
            "--bench" => {}
            other => panic!("unknown argument {other}"),
        }
    }
    let scene = Scene::all()
        .into_iter()
        .find(|s| s.spec().name == scene_name)
        .expect("a scene of work_precision/scenes.rs");
    let spec = scene.spec();
    let tol = Tolerances::new(rtol, spec.scale.map(|s| rtol * s)).expect("valid tolerances");
    let times = scene.integration_output_times();
    let run = || {
        let mut ig =
            Integrator::with_settings(0.0, spec.y0, tol, Settings::default()).expect("valid start");
        let ys = if interpolated {
            ig.solve_at_interpolated(&scene, &times)
        } else {
            ig.solve_at(&scene, &times)
        }
        .expect("integration");
        std::hint::black_box(&ys);
        ig
    };
    run(); // warm-up: builds the process-wide tables the scene needs
    let (ig, mut walls) = timed_runs(reps, run);
    walls.sort_by(f64::total_cmp);
    println!(
        "wall per run over {reps} runs: min {:.1} µs, median {:.1} µs",
        walls[0] * 1e6,
        walls[walls.len() / 2] * 1e6
    );
    let st = ig.stats();
    println!(
        "{scene_name} rtol {rtol:e}: {} steps, {} rejected (error {}, domain {}), {} stage/end \
         evaluations, {} Jacobians (+{} evaluations each)",
        st.steps,
        st.rejected(),
        st.rejected_error,
        st.rejected_domain,
        st.rhs_evals,
        st.jac_evals,
        N
    );
    // Steps per decade of t of the landing run: step through it one step at a time.
    let mut ig = Integrator::with_settings(0.0, spec.y0, tol, Settings::default()).expect("start");
    let mut per_decade = std::collections::BTreeMap::<i32, u64>::new();
    for &s_out in &times {
        while ig.t() < s_out {
            ig.step(&scene, s_out).expect("step");
            let t = scene_t(&scene, ig.t());
            *per_decade.entry(t.log10().floor() as i32).or_default() += 1;
        }
    }
    for (decade, steps) in per_decade {
        println!("  t in [1e{decade}, 1e{}): {steps} steps", decade + 1);
    }
    let _ = scene.rhs(0.0, &spec.y0);
}

/// `reps` runs (≥ 1), the last one returned with the wall time of each: the function to collect
/// under callgrind (`--toggle-collect='*timed_runs*'`), after the warm-up run.
#[inline(never)]
fn timed_runs(reps: usize, run: impl Fn() -> Integrator<N>) -> (Integrator<N>, Vec<f64>) {
    let mut walls = Vec::with_capacity(reps);
    let mut last = None;
    for _ in 0..reps.max(1) {
        let start = std::time::Instant::now();
        last = Some(run());
        walls.push(start.elapsed().as_secs_f64());
    }
    (last.expect("at least one run"), walls)
}

/// Physical t of the integration variable (inverse of `Scene::integration_time`, by bisection).
fn scene_t(scene: &Scene, s: f64) -> f64 {
    let (mut lo, mut hi) = (0.0_f64, 1e30_f64);
    for _ in 0..200 {
        let mid = if lo == 0.0 {
            hi * 1e-20
        } else {
            (lo * hi).sqrt()
        };
        if scene.integration_time(mid) < s {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi / lo.max(1e-300) < 1.0 + 1e-12 {
            break;
        }
    }
    hi.max(1e-300)
}
