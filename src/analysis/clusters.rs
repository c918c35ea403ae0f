//! Cluster identification under periodic boundaries: a cell list finds every pair of monomer
//! centres at distance ≤ the cutoff, a disjoint-set forest (union by size, full path compression)
//! joins them transitively.
//!
//! The cell list is a grid of (y, z) columns at least a cutoff wide, each cut into x-bins; one
//! counting sort puts the monomers in column-then-bin order. Every monomer is tested against the
//! slots of its own column and of 4 of the 8 neighbour columns (a half stencil) that lie in the
//! x-bins within a cutoff of it: one contiguous slot range per column (two across the boundary in
//! x), tested in fixed-width branch-free passes. The minimum image is only taken for ranges that
//! can straddle the periodic boundary; elsewhere the plain difference is the same floating-point
//! value. See docs/analysis-benchmark.md for the measured speed.
//!
//! When geometry is wanted the forest also carries, for every node, its displacement from its
//! parent in unwrapped space (a "weighted" union-find). Each bond contributes its minimum-image
//! vector, so after the pass every monomer's unwrapped position is `anchor + offset`, the anchor
//! being the wrapped position of its cluster's root. A bond that closes a loop whose minimum-image
//! vectors do not sum to zero winds around the box: the cluster percolates (it is infinite under
//! periodic boundaries) and its radius of gyration is undefined. A cluster that is merely longer
//! than the box but closes no winding loop is finite and is unwrapped like any other.

use crate::geometry::{
    cell_coord, min_image, min_image_abs, neighbour_cell, sort_by_cell_with, wrap,
};

/// Relative margin by which a cell's edge exceeds the cutoff, so that a pair at distance ≤ cutoff
/// can never land two cells apart through rounding of `x / edge`.
const CELL_MARGIN: f64 = 1e-9;

/// The forward half of the 8 neighbour columns (offsets in y, z), visiting each unordered pair of
/// adjacent columns once; the own column is swept separately.
const FORWARD_COLUMNS: [[i32; 2]; 4] = [[1, 0], [-1, 1], [0, 1], [1, 1]];

/// Bound on the number of cell-list bins (columns × x-bins) per monomer: memory and the cost of
/// scanning empty bins.
const BINS_PER_MONOMER: usize = 2;

/// Disjoint sets over monomer slots, optionally carrying unwrapped displacements.
#[derive(Default)]
struct DisjointSets {
    parent: Vec<u32>,
    size: Vec<u32>,
    /// Unwrapped position of the node minus that of its parent (roots: zero).
    offset: Vec<[f64; 3]>,
    /// Set on a root whose set contains a loop of bonds with non-zero winding.
    winds: Vec<bool>,
}

impl DisjointSets {
    fn reset(&mut self, n: usize, with_offsets: bool) {
        self.parent.clear();
        self.parent.extend(0..n as u32);
        self.size.clear();
        self.size.resize(n, 1);
        self.winds.clear();
        self.winds.resize(n, false);
        // Only non-roots' offsets are ever read, and each is written when its node stops being a
        // root: stale values from an earlier search need no clearing.
        let offsets = if with_offsets { n } else { 0 };
        self.offset.resize(offsets, [0.0; 3]);
    }

    /// Root of `i` and, with `OFF`, the displacement of `i` from the root. Compresses the path.
    #[inline(always)]
    fn find<const OFF: bool>(&mut self, i: u32) -> (u32, [f64; 3]) {
        // Fast path: `i` is a root or a child of one (the common case after compression);
        // nothing to compress.
        let parent = self.parent[i as usize];
        if self.parent[parent as usize] == parent {
            let offset = if OFF && parent != i {
                self.offset[i as usize]
            } else {
                [0.0; 3]
            };
            return (parent, offset);
        }
        let mut root = i;
        let mut acc = [0.0; 3];
        while self.parent[root as usize] != root {
            if OFF {
                let o = self.offset[root as usize];
                acc = [acc[0] + o[0], acc[1] + o[1], acc[2] + o[2]];
            }
            root = self.parent[root as usize];
        }
        let mut k = i;
        let mut to_root = acc;
        while k != root {
            let next = self.parent[k as usize];
            if OFF {
                let own = self.offset[k as usize];
                self.offset[k as usize] = to_root;
                to_root = [
                    to_root[0] - own[0],
                    to_root[1] - own[1],
                    to_root[2] - own[2],
                ];
            }
            self.parent[k as usize] = root;
            k = next;
        }
        (root, acc)
    }

