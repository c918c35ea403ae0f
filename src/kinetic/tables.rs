//! Interpolation tables that make the `integrals` right-hand side cheap: Chebyshev
//! interpolants on panels of x = ln B (each panel spans a factor 4 in B, 24 nodes). The rate
//! functions are analytic in B off the negative real axis, i.e. in the strip |Im x| < π/2 or
//! wider, which makes such panels converge to ~1e-16 (docs/kinetic-rhs-tables.md). Outside the
//! tabulated range the callers fall back to the direct quadratures, except between B = 0 and the
//! lowest panel, where a two-term power law in B continues each table (`SmallB`: the start of a
//! run from neutral monomers, B ∝ t, lives there, and the direct quadratures cost 0.3–11 µs per
//! call against 0.02 µs for a panel).
//!
//! [`LogTable`] is built eagerly from a closure; [`LazyLogDeltaGrid`] (two variables, for
//! process-wide `static`s of universal functions) computes each cell on first use.

use std::f64::consts::PI;
use std::sync::{LazyLock, OnceLock};

/// Chebyshev nodes per panel in ln B.
pub(crate) const NODES: usize = 24;
/// Panel width in ln B (a factor 4).
const WIDTH: f64 = std::f64::consts::LN_2 * 2.0;

fn cheb_nodes(n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| (PI * (k as f64 + 0.5) / n as f64).cos())
        .collect()
}

/// cos(πj(k + ½)/n) of the Chebyshev transform.
fn transform_cos(j: usize, k: usize, n: usize) -> f64 {
    (PI * j as f64 * (k as f64 + 0.5) / n as f64).cos()
}

/// [`transform_cos`] for n = [`NODES`] (= [`DELTA_NODES`]), row-major in j: computed once (a
/// constant of the program), it saves a cosine per node and coefficient in every table built.
static TRANSFORM_COS: LazyLock<Vec<f64>> = LazyLock::new(|| {
    (0..NODES * NODES)
        .map(|i| transform_cos(i / NODES, i % NODES, NODES))
        .collect()
});

/// Chebyshev coefficients from values at `cheb_nodes(n)`.
fn cheb_coeffs(vals: &[f64]) -> Vec<f64> {
    let n = vals.len();
    let matrix = (n == NODES).then(|| &*TRANSFORM_COS);
    (0..n)
        .map(|j| {
            let s: f64 = vals
                .iter()
                .enumerate()
                .map(|(k, v)| v * matrix.map_or_else(|| transform_cos(j, k, n), |m| m[j * n + k]))
                .sum();
            if j == 0 {
                s / n as f64
            } else {
                2.0 * s / n as f64
            }
        })
        .collect()
}

#[inline]
fn chebyshev_basis<const M: usize>(t: f64) -> [f64; M] {
    let mut tk = [0.0; M];
    tk[0] = 1.0;
    if M > 1 {
        tk[1] = t;
    }
    for k in 2..M {
        tk[k] = 2.0 * t * tk[k - 1] - tk[k - 2];
    }
    tk
}

/// ln B for B > 0, NaN otherwise (which no panel accepts).
#[inline]
pub(crate) fn ln_or_nan(b: f64) -> f64 {
    if b > 0.0 {
        b.ln()
    } else {
        f64::NAN
    }
}

/// f(B) ≈ B^k (g0 + g1 B) for 0 < B < b_lo: the rate functions are analytic at B = 0 up to a
/// whole power of B (the aggregation averages vanish as B² or B³, the others tend to a limit),
/// so g = f/B^k is smooth there and its chord through b_lo/4 and b_lo continues it with an error
/// of order g''·b_lo² (≈ 1e-12 relative at b_lo = 1e-6; tests/kinetic_rhs.rs measures it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SmallB {
    power: i32,
    g0: f64,
    g1: f64,
}

/// Largest distance of the measured small-B exponent from a whole number for which a table is
/// continued below its range (else the callers use the direct quadratures there).
const POWER_TOLERANCE: f64 = 1e-3;

