//! The exact viscoelastic restitution coefficient against an independent integration of the
//! Hertz pair ODE (SciPy DOP853 in plain time, tests/reference/restitution.py), and the series
//! coefficients recovered at small g (docs/kinetic-restitution-law.md).

use chargedgas::kinetic::restitution::{
    delta_per_g15, scaled_collision, series_c1, series_coefficient, RestitutionTable,
};
use chargedgas::kinetic::{ContactDuration, KineticParams, KineticRhs, Restitution};
use chargedgas::ode::OdeSystem;

#[test]
fn table_matches_independent_dop853_integration() {
    let table = RestitutionTable::new(3.0);
    let text = include_str!("data/restitution.csv");
    let mut rows = 0;
    for line in text.lines().skip(1) {
        let mut it = line.split(',');
        let d: f64 = it.next().unwrap().parse().unwrap();
        let e: f64 = it.next().unwrap().parse().unwrap();
        let got = table.epsilon(d);
        println!("δ = {d}: ε = {got:.16} (DOP853 {e:.16})");
        // DOP853 at its tolerance floor is good to ~1e-13 (it gives 1 − 6e-14 at δ = 0).
        assert!((got - e).abs() < 2e-13, "δ = {d}: {got} vs {e}");
        rows += 1;
    }
    assert_eq!(rows, 8);
    // Beyond the table the ODE is integrated directly.
    let far = table.delta_max() * 1.5;
    let direct = 1.0 - far * scaled_collision(far, 1200).loss_per_delta;
    assert!(
        (table.epsilon(far) - direct).abs() < 1e-12,
        "{} vs {direct}",
        table.epsilon(far)
    );
}

#[test]
fn series_coefficients_are_recovered_at_small_g() {
    let table = RestitutionTable::new(1.0);
    // ε = 1 − C₁ z + C₂ z² …, z = 2^{2/5} δ, C₂ = (3/5) C₁².
    let c1 = series_c1() * 2f64.powf(0.4);
    for d in [1e-4, 1e-3] {
        let g1 = table.one_minus_epsilon(d) / d;
        let g2 = table.one_minus_epsilon(2.0 * d) / (2.0 * d);
        assert!(
            (g1 / c1 - 1.0).abs() < 1.5 * c1 * d,
            "δ = {d}: {g1} vs {c1}"
        );
        let slope = (g2 - g1) / d;
        let expected = -0.6 * c1 * c1;
        assert!(
            (slope / expected - 1.0).abs() < 0.02,
            "slope {slope} vs {expected}"
        );
    }
    // The paper's constants: C_ε = C₁Aκ^{2/5} ≈ 1.445, so the series is useless at g ~ 1
    // where the exact ε(1) ≈ 0.248.
    let c_eps = series_coefficient(278.0, 27.8);
    assert!((c_eps - 1.4453).abs() < 5e-4, "{c_eps}");
    // δ at g = 1 for E = 278, D = 27.8 is 0.9498 (the reference row is at 0.9496).
    assert!((delta_per_g15(278.0, 27.8) - 0.94977).abs() < 1e-4);
    let e1 = table.epsilon(0.9496);
    assert!((e1 - 0.24779312872533854).abs() < 2e-13, "{e1}");
    assert!(1.0 - c_eps < 0.0);
}

#[test]
fn changing_e_or_d_changes_the_law_used() {
    // A KineticRhs derives C_ε (series) or δ/g^{1/5} (exact) from its own E and D: no stale value.
    // Without the contact-duration factor, which depends on E too.
    let base = KineticParams {
        coulomb_strength: 0.0,
        restitution: Restitution::Series,
        contact_duration: ContactDuration::Off,
        ..Default::default()
    };
    let y = [base.initial_number_density(), 0.2, 0.0];
    let cool = |p: &KineticParams| KineticRhs::new(p).unwrap().rhs(0.0, &y).unwrap()[1];
    let other = KineticParams {
        elastic_strength: 500.0,
        dissipative_strength: 10.0,
        ..base
    };
    let ratio = cool(&other) / cool(&base);
    let expected = series_coefficient(500.0, 10.0) / series_coefficient(278.0, 27.8);
    assert!(
        (ratio / expected - 1.0).abs() < 1e-13,
        "{ratio} vs {expected}"
    );
    // Exact law: a different D gives a different cooling rate, an elastic contact none.
    let exact = KineticParams {
        restitution: Restitution::Exact,
        ..base
    };
    let elastic = KineticParams {
        dissipative_strength: 0.0,
        ..exact
    };
    assert!(cool(&exact) < 0.0);
    assert_eq!(cool(&elastic), 0.0);
}
