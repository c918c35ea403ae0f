//! The drive of two-way coupling (docs/coupling.md), one type for both models: granular
//! heating, charge relaxation, dilution (volume strain), a monomer source and the temperature
//! of its monomers, as rates in reduced units (d0 = m0 = v_ref = 1) held constant from one set
//! to the next. What a model does with them lives with the model — the kinetic source terms of
//! Eqs. 5–7 in [`crate::kinetic::drive`], the MD's kicks, charge relaxation, box rescaling and
//! insertions in [`crate::md::drive`] — and so does the check against its ranges
//! (`validate_kinetic`, `validate_md`). The FMUs convert their SI inputs into this.

use serde::{Deserialize, Serialize};

/// The drive rates (per t_ref; heating in m0 v_ref² per t_ref per m0). All zero: no drive.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Drive {
    /// Granular heating h per monomer mass (≥ 0): white noise on every monomer.
    pub heating: f64,
    /// Charge relaxation rate k (≥ 0): dq_i/dt = −k (q_i − q̄), d⟨δq²⟩/dt += −2k⟨δq²⟩.
    pub charge_relaxation: f64,
    /// Volume strain rate r = d ln V/dt (+ expansion).
    pub dilution: f64,
    /// Fresh neutral monomers per d0³ and t_ref (≥ 0).
    pub monomer_source: f64,
    /// Temperature of the inserted monomers (≥ 0; 0 inserts them at rest).
    pub source_temperature: f64,
}

impl Default for Drive {
    /// No drive; the source temperature is the default start temperature 1/3 (unused while
    /// the source is 0, but valid).
    fn default() -> Self {
        Self {
            heating: 0.0,
            charge_relaxation: 0.0,
            dilution: 0.0,
            monomer_source: 0.0,
            source_temperature: 1.0 / 3.0,
        }
    }
}
