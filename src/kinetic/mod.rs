//! The reduced kinetic model of the paper (Eqs. 5–8): number density n, granular temperature T
//! and charge variance ⟨δq²⟩ of a quasi-monodisperse aggregate population, in reduced units
//! (d0 = m0 = v_ref = 1, charge in q_ref; see [`crate::units`]).
//!
//! - [`params`]: the parameters, their defaults and valid ranges, typed errors.

pub mod params;

pub use params::{KineticParams, ParamError, Restitution, Variant};
