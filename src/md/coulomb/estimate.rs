//! Error estimates (Kolafa & Perram, Mol. Simul. 9, 351 (1992)) and the choice of the Ewald
//! splitting parameter α, real-space cutoff r_c and reciprocal cutoff for a requested accuracy.
//!
//! **Accuracy measure** (see `docs/md-coulomb.md`). For charges q_i in a cube of edge L with
//! N particles, Q = Σ q_i² and mean spacing a = (L³/N)^{1/3}, the force scale is
//! F_s = (Q/N)/a² (the Coulomb force between two r.m.s. charges at the mean spacing), and the
//! *relative RMS force error* of a solver is
//!   ε = sqrt( (1/N) Σ_i |F_i − F_i^exact|² ) / F_s      (prefactor K = 1; K cancels).
//! It is invariant under q → λq, K → μK and L → λL at fixed N, so a target means the same thing
//! whatever the charges.
//!
//! For random, uncorrelated charges the estimates (derived in the doc; the real-space one is
//! Kolafa–Perram's, the reciprocal one is the same random-phase argument for a spherical cutoff
//! |k| ≤ k_c) are, in these units,
//!   ε_real  = 2 (a/r_c)^{1/2} exp(−α² r_c²),
//!   ε_recip = α (8a/k_c)^{1/2} exp(−k_c²/(4α²)).
//! Both depend only on the box through a; a mesh solver can reuse [`real_space_error`].

use super::CoulombError;
use std::f64::consts::PI;

/// Accepted targets for the relative RMS force error (inclusive).
pub const ACCURACY_RANGE: (f64, f64) = (1e-10, 1e-1);

/// Relative cost of one real-space pair (pairs within r_c counted from both sides) and of one
/// (particle, half-space k-vector) in the Ewald reciprocal sum; their ratio is measured by
/// `cargo bench --bench coulomb` (CPU-time columns) on the 2-core VM, see `docs/md-coulomb.md`.
pub const COST_PER_PAIR: f64 = 1.0;
pub const COST_PER_KVECTOR: f64 = 0.1;

/// The parameters are chosen for an estimated error of `SAFETY × target`: the two estimates
/// scatter by ±15 % about the measured errors (random configurations, N = 40 … 500; see the
/// tests), and the target is a bound, not a mean.
pub const SAFETY: f64 = 0.75;

/// Largest reciprocal cutoff index of plain Ewald (≈ 5.5e5 half-space k-vectors): beyond it a
/// mesh method is the tool, and the k-space buffers would grow past ~100 MB.
pub const MAX_K_INDEX: u32 = 64;

/// Splitting parameter, cutoffs and the error each part is expected to contribute.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EwaldParameters {
    /// Splitting parameter α (inverse length): erfc(αr)/r is summed in real space.
    pub alpha: f64,
    /// Real-space cutoff r_c.
    pub r_cut: f64,
    /// Reciprocal cutoff as an integer: all k = 2π m/L with 0 < |m|² ≤ k_max_index².
    pub k_max_index: u32,
    /// Estimated relative RMS force error of the real-space part.
    pub real_error: f64,
    /// Estimated relative RMS force error of the reciprocal part.
    pub recip_error: f64,
}

impl EwaldParameters {
    /// Estimated total relative RMS force error (the two parts are uncorrelated).
    pub fn estimated_error(&self) -> f64 {
        self.real_error.hypot(self.recip_error)
    }
}

/// Mean spacing a = (L³/N)^{1/3}.
pub fn mean_spacing(box_len: f64, n_particles: usize) -> f64 {
    box_len / (n_particles as f64).cbrt()
}

/// F_s = (Σq²/N)/a², the scale of the relative force error (prefactor 1).
pub fn force_scale(box_len: f64, charges: &[f64]) -> f64 {
    let n = charges.len();
    let q2: f64 = charges.iter().map(|q| q * q).sum();
    q2 / n as f64 / mean_spacing(box_len, n).powi(2)
}

/// Estimated relative RMS force error of a real-space sum truncated at `r_cut`.
pub fn real_space_error(alpha: f64, r_cut: f64, spacing: f64) -> f64 {
    2.0 * (spacing / r_cut).sqrt() * (-(alpha * r_cut).powi(2)).exp()
}

/// Estimated relative RMS force error of an Ewald k-sum over |k| ≤ `k_cut`.
pub fn reciprocal_error(alpha: f64, k_cut: f64, spacing: f64) -> f64 {
    alpha * (8.0 * spacing / k_cut).sqrt() * (-(k_cut / (2.0 * alpha)).powi(2)).exp()
}

/// α such that the real-space error at `r_cut` is `target` (α r_c ≥ 1 at least).
pub fn alpha_for_real_error(r_cut: f64, spacing: f64, target: f64) -> f64 {
    let arg = 2.0 * (spacing / r_cut).sqrt() / target;
    arg.ln().max(1.0).sqrt() / r_cut
}

