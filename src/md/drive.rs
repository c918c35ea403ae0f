//! The time-dependent drive of a simulation (docs/md-coupling-drive.md): white-noise heating,
//! charge relaxation, dilution (an affinely expanding or compressing box) and a monomer source,
//! in reduced units (m0, d0, v_ref). The rates hold from one [`crate::md::Simulation::set_drive`]
//! to the next and are part of the saved state. This module holds the pieces that do not need
//! the engine's internals; [`crate::md::simulation`] applies them in its steps.

use super::contact::{quantize_charge, CHARGE_QUANTUM};
use super::neighbours::CHUNK;
use super::rng::{normal, uniform, Keyed, Stream};
use crate::geometry::{min_image, wrap};
use crate::params::ranges;
use crate::params::ParamError;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

pub use crate::drive::Drive;

/// The MD engine's use of the shared [`Drive`].
impl Drive {
    /// Checks every rate against the engine's range (the first violation is returned).
    pub fn validate_md(&self) -> Result<(), ParamError> {
        ranges::MD_HEATING.check(self.heating)?;
        ranges::MD_CHARGE_RELAXATION.check(self.charge_relaxation)?;
        ranges::MD_DILUTION.check(self.dilution)?;
        ranges::MD_MONOMER_SOURCE.check(self.monomer_source)?;
        ranges::T_SOURCE_STAR.check(self.source_temperature)?;
        Ok(())
    }

    /// Whether the drive can raise the filling fraction (compression or a source).
    pub fn fills(&self) -> bool {
        self.dilution < 0.0 || self.monomer_source > 0.0
    }
}

/// Cumulative totals since the start, for rates over a communication interval (differences of
/// two readings). The collision count is [`crate::md::Simulation::collisions`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DriveTotals {
    /// Energy dissipated by the contact damping, ∫ Σ_contacts D ξ^{1/2} ξ̇² dt (trapezoidal
    /// in the steps; it is dissipated with or without a drive).
    pub dissipated_energy: f64,
    /// Kinetic energy added by the heating kicks (exact: the sum of ½(v+Δv)² − ½v²).
    pub heating_energy: f64,
    /// Monomers inserted by the source.
    pub inserted: u64,
    /// Insertions that found no free place in [`MAX_INSERTION_TRIES`] tries and were deferred
    /// to a later step (they stay in the source's fractional accumulator).
    pub deferred_insertions: u64,
    /// Steps whose dilution was skipped because it would have pushed phi above
    /// [`DRIVE_PHI_MAX`] (compression) or the box edge or phi out of their ranges (only
    /// `run_steps`, which has no error channel, can get there; `advance_to` refuses such a run
    /// up front).
    pub skipped_dilutions: u64,
}

/// Largest filling fraction a compression or the source may reach (docs/md-coupling-drive.md):
/// below it random insertion finds a free place in a few dozen tries, and the gas is dilute
/// enough for the kinetic model the MD is coupled with.
pub const DRIVE_PHI_MAX: f64 = 0.3;

/// Random tries to place one inserted monomer without overlap.
pub const MAX_INSERTION_TRIES: u64 = 10_000;

/// The Coulomb solver is rebuilt for the current box when the box edge or N has changed by more
/// than this fraction since it was built (in between it runs on the rescaled box, exactly:
/// docs/md-coupling-drive.md).
pub const COULOMB_REBUILD_TOLERANCE: f64 = 0.01;

/// Standard deviations of the heating kicks over one outer step added to the largest speed that
/// the adaptive step and the automatic MTS interval see.
pub const HEATING_SPEED_SIGMAS: f64 = 6.0;

/// The speed margin of the heating over `steps` inner steps of size `h`: the summed kick of one
/// monomer has per-component variance 2·heating·h·steps/(3(1 − 1/N)) ≤ heating·h·steps (N ≥ 3)
/// (the uniform kicks' tails are lighter than a Gaussian's).
pub fn heating_speed_margin(heating: f64, h: f64, steps: u64) -> f64 {
    HEATING_SPEED_SIGMAS * (heating * h * steps as f64).sqrt()
}

/// Filling fraction φ = Nπ/(6L³).
pub fn filling_fraction(n: usize, l: f64) -> f64 {
    n as f64 * std::f64::consts::PI / (6.0 * l * l * l)
}

