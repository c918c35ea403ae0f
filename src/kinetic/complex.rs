//! A minimal complex number, just enough to evaluate the printed Table I closed forms off the
//! real axis (analytic continuation past B = 1 and B = 2, and the circle means that remove their
//! 0/0 points; see `table`).

use std::ops::{Add, Div, Mul, Neg, Sub};

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct C64 {
    pub re: f64,
    pub im: f64,
}

impl C64 {
    pub const fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    pub const fn real(re: f64) -> Self {
        Self { re, im: 0.0 }
    }
    pub fn abs(self) -> f64 {
        self.re.hypot(self.im)
    }
    /// Principal square root.
    pub fn sqrt(self) -> Self {
        if self.im == 0.0 {
            return if self.re >= 0.0 {
                Self::real(self.re.sqrt())
            } else {
                Self::new(0.0, (-self.re).sqrt())
            };
        }
        let r = self.abs();
        let re = ((r + self.re) * 0.5).sqrt();
        let im = ((r - self.re) * 0.5).sqrt().copysign(self.im);
        Self::new(re, im)
    }
    /// Principal logarithm.
    pub fn ln(self) -> Self {
        Self::new(self.abs().ln(), self.im.atan2(self.re))
    }
    /// Principal arctangent, atan z = (i/2)[ln(1 − iz) − ln(1 + iz)]; real atan on the real axis.
    pub fn atan(self) -> Self {
        if self.im == 0.0 {
            return Self::real(self.re.atan());
        }
        let iz = Self::new(-self.im, self.re);
        let one = Self::real(1.0);
        let d = (one - iz).ln() - (one + iz).ln();
        Self::new(-0.5 * d.im, 0.5 * d.re)
    }
    pub fn powi(self, k: i32) -> Self {
        let mut r = Self::real(1.0);
        for _ in 0..k {
            r = r * self;
        }
        r
    }
}

impl Add for C64 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}
impl Sub for C64 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
}
impl Mul for C64 {
    type Output = Self;
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl Div for C64 {
    type Output = Self;
    fn div(self, o: Self) -> Self {
        // Smith's algorithm (no overflow for large components).
        if o.re.abs() >= o.im.abs() {
            let r = o.im / o.re;
            let den = o.re + o.im * r;
            Self::new((self.re + self.im * r) / den, (self.im - self.re * r) / den)
        } else {
            let r = o.re / o.im;
            let den = o.re * r + o.im;
            Self::new((self.re * r + self.im) / den, (self.im * r - self.re) / den)
        }
    }
}
impl Neg for C64 {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.re, -self.im)
    }
}
impl Mul<C64> for f64 {
    type Output = C64;
    fn mul(self, o: C64) -> C64 {
        C64::new(self * o.re, self * o.im)
    }
}
impl Add<C64> for f64 {
    type Output = C64;
    fn add(self, o: C64) -> C64 {
        C64::new(self + o.re, o.im)
    }
}
impl Sub<C64> for f64 {
    type Output = C64;
    fn sub(self, o: C64) -> C64 {
        C64::new(self - o.re, -o.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn atan_of_imaginary_is_i_artanh() {
        let y = 0.7;
        let a = C64::new(0.0, y).atan();
        assert!(a.re.abs() < 1e-16);
        assert!((a.im - y.atanh()).abs() < 1e-15);
        let b = C64::new(0.3, 0.2);
        // tan(atan z) = z
        let w = b.atan();
        let (s, c) = (w.re.sin() * w.im.cosh(), w.re.cos() * w.im.cosh());
        let (si, ci) = (w.re.cos() * w.im.sinh(), -w.re.sin() * w.im.sinh());
        let t = C64::new(s, si) / C64::new(c, ci);
        assert!((t - b).abs() < 1e-15);
    }
}
