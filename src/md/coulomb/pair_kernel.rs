//! The arithmetic of the real-space pair sum ([`super::real_space`]) in groups of [`LANES`]
//! pairs: the shifted screened force (and, when asked, the energy) of particle i with each
//! gathered partner. Each lane keeps its own partial sums, combined at the end as
//! (l0 + l1) + (l2 + l3). The AVX2 path and the portable path do the same IEEE operations in
//! the same order per lane (no fused multiply-add), so a run gives the same bits on any x86_64
//! CPU, with or without AVX2, and for any thread count.

use super::special::KernelTable;

/// Pairs per group; the caller pads the pair buffers to a multiple of it with q = 0.
pub const LANES: usize = 4;

/// Constants of particle i's pairs: its charge and the shift of the force and energy at r_c
/// (both 0 for a plain truncation).
#[derive(Clone, Copy, Debug)]
pub struct PairConstants {
    pub q_i: f64,
    pub force_at_cut: f64,
    pub energy_at_cut: f64,
    pub r_cut: f64,
}

/// The gathered partners of particle i: squared distances, charges and separations, padded to
/// a multiple of [`LANES`]. On return `dx`, `dy`, `dz` hold the force on each partner.
pub struct Pairs<'a> {
    pub s: &'a [f64],
    pub q: &'a [f64],
    pub dx: &'a mut [f64],
    pub dy: &'a mut [f64],
    pub dz: &'a mut [f64],
}

