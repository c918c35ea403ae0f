//! The two smooth parts of the Ewald real-space kernel, evaluated by a series without
//! cancellation, and a piecewise-polynomial table of them in s = r² for the pair loop.
//!
//! With x = αr the screened pair energy and force are
//!   erfc(x)/r                                  = 1/r  − G(r²),  G = erf(x)/r,
//!   [erfc(x)/r + 2α/√π e^{−x²}] / r² (× r⃗)       = 1/r³ − H(r²),  H = (erf(x) − 2x e^{−x²}/√π)/r³.
//! G and H are entire functions of s = r² (no singularity at r = 0), so a table in s is accurate
//! everywhere; the singular parts 1/r and 1/r³ are computed exactly. Both series below
//! (Abramowitz & Stegun 7.1.6: erf x = (2/√π) e^{−x²} Σ 2ⁿ x^{2n+1}/(2n+1)!!) have only positive
//! terms, so they lose no digits. erf and erfc themselves are libm's (docs/special-functions.md).

use std::f64::consts::PI;

/// `Σ_{n≥n0} 2ⁿ x^{2(n−n0)}/(2n+1)!!` for n0 ∈ {0, 1}, as a function of x² (all terms
/// positive for x² ≥ 0; the table also uses small negative x², where the series still converges).
fn erf_series(x2: f64, n0: u32) -> f64 {
    // first term: 2^{n0}/(2 n0 + 1)!!
    let mut term = if n0 == 0 { 1.0 } else { 2.0 / 3.0 };
    let mut sum = term;
    let mut n = n0;
    loop {
        n += 1;
        term *= 2.0 * x2 / f64::from(2 * n + 1);
        sum += term;
        if term.abs() <= 1e-18 * sum.abs() && f64::from(n) > x2.abs() {
            break;
        }
    }
    sum
}

/// G(r) = erf(αr)/r, finite at r = 0 (value 2α/√π).
pub fn erf_over_r(alpha: f64, r: f64) -> f64 {
    g_of_s(alpha, r * r)
}

/// H(r) = (erf(αr) − 2αr e^{−α²r²}/√π)/r³, finite at r = 0 (value 4α³/(3√π)).
pub fn erf_residual_over_r3(alpha: f64, r: f64) -> f64 {
    h_of_s(alpha, r * r)
}

/// G as the entire function of s = r² it is.
fn g_of_s(alpha: f64, s: f64) -> f64 {
    let x2 = alpha * alpha * s;
    alpha * 2.0 / PI.sqrt() * (-x2).exp() * erf_series(x2, 0)
}

/// H as the entire function of s = r² it is.
fn h_of_s(alpha: f64, s: f64) -> f64 {
    let x2 = alpha * alpha * s;
    alpha.powi(3) * 2.0 / PI.sqrt() * (-x2).exp() * erf_series(x2, 1)
}

/// The screened pair potential erfc(αr)/r of unit charges (r > 0; libm's erfc, accurate also
/// where erfc is tiny, unlike 1/r − G).
pub fn screened_potential(alpha: f64, r: f64) -> f64 {
    libm::erfc(alpha * r) / r
}

/// The magnitude of the screened pair force of unit charges,
/// erfc(αr)/r² + (2α/√π) e^{−α²r²}/r (r > 0).
pub fn screened_force(alpha: f64, r: f64) -> f64 {
    libm::erfc(alpha * r) / (r * r) + 2.0 * alpha / PI.sqrt() * (-(alpha * r).powi(2)).exp() / r
}

/// Degree of the polynomial on each table interval.
const DEGREE: usize = 5;
/// Coefficients per interval: G then H, each `DEGREE + 1` monomials in w ∈ [−1, 1].
pub(super) const STRIDE: usize = 2 * (DEGREE + 1);

/// Piecewise degree-5 Chebyshev interpolants of G(s) and H(s) on [0, r_cut²], uniform in s:
/// piece i covers s/Δs ∈ [i − ½, i + ½), i = 0..=INTERVALS, so that the piece is found by
/// rounding to nearest (a cheap exact trick) rather than by a float-to-integer conversion.
/// Maximum error ≈ 1e-15 relative to G(0), H(0) (pinned by a unit test).
#[derive(Clone, Debug)]
pub struct KernelTable {
    inv_ds: f64,
    last: usize,
    coef: Vec<f64>,
}

/// 1.5·2⁵²: adding it to 0 ≤ t < 2³¹ rounds t to an integer held in the low mantissa bits.
pub(super) const ROUNDING_MAGIC: f64 = 6_755_399_441_055_744.0;

impl KernelTable {
    /// Number of intervals: enough for (α r_cut)² up to ~40 at full accuracy.
    pub const INTERVALS: usize = 2048;

