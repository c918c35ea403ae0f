//! Stiff test problems with reference solutions from the literature: Robertson's chemical
//! kinetics to t = 1e11 and the Van der Pol oscillator with ε = 1e-6 (μ = 1e3); and
//! `Method::Auto` (DOP853 while not stiff, Rodas5P while stiff) on a problem stiff only in the
//! middle of its interval: it switches there and back, and a saved state continues
//! bit-identically across a switch.
//!
//! Reference values: F. Mazzia, F. Iavernaro, C. Magherini, "Test Set for IVP Solvers",
//! University of Bari (release 2.4, 2008), problems ROBER (§ "Problem ROBER", t = 1e11) and
//! VDPOL (ε = 1e-6, t = 2), computed there with RADAU at rtol = atol = 1.1e-18 in quadruple
//! precision.

use chargedgas::ode::{Integrator, Method, OdeSystem, OutOfDomain, Settings, Tolerances};

struct Robertson;

impl OdeSystem<3> for Robertson {
    fn rhs(&self, _t: f64, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        let a = 0.04 * y[0];
        let b = 1e4 * y[1] * y[2];
        let c = 3e7 * y[1] * y[1];
        Ok([-a + b, a - b - c, c])
    }

    fn time_derivative(
        &self,
        _t: f64,
        _y: &[f64; 3],
        _f0: &[f64; 3],
    ) -> Result<[f64; 3], OutOfDomain> {
        Ok([0.0; 3])
    }
}

#[allow(clippy::excessive_precision)] // the digits as published
const ROBER_REF_1E11: [f64; 3] = [
    0.2083340149701255e-07,
    0.8333360770334713e-13,
    0.9999999791665050,
];

#[test]
fn robertson_to_1e11_matches_the_test_set_reference() {
    for method in [Method::Rodas5P, Method::Rodas4, Method::Auto] {
        let settings = Settings {
            method,
            ..Settings::default()
        };
        let tol = Tolerances::new(1e-10, [1e-14, 1e-20, 1e-14]).expect("valid");
        let mut ig = Integrator::with_settings(0.0, [1.0, 0.0, 0.0], tol, settings).expect("ok");
        // Logarithmically spaced outputs, as the problem is usually shown.
        let times: Vec<f64> = (0..=15).map(|k| 10f64.powi(k - 4)).collect();
        let ys = ig.solve_at(&Robertson, &times).expect("Robertson runs");
        let y = ys.last().expect("outputs");
        assert_eq!(ig.t(), 1e11);
        for i in 0..3 {
            let rel = ((y[i] - ROBER_REF_1E11[i]) / ROBER_REF_1E11[i]).abs();
            assert!(
                rel < 1e-6,
                "{method:?} y[{i}] = {:e}, rel. error {rel:.2e}",
                y[i]
            );
        }
        for y in &ys {
            // Mass conservation holds to round-off for a linear invariant, and no component
            // goes (noticeably) negative.
            assert!((y[0] + y[1] + y[2] - 1.0).abs() < 1e-12, "{y:?}");
            assert!(y.iter().all(|&v| v > -1e-18), "{y:?}");
        }
        let stats = ig.stats();
        // Measured: 3282 (Rodas5P) and 19297 (Rodas4) accepted steps over 15 decades of
        // time; bounds against a runaway.
        let bound = if method == Method::Rodas5P {
            5_000
        } else {
            30_000
        };
        assert!(stats.steps < bound, "{method:?}: {stats:?}");
    }
}

/// Van der Pol in Liénard's time scale: y1' = y2, y2' = ((1 − y1²)y2 − y1)/ε.
struct VanDerPol {
    eps: f64,
}

impl OdeSystem<2> for VanDerPol {
    fn rhs(&self, _t: f64, y: &[f64; 2]) -> Result<[f64; 2], OutOfDomain> {
        Ok([y[1], ((1.0 - y[0] * y[0]) * y[1] - y[0]) / self.eps])
    }

