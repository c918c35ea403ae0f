//! chargedgas — the charged, aggregating granular gas of Singh & Mazza
//! ("Electrification in granular gases leads to constrained fractal growth"), as a library and as
//! FMI co-simulation units.
//!
//! Layers (arrows point one way):
//! - shared: [`params`] (validated ranges, typed parameter errors), [`ode`] (stiff integrator),
//!   [`geometry`] (the periodic box: minimum image, wrapping, cell grids).
//! - physics: [`units`], [`drive`] (the coupling rates both models take), [`kinetic`] (reduced kinetic model, paper Eqs. 5–8), [`md`] (molecular
//!   dynamics), [`analysis`] (clusters and observables of an MD snapshot). None of them knows FMI.
//! - [`fmi`]: the FMI 2.0 co-simulation C ABI as one generic state machine over a model trait and
//!   a variable table. It knows no physics.
//! - [`fmus`]: one adapter per FMU (variable table + model trait impl), joining the two.

pub mod analysis;
pub mod drive;
pub mod fmi;
pub mod fmus;
pub mod geometry;
pub mod kinetic;
pub mod md;
pub mod ode;
pub mod params;
pub mod units;