impl SmallB {
    /// The continuation of f below `b_lo` from f at b_lo/4 and b_lo; `None` when f does not
    /// behave as a whole power of B there (or is zero).
    fn fit(b_lo: f64, f: impl Fn(f64) -> f64) -> Option<Self> {
        let (b_a, b_b) = (0.25 * b_lo, b_lo);
        let (f_a, f_b) = (f(b_a), f(b_b));
        let exponent = (f_b / f_a).ln() / (b_b / b_a).ln();
        let power = exponent.round();
        // NaN (f = 0, or f changing sign) is not close to anything.
        let close = (exponent - power).abs() < POWER_TOLERANCE;
        if !close || !(0.0..=8.0).contains(&power) {
            return None;
        }
        let power = power as i32;
        let (g_a, g_b) = (f_a / b_a.powi(power), f_b / b_b.powi(power));
        let g1 = (g_b - g_a) / (b_b - b_a);
        Some(Self {
            power,
            g0: g_a - g1 * b_a,
            g1,
        })
    }

    #[inline]
    fn eval(&self, b: f64) -> f64 {
        b.powi(self.power) * (self.g0 + self.g1 * b)
    }
}

/// f(B) on [b_lo, b_hi] (rounded out to whole panels), continued to 0 < B < b_lo by [`SmallB`]
/// where f allows it.
#[derive(Clone, Debug)]
pub(crate) struct LogTable {
    x_lo: f64,
    panels: usize,
    coeffs: Vec<[f64; NODES]>,
    small: Option<SmallB>,
}

impl LogTable {
    pub fn build(b_lo: f64, b_hi: f64, f: impl Fn(f64) -> f64) -> Self {
        let small = SmallB::fit(b_lo, &f);
        let x_lo = b_lo.ln();
        let panels = ((b_hi.ln() - x_lo) / WIDTH).ceil().max(1.0) as usize;
        let nodes = cheb_nodes(NODES);
        let coeffs = (0..panels)
            .map(|p| {
                let a = x_lo + p as f64 * WIDTH;
                let vals: Vec<f64> = nodes
                    .iter()
                    .map(|t| f((a + 0.5 * WIDTH * (1.0 + t)).exp()))
                    .collect();
                let c = cheb_coeffs(&vals);
                let mut out = [0.0; NODES];
                out.copy_from_slice(&c);
                out
            })
            .collect();
        Self {
            x_lo,
            panels,
            coeffs,
            small,
        }
    }

    /// Panel index and local coordinate t ∈ [−1, 1] of B, if tabulated.
    #[inline]
    fn locate(x_lo: f64, panels: usize, ln_b: f64) -> Option<(usize, f64)> {
        let u = (ln_b - x_lo) / WIDTH;
        if u.is_nan() || u < 0.0 || u > panels as f64 {
            return None;
        }
        let p = (u as usize).min(panels - 1);
        Some((p, 2.0 * (u - p as f64) - 1.0))
    }

    #[inline]
    pub fn eval(&self, b: f64) -> Option<f64> {
        self.eval_ln(ln_or_nan(b))
    }

    /// As [`Self::eval`] with ln B given (shared by several tables at one B).
    #[inline]
    pub fn eval_ln(&self, ln_b: f64) -> Option<f64> {
        if ln_b < self.x_lo {
            return self.small.map(|s| s.eval(ln_b.exp()));
        }
        let (p, t) = Self::locate(self.x_lo, self.panels, ln_b)?;
        let c = &self.coeffs[p];
        let (mut b1, mut b2) = (0.0, 0.0);
        for cj in c.iter().skip(1).rev() {
            let b0 = 2.0 * t * b1 - b2 + cj;
            b2 = b1;
            b1 = b0;
        }
        Some(t * b1 - b2 + c[0])
    }
}

/// K tables of one panel layout (same range in B) evaluated together at one B: one panel
/// search, and the K Clenshaw recurrences in lock-step (independent, so they overlap instead of
/// waiting on each other; same operations per table, so the values equal [`LogTable::eval_ln`]'s
/// bit for bit).
#[derive(Clone, Debug)]
pub(crate) struct LogTableSet<const K: usize> {
    x_lo: f64,
    panels: usize,
    /// coeffs[p][j][l]: coefficient j of panel p of table l.
    coeffs: Vec<[[f64; K]; NODES]>,
    small: [Option<SmallB>; K],
}

