//! Particle-mesh Ewald (tin-foil boundary) as a [`CoulombSolver`]: the same splitting as
//! [`super::Ewald`], with the k-space sum replaced by a mesh (docs/md-coulomb-mesh.md):
//! - charges spread onto an M³ mesh with cardinal B-splines of order p (smooth PME);
//! - one real-to-complex FFT, multiplication by the optimal influence function for analytical
//!   differentiation ([`super::influence`], P3M-ad), one inverse FFT: the mesh potential;
//! - forces by differentiating the B-spline weights (so they are exactly minus the gradient of
//!   the mesh energy: energy is conserved by the integrator), minus their mean (the mesh breaks
//!   translation invariance by a force of the order of its error; removing the mean makes
//!   momentum exact);
//! - real space with the shifted force ([`Cutoff::ShiftedForce`]), so the short-range force is
//!   continuous at r_c and also the gradient of its energy.
//!
//! α, r_c, M and p come from [`MeshParameters::choose`] for a requested absolute RMS force
//! error, at least modelled cost. O(N) + O(M³ log M); M³ ∝ N at fixed accuracy and density.

use super::estimate::{self, mean_spacing};
use super::fft3::RealFft3;
use super::influence::{self, AxisFactors};
use super::real_space::{Cutoff, RealSpace};
use super::tuning::Workload;
use super::{Accelerations, ChargeSet, CoulombError, CoulombSolver};
use rayon::prelude::*;

/// Assignment orders considered by the automatic choice (B-spline order p: p points per axis).
pub const ORDERS: std::ops::RangeInclusive<usize> = 3..=7;
/// Mesh sizes considered: products of 2, 3 and 5 in this range (at 256³ the charge mesh, the
/// half spectrum, the influence table and the slab buffers take ≈ 0.5 GB).
pub const MESH_RANGE: (usize, usize) = (8, 256);
/// The parameters are chosen for an estimated error of `SAFETY × target` (the estimates
/// assume uncorrelated charges; the tests measure the actual error against Ewald).
pub const SAFETY: f64 = 0.7;

/// Modelled cost of the parts, relative to one real-space pair (computed once, both forces):
/// the per-particle overhead of the real-space cell scan, a particle's B-spline point
/// (spreading plus force interpolation), and a mesh point (both 3-D FFTs, the influence
/// function and the transposes; no visible log M growth for M = 64 … 128). Fitted to process
/// CPU times of one thread at N = 50 016 (docs/md-coulomb-mesh.md): 17.5 ns per pair, 0.4 µs
/// per particle, 2 ns per spline point, 22 ns per mesh point.
pub const COST_PER_PAIR: f64 = 1.0;
pub const COST_PER_PARTICLE: f64 = 23.0;
pub const COST_PER_SPLINE_POINT: f64 = 0.11;
pub const COST_PER_MESH_POINT: f64 = 1.25;

/// Splitting parameter, real-space cutoff, mesh and assignment order, with the error each
/// part is expected to contribute (relative ε, see [`estimate`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshParameters {
    pub alpha: f64,
    pub r_cut: f64,
    /// Mesh points per side, M.
    pub mesh: usize,
    /// B-spline order p.
    pub order: usize,
    pub real_error: f64,
    pub mesh_error: f64,
}

impl MeshParameters {
    /// Estimated total relative RMS force error.
    pub fn estimated_error(&self) -> f64 {
        self.real_error.hypot(self.mesh_error)
    }

    /// Parameters for an absolute RMS force error `rms_force_error` (units K q_rms²/d0²,
    /// [`estimate::relative_from_absolute`]) of `n_particles` random charges in a cube of edge
    /// `box_len`, for a uniform gas with the long range evaluated every step.
    pub fn choose(
        box_len: f64,
        n_particles: usize,
        rms_force_error: f64,
    ) -> Result<Self, CoulombError> {
        Self::choose_for(box_len, n_particles, rms_force_error, &Workload::uniform())
    }