/// Smallest k_c with reciprocal error ≤ `target` (bisection; the error falls monotonically
/// in k_c).
pub fn k_cut_for_recip_error(alpha: f64, spacing: f64, target: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 2.0 * alpha);
    while reciprocal_error(alpha, hi, spacing) > target {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if reciprocal_error(alpha, mid, spacing) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn check_box(box_len: f64, n_particles: usize) -> Result<(), CoulombError> {
    CoulombError::check(
        "box_len",
        box_len,
        f64::MIN_POSITIVE,
        f64::MAX,
        "0 < box_len (finite)",
    )?;
    if n_particles == 0 {
        return Err(CoulombError {
            name: "n_particles",
            value: 0.0,
            valid: "n_particles >= 1",
        });
    }
    Ok(())
}

/// Checks a requested relative RMS force error against [`ACCURACY_RANGE`].
pub fn check_accuracy(target: f64) -> Result<f64, CoulombError> {
    CoulombError::check(
        "target_relative_rms_force_error",
        target,
        ACCURACY_RANGE.0,
        ACCURACY_RANGE.1,
        "1e-10 <= target_relative_rms_force_error <= 1e-1",
    )
}

/// Plain Ewald parameters for `target`: the error budget is split evenly (ε_real = ε_recip =
/// SAFETY · target/√2) and r_c ∈ [a/2, L] minimises the cost model
/// `COST_PER_PAIR · n (4π/3) r_c³ + COST_PER_KVECTOR · (2π/3) m_max³` per particle.
pub fn choose_ewald(
    box_len: f64,
    n_particles: usize,
    target: f64,
) -> Result<EwaldParameters, CoulombError> {
    check_box(box_len, n_particles)?;
    check_accuracy(target)?;
    let spacing = mean_spacing(box_len, n_particles);
    let density = n_particles as f64 / box_len.powi(3);
    let part = SAFETY * target / std::f64::consts::SQRT_2;
    let (r_lo, r_hi) = ((0.5 * spacing).min(box_len), box_len);
    let candidates = 400;
    let evaluate = |c: u32| {
        let r_cut = r_lo * (r_hi / r_lo).powf(f64::from(c) / f64::from(candidates));
        let alpha = alpha_for_real_error(r_cut, spacing, part);
        let k_cut = k_cut_for_recip_error(alpha, spacing, part);
        let m_max = (k_cut * box_len / (2.0 * PI)).ceil().clamp(1.0, 1e9);
        let cost = COST_PER_PAIR * density * 4.0 * PI / 3.0 * r_cut.powi(3)
            + COST_PER_KVECTOR * 2.0 * PI / 3.0 * m_max.powi(3);
        let params = EwaldParameters {
            alpha,
            r_cut,
            k_max_index: m_max as u32,
            real_error: real_space_error(alpha, r_cut, spacing),
            recip_error: reciprocal_error(alpha, 2.0 * PI * m_max / box_len, spacing),
        };
        (cost, params)
    };
    let best = (0..=candidates)
        .map(evaluate)
        .filter(|(_, p)| p.k_max_index <= MAX_K_INDEX)
        .fold(
            None,
            |best: Option<(f64, EwaldParameters)>, next| match best {
                Some(b) if b.0 <= next.0 => Some(b),
                _ => Some(next),
            },
        );
    // r_c = L always passes the filter (α L ≈ 5 needs m_max ≈ 10), so this error is a guard.
    best.map(|(_, p)| p).ok_or(CoulombError {
        name: "n_particles",
        value: n_particles as f64,
        valid: "few enough particles for plain Ewald (k_max_index <= 64); use a mesh solver",
    })
}

/// Checks explicitly given parameters (for tests and expert use).
pub fn check_parameters(
    box_len: f64,
    n_particles: usize,
    alpha: f64,
    r_cut: f64,
    k_max_index: u32,
) -> Result<EwaldParameters, CoulombError> {
    check_box(box_len, n_particles)?;
    CoulombError::check(
        "alpha",
        alpha,
        f64::MIN_POSITIVE,
        f64::MAX,
        "0 < alpha (finite)",
    )?;
    CoulombError::check(
        "r_cut",
        r_cut,
        f64::MIN_POSITIVE,
        4.0 * box_len,
        "0 < r_cut <= 4 box_len",
    )?;
    if !(1..=MAX_K_INDEX).contains(&k_max_index) {
        return Err(CoulombError {
            name: "k_max_index",
            value: f64::from(k_max_index),
            valid: "1 <= k_max_index <= 64",
        });
    }
    let spacing = mean_spacing(box_len, n_particles);
    Ok(EwaldParameters {
        alpha,
        r_cut,
        k_max_index,
        real_error: real_space_error(alpha, r_cut, spacing),
        recip_error: reciprocal_error(alpha, 2.0 * PI * f64::from(k_max_index) / box_len, spacing),
    })
}

// ---- the one accuracy measure, in absolute terms ------------------------------------------

/// Accepted targets for the absolute RMS force error (inclusive), in units of
/// K·q_rms²/d0² (see [`relative_from_absolute`]).
pub const ABSOLUTE_ACCURACY_RANGE: (f64, f64) = (1e-12, 1e-2);

/// The relative error ε = ΔF_rms/F_s that a requested **absolute** RMS force error means.
///
/// The project's one accuracy measure (docs/md-coulomb-accuracy.md) is
///   ε_abs = ΔF_rms / (K q_rms²/d0²),   q_rms² = Σq²/N,
/// the RMS force error in units of the force between two r.m.s. charges one diameter apart.
/// For unit charges it is LAMMPS' `kspace_style … accuracy` (force between unit charges at unit
/// distance). Since F_s = K q_rms²/a² with a the mean spacing in d0, ε = ε_abs · a², capped at
/// 0.1 (a dilute box asked for a loose absolute error gets 10 % relative, never worse).
pub fn relative_from_absolute(
    absolute: f64,
    box_len: f64,
    n_particles: usize,
) -> Result<f64, CoulombError> {
    check_box(box_len, n_particles)?;
    CoulombError::check(
        "rms_force_error",
        absolute,
        ABSOLUTE_ACCURACY_RANGE.0,
        ABSOLUTE_ACCURACY_RANGE.1,
        "1e-12 <= rms_force_error <= 1e-2 (units K q_rms^2/d0^2)",
    )?;
    let relative = (absolute * mean_spacing(box_len, n_particles).powi(2)).min(ACCURACY_RANGE.1);
    CoulombError::check(
        "rms_force_error",
        absolute,
        ACCURACY_RANGE.0 / mean_spacing(box_len, n_particles).powi(2),
        ABSOLUTE_ACCURACY_RANGE.1,
        "rms_force_error * a^2 >= 1e-10 (a: mean spacing in d0)",
    )?;
    Ok(relative)
}

// ---- shifted-force real space --------------------------------------------------------------

/// Estimated relative RMS force error of a real-space sum with the **shifted force**
/// f(r) − f(r_c) inside r_c: the truncation error of [`real_space_error`] plus, in quadrature,
/// the shift itself, which acts on every partner within r_c with random sign. By the same
/// random-phase argument (ε² = a ∫ 4πr² δf² dr for uncorrelated uniform partners), the shift
/// adds ε_shift² = a (4π/3) r_c³ f(r_c)², f(r_c) the unit-charge screened force at r_c.
pub fn real_space_error_shifted(alpha: f64, r_cut: f64, spacing: f64) -> f64 {
    real_space_error_shifted_in(alpha, r_cut, spacing, PairDensity::UNIFORM)
}

/// Partner density of a clustered configuration relative to the uniform gas, for the
/// real-space estimate: `at_cut` = g(r_c), the pair correlation at the cut (the truncation
/// error comes from the partners just beyond r_c), and `within` = the partners within r_c over
/// the uniform count (the shift acts on each of them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairDensity {
    pub at_cut: f64,
    pub within: f64,
}