    /// Joins `a` and `b`, the bond vector being `bond = u_b − u_a` (minimum image).
    #[inline(always)]
    fn union<const OFF: bool>(&mut self, a: u32, b: u32, bond: [f64; 3], half_box: f64) {
        let (ra, oa) = self.find::<OFF>(a);
        let (rb, ob) = self.find::<OFF>(b);
        // u_rb − u_ra implied by this bond.
        let delta = [
            oa[0] + bond[0] - ob[0],
            oa[1] + bond[1] - ob[1],
            oa[2] + bond[2] - ob[2],
        ];
        if ra == rb {
            // A closed loop: consistent loops give delta ≈ 0, winding ones a non-zero multiple of L.
            if OFF && delta.iter().any(|d| d.abs() > half_box) {
                self.winds[ra as usize] = true;
            }
            return;
        }
        let (keep, gone, delta) = if self.size[ra as usize] >= self.size[rb as usize] {
            (ra, rb, delta)
        } else {
            (rb, ra, [-delta[0], -delta[1], -delta[2]])
        };
        self.parent[gone as usize] = keep;
        self.size[keep as usize] += self.size[gone as usize];
        self.winds[keep as usize] |= self.winds[gone as usize];
        if OFF {
            self.offset[gone as usize] = delta;
        }
    }
}

/// Candidates tested per fixed-width, branch-free pass. A slot's partner range in one column
/// holds less than one monomer on average at the paper's densities, so one pass of a fixed trip
/// count (almost always the only one) replaces a short variable-length loop whose exit the branch
/// predictor keeps missing.
const LANES: usize = 3;

/// The exact contact test between cell-ordered slots, and the union of the pairs that pass.
struct PairTest<'a> {
    /// Wrapped positions in slot order, followed by `LANES` padding entries (never accepted).
    pos: &'a [[f64; 3]],
    /// With the bound rule: velocity and charge [vx, vy, vz, q] in slot order (else empty).
    kin: &'a [[f64; 4]],
    /// With the bound rule: the contact and Coulomb strengths E and K.
    elastic: f64,
    coulomb: f64,
    box_len: f64,
    inv_box: f64,
    half: f64,
    cutoff_sq: f64,
}