    /// As [`MeshParameters::choose`], at least modelled cost for `workload`
    /// ([`MeshParameters::modelled_cost`]): for r_c on a grid in [a/2, L] and three splits of
    /// the error budget between real space (shifted force) and mesh, α follows from the
    /// real-space estimate and, for each order, the smallest mesh meeting the mesh estimate;
    /// the cheapest wins.
    pub fn choose_for(
        box_len: f64,
        n_particles: usize,
        rms_force_error: f64,
        workload: &Workload,
    ) -> Result<Self, CoulombError> {
        let relative = estimate::relative_from_absolute(rms_force_error, box_len, n_particles)?;
        let spacing = mean_spacing(box_len, n_particles);
        let density = n_particles as f64 / box_len.powi(3);
        let budget = SAFETY * relative;
        let meshes = mesh_sizes();
        let (r_lo, r_hi) = ((0.5 * spacing).min(box_len), box_len);
        let candidates = 32;
        let mut best: Option<(f64, MeshParameters)> = None;
        for c in 0..=candidates {
            let r_cut = r_lo * (r_hi / r_lo).powf(f64::from(c) / f64::from(candidates));
            for split in [0.5, 0.7, 0.85] {
                let real_budget = split * budget;
                let mesh_budget = (1.0 - split * split).sqrt() * budget;
                let pairs = workload.pair_density(r_cut, density);
                let (real_scale, mesh_scale) =
                    (workload.real_error_scale, workload.mesh_error_scale);
                let alpha = estimate::alpha_for_shifted_error_in(
                    r_cut,
                    spacing,
                    real_budget / real_scale,
                    pairs,
                );
                let real_error = real_scale
                    * estimate::real_space_error_shifted_in(alpha, r_cut, spacing, pairs);
                for order in ORDERS {
                    let error = |m: usize| {
                        mesh_scale
                            * influence::mesh_error(alpha, box_len / m as f64, order, spacing)
                    };
                    // Smallest mesh within budget (the error falls with M).
                    let Some(&largest) = meshes.last() else {
                        continue;
                    };
                    if error(largest) > mesh_budget {
                        continue;
                    }
                    let (mut lo, mut hi) = (0, meshes.len() - 1);
                    while lo < hi {
                        let mid = (lo + hi) / 2;
                        if error(meshes[mid]) <= mesh_budget {
                            hi = mid;
                        } else {
                            lo = mid + 1;
                        }
                    }
                    let mesh = meshes[hi];
                    let params = MeshParameters {
                        alpha,
                        r_cut,
                        mesh,
                        order,
                        real_error,
                        mesh_error: error(mesh),
                    };
                    let cost = params.modelled_cost(box_len, n_particles, workload);
                    if best.map_or(true, |(b, _)| cost < b) {
                        best = Some((cost, params));
                    }
                }
            }
        }
        best.map(|(_, p)| p).ok_or(CoulombError {
            name: "rms_force_error",
            value: rms_force_error,
            valid: "an accuracy the mesh reaches with at most 256^3 points; use the Ewald solver",
        })
    }

    /// Modelled cost of one step (units of one real-space pair): the real-space cell scan and
    /// pairs within r_c (half the partners of `workload`'s profile), every step; the B-spline
    /// points and the mesh every k steps, k = `workload.long_range.interval(1/α)`.
    pub fn modelled_cost(&self, box_len: f64, n_particles: usize, workload: &Workload) -> f64 {
        let n = n_particles as f64;
        let density = n / box_len.powi(3);
        let pairs = 0.5 * workload.neighbours_within(self.r_cut, density);
        let real = n * (COST_PER_PARTICLE + COST_PER_PAIR * pairs);
        let points = (self.mesh * self.mesh * self.mesh) as f64;
        let mesh =
            COST_PER_SPLINE_POINT * n * (self.order.pow(3) as f64) + points * COST_PER_MESH_POINT;
        let every = workload.long_range.interval(Some(1.0 / self.alpha));
        real + mesh / f64::from(every)
    }

