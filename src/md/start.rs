//! The start state of the design note: random non-overlapping unit spheres at filling fraction φ,
//! Maxwellian velocities with ⟨v²⟩ = 3T0 and zero total momentum (the charges, all zero, are set
//! by the caller). See `docs/md-start-state.md` for the insertion strategy.

use super::rng::{hash, Counter, Stream};
use super::MdError;
use crate::geometry::{min_image, wrap, CellGrid};

/// Up to this φ the start is random sequential insertion (RSA jams near φ ≈ 0.38; at 0.3 it is
/// still quick); above it, or when RSA runs out of attempts, a lattice start with a hard-sphere
/// Monte Carlo shuffle.
pub const RSA_MAX_PHI: f64 = 0.3;
/// RSA gives up after this many rejected trial positions per sphere on average.
pub const RSA_ATTEMPTS_PER_SPHERE: usize = 2000;
/// Monte Carlo sweeps (N trial moves each) that randomise a lattice start.
pub const LATTICE_SHUFFLE_SWEEPS: usize = 60;

/// Positions (x, y, z), wrapped into [0, L)³, with all centre distances ≥ 1 (minimum image).
pub type Positions = (Vec<f64>, Vec<f64>, Vec<f64>);

/// Non-overlapping random positions of `n` unit spheres in a cube of edge `l`.
/// Particles are numbered in cell order (cells ≈ 2 diameters wide), which keeps neighbours close
/// in memory; the labels of random positions carry no physics, and in a cooling gas particles
/// move slowly (distance ∝ t^{1/6} in Haff's regime), so the locality lasts.
pub fn positions(n: usize, phi: f64, l: f64, seed: u64) -> Result<Positions, MdError> {
    if phi <= RSA_MAX_PHI {
        if let Some(p) = random_sequential(n, l, seed) {
            return Ok(in_cell_order(p, l));
        }
    }
    lattice_shuffled(n, l, seed)
        .map(|p| in_cell_order(p, l))
        .ok_or_else(|| MdError::Insertion {
            n_particles: n,
            phi,
            reason: format!(
                "random insertion ({} attempts per sphere) and simple-cubic, bcc and fcc lattices \
             in a box of edge {l} all failed",
                RSA_ATTEMPTS_PER_SPHERE
            ),
        })
}

/// Renumbers positions by cell (stable, so the order within a cell is the drawing order).
fn in_cell_order(p: Positions, l: f64) -> Positions {
    let Some(grid) = CellGrid::new(l, 2.0) else {
        return p;
    };
    let (x, y, z) = p;
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by_key(|&i| grid.cell_of(x[i], y[i], z[i]));
    let pick = |c: &[f64]| order.iter().map(|&i| c[i]).collect();
    (pick(&x), pick(&y), pick(&z))
}

/// Spheres placed so far, indexed by cell for overlap queries (cells ≥ 1 wide).
struct Placed {
    l: f64,
    inv_l: f64,
    grid: Option<CellGrid>,
    cells: Vec<Vec<u32>>,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
}

impl Placed {
    fn new(l: f64, capacity: usize) -> Self {
        let grid = CellGrid::new(l, 1.0);
        let n_cells = grid.as_ref().map_or(1, CellGrid::n_cells);
        Self {
            l,
            inv_l: 1.0 / l,
            grid,
            cells: vec![Vec::new(); n_cells],
            x: Vec::with_capacity(capacity),
            y: Vec::with_capacity(capacity),
            z: Vec::with_capacity(capacity),
        }
    }

    fn cell(&self, x: f64, y: f64, z: f64) -> usize {
        self.grid.as_ref().map_or(0, |g| g.cell_of(x, y, z))
    }

    /// Whether a sphere at (x, y, z) would overlap any placed sphere other than `skip`.
    fn overlaps(&self, x: f64, y: f64, z: f64, skip: Option<u32>) -> bool {
        let clash = |j: u32| {
            if Some(j) == skip {
                return false;
            }
            let j = j as usize;
            let dx = min_image(x - self.x[j], self.l, self.inv_l);
            let dy = min_image(y - self.y[j], self.l, self.inv_l);
            let dz = min_image(z - self.z[j], self.l, self.inv_l);
            dx * dx + dy * dy + dz * dz < 1.0
        };
        match &self.grid {
            Some(g) => g
                .stencil(g.cell_of(x, y, z))
                .iter()
                .any(|&c| self.cells[c].iter().any(|&j| clash(j))),
            None => (0..self.x.len() as u32).any(clash),
        }
    }

