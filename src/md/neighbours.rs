//! Verlet neighbour list with a skin, built from a cell grid (all pairs in tiny boxes). The list is
//! *half*: each pair (i, j) appears once, under its lower index i, and every particle's partners
//! are sorted by index, so the contact pass visits pairs in a fixed order whatever the thread
//! count. The integrator
//! rebuilds it only when some particle has moved more than skin/2 since the last build
//! ([`VerletList::rebuild_threshold2`], [`VerletList::reference_positions`]).

use crate::geometry::{min_image, CellGrid, CellIndex};
use rayon::prelude::*;

/// Particles per parallel work item (fixed, so that results do not depend on the thread count).
pub const CHUNK: usize = 512;

/// Default skin (diameters) beyond the contact range 1.
pub const DEFAULT_SKIN: f64 = 0.5;

#[derive(Clone, Debug)]
pub struct VerletList {
    /// Interaction range of the list, 1 + skin.
    range: f64,
    skin: f64,
    /// CSR: partners of i are `partners[offsets[i]..offsets[i+1]]`.
    offsets: Vec<usize>,
    partners: Vec<u32>,
    /// Positions at the last build.
    ref_pos: [Vec<f64>; 3],
    builds: u64,
}

impl VerletList {
    /// An empty list for a box of edge `l`; the skin is shrunk where needed so that the list
    /// range stays below L/2 (minimum image).
    pub fn new(l: f64, skin: f64) -> Self {
        let skin = skin.min(0.999 * (0.5 * l - 1.0)).max(0.0);
        Self {
            range: 1.0 + skin,
            skin,
            offsets: vec![0],
            partners: Vec::new(),
            ref_pos: [Vec::new(), Vec::new(), Vec::new()],
            builds: 0,
        }
    }

    /// Partners j > i of particle i within the list range, ascending.
    pub fn partners(&self, i: usize) -> &[u32] {
        &self.partners[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Number of builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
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
        let [x, y, z] = pos;
        let inv_l = 1.0 / l;
        let r2max = self.range * self.range;
        let index = CellGrid::new(l, self.range).map(|g| CellIndex::build(g, x, y, z));
        let partners_of = |i: usize, out: &mut Vec<u32>| {
            let (xi, yi, zi) = (x[i], y[i], z[i]);
            let mut consider = |j: u32| {
                let ju = j as usize;
                if ju <= i {
                    return;
                }
                let dx = min_image(xi - x[ju], l, inv_l);
                let dy = min_image(yi - y[ju], l, inv_l);
                let dz = min_image(zi - z[ju], l, inv_l);
                if dx * dx + dy * dy + dz * dz < r2max {
                    out.push(j);
                }
            };
            match &index {
                Some(index) => {
                    for c in index.grid.stencil_at(index.grid.coords_of(xi, yi, zi)) {
                        index.members(c).iter().for_each(|&j| consider(j));
                    }
                }
                None => (i as u32 + 1..n as u32).for_each(consider),
            }
        };
        let chunks: Vec<(Vec<u32>, Vec<u32>)> = pool.install(|| {
            (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|chunk| {
                    let mut counts = Vec::with_capacity(CHUNK);
                    let mut list = Vec::with_capacity(8 * CHUNK);
                    for i in chunk * CHUNK..((chunk + 1) * CHUNK).min(n) {
                        let before = list.len();
                        partners_of(i, &mut list);
                        list[before..].sort_unstable();
                        counts.push((list.len() - before) as u32);
                    }
                    (counts, list)
                })
                .collect()
        });
        self.offsets.clear();
        self.offsets.push(0);
        self.partners.clear();
        let mut end = 0;
        for (counts, list) in chunks {
            for c in counts {
                end += c as usize;
                self.offsets.push(end);
            }
            self.partners.extend_from_slice(&list);
        }
        for (r, p) in self.ref_pos.iter_mut().zip(pos) {
            r.clear();
            r.extend_from_slice(p);
        }
        self.builds += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::md::rng::{Counter, Stream};

    #[test]
    fn cell_list_equals_all_pairs_above_the_diagonal() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (n, l) = (700, 9.0);
        let mut rng = Counter::new(1, Stream::Insertion, 0);
        let pos: Vec<Vec<f64>> = (0..3)
            .map(|_| (0..n).map(|_| rng.uniform() * l).collect())
            .collect();
        let p = [&pos[0][..], &pos[1][..], &pos[2][..]];
        let mut cells = VerletList::new(l, 0.5);
        cells.build(p, l, &pool);
        // The same skin in a box too small for three cells per side goes the all-pairs way;
        // compare against a brute-force count on the real box instead.
        let inv = 1.0 / l;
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
            assert_eq!(cells.partners(i), &brute[..], "particle {i}");
        }
        assert_eq!(cells.reference_positions(), p);
    }
}