    /// Checks explicitly given parameters (for tests, benches and expert use).
    pub fn given(
        box_len: f64,
        n_particles: usize,
        alpha: f64,
        r_cut: f64,
        mesh: usize,
        order: usize,
    ) -> Result<Self, CoulombError> {
        // Reuses the Ewald checks of box, α and r_c.
        estimate::check_parameters(box_len, n_particles, alpha, r_cut, 1)?;
        if !(MESH_RANGE.0..=MESH_RANGE.1).contains(&mesh) {
            return Err(CoulombError {
                name: "mesh",
                value: mesh as f64,
                valid: "8 <= mesh <= 256",
            });
        }
        if !(2..=10).contains(&order) || order > mesh {
            return Err(CoulombError {
                name: "order",
                value: order as f64,
                valid: "2 <= order <= 10, order <= mesh",
            });
        }
        let spacing = mean_spacing(box_len, n_particles);
        Ok(MeshParameters {
            alpha,
            r_cut,
            mesh,
            order,
            real_error: estimate::real_space_error_shifted(alpha, r_cut, spacing),
            mesh_error: influence::mesh_error(alpha, box_len / mesh as f64, order, spacing),
        })
    }
}

/// 2^a 3^b 5^c within [`MESH_RANGE`], ascending (sizes rustfft transforms fastest).
pub fn mesh_sizes() -> Vec<usize> {
    let mut out = Vec::new();
    let mut p2 = 1;
    while p2 <= MESH_RANGE.1 {
        let mut p3 = p2;
        while p3 <= MESH_RANGE.1 {
            let mut p5 = p3;
            while p5 <= MESH_RANGE.1 {
                if p5 >= MESH_RANGE.0 {
                    out.push(p5);
                }
                p5 *= 5;
            }
            p3 *= 3;
        }
        p2 *= 2;
    }
    out.sort_unstable();
    out
}

/// Weights and derivatives of the cardinal B-spline of order P for a charge at mesh
/// coordinate u = f + t, t ∈ [0, 1), on the P points s, s + 1, …, s + P − 1 with s = f − P + 1
/// (ascending): point s + i gets M_P(t + P − 1 − i), and d/du of it. Recursion
/// M_n(x) = [x M_{n−1}(x) + (n − x) M_{n−1}(x − 1)]/(n − 1), M_n'(x) = M_{n−1}(x) − M_{n−1}(x − 1),
/// from M_2(x) = 1 − |x − 1| (Essmann et al., J. Chem. Phys. 103, 8577 (1995), Eqs. 4.1–4.2).
#[inline(always)]
fn bspline<const P: usize>(t: f64) -> ([f64; P], [f64; P]) {
    // a[j] = M_n(t + j), j = 0..n, built up from n = 2.
    let mut a = [0.0; P];
    let mut da = [0.0; P];
    a[0] = t;
    a[1] = 1.0 - t;
    for n in 3..=P {
        if n == P {
            da[0] = a[0];
            for j in 1..n - 1 {
                da[j] = a[j] - a[j - 1];
            }
            da[n - 1] = -a[n - 2];
        }
        let inv = 1.0 / (n - 1) as f64;
        a[n - 1] = (1.0 - t) * a[n - 2] * inv;
        for j in (1..n - 1).rev() {
            a[j] = ((t + j as f64) * a[j] + (n as f64 - t - j as f64) * a[j - 1]) * inv;
        }
        a[0] *= t * inv;
    }
    if P == 2 {
        da[0] = 1.0;
        da[1] = -1.0;
    }
    let (mut w, mut dw) = ([0.0; P], [0.0; P]);
    for i in 0..P {
        w[i] = a[P - 1 - i];
        dw[i] = da[P - 1 - i];
    }
    (w, dw)
}

/// Particles per parallel task in the force interpolation (fixed: no thread-count effect).
const CHUNK: usize = 1024;
/// Most slabs of the parallel charge spreading (a fixed number: no thread-count effect).
const MAX_SLABS: usize = 16;

/// The first mesh point and the B-spline weights of one coordinate.
#[derive(Clone, Copy, Debug)]
struct Axis<const P: usize> {
    start: usize,
    w: [f64; P],
    dw: [f64; P],
}