impl<const K: usize> LogTableSet<K> {
    /// The tables together; `None` unless all have the same panels.
    pub fn new(tables: [&LogTable; K]) -> Option<Self> {
        let first = tables.first()?;
        if tables
            .iter()
            .any(|t| t.x_lo != first.x_lo || t.panels != first.panels)
        {
            return None;
        }
        let coeffs = (0..first.panels)
            .map(|p| std::array::from_fn(|j| std::array::from_fn(|l| tables[l].coeffs[p][j])))
            .collect();
        Some(Self {
            x_lo: first.x_lo,
            panels: first.panels,
            coeffs,
            small: tables.map(|t| t.small),
        })
    }

    /// [`LogTable::eval_ln`] of each table.
    #[inline]
    pub fn eval_ln(&self, ln_b: f64) -> [Option<f64>; K] {
        if ln_b < self.x_lo {
            let b = ln_b.exp();
            return self.small.map(|s| s.map(|s| s.eval(b)));
        }
        let Some((p, t)) = LogTable::locate(self.x_lo, self.panels, ln_b) else {
            return [None; K];
        };
        let c = &self.coeffs[p];
        let (mut b1, mut b2) = ([0.0; K], [0.0; K]);
        for cj in c.iter().skip(1).rev() {
            for l in 0..K {
                let b0 = 2.0 * t * b1[l] - b2[l] + cj[l];
                b2[l] = b1[l];
                b1[l] = b0;
            }
        }
        std::array::from_fn(|l| Some(t * b1[l] - b2[l] + c[0][l]))
    }
}

/// Chebyshev nodes in δ of the two-dimensional table.
pub(crate) const DELTA_NODES: usize = 24;
// The transform's cosine table serves both directions.
const _: () = assert!(DELTA_NODES == NODES);

/// Coefficients of one (ln-B panel, δ panel) cell: `c[i][j]` of T_i(t_B) T_j(t_δ), of which
/// only `c[i][..len[i]]` for i < `rows` enter an evaluation: the tail (the smallest
/// coefficients, at the quadrature's noise level) is dropped while the sum of the dropped |c_ij|
/// stays ≤ budget·max|c_ij| ([`TRUNCATION`] unless the grid sets its own) — a bound on the
/// change of the value (|T_k| ≤ 1), below
/// the table's ~3e-14 accuracy against the direct quadrature. An evaluation then costs a third
/// of the full double sum (the coefficients fall off as a product of the B- and δ-decays).
struct Cell {
    c: [[f64; DELTA_NODES]; NODES],
    rows: usize,
    len: [usize; NODES],
}

/// Largest sum of dropped coefficients of a [`Cell`], relative to its largest coefficient
/// (measured on D_T: 1e-15 keeps 84 % of the coefficients, 1e-14 34 % for a largest change of
/// 3.8e-15 relative, 3e-14 27 % for 2e-14; the unit test below).
const TRUNCATION: f64 = 1e-14;

impl Cell {
    fn truncated(c: [[f64; DELTA_NODES]; NODES], budget: f64) -> Self {
        let scale = c.iter().flatten().fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut by_size: Vec<(f64, usize, usize)> = (0..NODES)
            .flat_map(|i| (0..DELTA_NODES).map(move |j| (i, j)))
            .map(|(i, j)| (c[i][j].abs(), i, j))
            .collect();
        by_size.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut dropped = 0.0;
        let mut len = [0; NODES];
        for &(size, i, j) in &by_size {
            dropped += size;
            if dropped > budget * scale {
                len[i] = len[i].max(j + 1);
            }
        }
        // Kept coefficients inside a row's prefix only make the value more exact.
        let rows = len.iter().rposition(|&l| l > 0).map_or(0, |i| i + 1);
        Self { c, rows, len }
    }

    /// Σ_i T_i(t_B) Σ_j c_ij T_j(t_δ) over the kept coefficients, `kb` = T_i(t_B), `kd` = T_j(t_δ).
    #[inline]
    fn eval(&self, kb: &[f64; NODES], kd: &[f64; DELTA_NODES]) -> f64 {
        // Contract along δ per row (the rows are short where the B-coefficients are small).
        let mut sum = 0.0;
        for ((row, &len), kb_i) in self.c.iter().zip(&self.len).zip(kb).take(self.rows) {
            let r: f64 = row[..len].iter().zip(kd).map(|(c, t)| c * t).sum();
            sum += r * kb_i;
        }
        sum
    }

