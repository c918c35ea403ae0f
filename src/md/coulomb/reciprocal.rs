//! The reciprocal-space part of the Ewald sum (tin-foil boundary, k = 0 term omitted):
//!   E_recip = (2π/V) Σ_{k≠0} e^{−k²/4α²}/k² |S(k)|²,   S(k) = Σ_j q_j e^{ik·r_j},
//!   F_i     = q_i (4π/V) Σ_{k≠0} e^{−k²/4α²}/k² k Im[S(k)* e^{ik·r_i}],
//! over k = 2πm/L with 0 < |m| ≤ m_max, summed over half of k-space (k and −k give equal terms).
//!
//! e^{ik·r} comes from per-particle tables e^{i 2π m x/L}, m = 0..m_max, built by the recurrence
//! e^{i(m+1)θ} = e^{imθ} e^{iθ} (one sin/cos per particle and axis, none per k-vector); e^{−imθ}
//! is the conjugate, so each |m_z| serves m_z and −m_z at once.
//!
//! Determinism: S(k) is summed per fixed chunk of particles (the partition depends on N only),
//! chunks are added in order; each particle's force is one sequential sum over k.

use super::{Accelerations, ChargeSet};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Particles per table block (the tables of one block stay in cache).
const BLOCK: usize = 64;
/// Most chunks the structure-factor sum is split into (fixed, independent of threads).
const MAX_CHUNKS: usize = 16;

/// One (m_x, m_y) column of half-space k-vectors: m_z from `mz_lo` to `mz_max`, where `mz_lo`
/// is −mz_max (or 1 on the m_x = m_y = 0 column); k-vector index `first + (m_z − mz_lo)`.
#[derive(Clone, Copy, Debug)]
struct Column {
    mx: usize,
    my: i64,
    mz_max: usize,
    mz_lo: i64,
    first: usize,
}

#[derive(Clone, Debug)]
pub(crate) struct Reciprocal {
    box_len: f64,
    m_max: usize,
    columns: Vec<Column>,
    /// A_k = (4π/V) e^{−k²/4α²}/k² per half-space k-vector (E_recip = Σ A_k |S_k|²).
    coef: Vec<f64>,
    s_re: Vec<f64>,
    s_im: Vec<f64>,
    partial: Vec<f64>,
}

/// Per-block tables e^{i m θ} for m = 0..=m_max and the three axes, re/im split, stride BLOCK.
struct Tables {
    re: [Vec<f64>; 3],
    im: [Vec<f64>; 3],
    n: usize,
}

impl Tables {
    fn new(m_max: usize) -> Self {
        let len = (m_max + 1) * BLOCK;
        Self {
            re: [vec![0.0; len], vec![0.0; len], vec![0.0; len]],
            im: [vec![0.0; len], vec![0.0; len], vec![0.0; len]],
            n: 0,
        }
    }

    fn fill(&mut self, coords: [&[f64]; 3], box_len: f64, m_max: usize) {
        let n = coords[0].len();
        self.n = n;
        let w = 2.0 * PI / box_len;
        for ((re, im), axis_coords) in self.re.iter_mut().zip(&mut self.im).zip(coords) {
            for (i, &x) in axis_coords.iter().enumerate() {
                let (s1, c1) = (w * x).sin_cos();
                re[i] = 1.0;
                im[i] = 0.0;
                let (mut c, mut s) = (1.0, 0.0);
                for m in 1..=m_max {
                    (c, s) = (c * c1 - s * s1, c * s1 + s * c1);
                    re[m * BLOCK + i] = c;
                    im[m * BLOCK + i] = s;
                }
            }
        }
    }

    /// e^{i(m_x x + m_y y)·2π/L} for the block, optionally times q, into (out_re, out_im).
    fn column_phase(
        &self,
        col: &Column,
        q: Option<&[f64]>,
        out_re: &mut [f64],
        out_im: &mut [f64],
    ) {
        let n = self.n;
        let (xr, xi) = (
            &self.re[0][col.mx * BLOCK..][..n],
            &self.im[0][col.mx * BLOCK..][..n],
        );
        let my = col.my.unsigned_abs() as usize;
        let (yr, yi) = (
            &self.re[1][my * BLOCK..][..n],
            &self.im[1][my * BLOCK..][..n],
        );
        let sy = if col.my < 0 { -1.0 } else { 1.0 };
        let ones = [1.0; BLOCK];
        let weights = q.unwrap_or(&ones[..n]);
        for (((((o_re, o_im), &w), (&a, &b)), &c), &d) in out_re[..n]
            .iter_mut()
            .zip(&mut out_im[..n])
            .zip(&weights[..n])
            .zip(xr.iter().zip(xi))
            .zip(yr)
            .zip(yi)
        {
            let d = sy * d;
            *o_re = w * (a * c - b * d);
            *o_im = w * (a * d + b * c);
        }
    }
}

