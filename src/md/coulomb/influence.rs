//! The mesh part of particle–particle particle–mesh Ewald with B-spline charge assignment and
//! analytical differentiation (P3M-ad; smooth PME with the optimal influence function): the
//! optimal influence function G(k) and the RMS force error it leaves, both from the alias sums
//! of Hockney & Eastwood's error functional (Computer Simulation Using Particles, ch. 8;
//! Deserno & Holm, J. Chem. Phys. 109, 7678 (1998); for analytical differentiation Ballenegger,
//! Cerdà & Holm, J. Chem. Theory Comput. 8, 936 (2012)).
//!
//! Notation (unit charges, prefactor 1): mesh spacing h, assignment order p, splitting α,
//! reference potential φ̃(k) = 4π e^{−k²/4α²}/k², assignment function Ũ(k) = Π_d sinc(k_d h/2)^p,
//! aliases k_m = k + 2πm/h (m ∈ ℤ³). With u_m = Ũ²(k_m) and c_m = k_m² φ̃(k_m) = 4π e^{−k_m²/4α²}:
//!
//!   Q[G] = (1/V) Σ_k { Σ_m c_m²/k_m² − 2 G Σ_m u_m c_m + G² (Σ_m u_m)(Σ_m u_m k_m²) },
//!
//! minimised by G_opt = Σ_m u_m c_m / [(Σ_m u_m)(Σ_m u_m k_m²)]. All three alias sums in G_opt
//! factorise over the axes (c_m and u_m are products of one-axis factors), so G_opt costs
//! O(M³) from one-axis tables. For N random charges the RMS force error is
//! ΔF = Σq² (Q/(N V))^{1/2}, i.e. relative to F_s = (Σq²/N)/a²: ε_mesh = (a Q)^{1/2}.
//! Q is a mean over the mesh Brillouin zone: Q = h⁻³ ⟨I(k)⟩_BZ, taken here by the midpoint rule
//! (independent of L once the box holds many mesh cells).

use std::f64::consts::PI;

/// Aliases per axis in the one-axis sums (|m| ≤ this): the terms fall as (πm)^{−2p}, p ≥ 3.
const ALIASES_1D: i32 = 30;
/// Aliases per axis in the one non-separable sum Σ_m c_m²/k_m² (its terms fall as
/// e^{−k_m²/2α²}, below 1e-17 of the leading term beyond |m| = 2 for α h ≤ 1.6).
const ALIASES_3D: i32 = 2;
/// Midpoint samples per half-axis of the Brillouin zone in the error estimate.
const SAMPLES: usize = 6;

/// One-axis alias sums at wavenumber k: the m = 0 terms and the rest.
#[derive(Clone, Copy, Debug)]
struct AxisSums {
    /// Ũ_d²(k) (m = 0) and Σ_{m≠0} Ũ_d²(k_m).
    u0: f64,
    u_rest: f64,
    /// k² Ũ_d²(k) and Σ_{m≠0} k_m² Ũ_d²(k_m).
    t0: f64,
    t_rest: f64,
    /// Ũ_d² e^{−k²/4α²} and Σ_{m≠0} Ũ_d²(k_m) e^{−k_m²/4α²}.
    e0: f64,
    e_rest: f64,
}

impl AxisSums {
    fn new(k: f64, h: f64, order: usize, alpha: f64) -> Self {
        let inv4a2 = 0.25 / (alpha * alpha);
        let half = 0.5 * k * h;
        let sin_half = half.sin();
        let assignment2 = |m: i32| {
            let x = half + PI * f64::from(m);
            if x == 0.0 {
                1.0
            } else {
                // sin(x) = ±sin(kh/2) for every alias; the sign vanishes in the even power.
                (sin_half / x).powi(2 * order as i32)
            }
        };
        let u0 = assignment2(0);
        let mut s = AxisSums {
            u0,
            u_rest: 0.0,
            t0: k * k * u0,
            t_rest: 0.0,
            e0: u0 * (-k * k * inv4a2).exp(),
            e_rest: 0.0,
        };
        for m in (-ALIASES_1D..=ALIASES_1D).filter(|&m| m != 0) {
            let km = k + 2.0 * PI * f64::from(m) / h;
            let u = assignment2(m);
            s.u_rest += u;
            s.t_rest += km * km * u;
            s.e_rest += u * (-km * km * inv4a2).exp();
        }
        s
    }

    fn u(&self) -> f64 {
        self.u0 + self.u_rest
    }
    fn t(&self) -> f64 {
        self.t0 + self.t_rest
    }
    fn e(&self) -> f64 {
        self.e0 + self.e_rest
    }
}