#[inline(always)]
fn axis<const P: usize>(x: f64, m: usize, box_len: f64, cells_per_length: f64) -> Axis<P> {
    let u = crate::geometry::wrap(x, box_len) * cells_per_length;
    let f = crate::geometry::cell_coord(u, 1.0, m);
    let (w, dw) = bspline::<P>((u - f as f64).clamp(0.0, 1.0));
    Axis {
        start: (f + m * P - (P - 1)) % m,
        w,
        dw,
    }
}

impl<const P: usize> Axis<P> {
    /// The P mesh indices start, start + 1, … on a periodic axis of `m` points, each times
    /// `stride`, without a division per point (start < m and P ≤ m: one wrap at most).
    #[inline(always)]
    fn offsets(&self, m: usize, stride: usize) -> [usize; P] {
        let mut out = [0; P];
        let mut index = self.start;
        for o in &mut out {
            *o = index * stride;
            index += 1;
            if index == m {
                index = 0;
            }
        }
        out
    }
}

/// The B-spline axes of every particle: per particle and axis x, y, z the first mesh index in
/// `starts`, and P weights then P derivatives in `weights`.
#[derive(Clone, Debug, Default)]
struct Splines {
    starts: Vec<[usize; 3]>,
    weights: Vec<f64>,
}

impl Splines {
    /// Computes the axes of all particles for a mesh of `m` points per side, in parallel over
    /// fixed chunks (each particle's own, so any chunking gives the same bits).
    fn compute<const P: usize>(
        &mut self,
        p: ChargeSet<'_>,
        m: usize,
        box_len: f64,
        pool: &rayon::ThreadPool,
    ) {
        let cpl = m as f64 / box_len;
        let n = p.q.len();
        let stride = 6 * P;
        self.starts.resize(n, [0; 3]);
        self.weights.resize(n * stride, 0.0);
        pool.install(|| {
            self.starts
                .par_chunks_mut(CHUNK)
                .zip(self.weights.par_chunks_mut(CHUNK * stride))
                .enumerate()
                .for_each(|(chunk, (starts, weights))| {
                    let per_particle = starts.iter_mut().zip(weights.chunks_mut(stride));
                    for (k, (start, w)) in per_particle.enumerate() {
                        let i = chunk * CHUNK + k;
                        for (c, x) in [p.x[i], p.y[i], p.z[i]].into_iter().enumerate() {
                            let a = axis::<P>(x, m, box_len, cpl);
                            start[c] = a.start;
                            w[2 * P * c..][..P].copy_from_slice(&a.w);
                            w[2 * P * c + P..][..P].copy_from_slice(&a.dw);
                        }
                    }
                });
        });
    }

    /// The axes x, y, z of particle `i`.
    #[inline(always)]
    fn axes<const P: usize>(&self, i: usize) -> [Axis<P>; 3] {
        let w = &self.weights[6 * P * i..][..6 * P];
        std::array::from_fn(|c| {
            let mut a = Axis {
                start: self.starts[i][c],
                w: [0.0; P],
                dw: [0.0; P],
            };
            a.w.copy_from_slice(&w[2 * P * c..][..P]);
            a.dw.copy_from_slice(&w[2 * P * c + P..][..P]);
            a
        })
    }
}

/// The mesh part: spreading, FFTs, influence function, interpolation.
#[derive(Clone, Debug)]
struct Mesh {
    m: usize,
    order: usize,
    box_len: f64,
    fft: RealFft3,
    /// G_opt/V in the spectrum layout of [`RealFft3`] (ky, kz, kx).
    influence: Vec<f64>,
    /// The charge mesh, then (after the convolution) the potential mesh.
    charge: Vec<f64>,
    /// Spreading slabs: first x plane of each (ascending, last = M), and per slab its charge
    /// buffer (planes first .. next first + P − 1, unwrapped) and its particles.
    slab_bounds: Vec<usize>,
    slab_charge: Vec<Vec<f64>>,
    slab_members: Vec<Vec<u32>>,
    /// The B-spline weights of every particle for the current evaluation (computed once, used
    /// by the spreading and the interpolation).
    splines: Splines,
    force: [Vec<f64>; 3],
}