    /// Σ_i (−1)^i c_ij: the row of the cell's low-B edge (t_B = −1), all coefficients.
    fn low_edge(&self) -> [f64; DELTA_NODES] {
        let mut out = [0.0; DELTA_NODES];
        for (i, row) in self.c.iter().enumerate() {
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            for (o, c) in out.iter_mut().zip(row) {
                *o += sign * c;
            }
        }
        out
    }
}

/// f(B, δ) on [b_lo, b_hi] × [δ_0, δ_K] for a universal f (no parameters; δ is any second
/// variable: δ_th for D_T, η for Q₂ and Q₁): ln-B panels as
/// [`LogTable`] times the δ panels [δ_k, δ_{k+1}] of `delta_edges`, plus the row B = 0 (one
/// δ interpolant per δ panel). Each cell is computed on first use and never changed; its values
/// depend only on its position, so the grid is a lazily evaluated constant (the same whichever
/// instance or thread asks first), meant to live in a `static`.
pub(crate) struct LazyLogDeltaGrid {
    x_lo: f64,
    panels: usize,
    delta_edges: &'static [f64],
    /// `f(B, δs, out)` fills out[j] = f(B, δs[j]) for all δ nodes at once.
    f: fn(f64, &[f64], &mut [f64]),
    /// The cells' truncation budget (see [`Cell`]).
    truncation: f64,
    /// Cell of B panel p, δ panel k at k·panels + p.
    cells: Vec<OnceLock<Box<Cell>>>,
    /// f(0, δ) per δ panel.
    zero: Vec<OnceLock<[f64; DELTA_NODES]>>,
    /// f(b_lo, δ) per δ panel (the low edge of its first cell), for the small-B continuation.
    low_edge: Vec<OnceLock<[f64; DELTA_NODES]>>,
}

/// Shows the layout only: which cells are ready depends on what the process has evaluated, and
/// an instance's `Debug` output must not depend on other instances.
impl std::fmt::Debug for LazyLogDeltaGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LazyLogDeltaGrid")
            .field("x_lo", &self.x_lo)
            .field("panels", &self.panels)
            .field("delta_edges", &self.delta_edges)
            .finish_non_exhaustive()
    }
}

impl LazyLogDeltaGrid {
    /// An empty grid (nothing computed yet).
    pub fn new(
        b_lo: f64,
        b_hi: f64,
        delta_edges: &'static [f64],
        f: fn(f64, &[f64], &mut [f64]),
    ) -> Self {
        Self::with_truncation(b_lo, b_hi, delta_edges, f, TRUNCATION)
    }

    /// [`Self::new`] whose cells drop coefficients up to `truncation` times their largest (for
    /// a function that enters the result as a small correction, see rhs.rs).
    pub fn with_truncation(
        b_lo: f64,
        b_hi: f64,
        delta_edges: &'static [f64],
        f: fn(f64, &[f64], &mut [f64]),
        truncation: f64,
    ) -> Self {
        let x_lo = b_lo.ln();
        let panels = ((b_hi.ln() - x_lo) / WIDTH).ceil().max(1.0) as usize;
        let dp = delta_edges.len().saturating_sub(1);
        Self {
            x_lo,
            panels,
            delta_edges,
            f,
            truncation,
            cells: (0..panels * dp).map(|_| OnceLock::new()).collect(),
            zero: (0..dp).map(|_| OnceLock::new()).collect(),
            low_edge: (0..dp).map(|_| OnceLock::new()).collect(),
        }
    }

    /// δ nodes of δ panel k.
    fn delta_nodes(&self, k: usize) -> Vec<f64> {
        let (lo, hi) = (self.delta_edges[k], self.delta_edges[k + 1]);
        cheb_nodes(DELTA_NODES)
            .iter()
            .map(|td| lo + 0.5 * (hi - lo) * (1.0 + td))
            .collect()
    }

