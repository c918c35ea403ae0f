//! The `table` variant's rate functions: Table I of the paper exactly as printed (g1 … g5 without
//! their prefactors C, which live in [`crate::kinetic::rhs`]), for every B ≥ 0 where the printed
//! form is defined. The only change to the physics (the sign of g4) is applied by the right-hand
//! side, not here: [`TableShapes::printed`] returns the literal table.
//!
//! Two evaluations (`docs/kinetic-table-evaluation.md`):
//! - the **reference** ([`TableShapes::reference`]): the closed form made robust. The printed
//!   arctangents tan⁻¹(B/l), tan⁻¹(B/l₁), cot⁻¹(B/l) are rewritten as π/2 − tan⁻¹(l/B),
//!   π/2 − tan⁻¹(l₁/B), tan⁻¹(l/B) ("far" form). In that form g1 … g4 are even in l = √(4−B²)
//!   and g1 is even in l₁ = √(1−B²), so the form is the analytic continuation past B = 1 and
//!   B = 2 (tan⁻¹(x/l)/l with imaginary l is an artanh form) and real there; it is evaluated in
//!   complex arithmetic, so no branch needs choosing by hand. Near the removable 0/0 points and
//!   near B = 0 it uses series or circle means of the far/near form computed in the complex plane
//!   (mean-value property; the trapezoidal rule on a circle converges geometrically): the Taylor
//!   series at B = 0 (identically vanishing leading coefficients set to zero: g1 B⁰, B¹; g3
//!   B⁰ … B²; g5 B⁰), the series of g1 at B = 1, circle means at B = 2, and the series of
//!   h(s) = s⁵·g5 in s = l₁ next to g5's pole;
//! - the **tables** ([`TableShapes::printed`], [`TableShapes::printed_all`], what the RHS uses):
//!   Chebyshev panels built once per process from the reference (see [`Tables`]), ≈ 0.1 µs for all
//!   five, smooth to round-off.
//!
//! g5 has a genuine pole (1 − B)^{−5/2} at B = 1 and is complex past it: it is undefined for
//! B ≥ 1 (`None`).

use super::complex::C64;
use super::tables::{LogTable, LogTableSet};
use std::f64::consts::PI;
use std::sync::LazyLock;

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

/// The first N Taylor coefficients at `centre` of a function analytic in a disc wider than
/// `radius` and real on the real axis, from its values at `points` points of the circle of that
/// radius (trapezoidal rule: geometric convergence; the error of c_k is ~eps·max|f|/radius^k).
fn series_coefficients<const N: usize>(
    centre: f64,
    radius: f64,
    points: usize,
    f: impl Fn(C64) -> C64,
) -> [f64; N] {
    let angle = |j: usize| 2.0 * PI * (j as f64 + 0.5) / points as f64;
    let values: Vec<C64> = (0..points)
        .map(|j| {
            f(C64::new(
                centre + radius * angle(j).cos(),
                radius * angle(j).sin(),
            ))
        })
        .collect();
    let mut c = [0.0; N];
    for (order, coeff) in c.iter_mut().enumerate() {
        let mut sum = 0.0;
        for (j, v) in values.iter().enumerate() {
            // Re(v e^{−i·order·θ})
            let ang = -(order as f64) * angle(j);
            sum += v.re * ang.cos() - v.im * ang.sin();
        }
        *coeff = sum / (points as f64 * radius.powi(order as i32));
    }
    c
}

/// g5 near its pole. The printed g5 depends on l₁ = √(1−B²) through l₁ itself, not only
/// through l₁², and its denominators q3, q7 contain l₁·P = l₁⁵·l⁴, so g5 = h(s)/s⁵ with s = l₁
/// and h analytic in |s| < 1 (B = √(1−s²); B = 0 is at s = ±1). The Taylor series of h,
/// h = π/4 − 0.98175 s² + 0.26180 s⁴ − 0.02413 s⁵ + …, has no s¹, s³ terms (computed: 3e-16,
/// 2e-16, round-off of the 0.785), so g5 = A(B)·(1−B²)^{−5/2} + R(B) with A = h_even (A(1) = π/4)
/// and R = h_odd/s⁵ analytic at B = 1: the pole is (1−B)^{−5/2} as docs/kinetic-g5-pole.md says,
/// but (1−B)^{5/2}·g5 = A/(1+B)^{5/2} + (1−B)^{5/2}·R still has a branch point at B = 1, so it is
/// tabulated in s (near the pole) or in ln(1−B) (farther), never in B. The series' coefficients
/// come once from the far form on the circle |s| = [`H_RADIUS`], where the far form is far from its
/// 0/0 at s = 0 (next to the pole the direct form loses ~eps/(1 − B)).
const H_TERMS: usize = 96;
const H_POINTS: usize = 192;
const H_RADIUS: f64 = 0.75;
/// The reference evaluation uses the series of h for s < this (B > 0.8).
const H_REFERENCE_MAX_S: f64 = 0.6;