    fn jacobian(
        &self,
        _t: f64,
        y: &[f64; 2],
        _f0: &[f64; 2],
    ) -> Result<[[f64; 2]; 2], OutOfDomain> {
        Ok([
            [0.0, 1.0],
            [
                (-2.0 * y[0] * y[1] - 1.0) / self.eps,
                (1.0 - y[0] * y[0]) / self.eps,
            ],
        ])
    }
}

const VDPOL_REF_T2: [f64; 2] = [0.1706167732170483e+01, -0.8928097010247975e+00];

#[test]
fn van_der_pol_eps_1e_minus_6_matches_the_test_set_reference() {
    for method in [Method::Rodas5P, Method::Rodas4, Method::Auto] {
        let settings = Settings {
            method,
            ..Settings::default()
        };
        let tol = Tolerances::uniform(1e-8, 1e-8).expect("valid");
        let mut ig = Integrator::with_settings(0.0, [2.0, 0.0], tol, settings).expect("ok");
        ig.advance_to(&VanDerPol { eps: 1e-6 }, 2.0)
            .expect("VdP runs");
        let y = ig.y();
        for i in 0..2 {
            let rel = ((y[i] - VDPOL_REF_T2[i]) / VDPOL_REF_T2[i]).abs();
            assert!(
                rel < 1e-6,
                "{method:?} y[{i}] = {}, rel. error {rel:.2e}",
                y[i]
            );
        }
        let stats = ig.stats();
        // ≈ 2700 (Rodas5P) and 7200 (Rodas4) steps; bound against a runaway.
        assert!(stats.steps < 15_000, "{method:?}: {stats:?}");
        // The relaxation oscillation has sharp fronts: the controller must have been busy.
        assert!(stats.rejected() > 0, "{method:?}: {stats:?}");
    }
}

#[test]
fn van_der_pol_mu_1e3_through_two_periods_is_accurate_against_a_tighter_run() {
    // The unscaled form x'' − μ(1 − x²)x' + x = 0 with μ = 1e3, t ∈ [0, 3000] (period ≈ 1614).
    struct Unscaled;
    impl OdeSystem<2> for Unscaled {
        fn rhs(&self, _t: f64, y: &[f64; 2]) -> Result<[f64; 2], OutOfDomain> {
            Ok([y[1], 1e3 * (1.0 - y[0] * y[0]) * y[1] - y[0]])
        }
    }
    let run = |rtol: f64, method: Method| {
        let settings = Settings {
            method,
            ..Settings::default()
        };
        let tol = Tolerances::uniform(rtol, rtol * 1e-2).expect("valid");
        let mut ig = Integrator::with_settings(0.0, [2.0, 0.0], tol, settings).expect("ok");
        let times: Vec<f64> = (1..=30).map(|k| k as f64 * 100.0).collect();
        ig.solve_at(&Unscaled, &times).expect("VdP runs")
    };
    let reference = run(1e-12, Method::Rodas5P);
    let check = run(1e-7, Method::Rodas4);
    for (a, r) in check.iter().zip(&reference) {
        assert!((a[0] - r[0]).abs() < 1e-3, "x: {} vs {}", a[0], r[0]);
    }
}

#[test]
fn robertson_in_one_call_from_0_to_1e11() {
    // One interval spanning 15 decades: the step-size floor must follow t, not t_end.
    let tol = Tolerances::new(1e-8, [1e-12, 1e-18, 1e-12]).expect("valid");
    let mut ig = Integrator::new(0.0, [1.0, 0.0, 0.0], tol).expect("ok");
    ig.advance_to(&Robertson, 1e11).expect("Robertson runs");
    let y = ig.y();
    for i in 0..3 {
        let rel = ((y[i] - ROBER_REF_1E11[i]) / ROBER_REF_1E11[i]).abs();
        assert!(rel < 1e-4, "y[{i}] = {:e}, rel. error {rel:.2e}", y[i]);
    }
    assert!(ig.stats().steps < 2_000, "{:?}", ig.stats());
}