impl PairTest<'_> {
    /// Whether slots `s` and `t`, `bond` = r_t − r_s apart, are bound as a two-body system
    /// (docs/analysis-bound-aggregates.md): relative kinetic energy ½μ|v_t − v_s|² (μ = ½ for
    /// two monomers of mass 1) plus the Hertz elastic energy (2/5) E ξ^{5/2} (ξ = 1 − r, the
    /// overlap of two unit spheres; 0 when apart) plus the Coulomb energy K q_s q_t / r is
    /// negative.
    #[inline(always)]
    fn bound(&self, s: usize, t: usize, bond: [f64; 3]) -> bool {
        let (a, b) = (self.kin[s], self.kin[t]);
        let (dvx, dvy, dvz) = (b[0] - a[0], b[1] - a[1], b[2] - a[2]);
        let kinetic = 0.25 * (dvx * dvx + dvy * dvy + dvz * dvz);
        let r = (bond[0] * bond[0] + bond[1] * bond[1] + bond[2] * bond[2]).sqrt();
        let xi = (1.0 - r).max(0.0);
        let elastic = 0.4 * self.elastic * xi * xi * xi.sqrt();
        let coulomb = self.coulomb * a[3] * b[3] / r;
        // NaN (coincident neutral centres) is not bound.
        kinetic + elastic + coulomb < 0.0
    }

    /// Joins slot `s` with every slot of `first..end` whose centre is ≤ cutoff away (and, with
    /// `BOUND`, that is bound to it as a two-body system: [`PairTest::bound`]). With
    /// `PERIODIC` the distance is the minimum image: the magnitude min(|d|, L − |d|) is the same
    /// floating-point value as the signed minimum image, and the sign is only worked out for the
    /// pairs that bond. Without it the plain difference is used, which is the same value for
    /// pairs that cannot straddle the boundary (|d| ≤ a few cutoffs < L/2), the callers' case.
    #[inline(always)]
    fn against<const OFF: bool, const PERIODIC: bool, const BOUND: bool>(
        &self,
        sets: &mut DisjointSets,
        s: usize,
        first: u32,
        end: u32,
    ) {
        let (l, inv_l, half) = (self.box_len, self.inv_box, self.half);
        let [x, y, z] = self.pos[s];
        let within = |t: &[f64; 3]| {
            let (dx, dy, dz) = (t[0] - x, t[1] - y, t[2] - z);
            if PERIODIC {
                let [mx, my, mz] = [dx, dy, dz].map(|d| min_image_abs(d, l));
                mx * mx + my * my + mz * mz <= self.cutoff_sq
            } else {
                dx * dx + dy * dy + dz * dz <= self.cutoff_sq
            }
        };
        let (mut first, end) = (first as usize, end as usize);
        // One pass even for an empty range (its mask is zero): no branch on the range length.
        loop {
            let len = end.saturating_sub(first);
            let Some(lanes) = self.pos.get(first..first + LANES) else {
                return;
            };
            let mut mask = 0u32;
            for (j, t) in lanes.iter().enumerate() {
                mask |= (u32::from(within(t)) & u32::from(j < len)) << j;
            }
            while mask != 0 {
                let j = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let t = &lanes[j];
                let d = [t[0] - x, t[1] - y, t[2] - z];
                let bond = if PERIODIC {
                    d.map(|d| min_image(d, l, inv_l))
                } else {
                    d
                };
                if BOUND && !self.bound(s, first + j, bond) {
                    continue;
                }
                sets.union::<OFF>(s as u32, (first + j) as u32, bond, half);
            }
            first += LANES;
            if first >= end {
                return;
            }
        }
    }
}

/// Reusable buffers for cluster identification.
#[derive(Default)]
pub(crate) struct ClusterFinder {
    /// Wrapped positions in slot order (by column, i.e. (y, z) cell, then by x-bin), followed by
    /// `LANES` padding entries.
    pos: Vec<[f64; 3]>,
    /// Bin (column and x-bin) of every monomer, original order.
    bin_of: Vec<u32>,
    /// `bin_start[b]..bin_start[b + 1]` are the slots of bin b; a column's bins are consecutive.
    bin_start: Vec<u32>,
    /// Columns per box edge (in y and in z) of the current cell list.
    columns_per_edge: usize,
    /// Bins per column (along x) of the current cell list.
    x_bins: usize,
    /// With the bound rule: [vx, vy, vz, q] in slot order, followed by `LANES` padding entries.
    kin: Vec<[f64; 4]>,
    /// Slot of every original index.
    monomer_slot: Vec<u32>,
    sets: DisjointSets,
    /// Cluster id of every root slot (u32::MAX elsewhere).
    root_cluster: Vec<u32>,
    /// Cluster id of every monomer, in original order; ids follow the smallest member index.
    pub(crate) labels: Vec<u32>,
    /// Root slot of every cluster.
    pub(crate) cluster_root: Vec<u32>,
    /// With unwrapping: per cluster, the sums over its monomers (in monomer order) of the
    /// displacement from the anchor and of its square: [Σx, Σy, Σz, Σ|r|²].
    cluster_sums: Vec<[f64; 4]>,
    /// With unwrapping: wrapped position of every cluster's anchor (its root monomer).
    cluster_anchor: Vec<[f64; 3]>,
    /// With unwrapping: whether every cluster contains a winding loop.
    cluster_winds: Vec<bool>,
}