    fn build_cell(&self, p: usize, k: usize) -> Box<Cell> {
        let a = self.x_lo + p as f64 * WIDTH;
        let deltas = self.delta_nodes(k);
        // values[i][j] at B node i, δ node j
        let vals: Vec<Vec<f64>> = cheb_nodes(NODES)
            .iter()
            .map(|tb| {
                let b = (a + 0.5 * WIDTH * (1.0 + tb)).exp();
                let mut row = vec![0.0; DELTA_NODES];
                (self.f)(b, &deltas, &mut row);
                row
            })
            .collect();
        // Transform along δ, then along B.
        let along_d: Vec<Vec<f64>> = vals.iter().map(|row| cheb_coeffs(row)).collect();
        let mut out = [[0.0; DELTA_NODES]; NODES];
        for j in 0..DELTA_NODES {
            let col: Vec<f64> = along_d.iter().map(|r| r[j]).collect();
            let c = cheb_coeffs(&col);
            for i in 0..NODES {
                out[i][j] = c[i];
            }
        }
        Box::new(Cell::truncated(out, self.truncation))
    }

    fn cell(&self, p: usize, k: usize) -> &Cell {
        self.cells[k * self.panels + p].get_or_init(|| self.build_cell(p, k))
    }

    fn build_zero(&self, k: usize) -> [f64; DELTA_NODES] {
        let mut row = [0.0; DELTA_NODES];
        (self.f)(0.0, &self.delta_nodes(k), &mut row);
        let mut out = [0.0; DELTA_NODES];
        out.copy_from_slice(&cheb_coeffs(&row));
        out
    }

    /// The 1-D table in ln B of f(·, δ) for one δ: the cells of δ's panel (computed first if
    /// no one has yet) contracted with the δ basis. Same values as [`Self::eval`] up to
    /// rounding, at the cost of a [`LogTable`] evaluation; `None` if δ is not tabulated.
    pub fn slice(&self, delta: f64) -> Option<LogTable> {
        let (k, td) = self.locate_delta(delta)?;
        let kd = chebyshev_basis::<DELTA_NODES>(td);
        let coeffs = (0..self.panels)
            .map(|p| {
                let c = &self.cell(p, k).c;
                let mut out = [0.0; NODES];
                for (o, row) in out.iter_mut().zip(c.iter()) {
                    *o = row.iter().zip(&kd).map(|(c, t)| c * t).sum();
                }
                out
            })
            .collect();
        let b_lo = self.x_lo.exp();
        let small = self.small_b(k, &kd, b_lo);
        Some(LogTable {
            x_lo: self.x_lo,
            panels: self.panels,
            coeffs,
            small: Some(small),
        })
    }

    /// The continuation below b_lo at one δ (basis `kd` in δ panel k): the chord from f(0, δ)
    /// (the B = 0 row) to f(b_lo, δ) (every universal f of these grids tends to a limit at
    /// B = 0 with a linear first correction; tests/kinetic_rhs.rs measures the chord's error).
    fn small_b(&self, k: usize, kd: &[f64; DELTA_NODES], b_lo: f64) -> SmallB {
        let zero = self.zero[k].get_or_init(|| self.build_zero(k));
        let g0: f64 = zero.iter().zip(kd).map(|(c, t)| c * t).sum();
        let edge = self.low_edge[k].get_or_init(|| self.cell(0, k).low_edge());
        let at_lo: f64 = edge.iter().zip(kd).map(|(c, t)| c * t).sum();
        SmallB {
            power: 0,
            g0,
            g1: (at_lo - g0) / b_lo,
        }
    }

    /// f at local coordinates (t_B in B panel p, basis `kd` in δ panel k).
    #[inline]
    fn eval_cell(&self, k: usize, kd: &[f64; DELTA_NODES], p: usize, tb: f64) -> f64 {
        self.cell(p, k).eval(&chebyshev_basis::<NODES>(tb), kd)
    }

    /// δ panel of δ and the local coordinate t ∈ [−1, 1], if tabulated.
    #[inline]
    fn locate_delta(&self, delta: f64) -> Option<(usize, f64)> {
        let e = self.delta_edges;
        if delta.is_nan() || delta < e[0] {
            return None;
        }
        let k = e.windows(2).position(|w| delta <= w[1])?;
        let (lo, hi) = (e[k], e[k + 1]);
        Some((k, (2.0 * delta - lo - hi) / (hi - lo)))
    }

