//! Verlet neighbour list with a skin, built from a cell grid (all pairs in tiny boxes). The list is
//! *half*: each pair (i, j) appears once, under its lower index i, and every particle's partners
//! are sorted by index, so the contact pass visits pairs in a fixed order whatever the thread
//! count. The integrator rebuilds it only when some particle has moved more than skin/2 since the
//! last build ([`VerletList::rebuild_threshold2`], [`VerletList::reference_positions`]).
//!
//! A build sorts the particles by cell (positions copied into cell order, so that a cell's
//! neighbours are contiguous in memory) and tests every particle against the later particles of
//! its cell and the 13 cells of the forward half shell, as runs of consecutive cells along z; the
//! pairs found are then put in (i, j) order by a counting sort on i. The list's content and order
//! depend only on the positions, not on how the cells were split among threads.

use crate::geometry::{min_image, neighbour_cell, sort_by_cell, sort_by_cell_with, CellGrid};
use rayon::prelude::*;

/// Particles per parallel work item (fixed, so that results do not depend on the thread count).
pub const CHUNK: usize = 512;

/// Default skin (diameters) beyond the contact range 1.
pub const DEFAULT_SKIN: f64 = 0.5;

/// The rows (o_x, o_y) of the forward half shell besides the home row, whose three cells
/// o_z ∈ {−1, 0, 1} all come after the home cell; in the home row only o_z = +1 does.
const FORWARD_ROWS: [(i32, i32); 4] = [(0, 1), (1, -1), (1, 0), (1, 1)];

#[derive(Clone, Debug)]
pub struct VerletList {
    /// Interaction range of the list, 1 + skin.
    range: f64,
    skin: f64,
    /// The skin asked for (the one in use may be shrunk to fit the box).
    requested_skin: f64,
    /// CSR: partners of i are `partners[offsets[i]..offsets[i+1]]`, and `owners` holds i at
    /// those slots (so that passes over the pairs need no loop per particle).
    offsets: Vec<u32>,
    partners: Vec<u32>,
    owners: Vec<u32>,
    /// Positions at the last build.
    ref_pos: [Vec<f64>; 3],
    builds: u64,
    scratch: Scratch,
}

/// Buffers of a build, kept between builds.
#[derive(Clone, Debug, Default)]
struct Scratch {
    cell: Vec<u32>,
    cell_start: Vec<u32>,
    /// Particle of every cell-ordered slot, and the positions in slot order.
    order: Vec<u32>,
    sorted: [Vec<f64>; 3],
    /// The pairs found, as (lower, higher) particle indices.
    lower: Vec<u32>,
    higher: Vec<u32>,
}

impl VerletList {
    /// An empty list for a box of edge `l`; the skin is shrunk where needed so that the list
    /// range stays below L/2 (minimum image).
    pub fn new(l: f64, skin: f64) -> Self {
        let requested_skin = skin;
        let skin = Self::fitted_skin(l, skin);
        Self {
            range: 1.0 + skin,
            skin,
            requested_skin,
            offsets: vec![0],
            partners: Vec::new(),
            owners: Vec::new(),
            ref_pos: [Vec::new(), Vec::new(), Vec::new()],
            builds: 0,
            scratch: Scratch::default(),
        }
    }

