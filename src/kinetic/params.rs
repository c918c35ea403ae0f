//! Parameters of the kinetic model, their defaults (`../shared/design/interface.md`) and their
//! validation. Every check names the parameter, the offending value and the valid range.

use serde::{Deserialize, Serialize};

/// Which set of rate functions drives Eqs. 5–7.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Variant {
    /// Rates re-derived from the appendix's definitions with the paper's defects corrected
    /// (see `docs/kinetic-*.md`). The default.
    #[default]
    Integrals,
    /// Table I as printed, with only the sign of g4 reversed so a neutral start can run.
    Table,
}

/// Which restitution law ε(g) the model uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Restitution {
    /// `Exact` for the `integrals` variant, `Series` for `table` (the only law Table I knows).
    #[default]
    Auto,
    /// The exact viscoelastic ε(g) of the Hertz pair equation for the contact constants E, D.
    Exact,
    /// The leading term of the series, ε = 1 − C_ε g^{1/5}, with C_ε computed from E and D.
    Series,
}

/// A correction of `integrals` to the paper's model that `table` (the paper's model itself)
/// leaves out: Enskog's contact value, the contact duration, the oblique-contact restitution.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum Correction {
    /// On for the `integrals` variant, off for `table`.
    #[default]
    Auto,
    /// On; refused with `table`.
    On,
    /// Off: the model without it, bit for bit.
    Off,
}

impl Correction {
    /// Whether it applies once `Auto` is resolved for the variant.
    pub fn applies(self, variant: Variant) -> bool {
        match (self, variant) {
            (Correction::Auto, Variant::Integrals) | (Correction::On, _) => true,
            (Correction::Auto, Variant::Table) | (Correction::Off, _) => false,
        }
    }
}

/// Whether the collision rates carry the Enskog contact value χ(φ_agg) of the pair correlation
/// (docs/kinetic-enskog.md); off is the dilute (Boltzmann) model, χ = 1.
pub type Enskog = Correction;

/// Whether the collision rates carry the finite contact duration of the soft Hertz contacts:
/// a pair in contact starts no new collision, so the rate is ν = ν_E/(1 + ν_E τ̄_c/2)
/// (docs/kinetic-contact-duration.md); off counts collisions as instantaneous.
pub type ContactDuration = Correction;

/// Whether the restitutive loss carries the centrifugal force of oblique impacts, which makes
/// a soft oblique contact lose less than the head-on law ε(g_n) says
/// (docs/kinetic-oblique-contacts.md); off uses ε(g_n) at every impact angle.
pub type ObliqueContacts = Correction;

/// Which method integrates the kinetic model (docs/kinetic-integration.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
pub enum KineticIntegrator {
    /// DOP853 while the gas is not stiff, Rodas5P while it is (`ode::Method::Auto`).
    #[default]
    Auto,
    /// Rodas5P throughout, as every release before the automatic choice: reproduces their
    /// results bit for bit.
    Rodas5P,
}

impl KineticIntegrator {
    /// The integrator's method.
    pub fn method(self) -> crate::ode::Method {
        match self {
            KineticIntegrator::Auto => crate::ode::Method::Auto,
            KineticIntegrator::Rodas5P => crate::ode::Method::Rodas5P,
        }
    }
}

/// Carnahan–Starling contact value of the hard-sphere pair correlation,
/// χ(φ) = (1 − φ/2)/(1 − φ)³ (Enskog's factor on the collision frequency; 1.219 at φ = 0.076).
pub fn carnahan_starling_contact(phi: f64) -> f64 {
    (1.0 - 0.5 * phi) / (1.0 - phi).powi(3)
}