/// Adds the white-noise kick of one inner step to `vel` (docs/md-coupling-drive.md): per
/// component Δv_i = g_i − ḡ with g_i uniform of variance σ² = 2·heating·h/(3(1 − 1/N)) (from
/// (seed, step, particle, component)), so E Σ ½|Δv_i|² = N·heating·h and Σ Δv_i = 0 (to
/// round-off). Uniform, not Gaussian, kicks: the same white noise once summed over steps, at a
/// fraction of the cost (as LAMMPS' fix langevin).
/// `scratch` holds the kicks (3·N). Returns the kinetic energy gained, Σ (v·Δv + ½|Δv|²).
/// Chunks are fixed-size and reduced in order, so the numbers do not depend on the threads.
pub(crate) fn heating_kick(
    vel: &mut [Vec<f64>; 3],
    scratch: &mut [Vec<f64>; 3],
    heating: f64,
    h: f64,
    seed: u64,
    step: u64,
    pool: &rayon::ThreadPool,
) -> f64 {
    let n = vel[0].len();
    let nf = n as f64;
    let sigma = (2.0 * heating * h / (3.0 * (1.0 - 1.0 / nf))).sqrt();
    // Uniform on [−√3σ, √3σ): variance σ².
    let width = 2.0 * 3f64.sqrt() * sigma;
    let key = Keyed::new(seed, Stream::Heating, step);
    let mut means = [0.0; 3];
    for (c, (g, mean)) in scratch.iter_mut().zip(means.iter_mut()).enumerate() {
        let sums: Vec<f64> = pool.install(|| {
            g.par_chunks_mut(CHUNK)
                .enumerate()
                .map(|(chunk, g)| {
                    let first = chunk * CHUNK;
                    let mut sum = 0.0;
                    for (k, g) in g.iter_mut().enumerate() {
                        let i = (first + k) as u64;
                        *g = width * (key.uniform(3 * i + c as u64) - 0.5);
                        sum += *g;
                    }
                    sum
                })
                .collect()
        });
        *mean = sums.iter().sum::<f64>() / nf;
    }
    let mut gained = 0.0;
    for ((v, g), mean) in vel.iter_mut().zip(scratch.iter()).zip(means) {
        let parts: Vec<f64> = pool.install(|| {
            v.par_chunks_mut(CHUNK)
                .zip(g.par_chunks(CHUNK))
                .map(|(v, g)| {
                    let mut e = 0.0;
                    for (v, g) in v.iter_mut().zip(g) {
                        let dv = g - mean;
                        e += *v * dv + 0.5 * dv * dv;
                        *v += dv;
                    }
                    e
                })
                .collect()
        });
        gained += parts.iter().sum::<f64>();
    }
    gained
}

/// Makes Σq exactly `target` (both on the charge grid, [`CHARGE_QUANTUM`]) by moving one quantum
/// at a time on consecutive particles from `start` (the residual is a few √N quanta).
fn restore_sum(q: &mut [f64], target: f64, start: usize) {
    let n = q.len();
    let residual = ((q.iter().sum::<f64>() - target) / CHARGE_QUANTUM).round();
    let step = residual.signum() * CHARGE_QUANTUM;
    let count = residual.abs() as usize;
    for k in 0..count {
        q[(start + k) % n] -= step;
    }
}

/// Relaxes the charges over one step by `factor` = e^{−r h} (docs/md-coupling-drive.md):
/// q_i ← q̄ + (q_i − q̄)·factor on the charge grid, q̄ the grid-rounded mean, then Σq restored
/// to its value before (exactly), so a neutral box stays neutral.
pub(crate) fn relax_charges(q: &mut [f64], factor: f64, step: u64) {
    let n = q.len();
    let total: f64 = q.iter().sum();
    let mean = quantize_charge(total / n as f64);
    q.iter_mut()
        .for_each(|q| *q = mean + quantize_charge((*q - mean) * factor));
    restore_sum(q, total, (step % n as u64) as usize);
}

/// Gaussian start charges with sample variance `variance` about a zero mean and Σq = 0 exactly
/// (on the charge grid; the variance is met to a charge quantum), from (seed, particle).
pub fn gaussian_charges(n: usize, variance: f64, seed: u64) -> Vec<f64> {
    if variance == 0.0 {
        return vec![0.0; n];
    }
    let g: Vec<f64> = (0..n as u64)
        .map(|i| normal(seed, Stream::Charge, i, 0))
        .collect();
    let mean = g.iter().sum::<f64>() / n as f64;
    let var = g.iter().map(|g| (g - mean).powi(2)).sum::<f64>() / n as f64;
    let scale = (variance / var).sqrt();
    let mut q: Vec<f64> = g
        .iter()
        .map(|g| quantize_charge((g - mean) * scale))
        .collect();
    restore_sum(&mut q, 0.0, 0);
    q
}

/// The particles' positions binned into cubic cells at least one diameter wide, so that an
/// insertion try looks at the 27 cells around it instead of every particle (the test is the
/// same distance test, so the answers are those of an all-pairs check). Boxes under three cells
/// a side keep one cell: every particle is then a candidate.
pub(crate) struct InsertionGrid {
    l: f64,
    n_side: usize,
    cells: Vec<Vec<[f64; 3]>>,
}

