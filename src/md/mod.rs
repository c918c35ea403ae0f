//! Three-dimensional molecular dynamics of the charged granular gas (paper, section "Granular MD
//! simulations"), in reduced units d0 = m0 = v_ref = 1.
//!
//! - [`params`]: [`MdParams`] (validated, typed errors) and [`MdError`].
//! - [`simulation`]: [`Simulation`], the run API (start state, integrator, snapshot, save/restore).
//! - [`drive`]: the time-dependent drive (heating, charge relaxation, dilution, source).
//! - [`contact`]: the viscoelastic Hertz force and the collisional charge exchange.
//! - [`neighbours`]: Verlet list with skin over a periodic cell grid ([`crate::geometry`]).
//! - [`start`]: random non-overlapping insertion and Maxwellian velocities.
//! - [`rng`]: counter-based random numbers (thread-count independent).
//! - [`coulomb`]: periodic Coulomb interactions behind the [`coulomb::CoulombSolver`] trait.

pub mod contact;
pub mod coulomb;
pub mod drive;
pub mod neighbours;
pub mod params;
pub mod rng;
pub mod simulation;
pub mod start;

pub use drive::{Drive, DriveTotals};
pub use params::{CoulombMethod, MdError, MdParams};
pub use simulation::{
    default_coulomb_factory, default_time_step, hertz_contact_duration, CoulombFactory,
    CoulombSetup, MdState, Particles, Simulation,
};
