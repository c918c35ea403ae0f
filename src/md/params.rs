//! Parameters of the MD engine, their defaults (`../shared/design/interface.md`) and their
//! validation, plus the engine's error type. Every parameter check names the parameter, the
//! offending value and the valid range (the same [`ParamError`] the kinetic model uses).

use crate::params::ranges::{self, DEFAULT_CHARGE_EXCHANGE};
use crate::params::ParamError;
use crate::params::Range;
use serde::{Deserialize, Serialize};
use std::fmt;

/// All parameters of one MD run (names in the doc comments are the FMU contract's).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MdParams {
    /// `N`: number of monomers (≥ 2).
    pub n_particles: usize,
    /// `phi`: monomer filling fraction φ = Nπ/(6L³), 0 < φ ≤ 0.5.
    pub phi: f64,
    /// `E`: elastic strength ℰ of the Hertz contact (> 0).
    pub elastic_strength: f64,
    /// `D`: dissipative strength 𝒟 of the contact (≥ 0).
    pub dissipative_strength: f64,
    /// `K`: Coulomb strength 𝒦 (≥ 0; 0 switches Coulomb off entirely).
    pub coulomb_strength: f64,
    /// `C_dq`: charge-exchange coefficient C_Δq (≥ 0).
    pub charge_exchange: f64,
    /// `eta`: charge-exchange exponent η (≥ 0).
    pub charge_exchange_exponent: f64,
    /// `T0_star`: initial temperature T*(0) = ⟨v²⟩/3 in m0·v_ref² (> 0).
    pub initial_temperature: f64,
    /// `dq2_0_star`: initial charge variance ⟨δq²⟩(0) in q_ref² (0: all charges zero, the
    /// paper's start; > 0: Gaussian charges of that sample variance and zero total,
    /// docs/md-coupling-drive.md).
    #[serde(default)]
    pub initial_charge_variance: f64,
    /// `seed`: seeds the start state and the random charge-exchange signs.
    pub seed: u64,
    /// Time step; `None` picks [`crate::md::default_time_step`] (docs/md-integrator.md), or
    /// the adaptive step when `adaptive_time_step` is set.
    pub time_step: Option<f64>,
    /// Adaptive time step (docs/md-adaptive-step.md): the step follows the contact duration of
    /// the fastest possible contact and is changed only at outer-step starts. Requires
    /// `time_step = None`.
    #[serde(default)]
    pub adaptive_time_step: bool,
    /// `mts_interval`: multiple time stepping (docs/md-mts.md): the long-range Coulomb force
    /// every k inner steps. 0 = automatic k ([`crate::md::simulation::auto_mts_interval`]),
    /// 1 = off (plain velocity Verlet with the full force), k ≥ 2 = that k (≤ [`MAX_MTS_INTERVAL`]).
    /// A saved state without this field predates MTS and continues without it (1).
    #[serde(default = "mts_off")]
    pub mts_interval: u32,
    /// `threads`: size of the simulation's own thread pool (1 ≤ threads ≤ 1024).
    pub threads: usize,
    /// `coulomb_accuracy`: target absolute RMS Coulomb force error in K·q_rms²/d0² (the one
    /// accuracy measure, docs/md-coulomb-accuracy.md; 1e-12 ≤ · ≤ 1e-2).
    pub coulomb_accuracy: f64,
    /// `coulomb_solver`: particle-mesh Ewald (default) or plain Ewald (the reference).
    pub coulomb_solver: CoulombMethod,
}

/// Which periodic Coulomb solver a simulation uses (both to `coulomb_accuracy`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum CoulombMethod {
    /// Particle-mesh Ewald, O(N log N) ([`crate::md::coulomb::Pme`]).
    #[default]
    Mesh,
    /// Plain Ewald summation, O(N^{3/2}) ([`crate::md::coulomb::Ewald`]): the reference.
    Ewald,
}

/// Default `coulomb_accuracy`: 3e-5 K·q_rms²/d0², the accuracy class of the earlier default
/// (relative 1e-4 at φ = 0.076 measured 2.2e-5 absolute).
pub const DEFAULT_COULOMB_ACCURACY: f64 = 3e-5;

