//! What the automatic parameter choice of the mesh solver optimises for (docs/md-coulomb-mesh.md,
//! "Tuning to the workload"): the real-space pair count of the *actual* configuration, and how
//! often the long-range part is evaluated (multiple time stepping).
//!
//! A uniform gas has ρ·4π r³/3 partners within r. An aggregating gas has far more near
//! partners (measured in the paper's scene at t* ≈ 220: 1.9× at r = 5.5, 3× at r = 3), so the
//! cut-off that is cheapest for a uniform gas is too long there; and with MTS the mesh costs
//! 1/k of its price per step, which also favours a short cut-off and a finer mesh. The engine
//! measures a [`Workload`] from time to time and lets the solver re-choose its parameters for it.

use super::estimate::PairDensity;
use super::real_space::{Cutoff, RealSpace};
use super::{Accelerations, ChargeSet, CoulombSolver, Pme};
use crate::geometry::{cell_coord, sort_by_cell, wrap, CellGrid};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Radial bins of a measured neighbour profile.
pub const PROFILE_BINS: usize = 64;

/// The profile is measured out to this many mean spacings (at most a third of the box edge);
/// beyond it the uniform density is assumed.
pub const PROFILE_RANGE_IN_SPACINGS: f64 = 4.0;

/// How often the long-range part is evaluated: every k steps, k the largest integer with
/// k·`displacement_per_step` ≤ `fraction`·ℓ (ℓ the solver's long-range length, 1/α), in
/// 1 ..= `max_interval` — the automatic MTS interval of docs/md-mts.md, where the fastest
/// particle moves v_max·h per step; a fixed interval has no displacement limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LongRangeRate {
    pub fraction: f64,
    pub displacement_per_step: f64,
    pub max_interval: u32,
}

impl LongRangeRate {
    /// Every step (no MTS).
    pub const EVERY_STEP: LongRangeRate = LongRangeRate::fixed(1);

    /// Every `k` steps whatever the splitting (a fixed MTS interval).
    pub const fn fixed(k: u32) -> Self {
        LongRangeRate {
            fraction: 1.0,
            displacement_per_step: 0.0,
            max_interval: if k == 0 { 1 } else { k },
        }
    }

    /// The interval for a long-range length `length` (1 when the solver names none or the
    /// ratio is undefined).
    pub fn interval(&self, length: Option<f64>) -> u32 {
        let Some(length) = length else {
            return 1;
        };
        let k = (self.fraction * length / self.displacement_per_step).floor();
        if k.is_nan() {
            return 1;
        }
        k.clamp(1.0, f64::from(self.max_interval.max(1))) as u32
    }
}

/// The workload the parameters are chosen for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Workload {
    /// Mean number of partners per particle within r = (k + 1)·`bin` (measured); empty for a
    /// uniform gas.
    pub neighbours: Vec<f64>,
    pub bin: f64,
    pub long_range: LongRangeRate,
    /// Measured over estimated real-space and mesh errors ([`calibrate`]; 1 uncalibrated).
    pub real_error_scale: f64,
    pub mesh_error_scale: f64,
}

impl Workload {
    /// A uniform gas, long range every step: the workload of [`super::MeshParameters::choose`].
    pub fn uniform() -> Self {
        Workload {
            neighbours: Vec::new(),
            bin: 0.0,
            long_range: LongRangeRate::EVERY_STEP,
            real_error_scale: 1.0,
            mesh_error_scale: 1.0,
        }
    }

    /// Measures the neighbour profile of `pos` (periodic cube of edge `box_len`) out to
    /// [`PROFILE_RANGE_IN_SPACINGS`] mean spacings. Integer counts, so the result does not
    /// depend on the thread count.
    pub fn measure(
        pos: [&[f64]; 3],
        box_len: f64,
        long_range: LongRangeRate,
        pool: &rayon::ThreadPool,
    ) -> Self {
        let n = pos[0].len();
        let spacing = super::estimate::mean_spacing(box_len, n.max(1));
        let range = (PROFILE_RANGE_IN_SPACINGS * spacing).min(box_len / 3.0);
        let bin = range / PROFILE_BINS as f64;
        let neighbours = match CellGrid::new(box_len, range) {
            Some(grid) if n > 1 => neighbour_profile(pos, box_len, range, &grid, pool),
            // Fewer than three cells of the range per side: too small a box to matter.
            _ => {
                return Workload {
                    long_range,
                    ..Workload::uniform()
                }
            }
        };
        Workload {
            neighbours,
            bin,
            long_range,
            real_error_scale: 1.0,
            mesh_error_scale: 1.0,
        }
    }

