//! The `table` variant's rate functions: Table I of the paper exactly as printed (g1 … g5 without
//! their prefactors C, which live in [`crate::kinetic::rhs`]), evaluated robustly for every B ≥ 0
//! where the printed form is defined. The only change to the physics (the sign of g4) is applied by
//! the right-hand side, not here: [`TableShapes::printed`] returns the literal table.
//!
//! How the closed forms are made robust (`docs/kinetic-table-evaluation.md`):
//! - The printed arctangents tan⁻¹(B/l), tan⁻¹(B/l₁), cot⁻¹(B/l) are rewritten as
//!   π/2 − tan⁻¹(l/B), π/2 − tan⁻¹(l₁/B), tan⁻¹(l/B) ("far" form). In that form g1 … g4 are even
//!   in l = √(4−B²) and g1 is even in l₁ = √(1−B²), so the form is the analytic continuation past
//!   B = 1 and B = 2 (tan⁻¹(x/l)/l with imaginary l is an artanh form) and real there. It is
//!   evaluated in complex arithmetic, so no branch needs choosing by hand.
//! - Removable 0/0 points (g1 at B = 1, g1 … g4 at B = 2) are evaluated as the mean of the far
//!   form over a circle around B in the complex plane (mean-value property of analytic functions;
//!   the trapezoidal rule on the circle converges geometrically).
//! - Near B = 0 the functions are evaluated from their Taylor series, whose coefficients are
//!   computed once from the "near" form (the printed arctangents, analytic at B = 0) on a circle;
//!   coefficients that vanish identically (g1: B⁰, B¹; g3: B⁰ … B²; g5: B⁰) are set to zero so the
//!   small values keep full relative accuracy.
//! - g5 has a genuine pole (1 − B)^{−5/2} at B = 1 and is complex past it: it is undefined for
//!   B ≥ 1 ([`TableShapes::printed`] returns `None`).

use super::complex::C64;
use std::f64::consts::PI;

/// Taylor coefficients kept per function.
const TAYLOR_TERMS: usize = 40;
/// Circle points used for the Taylor coefficients at B = 0.
const TAYLOR_POINTS: usize = 64;
/// Radius of that circle (the near form is analytic for |B| < 1).
const TAYLOR_RADIUS: f64 = 0.5;
/// Below this B the Taylor series is used.
const TAYLOR_MAX_B: f64 = 0.25;
/// Window half-widths and circle radii around the removable points B = 1 (g1) and B = 2.
const WINDOW_1: f64 = 0.1;
const RADIUS_1: f64 = 0.3;
const WINDOW_2: f64 = 0.2;
const RADIUS_2: f64 = 0.4;
const CIRCLE_POINTS: usize = 64;

/// The five functions of Table I.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TableFn {
    G1,
    G2,
    G3,
    G4,
    G5,
}

impl TableFn {
    pub const ALL: [TableFn; 5] = [Self::G1, Self::G2, Self::G3, Self::G4, Self::G5];
    fn index(self) -> usize {
        self as usize
    }
    /// Orders of the Taylor coefficients at B = 0 that vanish identically.
    fn vanishing_orders(self) -> usize {
        match self {
            Self::G1 => 2,
            Self::G3 => 3,
            Self::G5 => 1,
            Self::G2 | Self::G4 => 0,
        }
    }
}

/// The printed Table I functions, prefactors C excluded, at complex B. `far` selects the
/// rewritten arctangents (analytic for Re B > 0 except the removable points), otherwise the
/// printed ones (analytic for |B| < 1).
fn printed_complex(b: C64, far: bool) -> [C64; 5] {
    printed_complex_with_l1(b, (1.0 - b * b).sqrt(), far)
}

