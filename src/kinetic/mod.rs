//! The reduced kinetic model of the paper (Eqs. 5–8): number density n, granular temperature T
//! and charge variance ⟨δq²⟩ of a quasi-monodisperse aggregate population, in reduced units
//! (d0 = m0 = v_ref = 1, charge in q_ref; see [`crate::units`]).
//!
//! - [`params`]: the parameters, their defaults and valid ranges, typed errors.
//! - [`table`]: Table I of the paper as printed, evaluated robustly for every B ≥ 0.
//! - [`restitution`]: the viscoelastic restitution coefficient ε(g), exact and series.
//! - [`integrals`]: the rates re-derived from the appendix definitions (the default variant).
//! - [`rhs`]: Eqs. 5–8 of either variant as an [`crate::ode::OdeSystem`].
//! - [`drive`]: the external drives of two-way coupling and their source terms.
//! - [`sim`]: the model advanced in time by the stiff integrator; observables; save/restore.

mod complex;
pub mod drive;
pub mod integrals;
pub mod params;
mod quad;
pub mod restitution;
pub mod rhs;
pub mod sim;
mod special;
pub mod table;
mod tables;

pub use drive::{Drive, MonomerPath};
pub use integrals::IntegralRates;
pub use params::{
    carnahan_starling_contact, ContactDuration, Correction, Enskog, KineticIntegrator,
    KineticParams, ObliqueContacts, ParamError, Restitution, Variant,
};
pub use rhs::{KineticRhs, VolumeRates};
pub use sim::{KineticError, KineticSim, Observables};
pub use table::{TableFn, TableShapes};
