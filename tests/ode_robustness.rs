//! The integrator at domain boundaries, poles and NaN regions, and with bad input: it never
//! accepts a state outside the domain, never returns NaN, and says why it cannot proceed.

use chargedgas::ode::{
    Integrator, OdeSystem, OutOfDomain, Settings, SolveError, StepFailure, Tolerances,
};
use std::cell::Cell;

/// y' = 1/(1 − y), y(0) = 0: y = 1 − √(1 − 2t), a pole (infinite slope) at t = 1/2, y = 1.
/// Past y = 1 the formula would silently give negative slopes, so the model rejects it.
struct Pole;

impl OdeSystem<1> for Pole {
    fn rhs(&self, _t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        if y[0] >= 1.0 {
            return Err(OutOfDomain {
                reason: format!("y = {} >= 1 (past the pole)", y[0]),
            });
        }
        Ok([1.0 / (1.0 - y[0])])
    }
}

fn tol1() -> Tolerances<1> {
    Tolerances::new(1e-8, [1e-12]).expect("valid")
}

#[test]
fn approaches_a_pole_accurately_and_never_steps_past_it() {
    let mut ig = Integrator::new(0.0, [0.0], tol1()).expect("valid");
    ig.advance_to(&Pole, 0.45).expect("before the pole");
    let exact = 1.0 - (1.0f64 - 0.9).sqrt();
    assert!((ig.y()[0] - exact).abs() < 1e-7, "{} vs {exact}", ig.y()[0]);

    // Watch every accepted step on the way into the pole.
    let mut last_t = ig.t();
    let err = loop {
        match ig.step(&Pole, 1.0) {
            Ok(()) => {
                assert!(
                    ig.y()[0] < 1.0 && ig.y()[0].is_finite(),
                    "accepted y = {}",
                    ig.y()[0]
                );
                // The numerical pole lies within the tolerance of t = 1/2.
                assert!(ig.t() < 0.5 + 1e-6 && ig.t() > last_t, "t = {}", ig.t());
                last_t = ig.t();
            }
            Err(e) => break e,
        }
        assert!(
            ig.stats().steps < 10_000,
            "no progress report: {:?}",
            ig.stats()
        );
    };
    match &err {
        SolveError::StepSizeUnderflow { t, h, .. } => {
            assert!((t - 0.5).abs() < 1e-6, "stopped at t = {t}");
            assert!(*h < 1e-12, "h = {h}");
        }
        other => panic!("expected a step size underflow, got {other}"),
    }
    assert!(
        err.to_string()
            .starts_with("step size underflow at t = 0.5"),
        "{err}"
    );
    // The state stays at the last accepted step: finite and inside the domain.
    assert!(ig.y()[0] < 1.0 && ig.y()[0] > 0.99, "{}", ig.y()[0]);
    // And advance_to reports the same instead of looping.
    let mut fresh = Integrator::new(0.0, [0.0], tol1()).expect("valid");
    assert!(matches!(
        fresh.advance_to(&Pole, 1.0),
        Err(SolveError::StepSizeUnderflow { .. })
    ));
    assert!(fresh.y()[0] < 1.0);
}

/// y' = 1 with the domain y ≤ 1: the solution runs into a wall at t = 1 where the model ends.
struct Wall;

impl OdeSystem<1> for Wall {
    fn rhs(&self, _t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        if y[0] > 1.0 {
            return Err(OutOfDomain {
                reason: "y > 1".into(),
            });
        }
        Ok([1.0])
    }
}

#[test]
fn stops_at_a_domain_boundary_with_the_reason_of_the_last_rejection() {
    let mut ig = Integrator::new(0.0, [0.0], tol1()).expect("valid");
    ig.advance_to(&Wall, 0.75).expect("inside the domain");
    let err = ig.advance_to(&Wall, 2.0).expect_err("the wall is at t = 1");
    match &err {
        SolveError::StepSizeUnderflow { t, last, .. } => {
            assert!((t - 1.0).abs() < 1e-12, "t = {t}");
            assert!(
                matches!(last, StepFailure::OutOfDomain { reason, .. } if reason.reason == "y > 1"),
                "{last:?}"
            );
        }
        other => panic!("expected a step size underflow, got {other}"),
    }
    assert!(ig.y()[0] <= 1.0);
    assert!(err.to_string().contains("left the domain: y > 1"), "{err}");
    assert!(ig.stats().rejected_domain > 0);
}

/// Haff's law y' = −y^{8/5}: y^{1.6} is NaN for y < 0, which a too-long first step reaches in
/// its second stage. Counts the NaN results it hands out.
struct HaffCountingNan {
    nan_returned: Cell<u64>,
}

impl OdeSystem<1> for HaffCountingNan {
    fn rhs(&self, _t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        let f = -y[0].powf(1.6);
        if f.is_nan() {
            self.nan_returned.set(self.nan_returned.get() + 1);
        }
        Ok([f])
    }
}