    fn push(&mut self, x: f64, y: f64, z: f64) {
        let c = self.cell(x, y, z);
        self.cells[c].push(self.x.len() as u32);
        self.x.push(x);
        self.y.push(y);
        self.z.push(z);
    }

    fn move_to(&mut self, i: usize, x: f64, y: f64, z: f64) {
        let (old, new) = (
            self.cell(self.x[i], self.y[i], self.z[i]),
            self.cell(x, y, z),
        );
        if old != new {
            self.cells[old].retain(|&j| j as usize != i);
            self.cells[new].push(i as u32);
        }
        (self.x[i], self.y[i], self.z[i]) = (x, y, z);
    }
}

fn random_sequential(n: usize, l: f64, seed: u64) -> Option<Positions> {
    let mut rng = Counter::new(seed, Stream::Insertion, 0);
    let mut placed = Placed::new(l, n);
    let mut budget = RSA_ATTEMPTS_PER_SPHERE.saturating_mul(n);
    while placed.x.len() < n {
        let (x, y, z) = (rng.uniform() * l, rng.uniform() * l, rng.uniform() * l);
        if placed.overlaps(x, y, z, None) {
            budget = budget.checked_sub(1)?;
        } else {
            placed.push(x, y, z);
        }
    }
    Some((placed.x, placed.y, placed.z))
}

/// Simple-cubic, bcc and fcc unit cells: (sites per cell, basis in cell units, nearest-neighbour
/// distance in cell units).
type Lattice = (&'static [[f64; 3]], f64);
const LATTICES: [Lattice; 3] = [
    (&[[0.0, 0.0, 0.0]], 1.0),
    (&[[0.0, 0.0, 0.0], [0.5, 0.5, 0.5]], 0.866_025_403_784_438_6),
    (
        &[
            [0.0, 0.0, 0.0],
            [0.5, 0.5, 0.0],
            [0.5, 0.0, 0.5],
            [0.0, 0.5, 0.5],
        ],
        std::f64::consts::FRAC_1_SQRT_2,
    ),
];

/// N sites drawn at random from the lattice (of the three) with the widest nearest-neighbour
/// gap, then shuffled by hard-sphere Monte Carlo so the start carries no lattice order in the
/// particle positions beyond what the density forces.
fn lattice_shuffled(n: usize, l: f64, seed: u64) -> Option<Positions> {
    let (basis, spacing, cells) = LATTICES
        .iter()
        .map(|&(basis, nn)| {
            let cells = ((n as f64 / basis.len() as f64).cbrt().ceil() as usize).max(1);
            (basis, nn * l / cells as f64, cells)
        })
        .filter(|&(_, spacing, _)| spacing >= 1.0)
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let a = l / cells as f64;
    let mut sites = Vec::with_capacity(basis.len() * cells * cells * cells);
    for i in 0..cells {
        for j in 0..cells {
            for k in 0..cells {
                for b in basis {
                    sites.push([
                        (i as f64 + b[0]) * a,
                        (j as f64 + b[1]) * a,
                        (k as f64 + b[2]) * a,
                    ]);
                }
            }
        }
    }
    let mut rng = Counter::new(seed, Stream::Lattice, 0);
    // Partial Fisher–Yates: the first n sites become a uniform random subset.
    for i in 0..n {
        let j = i + rng.below(sites.len() - i);
        sites.swap(i, j);
    }
    let mut placed = Placed::new(l, n);
    for s in &sites[..n] {
        placed.push(s[0], s[1], s[2]);
    }
    let step = 0.5 * (spacing - 1.0).max(0.05);
    for _ in 0..LATTICE_SHUFFLE_SWEEPS {
        for _ in 0..n {
            let i = rng.below(n);
            let x = wrap(placed.x[i] + step * (2.0 * rng.uniform() - 1.0), l);
            let y = wrap(placed.y[i] + step * (2.0 * rng.uniform() - 1.0), l);
            let z = wrap(placed.z[i] + step * (2.0 * rng.uniform() - 1.0), l);
            if !placed.overlaps(x, y, z, Some(i as u32)) {
                placed.move_to(i, x, y, z);
            }
        }
    }
    Some((placed.x, placed.y, placed.z))
}

/// Charges +q on a random half of `n` particles and −q on the rest (the extra one of an odd `n`
/// gets −q), e.g. for a fixed-charge benchmark scene.
pub fn random_halves(n: usize, q: f64, seed: u64) -> Vec<f64> {
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&i| hash(seed, Stream::ChargeSign, i as u64, u64::MAX));
    let mut charges = vec![-q; n];
    for &i in &order[..n / 2] {
        charges[i] = q;
    }
    charges
}