impl Reciprocal {
    pub(crate) fn new(box_len: f64, alpha: f64, m_max: u32) -> Self {
        let m_max = m_max as usize;
        let mm = (m_max * m_max) as i64;
        let volume = box_len.powi(3);
        let mut columns = Vec::new();
        let mut coef = Vec::new();
        for mx in 0..=m_max as i64 {
            for my in -(m_max as i64)..=m_max as i64 {
                let rest = mm - mx * mx - my * my;
                if rest < 0 || (mx == 0 && my < 0) {
                    continue;
                }
                let mz_max = integer_sqrt(rest);
                let mz_lo = if mx == 0 && my == 0 { 1 } else { -mz_max };
                if mz_lo > mz_max {
                    continue;
                }
                columns.push(Column {
                    mx: mx as usize,
                    my,
                    mz_max: mz_max as usize,
                    mz_lo,
                    first: coef.len(),
                });
                for mz in mz_lo..=mz_max {
                    let k2 = (2.0 * PI / box_len).powi(2) * (mx * mx + my * my + mz * mz) as f64;
                    coef.push(4.0 * PI / volume * (-k2 / (4.0 * alpha * alpha)).exp() / k2);
                }
            }
        }
        let n_k = coef.len();
        Self {
            box_len,
            m_max,
            columns,
            coef,
            s_re: vec![0.0; n_k],
            s_im: vec![0.0; n_k],
            partial: Vec::new(),
        }
    }

    pub(crate) fn n_kvectors(&self) -> usize {
        self.coef.len()
    }

    /// S(k) for every half-space k-vector, into `s_re`, `s_im`.
    fn structure_factors(&mut self, p: ChargeSet<'_>, pool: &rayon::ThreadPool) {
        let n = p.q.len();
        let n_k = self.coef.len();
        let n_chunks = n.div_ceil(4 * BLOCK).clamp(1, MAX_CHUNKS);
        let chunk = n.div_ceil(n_chunks).max(1);
        self.partial.clear();
        self.partial.resize(n_chunks * 2 * n_k, 0.0);
        let (box_len, m_max, columns) = (self.box_len, self.m_max, &self.columns);
        pool.install(|| {
            self.partial
                .par_chunks_mut(2 * n_k)
                .enumerate()
                .for_each(|(c, row)| {
                    let (row_re, row_im) = row.split_at_mut(n_k);
                    let mut tables = Tables::new(m_max);
                    let (mut pr, mut pi) = ([0.0; BLOCK], [0.0; BLOCK]);
                    let start = (c * chunk).min(n);
                    let end = ((c + 1) * chunk).min(n);
                    for b in (start..end).step_by(BLOCK) {
                        let e = (b + BLOCK).min(end);
                        tables.fill([&p.x[b..e], &p.y[b..e], &p.z[b..e]], box_len, m_max);
                        let nb = e - b;
                        for col in columns {
                            tables.column_phase(col, Some(&p.q[b..e]), &mut pr, &mut pi);
                            for mz in 0..=col.mz_max {
                                let (zr, zi) = (
                                    &tables.re[2][mz * BLOCK..][..nb],
                                    &tables.im[2][mz * BLOCK..][..nb],
                                );
                                let [ac, bd, ad, bc] = cross_sums(&pr[..nb], &pi[..nb], zr, zi);
                                let mz = mz as i64;
                                if mz >= col.mz_lo {
                                    let k = col.first + (mz - col.mz_lo) as usize;
                                    row_re[k] += ac - bd;
                                    row_im[k] += ad + bc;
                                }
                                if mz > 0 && -mz >= col.mz_lo {
                                    let k = col.first + (-mz - col.mz_lo) as usize;
                                    row_re[k] += ac + bd;
                                    row_im[k] += bc - ad;
                                }
                            }
                        }
                    }
                });
        });
        for k in 0..n_k {
            let (mut re, mut im) = (0.0, 0.0);
            for c in 0..n_chunks {
                re += self.partial[c * 2 * n_k + k];
                im += self.partial[c * 2 * n_k + n_k + k];
            }
            self.s_re[k] = re;
            self.s_im[k] = im;
        }
    }

