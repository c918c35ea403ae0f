//! Plain Ewald summation (tin-foil boundary) as a [`CoulombSolver`]:
//!   E = E_real + E_recip + E_self + E_background,
//!   E_self = −(α/√π) Σ q_i²,   E_background = −π (Σ q_i)² / (2 V α²),
//! with E_real from [`RealSpace`] and E_recip from the k-sum.
//! A non-neutral box is treated as neutralised by a uniform background (the usual convention:
//! the background adds only the constant E_background and exerts no force).
//! Parameters come from [`choose_ewald`](super::estimate::choose_ewald) for a requested
//! relative RMS force error (defined in [`estimate`]).

use super::estimate::{self, EwaldParameters};
use super::real_space::RealSpace;
use super::reciprocal::Reciprocal;
use super::{Accelerations, ChargeSet, CoulombError, CoulombSolver};
use std::f64::consts::PI;

/// Ewald sum for a fixed cubic box of edge `box_len`.
#[derive(Clone, Debug)]
pub struct Ewald {
    box_len: f64,
    n_particles: usize,
    params: EwaldParameters,
    real: RealSpace,
    recip: Reciprocal,
}

impl Ewald {
    /// Ewald solver whose parameters give an estimated relative RMS force error
    /// `target_relative_rms_force_error` (in [`estimate::ACCURACY_RANGE`]) for
    /// `n_particles` random charges in a cube of edge `box_len`.
    pub fn new(
        box_len: f64,
        n_particles: usize,
        target_relative_rms_force_error: f64,
    ) -> Result<Self, CoulombError> {
        let params = estimate::choose_ewald(box_len, n_particles, target_relative_rms_force_error)?;
        Ok(Self::build(box_len, n_particles, params))
    }

    /// Ewald solver with explicitly given α, r_c and reciprocal cutoff index
    /// (k = 2πm/L, 0 < |m| ≤ `k_max_index`).
    pub fn with_parameters(
        box_len: f64,
        n_particles: usize,
        alpha: f64,
        r_cut: f64,
        k_max_index: u32,
    ) -> Result<Self, CoulombError> {
        let params = estimate::check_parameters(box_len, n_particles, alpha, r_cut, k_max_index)?;
        Ok(Self::build(box_len, n_particles, params))
    }

    fn build(box_len: f64, n_particles: usize, params: EwaldParameters) -> Self {
        Self {
            box_len,
            n_particles,
            params,
            real: RealSpace::new(box_len, params.alpha, params.r_cut, n_particles),
            recip: Reciprocal::new(box_len, params.alpha, params.k_max_index),
        }
    }

    /// The chosen α, r_c, k_max and their error estimates.
    pub fn parameters(&self) -> &EwaldParameters {
        &self.params
    }

    pub fn box_len(&self) -> f64 {
        self.box_len
    }

    /// The particle count the parameters were chosen for.
    pub fn n_particles(&self) -> usize {
        self.n_particles
    }

    /// Number of half-space k-vectors in the reciprocal sum.
    pub fn n_kvectors(&self) -> usize {
        self.recip.n_kvectors()
    }
}

impl Ewald {
    /// Panics if the slices of `particles` and `acc` differ in length (a programming error of
    /// the caller, not bad input).
    fn check_lengths(particles: &ChargeSet<'_>, acc: &Accelerations<'_>) {
        let n = particles.q.len();
        for len in [
            particles.x.len(),
            particles.y.len(),
            particles.z.len(),
            acc.ax.len(),
            acc.ay.len(),
            acc.az.len(),
        ] {
            assert_eq!(
                len, n,
                "Ewald: every coordinate/charge/acceleration slice needs the same length"
            );
        }
    }
}

/// Nothing to do: no prefactor or no charge.
fn inactive(particles: &ChargeSet<'_>, prefactor: f64) -> bool {
    prefactor == 0.0 || particles.q.iter().all(|&q| q == 0.0)
}

/// Positions outside [0, L) are wrapped; coincident particles give non-finite results. Any
/// particle count works; the accuracy estimate assumes `n_particles`. Slices of different
/// lengths panic (a programming error of the caller).
impl CoulombSolver for Ewald {
    fn add_short_range(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        mut acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        Self::check_lengths(&particles, &acc);
        if inactive(&particles, prefactor) {
            return 0.0;
        }
        self.real
            .add_accelerations(particles, prefactor, &mut acc, pool)
    }

    fn add_long_range(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        mut acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        Self::check_lengths(&particles, &acc);
        if inactive(&particles, prefactor) {
            return 0.0;
        }
        let alpha = self.params.alpha;
        let q_sum: f64 = particles.q.iter().sum();
        let q2_sum: f64 = particles.q.iter().map(|q| q * q).sum();
        let e_self = -alpha / PI.sqrt() * q2_sum;
        let e_background = -PI * q_sum * q_sum / (2.0 * self.box_len.powi(3) * alpha * alpha);
        let e_recip = self
            .recip
            .add_accelerations(particles, prefactor, &mut acc, pool);
        e_recip + prefactor * (e_self + e_background)
    }

    /// 1/α: the long-range potential erf(αr)/r bends over on this length.
    fn long_range_length(&self) -> Option<f64> {
        Some(1.0 / self.params.alpha)
    }
}
