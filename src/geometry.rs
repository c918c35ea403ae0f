//! Periodic geometry of the cubic box [0, L)³, shared by the MD (neighbour list, contacts, start
//! state), the Coulomb real space and the cluster analysis: minimum image, wrapping, cells along
//! a periodic axis, the counting sort of particles into cells, and a cubic cell grid whose cells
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

/// |minimum image| of a separation |d| < l of two wrapped coordinates: min(|d|, l − |d|), the
/// same floating-point value as `min_image(d, ..).abs()` wherever that takes one image off.
#[inline]
pub fn min_image_abs(d: f64, l: f64) -> f64 {
    let a = d.abs();
    a.min(l - a)
}

/// Wraps a coordinate of any magnitude into [0, l).
#[inline]
pub fn wrap(x: f64, l: f64) -> f64 {
    if (0.0..l).contains(&x) {
        return x;
    }
    let w = x - l * (x / l).floor();
    // Rounding can land on l itself (tiny negative x) or, for huge |x|, just outside.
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

/// Cell in 0..n of a wrapped coordinate on an axis of `n` cells, `scale` = n/L (rounding at
/// x → L and non-finite input land in an end cell).
#[inline]
pub fn cell_coord(x: f64, scale: f64, n: usize) -> usize {
    ((x * scale) as usize).min(n - 1)
}

/// Neighbour c + o (o ∈ {−1, 0, 1}) of cell c on a periodic axis of `n` cells, without a
/// division.
#[inline]
pub fn neighbour_cell(c: usize, o: i32, n: usize) -> usize {
    match o {
        -1 if c == 0 => n - 1,
        -1 => c - 1,
        1 if c + 1 == n => 0,
        1 => c + 1,
        _ => c,
    }
}

/// Periodic image ⌊c/n⌋ of a cell coordinate c (n > 0): the cell is c − n·⌊c/n⌋, shifted by
/// ⌊c/n⌋ box lengths. No integer division in the common case |c| < 2n (cell loops call this for
/// every neighbour row of every cell).
#[inline]
pub fn cell_image(c: i64, n: i64) -> i64 {
    if c >= 0 && c < n {
        0
    } else if c < 0 && c >= -n {
        -1
    } else if c >= n && c < 2 * n {
        1
    } else {
        c.div_euclid(n)
    }
}

/// Index types of cell tables (u32 where memory matters, usize elsewhere).
pub trait Slot: Copy {
    fn from_usize(i: usize) -> Self;
    fn index(self) -> usize;
}

impl Slot for u32 {
    #[inline]
    fn from_usize(i: usize) -> Self {
        i as u32
    }
    #[inline]
    fn index(self) -> usize {
        self as usize
    }
}

impl Slot for usize {
    #[inline]
    fn from_usize(i: usize) -> Self {
        i
    }
    #[inline]
    fn index(self) -> usize {
        self
    }
}

/// Stable counting sort of items 0..cells.len() by cell (`cells[i]` < `n_cells`): afterwards the
/// items of cell c are `order[start[c]..start[c + 1]]`, ascending. Reuses both buffers.
pub fn sort_by_cell<S: Slot>(cells: &[S], n_cells: usize, start: &mut Vec<S>, order: &mut Vec<S>) {
    order.clear();
    order.resize(cells.len(), S::from_usize(0));
    sort_by_cell_with(cells, n_cells, start, |i, slot| {
        order[slot] = S::from_usize(i)
    });
}

/// As [`sort_by_cell`], handing every item's slot to `place(item, slot)`, items in ascending
/// order (for callers that scatter their own data into cell order).
pub fn sort_by_cell_with<S: Slot>(
    cells: &[S],
    n_cells: usize,
    start: &mut Vec<S>,
    mut place: impl FnMut(usize, usize),
) {
    let zero = S::from_usize(0);
    start.clear();
    start.resize(n_cells + 1, zero);
    for &c in cells {
        let s = &mut start[c.index() + 1];
        *s = S::from_usize(s.index() + 1);
    }
    let mut running = 0;
    for s in start.iter_mut() {
        running += s.index();
        *s = S::from_usize(running);
    }
    // start[c] serves as cell c's cursor; afterwards it holds the start of cell c + 1, and one
    // shift restores the starts.
    for (i, &c) in cells.iter().enumerate() {
        let s = &mut start[c.index()];
        place(i, s.index());
        *s = S::from_usize(s.index() + 1);
    }
    start.copy_within(0..n_cells, 1);
    start[0] = zero;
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

    /// Cells per box edge (at least 3).
    pub fn per_side(&self) -> usize {
        self.per_side
    }

    /// Cell coordinates of a wrapped position.
    pub fn coords_of(&self, x: f64, y: f64, z: f64) -> [usize; 3] {
        [x, y, z].map(|w| cell_coord(w, self.scale, self.per_side))
    }

    /// Cell of a wrapped position.
    pub fn cell_of(&self, x: f64, y: f64, z: f64) -> usize {
        self.index(self.coords_of(x, y, z))
    }

    fn index(&self, [cx, cy, cz]: [usize; 3]) -> usize {
        (cx * self.per_side + cy) * self.per_side + cz
    }

    /// The cell and its 26 periodic neighbours (27 distinct cells, since per_side ≥ 3), in a
    /// fixed order.
    pub fn stencil(&self, cell: usize) -> [usize; 27] {
        let p = self.per_side;
        self.stencil_at([cell / (p * p), (cell / p) % p, cell % p])
    }

    /// As [`CellGrid::stencil`], from cell coordinates.
    pub fn stencil_at(&self, c: [usize; 3]) -> [usize; 27] {
        let p = self.per_side;
        let around = |k: usize| [-1, 0, 1].map(|o| neighbour_cell(k, o, p));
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
            if d.abs() < l && (d.abs() - l / 2.0).abs() > 1e-9 {
                assert_eq!(min_image_abs(d, l), m.abs(), "{d}");
            }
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
        for x in [-1e-17, -5.0, 5.0, 4.999_999_999, 12.3, -0.1, -1e300, 1e300] {
            let w = wrap(x, l);
            assert!((0.0..l).contains(&w), "{x} -> {w}");
        }
        assert!((wrap(12.3, l) - 2.3).abs() < 1e-14);
    }

    #[test]
    fn cells_and_images_along_an_axis() {
        let n = 7;
        assert_eq!(cell_coord(0.0, 7.0 / 3.5, n), 0);
        assert_eq!(cell_coord(3.5, 7.0 / 3.5, n), 6);
        assert_eq!(cell_coord(f64::NAN, 7.0 / 3.5, n), 0);
        for c in -30i64..30 {
            let image = cell_image(c, n as i64);
            assert_eq!(image, c.div_euclid(n as i64), "{c}");
            for o in [-1, 0, 1] {
                let wrapped = (c - image * n as i64) as usize;
                let expect = (c + i64::from(o)).rem_euclid(n as i64) as usize;
                assert_eq!(neighbour_cell(wrapped, o, n), expect);
            }
        }
    }

    #[test]
    fn counting_sort_is_stable_and_complete() {
        let cells: Vec<u32> = vec![3, 0, 3, 1, 0, 3];
        let (mut start, mut order) = (vec![9], vec![]);
        sort_by_cell(&cells, 5, &mut start, &mut order);
        assert_eq!(start, [0, 2, 3, 3, 6, 6]);
        assert_eq!(order, [1, 4, 3, 0, 2, 5]);
        let wide: Vec<usize> = cells.iter().map(|&c| c as usize).collect();
        let (mut start_w, mut order_w) = (Vec::new(), Vec::new());
        sort_by_cell(&wide, 5, &mut start_w, &mut order_w);
        assert_eq!(order_w, [1, 4, 3, 0, 2, 5]);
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