/// As [`printed_complex`] with the branch of l₁ = √(1−B²) given explicitly.
fn printed_complex_with_l1(b: C64, l1: C64, far: bool) -> [C64; 5] {
    let one = C64::real(1.0);
    let b2 = b * b;
    let b4 = b2 * b2;
    let b6 = b4 * b2;
    let l = (4.0 - b2).sqrt();
    let half_pi = C64::real(PI / 2.0);
    // tan⁻¹(B/l), tan⁻¹(l/B), tan⁻¹(B/l₁), tan⁻¹(l₁/B)
    let (at_b_l, at_l_b, at_b_l1, at_l1_b) = if far {
        let a = (l / b).atan();
        let a1 = (l1 / b).atan();
        (half_pi - a, a, half_pi - a1, a1)
    } else {
        let a = (b / l).atan();
        let a1 = (b / l1).atan();
        (a, half_pi - a, a1, half_pi - a1)
    };
    let pi = C64::real(PI);
    let spi = PI.sqrt();
    let c = C64::real;

    // g1
    let a1 = -(b2 * l.powi(3));
    let a4 = a1;
    let a2 = l1 * l * b * (7.0 * b2 - c(4.0))
        + l1 * pi * (b2 - one) * (8.0 - 4.0 * l + b2 * (l - c(6.0)));
    let a3 = 4.0 * l1 * (4.0 - 7.0 * b2 + 3.0 * b4);
    let a5 = l1 * l * (b * (7.0 * b2 - c(4.0)) + pi * (4.0 - 5.0 * b2 + b4));
    let a6 = -(4.0 * l1 * (4.0 - 7.0 * b2 + 3.0 * b4));
    let g1 = (a1 * at_l1_b + a2 + a3 * at_b_l + a4 * at_l1_b + a5 + a6 * at_l_b)
        / (l1.powi(3) * l.powi(3));

    // g2
    let t1 = b * (8.0 - 5.0 * b2) * l + pi * (16.0 - 10.0 * b2 + 3.0 * b4);
    let t2 = -32.0 + 20.0 * b2 - 6.0 * b4;
    let l5 = l.powi(5);
    let g2 = (t1 + t2 * at_b_l) / l5;

    // g3 (cot⁻¹(B/l) = tan⁻¹(l/B))
    let poly = -32.0 + 28.0 * b2 + b4;
    let t3 = l * (2.0 * pi * (b2 - c(4.0)) * (b2 - c(4.0)) + b * poly);
    let t4 = -(4.0 * (32.0 - 20.0 * b2 + 9.0 * b4));
    let t5 =
        l * b * poly + 2.0 * pi * (b2 * (20.0 - 8.0 * l) + b4 * (l - c(9.0)) + 16.0 * (l - c(2.0)));
    let t6 = 4.0 * (32.0 - 20.0 * b2 + 9.0 * b4);
    let g3 = (t3 + t4 * at_l_b + t5 + t6 * at_b_l) / l5;

    // g4 (as printed)
    let q1 = 2.0 * b * l * (b2 - one) - pi * (4.0 - 2.0 * b2 + b4);
    let q2 = 2.0 * (4.0 - 2.0 * b2 + b4);
    let g4 = (q1 + q2 * at_b_l) / l5;

    // g5
    let p = (4.0 - 5.0 * b2 + b4) * (4.0 - 5.0 * b2 + b4);
    let q3 = 16.0 * spi * l * l1 * p;
    let q4 = -(spi
        * b
        * l
        * (pi * (b2 - c(4.0)) * (1.0 + 2.0 * b2)
            + 2.0 * b * l1 * (-8.0 - 54.0 * b2 + 33.0 * b4 + 2.0 * b6)));
    let q5 = 2.0 * spi * b * l5 * (1.0 + 2.0 * b2);
    let q6 = 16.0 * spi * b * l1.powi(5) * (4.0 + 5.0 * b2);
    let q7 = 8.0 * spi * l * l1 * p;
    let q8 = -(spi * b * l5 * (1.0 + 2.0 * b2));
    let q9 = spi * b * l1 * b * l * (8.0 + 54.0 * b2 - 33.0 * b4 - 2.0 * b6);
    let q10 = 8.0 * spi * b * l1 * (b2 - one) * (b2 - one) * (4.0 + 5.0 * b2);
    let g5 = (q4 + q5 * at_b_l1 + q6 * at_l_b) / q3 + (q8 * at_l1_b + q9 + q10 * at_l_b) / q7;

    [g1, g2, g3, g4, g5]
}

/// Mean of the far form of function `k` over a circle of radius `r` around real `b0`.
fn circle_mean(k: usize, b0: f64, r: f64) -> f64 {
    let mut s = 0.0;
    for j in 0..CIRCLE_POINTS {
        let th = 2.0 * PI * (j as f64 + 0.5) / CIRCLE_POINTS as f64;
        let z = C64::new(b0 + r * th.cos(), r * th.sin());
        s += printed_complex(z, true)[k].re;
    }
    s / CIRCLE_POINTS as f64
}

/// Below B = 1 the pole factor of g5 is split off: h(s) = s⁵·g5 with s = l₁ = √(1−B²) is
/// analytic in |s| < 1 (B = √(1−s²)), and the direct form loses ~eps/(1−B) to cancellation, so
/// for l₁ < [`G5_POLE_WINDOW`] g5 = (circle mean of h around s)/l₁⁵.
const G5_POLE_WINDOW: f64 = 0.15;
const G5_POLE_RADIUS: f64 = 0.35;