    /// Partners j > i of particle i within the list range, ascending.
    pub fn partners(&self, i: usize) -> &[u32] {
        &self.partners[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// The pairs (i, j) of the particles i in `first..end`, as the slices (i…, j…), in
    /// ascending (i, j) order.
    pub fn pairs_of(&self, first: usize, end: usize) -> (&[u32], &[u32]) {
        let slots = self.offsets[first] as usize..self.offsets[end] as usize;
        (&self.owners[slots.clone()], &self.partners[slots])
    }

    /// Number of builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    fn fitted_skin(l: f64, skin: f64) -> f64 {
        skin.min(0.999 * (0.5 * l - 1.0)).max(0.0)
    }

    /// Refits the skin to a new box edge `l` (a dilution changed it); the next [`Self::build`]
    /// must be for that box.
    pub fn set_box(&mut self, l: f64) {
        self.skin = Self::fitted_skin(l, self.requested_skin);
        self.range = 1.0 + self.skin;
    }

    /// Interaction range of the list, 1 + skin.
    pub fn range(&self) -> f64 {
        self.range
    }

    /// Squared displacement beyond which the list must be rebuilt, (skin/2)².
    pub fn rebuild_threshold2(&self) -> f64 {
        0.25 * self.skin * self.skin
    }

    /// Positions at the last build (empty before the first).
    pub fn reference_positions(&self) -> [&[f64]; 3] {
        [&self.ref_pos[0], &self.ref_pos[1], &self.ref_pos[2]]
    }

    /// Rebuilds the list from wrapped positions.
    pub fn build(&mut self, pos: [&[f64]; 3], l: f64, pool: &rayon::ThreadPool) {
        let n = pos[0].len();
        let r2max = self.range * self.range;
        let inv_l = 1.0 / l;
        let sc = &mut self.scratch;
        sc.lower.clear();
        sc.higher.clear();
        match CellGrid::new(l, self.range) {
            Some(grid) => {
                let [x, y, z] = pos;
                sc.cell.clear();
                let order = &mut sc.order;
                pool.install(|| {
                    sc.cell.par_extend(
                        (0..n)
                            .into_par_iter()
                            .map(|i| grid.cell_of(x[i], y[i], z[i]) as u32),
                    )
                });
                sort_by_cell(&sc.cell, grid.n_cells(), &mut sc.cell_start, order);
                let order = &sc.order;
                pool.install(|| {
                    sc.sorted.par_iter_mut().zip(pos).for_each(|(sorted, p)| {
                        sorted.clear();
                        sorted.extend(order.iter().map(|&i| p[i as usize]));
                    })
                });
                let layers: Vec<Vec<u64>> = {
                    let half_shell = HalfShell {
                        per_side: grid.per_side(),
                        start: &sc.cell_start,
                        order: &sc.order,
                        pos: [&sc.sorted[0], &sc.sorted[1], &sc.sorted[2]],
                        l,
                        inv_l,
                        r2max,
                    };
                    pool.install(|| {
                        (0..grid.per_side())
                            .into_par_iter()
                            .map(|cx| half_shell.layer_pairs(cx))
                            .collect()
                    })
                };
                for pairs in &layers {
                    sc.lower.extend(pairs.iter().map(|&k| (k >> 32) as u32));
                    sc.higher.extend(pairs.iter().map(|&k| k as u32));
                }
            }
            None => {
                let [x, y, z] = pos;
                for i in 0..n {
                    for j in i + 1..n {
                        let dx = min_image(x[i] - x[j], l, inv_l);
                        let dy = min_image(y[i] - y[j], l, inv_l);
                        let dz = min_image(z[i] - z[j], l, inv_l);
                        if dx * dx + dy * dy + dz * dz < r2max {
                            sc.lower.push(i as u32);
                            sc.higher.push(j as u32);
                        }
                    }
                }
            }
        }
        // Pairs by lower index (stable), then every particle's few partners ascending.
        let pairs = sc.lower.len();
        self.partners.resize(pairs, 0);
        self.owners.resize(pairs, 0);
        let (partners, owners, higher) = (&mut self.partners, &mut self.owners, &sc.higher);
        sort_by_cell_with(&sc.lower, n, &mut self.offsets, |k, slot| {
            partners[slot] = higher[k];
        });
        // Per chunk of particles (on the pool): their slots, cut off the fronts of the arrays.
        let offsets = &self.offsets;
        let mut pieces = Vec::with_capacity(n.div_ceil(CHUNK));
        let (mut owners_rest, mut partners_rest) = (&mut owners[..], &mut partners[..]);
        for first in (0..n).step_by(CHUNK) {
            let end = (first + CHUNK).min(n);
            let len = (offsets[end] - offsets[first]) as usize;
            let (o, o_rest) = std::mem::take(&mut owners_rest).split_at_mut(len);
            let (p, p_rest) = std::mem::take(&mut partners_rest).split_at_mut(len);
            (owners_rest, partners_rest) = (o_rest, p_rest);
            pieces.push((first..end, o, p));
        }
        let ref_pos = &mut self.ref_pos;
        pool.install(|| {
            pieces
                .into_par_iter()
                .for_each(|(range, owners, partners)| {
                    let base = offsets[range.start] as usize;
                    for i in range {
                        let slots = offsets[i] as usize - base..offsets[i + 1] as usize - base;
                        owners[slots.clone()].fill(i as u32);
                        if slots.len() > 1 {
                            partners[slots].sort_unstable();
                        }
                    }
                });
            ref_pos.par_iter_mut().zip(pos).for_each(|(r, p)| {
                r.clear();
                r.extend_from_slice(p);
            });
        });
        self.builds += 1;
    }
}

/// The cell-sorted particles of one build, for the half-shell pair search.
struct HalfShell<'a> {
    per_side: usize,
    start: &'a [u32],
    order: &'a [u32],
    /// Positions in slot (cell) order.
    pos: [&'a [f64]; 3],
    l: f64,
    inv_l: f64,
    r2max: f64,
}

impl HalfShell<'_> {
    /// Pairs within range (keys lower << 32 | higher) of the particles in cell layer `cx` with
    /// the later particles of their cell and with their forward half shell.
    fn layer_pairs(&self, cx: usize) -> Vec<u64> {
        let p = self.per_side;
        let mut out = Vec::new();
        // Slot ranges of the cells z_lo..=z_hi (z_lo ≤ z_hi) of a row.
        let run = |row: usize, z_lo: usize, z_hi: usize| {
            (
                self.start[row + z_lo] as usize,
                self.start[row + z_hi + 1] as usize,
            )
        };
        for cy in 0..p {
            for cz in 0..p {
                let home_row = (cx * p + cy) * p;
                let (first, end) = run(home_row, cz, cz);
                if first == end {
                    continue;
                }
                // At most 1 + 2·4 runs: rows whose three z cells wrap split in two.
                let mut runs = [(0, 0); 9];
                runs[0] = run(home_row, neighbour_cell(cz, 1, p), neighbour_cell(cz, 1, p));
                let mut count = 1;
                for (ox, oy) in FORWARD_ROWS {
                    let row = (neighbour_cell(cx, ox, p) * p + neighbour_cell(cy, oy, p)) * p;
                    if cz == 0 {
                        runs[count] = run(row, p - 1, p - 1);
                        runs[count + 1] = run(row, 0, 1);
                        count += 2;
                    } else if cz + 1 == p {
                        runs[count] = run(row, cz - 1, cz);
                        runs[count + 1] = run(row, 0, 0);
                        count += 2;
                    } else {
                        runs[count] = run(row, cz - 1, cz + 1);
                        count += 1;
                    }
                }
                for a in first..end {
                    let home = std::iter::once((a + 1, end));
                    for (b0, b1) in home.chain(runs[..count].iter().copied()) {
                        for b in b0..b1 {
                            self.test(a, b, &mut out);
                        }
                    }
                }
            }
        }
        out
    }

