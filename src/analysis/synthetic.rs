//! Synthetic snapshots with known structure, for tests, benchmarks and examples: straight chains,
//! square sheets and lattice balls of touching monomers, random walks, a random hard-sphere gas,
//! and a packer that places shapes in separate slots of a periodic box. A small seeded generator
//! (SplitMix64) makes everything reproducible without a dependency.

use super::Snapshot;
use crate::geometry::{cell_coord, min_image, neighbour_cell};
use std::f64::consts::PI;

/// An owned snapshot; [`OwnedSnapshot::view`] borrows it as a [`Snapshot`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OwnedSnapshot {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub vz: Vec<f64>,
    pub q: Vec<f64>,
    pub box_len: f64,
}

impl OwnedSnapshot {
    /// Monomers at `positions`, at rest and neutral, in a box of edge `box_len`.
    pub fn at_rest(positions: &[[f64; 3]], box_len: f64) -> Self {
        let n = positions.len();
        Self {
            x: positions.iter().map(|p| p[0]).collect(),
            y: positions.iter().map(|p| p[1]).collect(),
            z: positions.iter().map(|p| p[2]).collect(),
            vx: vec![0.0; n],
            vy: vec![0.0; n],
            vz: vec![0.0; n],
            q: vec![0.0; n],
            box_len,
        }
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    pub fn view(&self) -> Snapshot<'_> {
        Snapshot {
            x: &self.x,
            y: &self.y,
            z: &self.z,
            vx: &self.vx,
            vy: &self.vy,
            vz: &self.vz,
            q: &self.q,
            box_len: self.box_len,
        }
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny, well-mixed, seeded generator.
#[derive(Clone, Debug)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
    /// Uniform on the unit sphere.
    pub fn unit_vector(&mut self) -> [f64; 3] {
        let z = 2.0 * self.uniform() - 1.0;
        let phi = 2.0 * PI * self.uniform();
        let s = (1.0 - z * z).sqrt();
        [s * phi.cos(), s * phi.sin(), z]
    }
}

/// `m` monomers on a straight line, `spacing` apart.
pub fn straight_chain(m: usize, spacing: f64) -> Vec<[f64; 3]> {
    (0..m).map(|i| [i as f64 * spacing, 0.0, 0.0]).collect()
}

/// A `side × side` square patch of a square lattice with lattice constant `spacing`.
pub fn square_sheet(side: usize, spacing: f64) -> Vec<[f64; 3]> {
    let mut p = Vec::with_capacity(side * side);
    for j in 0..side {
        for i in 0..side {
            p.push([i as f64 * spacing, j as f64 * spacing, 0.0]);
        }
    }
    p
}

/// The points of a simple cubic lattice (constant `spacing`) within `radius` of a lattice point.
pub fn lattice_ball(radius: f64, spacing: f64) -> Vec<[f64; 3]> {
    let k = (radius / spacing).floor() as i64;
    let mut p = Vec::new();
    for a in -k..=k {
        for b in -k..=k {
            for c in -k..=k {
                let r = [a as f64 * spacing, b as f64 * spacing, c as f64 * spacing];
                if r[0] * r[0] + r[1] * r[1] + r[2] * r[2] <= radius * radius {
                    p.push(r);
                }
            }
        }
    }
    p
}

/// An ideal random walk of `m` monomers with steps of length `step` in uniformly random
/// directions. Monomers may overlap earlier ones (the walk is not self-avoiding): for a cluster
/// analysis it is still one connected cluster, with ⟨R_g²⟩ = step² (m² − 1)/(6m), so D_f = 2.
pub fn ideal_random_walk(m: usize, step: f64, rng: &mut SplitMix64) -> Vec<[f64; 3]> {
    let mut p = Vec::with_capacity(m);
    let mut r = [0.0; 3];
    for _ in 0..m {
        p.push(r);
        let u = rng.unit_vector();
        r = [r[0] + step * u[0], r[1] + step * u[1], r[2] + step * u[2]];
    }
    p
}

/// A self-avoiding growth walk of touching hard spheres: each new monomer sits at distance `step`
/// from the previous one, in a random direction redrawn until it is farther than `min_dist` from
/// every earlier monomer; a walk that gets stuck (100 redraws) is restarted. Its statistics are
/// those of a kinetic growth walk, in the self-avoiding-walk class (D_f = 1/ν ≈ 1.70) for long
/// chains. O(m²) per walk: meant for m up to a few hundred. `None` after 1000 restarts (e.g.
/// `min_dist` too large for `step`).
pub fn self_avoiding_walk(
    m: usize,
    step: f64,
    min_dist: f64,
    rng: &mut SplitMix64,
) -> Option<Vec<[f64; 3]>> {
    let mut p: Vec<[f64; 3]> = Vec::with_capacity(m);
    'restart: for _ in 0..1000 {
        p.clear();
        p.push([0.0; 3]);
        while p.len() < m {
            let last = p[p.len() - 1];
            let mut placed = false;
            for _ in 0..100 {
                let u = rng.unit_vector();
                let r = [
                    last[0] + step * u[0],
                    last[1] + step * u[1],
                    last[2] + step * u[2],
                ];
                let clear = p[..p.len() - 1].iter().all(|s| {
                    let d = [r[0] - s[0], r[1] - s[1], r[2] - s[2]];
                    d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > min_dist * min_dist
                });
                if clear {
                    p.push(r);
                    placed = true;
                    break;
                }
            }
            if !placed {
                continue 'restart;
            }
        }
        p.truncate(m);
        return Some(p);
    }
    None
}