/// Π(a_d + b_d) − Π a_d, expanded so that no large terms cancel.
fn product_excess(a: [f64; 3], b: [f64; 3]) -> f64 {
    b[0] * (a[1] + b[1]) * (a[2] + b[2]) + a[0] * b[1] * (a[2] + b[2]) + a[0] * a[1] * b[2]
}

/// G_opt on the mesh wavenumbers of one axis: the one-axis factors for signed mesh indices
/// n = 0, 1, …, M−1 (n > M/2 meaning n − M).
#[derive(Clone, Debug)]
pub struct AxisFactors {
    /// E_d/S_d² and T_d/S_d per mesh index (see [`influence`]).
    pub e_over_s2: Vec<f64>,
    pub t_over_s: Vec<f64>,
}

impl AxisFactors {
    pub fn new(mesh: usize, box_len: f64, order: usize, alpha: f64) -> Self {
        let h = box_len / mesh as f64;
        let (mut e_over_s2, mut t_over_s) = (Vec::with_capacity(mesh), Vec::with_capacity(mesh));
        for n in 0..mesh {
            let signed = if 2 * n > mesh {
                n as f64 - mesh as f64
            } else {
                n as f64
            };
            let s = AxisSums::new(2.0 * PI * signed / box_len, h, order, alpha);
            e_over_s2.push(s.e() / (s.u() * s.u()));
            t_over_s.push(s.t() / s.u());
        }
        Self {
            e_over_s2,
            t_over_s,
        }
    }
}

/// G_opt(k) = 4π Π_d (E_d/S_d²) / Σ_d (T_d/S_d) for the mesh wavevector with indices
/// (nx, ny, nz) (G = 0 at k = 0: tin-foil boundary, neutralising background).
#[inline]
pub fn influence(f: &AxisFactors, nx: usize, ny: usize, nz: usize) -> f64 {
    if nx == 0 && ny == 0 && nz == 0 {
        return 0.0;
    }
    let num = f.e_over_s2[nx] * f.e_over_s2[ny] * f.e_over_s2[nz];
    let den = f.t_over_s[nx] + f.t_over_s[ny] + f.t_over_s[nz];
    4.0 * PI * num / den
}

/// What the error integrand needs of one axis at one sampled wavenumber.
#[derive(Clone, Copy, Debug)]
struct AxisSample {
    sums: AxisSums,
    /// k_m and e^{−k_m²/2α²} for m = −ALIASES_3D ..= ALIASES_3D.
    k: [f64; 2 * ALIASES_3D as usize + 1],
    gauss2: [f64; 2 * ALIASES_3D as usize + 1],
}

impl AxisSample {
    fn new(k: f64, h: f64, order: usize, alpha: f64) -> Self {
        let mut s = AxisSample {
            sums: AxisSums::new(k, h, order, alpha),
            k: [0.0; 2 * ALIASES_3D as usize + 1],
            gauss2: [0.0; 2 * ALIASES_3D as usize + 1],
        };
        for (i, m) in (-ALIASES_3D..=ALIASES_3D).enumerate() {
            let km = k + 2.0 * PI * f64::from(m) / h;
            s.k[i] = km;
            s.gauss2[i] = (-km * km * 0.5 / (alpha * alpha)).exp();
        }
        s
    }
}

