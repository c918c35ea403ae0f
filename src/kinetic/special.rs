//! Special functions of the charge averages in the `integrals` variant, closed forms for
//! standard-normal pairs x, y (the normalised charges q/√⟨δq²⟩ of two colliding aggregates):
//! - [`prob_product_below`]: P(z) = Prob(|xy| < z) = (2/π)∫₀^z K₀(t) dt = 1 − (2/π)Ki₁(z),
//! - [`abs_diff_barrier`]: L(a) = E[|x − y|(1 − a·xy)·1{a|xy| < 1}], the charge average of
//!   the linear charging term (docs/kinetic-linear-charging.md).
//!
//! And `erfcx(x) = e^{x²} erfc(x)`.

use std::f64::consts::{FRAC_2_PI, PI};

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

/// Above this argument `erfcx` uses its asymptotic series (libm's erfc loses ~1e-11 relative
/// near x = 25).
const ERFCX_ASYMPTOTIC: f64 = 8.0;

/// Scaled complementary error function e^{x²}·erfc(x), for x ≥ 0.
pub(crate) fn erfcx(x: f64) -> f64 {
    if x < ERFCX_ASYMPTOTIC {
        (x * x).exp() * libm::erfc(x)
    } else {
        // Asymptotic series Σ (−1)ⁿ (2n−1)!!/(2x²)ⁿ, summed while its terms fall; at x ≥ 8 the
        // smallest term is below e^{−64}.
        let y = 1.0 / (2.0 * x * x);
        let (mut term, mut sum) = (1.0, 1.0);
        for n in 1..60 {
            term *= -((2 * n - 1) as f64) * y;
            sum += term;
            if term.abs() < 1e-17 {
                break;
            }
        }
        sum / (x * PI.sqrt())
    }
}

/// P(z) = Prob(|xy| < z) for independent standard normals x, y; z ≥ 0 (∞ allowed).
pub(crate) fn prob_product_below(z: f64) -> f64 {
    if z <= 0.0 {
        return 0.0;
    }
    if z <= 2.0 {
        // ∫₀^z K₀ = z Σ_k (z/2)^{2k} / ((k!)² (2k+1)) [H_k − γ − ln(z/2) + 1/(2k+1)]
        let lz = (0.5 * z).ln();
        let q = 0.25 * z * z;
        let (mut term, mut harmonic, mut sum) = (1.0, 0.0, 0.0);
        for k in 0..40 {
            let kk = 2.0 * k as f64 + 1.0;
            let c = term / kk * (harmonic - EULER_GAMMA - lz + 1.0 / kk);
            sum += c;
            if c.abs() < 1e-18 * sum.abs() && k > 2 {
                break;
            }
            let k1 = k as f64 + 1.0;
            term *= q / (k1 * k1);
            harmonic += 1.0 / k1;
        }
        FRAC_2_PI * z * sum
    } else if z > 700.0 {
        1.0
    } else {
        1.0 - FRAC_2_PI * bickley_ki1(z)
    }
}

/// Bickley function Ki₁(z) = ∫₀^∞ e^{−z cosh t}/cosh t dt for z ≥ 2, by the trapezoidal rule
/// (the integrand is analytic in |Im t| < π/2 and decays double-exponentially: h = 1/8 gives
/// an error far below 1e-17 relative).
fn bickley_ki1(z: f64) -> f64 {
    let h = 0.125;
    let mut sum = 0.5 * (-z).exp();
    let mut k = 1;
    loop {
        let c = (k as f64 * h).cosh();
        let term = (-z * c).exp() / c;
        sum += term;
        if term <= 1e-19 * sum {
            break;
        }
        k += 1;
    }
    sum * h
}