impl PairDensity {
    pub const UNIFORM: PairDensity = PairDensity {
        at_cut: 1.0,
        within: 1.0,
    };
}

/// [`real_space_error_shifted`] with the random-phase sums weighted by `density`: the
/// truncation part by g(r_c), the shift by the partners within r_c.
pub fn real_space_error_shifted_in(
    alpha: f64,
    r_cut: f64,
    spacing: f64,
    density: PairDensity,
) -> f64 {
    let f_c = super::special::screened_force(alpha, r_cut);
    let shift2 = spacing * 4.0 * PI / 3.0 * r_cut.powi(3) * f_c * f_c * density.within;
    (real_space_error(alpha, r_cut, spacing) * density.at_cut.sqrt()).hypot(shift2.sqrt())
}

/// α such that the shifted-force real-space error at `r_cut` is `target` (bisection; the
/// error falls monotonically in α over the bracket).
pub fn alpha_for_shifted_error(r_cut: f64, spacing: f64, target: f64) -> f64 {
    alpha_for_shifted_error_in(r_cut, spacing, target, PairDensity::UNIFORM)
}

/// As [`alpha_for_shifted_error`] for [`real_space_error_shifted_in`].
pub fn alpha_for_shifted_error_in(
    r_cut: f64,
    spacing: f64,
    target: f64,
    density: PairDensity,
) -> f64 {
    let error = |alpha: f64| real_space_error_shifted_in(alpha, r_cut, spacing, density);
    let (mut lo, mut hi) = (1.0 / r_cut, 2.0 / r_cut);
    while error(hi) > target && hi < 1e3 / r_cut {
        lo = hi;
        hi *= 2.0;
    }
    for _ in 0..80 {
        let mid = 0.5 * (lo + hi);
        if error(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}
