//! The short-range (real-space) part of an Ewald-type splitting:
//!   E_real = ½ Σ_i Σ_j Σ_b' q_i q_j erfc(α|r_ij + bL|)/|r_ij + bL|   over |r_ij + bL| < r_c,
//! with its forces, by a cell list private to this module. Shared by the plain Ewald solver and
//! (later) mesh solvers, which split the interaction the same way.
//!
//! Each pair is computed once (half shell of neighbour cells, Newton's third law). Parallel and
//! deterministic: the cells are cut into a fixed number of slabs along x (at most
//! `MAX_SLABS`, independent of the thread count). A slab's half-shell pairs only touch particles
//! in the slab and the `reach` cell layers after it, so each slab task accumulates into its own
//! buffer for that window, sequentially; the windows are then added into the result in slab
//! order. Every particle thus receives its contributions in one fixed order, whatever the
//! number of threads.

use super::pair_kernel::{pair_sums, simd_available, PairConstants, Pairs, LANES};
use super::special::KernelTable;
use super::{Accelerations, ChargeSet};
use crate::geometry::{cell_coord, cell_image, sort_by_cell, wrap};
use rayon::prelude::*;

/// Cells per cutoff length: smaller cells waste fewer distance tests on pairs beyond r_cut
/// (runs of cells along z are scanned as one range, so small cells cost little).
const CELLS_PER_CUTOFF: f64 = 3.0;

/// Most slabs (parallel tasks) of the real-space sum; a fixed number, so results do not depend
/// on the thread count. The window buffers hold about N (1 + MAX_SLABS · reach / n_side) forces.
const MAX_SLABS: usize = 16;

/// Real-space Ewald sum with cutoff `r_cut` in a periodic cube; any `r_cut` > 0 (images beyond
/// the nearest, and a particle's own images, are included when closer than `r_cut`).
#[derive(Clone, Debug)]
pub struct RealSpace {
    box_len: f64,
    r_cut: f64,
    table: KernelTable,
    truncation: Truncation,
    /// Whether [`RealSpace::add_accelerations`] computes the energy (else it returns 0).
    energy_wanted: bool,
    /// Whether the pair arithmetic runs on AVX2 (same bits either way).
    simd: bool,
    /// Cells per side, and the half-shell neighbour rows (o_x, o_y, o_z from, o_z to): cells
    /// that can hold partners within r_cut and come after the home cell in the order
    /// (o_x, o_y, o_z) > 0; the home cell itself is handled apart (pairs j > i).
    n_side: usize,
    rows: Vec<(i64, i64, i64, i64)>,
    /// Cell layers in x after a slab that its pairs can reach.
    reach: usize,
    /// Slab boundaries in cell x-coordinates, b_0 = 0 < … < b_S = n_side.
    slab_bounds: Vec<usize>,
    /// One force buffer per slab (its window of the sorted particles).
    windows: Vec<Vec<[f64; 3]>>,
    // Scratch, rebuilt at every evaluation.
    order: Vec<usize>,
    cell_start: Vec<usize>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    qs: Vec<f64>,
    out: Vec<[f64; 3]>,
}

/// How the pair interaction ends at r_c.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cutoff {
    /// erfc(αr)/r cut at r_c: the force jumps there, so energy is not conserved exactly
    /// (the reference solver's choice: no extra error inside r_c).
    Truncated,
    /// Shifted force: f(r) − f(r_c) inside r_c, with the energy that is its integral, so the
    /// force is minus the gradient of the energy and both vanish continuously at r_c
    /// (docs/md-coulomb-mesh.md; the extra error is in `estimate::real_space_error_shifted`).
    ShiftedForce,
}

/// The shift constants for unit charges: force magnitude and energy at r_c (zero when the
/// sum is only truncated).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Truncation {
    force_at_cut: f64,
    energy_at_cut: f64,
}

impl RealSpace {
    /// `alpha` is the Ewald splitting parameter; `n_particles` only sizes the cell grid.
    pub fn new(box_len: f64, alpha: f64, r_cut: f64, n_particles: usize) -> Self {
        Self::with_cutoff(box_len, alpha, r_cut, n_particles, Cutoff::Truncated)
    }