fn g5_near_pole(b: f64) -> f64 {
    let s0 = ((1.0 - b) * (1.0 + b)).sqrt();
    let mut acc = 0.0;
    for j in 0..CIRCLE_POINTS {
        let th = 2.0 * PI * (j as f64 + 0.5) / CIRCLE_POINTS as f64;
        let s = C64::new(s0 + G5_POLE_RADIUS * th.cos(), G5_POLE_RADIUS * th.sin());
        let bz = (1.0 - s * s).sqrt();
        acc += (printed_complex_with_l1(bz, s, true)[4] * s.powi(5)).re;
    }
    acc / CIRCLE_POINTS as f64 / s0.powi(5)
}

/// Table I functions g1 … g5 (prefactors excluded, g4 with its printed sign), with the Taylor
/// coefficients at B = 0 precomputed. Cheap to clone.
#[derive(Clone, Debug)]
pub struct TableShapes {
    taylor: [[f64; TAYLOR_TERMS]; 5],
}

impl Default for TableShapes {
    fn default() -> Self {
        Self::new()
    }
}

impl TableShapes {
    pub fn new() -> Self {
        let mut taylor = [[0.0; TAYLOR_TERMS]; 5];
        let values: Vec<[C64; 5]> = (0..TAYLOR_POINTS)
            .map(|j| {
                let th = 2.0 * PI * (j as f64 + 0.5) / TAYLOR_POINTS as f64;
                printed_complex(
                    C64::new(TAYLOR_RADIUS * th.cos(), TAYLOR_RADIUS * th.sin()),
                    false,
                )
            })
            .collect();
        for f in TableFn::ALL {
            let k = f.index();
            for (order, coeff) in taylor[k].iter_mut().enumerate() {
                if order < f.vanishing_orders() {
                    continue;
                }
                let mut s = 0.0;
                for (j, v) in values.iter().enumerate() {
                    let th = 2.0 * PI * (j as f64 + 0.5) / TAYLOR_POINTS as f64;
                    let ang = -(order as f64) * th;
                    // Re(v e^{iang}); the functions are real on the real axis.
                    s += v[k].re * ang.cos() - v[k].im * ang.sin();
                }
                *coeff = s / (TAYLOR_POINTS as f64 * TAYLOR_RADIUS.powi(order as i32));
            }
        }
        Self { taylor }
    }

    /// All five printed functions at B (as [`Self::printed`], sharing one evaluation of the
    /// closed form where no special treatment is needed).
    pub fn printed_all(&self, b: f64) -> [Option<f64>; 5] {
        // WINDOW_1 around B = 1 also covers g5's pole window (l₁ < 0.15 ⇔ B > 0.9887).
        let special = b < TAYLOR_MAX_B || (b - 1.0).abs() < WINDOW_1 || (b - 2.0).abs() < WINDOW_2;
        if special || !b.is_finite() {
            return TableFn::ALL.map(|f| self.printed(f, b));
        }
        let v = printed_complex(C64::real(b), true);
        TableFn::ALL.map(|f| {
            if f == TableFn::G5 && b >= 1.0 {
                None
            } else {
                let x = v[f.index()].re;
                x.is_finite().then_some(x)
            }
        })
    }

    /// The printed function `f` at B ≥ 0 (g4 with the printed, wrong, sign). `None` where the
    /// printed form is undefined: g5 for B ≥ 1, and B < 0 or non-finite B for all.
    pub fn printed(&self, f: TableFn, b: f64) -> Option<f64> {
        if !b.is_finite() || b < 0.0 {
            return None;
        }
        let k = f.index();
        if f == TableFn::G5 && b >= 1.0 {
            return None;
        }
        let v = if b < TAYLOR_MAX_B {
            self.taylor[k].iter().rev().fold(0.0, |acc, c| acc * b + c)
        } else if f == TableFn::G5 && (1.0 - b) * (1.0 + b) < G5_POLE_WINDOW * G5_POLE_WINDOW {
            g5_near_pole(b)
        } else if f == TableFn::G1 && (b - 1.0).abs() < WINDOW_1 {
            circle_mean(k, b, RADIUS_1)
        } else if f != TableFn::G5 && (b - 2.0).abs() < WINDOW_2 {
            circle_mean(k, b, RADIUS_2)
        } else {
            printed_complex(C64::real(b), true)[k].re
        };
        v.is_finite().then_some(v)
    }
}