/// Places every shape in its own cubic slot of a periodic box, slots separated by at least `gap`
/// (choose gap > cutoff so shapes stay separate clusters). Returns the snapshot (at rest,
/// neutral) and, per shape, the range of its monomer indices.
pub fn pack(shapes: &[Vec<[f64; 3]>], gap: f64) -> (OwnedSnapshot, Vec<std::ops::Range<usize>>) {
    let bounds = |s: &[[f64; 3]]| {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in s {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        (lo, hi)
    };
    let extent = shapes
        .iter()
        .filter(|s| !s.is_empty())
        .map(|s| {
            let (lo, hi) = bounds(s);
            (0..3).map(|d| hi[d] - lo[d]).fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    let slot = extent + gap;
    let per_edge = (shapes.len() as f64).cbrt().ceil().max(1.0) as usize;
    let per_edge = if per_edge.pow(3) < shapes.len() {
        per_edge + 1
    } else {
        per_edge
    };
    let box_len = slot * per_edge as f64;
    let mut positions = Vec::new();
    let mut ranges = Vec::with_capacity(shapes.len());
    for (k, s) in shapes.iter().enumerate() {
        let start = positions.len();
        if !s.is_empty() {
            let (lo, _) = bounds(s);
            let origin = [
                (k % per_edge) as f64 * slot + 0.5 * gap,
                ((k / per_edge) % per_edge) as f64 * slot + 0.5 * gap,
                (k / (per_edge * per_edge)) as f64 * slot + 0.5 * gap,
            ];
            positions.extend(s.iter().map(|p| {
                [
                    origin[0] + p[0] - lo[0],
                    origin[1] + p[1] - lo[1],
                    origin[2] + p[2] - lo[2],
                ]
            }));
        }
        ranges.push(start..positions.len());
    }
    (OwnedSnapshot::at_rest(&positions, box_len), ranges)
}

/// Box edge for `n` monomers at filling fraction φ: L = (nπ/(6φ))^{1/3}.
pub fn box_for_filling(n: usize, phi: f64) -> f64 {
    (n as f64 * PI / (6.0 * phi)).cbrt()
}

/// `n` non-overlapping unit spheres (centres > 1 apart) at random positions (random sequential
/// addition) in the box for filling fraction `phi`; Maxwellian velocities of temperature
/// `temperature` (monomer mass 1) and standard-normal charges. Practical for φ up to ~0.3;
/// `None` for φ or T outside 0 < φ ≤ 0.5, T ≥ 0 (finite), or after 1000 n + 10⁶ failed
/// insertions (random sequential addition jams near φ ≈ 0.38).
pub fn random_gas(
    n: usize,
    phi: f64,
    temperature: f64,
    rng: &mut SplitMix64,
) -> Option<OwnedSnapshot> {
    if !(phi > 0.0 && phi <= 0.5 && temperature >= 0.0 && temperature.is_finite()) {
        return None;
    }
    let l = box_for_filling(n, phi);
    // Cells of edge ≥ 1 (the overlap distance), at most ~8 per sphere.
    let nc = (l.floor().min((8.0 * n as f64).cbrt().ceil()) as usize).max(1);
    let inv_l = 1.0 / l;
    let scale = nc as f64 / l;
    let cell = |v: f64| cell_coord(v, scale, nc);
    let mut grid: Vec<Vec<u32>> = vec![Vec::new(); nc * nc * nc];
    let mut pos: Vec<[f64; 3]> = Vec::with_capacity(n);
    let mut failures = 0usize;
    while pos.len() < n {
        if failures > 1000 * n + 1_000_000 {
            return None;
        }
        let r = [rng.uniform() * l, rng.uniform() * l, rng.uniform() * l];
        let c = [cell(r[0]), cell(r[1]), cell(r[2])];
        let mut clear = true;
        'search: for dz in 0..3 {
            for dy in 0..3 {
                for dx in 0..3 {
                    let idx = |d: i32, c: usize| neighbour_cell(c, d - 1, nc);
                    let g = (idx(dz, c[2]) * nc + idx(dy, c[1])) * nc + idx(dx, c[0]);
                    for &j in &grid[g] {
                        let s = pos[j as usize];
                        let mut d2 = 0.0;
                        for a in 0..3 {
                            let d = min_image(r[a] - s[a], l, inv_l);
                            d2 += d * d;
                        }
                        if d2 <= 1.0 {
                            clear = false;
                            break 'search;
                        }
                    }
                }
            }
        }
        if clear {
            grid[(c[2] * nc + c[1]) * nc + c[0]].push(pos.len() as u32);
            pos.push(r);
        } else {
            failures += 1;
        }
    }
    let mut s = OwnedSnapshot::at_rest(&pos, l);
    thermalize(&mut s, temperature, rng);
    Some(s)
}

/// `n` monomers as ideal random walks of `chain` monomers (step 1) started at random points of
/// the box for filling fraction `phi`; walks may overlap and touch one another, so clusters form
/// at all sizes. Velocities Maxwellian at `temperature`, charges standard normal. A `chain` of 0
/// is taken as 1.
pub fn random_walk_gas(
    n: usize,
    chain: usize,
    phi: f64,
    temperature: f64,
    rng: &mut SplitMix64,
) -> OwnedSnapshot {
    let l = box_for_filling(n, phi);
    let mut pos = Vec::with_capacity(n);
    while pos.len() < n {
        let start = [rng.uniform() * l, rng.uniform() * l, rng.uniform() * l];
        let m = chain.max(1).min(n - pos.len());
        pos.extend(
            ideal_random_walk(m, 1.0, rng)
                .into_iter()
                .map(|p| [start[0] + p[0], start[1] + p[1], start[2] + p[2]]),
        );
    }
    let mut s = OwnedSnapshot::at_rest(&pos, l);
    thermalize(&mut s, temperature, rng);
    s
}

/// Gives every monomer a Maxwellian velocity of temperature `temperature` (mass 1) and a
/// standard-normal charge.
pub fn thermalize(s: &mut OwnedSnapshot, temperature: f64, rng: &mut SplitMix64) {
    let sd = temperature.sqrt();
    for i in 0..s.len() {
        s.vx[i] = sd * rng.normal();
        s.vy[i] = sd * rng.normal();
        s.vz[i] = sd * rng.normal();
        s.q[i] = rng.normal();
    }
}