    /// Whether a profile was measured (else the uniform gas is assumed).
    fn is_measured(&self) -> bool {
        !self.neighbours.is_empty() && self.bin > 0.0
    }

    /// Mean number of partners per particle within `r` at number density `density`: the
    /// measured profile (linear in r³ within a bin), continued by the uniform density.
    pub fn neighbours_within(&self, r: f64, density: f64) -> f64 {
        let ball = |r: f64| density * 4.0 * PI / 3.0 * r.powi(3);
        let measured_to = self.bin * self.neighbours.len() as f64;
        if !self.is_measured() {
            return ball(r);
        }
        if r >= measured_to {
            let last = self.neighbours[self.neighbours.len() - 1];
            return last + ball(r) - ball(measured_to);
        }
        let k = (r / self.bin).floor() as usize;
        let (r0, r1) = (k as f64 * self.bin, (k + 1) as f64 * self.bin);
        let (n0, n1) = (
            if k == 0 { 0.0 } else { self.neighbours[k - 1] },
            self.neighbours[k],
        );
        let w = (r.powi(3) - r0.powi(3)) / (r1.powi(3) - r0.powi(3));
        n0 + w * (n1 - n0)
    }
}

impl Workload {
    /// The partner density around r_c relative to the uniform gas of `density`
    /// ([`PairDensity`]): g(r_c) averaged over ±2 bins of the profile, and the partners
    /// within r_c over the uniform count (both 1 beyond the measured range or for a uniform
    /// workload).
    pub fn pair_density(&self, r_cut: f64, density: f64) -> PairDensity {
        let end = self.bin * self.neighbours.len() as f64;
        if !self.is_measured() || r_cut >= end || r_cut <= 0.0 {
            return PairDensity::UNIFORM;
        }
        let ball = |r: f64| density * 4.0 * PI / 3.0 * r.powi(3);
        let (lo, hi) = (
            (r_cut - 2.0 * self.bin).max(0.0),
            (r_cut + 2.0 * self.bin).min(end),
        );
        let shell = ball(hi) - ball(lo);
        PairDensity {
            at_cut: (self.neighbours_within(hi, density) - self.neighbours_within(lo, density))
                / shell,
            within: self.neighbours_within(r_cut, density) / ball(r_cut),
        }
    }
}

/// The reference of [`calibrate`] is the uniform-gas choice for target / REFERENCE_FACTOR.
pub const REFERENCE_FACTOR: f64 = 30.0;

/// Candidates measured per calibration at most.
pub const CALIBRATION_ATTEMPTS: usize = 3;

/// A calibration stops once a candidate measures within [AIM/2, 1] of the target, else it
/// aims the next one at AIM × target.
pub const AIM: f64 = 0.8;

/// Error scales are kept within [1/MAX_SCALE, MAX_SCALE].
pub const MAX_SCALE: f64 = 30.0;

