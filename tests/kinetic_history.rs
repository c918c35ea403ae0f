//! Sanity history of the default scene (integrals, φ = 0.076, K = 1, C_Δq = default) with a tiny
//! fixed-step RK4 in log-spaced steps (the real integrator lives in `ode::solver`): B rises
//! towards O(1) within t* ~ 1e2–1e3, then aggregation sets in (n falls, d grows) and B levels
//! off below 1. The printed table is the one quoted in docs/kinetic-charge-exchange-default.md:
//! `cargo test --release --test kinetic_history -- --nocapture`.

use chargedgas::kinetic::{KineticParams, KineticRhs, Variant};
use chargedgas::ode::OdeSystem;

/// RK4 from t = 0 to `t_end` with h = 0.01(1 + t); returns the states at the `marks`.
fn history(rhs: &KineticRhs, t_end: f64, marks: &[f64]) -> Vec<(f64, [f64; 3])> {
    let mut y = rhs.initial_state();
    let mut t = 0.0_f64;
    let mut out = Vec::new();
    let mut k = 0;
    let add =
        |a: &[f64; 3], b: &[f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
    while t < t_end {
        let h = (0.01 * (1.0 + t)).min(t_end - t);
        let next = if k < marks.len() { marks[k] } else { t_end };
        let h = h.min(next - t);
        let f = |y: &[f64; 3]| rhs.rhs(0.0, y).expect("in domain");
        let k1 = f(&y);
        let k2 = f(&add(&y, &k1, h / 2.0));
        let k3 = f(&add(&y, &k2, h / 2.0));
        let k4 = f(&add(&y, &k3, h));
        for i in 0..3 {
            y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t += h;
        if k < marks.len() && (t - marks[k]).abs() < 1e-9 * marks[k] {
            out.push((t, y));
            k += 1;
        }
    }
    out
}

#[test]
fn default_scene_charges_up_then_aggregates() {
    let p = KineticParams::default();
    let rhs = KineticRhs::new(&p).unwrap();
    let marks = [1.0, 10.0, 30.0, 100.0, 300.0, 1e3, 3e3, 1e4];
    let h = history(&rhs, 1e4, &marks);
    println!("      t*        n*          T*         dq2*        B       d*");
    for (t, y) in &h {
        println!(
            "{t:8.0} {:.4e} {:.4e} {:.4e} {:.4} {:.3}",
            y[0],
            y[1],
            y[2],
            rhs.bjerrum(y),
            rhs.diameter(y[0])
        );
    }
    let b: Vec<f64> = h.iter().map(|(_, y)| rhs.bjerrum(y)).collect();
    let n0 = rhs.initial_number_density();
    // B small at first, O(1) (> 0.3) by t* = 300, never above 1.
    assert!(b[0] < 0.01 && b[4] > 0.3, "{b:?}");
    assert!(b.iter().all(|&x| x < 1.0));
    // Aggregation: n falls by > 2× by t* = 1e3, monotonically.
    assert!(h[5].1[0] < 0.5 * n0);
    assert!(h.windows(2).all(|w| w[1].1[0] <= w[0].1[0]));
    // The gas keeps cooling.
    assert!(h.windows(2).all(|w| w[1].1[1] < w[0].1[1]));
}

#[test]
fn table_restitution_only_crosses_b_2() {
    let p = KineticParams {
        variant: Variant::Table,
        aggregation: false,
        charge_exchange: 0.1,
        ..Default::default()
    };
    let rhs = KineticRhs::new(&p).unwrap();
    let h = history(&rhs, 1e4, &[1e2, 1e4]);
    let (b1, b2) = (rhs.bjerrum(&h[0].1), rhs.bjerrum(&h[1].1));
    println!("table, restitution only: B(1e2) = {b1:.3}, B(1e4) = {b2:.3}");
    assert!(b1 < 2.0 && b2 > 2.0);
    assert!(h.iter().all(|(_, y)| y[0] == rhs.initial_number_density()));
}