    /// Adds `prefactor ×` the reciprocal forces to `acc`; returns `prefactor × E_recip`.
    pub(crate) fn add_accelerations(
        &mut self,
        p: ChargeSet<'_>,
        prefactor: f64,
        acc: &mut Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        self.structure_factors(p, pool);
        let energy: f64 = (0..self.coef.len())
            .map(|k| self.coef[k] * (self.s_re[k] * self.s_re[k] + self.s_im[k] * self.s_im[k]))
            .sum();
        // 2 A_k S(k), so that w_i = Im(e) P − Re(e) Q is the force weight of k on particle i.
        let pk: Vec<f64> = (0..self.coef.len())
            .map(|k| 2.0 * self.coef[k] * self.s_re[k])
            .collect();
        let qk: Vec<f64> = (0..self.coef.len())
            .map(|k| 2.0 * self.coef[k] * self.s_im[k])
            .collect();
        let (box_len, m_max, columns) = (self.box_len, self.m_max, &self.columns);
        let kunit = 2.0 * PI / box_len;
        pool.install(|| {
            acc.ax
                .par_chunks_mut(BLOCK)
                .zip(acc.ay.par_chunks_mut(BLOCK))
                .zip(acc.az.par_chunks_mut(BLOCK))
                .enumerate()
                .for_each_init(
                    || Tables::new(m_max),
                    |tables, (blk, ((ax, ay), az))| {
                        let b = blk * BLOCK;
                        let e = b + ax.len();
                        let nb = e - b;
                        tables.fill([&p.x[b..e], &p.y[b..e], &p.z[b..e]], box_len, m_max);
                        let (mut pr, mut pi) = ([0.0; BLOCK], [0.0; BLOCK]);
                        let (mut fx, mut fy, mut fz) = ([0.0; BLOCK], [0.0; BLOCK], [0.0; BLOCK]);
                        for col in columns {
                            tables.column_phase(col, None, &mut pr, &mut pi);
                            let (mut wsum, mut wz) = ([0.0; BLOCK], [0.0; BLOCK]);
                            for mz in 0..=col.mz_max {
                                let (zr, zi) = (
                                    &tables.re[2][mz * BLOCK..][..nb],
                                    &tables.im[2][mz * BLOCK..][..nb],
                                );
                                let mzi = mz as i64;
                                let kz = kunit * mz as f64;
                                let plus = (mzi >= col.mz_lo)
                                    .then(|| col.first + (mzi - col.mz_lo) as usize);
                                let minus = (mzi > 0 && -mzi >= col.mz_lo)
                                    .then(|| col.first + (-mzi - col.mz_lo) as usize);
                                let (pp, qp) = plus.map_or((0.0, 0.0), |k| (pk[k], qk[k]));
                                let (pm, qm) = minus.map_or((0.0, 0.0), |k| (pk[k], qk[k]));
                                // Iterators over equal-length slices: no bounds checks, so the
                                // loop vectorises.
                                for ((((ws, wzi), (&a, &bb)), &c), &d) in wsum[..nb]
                                    .iter_mut()
                                    .zip(&mut wz[..nb])
                                    .zip(pr[..nb].iter().zip(&pi[..nb]))
                                    .zip(zr)
                                    .zip(zi)
                                {
                                    let (ac, bd, ad, bc) = (a * c, bb * d, a * d, bb * c);
                                    // e^{+}: (ac − bd) + i(ad + bc); e^{−}: (ac + bd) + i(bc − ad)
                                    let w_plus = (ad + bc) * pp - (ac - bd) * qp;
                                    let w_minus = (bc - ad) * pm - (ac + bd) * qm;
                                    *ws += w_plus + w_minus;
                                    *wzi += kz * (w_plus - w_minus);
                                }
                            }
                            let (kx, ky) = (kunit * col.mx as f64, kunit * col.my as f64);
                            for i in 0..nb {
                                fx[i] += kx * wsum[i];
                                fy[i] += ky * wsum[i];
                                fz[i] += wz[i];
                            }
                        }
                        for i in 0..nb {
                            let s = prefactor * p.q[b + i];
                            ax[i] += s * fx[i];
                            ay[i] += s * fy[i];
                            az[i] += s * fz[i];
                        }
                    },
                );
        });
        prefactor * energy
    }
}

/// (Σ a·c, Σ b·d, Σ a·d, Σ b·c) over i, summed in four interleaved lanes (a fixed order, so
/// deterministic) that the compiler can keep in vector registers.
#[inline]
fn cross_sums(a: &[f64], b: &[f64], c: &[f64], d: &[f64]) -> [f64; 4] {
    const LANES: usize = 4;
    let mut acc = [[0.0; LANES]; 4];
    let n = a.len() - a.len() % LANES;
    for (((a, b), c), d) in a[..n]
        .chunks_exact(LANES)
        .zip(b[..n].chunks_exact(LANES))
        .zip(c[..n].chunks_exact(LANES))
        .zip(d[..n].chunks_exact(LANES))
    {
        for l in 0..LANES {
            acc[0][l] += a[l] * c[l];
            acc[1][l] += b[l] * d[l];
            acc[2][l] += a[l] * d[l];
            acc[3][l] += b[l] * c[l];
        }
    }
    for i in n..a.len() {
        acc[0][0] += a[i] * c[i];
        acc[1][0] += b[i] * d[i];
        acc[2][0] += a[i] * d[i];
        acc[3][0] += b[i] * c[i];
    }
    acc.map(|lanes| (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]))
}

/// ⌊√n⌋ for n ≥ 0.
fn integer_sqrt(n: i64) -> i64 {
    let mut z = (n as f64).sqrt() as i64;
    while z * z > n {
        z -= 1;
    }
    while (z + 1) * (z + 1) <= n {
        z += 1;
    }
    z
}
