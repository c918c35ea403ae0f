//! Cluster identification under periodic boundaries: a cell list finds every pair of monomer
//! centres at distance ≤ the cutoff, a disjoint-set forest (union by size, full path compression)
//! joins them transitively.
//!
//! When geometry is wanted the forest also carries, for every node, its displacement from its
//! parent in unwrapped space (a "weighted" union-find). Each bond contributes its minimum-image
//! vector, so after the pass every monomer's unwrapped position is `anchor + offset`, the anchor
//! being the wrapped position of its cluster's root. A bond that closes a loop whose minimum-image
//! vectors do not sum to zero winds around the box: the cluster percolates (it is infinite under
//! periodic boundaries) and its radius of gyration is undefined. A cluster that is merely longer
//! than the box but closes no winding loop is finite and is unwrapped like any other.

/// Relative margin by which a cell's edge exceeds the cutoff, so that a pair at distance ≤ cutoff
/// can never land two cells apart through rounding of `x / edge`.
const CELL_MARGIN: f64 = 1e-9;

/// The forward half of the 26 neighbour cells, visiting each unordered pair of adjacent cells
/// once: the cell to the right (x + 1) in the own row, and the three cells x − 1 ..= x + 1 (one
/// contiguous slot range) of each of these (y, z) rows.
const FORWARD_ROWS: [[i32; 2]; 4] = [[1, 0], [-1, 1], [0, 1], [1, 1]];

/// Wraps a coordinate into [0, L). Works for unwrapped input of any magnitude (precision is that of
/// the input).
#[inline]
pub(crate) fn wrap(x: f64, box_len: f64) -> f64 {
    if (0.0..box_len).contains(&x) {
        return x;
    }
    let w = x - box_len * (x / box_len).floor();
    // Rounding can land on L itself (tiny negative x) or, for huge |x|, just outside.
    if (0.0..box_len).contains(&w) {
        w
    } else {
        0.0
    }
}

/// Minimum-image difference for two coordinates already in [0, L).
#[inline]
fn min_image(d: f64, box_len: f64, half: f64) -> f64 {
    if d > half {
        d - box_len
    } else if d < -half {
        d + box_len
    } else {
        d
    }
}

/// Candidates tested per branch-free selection pass.
const PARTNER_CHUNK: usize = 64;

/// The distance test between cell-ordered slots.
struct PairTest<'a> {
    pos: &'a [[f64; 3]],
    box_len: f64,
    half: f64,
    cutoff_sq: f64,
}

impl PairTest<'_> {
    /// Joins slot `s` with every slot of `others` whose centre is ≤ cutoff away (minimum image).
    /// The magnitude min(|d|, L − |d|) is the same floating-point value as the signed minimum
    /// image; the sign is only worked out for the pairs that bond.
    #[inline(always)]
    fn against<const OFF: bool>(
        &self,
        sets: &mut DisjointSets,
        hits: &mut [u8; PARTNER_CHUNK],
        s: usize,
        others: std::ops::Range<usize>,
    ) {
        let (l, half) = (self.box_len, self.half);
        let [x, y, z] = self.pos[s];
        let first = others.start;
        let others = &self.pos[others];
        let within = |t: &[f64; 3]| {
            let (ax, ay, az) = ((t[0] - x).abs(), (t[1] - y).abs(), (t[2] - z).abs());
            let (mx, my, mz) = (ax.min(l - ax), ay.min(l - ay), az.min(l - az));
            mx * mx + my * my + mz * mz <= self.cutoff_sq
        };
        // Branch-free selection of the partners, in chunks (clustered input makes the
        // accept/reject branch unpredictable); then the unions.
        for (c, chunk) in others.chunks(PARTNER_CHUNK).enumerate() {
            let mut k = 0;
            for (j, t) in chunk.iter().enumerate() {
                hits[k] = j as u8;
                k += usize::from(within(t));
            }
            for &j in &hits[..k] {
                let t = &chunk[j as usize];
                let bond = [
                    min_image(t[0] - x, l, half),
                    min_image(t[1] - y, l, half),
                    min_image(t[2] - z, l, half),
                ];
                let partner = first + c * PARTNER_CHUNK + j as usize;
                sets.union::<OFF>(s as u32, partner as u32, bond, half);
            }
        }
    }
}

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
        self.offset.clear();
        if with_offsets {
            self.offset.resize(n, [0.0; 3]);
        }
    }

    /// Root of `i` and, with `OFF`, the displacement of `i` from the root. Compresses the path.
    #[inline]
    fn find<const OFF: bool>(&mut self, i: u32) -> (u32, [f64; 3]) {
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

/// Reusable buffers for cluster identification.
#[derive(Default)]
pub(crate) struct ClusterFinder {
    /// Wrapped positions in cell order.
    pos: Vec<[f64; 3]>,
    /// Cell of every monomer (original order).
    cell_of: Vec<u32>,
    /// `cell_start[c]..cell_start[c + 1]` are the slots of cell c.
    cell_start: Vec<u32>,
    /// Cells per box edge of the current cell list.
    cells_per_edge: usize,
    /// Slot of every original index.
    monomer_slot: Vec<u32>,
    sets: DisjointSets,
    /// Cluster id of every root slot (u32::MAX elsewhere).
    root_cluster: Vec<u32>,
    /// Cluster id of every monomer, in original order; ids follow the smallest member index.
    pub(crate) labels: Vec<u32>,
    /// Root slot of every cluster.
    pub(crate) cluster_root: Vec<u32>,
}

/// Positions, box and cutoff for one cluster search.
pub(crate) struct Geometry<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub box_len: f64,
    pub cutoff: f64,
}