/// The design note's start state for `params` (the positions and velocities of
/// [`crate::md::Simulation::new`]) with fixed charges ±`q` on random halves (seed
/// `charge_seed`): the charged-gas scene of the tests, benches and examples.
pub fn charged_start(
    params: &crate::md::MdParams,
    q: f64,
    charge_seed: u64,
) -> Result<crate::md::Particles, MdError> {
    params.validate()?;
    let n = params.n_particles;
    let (x, y, z) = positions(n, params.phi, params.box_length(), params.seed)?;
    let (vx, vy, vz) = velocities(n, params.initial_temperature, params.seed);
    Ok(crate::md::Particles {
        pos: [x, y, z],
        vel: [vx, vy, vz],
        q: random_halves(n, q, charge_seed),
    })
}

/// Maxwellian velocities with zero total momentum and ⟨v²⟩ = 3·t0 exactly.
pub fn velocities(n: usize, t0: f64, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Counter::new(seed, Stream::Velocity, 0);
    let mut v: [Vec<f64>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
    for i in 0..n {
        for c in &mut v {
            c[i] = rng.normal();
        }
    }
    for c in &mut v {
        let mean = c.iter().sum::<f64>() / n as f64;
        c.iter_mut().for_each(|u| *u -= mean);
    }
    let v2: f64 = v.iter().flat_map(|c| c.iter()).map(|u| u * u).sum::<f64>() / n as f64;
    let scale = (3.0 * t0 / v2).sqrt();
    for c in &mut v {
        c.iter_mut().for_each(|u| *u *= scale);
    }
    let [vx, vy, vz] = v;
    (vx, vy, vz)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn min_distance(p: &Positions, l: f64) -> f64 {
        let (x, y, z) = p;
        let mut best = f64::INFINITY;
        for i in 0..x.len() {
            for j in 0..i {
                let dx = min_image(x[i] - x[j], l, 1.0 / l);
                let dy = min_image(y[i] - y[j], l, 1.0 / l);
                let dz = min_image(z[i] - z[j], l, 1.0 / l);
                best = best.min((dx * dx + dy * dy + dz * dz).sqrt());
            }
        }
        best
    }

    fn edge(n: usize, phi: f64) -> f64 {
        (n as f64 * std::f64::consts::PI / (6.0 * phi)).cbrt()
    }

    #[test]
    fn both_strategies_place_non_overlapping_spheres() {
        for (n, phi) in [(400, 0.076), (400, 0.3), (500, 0.45), (1000, 0.5), (8, 0.5)] {
            let l = edge(n, phi);
            let p = positions(n, phi, l, 5).unwrap();
            assert_eq!(p.0.len(), n);
            assert!(min_distance(&p, l) >= 1.0, "n = {n}, phi = {phi}");
            assert!(p
                .0
                .iter()
                .chain(&p.1)
                .chain(&p.2)
                .all(|&c| (0.0..l).contains(&c)));
        }
    }

    #[test]
    fn random_halves_are_halves_and_depend_on_the_seed() {
        let a = random_halves(101, 1.0, 1);
        assert_eq!(a.iter().filter(|&&q| q > 0.0).count(), 50);
        assert_eq!(a.iter().sum::<f64>(), -1.0);
        assert_ne!(a, random_halves(101, 1.0, 2));
    }

    #[test]
    fn velocities_have_zero_momentum_and_the_set_temperature() {
        let (vx, vy, vz) = velocities(1000, 0.25, 9);
        for c in [&vx, &vy, &vz] {
            assert!(c.iter().sum::<f64>().abs() < 1e-12);
        }
        let v2: f64 = (0..1000)
            .map(|i| vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i])
            .sum::<f64>()
            / 1000.0;
        assert!((v2 - 0.75).abs() < 1e-12);
    }
}
