//! The short-range (real-space) part of an Ewald-type splitting:
//!   E_real = ½ Σ_i Σ_j Σ_b' q_i q_j erfc(α|r_ij + bL|)/|r_ij + bL|   over |r_ij + bL| < r_c,
//! with its forces, by a cell list private to this module. Shared by the plain Ewald solver and
//! (later) mesh solvers, which split the interaction the same way.
//!
//! Every particle's force is summed by one task in a fixed order (neighbour cells in a fixed
//! order, partners in cell-sorted order), and the energy is summed sequentially, so the result
//! does not depend on the number of threads. Pairs are visited from both sides (no Newton's
//! third law), which is what makes the per-particle sums independent.

use super::special::KernelTable;
use super::{Accelerations, ChargeSet};
use rayon::prelude::*;

/// Cells per cutoff length: smaller cells waste fewer distance tests on pairs beyond r_cut
/// (runs of cells along z are scanned as one range, so small cells cost little).
const CELLS_PER_CUTOFF: f64 = 5.0;

/// Real-space Ewald sum with cutoff `r_cut` in a periodic cube; any `r_cut` > 0 (images beyond
/// the nearest, and a particle's own images, are included when closer than `r_cut`).
#[derive(Clone, Debug)]
pub struct RealSpace {
    box_len: f64,
    r_cut: f64,
    table: KernelTable,
    /// Cells per side, and the neighbour rows: (o_x, o_y, o_z max) such that cells
    /// (o_x, o_y, o_z) with |o_z| ≤ o_z max can hold partners within r_cut.
    n_side: usize,
    rows: Vec<(i64, i64, i64)>,
    // Scratch, rebuilt at every evaluation.
    order: Vec<usize>,
    cell_start: Vec<usize>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    qs: Vec<f64>,
    out: Vec<[f64; 4]>,
}