    /// f(B, δ) with ln B given (NaN for B ≤ 0; `b` itself only tells B = 0 apart), if
    /// tabulated; computes the cell first if no one has yet.
    #[inline]
    pub fn eval(&self, b: f64, ln_b: f64, delta: f64) -> Option<f64> {
        let (k, td) = self.locate_delta(delta)?;
        let kd = chebyshev_basis::<DELTA_NODES>(td);
        if b == 0.0 {
            let c = self.zero[k].get_or_init(|| self.build_zero(k));
            return Some(c.iter().zip(&kd).map(|(c, t)| c * t).sum());
        }
        if ln_b < self.x_lo {
            return Some(self.small_b(k, &kd, self.x_lo.exp()).eval(b));
        }
        let (p, tb) = LogTable::locate(self.x_lo, self.panels, ln_b)?;
        Some(self.eval_cell(k, &kd, p, tb))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinetic::integrals::IntegralRates;
    use crate::kinetic::restitution::RestitutionTable;

    /// D_T(B, δ)/δ of the exact restitution law, as `rhs.rs` tabulates it.
    fn dissipation_per_delta(b: f64, deltas: &[f64], out: &mut [f64]) {
        let table = RestitutionTable::new(0.0);
        IntegralRates::new(0.8).dissipation_exact_many(b, deltas, &table, out);
        for (o, d) in out.iter_mut().zip(deltas) {
            *o /= d;
        }
    }

    /// The full double sum over all 24 × 24 coefficients (the evaluation before truncation).
    fn eval_full(cell: &Cell, tb: f64, td: f64) -> f64 {
        let (kb, kd) = (
            chebyshev_basis::<NODES>(tb),
            chebyshev_basis::<DELTA_NODES>(td),
        );
        let mut r = [0.0; DELTA_NODES];
        for (row, kb_i) in cell.c.iter().zip(&kb) {
            for (r_j, c_ij) in r.iter_mut().zip(row) {
                *r_j += c_ij * kb_i;
            }
        }
        r.iter().zip(&kd).map(|(r_j, kd_j)| r_j * kd_j).sum()
    }

    #[test]
    fn truncated_cells_equal_the_full_sum_and_drop_half_the_terms() {
        let grid = LazyLogDeltaGrid::new(1e-6, 1e6, &[0.0, 1.25, 2.5], dissipation_per_delta);
        let mut kept = 0;
        let mut worst: f64 = 0.0;
        // B panels around B = 1e-6, 0.07, 1, 17, 270 (the default run's range and beyond), both
        // δ panels.
        for (p, k) in [(0, 0), (8, 0), (10, 0), (10, 1), (12, 0), (14, 1)] {
            let cell = grid.cell(p, k);
            kept += cell.len[..cell.rows].iter().sum::<usize>();
            for ib in 0..=40 {
                for id in 0..=40 {
                    let (tb, td) = (-1.0 + 0.05 * ib as f64, -1.0 + 0.05 * id as f64);
                    let kd = chebyshev_basis::<DELTA_NODES>(td);
                    let (new, old) = (grid.eval_cell(k, &kd, p, tb), eval_full(cell, tb, td));
                    worst = worst.max((new - old).abs() / old.abs());
                }
            }
        }
        // Bounded by TRUNCATION relative to the largest coefficient (≈ the value).
        assert!(worst < TRUNCATION, "largest relative change {worst:.2e}");
        assert!(
            kept * 2 < 6 * NODES * DELTA_NODES,
            "{kept} of {} coefficients kept",
            6 * NODES * DELTA_NODES
        );
    }

    #[test]
    fn a_table_set_equals_its_tables_bit_for_bit() {
        let tables = [
            LogTable::build(1e-6, 1e6, |b| b * b / (1.0 + b)),
            LogTable::build(1e-6, 1e6, |b| (1.0 + b).ln()),
            LogTable::build(1e-6, 1e6, |b| 1.0 / (1.0 + b.sqrt())),
        ];
        let set = LogTableSet::new(tables.each_ref()).expect("same layout");
        for i in 0..=2000 {
            // B = 1e-9 … 1e7: the small-B continuation, the panels, beyond them.
            let ln_b = (-9.0 + 0.008 * i as f64) * std::f64::consts::LN_10;
            let together = set.eval_ln(ln_b);
            for (table, value) in tables.iter().zip(together) {
                assert_eq!(
                    table.eval_ln(ln_b).map(f64::to_bits),
                    value.map(f64::to_bits),
                    "B = {:e}",
                    ln_b.exp()
                );
            }
        }
        let other = LogTable::build(1e-3, 1e6, |b| b);
        assert!(LogTableSet::new([&tables[0], &other]).is_none());
    }
}
