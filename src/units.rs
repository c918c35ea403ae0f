//! Reference scales (paper Table III) and the one place where reduced ("starred") quantities are
//! converted to SI and back.
//!
//! Reduced units (see `docs/units.md`): length d0 (monomer diameter), mass m0 (monomer mass),
//! velocity v_ref, time d0/v_ref, energy m0·v_ref², charge q_ref defined by
//! K = k_e·q_ref²/(m0·v_ref²·d0). The Bjerrum number is dimensionless and identical in both
//! systems: B = K·⟨δq²⟩*/(T*·d*) = k_e⟨δq²⟩/(T d).

use serde::{Deserialize, Serialize};

/// Coulomb's constant k_e = 1/(4π ε0) in N m² C⁻² (CODATA 2018 value of ε0).
pub const COULOMB_CONSTANT: f64 = 8.987_551_792_3e9;

/// Paper Table III defaults.
pub const DEFAULT_D0: f64 = 4.78e-3;
pub const DEFAULT_M0: f64 = 1.52e-4;
pub const DEFAULT_V_REF: f64 = 1.0;

/// The reference scales that fix the map between reduced and SI quantities.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceScales {
    /// Monomer diameter d0 in m.
    pub d0: f64,
    /// Monomer mass m0 in kg.
    pub m0: f64,
    /// Reference velocity v_ref in m/s.
    pub v_ref: f64,
    /// Coulomb strength K (dimensionless); fixes the charge scale q_ref.
    pub coulomb_strength: f64,
}

impl Default for ReferenceScales {
    fn default() -> Self {
        Self {
            d0: DEFAULT_D0,
            m0: DEFAULT_M0,
            v_ref: DEFAULT_V_REF,
            coulomb_strength: 1.0,
        }
    }
}

impl ReferenceScales {
    /// Time scale d0/v_ref in s.
    pub fn time(&self) -> f64 {
        self.d0 / self.v_ref
    }
    /// Energy scale m0·v_ref² in J.
    pub fn energy(&self) -> f64 {
        self.m0 * self.v_ref * self.v_ref
    }
    /// Number-density scale 1/d0³ in m⁻³.
    pub fn number_density(&self) -> f64 {
        1.0 / (self.d0 * self.d0 * self.d0)
    }
    /// Charge scale q_ref = √(K m0 v_ref² d0 / k_e) in C. It vanishes at K = 0: without Coulomb
    /// forces a reduced charge has no physical size (see `docs/units.md`).
    pub fn charge(&self) -> f64 {
        (self.coulomb_strength * self.energy() * self.d0 / COULOMB_CONSTANT).sqrt()
    }

    pub fn time_to_si(&self, t_star: f64) -> f64 {
        t_star * self.time()
    }
    pub fn time_from_si(&self, t: f64) -> f64 {
        t / self.time()
    }
    pub fn length_to_si(&self, l_star: f64) -> f64 {
        l_star * self.d0
    }
    pub fn mass_to_si(&self, m_star: f64) -> f64 {
        m_star * self.m0
    }
    pub fn number_density_to_si(&self, n_star: f64) -> f64 {
        n_star * self.number_density()
    }
    pub fn energy_to_si(&self, e_star: f64) -> f64 {
        e_star * self.energy()
    }
    pub fn charge_variance_to_si(&self, dq2_star: f64) -> f64 {
        let q = self.charge();
        dq2_star * q * q
    }

    // Coupling quantities (docs/coupling.md).

    /// A rate in 1/s (charge relaxation, volume strain) to per t_ref.
    pub fn rate_from_si(&self, per_second: f64) -> f64 {
        per_second * self.time()
    }
    /// A rate per t_ref to 1/s.
    pub fn rate_to_si(&self, rate_star: f64) -> f64 {
        rate_star / self.time()
    }
    /// Power per mass in W/kg to m0 v_ref² per t_ref per m0 (= v_ref³/d0).
    pub fn specific_power_from_si(&self, w_per_kg: f64) -> f64 {
        w_per_kg * self.time() / (self.v_ref * self.v_ref)
    }
    /// Events per volume and time in 1/(m³ s) to per d0³ per t_ref.
    pub fn volume_rate_from_si(&self, per_m3_s: f64) -> f64 {
        per_m3_s * self.time() / self.number_density()
    }
    /// Events per d0³ per t_ref to 1/(m³ s).
    pub fn volume_rate_to_si(&self, rate_star: f64) -> f64 {
        rate_star * self.number_density() / self.time()
    }
    /// Power per volume: m0 v_ref² per d0³ per t_ref to W/m³.
    pub fn power_density_to_si(&self, p_star: f64) -> f64 {
        p_star * self.energy() * self.number_density() / self.time()
    }
    /// Monomers per d0³ to the monomer mass density in kg/m³.
    pub fn mass_density_to_si(&self, n_star: f64) -> f64 {
        self.m0 * self.number_density_to_si(n_star)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bjerrum_number_is_the_same_in_both_unit_systems() {
        let s = ReferenceScales {
            coulomb_strength: 2.5,
            ..Default::default()
        };
        let (dq2, t, d) = (0.7, 0.02, 3.0);
        let b_star = s.coulomb_strength * dq2 / (t * d);
        let b_si = COULOMB_CONSTANT * s.charge_variance_to_si(dq2)
            / (s.energy_to_si(t) * s.length_to_si(d));
        assert!((b_si / b_star - 1.0).abs() < 1e-13, "{b_si} vs {b_star}");
    }

    #[test]
    fn paper_time_scale_is_4_78_ms() {
        let s = ReferenceScales::default();
        assert!((s.time() - 4.78e-3).abs() < 1e-15);
    }
}
