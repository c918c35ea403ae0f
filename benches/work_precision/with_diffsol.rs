//! diffsol (nalgebra backend) on the benchmark scenes: BDF, TR-BDF2 and ESDIRK34, with the
//! scene's own right-hand side and its (finite-difference) Jacobian as J·v. Only compiled with
//! `--features bench-diffsol`.

use crate::scenes::{Scene, N};
use crate::{global_error, min_cpu_time, Row, RTOLS};
use chargedgas::ode::OdeSystem;
use diffsol::{DenseMatrix, NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod};

type M = NalgebraMat<f64>;
type LS = NalgebraLU<f64>;

#[derive(Clone, Copy)]
enum Which {
    Bdf,
    TrBdf2,
    Esdirk34,
}

fn as_array(x: &[f64]) -> [f64; N] {
    [x[0], x[1], x[2]]
}

/// Solves at the scene's output times; Err on a solver failure.
fn solve(scene: &Scene, which: Which, rtol: f64) -> Result<Vec<[f64; N]>, String> {
    let spec = scene.spec();
    let y0 = spec.y0;
    let (for_rhs, for_jac) = (scene.clone(), scene.clone());
    let mut problem = OdeBuilder::<M>::new()
        .rtol(rtol)
        .atol(spec.scale.map(|s| rtol * s))
        .rhs_implicit(
            move |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| match for_rhs.rhs(t, &as_array(x)) {
                Ok(f) => y.copy_from_slice(&f),
                Err(_) => y.fill(f64::NAN),
            },
            move |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                let x = as_array(x);
                let jac = for_jac
                    .rhs(t, &x)
                    .and_then(|f0| for_jac.jacobian(t, &x, &f0))
                    .unwrap_or([[f64::NAN; N]; N]);
                for i in 0..N {
                    y[i] = (0..N).map(|j| jac[i][j] * v[j]).sum();
                }
            },
        )
        .init(
            move |_p: &[f64], _t: f64, y: &mut [f64]| y.copy_from_slice(&y0),
            N,
        )
        .build()
        .map_err(|e| e.to_string())?;
    // The default cap (5000 steps per solve) stops tight-tolerance runs; ours is 1e5 per output.
    problem.ode_options.max_number_timesteps = 10_000_000;
    let times = scene.integration_output_times();
    let out = match which {
        Which::Bdf => problem.bdf::<LS>().and_then(|mut s| s.solve_dense(&times)),
        Which::TrBdf2 => problem
            .tr_bdf2::<LS>()
            .and_then(|mut s| s.solve_dense(&times)),
        Which::Esdirk34 => problem
            .esdirk34::<LS>()
            .and_then(|mut s| s.solve_dense(&times)),
    }
    .map_err(|e| e.to_string())?
    .0;
    Ok((0..times.len())
        .map(|k| [0, 1, 2].map(|i| out.get_index(i, k)))
        .collect())
}

pub fn rows(scene: &Scene, reference: &[[f64; N]]) -> Vec<Row> {
    let mut rows = Vec::new();
    for (which, name) in [
        (Which::Bdf, "diffsol-bdf"),
        (Which::TrBdf2, "diffsol-trbdf2"),
        (Which::Esdirk34, "diffsol-esdirk34"),
    ] {
        for rtol in RTOLS
            .into_iter()
            .filter(|&r| r >= scene.spec().tightest_rtol)
        {
            let error = match solve(scene, which, rtol) {
                Ok(ys) => global_error(scene, &ys, reference),
                Err(e) => {
                    eprintln!("{name} {} rtol {rtol:e}: {e}", scene.spec().name);
                    f64::INFINITY
                }
            };
            let cpu_s = if error.is_finite() {
                min_cpu_time(|| {
                    let _ = std::hint::black_box(solve(scene, which, rtol));
                })
            } else {
                f64::NAN
            };
            rows.push(Row {
                solver: name.into(),
                scene: scene.spec().name,
                rtol,
                error,
                cpu_s,
                steps: 0,
                rhs_evals: 0,
            });
        }
    }
    rows
}