/// Positions, box and cutoff for one cluster search.
pub(crate) struct Geometry<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub box_len: f64,
    pub cutoff: f64,
    /// `Some`: only pairs within the cutoff that are bound join (the bound rule).
    pub binding: Option<Binding<'a>>,
}

/// What the bound rule needs besides positions: velocities, charges, E and K.
pub(crate) struct Binding<'a> {
    pub vx: &'a [f64],
    pub vy: &'a [f64],
    pub vz: &'a [f64],
    pub q: &'a [f64],
    pub elastic_strength: f64,
    pub coulomb_strength: f64,
}

impl ClusterFinder {
    /// Labels every monomer; with `unwrap`, also records unwrapped offsets and winding.
    /// Returns the number of clusters.
    pub(crate) fn find(&mut self, g: &Geometry<'_>, unwrap: bool) -> usize {
        let n = g.x.len();
        self.build_cells(g);
        self.sets.reset(n, unwrap);
        match (unwrap, g.binding.is_some()) {
            (true, true) => self.join_pairs::<true, true>(g),
            (true, false) => self.join_pairs::<true, false>(g),
            (false, true) => self.join_pairs::<false, true>(g),
            (false, false) => self.join_pairs::<false, false>(g),
        }
        self.label(n, unwrap)
    }

    /// Columns per edge (y, z) and x-bins per column. Columns are at least a cutoff wide, so
    /// contacts only join a column to itself and its 8 neighbours; along x, the bins only narrow
    /// down each slot's candidate range to the bins within a cutoff of it (any bin width works).
    fn grid(g: &Geometry<'_>) -> (usize, usize) {
        let n = g.x.len();
        let by_cutoff = (g.box_len / (g.cutoff * (1.0 + CELL_MARGIN)))
            .floor()
            .max(1.0);
        // Bound the bin array (memory and the cost of clearing it) by ~4 bins per monomer.
        let max_bins = BINS_PER_MONOMER * n + (1 << 12);
        let nc = by_cutoff.min((max_bins as f64).sqrt().floor()).max(1.0) as usize;
        // The half stencil needs three distinct columns per edge; below that, one column and all
        // pairs.
        if nc < 3 {
            return (1, 1);
        }
        let nb = (by_cutoff as usize).min(max_bins / (nc * nc)).max(1);
        (nc, nb)
    }

    /// Counting sort of the wrapped positions by bin.
    fn build_cells(&mut self, g: &Geometry<'_>) {
        let n = g.x.len();
        let (nc, nb) = Self::grid(g);
        self.columns_per_edge = nc;
        self.x_bins = nb;
        let (col_inv, bin_inv) = (nc as f64 / g.box_len, nb as f64 / g.box_len);
        let bins = nc * nc * nb;
        let col = |w: f64| cell_coord(w, col_inv, nc);
        let xbin = |w: f64| cell_coord(w, bin_inv, nb);
        let wrapped = |i: usize| {
            [
                wrap(g.x[i], g.box_len),
                wrap(g.y[i], g.box_len),
                wrap(g.z[i], g.box_len),
            ]
        };

        self.bin_of.clear();
        self.bin_of.extend((0..n).map(|i| {
            let [x, y, z] = wrapped(i);
            (((col(z) * nc + col(y)) * nb) + xbin(x)) as u32
        }));
        // The scatter writes every slot (a permutation), so stale values from an earlier search
        // need no clearing; the padding lets every pass read `LANES` entries.
        self.pos.resize(n + LANES, [0.0; 3]);
        self.monomer_slot.resize(n, 0);
        let kin_len = if g.binding.is_some() { n + LANES } else { 0 };
        self.kin.resize(kin_len, [0.0; 4]);
        let (pos, kin, monomer_slot) = (&mut self.pos, &mut self.kin, &mut self.monomer_slot);
        let binding = g.binding.as_ref();
        sort_by_cell_with(&self.bin_of, bins, &mut self.bin_start, |i, s| {
            pos[s] = wrapped(i);
            if let Some(b) = binding {
                kin[s] = [b.vx[i], b.vy[i], b.vz[i], b.q[i]];
            }
            monomer_slot[i] = s as u32;
        });
    }