/// h(s) = s⁵·g5(√(1−s²)) at complex s (far form, l₁ = s).
fn g5_times_l1_pow5(s: C64) -> C64 {
    let bz = (1.0 - s * s).sqrt();
    printed_complex_with_l1(bz, s, true)[TableFn::G5.index()] * s.powi(5)
}

fn h_series_coefficients() -> [f64; H_TERMS] {
    series_coefficients(0.0, H_RADIUS, H_POINTS, g5_times_l1_pow5)
}

/// Horner sum of the first `terms` coefficients at x.
fn horner(c: &[f64], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, c| acc * x + c)
}

/// s = l₁ = √(1−B²) for 0 ≤ B < 1, computed without cancellation: 1 − B is exact for B ≥ ½.
fn l1_of(b: f64) -> f64 {
    ((1.0 - b) * (1.0 + b)).sqrt()
}

/// The tables (`docs/kinetic-table-evaluation.md`). Universal (no parameters),
/// built once per process from the reference evaluation, never changed.
///
/// - B < [`TAYLOR_MAX_B`]: the Taylor series at B = 0 (all five);
/// - g1 … g4 on [`TAYLOR_MAX_B`, [`MID_MAX_B`]]: Chebyshev panels in ln B (`LogTable`, a factor 4
///   per panel: [¼, 1], [1, 4], [4, 16]); they are analytic in B off B = 0 (the points B = 1, 2
///   are removable), so the panels converge to round-off; beyond: the far form directly;
/// - g5 for w = 1 − B ∈ [[`G5_W_LO`], ¾]: (1−B)^{5/2}·g5 on Chebyshev panels in ln w (a factor 2
///   each; its nearest singularities are w = 0 and w = 2, B = −1); closer to the pole
///   (s < 0.3045): the series of h.
struct Tables {
    series: Series,
    /// g1 … g4, evaluated together.
    mid: LogTableSet<4>,
    g5_w: LogTable,
}

/// The series the reference evaluation uses: at B = 0 (all five), h(s) (g5 near its pole), and
/// g1 at its removable point B = 1.
struct Series {
    taylor: [[f64; TAYLOR_TERMS]; 5],
    h: [f64; H_TERMS],
    g1_at_1: [f64; G1_TERMS],
}

/// g1 around B = 1: Taylor series in B − 1 from the far form on the circle |B − 1| = 0.6
/// (128 points; the circle keeps 0.4 from B = 0, g1's singularity, and from the removable
/// B = 2), used for |B − 1| < 0.35. The circle mean of the far form at |B − 1| = 0.3 it replaces
/// left the far form itself in use from |B − 1| = 0.1 on, where it loses ~eps/|B − 1|³.
const G1_TERMS: usize = 64;
const G1_POINTS: usize = 128;
const G1_RADIUS: f64 = 0.6;
const G1_SERIES_WINDOW: f64 = 0.35;

fn g1_series_at_1() -> [f64; G1_TERMS] {
    series_coefficients(1.0, G1_RADIUS, G1_POINTS, |b| {
        printed_complex(b, true)[TableFn::G1.index()]
    })
}

/// Upper end of the ln-B panels of g1 … g4 (three panels from ¼; a little less than 16 so that
/// rounding cannot ask for a fourth).
const MID_MAX_B: f64 = 15.99;
/// Lower end of g5's panels in ln w: 0.76/16, four panels of a factor 2 up to w = 0.76 (B = 0.24;
/// built with the upper end ¾ so that rounding cannot ask for a fifth, whose nodes would reach
/// B < 0). Below it (B > 0.9525, s < 0.3045) the series of h is used, whose first
/// [`H_FAST_TERMS`] terms are exact to round-off there (0.3045^48 ≈ 1e-25).
const G5_W_LO: f64 = 0.76 / 16.0;
const H_FAST_TERMS: usize = 48;

static TABLES: LazyLock<Tables> = LazyLock::new(Tables::build);

/// Taylor coefficients at B = 0 from the near form (analytic for |B| < 1); those that vanish
/// identically are set to 0 exactly.
fn taylor_coefficients() -> [[f64; TAYLOR_TERMS]; 5] {
    TableFn::ALL.map(|f| {
        let mut c: [f64; TAYLOR_TERMS] =
            series_coefficients(0.0, TAYLOR_RADIUS, TAYLOR_POINTS, |b| {
                printed_complex(b, false)[f.index()]
            });
        c[..f.vanishing_orders()].fill(0.0);
        c
    })
}