/// Forces of all pairs (written into `pairs.dx/dy/dz`) and the sums over the partners: the
/// force on particle i and (with `ENERGY`) the pair energy, `[fx, fy, fz, energy]`.
#[inline(always)]
pub fn pair_sums<const ENERGY: bool>(
    table: &KernelTable,
    c: PairConstants,
    pairs: Pairs<'_>,
    simd: bool,
) -> [f64; 4] {
    let lanes = {
        #[cfg(target_arch = "x86_64")]
        {
            if simd {
                // SAFETY: `simd` is only true when the CPU has AVX2 (RealSpace checks it).
                unsafe { avx2::pair_lanes::<ENERGY>(table, c, pairs) }
            } else {
                pair_lanes_portable::<ENERGY>(table, c, pairs)
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = simd;
            pair_lanes_portable::<ENERGY>(table, c, pairs)
        }
    };
    lanes.map(|l| (l[0] + l[1]) + (l[2] + l[3]))
}

/// Whether this CPU runs the AVX2 path.
pub fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

#[inline(always)]
#[allow(clippy::needless_range_loop)] // lane indexes four parallel accumulators
fn pair_lanes_portable<const ENERGY: bool>(
    table: &KernelTable,
    c: PairConstants,
    p: Pairs<'_>,
) -> [[f64; LANES]; 4] {
    let mut sums = [[0.0f64; LANES]; 4];
    let groups = p.s.len() / LANES;
    for group in 0..groups {
        for lane in 0..LANES {
            let m = group * LANES + lane;
            let s = p.s[m];
            let r_inv = 1.0 / s.sqrt();
            let (g, h) = table.eval(s);
            let qq = c.q_i * p.q[m];
            let f = qq * (r_inv * r_inv * r_inv - h - c.force_at_cut * r_inv);
            let (gx, gy, gz) = (f * p.dx[m], f * p.dy[m], f * p.dz[m]);
            p.dx[m] = gx;
            p.dy[m] = gy;
            p.dz[m] = gz;
            sums[0][lane] -= gx;
            sums[1][lane] -= gy;
            sums[2][lane] -= gz;
            if ENERGY {
                sums[3][lane] +=
                    qq * ((r_inv - g) - c.energy_at_cut + (s * r_inv - c.r_cut) * c.force_at_cut);
            }
        }
    }
    sums
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::super::special::{KernelTable, ROUNDING_MAGIC, STRIDE};
    use super::{PairConstants, Pairs, LANES};
    use std::arch::x86_64::*;

    /// [`super::pair_lanes_portable`] four lanes wide.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn pair_lanes<const ENERGY: bool>(
        table: &KernelTable,
        c: PairConstants,
        p: Pairs<'_>,
    ) -> [[f64; LANES]; 4] {
        let (coef, inv_ds, last) = table.raw();
        let n = p.s.len() / LANES * LANES;
        assert!(p.q.len() >= n && p.dx.len() >= n && p.dy.len() >= n && p.dz.len() >= n);
        let splat = |x: f64| _mm256_set1_pd(x);
        let (one, two, magic) = (splat(1.0), splat(2.0), splat(ROUNDING_MAGIC));
        let (q_i, f_c, u_c, r_c) = (
            splat(c.q_i),
            splat(c.force_at_cut),
            splat(c.energy_at_cut),
            splat(c.r_cut),
        );
        let inv_ds = splat(inv_ds);
        let mask = _mm256_set1_epi64x(0x7fff_ffff);
        let last = _mm256_set1_epi64x(last as i64);
        let stride = _mm256_set1_epi64x(STRIDE as i64);
        let (mut sx, mut sy, mut sz, mut se) = (
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
        );
        let base_ptr = coef.as_ptr();
        for m in (0..n).step_by(LANES) {
            // SAFETY (all loads/stores below): m + LANES <= n <= every slice's length.
            let s = _mm256_loadu_pd(p.s.as_ptr().add(m));
            let r_inv = _mm256_div_pd(one, _mm256_sqrt_pd(s));
            // The table lookup of KernelTable::eval, lane by lane.
            let t = _mm256_mul_pd(s, inv_ds);
            let rounded = _mm256_add_pd(t, magic);
            let raw = _mm256_and_si256(_mm256_castpd_si256(rounded), mask);
            let interval = _mm256_blendv_epi8(raw, last, _mm256_cmpgt_epi64(raw, last));
            let w = _mm256_mul_pd(two, _mm256_sub_pd(t, _mm256_sub_pd(rounded, magic)));
            let base = _mm256_mul_epi32(interval, stride);
            // SAFETY: interval <= last, so base + k < (last + 1)·STRIDE = coef.len().
            let coefficient = |k: i64| {
                _mm256_i64gather_pd::<8>(base_ptr, _mm256_add_epi64(base, _mm256_set1_epi64x(k)))
            };
            let w2 = _mm256_mul_pd(w, w);
            let w4 = _mm256_mul_pd(w2, w2);
            let poly = |k: i64| {
                let a = _mm256_add_pd(coefficient(k), _mm256_mul_pd(w, coefficient(k + 1)));
                let b = _mm256_add_pd(coefficient(k + 2), _mm256_mul_pd(w, coefficient(k + 3)));
                let d = _mm256_add_pd(coefficient(k + 4), _mm256_mul_pd(w, coefficient(k + 5)));
                _mm256_add_pd(_mm256_add_pd(a, _mm256_mul_pd(w2, b)), _mm256_mul_pd(w4, d))
            };
            let h = poly(6);
            let qq = _mm256_mul_pd(q_i, _mm256_loadu_pd(p.q.as_ptr().add(m)));
            let r3 = _mm256_mul_pd(_mm256_mul_pd(r_inv, r_inv), r_inv);
            let f = _mm256_mul_pd(
                qq,
                _mm256_sub_pd(_mm256_sub_pd(r3, h), _mm256_mul_pd(f_c, r_inv)),
            );
            let gx = _mm256_mul_pd(f, _mm256_loadu_pd(p.dx.as_ptr().add(m)));
            let gy = _mm256_mul_pd(f, _mm256_loadu_pd(p.dy.as_ptr().add(m)));
            let gz = _mm256_mul_pd(f, _mm256_loadu_pd(p.dz.as_ptr().add(m)));
            _mm256_storeu_pd(p.dx.as_mut_ptr().add(m), gx);
            _mm256_storeu_pd(p.dy.as_mut_ptr().add(m), gy);
            _mm256_storeu_pd(p.dz.as_mut_ptr().add(m), gz);
            sx = _mm256_sub_pd(sx, gx);
            sy = _mm256_sub_pd(sy, gy);
            sz = _mm256_sub_pd(sz, gz);
            if ENERGY {
                let g = poly(0);
                let shift = _mm256_mul_pd(_mm256_sub_pd(_mm256_mul_pd(s, r_inv), r_c), f_c);
                let u = _mm256_add_pd(_mm256_sub_pd(_mm256_sub_pd(r_inv, g), u_c), shift);
                se = _mm256_add_pd(se, _mm256_mul_pd(qq, u));
            }
        }
        let out = |v: __m256d| {
            let mut a = [0.0; LANES];
            // SAFETY: a holds LANES = 4 doubles.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), v) };
            a
        };
        [out(sx), out(sy), out(sz), out(se)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_avx2_and_portable_paths_give_the_same_bits() {
        if !simd_available() {
            return;
        }
        let (alpha, r_cut) = (0.9, 3.5);
        let table = KernelTable::new(alpha, r_cut);
        let c = PairConstants {
            q_i: 0.7,
            force_at_cut: super::super::special::screened_force(alpha, r_cut),
            energy_at_cut: super::super::special::screened_potential(alpha, r_cut),
            r_cut,
        };
        // Deterministic pseudo-random separations inside r_cut, and charges.
        let n = 64;
        let mut x = 0.123_456_789f64;
        let mut next = || {
            x = (x * 3.987_654_321 + 0.314_159).fract();
            x
        };
        let d: Vec<[f64; 3]> = (0..n)
            .map(|_| [next() * 2.0 - 1.0, next() * 2.0 - 1.0, next() * 2.0 - 1.0])
            .map(|v| v.map(|a| a * r_cut / 1.8))
            .collect();
        let s: Vec<f64> = d
            .iter()
            .map(|v| v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
            .collect();
        let q: Vec<f64> = (0..n).map(|_| next() * 2.0 - 1.0).collect();
        let run = |simd: bool| {
            let (mut dx, mut dy, mut dz): (Vec<f64>, Vec<f64>, Vec<f64>) = (
                d.iter().map(|v| v[0]).collect(),
                d.iter().map(|v| v[1]).collect(),
                d.iter().map(|v| v[2]).collect(),
            );
            let sums = pair_sums::<true>(
                &table,
                c,
                Pairs {
                    s: &s,
                    q: &q,
                    dx: &mut dx,
                    dy: &mut dy,
                    dz: &mut dz,
                },
                simd,
            );
            let bits: Vec<u64> = dx
                .iter()
                .chain(&dy)
                .chain(&dz)
                .chain(&sums)
                .map(|v| v.to_bits())
                .collect();
            bits
        };
        assert!(s.iter().all(|&s| s < r_cut * r_cut && s > 0.0));
        assert_eq!(run(true), run(false));
    }
}