/// Robertson with its analytic Jacobian.
struct RobertsonExactJacobian;

impl OdeSystem<3> for RobertsonExactJacobian {
    fn rhs(&self, t: f64, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        Robertson.rhs(t, y)
    }

    fn jacobian(
        &self,
        _t: f64,
        y: &[f64; 3],
        _f0: &[f64; 3],
    ) -> Result<[[f64; 3]; 3], OutOfDomain> {
        Ok([
            [-0.04, 1e4 * y[2], 1e4 * y[1]],
            [0.04, -1e4 * y[2] - 6e7 * y[1], -1e4 * y[1]],
            [0.0, 6e7 * y[1], 0.0],
        ])
    }
}

#[test]
fn the_finite_difference_jacobian_costs_few_extra_steps_at_tight_tolerance() {
    // Rosenbrock methods assume the exact Jacobian; the default forward difference must not
    // cost order (measured: 2338 vs 2299 steps at rtol 1e-10, t = 0 … 1e4, 100 outputs).
    let times: Vec<f64> = (1..=100).map(|k| k as f64 * 100.0).collect();
    let steps = |sys: &dyn OdeSystem<3>| {
        let tol = Tolerances::new(1e-10, [1e-18, 1e-24, 1e-18]).expect("valid");
        let mut ig = Integrator::new(0.0, [1.0, 0.0, 0.0], tol).expect("ok");
        ig.solve_at(sys, &times).expect("Robertson runs");
        ig.stats().steps
    };
    let (fd, exact) = (steps(&Robertson), steps(&RobertsonExactJacobian));
    assert!(
        (fd as f64) < 1.1 * exact as f64,
        "FD {fd} vs exact {exact} steps"
    );
}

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

/// An integrator for StiffInTheMiddle from y(0) = 0, atol = rtol.
fn from_zero(method: Method, rtol: f64) -> Integrator<1> {
    let tol = Tolerances::uniform(rtol, rtol).expect("valid");
    let settings = Settings {
        method,
        ..Settings::default()
    };
    Integrator::with_settings(0.0, [0.0], tol, settings).expect("valid")
}

#[test]
fn auto_switches_to_rodas5p_where_the_problem_is_stiff_and_back_after() {
    let mut ig = from_zero(Method::Auto, 1e-8);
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
    let mut explicit = from_zero(Method::Dop853, 1e-8);
    explicit.advance_to(&StiffInTheMiddle, 10.0).expect("runs");
    assert!(
        explicit.stats().steps > 20 * stats.steps,
        "DOP853 {:?} vs Auto {stats:?}",
        explicit.stats()
    );
}

#[test]
fn a_state_saved_across_a_switch_continues_bit_identically() {
    let mut through = from_zero(Method::Auto, 1e-9);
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
fn a_restored_state_with_any_switch_counts_runs_on() {
    // The counts come back from a saved (possibly foreign) state: extreme values must neither
    // overflow nor stall the switch.
    // Restored at t = 7.5, past the stiff stretch: every step there is calm.
    let mut ig = from_zero(Method::Auto, 1e-8);
    ig.advance_to(&StiffInTheMiddle, 7.5).expect("runs");
    for (stiff, count) in [(false, u32::MAX), (true, u32::MAX), (false, 1000)] {
        let mut state = ig.state();
        state.auto.stiff = stiff;
        state.auto.stiff_steps = count;
        state.auto.calm_steps = count;
        let mut restored = Integrator::from_state(state).expect("valid");
        restored.advance_to(&StiffInTheMiddle, 10.0).expect("runs");
        assert!(
            (restored.y()[0] - 10f64.sin()).abs() < 1e-6,
            "{:?}",
            restored.stats()
        );
        // Past the stiff stretch it is back on DOP853 (with `==` tests a count restored above
        // the threshold never switched back).
        assert!(!restored.state().auto.stiff, "{:?}", restored.state());
    }
}