impl Mesh {
    fn new(box_len: f64, alpha: f64, m: usize, order: usize) -> Self {
        let fft = RealFft3::new(m);
        let h = m / 2 + 1;
        let factors = AxisFactors::new(m, box_len, order, alpha);
        let volume = box_len.powi(3);
        let mut influence = vec![0.0; fft.spectrum_len()];
        for ky in 0..m {
            for kz in 0..h {
                for kx in 0..m {
                    influence[(ky * h + kz) * m + kx] =
                        influence::influence(&factors, kx, ky, kz) / volume;
                }
            }
        }
        let slabs = (m / order).clamp(1, MAX_SLABS);
        let slab_bounds: Vec<usize> = (0..=slabs).map(|k| k * m / slabs).collect();
        let slab_charge = (0..slabs)
            .map(|k| vec![0.0; (slab_bounds[k + 1] - slab_bounds[k] + order - 1) * m * m])
            .collect();
        Self {
            m,
            order,
            box_len,
            charge: vec![0.0; m * m * m],
            fft,
            influence,
            slab_bounds,
            slab_charge,
            slab_members: vec![Vec::new(); slabs],
            splines: Splines::default(),
            force: [Vec::new(), Vec::new(), Vec::new()],
        }
    }

    /// Mesh energy ½ Σ ρ φ and the unit-prefactor forces (mean removed) in `self.force`.
    fn solve(&mut self, p: ChargeSet<'_>, pool: &rayon::ThreadPool) -> f64 {
        match self.order {
            3 => self.solve_order::<3>(p, pool),
            4 => self.solve_order::<4>(p, pool),
            5 => self.solve_order::<5>(p, pool),
            6 => self.solve_order::<6>(p, pool),
            7 => self.solve_order::<7>(p, pool),
            8 => self.solve_order::<8>(p, pool),
            9 => self.solve_order::<9>(p, pool),
            10 => self.solve_order::<10>(p, pool),
            _ => self.solve_order::<2>(p, pool),
        }
    }

    fn solve_order<const P: usize>(&mut self, p: ChargeSet<'_>, pool: &rayon::ThreadPool) -> f64 {
        self.splines.compute::<P>(p, self.m, self.box_len, pool);
        self.spread::<P>(p, pool);
        // E = (1/2V) Σ_k G |ρ̂|² and φ = IFFT(G ρ̂)/V (the influence table holds G/V).
        let energy = 0.5 * self.fft.convolve(&mut self.charge, &self.influence, pool);
        self.interpolate::<P>(p, pool);
        energy
    }

    /// Charge assignment: each slab task adds its particles (in index order) into its own
    /// buffer; the buffers are then added plane by plane in slab order. The sums therefore run
    /// in one fixed order whatever the thread count.
    fn spread<const P: usize>(&mut self, p: ChargeSet<'_>, pool: &rayon::ThreadPool) {
        let m = self.m;
        let bounds = &self.slab_bounds;
        for members in &mut self.slab_members {
            members.clear();
        }
        for i in 0..p.q.len() {
            if p.q[i] != 0.0 {
                let start = self.splines.starts[i][0];
                let slab = bounds.partition_point(|&b| b <= start) - 1;
                self.slab_members[slab].push(i as u32);
            }
        }
        let (members, splines) = (&self.slab_members, &self.splines);
        pool.install(|| {
            self.slab_charge
                .par_iter_mut()
                .enumerate()
                .for_each(|(k, buf)| {
                    buf.fill(0.0);
                    for &i in &members[k] {
                        let i = i as usize;
                        let [ax, ay, az] = splines.axes::<P>(i);
                        let plane0 = ax.start - bounds[k];
                        let rows = ay.offsets(m, m);
                        for a in 0..P {
                            let qa = p.q[i] * ax.w[a];
                            let plane = &mut buf[(plane0 + a) * m * m..][..m * m];
                            for b in 0..P {
                                let qab = qa * ay.w[b];
                                let row = &mut plane[rows[b]..][..m];
                                if az.start + P <= m {
                                    let run = &mut row[az.start..az.start + P];
                                    for (r, w) in run.iter_mut().zip(&az.w) {
                                        *r += qab * w;
                                    }
                                } else {
                                    for c in 0..P {
                                        row[(az.start + c) % m] += qab * az.w[c];
                                    }
                                }
                            }
                        }
                    }
                });
            let buffers = &self.slab_charge;
            self.charge
                .par_chunks_mut(m * m)
                .enumerate()
                .for_each(|(g, plane)| {
                    plane.fill(0.0);
                    for (k, buf) in buffers.iter().enumerate() {
                        // A slab buffer longer than the mesh wraps onto a plane more than once.
                        let mut local = (g + m - bounds[k]) % m;
                        while local * m * m < buf.len() {
                            let src = &buf[local * m * m..][..m * m];
                            plane.iter_mut().zip(src).for_each(|(d, s)| *d += s);
                            local += m;
                        }
                    }
                });
        });
    }