/// The integrand I(k) of Q[G_opt] (see the module docs) at one wavevector, computed from the
/// m ≠ 0 excesses so that the cancelling m = 0 terms never meet.
fn error_integrand(ax: [&AxisSample; 3]) -> f64 {
    let a = [ax[0].sums, ax[1].sums, ax[2].sums];
    let u0s = [a[0].u0, a[1].u0, a[2].u0];
    let u_rests = [a[0].u_rest, a[1].u_rest, a[2].u_rest];
    let u0 = u0s[0] * u0s[1] * u0s[2];
    let u_excess = product_excess(u0s, u_rests);
    let u_total = u0 + u_excess;
    // W = Σ_m u_m k_m² = Σ_d T_d Π_{d'≠d} S_d'.
    let mut w_total = 0.0;
    let mut w_excess = 0.0;
    for d in 0..3 {
        let (d1, d2) = ((d + 1) % 3, (d + 2) % 3);
        let lead = [a[d].t0, a[d1].u0, a[d2].u0];
        let rest = [a[d].t_rest, a[d1].u_rest, a[d2].u_rest];
        w_total += a[d].t() * a[d1].u() * a[d2].u();
        w_excess += product_excess(lead, rest);
    }
    // C = Σ_m u_m c_m = 4π Π_d E_d.
    let e0s = [a[0].e0, a[1].e0, a[2].e0];
    let e_rests = [a[0].e_rest, a[1].e_rest, a[2].e_rest];
    let c0 = 4.0 * PI * e0s[0] * e0s[1] * e0s[2];
    let c_excess = 4.0 * PI * product_excess(e0s, e_rests);
    // X = Σ_m c_m²/k_m² = 16π² Σ_m Π_d e^{−k_{d,m}²/2α²} / k_m², m = 0 apart.
    let zero = ALIASES_3D as usize;
    let kk = |i: usize, j: usize, l: usize| {
        ax[0].k[i] * ax[0].k[i] + ax[1].k[j] * ax[1].k[j] + ax[2].k[l] * ax[2].k[l]
    };
    let x0 = 16.0 * PI * PI * ax[0].gauss2[zero] * ax[1].gauss2[zero] * ax[2].gauss2[zero]
        / kk(zero, zero, zero);
    let mut x_excess = 0.0;
    let width = 2 * zero + 1;
    for i in 0..width {
        for j in 0..width {
            let gij = ax[0].gauss2[i] * ax[1].gauss2[j];
            for l in 0..width {
                if (i, j, l) != (zero, zero, zero) {
                    x_excess += gij * ax[2].gauss2[l] / kk(i, j, l);
                }
            }
        }
    }
    x_excess *= 16.0 * PI * PI;
    // X U W − C² with the (u0 c0)² terms cancelled analytically.
    let numerator = x0 * (u0 * w_excess + u_excess * w_total) + x_excess * u_total * w_total
        - 2.0 * c0 * c_excess
        - c_excess * c_excess;
    (numerator / (u_total * w_total)).max(0.0)
}

/// Estimated relative RMS force error ε_mesh = (a Q)^{1/2} of the mesh part with spacing
/// `h`, assignment `order` and splitting `alpha`, for uncorrelated charges at mean spacing
/// `spacing` (module docs).
pub fn mesh_error(alpha: f64, h: f64, order: usize, spacing: f64) -> f64 {
    mesh_error_sampled(alpha, h, order, spacing, SAMPLES)
}

/// As [`mesh_error`] with `samples` midpoint samples per half-axis (tests check convergence).
pub fn mesh_error_sampled(alpha: f64, h: f64, order: usize, spacing: f64, samples: usize) -> f64 {
    let dk = PI / h / samples as f64;
    let axis: Vec<AxisSample> = (0..samples)
        .map(|i| AxisSample::new((i as f64 + 0.5) * dk, h, order, alpha))
        .collect();
    let mut sum = 0.0;
    for x in &axis {
        for y in &axis {
            for z in &axis {
                sum += error_integrand([x, y, z]);
            }
        }
    }
    let q = sum / (samples * samples * samples) as f64 / h.powi(3);
    (spacing * q).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn influence_tends_to_the_reference_for_fine_meshes() {
        // At k ≪ π/h the aliases vanish and G_opt → φ̃(k)/Ũ²(k): the assignment deconvolved.
        let (l, m, p, alpha) = (20.0, 256, 5, 0.5);
        let f = AxisFactors::new(m, l, p, alpha);
        let k = 2.0 * PI / l;
        let x = k * (l / m as f64) / 2.0;
        let assignment2 = (x.sin() / x).powi(2 * p as i32);
        let reference = 4.0 * PI * (-k * k / (4.0 * alpha * alpha)).exp() / (k * k) / assignment2;
        let g = influence(&f, 1, 0, 0);
        assert!((g / reference - 1.0).abs() < 1e-9, "{g} vs {reference}");
        assert_eq!(influence(&f, 0, 0, 0), 0.0);
    }

    #[test]
    fn error_estimate_converges_in_samples_and_falls_with_h_and_order() {
        let (alpha, a) = (0.5, 1.9);
        for (h, p) in [(0.8, 3), (0.6, 5), (1.0, 7)] {
            let coarse = mesh_error_sampled(alpha, h, p, a, SAMPLES);
            let fine = mesh_error_sampled(alpha, h, p, a, 24);
            assert!(
                (coarse / fine - 1.0).abs() < 0.05,
                "h {h} p {p}: {coarse} vs {fine}"
            );
        }
        assert!(mesh_error(alpha, 0.5, 5, a) < mesh_error(alpha, 0.7, 5, a));
        assert!(mesh_error(alpha, 0.7, 6, a) < mesh_error(alpha, 0.7, 4, a));
    }
}