impl RealSpace {
    /// `alpha` is the Ewald splitting parameter; `n_particles` only sizes the cell grid.
    pub fn new(box_len: f64, alpha: f64, r_cut: f64, n_particles: usize) -> Self {
        // Cells at least r_cut/3 wide, and not many more cells than particles.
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
        for ox in -reach..=reach {
            for oy in -reach..=reach {
                let oz_max = (0..=reach)
                    .take_while(|&oz| gap2(ox) + gap2(oy) + gap2(oz) < r_cut * r_cut)
                    .last();
                if let Some(oz_max) = oz_max {
                    rows.push((ox, oy, oz_max));
                }
            }
        }
        Self {
            box_len,
            r_cut,
            table: KernelTable::new(alpha, r_cut),
            n_side,
            rows,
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

    /// Cell of a coordinate already wrapped into [0, L) (non-finite input lands in cell 0).
    fn cell_coord(&self, x: f64) -> usize {
        ((x * self.n_side as f64 / self.box_len) as usize).min(self.n_side - 1)
    }

    fn wrap(&self, x: f64) -> f64 {
        let w = x.rem_euclid(self.box_len);
        if w >= self.box_len {
            0.0
        } else {
            w
        }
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
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &cells {
            self.cell_start[c + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        let mut fill = self.cell_start[..n_cells].to_vec();
        self.order.clear();
        self.order.resize(n, 0);
        for (i, &c) in cells.iter().enumerate() {
            self.order[fill[c]] = i;
            fill[c] += 1;
        }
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
        self.out.resize(n, [0.0; 4]);
        // One output slice per cell (cells are contiguous in sorted order).
        let mut slices: Vec<&mut [[f64; 4]]> = Vec::with_capacity(self.cell_start.len() - 1);
        let mut rest: &mut [[f64; 4]] = &mut self.out;
        for w in self.cell_start.windows(2) {
            let (head, tail) = rest.split_at_mut(w[1] - w[0]);
            slices.push(head);
            rest = tail;
        }
        let view = CellView {
            box_len: self.box_len,
            r_cut2: self.r_cut * self.r_cut,
            n_side: self.n_side as i64,
            rows: &self.rows,
            table: &self.table,
            cell_start: &self.cell_start,
            xs: &self.xs,
            ys: &self.ys,
            zs: &self.zs,
            qs: &self.qs,
        };
        pool.install(|| {
            slices
                .into_par_iter()
                .enumerate()
                .for_each_init(Scratch::default, |scratch, (cell, out)| {
                    view.cell_forces(cell, out, scratch)
                });
        });
        let mut energy = 0.0;
        for (p, &i) in self.order.iter().enumerate() {
            let [fx, fy, fz, e] = self.out[p];
            acc.ax[i] += prefactor * fx;
            acc.ay[i] += prefactor * fy;
            acc.az[i] += prefactor * fz;
            energy += e;
        }
        0.5 * prefactor * energy
    }
}

/// Read-only view of the sorted particles shared by the cell tasks.
struct CellView<'a> {
    box_len: f64,
    r_cut2: f64,
    n_side: i64,
    rows: &'a [(i64, i64, i64)],
    table: &'a KernelTable,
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
}

impl CellView<'_> {
    /// Forces (without the prefactor) and pair energies (counted from this side) of the
    /// particles in `cell`, written to `out` as [fx, fy, fz, e].
    fn cell_forces(&self, cell: usize, out: &mut [[f64; 4]], scratch: &mut Scratch) {
        let ns = self.n_side;
        let c = cell as i64;
        let (cx, cy, cz) = (c / (ns * ns), (c / ns) % ns, c % ns);
        let first = self.cell_start[cell];
        scratch.neighbours.clear();
        for &(ox, oy, oz_max) in self.rows {
            let (nx, sx) = wrap_cell(cx + ox, ns, self.box_len);
            let (ny, sy) = wrap_cell(cy + oy, ns, self.box_len);
            let row = (nx * ns + ny) * ns;
            let (z_lo, z_hi) = (cz - oz_max, cz + oz_max);
            // One contiguous run of cells per periodic image of the row.
            for image in z_lo.div_euclid(ns)..=z_hi.div_euclid(ns) {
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
        let capacity: usize = scratch.neighbours.iter().map(|(a, b, _)| b - a).sum();
        for buf in [
            &mut scratch.dx,
            &mut scratch.dy,
            &mut scratch.dz,
            &mut scratch.s,
            &mut scratch.q,
        ] {
            buf.resize(capacity.max(buf.len()), 0.0);
        }
        for (k, o) in out.iter_mut().enumerate() {
            let i = first + k;
            let (xi, yi, zi, qi) = (self.xs[i], self.ys[i], self.zs[i], self.qs[i]);
            // Gather the partners within r_cut without branching on the distance.
            let mut count = 0;
            let last = capacity.saturating_sub(1);
            let (bx, by, bz) = (
                &mut scratch.dx[..capacity],
                &mut scratch.dy[..capacity],
                &mut scratch.dz[..capacity],
            );
            let (bs, bq) = (&mut scratch.s[..capacity], &mut scratch.q[..capacity]);
            for &(j0, j1, [sx, sy, sz]) in &scratch.neighbours {
                let (xj, yj, zj, qj) = (
                    &self.xs[j0..j1],
                    &self.ys[j0..j1],
                    &self.zs[j0..j1],
                    &self.qs[j0..j1],
                );
                for (((&xj, &yj), &zj), &qj) in xj.iter().zip(yj).zip(zj).zip(qj) {
                    let dx = xj + sx - xi;
                    let dy = yj + sy - yi;
                    let dz = zj + sz - zi;
                    let s = dx * dx + dy * dy + dz * dz;
                    // `count` never exceeds the number of candidates seen so far (< capacity).
                    let slot = count.min(last);
                    bx[slot] = dx;
                    by[slot] = dy;
                    bz[slot] = dz;
                    bs[slot] = s;
                    bq[slot] = qj;
                    // s = 0 only for the particle itself (coincident particles are excluded).
                    count += usize::from(s < self.r_cut2 && s > 0.0);
                }
            }
            let (mut fx, mut fy, mut fz, mut e) = (0.0, 0.0, 0.0, 0.0);
            for ((((&s, &qj), &dx), &dy), &dz) in bs[..count]
                .iter()
                .zip(&bq[..count])
                .zip(&bx[..count])
                .zip(&by[..count])
                .zip(&bz[..count])
            {
                let r_inv = 1.0 / s.sqrt();
                let (g, h) = self.table.eval(s);
                let f = qj * (r_inv * r_inv * r_inv - h);
                fx -= f * dx;
                fy -= f * dy;
                fz -= f * dz;
                e += qj * (r_inv - g);
            }
            *o = [qi * fx, qi * fy, qi * fz, qi * e];
        }
    }
}

/// Cell index in [0, n) of a possibly out-of-range cell coordinate, and the shift of its image.
#[inline]
fn wrap_cell(c: i64, n: i64, box_len: f64) -> (i64, f64) {
    (c.rem_euclid(n), c.div_euclid(n) as f64 * box_len)
}