#[test]
fn a_step_whose_stages_are_nan_is_rejected_never_accepted() {
    let sys = HaffCountingNan {
        nan_returned: Cell::new(0),
    };
    let settings = Settings {
        h_init: 50.0,
        ..Settings::default()
    };
    let mut ig = Integrator::with_settings(0.0, [1.0], tol1(), settings).expect("valid");
    let times: Vec<f64> = (1..=100).map(|k| k as f64 * 100.0).collect();
    let mut saw = vec![[0.0]; times.len()];
    let mut t_prev = 0.0;
    for (t, out) in times.iter().zip(saw.iter_mut()) {
        while ig.t() < *t {
            ig.step(&sys, *t).expect("Haff runs");
            assert!(
                ig.y()[0] > 0.0 && ig.y()[0].is_finite(),
                "accepted y = {}",
                ig.y()[0]
            );
            assert!(ig.t() > t_prev);
            t_prev = ig.t();
        }
        *out = ig.y();
    }
    assert!(
        sys.nan_returned.get() > 0,
        "the test must actually reach the NaN region"
    );
    assert!(ig.stats().rejected_domain > 0, "{:?}", ig.stats());
    for (t, y) in times.iter().zip(&saw) {
        let exact = (1.0 + 0.6 * t).powf(-5.0 / 3.0);
        assert!(
            ((y[0] - exact) / exact).abs() < 1e-6,
            "t = {t}: {} vs {exact}",
            y[0]
        );
    }
}

#[test]
fn a_start_outside_the_domain_is_reported_not_integrated() {
    let mut ig = Integrator::new(0.0, [1.5], tol1()).expect("finite start");
    let err = ig
        .advance_to(&Pole, 1.0)
        .expect_err("start is past the pole");
    assert!(
        matches!(err, SolveError::RhsAtCurrentState { t, .. } if t == 0.0),
        "{err}"
    );
    assert!(err.to_string().contains("y = 1.5 >= 1"), "{err}");
    assert_eq!(ig.t(), 0.0);
}

#[test]
fn too_many_steps_is_reported_and_the_run_can_continue() {
    let settings = Settings {
        max_steps_per_call: 5,
        ..Settings::default()
    };
    let mut ig = Integrator::with_settings(0.0, [0.0], tol1(), settings).expect("valid");
    let err = ig
        .advance_to(&Pole, 0.49)
        .expect_err("5 steps are not enough");
    match err {
        SolveError::TooManySteps {
            t,
            t_end,
            max_steps,
        } => {
            assert!(t > 0.0 && t < 0.49);
            assert_eq!((t_end, max_steps), (0.49, 5));
        }
        other => panic!("expected too many steps, got {other}"),
    }
    for _ in 0..100 {
        if ig.advance_to(&Pole, 0.49).is_ok() {
            break;
        }
    }
    assert_eq!(ig.t(), 0.49);
    assert!((ig.y()[0] - (1.0 - 0.02f64.sqrt())).abs() < 1e-6);
}

fn expect_invalid(result: Result<impl std::fmt::Debug, SolveError>, name: &str) {
    match result {
        Err(SolveError::InvalidParameter { name: n, .. }) if n == name => {}
        other => panic!("expected InvalidParameter for {name}, got {other:?}"),
    }
}