    /// As [`RealSpace::new`] with the given treatment of the cutoff.
    pub fn with_cutoff(
        box_len: f64,
        alpha: f64,
        r_cut: f64,
        n_particles: usize,
        cutoff: Cutoff,
    ) -> Self {
        let truncation = match cutoff {
            Cutoff::Truncated => Truncation {
                force_at_cut: 0.0,
                energy_at_cut: 0.0,
            },
            Cutoff::ShiftedForce => Truncation {
                force_at_cut: super::special::screened_force(alpha, r_cut),
                energy_at_cut: super::special::screened_potential(alpha, r_cut),
            },
        };
        // Cells at least r_cut/CELLS_PER_CUTOFF wide, and not many more cells than particles.
        let by_cutoff = (CELLS_PER_CUTOFF * box_len / r_cut).floor().max(1.0);
        let by_count = (2.0 * n_particles as f64).cbrt().ceil().max(1.0);
        let n_side = by_cutoff.min(by_count) as usize;
        let cell_len = box_len / n_side as f64;
        let reach = (r_cut / cell_len).ceil() as i64;
        // Cells o that can hold a partner: the closest points of the home cell and of cell o
        // are h·sqrt(Σ max(|o_a| − 1, 0)²) apart. Along z they form one run per (o_x, o_y),
        // which is contiguous in the cell-sorted arrays.
        let gap2 = |o: i64| (((o.abs() - 1).max(0) as f64) * cell_len).powi(2);
        let mut rows = Vec::new();
        for ox in 0..=reach {
            for oy in -reach..=reach {
                if ox == 0 && oy < 0 {
                    continue;
                }
                let oz_max = (0..=reach)
                    .take_while(|&oz| gap2(ox) + gap2(oy) + gap2(oz) < r_cut * r_cut)
                    .last();
                match oz_max {
                    Some(m) if ox == 0 && oy == 0 && m >= 1 => rows.push((0, 0, 1, m)),
                    Some(m) if ox != 0 || oy != 0 => rows.push((ox, oy, -m, m)),
                    _ => {}
                }
            }
        }
        let slabs = n_side.min(MAX_SLABS);
        let slab_bounds = (0..=slabs).map(|k| k * n_side / slabs).collect();
        Self {
            box_len,
            r_cut,
            table: KernelTable::new(alpha, r_cut),
            truncation,
            energy_wanted: true,
            simd: simd_available(),
            n_side,
            rows,
            reach: reach as usize,
            slab_bounds,
            windows: vec![Vec::new(); slabs],
            order: Vec::new(),
            cell_start: Vec::new(),
            xs: Vec::new(),
            ys: Vec::new(),
            zs: Vec::new(),
            qs: Vec::new(),
            out: Vec::new(),
        }
    }

    pub fn r_cut(&self) -> f64 {
        self.r_cut
    }

    /// Skips the energy (≈ a third of the pair arithmetic) until asked for again: for the
    /// inner steps of multiple time stepping, whose energies nobody can observe.
    pub fn set_energy_wanted(&mut self, wanted: bool) {
        self.energy_wanted = wanted;
    }

    /// Cell of a coordinate already wrapped into [0, L) (non-finite input lands in cell 0).
    fn cell_coord(&self, x: f64) -> usize {
        cell_coord(x, self.n_side as f64 / self.box_len, self.n_side)
    }

    fn wrap(&self, x: f64) -> f64 {
        wrap(x, self.box_len)
    }

    /// Counting sort of the particles into cells (stable, so deterministic).
    fn sort_into_cells(&mut self, p: ChargeSet<'_>) {
        let n = p.q.len();
        let ns = self.n_side;
        let n_cells = ns * ns * ns;
        let cells: Vec<usize> = (0..n)
            .map(|i| {
                let (cx, cy, cz) = (
                    self.cell_coord(self.wrap(p.x[i])),
                    self.cell_coord(self.wrap(p.y[i])),
                    self.cell_coord(self.wrap(p.z[i])),
                );
                (cx * ns + cy) * ns + cz
            })
            .collect();
        sort_by_cell(&cells, n_cells, &mut self.cell_start, &mut self.order);
        self.xs = self.order.iter().map(|&i| self.wrap(p.x[i])).collect();
        self.ys = self.order.iter().map(|&i| self.wrap(p.y[i])).collect();
        self.zs = self.order.iter().map(|&i| self.wrap(p.z[i])).collect();
        self.qs = self.order.iter().map(|&i| p.q[i]).collect();
    }