/// L(a) = E[|x − y| (1 − a xy) 1{a|xy| < 1}] for independent standard normals x, y, a ≥ 0.
///
/// Closed form (σ, δ = (x ± y)/√2 independent; integrate σ, then δ²): with c = 2/a and
/// E = e^{c/2} erfc(√c) = e^{−c/2} erfcx(√c),
/// L = (1/√π)[(1 − 1/c) I_a + I_b/c + √(2/π) I_c/c] − √(2/π)·e^{−c/2}(2 + 2/c),
/// I_a = 2 erf(√(c/2)) + √2 E, I_b = 4 erf(√(c/2)) + √2 (5/2 − c) E + √(2c/π) e^{−c/2},
/// I_c = (√π/2) E + √c e^{−c/2}.
/// The 1/c terms cancel as c → 0 (see [`L_SERIES_C`]).
pub(crate) fn abs_diff_barrier(a: f64) -> f64 {
    if a <= 0.0 {
        return 2.0 / PI.sqrt();
    }
    let c = 2.0 / a;
    if c < L_SERIES_C {
        return abs_diff_barrier_small_c(c);
    }
    let rc = c.sqrt();
    let e_half = (-0.5 * c).exp();
    let big_e = e_half * erfcx(rc);
    let erf_h = libm::erf((0.5 * c).sqrt());
    let s2 = std::f64::consts::SQRT_2;
    let ia = 2.0 * erf_h + s2 * big_e;
    let ib = 4.0 * erf_h + s2 * (2.5 - c) * big_e + (2.0 * c / PI).sqrt() * e_half;
    let ic = 0.5 * PI.sqrt() * big_e + rc * e_half;
    let upper = ((1.0 - 1.0 / c) * ia + ib / c + (2.0 / PI).sqrt() * ic / c) / PI.sqrt();
    let lower = (2.0 / PI).sqrt() * e_half * (2.0 + 2.0 / c);
    upper - lower
}

/// Below this c = 2/a the closed form of L loses ~eps/c² to cancellation of its 1/c terms
/// (1e-8 relative at c = 2e-4): there the leading term of the expansion,
/// L ≈ 4φ(0)/a = (2/√(2π))·c, is used. Such small c only occur for u² < 1e-4·B, a part of
/// the velocity integral whose weight is below 1e-12.
const L_SERIES_C: f64 = 1e-4;

fn abs_diff_barrier_small_c(c: f64) -> f64 {
    2.0 / (2.0 * PI).sqrt() * c
}

#[cfg(test)]
#[allow(clippy::excessive_precision)] // reference values quoted as mpmath printed them
mod tests {
    use super::*;

    /// mpmath (30 digits): P by quadrature of K₀, L by the polar-coordinate definition
    /// (an independent route; /tmp script reproduced in tests/reference/integrals.py).
    #[test]
    fn p_and_l_match_independent_mpmath_values() {
        let p_ref = [
            (1e-8, 1.2437393649547112528e-7),
            (1e-3, 0.0051080381041065399973),
            (0.1, 0.21782865029748174327),
            (1.0, 0.79100633699534767256),
            (2.0, 0.9381711105244077573),
            (2.5, 0.96535357427042468536),
            (10.0, 0.99998916780067058234),
        ];
        for (z, v) in p_ref {
            let got = prob_product_below(z);
            assert!(((got - v) / v).abs() < 2e-15, "P({z}) = {got:e} vs {v:e}");
        }
        let l_ref = [
            (1e-3, 1.1289433566790603302),
            (0.1, 1.184722466020597489),
            (1.0, 0.87863676488121933323),
            (4.0, 0.32554849458235024146),
            (10.0, 0.14362213603663216352),
            (100.0, 0.015564746865539524925),
        ];
        for (a, v) in l_ref {
            let got = abs_diff_barrier(a);
            // The closed form's cancellation costs ~eps·(a/2)² (2e-13 at a = 100).
            let tol = 1e-14_f64.max(4e-17 * a * a);
            assert!(((got - v) / v).abs() < tol, "L({a}) = {got:e} vs {v:e}");
        }
        // Far below L_SERIES_C the leading term is within its O(c ln c) correction.
        let v = 0.00015923205780023621868;
        assert!(((abs_diff_barrier(1e4) - v) / v).abs() < 1e-7);
        assert_eq!(abs_diff_barrier(0.0), 2.0 / PI.sqrt());
        assert_eq!(prob_product_below(0.0), 0.0);
        assert_eq!(prob_product_below(f64::INFINITY), 1.0);
    }

    #[test]
    fn erfcx_is_continuous_across_its_switch() {
        // mpmath: e^{x²} erfc(x) at x = 5, 10, 25.
        for (x, v) in [
            (5.0, 0.11070463773306862637),
            (10.0, 0.056140992743822585858),
            (25.0, 0.022549572432641358944),
        ] {
            assert!(
                ((erfcx(x) - v) / v).abs() < 2e-14,
                "erfcx({x}) = {}",
                erfcx(x)
            );
        }
        let (a, b) = (erfcx(ERFCX_ASYMPTOTIC - 1e-12), erfcx(ERFCX_ASYMPTOTIC));
        assert!(((a - b) / b).abs() < 3e-13, "{a} {b}");
    }
}