impl ClusterFinder {
    /// Labels every monomer; with `unwrap`, also records unwrapped offsets and winding.
    /// Returns the number of clusters.
    pub(crate) fn find(&mut self, g: &Geometry<'_>, unwrap: bool) -> usize {
        let n = g.x.len();
        self.build_cells(g);
        self.sets.reset(n, unwrap);
        if unwrap {
            self.join_pairs::<true>(g);
        } else {
            self.join_pairs::<false>(g);
        }
        self.label(n, unwrap)
    }

    fn cells_per_edge(g: &Geometry<'_>) -> usize {
        let n = g.x.len();
        let by_cutoff = (g.box_len / (g.cutoff * (1.0 + CELL_MARGIN))).floor();
        // Bound the cell array (memory and the cost of scanning empty cells) by ~4 cells per
        // monomer: as fast as 8 or 16 on the benchmark, faster than 1 or 2. Larger cells stay
        // correct, only slower.
        let max_cells = (4 * n).max(1 << 12) as f64;
        let by_memory = max_cells.cbrt().floor();
        let nc = by_cutoff.min(by_memory).max(1.0) as usize;
        // The half stencil needs three distinct cells per edge; below that, one cell (all pairs).
        if nc < 3 {
            1
        } else {
            nc
        }
    }

    fn build_cells(&mut self, g: &Geometry<'_>) {
        let n = g.x.len();
        let nc = Self::cells_per_edge(g);
        self.cells_per_edge = nc;
        let inv_edge = nc as f64 / g.box_len;
        let cells = nc * nc * nc;
        let coord = |w: f64| ((w * inv_edge) as usize).min(nc - 1);

        self.cell_of.clear();
        self.cell_start.clear();
        self.cell_start.resize(cells + 1, 0);
        for i in 0..n {
            let (x, y, z) = (
                wrap(g.x[i], g.box_len),
                wrap(g.y[i], g.box_len),
                wrap(g.z[i], g.box_len),
            );
            let c = (coord(z) * nc + coord(y)) * nc + coord(x);
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        let mut running = 0;
        for start in &mut self.cell_start {
            running += *start;
            *start = running;
        }
        self.pos.clear();
        self.pos.resize(n, [0.0; 3]);
        self.monomer_slot.clear();
        self.monomer_slot.resize(n, 0);
        // Counting-sort scatter; a running cursor per cell, kept in `root_cluster` temporarily.
        self.root_cluster.clear();
        self.root_cluster
            .extend_from_slice(&self.cell_start[..cells]);
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            let s = self.root_cluster[c] as usize;
            self.root_cluster[c] += 1;
            self.pos[s] = [
                wrap(g.x[i], g.box_len),
                wrap(g.y[i], g.box_len),
                wrap(g.z[i], g.box_len),
            ];
            self.monomer_slot[i] = s as u32;
        }
    }