    #[inline]
    fn test(&self, a: usize, b: usize, out: &mut Vec<u64>) {
        let [x, y, z] = self.pos;
        let (l, inv_l) = (self.l, self.inv_l);
        let dx = min_image(x[a] - x[b], l, inv_l);
        let dy = min_image(y[a] - y[b], l, inv_l);
        let dz = min_image(z[a] - z[b], l, inv_l);
        if dx * dx + dy * dy + dz * dz < self.r2max {
            let (i, j) = (self.order[a], self.order[b]);
            let (lo, hi) = if i < j { (i, j) } else { (j, i) };
            out.push((u64::from(lo) << 32) | u64::from(hi));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::md::rng::{Counter, Stream};

    /// The list of `n` random positions in a box of edge `l` equals the brute-force pairs
    /// within 1 + skin, under their lower index, ascending, with matching owners.
    fn check_against_brute_force(n: usize, l: f64, threads: usize) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut rng = Counter::new(1, Stream::Insertion, n as u64);
        let pos: Vec<Vec<f64>> = (0..3)
            .map(|_| (0..n).map(|_| rng.uniform() * l).collect())
            .collect();
        let p = [&pos[0][..], &pos[1][..], &pos[2][..]];
        let mut list = VerletList::new(l, 0.5);
        list.build(p, l, &pool);
        let inv = 1.0 / l;
        let mut all = Vec::new();
        for i in 0..n {
            let brute: Vec<u32> = (0..n as u32)
                .filter(|&j| {
                    let j = j as usize;
                    j > i
                        && (0..3)
                            .map(|c| min_image(p[c][i] - p[c][j], l, inv).powi(2))
                            .sum::<f64>()
                            < 1.5 * 1.5
                })
                .collect();
            assert_eq!(list.partners(i), &brute[..], "particle {i}");
            all.extend(brute.iter().map(|&j| (i as u32, j)));
        }
        assert!(all.len() > n / 2, "the test sees pairs: {}", all.len());
        let (owners, partners) = list.pairs_of(0, n);
        let listed: Vec<(u32, u32)> = owners.iter().copied().zip(partners.to_vec()).collect();
        assert_eq!(listed, all);
        assert_eq!(list.reference_positions(), p);
    }

    #[test]
    fn cell_list_equals_all_pairs_above_the_diagonal() {
        // 6 cells per side, and the smallest grid (3 per side, where the half shell wraps onto
        // itself in every direction).
        check_against_brute_force(700, 9.0, 2);
        check_against_brute_force(300, 4.6, 1);
    }

    #[test]
    fn small_box_uses_all_pairs() {
        // Fewer than 3 cells of 1.5 per side: the all-pairs path.
        assert!(CellGrid::new(4.4, 1.5).is_none());
        check_against_brute_force(120, 4.4, 2);
    }
}
