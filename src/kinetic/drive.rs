//! External drives of the kinetic model (two-way coupling, docs/coupling.md): granular heating,
//! charge relaxation, dilution (volume strain) and a monomer source, each a rate held constant
//! over one advance, and the source terms they add to Eqs. 5–7. Reduced units throughout
//! (d0 = m0 = v_ref = 1); the FMU converts SI.
//!
//! With the source the total monomer number density ρ (monomers per d0³, in aggregates or free)
//! is no longer n0 = 6φ/π: it obeys the linear equation dρ/dt = S − rρ, which has the closed
//! form [`MonomerPath`] over an advance, and the size closure of Eq. 8 follows it, m = ρ/n
//! (docs/kinetic-monomer-density.md). Per aggregate (y = n, T, ⟨δq²⟩):
//!   dn/dt      += S − r n
//!   dT/dt      += (2/3) h + S (T_s − T)/n − (2/3) r T
//!   d⟨δq²⟩/dt  += −2 k ⟨δq²⟩ − S ⟨δq²⟩/n
//! with h the heating per monomer mass (white noise on every monomer: an aggregate's centre of
//! mass gains h·m0 per unit time, whatever its size; docs/coupling-heating.md), k the charge
//! relaxation rate, r the volume strain rate (+ expansion), S the monomer source and T_s the
//! temperature of the inserted (neutral) monomers.

use super::params::ParamError;
pub use crate::drive::Drive;

/// The kinetic model's use of the shared [`Drive`].
impl Drive {
    /// Refuses a non-finite rate, or a negative heating, relaxation, source or source
    /// temperature, naming it (the FMU's SI ranges are checked before these).
    pub fn validate_kinetic(&self) -> Result<(), ParamError> {
        let fields = [
            ("heating", self.heating, true),
            ("charge_relaxation", self.charge_relaxation, true),
            ("dilution", self.dilution, false),
            ("monomer_source", self.monomer_source, true),
            ("T_source_star", self.source_temperature, true),
        ];
        for (name, x, non_negative) in fields {
            if !x.is_finite() || (non_negative && x < 0.0) {
                return Err(ParamError {
                    name,
                    value: crate::params::num(x),
                    valid: if non_negative {
                        format!("0 <= {name} (finite, reduced units)")
                    } else {
                        format!("{name} finite (reduced units)")
                    },
                });
            }
        }
        Ok(())
    }

    /// Whether the total monomer density stays constant (no source, no dilution).
    pub fn keeps_monomer_density(&self) -> bool {
        self.monomer_source == 0.0 && self.dilution == 0.0
    }

    /// dρ/dt = S − r ρ.
    pub fn monomer_density_rate(&self, rho: f64) -> f64 {
        self.monomer_source - self.dilution * rho
    }

    /// The drive's additions to (dn/dt, dT/dt, d⟨δq²⟩/dt) per aggregate at y = (n, T, ⟨δq²⟩).
    /// Exactly zero for the zero drive.
    pub fn source_terms(&self, y: &[f64; 3]) -> [f64; 3] {
        let [n, t, s] = *y;
        let (h, k, r, src) = (
            self.heating,
            self.charge_relaxation,
            self.dilution,
            self.monomer_source,
        );
        // The source adds S aggregates (monomers) of temperature T_s and charge 0 per volume
        // and time: d(nT)/dt += S T_s, d(n⟨δq²⟩)/dt += 0, so per aggregate S(T_s − T)/n and
        // −S⟨δq²⟩/n (mixing; docs/kinetic-monomer-density.md).
        let per_aggregate = if src > 0.0 { src / n } else { 0.0 };
        [
            src - r * n,
            (2.0 / 3.0) * h + per_aggregate * (self.source_temperature - t) - (2.0 / 3.0) * r * t,
            -2.0 * k * s - per_aggregate * s,
        ]
    }
}

/// The exact monomer density over one advance with a constant drive: ρ(t) of dρ/dt = S − rρ
/// from ρ(t_a) = ρ_a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MonomerPath {
    pub t_a: f64,
    pub rho_a: f64,
    pub dilution: f64,
    pub source: f64,
}

impl MonomerPath {
    pub fn new(t_a: f64, rho_a: f64, drive: &Drive) -> Self {
        Self {
            t_a,
            rho_a,
            dilution: drive.dilution,
            source: drive.monomer_source,
        }
    }

    /// ρ(t) = ρ_a e^{−rΔ} + S (1 − e^{−rΔ})/r, Δ = t − t_a (S Δ for r = 0); exactly ρ_a for
    /// the zero drive.
    pub fn at(&self, t: f64) -> f64 {
        let dt = t - self.t_a;
        let (r, s) = (self.dilution, self.source);
        if r == 0.0 {
            if s == 0.0 {
                self.rho_a
            } else {
                self.rho_a + s * dt
            }
        } else {
            // (1 − e^{−rΔ})/r = −expm1(−rΔ)/r, accurate for small rΔ.
            let x = -r * dt;
            self.rho_a * x.exp() - s * x.exp_m1() / r
        }
    }

    /// dρ/dt at t.
    pub fn rate(&self, t: f64) -> f64 {
        self.source - self.dilution * self.at(t)
    }

    /// Whether ρ is constant along the path.
    pub fn is_constant(&self) -> bool {
        self.dilution == 0.0 && self.source == 0.0
    }
}
