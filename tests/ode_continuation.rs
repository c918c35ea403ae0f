//! Co-simulation behaviour: exact landing on requested times, continuation across many
//! `advance_to` calls, and save/restore (including JSON) that continues bit-identically.
//!
//! Criteria, stated once:
//! - `advance_to(t)` leaves `t()` equal to `t` bit for bit.
//! - Many `advance_to` calls and one `advance_through` over the same times give bit-identical
//!   states (same arithmetic; f at the start of a call is a pure function of the state).
//! - Against one long `advance_to(t_end)` with no intermediate stops, the stops shorten some
//!   steps, so the step sequence differs: the two runs agree to the integration tolerance
//!   (|Δy_i| ≤ 10·(rtol·|y_i| + atol_i)), not to round-off, and both are within tolerance of
//!   the exact solution.
//! - A state saved at any point, copied or sent through JSON, and restored continues exactly as
//!   the uninterrupted run (all fields equal, `==` on f64).

use chargedgas::ode::{Integrator, IntegratorState, OdeSystem, OutOfDomain, Tolerances};

/// A damped nonlinear oscillator with a slow decay: y0' = y1, y1' = −y0 − 0.1·y1·(1 + y0²),
/// y2' = −0.01·y2·y0².
struct Damped;

impl OdeSystem<3> for Damped {
    fn rhs(&self, _t: f64, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        Ok([
            y[1],
            -y[0] - 0.1 * y[1] * (1.0 + y[0] * y[0]),
            -0.01 * y[2] * y[0] * y[0],
        ])
    }
}

/// y' = −y·cos(t): y = e^{−sin t}, for an exact comparison.
struct Exact;

impl OdeSystem<1> for Exact {
    fn rhs(&self, t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
        Ok([-y[0] * t.cos()])
    }
}

fn tol() -> Tolerances<3> {
    Tolerances::uniform(1e-8, 1e-12).expect("valid")
}

fn output_times() -> Vec<f64> {
    // Sums of 0.1 are not representable: the landing must be on these exact values anyway.
    let mut t = 0.0;
    (0..100)
        .map(|_| {
            t += 0.1;
            t
        })
        .collect()
}

#[test]
fn advance_to_lands_on_each_requested_time_bit_exactly() {
    let mut ig = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
    for &t in &output_times() {
        ig.advance_to(&Damped, t).expect("runs");
        assert_eq!(ig.t().to_bits(), t.to_bits());
    }
    // A remaining interval of one ulp is still hit exactly.
    let t = ig.t();
    let next = f64::from_bits(t.to_bits() + 1);
    ig.advance_to(&Damped, next).expect("one ulp");
    assert_eq!(ig.t(), next);
    // Advancing to the current time is a no-op.
    let before = ig.state();
    ig.advance_to(&Damped, next).expect("no-op");
    assert_eq!(ig.state(), before);
}

#[test]
fn many_advance_to_calls_equal_advance_through_bit_for_bit() {
    let times = output_times();
    let mut stepwise = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
    let mut stepwise_out = Vec::new();
    for &t in &times {
        stepwise.advance_to(&Damped, t).expect("runs");
        stepwise_out.push(stepwise.y());
    }
    let mut through = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
    let through_out = through.solve_at(&Damped, &times).expect("runs");
    assert_eq!(stepwise_out, through_out);
    let (a, b) = (stepwise.state(), through.state());
    assert_eq!((a.t, a.y, a.h, a.err_prev), (b.t, b.y, b.h, b.err_prev));
    assert_eq!(a.stats.steps, b.stats.steps);
    // advance_to evaluates f once per call; advance_through carries it over.
    assert_eq!(
        a.stats.rhs_evals - b.stats.rhs_evals,
        times.len() as u64 - 1
    );
}

#[test]
fn stops_change_the_result_only_at_tolerance_level() {
    let times = output_times();
    let mut stopping = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
    stopping.solve_at(&Damped, &times).expect("runs");
    let mut long = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
    long.advance_to(&Damped, *times.last().expect("times"))
        .expect("runs");
    assert_eq!(stopping.t(), long.t());
    let tol = tol();
    for i in 0..3 {
        let (a, b) = (stopping.y()[i], long.y()[i]);
        let bound = 10.0 * (tol.rtol * b.abs() + tol.atol[i]);
        assert!(
            (a - b).abs() <= bound,
            "y[{i}]: {a} vs {b} (bound {bound:.1e})"
        );
    }
    // Both agree with the exact solution on a problem that has one.
    let t_out: Vec<f64> = (1..=100).map(|k| k as f64 * 0.2).collect();
    let t1 = Tolerances::new(1e-8, [1e-12]).expect("valid");
    let mut stops = Integrator::new(0.0, [1.0], t1).expect("valid");
    let ys = stops.solve_at(&Exact, &t_out).expect("runs");
    for (t, y) in t_out.iter().zip(&ys) {
        assert!((y[0] - (-t.sin()).exp()).abs() < 1e-7, "t = {t}");
    }
    let mut one = Integrator::new(0.0, [1.0], t1).expect("valid");
    one.advance_to(&Exact, 20.0).expect("runs");
    assert!((one.y()[0] - (-20f64.sin()).exp()).abs() < 1e-7);
    assert!(stops.stats().steps > one.stats().steps);
}

#[test]
fn save_and_restore_continue_bit_identically() {
    let times = output_times();
    let mut reference = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
    let reference_out = reference.solve_at(&Damped, &times).expect("runs");

    for split in [0, 1, 37, 99] {
        let mut first = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
        first.solve_at(&Damped, &times[..split]).expect("runs");
        let saved: IntegratorState<3> = first.state();
        let json = serde_json::to_string(&saved).expect("serializes");
        let restored: IntegratorState<3> = serde_json::from_str(&json).expect("deserializes");
        assert_eq!(restored, saved, "JSON round trip must be exact");
        let mut second = Integrator::from_state(restored).expect("valid state");
        let rest = second.solve_at(&Damped, &times[split..]).expect("runs");
        assert_eq!(&rest[..], &reference_out[split..], "split at {split}");
        // Stats include the one f evaluation at the start of each solve_at call.
        let (a, b) = (second.state(), reference.state());
        assert_eq!(
            (a.t, a.y, a.h, a.err_prev, a.last_rejected),
            (b.t, b.y, b.h, b.err_prev, b.last_rejected)
        );
        assert_eq!(a.stats.steps, b.stats.steps);
    }

    // A Copy of the integrator is an independent instance that continues identically.
    let mut a = Integrator::new(0.0, [1.0, 0.0, 1.0], tol()).expect("valid");
    a.advance_to(&Damped, 3.0).expect("runs");
    let mut b = a;
    a.advance_to(&Damped, 7.0).expect("runs");
    b.advance_to(&Damped, 7.0).expect("runs");
    assert_eq!(a, b);
}

#[test]
fn a_malformed_json_state_is_refused() {
    let mut state = Integrator::new(0.0, [1.0, 0.0, 1.0], tol())
        .expect("valid")
        .state();
    let json = serde_json::to_string(&state).expect("serializes");
    let short = json.replacen("\"y\":[1.0,0.0,1.0]", "\"y\":[1.0,0.0]", 1);
    assert_ne!(short, json);
    assert!(serde_json::from_str::<IntegratorState<3>>(&short).is_err());
    state.h = -1.0;
    assert!(Integrator::from_state(state).is_err());
}
