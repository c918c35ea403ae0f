//! Three-dimensional molecular dynamics of the charged granular gas (paper, section "Granular MD
//! simulations"), in reduced units d0 = m0 = v_ref = 1.
//!
//! - [`coulomb`]: periodic Coulomb interactions behind the [`coulomb::CoulombSolver`] trait.

pub mod coulomb;