impl Tables {
    fn build() -> Self {
        let series = Series {
            taylor: taylor_coefficients(),
            h: h_series_coefficients(),
            g1_at_1: g1_series_at_1(),
        };
        let reference = |f: TableFn, b: f64| reference_value(&series, f, b);
        let mid = [TableFn::G1, TableFn::G2, TableFn::G3, TableFn::G4]
            .map(|f| LogTable::build(TAYLOR_MAX_B, MID_MAX_B, |b| reference(f, b)));
        let mid = LogTableSet::new(mid.each_ref()).expect("the same range, the same panels");
        // Panels in x = w² (ln x = 2 ln w): a factor 2 in w per panel, four panels.
        let g5_w = LogTable::build(G5_W_LO * G5_W_LO, 0.75 * 0.75, |x| {
            let w = x.sqrt();
            w * w * w.sqrt() * reference(TableFn::G5, 1.0 - w)
        });
        Self { series, mid, g5_w }
    }

    /// g5 for TAYLOR_MAX_B ≤ B < 1 from the tables.
    #[inline]
    fn g5(&self, b: f64) -> f64 {
        let w = 1.0 - b;
        if w >= G5_W_LO {
            // w ≤ ¾: always inside the panels.
            self.g5_w.eval_ln(2.0 * w.ln()).unwrap_or(f64::NAN) / (w * w * w.sqrt())
        } else {
            let s = l1_of(b);
            horner(&self.series.h[..H_FAST_TERMS], s) / s.powi(5)
        }
    }
}

/// The reference evaluation (the robust closed form, slow): Taylor series at B = 0, circle means
/// at the removable points, the series of h near the g5 pole, the far form elsewhere. NaN where
/// undefined.
fn reference_value(series: &Series, f: TableFn, b: f64) -> f64 {
    let Series { taylor, h, g1_at_1 } = series;
    let k = f.index();
    if b < TAYLOR_MAX_B {
        horner(&taylor[k], b)
    } else if f == TableFn::G1 && (b - 1.0).abs() < G1_SERIES_WINDOW {
        horner(g1_at_1, b - 1.0)
    } else if f == TableFn::G5 {
        if b >= 1.0 {
            return f64::NAN;
        }
        let s = l1_of(b);
        if s < H_REFERENCE_MAX_S {
            horner(h, s) / s.powi(5)
        } else {
            printed_complex(C64::real(b), true)[k].re
        }
    } else if f == TableFn::G1 && (b - 1.0).abs() < WINDOW_1 {
        circle_mean(k, b, RADIUS_1)
    } else if (b - 2.0).abs() < WINDOW_2 {
        circle_mean(k, b, RADIUS_2)
    } else {
        printed_complex(C64::real(b), true)[k].re
    }
}

/// Table I functions g1 … g5 (prefactors excluded, g4 with its printed sign). A handle on the
/// process-wide tables (built on first use); free to clone.
#[derive(Clone, Copy, Debug, Default)]
pub struct TableShapes;

impl TableShapes {
    pub fn new() -> Self {
        Self
    }

    /// All five printed functions at B from the tables (`None` where undefined, as
    /// [`Self::printed`]).
    pub fn printed_all(&self, b: f64) -> [Option<f64>; 5] {
        if !b.is_finite() || b < 0.0 {
            return [None; 5];
        }
        let t = &*TABLES;
        let mut v = [f64::NAN; 5];
        if b < TAYLOR_MAX_B {
            for (v, c) in v.iter_mut().zip(&t.series.taylor) {
                *v = horner(c, b);
            }
        } else {
            let ln_b = b.ln();
            let mid = t.mid.eval_ln(ln_b);
            if let [Some(g1), Some(g2), Some(g3), Some(g4)] = mid {
                v[..4].copy_from_slice(&[g1, g2, g3, g4]);
            } else {
                // Beyond the panels (B > 16): no special point, the far form directly.
                let direct = printed_complex(C64::real(b), true);
                for (v, d) in v.iter_mut().zip(&direct).take(4) {
                    *v = d.re;
                }
            }
            v[4] = if b < 1.0 { t.g5(b) } else { f64::NAN };
        }
        v.map(|x| x.is_finite().then_some(x))
    }

    /// The printed function `f` at B ≥ 0 from the tables (g4 with the printed, wrong, sign).
    /// `None` where the printed form is undefined: g5 for B ≥ 1, and B < 0 or non-finite B for
    /// all.
    pub fn printed(&self, f: TableFn, b: f64) -> Option<f64> {
        self.printed_all(b)[f.index()]
    }

    /// The same function from the reference evaluation the tables are built from (circle
    /// means, series; tens of µs per call near B = 1 and 2). For tests and measurements.
    pub fn reference(&self, f: TableFn, b: f64) -> Option<f64> {
        if !b.is_finite() || b < 0.0 {
            return None;
        }
        let t = &*TABLES;
        let v = reference_value(&t.series, f, b);
        v.is_finite().then_some(v)
    }
}
