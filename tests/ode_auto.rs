//! `Method::Auto` (DOP853 while the problem is not stiff, Rodas5P while it is) and `Method::Dop853`:
//! the switch fires where the problem turns stiff and back where it stops being stiff, a
//! non-stiff problem never leaves DOP853, a saved state continues bit-identically across a
//! switch, and DOP853's interpolated outputs keep the tolerance's accuracy.

use chargedgas::ode::{Integrator, Method, OdeSystem, OutOfDomain, Settings, Tolerances};

/// y' = −λ(t)(y − sin t) + cos t with λ = 1 + 1e5·exp(−((t − 5)/1.5)⁸): y = sin t for y(0) = 0,
/// stiff (h·λ ≫ 6 for any step the accuracy allows) only for t ≈ 3.5 … 6.5.
struct StiffInTheMiddle;

impl StiffInTheMiddle {
    fn lambda(t: f64) -> f64 {
        1.0 + 1e5 * (-((t - 5.0) / 1.5).powi(8)).exp()
    }
}

impl OdeSystem<1> for StiffInTheMiddle {
    fn rhs(&self, t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        Ok([-Self::lambda(t) * (y[0] - t.sin()) + t.cos()])
    }
}

fn integrator<const N: usize>(method: Method, y0: [f64; N], rtol: f64) -> Integrator<N> {
    let settings = Settings {
        method,
        ..Settings::default()
    };
    let tol = Tolerances::uniform(rtol, rtol).expect("valid");
    Integrator::with_settings(0.0, y0, tol, settings).expect("valid")
}

#[test]
fn auto_switches_to_rodas5p_where_the_problem_is_stiff_and_back_after() {
    let mut ig = integrator(Method::Auto, [0.0], 1e-8);
    ig.advance_to(&StiffInTheMiddle, 3.0).expect("runs");
    assert!(
        !ig.state().auto.stiff,
        "not stiff yet at t = 3: {:?}",
        ig.stats()
    );
    assert_eq!(ig.stats().switches, 0);
    ig.advance_to(&StiffInTheMiddle, 5.0).expect("runs");
    assert!(ig.state().auto.stiff, "stiff at t = 5: {:?}", ig.stats());
    assert_eq!(ig.stats().switches, 1);
    ig.advance_to(&StiffInTheMiddle, 10.0).expect("runs");
    let stats = ig.stats();
    assert!(!ig.state().auto.stiff, "not stiff at t = 10: {stats:?}");
    assert_eq!(stats.switches, 2, "{stats:?}");
    assert!(
        stats.explicit_steps > 0 && stats.explicit_steps < stats.steps,
        "{stats:?}"
    );
    assert!(
        (ig.y()[0] - 10f64.sin()).abs() < 1e-6,
        "y(10) = {}",
        ig.y()[0]
    );
    // DOP853 alone crawls through the stiff part at its stability limit (h ≤ 6.1/λ).
    let mut explicit = integrator(Method::Dop853, [0.0], 1e-8);
    explicit.advance_to(&StiffInTheMiddle, 10.0).expect("runs");
    assert!(
        explicit.stats().steps > 20 * stats.steps,
        "DOP853 {:?} vs Auto {stats:?}",
        explicit.stats()
    );
}

/// y1' = cos(t)·y1, y2' = y3, y3' = −y2: y1 = e^{sin t}, (y2, y3) = (cos t, −sin t).
struct Smooth;

impl OdeSystem<3> for Smooth {
    fn rhs(&self, t: f64, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        Ok([t.cos() * y[0], y[2], -y[1]])
    }
}

fn smooth_exact(t: f64) -> [f64; 3] {
    [t.sin().exp(), t.cos(), -t.sin()]
}

#[test]
fn auto_never_leaves_dop853_on_a_non_stiff_problem_and_takes_no_jacobian() {
    for rtol in [1e-4, 1e-8, 1e-12] {
        let mut ig = integrator(Method::Auto, smooth_exact(0.0), rtol);
        ig.advance_to(&Smooth, 20.0).expect("runs");
        let stats = ig.stats();
        assert_eq!(stats.switches, 0, "rtol {rtol:e}: {stats:?}");
        assert_eq!(
            stats.explicit_steps, stats.steps,
            "rtol {rtol:e}: {stats:?}"
        );
        assert_eq!(stats.jac_evals, 0, "rtol {rtol:e}: {stats:?}");
        let exact = smooth_exact(20.0);
        let err = (0..3)
            .map(|i| (ig.y()[i] - exact[i]).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e3 * rtol, "rtol {rtol:e}: error {err:e}");
    }
}

#[test]
fn a_state_saved_across_a_switch_continues_bit_identically() {
    let mut through = integrator(Method::Auto, [0.0], 1e-9);
    through.advance_to(&StiffInTheMiddle, 4.5).expect("runs");
    let saved = through.state();
    assert!(saved.auto.stiff || saved.auto.stiff_steps > 0, "{saved:?}");
    let json = serde_json::to_string(&saved).expect("serializes");
    let mut restored =
        Integrator::from_state(serde_json::from_str(&json).expect("parses")).expect("valid");
    through.advance_to(&StiffInTheMiddle, 10.0).expect("runs");
    restored.advance_to(&StiffInTheMiddle, 10.0).expect("runs");
    assert_eq!(restored.state(), through.state());
}

#[test]
fn dop853_interpolated_outputs_stay_within_100_rtol_with_half_the_steps() {
    let times: Vec<f64> = (1..=200).map(|k| k as f64 * 0.1).collect();
    for method in [Method::Dop853, Method::Auto] {
        let mut landed = integrator(method, smooth_exact(0.0), 1e-10);
        let ys_landed = landed.solve_at(&Smooth, &times).expect("runs");
        let mut dense = integrator(method, smooth_exact(0.0), 1e-10);
        let ys_dense = dense.solve_at_interpolated(&Smooth, &times).expect("runs");
        let worst = |ys: &[[f64; 3]]| {
            times
                .iter()
                .zip(ys)
                .map(|(&t, y)| {
                    let e = smooth_exact(t);
                    (0..3).map(|i| (y[i] - e[i]).abs()).fold(0.0, f64::max)
                })
                .fold(0.0, f64::max)
        };
        let (err_landed, err_dense) = (worst(&ys_landed), worst(&ys_dense));
        // Landing on 200 times forces short steps (error ≈ 1e-14); interpolating, the steps
        // follow the error control alone, and the 7th-order extension between them is a little
        // less accurate than their 8th-order ends (measured 2.0e-9 against 9.5e-11 at t = 20;
        // SciPy's DOP853 on the same problem: 5.0e-9 and 5.3e-10).
        assert!(
            err_dense < 1e-8,
            "{method:?}: interpolated error {err_dense:e} (landed {err_landed:e})"
        );
        assert!(
            dense.stats().steps * 2 < landed.stats().steps,
            "{method:?}: {:?} vs {:?}",
            dense.stats(),
            landed.stats()
        );
        assert_eq!(dense.t(), 20.0);
        assert_eq!(dense.y(), ys_dense[ys_dense.len() - 1]);
    }
}