    /// Every pair of the half stencil: for every slot, the later slots of its own column and the
    /// slots of 4 of its 8 neighbour columns, each over the x-bins within a cutoff of it (one or,
    /// across the periodic boundary in x, two contiguous slot ranges).
    fn join_pairs<const OFF: bool, const BOUND: bool>(&mut self, g: &Geometry<'_>) {
        let n = g.x.len();
        let (elastic, coulomb) = g
            .binding
            .as_ref()
            .map_or((0.0, 0.0), |b| (b.elastic_strength, b.coulomb_strength));
        let pairs = PairTest {
            pos: &self.pos,
            kin: &self.kin,
            elastic,
            coulomb,
            box_len: g.box_len,
            inv_box: 1.0 / g.box_len,
            half: 0.5 * g.box_len,
            cutoff_sq: g.cutoff * g.cutoff,
        };
        let sets = &mut self.sets;
        let nc = self.columns_per_edge;
        if nc == 1 {
            for s in 0..n {
                pairs.against::<OFF, true, BOUND>(sets, s, s as u32 + 1, n as u32);
            }
            return;
        }
        let (start, nb) = (&self.bin_start[..], self.x_bins);
        let (l, reach) = (g.box_len, g.cutoff * (1.0 + CELL_MARGIN));
        let bin_inv = nb as f64 / l;
        // Bin of a coordinate in [−reach, L + reach), wrapped back into 0..nb. Rounding can only
        // widen the range by a bin, never drop a partner: the exact test decides.
        let bin_of = |w: f64| -> (usize, bool) {
            if w < 0.0 {
                ((((w + l) * bin_inv) as usize).min(nb - 1), true)
            } else if w >= l {
                ((((w - l) * bin_inv) as usize).min(nb - 1), true)
            } else {
                (((w * bin_inv) as usize).min(nb - 1), false)
            }
        };
        // Neighbour coordinate c + o (o ∈ {−1, 0, 1}) wrapped into 0..nc, without a division.
        let shifted = |c: usize, o: i32| neighbour_cell(c, o, nc);
        for cz in 0..nc {
            for cy in 0..nc {
                let own = (cz * nc + cy) * nb;
                let own_slots = start[own] as usize..start[own + nb] as usize;
                if own_slots.is_empty() {
                    continue;
                }
                // Neighbour columns, and whether the pair of columns straddles the periodic
                // boundary in y or z.
                let neighbours = FORWARD_COLUMNS.map(|[oy, oz]| {
                    let (ny, nz) = (shifted(cy, oy), shifted(cz, oz));
                    let wraps = ny.abs_diff(cy) > 1 || nz.abs_diff(cz) > 1;
                    ((nz * nc + ny) * nb, wraps)
                });
                for s in own_slots {
                    let x = pairs.pos[s][0];
                    let (lo, lo_wraps) = bin_of(x - reach);
                    let (hi, hi_wraps) = bin_of(x + reach);
                    let x_wraps = lo_wraps || hi_wraps;
                    // Own column: the later slots up to the last bin in reach, and the first
                    // bins when the reach wraps past L (earlier slots: found again from their
                    // side only when the box is a few bins long, a harmless repeat).
                    if x_wraps {
                        let own_end = if hi_wraps { own + nb } else { own + hi + 1 };
                        pairs.against::<OFF, true, BOUND>(sets, s, s as u32 + 1, start[own_end]);
                        if hi_wraps {
                            pairs.against::<OFF, true, BOUND>(
                                sets,
                                s,
                                start[own],
                                start[own + hi + 1],
                            );
                        }
                    } else {
                        pairs.against::<OFF, false, BOUND>(
                            sets,
                            s,
                            s as u32 + 1,
                            start[own + hi + 1],
                        );
                    }
                    for (base, yz_wraps) in neighbours {
                        if x_wraps {
                            // Two pieces: from lo to the column's end, from its start to hi.
                            pairs.against::<OFF, true, BOUND>(
                                sets,
                                s,
                                start[base + lo],
                                start[base + nb],
                            );
                            pairs.against::<OFF, true, BOUND>(
                                sets,
                                s,
                                start[base],
                                start[base + hi + 1],
                            );
                        } else if yz_wraps {
                            let (a, b) = (start[base + lo], start[base + hi + 1]);
                            pairs.against::<OFF, true, BOUND>(sets, s, a, b);
                        } else {
                            let (a, b) = (start[base + lo], start[base + hi + 1]);
                            pairs.against::<OFF, false, BOUND>(sets, s, a, b);
                        }
                    }
                }
            }
        }
    }