    fn join_pairs<const OFF: bool>(&mut self, g: &Geometry<'_>) {
        let n = g.x.len();
        let pairs = PairTest {
            pos: &self.pos,
            box_len: g.box_len,
            half: 0.5 * g.box_len,
            cutoff_sq: g.cutoff * g.cutoff,
        };
        let sets = &mut self.sets;
        let mut hits = [0u8; PARTNER_CHUNK];
        if self.cells_per_edge == 1 {
            for s in 0..n {
                pairs.against::<OFF>(sets, &mut hits, s, s + 1..n);
            }
            return;
        }
        let nc = self.cells_per_edge;
        let start = &self.cell_start;
        // Slots of the consecutive cells first..=last.
        let slots = |first: usize, last: usize| start[first] as usize..start[last + 1] as usize;
        // Neighbour coordinate c + o (o ∈ {−1, 0, 1}) wrapped into 0..nc, without a division.
        let shifted = |c: usize, o: i32| match o {
            -1 if c == 0 => nc - 1,
            -1 => c - 1,
            1 if c + 1 == nc => 0,
            1 => c + 1,
            _ => c,
        };
        for cz in 0..nc {
            for cy in 0..nc {
                let row = (cz * nc + cy) * nc;
                let rows =
                    FORWARD_ROWS.map(|[oy, oz]| (shifted(cz, oz) * nc + shifted(cy, oy)) * nc);
                for cx in 0..nc {
                    let c = row + cx;
                    let own = slots(c, c);
                    if own.is_empty() {
                        continue;
                    }
                    // At most 9 neighbour slot ranges (4 rows, each possibly split by the wrap,
                    // plus the next cell in the own row when it wraps), computed once per cell.
                    let mut ranges = [(0, 0); 9];
                    let mut k = 0;
                    let mut push = |r: std::ops::Range<usize>| {
                        if !r.is_empty() {
                            ranges[k] = (r.start, r.end);
                            k += 1;
                        }
                    };
                    let next_in_row = cx + 1 < nc;
                    if !next_in_row {
                        push(slots(row, row));
                    }
                    for base in rows {
                        let (lo, hi) = (base + shifted(cx, -1), base + shifted(cx, 1));
                        if lo < hi {
                            push(slots(lo, hi));
                        } else {
                            // The x-range wraps around the box: two pieces.
                            push(slots(lo, base + nc - 1));
                            push(slots(base, hi));
                        }
                    }
                    // The rest of the own cell, and the next cell when it is contiguous.
                    let rest_end = if next_in_row {
                        start[c + 2] as usize
                    } else {
                        own.end
                    };
                    for s in own {
                        pairs.against::<OFF>(sets, &mut hits, s, s + 1..rest_end);
                        for &(b0, b1) in &ranges[..k] {
                            pairs.against::<OFF>(sets, &mut hits, s, b0..b1);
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
        for i in 0..n {
            let s = self.monomer_slot[i];
            let root = if unwrap {
                self.sets.find::<true>(s).0
            } else {
                self.sets.find::<false>(s).0
            };
            let id = &mut self.root_cluster[root as usize];
            if *id == u32::MAX {
                *id = self.cluster_root.len() as u32;
                self.cluster_root.push(root);
            }
            self.labels.push(*id);
        }
        self.cluster_root.len()
    }

    /// Unwrapped displacement of monomer `i` (original index) from its cluster's anchor.
    /// Valid after `find(.., unwrap = true)`.
    #[inline]
    pub(crate) fn offset(&self, i: usize) -> [f64; 3] {
        self.sets.offset[self.monomer_slot[i] as usize]
    }

    /// Wrapped position of cluster `k`'s anchor (its root monomer).
    #[inline]
    pub(crate) fn anchor(&self, k: usize) -> [f64; 3] {
        let s = self.cluster_root[k] as usize;
        self.pos[s]
    }

    /// Whether cluster `k` contains a winding loop. Valid after `find(.., unwrap = true)`.
    #[inline]
    pub(crate) fn percolates(&self, k: usize) -> bool {
        self.sets.winds[self.cluster_root[k] as usize]
    }
}
