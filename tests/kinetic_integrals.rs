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
    // Q1 is in the mpmath table for B ≤ 1 only (it costs ~10 min per point there); the whole
    // grid is covered by the independent quadrature of `linear_exchange_matches_polar_double_exponential_quadrature`.
    for name in ["A_n", "A_E", "A_q", "Q2", "S_T"] {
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

/// Lower incomplete gamma γ(s, y) for s = 3/2, 5/2 (series below y = 1, erf form above).
fn lower_gamma(s2: u32, y: f64) -> f64 {
    let s = s2 as f64 / 2.0;
    if y < 1.0 {
        let (mut term, mut sum) = (1.0, 0.0);
        for k in 0..40 {
            sum += term / (k as f64 + s);
            term *= -y / (k as f64 + 1.0);
        }
        return y.powf(s) * sum;
    }
    let g32 = 0.5 * std::f64::consts::PI.sqrt() * libm::erf(y.sqrt()) - y.sqrt() * (-y).exp();
    if s2 == 3 {
        g32
    } else {
        1.5 * g32 - y.powf(1.5) * (-y).exp()
    }
}

/// Double-exponential (tanh-sinh) quadrature on [a, b], h = 1/32, |t| ≤ 3.5.
fn tanh_sinh(a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
    let (c, r) = (0.5 * (a + b), 0.5 * (b - a));
    let h = 1.0 / 32.0;
    let mut sum = 0.0;
    for k in -112..=112 {
        let t = k as f64 * h;
        let s = std::f64::consts::FRAC_PI_2 * t.sinh();
        let x = s.tanh();
        let w = std::f64::consts::FRAC_PI_2 * t.cosh() / (s.cosh() * s.cosh());
        let xx = c + r * x;
        if xx > a && xx < b {
            sum += w * f(xx);
        }
    }
    sum * h * r
}

#[test]
fn linear_exchange_matches_polar_double_exponential_quadrature() {
    // Q1 = ∫ (4/√π) u^{3+η} e^{−u²} L(B/u²) du with L from the polar-coordinate definition
    // (radius in closed form: L(a) = (1/√2)⟨(√(1−w) + √(1+w))γ(3/2, y) + (√(1+w) − √(1−w))γ(5/2, y)/y⟩,
    // w = sin 2θ, y = 1/(aw)), both integrals by tanh-sinh — no code shared with the production
    // route (σ/δ closed form of L, Gauss–Legendre panels).
    let eta = 0.8;
    let r = IntegralRates::new(eta);
    let pi = std::f64::consts::PI;
    let l_polar = |a: f64| -> f64 {
        if a == 0.0 {
            return 2.0 / pi.sqrt();
        }
        let inner = tanh_sinh(0.0, std::f64::consts::FRAC_PI_4, |th| {
            let w = (2.0 * th).sin();
            let y = 1.0 / (a * w);
            let (p, m) = ((1.0 + w).sqrt(), (1.0 - w).sqrt());
            (m + p) * lower_gamma(3, y) + (p - m) * lower_gamma(5, y) / y
        });
        // θ ∈ (0, π/2) is symmetric about π/4: average = (4/π)∫₀^{π/4}
        4.0 / pi * inner / std::f64::consts::SQRT_2
    };
    for b in GRID {
        let q1 = tanh_sinh(0.0, 9.0, |u| {
            4.0 / pi.sqrt() * u.powf(3.0 + eta) * (-u * u).exp() * l_polar(b / (u * u))
        });
        let got = r.exchange_linear(b);
        let err = ((got - q1) / q1).abs();
        println!("Q1({b:e}) = {got:.16e}, polar tanh-sinh {q1:.16e}, err {err:.1e}");
        assert!(err < 1e-12, "Q1({b}) = {got} vs {q1}");
    }
}

#[test]
fn exact_dissipation_matches_an_independent_quadrature_with_the_ode() {
    // D_T = ∫ (4/√π) u⁵ e^{−u²} J(δ u^{1/5}) P(u²/B) du with J(δ) = ∫₀¹ c³(1 − ε(δc^{1/5})²) dc
    // from direct integrations of the pair ODE (no table), P(z) = (2/π)∫₀^{π/2}(1 − e^{−z/sin φ})dφ
    // (polar form, not the K₀ series of the production code), all by tanh-sinh / Gauss–Legendre.
    use chargedgas::kinetic::restitution::{scaled_collision, RestitutionTable};
    let pi = std::f64::consts::PI;
    let r = IntegralRates::new(0.8);
    let table = RestitutionTable::new(2.0);
    let delta_th = 0.9;
    // Gauss–Legendre in v = c^{1/5} (c³dc = 5v¹⁹dv), 24 nodes.
    let (gx, gw) = gauss_legendre_24();
    let j_direct = |d: f64| -> f64 {
        let mut s = 0.0;
        for (x, w) in gx.iter().zip(&gw) {
            let v = 0.5 * (x + 1.0);
            let dv = d * v;
            let c = scaled_collision(dv, 400);
            let one_minus_e2 = dv * c.loss_per_delta * (2.0 - dv * c.loss_per_delta);
            s += 0.5 * w * 5.0 * v.powi(19) * one_minus_e2;
        }
        s
    };
    let p_polar = |z: f64| -> f64 {
        2.0 / pi
            * tanh_sinh(0.0, std::f64::consts::FRAC_PI_2, |ph| {
                -(-z / ph.sin()).exp_m1()
            })
    };
    // J on the u nodes once (u ∈ [0, 8]).
    let nodes: Vec<(f64, f64)> = {
        let mut v = Vec::new();
        let _ = tanh_sinh(0.0, 8.0, |u| {
            v.push(u);
            0.0
        });
        v.into_iter()
            .map(|u| (u, j_direct(delta_th * u.powf(0.2))))
            .collect()
    };
    for b in [0.0, 1e-4, 0.5, 1.0, 2.0, 5.0] {
        let mut k = 0;
        let reference = tanh_sinh(0.0, 8.0, |u| {
            let (uu, j) = nodes[k];
            k += 1;
            assert_eq!(uu, u);
            let p = if b == 0.0 { 1.0 } else { p_polar(u * u / b) };
            4.0 / pi.sqrt() * u.powi(5) * (-u * u).exp() * j * p
        });
        let got = r.dissipation_exact(b, delta_th, &table);
        let err = ((got - reference) / reference).abs();
        println!("D_T({b:e}, 0.9) = {got:.16e}, independent {reference:.16e}, err {err:.1e}");
        assert!(err < 1e-12, "B = {b}: {got} vs {reference}");
    }
}

fn gauss_legendre_24() -> (Vec<f64>, Vec<f64>) {
    // Newton on P_24 (independent of the crate's rule, same textbook method).
    let n = 24;
    let mut x = vec![0.0; n];
    let mut w = vec![0.0; n];
    for i in 0..n {
        let mut z = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        for _ in 0..50 {
            let (mut p0, mut p1) = (1.0, z);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let dp = n as f64 * (z * p1 - p0) / (z * z - 1.0);
            z -= p1 / dp;
            w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
        }
        x[i] = z;
    }
    (x, w)
}