/// All parameters of the reduced kinetic model (names as in the FMU contract).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct KineticParams {
    /// Monomer filling fraction φ; n*(0) = 6φ/π.
    pub phi: f64,
    /// Coulomb strength 𝒦.
    pub coulomb_strength: f64,
    /// Elastic strength ℰ of the Hertz contact.
    pub elastic_strength: f64,
    /// Dissipative strength 𝒟 of the contact.
    pub dissipative_strength: f64,
    /// Charge-exchange coefficient C_Δq (q_ref per v_ref^η).
    pub charge_exchange: f64,
    /// Charge-exchange exponent η.
    pub charge_exchange_exponent: f64,
    /// Initial temperature T*(0) in m0·v_ref².
    pub initial_temperature: f64,
    pub variant: Variant,
    /// `false`: restitution only (no aggregation; n and d stay fixed).
    pub aggregation: bool,
    pub restitution: Restitution,
    /// Enskog contact value on the collision rates (`Auto`: on for `integrals`, off for `table`).
    #[serde(default)]
    pub enskog: Enskog,
    /// Finite contact duration on the collision rates (`Auto`: on for `integrals`, off for
    /// `table`).
    #[serde(default)]
    pub contact_duration: ContactDuration,
    /// Centrifugal force of oblique impacts in the restitutive loss (`Auto`: on for
    /// `integrals`, off for `table`).
    #[serde(default)]
    pub oblique_contacts: ObliqueContacts,
    /// Relative tolerance of the integrator.
    pub rtol: f64,
    /// The integrator's method.
    #[serde(default)]
    pub integrator: KineticIntegrator,
}

pub use crate::params::ranges::DEFAULT_CHARGE_EXCHANGE;

impl Default for KineticParams {
    fn default() -> Self {
        Self {
            phi: 0.076,
            coulomb_strength: 1.0,
            elastic_strength: 278.0,
            dissipative_strength: 27.8,
            charge_exchange: DEFAULT_CHARGE_EXCHANGE,
            charge_exchange_exponent: 0.8,
            initial_temperature: 1.0 / 3.0,
            variant: Variant::Integrals,
            aggregation: true,
            restitution: Restitution::Auto,
            enskog: Enskog::Auto,
            contact_duration: ContactDuration::Auto,
            oblique_contacts: ObliqueContacts::Auto,
            rtol: 1e-8,
            integrator: KineticIntegrator::Auto,
        }
    }
}

use crate::params::ranges;
pub use crate::params::{ParamError, Range};

/// Valid range of the relative tolerance (the kinetic model's own parameter).
pub const RTOL_RANGE: Range = Range {
    name: "rtol",
    lo: 1e-14,
    lo_inclusive: true,
    hi: 0.1,
    hi_inclusive: true,
};

impl KineticParams {
    /// Checks every parameter and the combinations; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        ranges::PHI.check(self.phi)?;
        ranges::K.check(self.coulomb_strength)?;
        ranges::E.check(self.elastic_strength)?;
        ranges::D.check(self.dissipative_strength)?;
        ranges::C_DQ.check(self.charge_exchange)?;
        ranges::ETA.check(self.charge_exchange_exponent)?;
        ranges::T0_STAR.check(self.initial_temperature)?;
        RTOL_RANGE.check(self.rtol)?;
        if self.variant == Variant::Table && self.restitution == Restitution::Exact {
            return Err(ParamError {
                name: "restitution",
                value: "exact".into(),
                valid: "auto or series with variant = table (Table I is built on the series \
                        ε = 1 − C_ε g^{1/5})"
                    .into(),
            });
        }
        if self.variant == Variant::Table {
            for (name, switch, why) in [
                (
                    "enskog",
                    self.enskog,
                    "the paper's dilute Boltzmann model, without the Enskog contact value",
                ),
                (
                    "contact_duration",
                    self.contact_duration,
                    "the paper's model of instantaneous collisions",
                ),
                (
                    "oblique_contacts",
                    self.oblique_contacts,
                    "the paper's model with the head-on restitution law at every angle",
                ),
            ] {
                if switch == Correction::On {
                    return Err(ParamError {
                        name,
                        value: "on".into(),
                        valid: format!("auto or off with variant = table (Table I is {why})"),
                    });
                }
            }
        }
        if self.oblique_contacts == Correction::On
            && self.effective_restitution() == Restitution::Series
        {
            return Err(ParamError {
                name: "oblique_contacts",
                value: "on".into(),
                valid: "auto or off with restitution = series (the series law has no contact \
                        dynamics to take the centrifugal force into)"
                    .into(),
            });
        }
        Ok(())
    }

    /// Whether the contact-duration factor is applied once `Auto` is resolved for the variant.
    pub fn effective_contact_duration(&self) -> bool {
        self.contact_duration.applies(self.variant)
    }

    /// Whether the Enskog contact value is applied once `Auto` is resolved for the variant.
    pub fn effective_enskog(&self) -> bool {
        self.enskog.applies(self.variant)
    }

    /// Whether the oblique-contact restitution is applied once `Auto` is resolved for the
    /// variant (it needs the exact restitution law: the series law has no contact dynamics).
    pub fn effective_oblique_contacts(&self) -> bool {
        self.oblique_contacts.applies(self.variant)
            && self.effective_restitution() == Restitution::Exact
    }

    /// The factor on every collision rate of Eqs. 5–7: χ(φ_agg) with the Enskog correction,
    /// 1 without. φ_agg = n π d³/6 with d from Eq. 8 equals φ at every time (n d³ = n0 = 6φ/π),
    /// so the factor is a constant of the run (docs/kinetic-enskog.md).
    pub fn enskog_factor(&self) -> f64 {
        if self.effective_enskog() {
            carnahan_starling_contact(self.phi)
        } else {
            1.0
        }
    }

    /// The restitution law actually used once `Auto` is resolved for the variant.
    pub fn effective_restitution(&self) -> Restitution {
        match (self.restitution, self.variant) {
            (Restitution::Auto, Variant::Integrals) => Restitution::Exact,
            (Restitution::Auto, Variant::Table) => Restitution::Series,
            (r, _) => r,
        }
    }

    /// Initial number density n*(0) = 6φ/π (monomers of unit diameter).
    pub fn initial_number_density(&self) -> f64 {
        6.0 * self.phi / std::f64::consts::PI
    }
}

