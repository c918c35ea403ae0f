//! Verlet neighbour list with a skin, built from a cell grid (all pairs in tiny boxes). The list is
//! *full* (each pair appears under both partners) and every particle's partners are sorted by
//! index, so per-particle force sums run in a fixed order whatever the thread count. It is rebuilt
//! only when some particle has moved more than skin/2 since the last build.

use super::cells::{min_image, CellGrid, CellIndex};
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

    pub fn partners(&self, i: usize) -> &[u32] {
        &self.partners[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Number of builds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Whether some particle moved more than skin/2 since the last build (or none was made).
    pub fn needs_rebuild(&self, pos: [&[f64]; 3], l: f64, pool: &rayon::ThreadPool) -> bool {
        if self.ref_pos[0].len() != pos[0].len() {
            return true;
        }
        let inv_l = 1.0 / l;
        let limit = 0.25 * self.skin * self.skin;
        let moved = |i: usize| {
            let d: f64 = (0..3)
                .map(|c| min_image(pos[c][i] - self.ref_pos[c][i], l, inv_l).powi(2))
                .sum();
            d > limit
        };
        pool.install(|| (0..pos[0].len()).into_par_iter().any(moved))
    }

    /// Rebuilds the list from wrapped positions.
    // Structure-of-arrays code indexes several arrays by particle id.
    #[allow(clippy::needless_range_loop)]
    pub fn build(&mut self, pos: [&[f64]; 3], l: f64, pool: &rayon::ThreadPool) {
        let n = pos[0].len();
        let inv_l = 1.0 / l;
        let r2max = self.range * self.range;
        let close = |i: usize, j: usize| {
            let d2: f64 = (0..3)
                .map(|c| min_image(pos[c][i] - pos[c][j], l, inv_l).powi(2))
                .sum();
            d2 < r2max
        };
        let index =
            CellGrid::new(l, self.range).map(|g| CellIndex::build(g, pos[0], pos[1], pos[2]));
        let chunks: Vec<(Vec<u32>, Vec<u32>)> = pool.install(|| {
            (0..n.div_ceil(CHUNK))
                .into_par_iter()
                .map(|chunk| {
                    let mut counts = Vec::with_capacity(CHUNK);
                    let mut list = Vec::new();
                    for i in chunk * CHUNK..((chunk + 1) * CHUNK).min(n) {
                        let before = list.len();
                        match &index {
                            Some(index) => {
                                let g = &index.grid;
                                for c in g.stencil(g.cell_of(pos[0][i], pos[1][i], pos[2][i])) {
                                    list.extend(
                                        index
                                            .members(c)
                                            .iter()
                                            .filter(|&&j| j as usize != i && close(i, j as usize)),
                                    );
                                }
                            }
                            None => list.extend(
                                (0..n as u32).filter(|&j| j as usize != i && close(i, j as usize)),
                            ),
                        }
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
        for (counts, list) in chunks {
            for c in counts {
                let last = *self.offsets.last().unwrap_or(&0);
                self.offsets.push(last + c as usize);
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
    fn cell_list_equals_all_pairs() {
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
                    j != i
                        && (0..3)
                            .map(|c| min_image(p[c][i] - p[c][j], l, inv).powi(2))
                            .sum::<f64>()
                            < 1.5 * 1.5
                })
                .collect();
            assert_eq!(cells.partners(i), &brute[..], "particle {i}");
        }
        assert!(!cells.needs_rebuild(p, l, &pool));
    }
}