/// Calibrates the error scales of `workload` by measurement: the mesh solver chosen for it
/// ([`Pme::for_workload`] at `target`) is compared with a reference [`REFERENCE_FACTOR`] times
/// tighter on `particles`; its real-space part against the same splitting summed to
/// convergence (erfc(α r) < 1e-12 at the cut), its mesh part against the rest of the
/// reference. Each part's measured/estimated ratio becomes its scale, and the choice is made
/// again, up to [`CALIBRATION_ATTEMPTS`] candidates. Returns the workload of the cheapest
/// candidate whose total error measured at most `target`, or `None`.
///
/// Why: the estimates assume uncorrelated, uniformly placed charges. In the paper's scene at
/// t* ≈ 220 (clusters of opposite charges) the real-space estimate is ≈ 6× pessimistic at
/// r_c = 5.5 and the mesh estimate ≈ 4× optimistic for a fine mesh at α = 1.1
/// (docs/md-coulomb-mesh.md).
pub fn calibrate(
    box_len: f64,
    particles: ChargeSet<'_>,
    workload: &Workload,
    target: f64,
    pool: &rayon::ThreadPool,
) -> Option<Workload> {
    let n = particles.q.len();
    let spacing2 = super::estimate::mean_spacing(box_len, n).powi(2);
    let forces = |solver: &mut dyn CoulombSolver, part: Part| {
        let mut f = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        let [ax, ay, az] = &mut f;
        let acc = Accelerations { ax, ay, az };
        match part {
            Part::Short => solver.add_short_range(particles, 1.0, acc, pool),
            Part::Long => solver.add_long_range(particles, 1.0, acc, pool),
            Part::All => solver.add_accelerations(particles, 1.0, acc, pool),
        };
        f
    };
    let mut reference =
        Pme::for_workload(box_len, n, target / REFERENCE_FACTOR, &Workload::uniform()).ok()?;
    let exact = forces(&mut reference, Part::All);
    drop(reference);
    let mut w = workload.clone();
    let mut best: Option<(f64, Workload)> = None;
    for _ in 0..CALIBRATION_ATTEMPTS {
        let mut candidate = Pme::for_workload(box_len, n, target, &w).ok()?;
        let p = *candidate.parameters();
        let short = forces(&mut candidate, Part::Short);
        let long = forces(&mut candidate, Part::Long);
        drop(candidate);
        // The same splitting's real-space sum to convergence: erfc(α r) < 1e-12 at the cut.
        let converged_cut = (5.3 / p.alpha).min(box_len);
        let mut real =
            RealSpace::with_cutoff(box_len, p.alpha, converged_cut, n, Cutoff::Truncated);
        let mut short_exact = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        {
            let [ax, ay, az] = &mut short_exact;
            real.add_accelerations(particles, 1.0, &mut Accelerations { ax, ay, az }, pool);
        }
        let long_exact: [Vec<f64>; 3] = std::array::from_fn(|c| {
            exact[c]
                .iter()
                .zip(&short_exact[c])
                .map(|(e, s)| e - s)
                .collect()
        });
        let total: [Vec<f64>; 3] =
            std::array::from_fn(|c| short[c].iter().zip(&long[c]).map(|(s, l)| s + l).collect());
        let measured = rms_force_error(&total, &exact, particles.q);
        let measured_real = rms_force_error(&short, &short_exact, particles.q);
        let measured_mesh = rms_force_error(&long, &long_exact, particles.q);
        if !(measured.is_finite() && measured > 0.0) {
            return best.map(|b| b.1);
        }
        let cost = p.modelled_cost(box_len, n, &w);
        if measured <= target && best.as_ref().map_or(true, |b| cost < b.0) {
            best = Some((cost, w.clone()));
        }
        if (0.5 * AIM..=1.0).contains(&(measured / target)) {
            break;
        }
        // New scales: measured over the unscaled estimates (p's errors carry the old scales).
        let rescale = |old: f64, measured: f64, estimated: f64| {
            let ratio = measured / (estimated / spacing2);
            if ratio.is_finite() && ratio > 0.0 {
                (old * ratio).clamp(1.0 / MAX_SCALE, MAX_SCALE)
            } else {
                old
            }
        };
        w.real_error_scale = rescale(w.real_error_scale, measured_real, p.real_error);
        w.mesh_error_scale = rescale(w.mesh_error_scale, measured_mesh, p.mesh_error);
    }
    best.map(|b| b.1)
}

#[derive(Clone, Copy)]
enum Part {
    Short,
    Long,
    All,
}

/// Absolute RMS force error of `forces` against `reference` (prefactor 1), in the engine's
/// accuracy unit K·q_rms²/d0² (docs/md-coulomb-accuracy.md); 0 for an uncharged set.
pub fn rms_force_error(forces: &[Vec<f64>; 3], reference: &[Vec<f64>; 3], q: &[f64]) -> f64 {
    let n = q.len() as f64;
    let q2 = q.iter().map(|q| q * q).sum::<f64>() / n;
    if q2 == 0.0 || !q2.is_finite() {
        return 0.0;
    }
    let sum: f64 = (0..q.len())
        .map(|i| {
            (0..3)
                .map(|c| (forces[c][i] - reference[c][i]).powi(2))
                .sum::<f64>()
        })
        .sum();
    (sum / n).sqrt() / q2
}

