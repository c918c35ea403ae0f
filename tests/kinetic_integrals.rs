//! The `integrals` variant's pair averages against mpmath values of independent reductions
//! (`tests/reference/integrals.py` → `tests/data/integrals.csv`, η = 0.8) on the B grid of the
//! test plan, and the exact-law dissipation's reduction against the closed-form angular route.

use chargedgas::kinetic::IntegralRates;

const GRID: [f64; 12] = [
    0.0, 1e-8, 1e-4, 0.5, 0.99999999, 1.0, 1.5, 1.99999999, 2.0, 2.00000001, 5.0, 50.0,
];

fn eval(r: &IntegralRates, name: &str, b: f64) -> f64 {
    match name {
        "A_n" => r.aggregation_number(b),
        "A_E" => r.aggregation_energy(b),
        "A_q" => r.aggregation_charge(b),
        "Q2" => r.exchange_quadratic(b),
        "Q1" => r.exchange_linear(b),
        "S_T" => r.dissipation_series(b),
        _ => panic!("unknown function {name}"),
    }
}

#[test]
fn pair_averages_match_mpmath_on_the_grid() {
    let r = IntegralRates::new(0.8);
    let text = include_str!("data/integrals.csv");
    let mut seen = std::collections::BTreeSet::new();
    let mut worst = 0.0_f64;
    for line in text.lines().skip(1) {
        let mut it = line.split(',');
        let name = it.next().unwrap();
        let b: f64 = it.next().unwrap().parse().unwrap();
        let v: f64 = it.next().unwrap().parse().unwrap();
        let got = eval(&r, name, b);
        // Relative error; the aggregation averages vanish at B = 0 exactly (absolute check).
        let err = if v == 0.0 {
            got.abs()
        } else {
            ((got - v) / v).abs()
        };
        println!("{name}({b:e}) = {got:.17e} ref {v:.17e} err {err:.1e}");
        worst = worst.max(err);
        assert!(err <= 1e-12, "{name}({b}) = {got:e} vs {v:e}: {err:e}");
        seen.insert((name.to_string(), b.to_bits()));
    }
    println!("worst relative error {worst:.2e}");
    for name in ["A_n", "A_E", "A_q", "Q2", "Q1", "S_T"] {
        for b in GRID {
            assert!(
                seen.contains(&(name.to_string(), b.to_bits())),
                "{name}({b}) missing"
            );
        }
    }
}

#[test]
fn exact_dissipation_reduction_agrees_with_the_angular_route() {
    // D_T with a linear moment J(δ) = κδ is κ δ_th S_T: the u-integral with P(u²/B) against the
    // closed-form angular average.
    let r = IntegralRates::new(0.8);
    let (kappa, delta_th) = (0.7, 0.9);
    for b in GRID {
        let d = r.dissipation_with(b, delta_th, |x| kappa * x);
        let s = kappa * delta_th * r.dissipation_series(b);
        assert!(((d - s) / s).abs() < 1e-12, "B = {b}: {d} vs {s}");
    }
}

#[test]
fn pair_averages_are_finite_and_signed_everywhere() {
    let r = IntegralRates::new(0.8);
    let mut b = 0.0;
    while b < 200.0 {
        for name in ["A_n", "A_E", "Q2", "Q1", "S_T"] {
            let v = eval(&r, name, b);
            assert!(v.is_finite() && v >= 0.0, "{name}({b}) = {v}");
        }
        let q = r.aggregation_charge(b);
        assert!(q.is_finite() && q <= 0.0);
        b = if b < 3.0 { b + 0.01 } else { b * 1.1 };
    }
}