impl Default for MdParams {
    fn default() -> Self {
        Self {
            n_particles: 1000,
            phi: 0.076,
            elastic_strength: 278.0,
            dissipative_strength: 27.8,
            coulomb_strength: 1.0,
            charge_exchange: DEFAULT_CHARGE_EXCHANGE,
            charge_exchange_exponent: 0.8,
            initial_temperature: 1.0 / 3.0,
            initial_charge_variance: 0.0,
            seed: 1,
            time_step: None,
            adaptive_time_step: false,
            mts_interval: DEFAULT_MTS_INTERVAL,
            threads: 1,
            coulomb_accuracy: DEFAULT_COULOMB_ACCURACY,
            coulomb_solver: CoulombMethod::Mesh,
        }
    }
}

/// Valid range of the requested Coulomb accuracy (absolute, the solvers' range).
pub(crate) const COULOMB_ACCURACY_RANGE: Range = Range {
    name: "coulomb_accuracy",
    lo: crate::md::coulomb::ABSOLUTE_ACCURACY_RANGE.0,
    lo_inclusive: true,
    hi: crate::md::coulomb::ABSOLUTE_ACCURACY_RANGE.1,
    hi_inclusive: true,
};

/// Default of [`MdParams::mts_interval`] (docs/md-mts.md says why).
pub const DEFAULT_MTS_INTERVAL: u32 = 0;

/// Largest inner-step count of one multiple-time-stepping outer step.
pub const MAX_MTS_INTERVAL: u32 = 64;

fn mts_off() -> u32 {
    1
}

/// Largest thread pool a simulation may ask for.
pub const MAX_THREADS: usize = 1024;

/// Largest particle count (particle ids are stored as `u32`).
pub const MAX_PARTICLES: usize = 100_000_000;

impl MdParams {
    /// Box edge L = (Nπ/(6φ))^{1/3} in monomer diameters.
    pub fn box_length(&self) -> f64 {
        (self.n_particles as f64 * std::f64::consts::PI / (6.0 * self.phi)).cbrt()
    }

    /// Checks every parameter and the combinations; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(2..=MAX_PARTICLES).contains(&self.n_particles) {
            return Err(ParamError {
                name: "N",
                value: self.n_particles.to_string(),
                valid: format!("2 <= N <= {MAX_PARTICLES}"),
            });
        }
        ranges::PHI.check(self.phi)?;
        ranges::E.check(self.elastic_strength)?;
        ranges::D.check(self.dissipative_strength)?;
        ranges::K.check(self.coulomb_strength)?;
        ranges::C_DQ.check(self.charge_exchange)?;
        ranges::ETA.check(self.charge_exchange_exponent)?;
        ranges::T0_STAR.check(self.initial_temperature)?;
        ranges::MD_DQ2_0.check(self.initial_charge_variance)?;
        if let Some(dt) = self.time_step {
            Range::positive("dt").check(dt)?;
            if self.adaptive_time_step {
                return Err(ParamError {
                    name: "dt",
                    value: dt.to_string(),
                    valid: "unset (None) when the adaptive time step is on".into(),
                });
            }
        }
        if self.mts_interval > MAX_MTS_INTERVAL {
            return Err(ParamError {
                name: "mts_interval",
                value: self.mts_interval.to_string(),
                valid: format!("0 (automatic), 1 (off) or 2 <= mts_interval <= {MAX_MTS_INTERVAL}"),
            });
        }
        if !(1..=MAX_THREADS).contains(&self.threads) {
            return Err(ParamError {
                name: "threads",
                value: self.threads.to_string(),
                valid: format!("1 <= threads <= {MAX_THREADS}"),
            });
        }
        COULOMB_ACCURACY_RANGE.check(self.coulomb_accuracy)?;
        // Minimum-image contacts need L > 2 (one image of each partner within a diameter).
        let l = self.box_length();
        if l <= MIN_BOX_LENGTH {
            return Err(ParamError {
                name: "N",
                value: format!(
                    "{} (box edge L = (N·π/(6·phi))^(1/3) = {l})",
                    self.n_particles
                ),
                valid: format!(
                    "N > {:.3} at phi = {} (the box edge must exceed {MIN_BOX_LENGTH} diameters)",
                    6.0 * self.phi * MIN_BOX_LENGTH.powi(3) / std::f64::consts::PI,
                    self.phi
                ),
            });
        }
        // Positions carry ~1e-16 L of rounding; contact overlaps must stay resolved.
        if l > MAX_BOX_LENGTH {
            return Err(ParamError {
                name: "phi",
                value: format!(
                    "{} (with N = {}: box edge L = {} diameters)",
                    crate::params::num(self.phi),
                    self.n_particles,
                    crate::params::num(l)
                ),
                valid: format!(
                    "phi >= {} for N = {} (L <= {MAX_BOX_LENGTH:e}: beyond, the rounding of \
                     positions, 1e-16 L, reaches the contact overlaps)",
                    crate::params::num(
                        self.n_particles as f64 * std::f64::consts::PI
                            / (6.0 * MAX_BOX_LENGTH.powi(3))
                    ),
                    self.n_particles
                ),
            });
        }
        Ok(())
    }
}

