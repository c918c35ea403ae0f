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
    /// Ewald solver whose parameters give an estimated absolute RMS force error
    /// `rms_force_error` (units K·q_rms²/d0², [`estimate::relative_from_absolute`]) for
    /// `n_particles` random charges in a cube of edge `box_len`.
    pub fn new(
        box_len: f64,
        n_particles: usize,
        rms_force_error: f64,
    ) -> Result<Self, CoulombError> {
        let relative = estimate::relative_from_absolute(rms_force_error, box_len, n_particles)?;
        Self::with_relative_accuracy(box_len, n_particles, relative)
    }

    /// As [`Ewald::new`] for a target relative error ε = ΔF_rms/F_s (in
    /// [`estimate::ACCURACY_RANGE`]), the measure the estimates are written in.
    pub fn with_relative_accuracy(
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

/// Positions outside [0, L) are wrapped; coincident particles give non-finite results. Any
/// particle count works; the accuracy estimate assumes `n_particles`. Slices of different
/// lengths panic (a programming error of the caller).
impl CoulombSolver for Ewald {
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
        mut acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        super::check_lengths(&particles, &acc);
        if super::inactive(&particles, prefactor) {
            return 0.0;
        }
        let e_recip = self
            .recip
            .add_accelerations(particles, prefactor, &mut acc, pool);
        e_recip
            + prefactor
                * super::self_and_background_energy(self.params.alpha, self.box_len, particles.q)
    }

    /// 1/α: the long-range potential erf(αr)/r bends over on this length.
    fn long_range_length(&self) -> Option<f64> {
        Some(1.0 / self.params.alpha)
    }
}
