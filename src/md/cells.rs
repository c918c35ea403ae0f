//! Periodic geometry of the cubic box: minimum image, wrapping, and a cubic cell grid whose cells
//! are at least one interaction range wide (so that a sphere's partners lie in its own or the 26
//! adjacent cells).

/// Minimum-image component of a separation `d` in a periodic box of edge `l` (`inv_l` = 1/l):
/// d − l·rint(d/l), with round-half-to-even done by the 1.5·2^52 trick (exact for
/// |d/l| < 2^51; branch-free and without the libm call `round` is on baseline x86-64).
/// Antisymmetric bit for bit: `min_image(-d) == -min_image(d)`, since rint(−u) = −rint(u).
#[inline]
pub fn min_image(d: f64, l: f64, inv_l: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    let k = (d * inv_l + SHIFT) - SHIFT;
    d - l * k
}

/// Wraps a coordinate into [0, l).
#[inline]
pub fn wrap(x: f64, l: f64) -> f64 {
    if (0.0..l).contains(&x) {
        return x;
    }
    let w = x - l * (x / l).floor();
    if w >= l {
        w - l
    } else {
        w.max(0.0)
    }
}

/// Wraps a coordinate that is less than one box length outside [0, l) (a drift step), with
/// selects instead of branches so that the integrator loops vectorise.
#[inline]
pub fn wrap_near(x: f64, l: f64) -> f64 {
    let x = if x < 0.0 { x + l } else { x };
    // Also catches x + l rounding up to l for tiny negative x.
    if x >= l {
        x - l
    } else {
        x
    }
}

/// A cubic grid of `per_side³` cells over the periodic box.
#[derive(Clone, Debug)]
pub struct CellGrid {
    per_side: usize,
    /// per_side / L.
    scale: f64,
}

/// Most cells per side of any grid (wider cells are still correct, only less selective).
pub const MAX_CELLS_PER_SIDE: f64 = 128.0;

impl CellGrid {
    /// The finest grid with cells at least `range` wide, or `None` when fewer than 3 cells fit
    /// per side (the 27-cell stencil would then visit a cell twice; callers fall back to all
    /// pairs, which is cheap for such small boxes).
    pub fn new(box_length: f64, range: f64) -> Option<Self> {
        let per_side = (box_length / range).floor();
        if per_side < 3.0 || !per_side.is_finite() {
            return None;
        }
        // Cap the cell count so memory stays bounded even for huge, dilute boxes: at most
        // MAX_CELLS_PER_SIDE³ ≈ 2.1e6 cells (a 1024 cap allowed 1.07e9, and the start-state
        // placement's 24-byte cell heads then asked for 25.7 GB and aborted: issue 8).
        let per_side = per_side.min(MAX_CELLS_PER_SIDE) as usize;
        Some(Self {
            per_side,
            scale: per_side as f64 / box_length,
        })
    }

    pub fn n_cells(&self) -> usize {
        self.per_side * self.per_side * self.per_side
    }

    fn axis(&self, x: f64) -> usize {
        ((x * self.scale) as usize).min(self.per_side - 1)
    }

    /// Cell coordinates of a wrapped position.
    pub fn coords_of(&self, x: f64, y: f64, z: f64) -> [usize; 3] {
        [self.axis(x), self.axis(y), self.axis(z)]
    }

    /// Cell of a wrapped position.
    pub fn cell_of(&self, x: f64, y: f64, z: f64) -> usize {
        self.index(self.coords_of(x, y, z))
    }

    fn index(&self, [cx, cy, cz]: [usize; 3]) -> usize {
        (cx * self.per_side + cy) * self.per_side + cz
    }

    /// The cell and its 26 periodic neighbours (27 distinct cells, since per_side ≥ 3), in a
    /// fixed order. Neighbour coordinates wrap by comparison, not division.
    pub fn stencil(&self, cell: usize) -> [usize; 27] {
        let p = self.per_side;
        self.stencil_at([cell / (p * p), (cell / p) % p, cell % p])
    }

    /// As [`CellGrid::stencil`], from cell coordinates.
    pub fn stencil_at(&self, c: [usize; 3]) -> [usize; 27] {
        let p = self.per_side;
        let around = |k: usize| {
            [
                if k == 0 { p - 1 } else { k - 1 },
                k,
                if k + 1 == p { 0 } else { k + 1 },
            ]
        };
        let (xs, ys, zs) = (around(c[0]), around(c[1]), around(c[2]));
        let mut out = [0; 27];
        let mut k = 0;
        for &x in &xs {
            for &y in &ys {
                let row = (x * p + y) * p;
                for &z in &zs {
                    out[k] = row + z;
                    k += 1;
                }
            }
        }
        out
    }
}

/// Particles sorted by cell (counting sort, ascending index within a cell), for read-only
/// neighbour queries.
#[derive(Clone, Debug)]
pub struct CellIndex {
    pub grid: CellGrid,
    start: Vec<u32>,
    members: Vec<u32>,
}

impl CellIndex {
    pub fn build(grid: CellGrid, x: &[f64], y: &[f64], z: &[f64]) -> Self {
        let n_cells = grid.n_cells();
        let cells: Vec<usize> = (0..x.len())
            .map(|i| grid.cell_of(x[i], y[i], z[i]))
            .collect();
        let mut start = vec![0u32; n_cells + 1];
        for &c in &cells {
            start[c + 1] += 1;
        }
        for c in 0..n_cells {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut members = vec![0u32; x.len()];
        for (i, &c) in cells.iter().enumerate() {
            members[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        Self {
            grid,
            start,
            members,
        }
    }

    /// Particles in one cell.
    pub fn members(&self, cell: usize) -> &[u32] {
        &self.members[self.start[cell] as usize..self.start[cell + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_image_is_antisymmetric_and_short() {
        let (l, inv) = (7.3, 1.0 / 7.3);
        for d in [-7.0, -3.65, -3.6, -1e-17, 0.3, 3.65, 6.9, 14.0] {
            let m = min_image(d, l, inv);
            assert_eq!(min_image(-d, l, inv), -m);
            assert!(m.abs() <= l / 2.0 + 1e-12, "{d} -> {m}");
        }
    }

    #[test]
    fn wrap_near_lands_in_the_box() {
        let l = 5.0;
        for x in [-1e-17, -4.9, 5.0, 4.999_999_999, 9.9, -0.1, 0.0] {
            let w = wrap_near(x, l);
            assert!((0.0..l).contains(&w), "{x} -> {w}");
        }
    }

    #[test]
    fn wrap_lands_in_the_box() {
        let l = 5.0;
        for x in [-1e-17, -5.0, 5.0, 4.999_999_999, 12.3, -0.1] {
            let w = wrap(x, l);
            assert!((0.0..l).contains(&w), "{x} -> {w}");
        }
    }

    #[test]
    fn stencil_cells_are_distinct() {
        let g = CellGrid::new(10.0, 3.2).unwrap();
        let mut s = g.stencil(0).to_vec();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), 27);
        assert!(CellGrid::new(5.0, 2.0).is_none());
    }
}