/// Smallest admissible box edge (diameters): below it a pair may touch through two images.
pub const MIN_BOX_LENGTH: f64 = 2.0;

/// Largest admissible box edge (diameters).
pub const MAX_BOX_LENGTH: f64 = 1e6;

/// Everything that can go wrong when building or restoring a simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum MdError {
    /// A parameter outside its valid range.
    Param(ParamError),
    /// No non-overlapping start configuration was found for N spheres at φ.
    Insertion {
        n_particles: usize,
        phi: f64,
        reason: String,
    },
    /// Particle data handed in (or a restored state) does not fit the parameters.
    State { what: String },
    /// The Coulomb solver could not be set up for these parameters.
    Coulomb(String),
    /// The simulation's thread pool could not be created.
    ThreadPool(String),
    /// A contact collapsed ([`crate::md::contact::collapsing`]) or went deeper than
    /// [`crate::md::contact::MAX_OVERLAP`]: the contact model no longer holds
    /// (docs/md-overlap-limit.md). The advance stopped after that outer step.
    Overlap {
        xi: f64,
        monomers: (usize, usize),
        charges: (f64, f64),
        step: u64,
        coulomb_strength: f64,
        elastic_strength: f64,
    },
}

impl fmt::Display for MdError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MdError::Param(e) => write!(f, "{e}"),
            MdError::Insertion {
                n_particles,
                phi,
                reason,
            } => write!(
                f,
                "cannot place N = {n_particles} non-overlapping spheres at phi = {phi}: {reason}"
            ),
            MdError::State { what } => write!(f, "invalid particle state: {what}"),
            MdError::Coulomb(e) => write!(f, "Coulomb solver: {e}"),
            MdError::ThreadPool(e) => write!(f, "thread pool: {e}"),
            MdError::Overlap {
                xi,
                monomers: (i, j),
                charges: (q_i, q_j),
                step,
                coulomb_strength: k,
                elastic_strength: e,
            } => {
                use crate::md::contact::{collapsing, COLLAPSE_COEFFICIENT, MAX_OVERLAP};
                write!(
                    f,
                    "at step {step} monomers {i} and {j} overlap by xi = {xi:.3} diameters, \
                     where the Hertz contact model stops holding: "
                )?;
                let pull = -k * q_i * q_j;
                if collapsing(*e, *k, *xi, *q_i, *q_j) {
                    write!(
                        f,
                        "their opposite charges q = {q_i:.4} and {q_j:.4} (in q_ref) pull them \
                         together with K|q_i q_j| = {pull:.4}, harder than the contact of E = {e} \
                         pushes at this overlap and at any deeper one (E xi^1.5 (1 - xi)^2 = \
                         {:.4}): the point charges fall into each other; lower C_dq or K, or \
                         raise E (no overlap holds K|q_i q_j| > {COLLAPSE_COEFFICIENT:.4} E = {:.4})",
                        e * xi.powf(1.5) * (1.0 - xi).powi(2),
                        COLLAPSE_COEFFICIENT * e
                    )
                } else {
                    write!(
                        f,
                        "beyond {MAX_OVERLAP} the spheres pass through each other; the collision \
                         is too energetic for the contact strength E = {e}: raise E or lower the \
                         temperature"
                    )
                }
            }
        }
    }
}

impl std::error::Error for MdError {}

impl From<ParamError> for MdError {
    fn from(e: ParamError) -> Self {
        MdError::Param(e)
    }
}