/// Every single-parameter violation the ranges define (just outside each bound, NaN, ±∞) and
/// the combination error, each with the parameter name the error must report: the one list of
/// bad inputs that the validator's, the right-hand side's and the simulation's tests all use.
pub fn invalid_examples() -> Vec<(KineticParams, &'static str)> {
    type Field = fn(&mut KineticParams) -> &mut f64;
    let fields: [(Range, Field); 8] = [
        (ranges::PHI, |p| &mut p.phi),
        (ranges::K, |p| &mut p.coulomb_strength),
        (ranges::E, |p| &mut p.elastic_strength),
        (ranges::D, |p| &mut p.dissipative_strength),
        (ranges::C_DQ, |p| &mut p.charge_exchange),
        (ranges::ETA, |p| &mut p.charge_exchange_exponent),
        (ranges::T0_STAR, |p| &mut p.initial_temperature),
        (RTOL_RANGE, |p| &mut p.rtol),
    ];
    let mut out = Vec::new();
    for (range, field) in fields {
        for x in range.outside_examples() {
            let mut p = KineticParams::default();
            *field(&mut p) = x;
            out.push((p, range.name));
        }
    }
    out.push((
        KineticParams {
            variant: Variant::Table,
            restitution: Restitution::Exact,
            ..Default::default()
        },
        "restitution",
    ));
    out.push((
        KineticParams {
            variant: Variant::Table,
            enskog: Enskog::On,
            ..Default::default()
        },
        "enskog",
    ));
    out.push((
        KineticParams {
            variant: Variant::Table,
            contact_duration: ContactDuration::On,
            ..Default::default()
        },
        "contact_duration",
    ));
    out.push((
        KineticParams {
            variant: Variant::Table,
            oblique_contacts: ObliqueContacts::On,
            ..Default::default()
        },
        "oblique_contacts",
    ));
    out.push((
        KineticParams {
            restitution: Restitution::Series,
            oblique_contacts: ObliqueContacts::On,
            ..Default::default()
        },
        "oblique_contacts",
    ));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        KineticParams::default().validate().unwrap();
    }

    #[test]
    fn each_bad_value_names_its_parameter_and_range() {
        let cases = invalid_examples();
        assert!(cases.len() > 30, "{}", cases.len());
        for (p, name) in cases {
            let e = p.validate().expect_err(name);
            assert_eq!(e.name, name);
            let msg = e.to_string();
            assert!(msg.contains(name) && msg.contains("valid"), "{msg}");
        }
    }

    #[test]
    fn auto_restitution_resolves_per_variant() {
        let p = KineticParams::default();
        assert_eq!(p.effective_restitution(), Restitution::Exact);
        let t = KineticParams {
            variant: Variant::Table,
            ..p
        };
        assert_eq!(t.effective_restitution(), Restitution::Series);
    }
}