    /// Adds `prefactor ×` the real-space forces to `acc` and returns `prefactor × E_real`.
    pub fn add_accelerations(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        acc: &mut Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        self.sort_into_cells(particles);
        let n = particles.q.len();
        self.out.clear();
        self.out.resize(n, [0.0; 3]);
        let ns = self.n_side;
        let view = CellView {
            box_len: self.box_len,
            r_cut2: self.r_cut * self.r_cut,
            n_side: ns as i64,
            rows: &self.rows,
            table: &self.table,
            truncation: self.truncation,
            simd: self.simd,
            r_cut: self.r_cut,
            cell_start: &self.cell_start,
            xs: &self.xs,
            ys: &self.ys,
            zs: &self.zs,
            qs: &self.qs,
        };
        let bounds = &self.slab_bounds;
        let energy_wanted = self.energy_wanted;
        // First sorted particle of cell layer x (cells are sorted x-major).
        let first_of = |x: usize| self.cell_start[x * ns * ns];
        // Window of slab k: cell layers [b_k, b_{k+1} + reach) (mod n_side), as a start
        // particle and a length.
        let window = |k: usize| {
            let layers = (bounds[k + 1] - bounds[k] + self.reach).min(ns);
            let (start, end) = (bounds[k], bounds[k] + layers);
            let len = if end <= ns {
                first_of(end) - first_of(start)
            } else {
                n - first_of(start) + first_of(end - ns)
            };
            (first_of(start), len)
        };
        for (k, buf) in self.windows.iter_mut().enumerate() {
            buf.clear();
            buf.resize(window(k).1, [0.0; 3]);
        }
        let energies: Vec<f64> = pool.install(|| {
            self.windows
                .par_iter_mut()
                .enumerate()
                .map(|(k, buf)| {
                    let mut w = Window {
                        start: window(k).0,
                        n,
                        buf,
                    };
                    if energy_wanted {
                        view.slab_forces::<true>(bounds[k]..bounds[k + 1], &mut w)
                    } else {
                        view.slab_forces::<false>(bounds[k]..bounds[k + 1], &mut w)
                    }
                })
                .collect()
        });
        let mut energy = 0.0;
        for e in energies {
            energy += e;
        }
        for (k, buf) in self.windows.iter().enumerate() {
            let start = window(k).0;
            for (l, f) in buf.iter().enumerate() {
                let o = &mut self.out[(start + l) % n];
                o[0] += f[0];
                o[1] += f[1];
                o[2] += f[2];
            }
        }
        for (p, &i) in self.order.iter().enumerate() {
            let [fx, fy, fz] = self.out[p];
            acc.ax[i] += prefactor * fx;
            acc.ay[i] += prefactor * fy;
            acc.az[i] += prefactor * fz;
        }
        prefactor * energy
    }
}

/// The force buffer of one slab task: sorted particles `start`, `start + 1`, … (mod n).
struct Window<'a> {
    start: usize,
    n: usize,
    buf: &'a mut [[f64; 3]],
}

impl Window<'_> {
    #[inline]
    fn add(&mut self, p: usize, f: [f64; 3]) {
        let l = if p >= self.start {
            p - self.start
        } else {
            p + self.n - self.start
        };
        let slot = &mut self.buf[l];
        slot[0] += f[0];
        slot[1] += f[1];
        slot[2] += f[2];
    }
}

/// Read-only view of the sorted particles shared by the cell tasks.
struct CellView<'a> {
    box_len: f64,
    r_cut2: f64,
    n_side: i64,
    rows: &'a [(i64, i64, i64, i64)],
    table: &'a KernelTable,
    truncation: Truncation,
    simd: bool,
    r_cut: f64,
    cell_start: &'a [usize],
    xs: &'a [f64],
    ys: &'a [f64],
    zs: &'a [f64],
    qs: &'a [f64],
}

/// Per-task buffers: the neighbour cells of the current cell, and one particle's candidates.
#[derive(Default)]
struct Scratch {
    /// (first, end, shift x, shift y, shift z) per neighbour cell.
    neighbours: Vec<(usize, usize, [f64; 3])>,
    dx: Vec<f64>,
    dy: Vec<f64>,
    dz: Vec<f64>,
    s: Vec<f64>,
    q: Vec<f64>,
    j: Vec<usize>,
}