#[test]
fn bad_input_gets_a_typed_error_naming_parameter_value_and_range() {
    expect_invalid(Tolerances::new(0.0, [1e-9]), "rtol");
    expect_invalid(Tolerances::new(f64::NAN, [1e-9]), "rtol");
    expect_invalid(Tolerances::new(-1e-6, [1e-9]), "rtol");
    expect_invalid(Tolerances::new(2.0, [1e-9]), "rtol");
    expect_invalid(Tolerances::new(1e-6, [1e-9, 0.0]), "atol[1]");
    expect_invalid(Tolerances::new(1e-6, [f64::INFINITY]), "atol[0]");
    let err = Tolerances::new(0.0, [1e-9]).expect_err("rtol = 0");
    assert_eq!(
        err.to_string(),
        "invalid rtol = 0: valid range is 1e-14 <= rtol <= 1"
    );

    let tol = tol1();
    let bad = |s: Settings| Integrator::with_settings(0.0, [0.0], tol, s);
    expect_invalid(
        bad(Settings {
            h_max: 0.0,
            ..Settings::default()
        }),
        "h_max",
    );
    expect_invalid(
        bad(Settings {
            h_max: f64::INFINITY,
            ..Settings::default()
        }),
        "h_max",
    );
    expect_invalid(
        bad(Settings {
            h_init: -1.0,
            ..Settings::default()
        }),
        "h_init",
    );
    expect_invalid(
        bad(Settings {
            max_steps_per_call: 0,
            ..Settings::default()
        }),
        "max_steps_per_call",
    );
    // A tampered state is refused too.
    let mut state = Integrator::new(0.0, [0.0], tol).expect("valid").state();
    state.tolerances.rtol = -1.0;
    expect_invalid(Integrator::from_state(state), "rtol");

    assert!(matches!(
        Integrator::new(0.0, [f64::NAN], tol),
        Err(SolveError::NonFiniteState { component: 0, .. })
    ));
    assert!(matches!(
        Integrator::new(f64::INFINITY, [0.0], tol),
        Err(SolveError::NonFiniteTime { name: "t", .. })
    ));

    let mut ig = Integrator::new(1.0, [0.0], tol).expect("valid");
    let err = ig.advance_to(&Pole, 0.5).expect_err("backwards");
    assert_eq!(err, SolveError::EndBeforeCurrent { t: 1.0, t_end: 0.5 });
    assert!(err
        .to_string()
        .contains("t_end = 0.5 lies before the current time t = 1"));
    assert!(matches!(
        ig.advance_to(&Pole, f64::NAN),
        Err(SolveError::NonFiniteTime { name: "t_end", .. })
    ));
    let mut out = [[0.0]; 3];
    assert!(matches!(
        ig.advance_through(&Pole, &[1.1, 1.3, 1.2], &mut out),
        Err(SolveError::OutputTimesNotSorted { index: 2, .. })
    ));
    assert!(matches!(
        ig.advance_through(&Pole, &[1.1, 1.2], &mut out),
        Err(SolveError::OutputLength {
            times: 2,
            outputs: 3
        })
    ));
    assert!(matches!(
        ig.set_y([f64::NEG_INFINITY]),
        Err(SolveError::NonFiniteState { .. })
    ));
    // Nothing above moved the integrator.
    assert_eq!((ig.t(), ig.y(), ig.stats().steps), (1.0, [0.0], 0));
}

/// y' = −y² with the domain y ≤ 1 (nothing is defined past it).
struct Capped;

impl OdeSystem<1> for Capped {
    fn rhs(&self, _t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        if y[0] > 1.0 {
            return Err(OutOfDomain {
                reason: "y > 1".into(),
            });
        }
        Ok([-y[0] * y[0]])
    }
}

#[test]
fn the_default_jacobian_differences_backwards_at_a_domain_boundary() {
    let f0 = Capped.rhs(0.0, &[1.0]).expect("y = 1 is inside");
    let jac = Capped
        .jacobian(0.0, &[1.0], &f0)
        .expect("backward difference");
    assert!((jac[0][0] + 2.0).abs() < 1e-6, "∂f/∂y = {}", jac[0][0]);
    // And the integrator starts from the boundary itself.
    let mut ig = Integrator::new(0.0, [1.0], tol1()).expect("valid");
    ig.advance_to(&Capped, 3.0)
        .expect("decays away from the boundary");
    assert!((ig.y()[0] - 0.25).abs() < 1e-7, "{}", ig.y()[0]);
}

#[test]
fn trait_objects_work_and_the_counters_add_up() {
    let systems: [&dyn OdeSystem<1>; 2] = [&Pole, &Capped];
    for (sys, t_end) in systems.iter().zip([0.1, 5.0]) {
        let mut ig = Integrator::new(0.0, [0.5], tol1()).expect("valid");
        ig.advance_to(*sys, t_end).expect("runs");
        let s = ig.stats();
        // One Jacobian per accepted step; one LU per attempt.
        assert_eq!(s.jac_evals, s.steps, "{s:?}");
        assert_eq!(s.lu_decomps, s.steps + s.rejected(), "{s:?}");
        // Per attempt 7 stage evaluations and one at the end point of an error-accepted step,
        // plus the start of the call and the starting-step probe.
        assert!(
            s.rhs_evals >= 8 * s.steps + 2 && s.rhs_evals <= 8 * s.lu_decomps + 2,
            "{s:?}"
        );
    }
}

/// y' = −y on y ≤ 1, counting the calls the model rejects; `side` is its difference side.
struct CappedDecay {
    side: f64,
    rejected: Cell<u32>,
}

impl OdeSystem<1> for CappedDecay {
    fn rhs(&self, _t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        if y[0] > 1.0 {
            self.rejected.set(self.rejected.get() + 1);
            return Err(OutOfDomain {
                reason: format!("y = {} > 1", y[0]),
            });
        }
        Ok([-y[0]])
    }

    fn difference_side(&self, _j: usize) -> f64 {
        self.side
    }
}

#[test]
fn the_difference_side_avoids_the_rejected_evaluation_at_an_upper_edge() {
    for (side, rejected) in [(1.0, 1), (-1.0, 0)] {
        let sys = CappedDecay {
            side,
            rejected: Cell::new(0),
        };
        let jac = sys
            .jacobian(0.0, &[1.0], &[-1.0])
            .expect("one side is inside");
        assert!((jac[0][0] + 1.0).abs() < 1e-7, "side {side}: {jac:?}");
        assert_eq!(sys.rejected.get(), rejected, "side {side}");
    }
}
