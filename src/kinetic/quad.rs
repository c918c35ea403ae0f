//! Gauss–Legendre quadrature: nodes and weights computed once (Newton on the Legendre
//! recurrence, accurate to a few ulp), then applied on any interval without allocation.

use std::f64::consts::PI;

/// An n-point Gauss–Legendre rule on [−1, 1].
#[derive(Clone, Debug)]
pub(crate) struct GaussLegendre {
    pub x: Vec<f64>,
    pub w: Vec<f64>,
}

impl GaussLegendre {
    pub fn new(n: usize) -> Self {
        let mut x = vec![0.0; n];
        let mut w = vec![0.0; n];
        for i in 0..n.div_ceil(2) {
            // Tricomi's initial guess, then Newton.
            let mut z = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, z);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * z * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                let pn = if n == 0 { 1.0 } else { p1 };
                let pnm1 = if n == 1 { 1.0 } else { p0 };
                dp = n as f64 * (z * pn - pnm1) / (z * z - 1.0);
                let dz = pn / dp;
                z -= dz;
                if dz.abs() < 1e-16 {
                    break;
                }
            }
            x[i] = -z;
            x[n - 1 - i] = z;
            let wi = 2.0 / ((1.0 - z * z) * dp * dp);
            w[i] = wi;
            w[n - 1 - i] = wi;
        }
        Self { x, w }
    }

    /// ∫_a^b f.
    #[inline]
    pub fn integrate(&self, a: f64, b: f64, mut f: impl FnMut(f64) -> f64) -> f64 {
        let (h, c) = (0.5 * (b - a), 0.5 * (b + a));
        let mut s = 0.0;
        for (x, w) in self.x.iter().zip(&self.w) {
            s += w * f(c + h * x);
        }
        s * h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn integrates_polynomials_exactly_and_weights_sum_to_two() {
        for n in [1, 2, 5, 12, 16, 33] {
            let g = GaussLegendre::new(n);
            assert!((g.w.iter().sum::<f64>() - 2.0).abs() < 1e-14, "n = {n}");
            let k = 2 * n - 1;
            let v = g.integrate(0.0, 1.0, |x| x.powi(k as i32));
            assert!((v - 1.0 / (k + 1) as f64).abs() < 1e-14, "n = {n}: {v}");
        }
        let g = GaussLegendre::new(20);
        assert!((g.integrate(0.0, PI, f64::sin) - 2.0).abs() < 1e-14);
    }
}