/// Cumulative partners per particle within (k + 1)·range/PROFILE_BINS.
fn neighbour_profile(
    pos: [&[f64]; 3],
    box_len: f64,
    range: f64,
    grid: &CellGrid,
    pool: &rayon::ThreadPool,
) -> Vec<f64> {
    let n = pos[0].len();
    let wrapped: [Vec<f64>; 3] = pos.map(|c| c.iter().map(|&x| wrap(x, box_len)).collect());
    let [x, y, z] = &wrapped;
    let p = grid.per_side();
    let scale = p as f64 / box_len;
    let cells: Vec<usize> = (0..n)
        .map(|i| {
            let c = [x[i], y[i], z[i]].map(|w| cell_coord(w, scale, p));
            (c[0] * p + c[1]) * p + c[2]
        })
        .collect();
    let (mut start, mut order) = (Vec::new(), Vec::new());
    sort_by_cell(&cells, grid.n_cells(), &mut start, &mut order);
    let inv_bin = PROFILE_BINS as f64 / range;
    let (range2, inv_l) = (range * range, 1.0 / box_len);
    let counts = pool.install(|| {
        (0..n)
            .into_par_iter()
            .fold(
                || vec![0u64; PROFILE_BINS],
                |mut hist, i| {
                    for cell in grid.stencil(cells[i]) {
                        for &j in &order[start[cell]..start[cell + 1]] {
                            if j == i {
                                continue;
                            }
                            let d = [x[j] - x[i], y[j] - y[i], z[j] - z[i]]
                                .map(|d| crate::geometry::min_image(d, box_len, inv_l));
                            let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                            if r2 < range2 {
                                let b = ((r2.sqrt() * inv_bin) as usize).min(PROFILE_BINS - 1);
                                hist[b] += 1;
                            }
                        }
                    }
                    hist
                },
            )
            .reduce(
                || vec![0u64; PROFILE_BINS],
                |mut a, b| {
                    a.iter_mut().zip(b).for_each(|(a, b)| *a += b);
                    a
                },
            )
    });
    let mut running = 0u64;
    counts
        .iter()
        .map(|&c| {
            running += c;
            running as f64 / n as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automatic_interval_is_the_largest_within_the_displacement_and_the_cap() {
        let rate = LongRangeRate {
            fraction: 0.5,
            displacement_per_step: 0.05,
            max_interval: 16,
        };
        assert_eq!(rate.interval(Some(0.55)), 5);
        assert_eq!(rate.interval(Some(5.0)), 16);
        assert_eq!(rate.interval(Some(0.01)), 1);
        assert_eq!(rate.interval(None), 1);
        assert_eq!(LongRangeRate::EVERY_STEP.interval(Some(3.0)), 1);
        assert_eq!(LongRangeRate::fixed(4).interval(Some(1e-3)), 4);
    }

    #[test]
    fn a_lattice_profile_counts_its_shells_and_continues_uniformly() {
        // Simple cubic lattice, spacing 1: 6 neighbours at 1, 12 at √2, 8 at √3.
        let m = 12;
        let mut pos = [Vec::new(), Vec::new(), Vec::new()];
        for a in 0..m {
            for b in 0..m {
                for c in 0..m {
                    pos[0].push(a as f64 + 0.5);
                    pos[1].push(b as f64 + 0.5);
                    pos[2].push(c as f64 + 0.5);
                }
            }
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let w = Workload::measure(
            [&pos[0], &pos[1], &pos[2]],
            m as f64,
            LongRangeRate::EVERY_STEP,
            &pool,
        );
        // Range 4 spacings, 1/16 per bin: shells fall inside bins, so the cumulative counts at
        // the bin edges just above them are exact.
        assert_eq!(w.neighbours_within(1.0625, 1.0), 6.0);
        assert_eq!(w.neighbours_within(1.4375, 1.0), 18.0);
        assert_eq!(w.neighbours_within(1.75, 1.0), 26.0);
        let end = w.bin * w.neighbours.len() as f64;
        let beyond = w.neighbours_within(end + 1.0, 1.0) - w.neighbours_within(end, 1.0);
        assert!((beyond - 4.0 * PI / 3.0 * ((end + 1.0).powi(3) - end.powi(3))).abs() < 1e-9);
        assert_eq!(
            Workload::uniform().neighbours_within(2.0, 0.5),
            0.5 * 4.0 * PI / 3.0 * 8.0
        );
    }
}
