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

/// A uniformly random rotation (from a normalised quaternion of four standard normals).
fn random_rotation(rng: &mut SplitMix64) -> [[f64; 3]; 3] {
    let q = [rng.normal(), rng.normal(), rng.normal(), rng.normal()];
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let [w, x, y, z] = q.map(|c| c / n);
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

fn centred(p: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let n = p.len().max(1) as f64;
    let mut c = [0.0; 3];
    for r in p {
        for d in 0..3 {
            c[d] += r[d] / n;
        }
    }
    p.iter()
        .map(|r| [r[0] - c[0], r[1] - c[1], r[2] - c[2]])
        .collect()
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Two unit vectors perpendicular to `u` and to each other.
fn perpendicular_basis(u: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let a = if u[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let k = dot(a, u);
    let e1 = [a[0] - k * u[0], a[1] - k * u[1], a[2] - k * u[2]];
    let n1 = dot(e1, e1).sqrt();
    let e1 = e1.map(|c| c / n1);
    let e2 = [
        u[1] * e1[2] - u[2] * e1[1],
        u[2] * e1[0] - u[0] * e1[2],
        u[0] * e1[1] - u[1] * e1[0],
    ];
    (e1, e2)
}

/// Joins cluster `b` to cluster `a` by a ballistic collision: `b`, randomly rotated, travels in a
/// straight line along a random direction with a random impact parameter (uniform over the disc
/// that can give a contact) until one of its monomers first comes within `bond` of one of `a`'s;
/// it stops there, touching. Both are given centred; the union is returned.
fn ballistic_join(
    a: &[[f64; 3]],
    b: &[[f64; 3]],
    bond: f64,
    rng: &mut SplitMix64,
) -> Vec<[f64; 3]> {
    let radius = |p: &[[f64; 3]]| p.iter().map(|r| dot(*r, *r).sqrt()).fold(0.0, f64::max);
    let rot = random_rotation(rng);
    let b: Vec<[f64; 3]> = b
        .iter()
        .map(|r| [dot(rot[0], *r), dot(rot[1], *r), dot(rot[2], *r)])
        .collect();
    let reach = radius(a) + radius(&b) + bond;
    loop {
        let u = rng.unit_vector();
        let (e1, e2) = perpendicular_basis(u);
        // Uniform over the disc of radius `reach` perpendicular to u.
        let rho = reach * rng.uniform().sqrt();
        let phi = 2.0 * PI * rng.uniform();
        let off = [0, 1, 2].map(|d| rho * (phi.cos() * e1[d] + phi.sin() * e2[d]));
        // b's monomer j sits at b_j + off + t u; first t at which some pair is `bond` apart.
        let mut first = f64::INFINITY;
        for &ra in a {
            for &rb in &b {
                let s = [0, 1, 2].map(|d| ra[d] - rb[d] - off[d]);
                let along = dot(s, u);
                let perp2 = dot(s, s) - along * along;
                if perp2 < bond * bond {
                    first = first.min(along - (bond * bond - perp2).sqrt());
                }
            }
        }
        if first.is_finite() {
            let mut out = a.to_vec();
            out.extend(
                b.iter()
                    .map(|r| [0, 1, 2].map(|d| r[d] + off[d] + first * u[d])),
            );
            return centred(&out);
        }
    }
}

/// Hierarchical ballistic cluster–cluster aggregation (BCCA, Jullien & Kolb 1984, off-lattice):
/// 2^levels monomers, `bond` apart when touching; at every level the clusters are paired and each
/// pair joined by a ballistic collision ([`ballistic_join`]). Returns the clusters of every level
/// that has at least `min_mass` monomers (level k holds 2^(levels−k) clusters of 2^k monomers;
/// clusters of one level are independent, those of different levels nested), smallest first.
/// D_f ≈ 1.9 for large clusters. O(4^levels) work: meant for levels ≤ 10.
pub fn ballistic_cluster_cluster(
    levels: u32,
    bond: f64,
    min_mass: usize,
    rng: &mut SplitMix64,
) -> Vec<Vec<[f64; 3]>> {
    let mut level: Vec<Vec<[f64; 3]>> = (0..1usize << levels).map(|_| vec![[0.0; 3]]).collect();
    let mut out = Vec::new();
    while level.len() > 1 {
        level = level
            .chunks(2)
            .map(|pair| ballistic_join(&pair[0], &pair[1], bond, rng))
            .collect();
        if level[0].len() >= min_mass {
            out.extend(level.iter().cloned());
        }
    }
    out
}

/// Diffusion-limited particle–cluster aggregation (Witten & Sander 1981, off-lattice): `m`
/// monomers; each walker starts on a sphere just outside the cluster and performs Brownian motion
/// until it comes within `bond` of a monomer, where it stays (placed at exactly `bond` from the
/// nearest one). The Brownian motion is simulated exactly by jumps to a uniform point on the
/// largest sphere around the walker that holds no monomer within `bond` (first passage); a walker
/// that wanders beyond a few cluster radii is relaunched. D_f ≈ 2.5 in 3-D for large clusters.
pub fn diffusion_limited(m: usize, bond: f64, rng: &mut SplitMix64) -> Vec<[f64; 3]> {
    let mut p: Vec<[f64; 3]> = Vec::with_capacity(m);
    if m == 0 {
        return p;
    }
    // A dense grid of unit cells over [−half, half)³ holding the monomers, rebuilt larger when the
    // cluster outgrows it.
    let mut half: i64 = 8;
    let mut grid: Vec<Vec<u32>> = Vec::new();
    let index = |half: i64, c: [i64; 3]| -> Option<usize> {
        let side = 2 * half;
        let [x, y, z] = c.map(|v| v + half);
        ((0..side).contains(&x) && (0..side).contains(&y) && (0..side).contains(&z))
            .then(|| ((z * side + y) * side + x) as usize)
    };
    let cell = |r: [f64; 3]| r.map(|c| c.floor() as i64);
    let rebuild = |grid: &mut Vec<Vec<u32>>, half: i64, p: &[[f64; 3]]| {
        let side = (2 * half) as usize;
        grid.clear();
        grid.resize(side * side * side, Vec::new());
        for (j, r) in p.iter().enumerate() {
            if let Some(k) = index(half, cell(*r)) {
                grid[k].push(j as u32);
            }
        }
    };
    p.push([0.0; 3]);
    rebuild(&mut grid, half, &p);
    let mut r_max: f64 = 0.0;
    // Cells (edge 1) searched around the walker: every monomer within SEARCH is found.
    const SEARCH: i64 = 2;
    while p.len() < m {
        let launch = r_max + bond + 2.0;
        let mut w = rng.unit_vector().map(|c| c * launch);
        loop {
            let r = dot(w, w).sqrt();
            if r > 3.0 * launch + 20.0 {
                w = rng.unit_vector().map(|c| c * launch);
                continue;
            }
            // Distance to the nearest monomer: exact if below SEARCH, else a lower bound (every
            // monomer lies within r_max of the origin, and the search finds every one within
            // SEARCH of the walker).
            let mut near = r - r_max;
            let mut nearest = None;
            if near < SEARCH as f64 {
                near = SEARCH as f64;
                let c = cell(w);
                for dz in -SEARCH..=SEARCH {
                    for dy in -SEARCH..=SEARCH {
                        for dx in -SEARCH..=SEARCH {
                            let Some(k) = index(half, [c[0] + dx, c[1] + dy, c[2] + dz]) else {
                                continue;
                            };
                            for &j in &grid[k] {
                                let s = p[j as usize];
                                let d = [w[0] - s[0], w[1] - s[1], w[2] - s[2]];
                                let d = dot(d, d).sqrt();
                                if d < near {
                                    near = d;
                                    nearest = Some(j as usize);
                                }
                            }
                        }
                    }
                }
            }
            let gap = near - bond;
            if let (Some(j), true) = (nearest, gap < 1e-3 * bond) {
                // Stick at exactly `bond` from the nearest monomer.
                let s = p[j];
                let d = [w[0] - s[0], w[1] - s[1], w[2] - s[2]];
                let n = dot(d, d).sqrt().max(f64::MIN_POSITIVE);
                let at = [0, 1, 2].map(|k| s[k] + d[k] * bond / n);
                r_max = r_max.max(dot(at, at).sqrt());
                p.push(at);
                if (r_max + (SEARCH + 3) as f64) as i64 >= half {
                    half *= 2;
                    rebuild(&mut grid, half, &p);
                } else if let Some(k) = index(half, cell(at)) {
                    grid[k].push((p.len() - 1) as u32);
                }
                break;
            }
            let jump = rng.unit_vector();
            let len = gap.max(1e-3 * bond);
            w = [0, 1, 2].map(|k| w[k] + len * jump[k]);
        }
    }
    p
}