    pub fn new(alpha: f64, r_cut: f64) -> Self {
        let n = Self::INTERVALS;
        let s_max = r_cut * r_cut;
        let ds = s_max / n as f64;
        let m = DEGREE + 1;
        // Chebyshev nodes w_k = cos(π(k+½)/m) and the matrix that maps values to coefficients.
        let nodes: Vec<f64> = (0..m)
            .map(|k| (PI * (k as f64 + 0.5) / m as f64).cos())
            .collect();
        // Monomial coefficients of T_j(w), j = 0..m.
        let mut cheb_mono = vec![vec![0.0; m]; m];
        cheb_mono[0][0] = 1.0;
        if m > 1 {
            cheb_mono[1][1] = 1.0;
        }
        for j in 2..m {
            for p in 0..m {
                let from_w = if p > 0 {
                    2.0 * cheb_mono[j - 1][p - 1]
                } else {
                    0.0
                };
                cheb_mono[j][p] = from_w - cheb_mono[j - 2][p];
            }
        }
        let mut coef = vec![0.0; (n + 1) * STRIDE];
        for interval in 0..=n {
            let s0 = (interval as f64 - 0.5) * ds;
            for (f_index, f) in [g_of_s as fn(f64, f64) -> f64, h_of_s].iter().enumerate() {
                let values: Vec<f64> = nodes
                    .iter()
                    .map(|w| f(alpha, s0 + 0.5 * (w + 1.0) * ds))
                    .collect();
                let out = &mut coef[interval * STRIDE + f_index * m..][..m];
                for (j, mono) in cheb_mono.iter().enumerate() {
                    let c_j = (2.0 - f64::from(u8::from(j == 0))) / m as f64
                        * values
                            .iter()
                            .enumerate()
                            .map(|(k, v)| v * (PI * j as f64 * (k as f64 + 0.5) / m as f64).cos())
                            .sum::<f64>();
                    for (o, t) in out.iter_mut().zip(mono) {
                        *o += c_j * t;
                    }
                }
            }
        }
        Self {
            inv_ds: 1.0 / ds,
            last: n,
            coef,
        }
    }

    /// The raw table for vector evaluation (`super::pair_kernel`): coefficients (`STRIDE` per
    /// interval: G's then H's monomials in w), 1/Δs and the last interval index.
    pub(super) fn raw(&self) -> (&[f64], f64, usize) {
        (&self.coef, self.inv_ds, self.last)
    }

    /// (G(s), H(s)) for 0 ≤ s ≤ r_cut² (s outside gives the nearest end piece, extrapolated).
    #[inline(always)]
    pub fn eval(&self, s: f64) -> (f64, f64) {
        let t = s * self.inv_ds;
        let rounded = t + ROUNDING_MAGIC;
        let i = ((rounded.to_bits() & 0x7fff_ffff) as usize).min(self.last);
        let w = 2.0 * (t - (rounded - ROUNDING_MAGIC));
        let c = &self.coef[i * STRIDE..(i + 1) * STRIDE];
        // Estrin's scheme: shorter dependency chains than Horner.
        let w2 = w * w;
        let w4 = w2 * w2;
        let g = (c[0] + w * c[1]) + w2 * (c[2] + w * c[3]) + w4 * (c[4] + w * c[5]);
        let h = (c[6] + w * c[7]) + w2 * (c[8] + w * c[9]) + w4 * (c[10] + w * c[11]);
        (g, h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_matches_libm_erf() {
        // The crate's erf is libm's (within 1 ulp of mpmath; docs/special-functions.md); the
        // series of G agrees with it to the ~12 ulp measured there.
        for k in 1..=600 {
            let x = 0.01 * f64::from(k);
            let (series, libm) = (x * erf_over_r(1.0, x), libm::erf(x));
            assert!(
                (series - libm).abs() <= 2e-15 * libm,
                "x = {x}: {series} vs {libm}"
            );
        }
    }

    #[test]
    fn smooth_parts_at_zero() {
        let a = 0.7;
        assert!((erf_over_r(a, 0.0) - 2.0 * a / PI.sqrt()).abs() < 1e-16);
        assert!((erf_residual_over_r3(a, 0.0) - 4.0 * a.powi(3) / (3.0 * PI.sqrt())).abs() < 1e-16);
    }

    #[test]
    fn table_matches_series() {
        for (alpha, rc) in [(0.3, 12.0), (1.2, 4.0), (0.9, 7.0)] {
            let t = KernelTable::new(alpha, rc);
            let g0 = erf_over_r(alpha, 0.0);
            let h0 = erf_residual_over_r3(alpha, 0.0);
            let mut worst: f64 = 0.0;
            for k in 0..=5000 {
                let s = rc * rc * f64::from(k) / 5000.0 * 0.999_999_9;
                let (g, h) = t.eval(s);
                let r = s.sqrt();
                worst = worst
                    .max((g - erf_over_r(alpha, r)).abs() / g0)
                    .max((h - erf_residual_over_r3(alpha, r)).abs() / h0);
            }
            assert!(worst < 5e-15, "alpha {alpha} rc {rc}: worst {worst:e}");
        }
    }
}