    /// Forces −q Σ ∇W φ per particle (independent, so any chunking gives the same bits), then
    /// the mean subtracted.
    fn interpolate<const P: usize>(&mut self, p: ChargeSet<'_>, pool: &rayon::ThreadPool) {
        let (m, l) = (self.m, self.box_len);
        let cpl = m as f64 / l;
        let n = p.q.len();
        for f in &mut self.force {
            f.clear();
            f.resize(n, 0.0);
        }
        let (phi, splines) = (&self.charge, &self.splines);
        let [force_x, force_y, force_z] = &mut self.force;
        let sums: Vec<[f64; 3]> = pool.install(|| {
            force_x
                .par_chunks_mut(CHUNK)
                .zip(force_y.par_chunks_mut(CHUNK))
                .zip(force_z.par_chunks_mut(CHUNK))
                .enumerate()
                .map(|(chunk, ((gx, gy), gz))| {
                    let mut sum = [0.0; 3];
                    for k in 0..gx.len() {
                        let i = chunk * CHUNK + k;
                        let q = p.q[i];
                        if q == 0.0 {
                            continue;
                        }
                        let [ax, ay, az] = splines.axes::<P>(i);
                        let mut g = [0.0; 3];
                        let (planes, rows) = (ax.offsets(m, m * m), ay.offsets(m, m));
                        let columns = az.offsets(m, 1);
                        let contiguous = az.start + P <= m;
                        for a in 0..P {
                            let plane = &phi[planes[a]..][..m * m];
                            // Sums over the (y, z) square of this plane: Σ w_y s, Σ w_y' s and
                            // Σ w_y s_z with s = Σ w_z φ, s_z = Σ w_z' φ along each z run.
                            let (mut sy, mut sdy, mut sz) = (0.0, 0.0, 0.0);
                            for b in 0..P {
                                let row = &plane[rows[b]..][..m];
                                let (mut s, mut s_z) = (0.0, 0.0);
                                if contiguous {
                                    let run = &row[az.start..az.start + P];
                                    for ((v, w), dw) in run.iter().zip(&az.w).zip(&az.dw) {
                                        s += w * v;
                                        s_z += dw * v;
                                    }
                                } else {
                                    for c in 0..P {
                                        let v = row[columns[c]];
                                        s += az.w[c] * v;
                                        s_z += az.dw[c] * v;
                                    }
                                }
                                sy += ay.w[b] * s;
                                sdy += ay.dw[b] * s;
                                sz += ay.w[b] * s_z;
                            }
                            g[0] += ax.dw[a] * sy;
                            g[1] += ax.w[a] * sdy;
                            g[2] += ax.w[a] * sz;
                        }
                        let scale = -q * cpl;
                        gx[k] = scale * g[0];
                        gy[k] = scale * g[1];
                        gz[k] = scale * g[2];
                        sum[0] += gx[k];
                        sum[1] += gy[k];
                        sum[2] += gz[k];
                    }
                    sum
                })
                .collect()
        });
        let mut mean = [0.0; 3];
        for s in &sums {
            for c in 0..3 {
                mean[c] += s[c];
            }
        }
        for (c, f) in self.force.iter_mut().enumerate() {
            let m = mean[c] / n as f64;
            f.iter_mut().for_each(|v| *v -= m);
        }
    }
}