    /// Compresses every path, numbers clusters by their smallest monomer index, labels monomers.
    fn label(&mut self, n: usize, unwrap: bool) -> usize {
        self.root_cluster.clear();
        self.root_cluster.resize(n, u32::MAX);
        self.labels.clear();
        self.cluster_root.clear();
        self.cluster_sums.clear();
        self.cluster_anchor.clear();
        self.cluster_winds.clear();
        for i in 0..n {
            let s = self.monomer_slot[i];
            let (root, o) = if unwrap {
                self.sets.find::<true>(s)
            } else {
                self.sets.find::<false>(s)
            };
            let id = &mut self.root_cluster[root as usize];
            if *id == u32::MAX {
                *id = self.cluster_root.len() as u32;
                self.cluster_root.push(root);
                if unwrap {
                    self.cluster_anchor.push(self.pos[root as usize]);
                    self.cluster_winds.push(self.sets.winds[root as usize]);
                    self.cluster_sums.push([0.0; 4]);
                }
            }
            let id = *id;
            if unwrap {
                // The displacement from the anchor comes with the search: the geometry sums are
                // taken here rather than in a second pass over the monomers.
                let sum = &mut self.cluster_sums[id as usize];
                sum[0] += o[0];
                sum[1] += o[1];
                sum[2] += o[2];
                sum[3] += o[0] * o[0] + o[1] * o[1] + o[2] * o[2];
            }
            self.labels.push(id);
        }
        self.cluster_root.len()
    }

    /// Unwrapped displacement of monomer `i` (original index) from its cluster's anchor.
    /// Valid after `find(.., unwrap = true)`.
    #[inline]
    pub(crate) fn offset(&self, i: usize) -> [f64; 3] {
        // Every path is compressed by then: the offset is the one to the root.
        self.sets.offset[self.monomer_slot[i] as usize]
    }

    /// Sums over cluster `k`'s monomers (in monomer order) of the displacement from the anchor
    /// and of its square, [Σx, Σy, Σz, Σ|r|²]. Valid after `find(.., unwrap = true)`.
    #[inline]
    pub(crate) fn offset_sums(&self, k: usize) -> [f64; 4] {
        self.cluster_sums[k]
    }

    /// Wrapped position of cluster `k`'s anchor (its root monomer). Valid after
    /// `find(.., unwrap = true)`.
    #[inline]
    pub(crate) fn anchor(&self, k: usize) -> [f64; 3] {
        self.cluster_anchor[k]
    }

    /// Whether cluster `k` contains a winding loop. Valid after `find(.., unwrap = true)`.
    #[inline]
    pub(crate) fn percolates(&self, k: usize) -> bool {
        self.cluster_winds[k]
    }
}