impl CellView<'_> {
    /// All half-shell pairs of the cells with x-coordinate in `slab`: forces on both partners
    /// added to `region`; returns the pair energy.
    fn slab_forces<const ENERGY: bool>(
        &self,
        slab: std::ops::Range<usize>,
        region: &mut Window<'_>,
    ) -> f64 {
        let ns = self.n_side as usize;
        let mut scratch = Scratch::default();
        let mut energy = 0.0;
        for cx in slab {
            for cell in cx * ns * ns..(cx + 1) * ns * ns {
                energy += self.cell_forces::<ENERGY>(cell, region, &mut scratch);
            }
        }
        energy
    }

    /// Pairs of the particles in `cell` with later particles of the cell and with the
    /// half-shell neighbour cells.
    fn cell_forces<const ENERGY: bool>(
        &self,
        cell: usize,
        region: &mut Window<'_>,
        scratch: &mut Scratch,
    ) -> f64 {
        let ns = self.n_side;
        let c = cell as i64;
        let (cx, cy, cz) = (c / (ns * ns), (c / ns) % ns, c % ns);
        let (first, end) = (self.cell_start[cell], self.cell_start[cell + 1]);
        if first == end {
            return 0.0;
        }
        scratch.neighbours.clear();
        for &(ox, oy, oz_lo, oz_hi) in self.rows {
            let (nx, sx) = wrap_cell(cx + ox, ns, self.box_len);
            let (ny, sy) = wrap_cell(cy + oy, ns, self.box_len);
            let row = (nx * ns + ny) * ns;
            let (z_lo, z_hi) = (cz + oz_lo, cz + oz_hi);
            // One contiguous run of cells per periodic image of the row.
            for image in cell_image(z_lo, ns)..=cell_image(z_hi, ns) {
                let first_z = z_lo.max(image * ns) - image * ns;
                let last_z = z_hi.min(image * ns + ns - 1) - image * ns;
                let j0 = self.cell_start[(row + first_z) as usize];
                let j1 = self.cell_start[(row + last_z + 1) as usize];
                if j1 > j0 {
                    scratch
                        .neighbours
                        .push((j0, j1, [sx, sy, image as f64 * self.box_len]));
                }
            }
        }
        let capacity = (end - first)
            + scratch
                .neighbours
                .iter()
                .map(|(a, b, _)| b - a)
                .sum::<usize>();
        // LANES slots beyond the candidates pad the last group of the pair arithmetic.
        let padded_capacity = capacity + LANES;
        for buf in [
            &mut scratch.dx,
            &mut scratch.dy,
            &mut scratch.dz,
            &mut scratch.s,
            &mut scratch.q,
        ] {
            buf.resize(padded_capacity.max(buf.len()), 0.0);
        }
        scratch.j.resize(padded_capacity.max(scratch.j.len()), 0);
        let last = capacity - 1;
        let mut energy = 0.0;
        for i in first..end {
            let (xi, yi, zi, qi) = (self.xs[i], self.ys[i], self.zs[i], self.qs[i]);
            let (bx, by, bz) = (
                &mut scratch.dx[..padded_capacity],
                &mut scratch.dy[..padded_capacity],
                &mut scratch.dz[..padded_capacity],
            );
            let (bs, bq, bj) = (
                &mut scratch.s[..padded_capacity],
                &mut scratch.q[..padded_capacity],
                &mut scratch.j[..padded_capacity],
            );
            // Gather the partners within r_cut without branching on the distance: the later
            // particles of the home cell, then the neighbour runs.
            let mut count = 0;
            let home = (i + 1, end, [0.0; 3]);
            for &(j0, j1, [sx, sy, sz]) in std::iter::once(&home).chain(&scratch.neighbours) {
                for j in j0..j1 {
                    let dx = self.xs[j] + sx - xi;
                    let dy = self.ys[j] + sy - yi;
                    let dz = self.zs[j] + sz - zi;
                    let s = dx * dx + dy * dy + dz * dz;
                    // `count` never exceeds the number of candidates seen so far (< capacity).
                    let slot = count.min(last);
                    bx[slot] = dx;
                    by[slot] = dy;
                    bz[slot] = dz;
                    bs[slot] = s;
                    bq[slot] = self.qs[j];
                    bj[slot] = j;
                    // s = 0 would be a particle coinciding with another: skipped.
                    count += usize::from((s < self.r_cut2) & (s > 0.0));
                }
            }
            // Shifted force: f(r) − f_c along r̂, energy U(r) − U_c + (r − r_c) f_c (both zero
            // for a plain truncation, which then computes exactly the unshifted values), in
            // groups of LANES pairs; the padding pairs have q = 0 and add ±0.
            let padded = count.div_ceil(LANES) * LANES;
            for m in count..padded {
                bs[m] = 0.5 * self.r_cut2;
                bq[m] = 0.0;
                bx[m] = 0.0;
                by[m] = 0.0;
                bz[m] = 0.0;
            }
            let [fx, fy, fz, e] = pair_sums::<ENERGY>(
                self.table,
                PairConstants {
                    q_i: qi,
                    force_at_cut: self.truncation.force_at_cut,
                    energy_at_cut: self.truncation.energy_at_cut,
                    r_cut: self.r_cut,
                },
                Pairs {
                    s: &bs[..padded],
                    q: &bq[..padded],
                    dx: &mut bx[..padded],
                    dy: &mut by[..padded],
                    dz: &mut bz[..padded],
                },
                self.simd,
            );
            // Each partner appears once per particle i: the scatter order does not matter.
            for m in 0..count {
                region.add(bj[m], [bx[m], by[m], bz[m]]);
            }
            energy += e;
            region.add(i, [fx, fy, fz]);
        }
        energy
    }
}

/// Cell index in [0, n) of a possibly out-of-range cell coordinate, and the shift of its image.
#[inline]
fn wrap_cell(c: i64, n: i64, box_len: f64) -> (i64, f64) {
    let image = cell_image(c, n);
    (c - image * n, image as f64 * box_len)
}
