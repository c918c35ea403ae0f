//! Accuracy of the integrator on problems with closed-form solutions: order of the fixed-step
//! methods (Rodas4, Rodas5P, DOP853), proportionality of the global error to rtol, the
//! viscoelastic Haff law, a linear decay chain whose time scales span 1e-2 … 1e4, and Auto and
//! DOP853 on a non-stiff problem (no switch, no Jacobian; interpolated outputs).

use chargedgas::ode::{
    fixed_step, Integrator, Method, OdeSystem, OutOfDomain, Settings, Tolerances,
};

/// y1' = cos(t)·y1 (y1 = e^{sin t}, non-autonomous: exercises the ∂f/∂t terms),
/// y2' = y3, y3' = −y2 (a harmonic oscillator, y2 = cos t, y3 = −sin t).
struct Smooth;

impl OdeSystem<3> for Smooth {
    fn rhs(&self, t: f64, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        Ok([t.cos() * y[0], y[2], -y[1]])
    }
}

fn smooth_exact(t: f64) -> [f64; 3] {
    [t.sin().exp(), t.cos(), -t.sin()]
}

fn max_abs_diff<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn max_rel_diff<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) / y).abs())
        .fold(0.0, f64::max)
}

/// Global error at t = 1 of n fixed steps.
fn fixed_step_error(method: Method, n: usize) -> f64 {
    let h = 1.0 / n as f64;
    let mut y = smooth_exact(0.0);
    for i in 0..n {
        y = fixed_step(method, &Smooth, i as f64 * h, &y, h)
            .expect("smooth problem")
            .y;
    }
    max_abs_diff(&y, &smooth_exact(1.0))
}

#[test]
fn fixed_step_global_error_converges_at_the_classical_order() {
    for (method, steps) in [
        (Method::Rodas4, [16, 32, 64]),
        (Method::Rodas5P, [16, 32, 64]),
        // Order 8 reaches round-off (≈ 1e-15) beyond 32 steps.
        (Method::Dop853, [4, 8, 16]),
    ] {
        let p = method.order() as f64;
        let errors: Vec<f64> = steps.iter().map(|&n| fixed_step_error(method, n)).collect();
        for w in errors.windows(2) {
            let observed = (w[0] / w[1]).log2();
            // Pre-asymptotic ratios approach p from above (Rodas5P: 5.8, 5.5, 5.4, 5.3 for
            // n = 5 … 80); a wrong coefficient drops the order to ≤ 3.
            assert!(
                observed > p - 0.3 && observed < p + 0.6,
                "{method:?}: observed order {observed:.3} (errors {errors:?}), expected {p}"
            );
        }
    }
}

#[test]
fn embedded_error_estimate_has_the_order_of_the_local_error() {
    // The embedded estimate of a p(p−1) pair is O(h^p): halving h divides it by ≈ 2^p;
    // DOP853's 5th-order estimate is O(h^6).
    for (method, p) in [
        (Method::Rodas4, 4.0),
        (Method::Rodas5P, 5.0),
        (Method::Dop853, 6.0),
    ] {
        let est = |h: f64| {
            let s = fixed_step(method, &Smooth, 0.3, &smooth_exact(0.3), h).expect("step");
            s.error_estimate.iter().map(|e| e.abs()).fold(0.0, f64::max)
        };
        let observed = (est(0.1) / est(0.05)).log2();
        assert!(
            (observed - p).abs() < 0.5,
            "{method:?}: estimate order {observed:.3}"
        );
    }
}

fn adaptive_error(method: Method, rtol: f64) -> f64 {
    let settings = Settings {
        method,
        ..Settings::default()
    };
    let tol = Tolerances::uniform(rtol, rtol * 1e-3).expect("valid");
    let mut ig = Integrator::with_settings(0.0, smooth_exact(0.0), tol, settings).expect("valid");
    let times: Vec<f64> = (1..=20).map(|k| k as f64).collect();
    let ys = ig.solve_at(&Smooth, &times).expect("smooth problem");
    times
        .iter()
        .zip(&ys)
        .map(|(&t, y)| max_abs_diff(y, &smooth_exact(t)))
        .fold(0.0, f64::max)
}

#[test]
fn tightening_rtol_by_100_shrinks_the_global_error_by_at_least_30() {
    for method in [Method::Rodas4, Method::Rodas5P, Method::Auto] {
        for rtol in [1e-4, 1e-6, 1e-8] {
            let loose = adaptive_error(method, rtol);
            let tight = adaptive_error(method, rtol / 100.0);
            assert!(
                loose / tight >= 30.0,
                "{method:?} rtol {rtol:e}: error {loose:.3e} → {tight:.3e} (ratio {:.1})",
                loose / tight
            );
            // And the error is of the order of the tolerance, not far above it.
            assert!(
                loose < 1e3 * rtol,
                "{method:?} rtol {rtol:e}: error {loose:.3e}"
            );
        }
    }
}

