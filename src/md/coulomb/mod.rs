//! Periodic Coulomb interactions in a cubic box (tin-foil boundary), behind one trait so that the
//! engine does not care whether the sum is done by Ewald or by a mesh method.

/// Borrowed structure-of-arrays view of the charged particles (positions in [0, L)).
#[derive(Clone, Copy, Debug)]
pub struct ChargeSet<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub q: &'a [f64],
}

/// Accelerations buffers (unit masses), structure-of-arrays, one entry per particle.
#[derive(Debug)]
pub struct Accelerations<'a> {
    pub ax: &'a mut [f64],
    pub ay: &'a mut [f64],
    pub az: &'a mut [f64],
}

/// A periodic Coulomb solver for a fixed box and particle count.
///
/// The interaction is split (Ewald splitting, parameter α) into a **short-range** part (the
/// real-space sum of erfc(αr)/r, which changes on the contact time scale) and a **long-range**
/// part (k-space or mesh sum, plus the constant self and background terms, which changes on the
/// mean-free-time scale). Multiple time stepping evaluates them at different rates;
/// [`CoulombSolver::add_accelerations`] is their sum.
pub trait CoulombSolver: Send + Sync + std::fmt::Debug {
    /// Adds `prefactor · Σ_k Σ_b' q_i q_k (r_ki + bL)/|r_ki + bL|³` (paper, MD equation of motion,
    /// with prefactor = K and unit masses) to `acc`, and returns the Coulomb energy
    /// `prefactor · ½ Σ_i Σ_k Σ_b' q_i q_k / |r_ki + bL|` (tin-foil boundary). Work runs on `pool`.
    fn add_accelerations(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        mut acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64 {
        let short = self.add_short_range(particles, prefactor, acc.reborrow(), pool);
        short + self.add_long_range(particles, prefactor, acc, pool)
    }

    /// Adds the short-range (real-space) forces to `acc` and returns their energy.
    fn add_short_range(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64;

    /// Adds the long-range forces to `acc` and returns their energy, including the constant
    /// self and neutralising-background terms (so short + long = total).
    fn add_long_range(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64;

    /// The length over which the long-range force varies appreciably (1/α for an Ewald-type
    /// splitting with the Gaussian screening erf(αr)/r), or `None` when the solver cannot say.
    /// Multiple time stepping chooses its interval from it (docs/md-mts.md); `None` makes the
    /// automatic interval 1.
    fn long_range_length(&self) -> Option<f64> {
        None
    }

    /// The solver's modelled cost per step for `workload` (arbitrary units, comparable between
    /// solvers built by the same factory), or `None` when it cannot be re-tuned: the engine then
    /// keeps it whatever the workload ([`tuning`]).
    fn modelled_cost(&self, _workload: &Workload) -> Option<f64> {
        None
    }

    /// Whether [`CoulombSolver::add_short_range`] must compute its energy (default: always;
    /// a solver may skip it while `false` and return 0). The engine turns it off for the inner
    /// steps of multiple time stepping except the last of each outer step.
    fn set_short_range_energy_wanted(&mut self, _wanted: bool) {}

    /// For a re-tunable solver: `workload` with its error scales calibrated by measurement on
    /// `particles`, such that the factory's solver for it meets the absolute RMS force error
    /// `target` ([`tuning::calibrate`]); `None` when the solver cannot be re-tuned or no
    /// candidate met the target.
    fn tune(
        &self,
        _particles: ChargeSet<'_>,
        _workload: &Workload,
        _target: f64,
        _pool: &rayon::ThreadPool,
    ) -> Option<Workload> {
        None
    }
}

impl Accelerations<'_> {
    /// A shorter-lived view of the same buffers.
    pub fn reborrow(&mut self) -> Accelerations<'_> {
        Accelerations {
            ax: self.ax,
            ay: self.ay,
            az: self.az,
        }
    }
}

pub mod estimate;
pub mod ewald;
mod fft3;
pub mod influence;
mod pair_kernel;
pub mod pme;
pub mod real_space;
mod reciprocal;
pub mod special;
pub mod tuning;

pub use estimate::{EwaldParameters, ABSOLUTE_ACCURACY_RANGE, ACCURACY_RANGE};
pub use ewald::Ewald;
pub use pme::{MeshParameters, Pme};
pub use tuning::{rms_force_error, LongRangeRate, Workload};

/// Panics if the slices of `particles` and `acc` differ in length (a programming error of the
/// caller, not bad input).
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
            "Coulomb solver: every coordinate/charge/acceleration slice needs the same length"
        );
    }
}

/// The short-range part of both solvers: the checks, then the real-space sum.
fn add_real_space(
    real: &mut real_space::RealSpace,
    particles: ChargeSet<'_>,
    prefactor: f64,
    mut acc: Accelerations<'_>,
    pool: &rayon::ThreadPool,
) -> f64 {
    check_lengths(&particles, &acc);
    if inactive(&particles, prefactor) {
        return 0.0;
    }
    real.add_accelerations(particles, prefactor, &mut acc, pool)
}

/// Nothing to do: no prefactor or no charge.
fn inactive(particles: &ChargeSet<'_>, prefactor: f64) -> bool {
    prefactor == 0.0 || particles.q.iter().all(|&q| q == 0.0)
}

/// The constant terms of an Ewald splitting α in a cube of edge `box_len` (prefactor 1):
/// E_self = −(α/√π) Σ q_i² and the neutralising background E_bg = −π (Σ q_i)²/(2Vα²).
fn self_and_background_energy(alpha: f64, box_len: f64, q: &[f64]) -> f64 {
    let q_sum: f64 = q.iter().sum();
    let q2_sum: f64 = q.iter().map(|q| q * q).sum();
    let pi = std::f64::consts::PI;
    -alpha / pi.sqrt() * q2_sum - pi * q_sum * q_sum / (2.0 * box_len.powi(3) * alpha * alpha)
}

/// Invalid input to a Coulomb solver: the parameter's name, its value and the valid range.
#[derive(Clone, Debug, PartialEq)]
pub struct CoulombError {
    pub name: &'static str,
    pub value: f64,
    pub valid: &'static str,
}

impl std::fmt::Display for CoulombError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "Coulomb parameter {} = {} is invalid; valid: {}",
            self.name, self.value, self.valid
        )
    }
}

impl std::error::Error for CoulombError {}

impl CoulombError {
    /// `Ok` when `lo <= value <= hi` (and finite), else the error naming `name`.
    pub(crate) fn check(
        name: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
        valid: &'static str,
    ) -> Result<f64, CoulombError> {
        if value.is_finite() && value >= lo && value <= hi {
            Ok(value)
        } else {
            Err(CoulombError { name, value, valid })
        }
    }
}