impl InsertionGrid {
    pub(crate) fn new(pos: [&[f64]; 3], l: f64) -> Self {
        // Cells a hair over one diameter, so rounding never puts two points closer than one
        // diameter two cells apart.
        let n_side = ((l / (1.0 + 1e-9)).floor() as usize).max(1);
        let n_side = if n_side < 3 { 1 } else { n_side };
        let mut grid = Self {
            l,
            n_side,
            cells: vec![Vec::new(); n_side * n_side * n_side],
        };
        let [x, y, z] = pos;
        for ((&x, &y), &z) in x.iter().zip(y).zip(z) {
            grid.add([x, y, z]);
        }
        grid
    }

    fn coord(&self, x: f64) -> usize {
        crate::geometry::cell_coord(wrap(x, self.l), self.n_side as f64 / self.l, self.n_side)
    }

    pub(crate) fn add(&mut self, p: [f64; 3]) {
        let [cx, cy, cz] = p.map(|x| self.coord(x));
        let n = self.n_side;
        self.cells[(cx * n + cy) * n + cz].push(p);
    }

    /// Whether `p` is at least one diameter (minimum image) from every particle.
    fn is_free(&self, p: [f64; 3]) -> bool {
        let (l, inv_l, n) = (self.l, 1.0 / self.l, self.n_side);
        let far = |q: &[f64; 3]| {
            let d = [0, 1, 2].map(|c| min_image(p[c] - q[c], l, inv_l));
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= 1.0
        };
        if n == 1 {
            return self.cells[0].iter().all(far);
        }
        let [cx, cy, cz] = p.map(|x| self.coord(x));
        let near = |c: usize| [c + n - 1, c, c + 1].map(|k| k % n);
        near(cx).iter().all(|&x| {
            near(cy).iter().all(|&y| {
                near(cz)
                    .iter()
                    .all(|&z| self.cells[(x * n + y) * n + z].iter().all(far))
            })
        })
    }
}

/// A random place at least one diameter from every particle of `grid`, for the `index`-th
/// inserted monomer at step `step` (uniform tries from (seed, index, step, try)), or `None`
/// after [`MAX_INSERTION_TRIES`] tries.
pub(crate) fn free_position(
    grid: &InsertionGrid,
    seed: u64,
    index: u64,
    step: u64,
) -> Option<[f64; 3]> {
    let l = grid.l;
    let first = step.wrapping_mul(4 * MAX_INSERTION_TRIES);
    (0..MAX_INSERTION_TRIES).find_map(|t| {
        let p = [0u64, 1, 2].map(|c| {
            let b = first.wrapping_add(4 * t + c);
            wrap(l * uniform(seed, Stream::Source, index, b), l)
        });
        grid.is_free(p).then_some(p)
    })
}

/// Maxwellian velocity at temperature `t` of the `index`-th inserted monomer.
pub(crate) fn source_velocity(t: f64, seed: u64, index: u64) -> [f64; 3] {
    let a = index | (1 << 63);
    [0u64, 1, 2].map(|c| t.sqrt() * normal(seed, Stream::Source, a, c))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cell grid answers exactly what an all-pairs test answers, near and across the
    /// periodic boundary, for boxes with one cell (L < 3) and with many.
    #[test]
    fn insertion_grid_agrees_with_the_all_pairs_test() {
        for (l, n) in [(2.5, 6), (7.0, 120), (10.3, 300)] {
            let r = |a: u64, b: u64| l * uniform(9, Stream::Source, a, b);
            let pos: [Vec<f64>; 3] = [0, 1, 2].map(|c| (0..n).map(|i| r(i, c)).collect());
            let view = [&pos[0][..], &pos[1][..], &pos[2][..]];
            let grid = InsertionGrid::new(view, l);
            let inv_l = 1.0 / l;
            let (mut free, mut taken) = (0, 0);
            for t in 0..4000u64 {
                let p = [0, 1, 2].map(|c| r(1_000_000 + t, c));
                let all_pairs = (0..n as usize).all(|i| {
                    let d = [0, 1, 2].map(|c| min_image(p[c] - pos[c][i], l, inv_l));
                    d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= 1.0
                });
                assert_eq!(grid.is_free(p), all_pairs, "L = {l}, p = {p:?}");
                if all_pairs {
                    free += 1;
                } else {
                    taken += 1;
                }
            }
            assert!(
                free > 0 && taken > 0,
                "L = {l}: both answers occur ({free}, {taken})"
            );
        }
    }
}