/// The viscoelastic Haff law y' = −c·y^{8/5} (granular cooling), with
/// y(t) = [y0^{−3/5} + (3/5)·c·t]^{−5/3}. powf of a negative stage value is NaN, so an
/// overshooting stage is rejected, not accepted.
struct Haff {
    c: f64,
}

impl OdeSystem<1> for Haff {
    fn rhs(&self, _t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        Ok([-self.c * y[0].powf(1.6)])
    }
}

fn haff_exact(c: f64, y0: f64, t: f64) -> f64 {
    (y0.powf(-0.6) + 0.6 * c * t).powf(-5.0 / 3.0)
}

#[test]
fn haff_law_to_1e4_within_1e9_relative_at_tight_rtol() {
    for method in [Method::Rodas4, Method::Rodas5P] {
        for c in [1.0, 0.01] {
            let settings = Settings {
                method,
                ..Settings::default()
            };
            let tol = Tolerances::new(1e-11, [1e-30]).expect("valid");
            let mut ig = Integrator::with_settings(0.0, [1.0], tol, settings).expect("valid");
            let times: Vec<f64> = (0..=80)
                .map(|k| 10f64.powf(-4.0 + k as f64 * 0.1))
                .collect();
            let ys = ig.solve_at(&Haff { c }, &times).expect("Haff runs");
            let worst = times
                .iter()
                .zip(&ys)
                .map(|(&t, y)| ((y[0] - haff_exact(c, 1.0, t)) / haff_exact(c, 1.0, t)).abs())
                .fold(0.0, f64::max);
            assert_eq!(ig.t(), 1e4);
            assert!(
                worst <= 1e-9,
                "{method:?} c = {c}: worst relative error {worst:.3e}"
            );
        }
    }
}

/// A linear decay chain A → B → C → ∅ with rates 1e2, 1, 1e-4: time scales 1e-2, 1 and 1e4.
/// Closed form by the Bateman equations.
struct Chain;

const RATES: [f64; 3] = [1e2, 1.0, 1e-4];

impl OdeSystem<3> for Chain {
    fn rhs(&self, _t: f64, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        let [k1, k2, k3] = RATES;
        Ok([-k1 * y[0], k1 * y[0] - k2 * y[1], k2 * y[1] - k3 * y[2]])
    }
}

fn chain_exact(t: f64) -> [f64; 3] {
    let [k1, k2, k3] = RATES;
    let (e1, e2, e3) = ((-k1 * t).exp(), (-k2 * t).exp(), (-k3 * t).exp());
    [
        e1,
        k1 / (k2 - k1) * (e1 - e2),
        k1 * k2
            * (e1 / ((k2 - k1) * (k3 - k1))
                + e2 / ((k1 - k2) * (k3 - k2))
                + e3 / ((k1 - k3) * (k2 - k3))),
    ]
}

#[test]
fn time_scales_from_1e_minus_2_to_1e4_are_followed_cheaply() {
    let tol = Tolerances::uniform(1e-8, 1e-14).expect("valid");
    let mut ig = Integrator::new(0.0, [1.0, 0.0, 0.0], tol).expect("valid");
    let times: Vec<f64> = (1..=100).map(|k| k as f64 * 1e3).collect();
    let ys = ig.solve_at(&Chain, &times).expect("chain runs");
    let mut worst: f64 = 0.0;
    for (&t, y) in times.iter().zip(&ys) {
        let exact = chain_exact(t);
        // y[0] and y[1] have decayed to ~e^{-1000}: compare absolutely against the tolerance.
        worst = worst.max(((y[2] - exact[2]) / exact[2]).abs());
        assert!(y[0].abs() < 1e-12 && y[1].abs() < 1e-12, "t = {t}: {y:?}");
    }
    assert!(
        worst < 1e-6,
        "worst relative error of the slow component {worst:.3e}"
    );
    // Stiffness must not force step sizes of the fast scale: a few hundred steps in all.
    assert!(ig.stats().steps < 600, "{:?}", ig.stats());
    let early = Integrator::new(0.0, [1.0, 0.0, 0.0], tol)
        .expect("valid")
        .solve_at(&Chain, &[0.01, 0.1, 1.0, 10.0])
        .expect("chain runs");
    for (&t, y) in [0.01, 0.1, 1.0, 10.0].iter().zip(&early) {
        let rel = max_rel_diff(&[y[1], y[2]], &[chain_exact(t)[1], chain_exact(t)[2]]);
        assert!(rel < 1e-6, "t = {t}: relative error {rel:.3e}");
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