/// Particle-mesh Ewald for a fixed cubic box of edge `box_len`.
#[derive(Clone, Debug)]
pub struct Pme {
    box_len: f64,
    n_particles: usize,
    params: MeshParameters,
    real: RealSpace,
    mesh: Mesh,
}

impl Pme {
    /// Mesh solver for an absolute RMS force error `rms_force_error` (units K q_rms²/d0²,
    /// [`estimate::ABSOLUTE_ACCURACY_RANGE`]), parameters from [`MeshParameters::choose`].
    pub fn new(
        box_len: f64,
        n_particles: usize,
        rms_force_error: f64,
    ) -> Result<Self, CoulombError> {
        Self::for_workload(box_len, n_particles, rms_force_error, &Workload::uniform())
    }

    /// Mesh solver with the parameters cheapest for `workload` ([`MeshParameters::choose_for`]).
    pub fn for_workload(
        box_len: f64,
        n_particles: usize,
        rms_force_error: f64,
        workload: &Workload,
    ) -> Result<Self, CoulombError> {
        let params = MeshParameters::choose_for(box_len, n_particles, rms_force_error, workload)?;
        Ok(Self::build(box_len, n_particles, params))
    }

    /// Mesh solver with explicitly given parameters ([`MeshParameters::given`]).
    pub fn with_parameters(
        box_len: f64,
        n_particles: usize,
        params: MeshParameters,
    ) -> Result<Self, CoulombError> {
        let checked = MeshParameters::given(
            box_len,
            n_particles,
            params.alpha,
            params.r_cut,
            params.mesh,
            params.order,
        )?;
        Ok(Self::build(box_len, n_particles, checked))
    }

    fn build(box_len: f64, n_particles: usize, params: MeshParameters) -> Self {
        Self {
            box_len,
            n_particles,
            params,
            real: RealSpace::with_cutoff(
                box_len,
                params.alpha,
                params.r_cut,
                n_particles,
                Cutoff::ShiftedForce,
            ),
            mesh: Mesh::new(box_len, params.alpha, params.mesh, params.order),
        }
    }

    pub fn parameters(&self) -> &MeshParameters {
        &self.params
    }

    pub fn box_len(&self) -> f64 {
        self.box_len
    }

    /// The particle count the parameters were chosen for.
    pub fn n_particles(&self) -> usize {
        self.n_particles
    }
}

/// Positions outside [0, L) are wrapped. Slices of different lengths panic (a programming
/// error of the caller).
impl CoulombSolver for Pme {
    fn add_short_range(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        super::add_real_space(&mut self.real, particles, prefactor, acc, pool)
    }

    fn set_short_range_energy_wanted(&mut self, wanted: bool) {
        self.real.set_energy_wanted(wanted);
    }

    fn add_long_range(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        super::check_lengths(&particles, &acc);
        if super::inactive(&particles, prefactor) {
            return 0.0;
        }
        let e_mesh = self.mesh.solve(particles, pool);
        let [fx, fy, fz] = &self.mesh.force;
        for (a, f) in [(acc.ax, fx), (acc.ay, fy), (acc.az, fz)] {
            a.iter_mut().zip(f).for_each(|(a, f)| *a += prefactor * f);
        }
        prefactor
            * (e_mesh
                + super::self_and_background_energy(self.params.alpha, self.box_len, particles.q))
    }

    /// 1/α, as for Ewald: the mesh carries the same erf(αr)/r part.
    fn long_range_length(&self) -> Option<f64> {
        Some(1.0 / self.params.alpha)
    }

    fn tune(
        &self,
        particles: ChargeSet<'_>,
        workload: &Workload,
        target: f64,
        pool: &rayon::ThreadPool,
    ) -> Option<Workload> {
        super::tuning::calibrate(self.box_len, particles, workload, target, pool)
    }

    fn modelled_cost(&self, workload: &Workload) -> Option<f64> {
        Some(
            self.params
                .modelled_cost(self.box_len, self.n_particles, workload),
        )
    }
}
