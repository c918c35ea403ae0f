//! ChargedGasKinetic: the reduced kinetic model (paper Eqs. 5–8) as an FMU. This file is its
//! variable table and the glue between FMI values and [`crate::kinetic::KineticSim`].

use super::common::{self, CommonOutputs, CommonVar, CouplingInput};
use crate::fmi::model::take;
use crate::fmi::{
    Bounds, DefaultExperiment, EnumType, Model, ModelDescription, ModelError, ParameterValues,
    RealType, StepControl, Variable,
};
use crate::kinetic::rhs::N_SLACK_FOR_IMPORTERS;
use crate::kinetic::{
    Correction, Drive, KineticError, KineticIntegrator, KineticParams, KineticSim, Restitution,
    Variant,
};
use crate::params::num;
use crate::units::ReferenceScales;

pub static VARIANT_TYPE: EnumType = EnumType {
    name: "Variant",
    items: &[
        (
            "integrals",
            "Rates re-derived from the paper's appendix with its defects corrected (default)",
        ),
        (
            "table",
            "Table I as printed, g4 sign reversed; has the g5 pole at B = 1",
        ),
    ],
};

pub static RESTITUTION_TYPE: EnumType = EnumType {
    name: "Restitution",
    items: &[
        ("auto", "exact for integrals, series for table"),
        (
            "exact",
            "Exact viscoelastic e(g) of the Hertz pair equation for E, D",
        ),
        (
            "series",
            "Leading series term e = 1 - C_eps g^(1/5), C_eps from E, D",
        ),
    ],
};

pub static ENSKOG_TYPE: EnumType = EnumType {
    name: "Enskog",
    items: &[
        ("auto", "on for integrals, off for table"),
        (
            "on",
            "Carnahan-Starling contact value chi(phi) on every collision rate",
        ),
        ("off", "dilute Boltzmann rates (chi = 1)"),
    ],
};

pub static CONTACT_DURATION_TYPE: EnumType = EnumType {
    name: "ContactDuration",
    items: &[
        ("auto", "on for integrals, off for table"),
        (
            "on",
            "Collision rates reduced by the soft contacts' duration, 1/(1 + nu_E tau_c/2)",
        ),
        ("off", "instantaneous collisions"),
    ],
};

pub static OBLIQUE_CONTACTS_TYPE: EnumType = EnumType {
    name: "ObliqueContacts",
    items: &[
        ("auto", "on for integrals with the exact law, off otherwise"),
        (
            "on",
            "Restitutive loss with the centrifugal force of oblique impacts (they lose less)",
        ),
        (
            "off",
            "head-on restitution law e(g_n) at every impact angle",
        ),
    ],
};

pub static INTEGRATOR_TYPE: EnumType = EnumType {
    name: "Integrator",
    items: &[
        ("auto", "DOP853 while not stiff, Rodas5P while stiff"),
        ("rodas5p", "Rodas5P throughout (as before auto)"),
    ],
};

static RELATIVE_TOLERANCE: RealType = RealType {
    name: "RelativeTolerance",
    quantity: "RelativeTolerance",
    unit: "1",
    description: "Relative error tolerance of an integrator",
};

static RESTITUTION_COEFFICIENT: RealType = RealType {
    name: "RestitutionCoefficient",
    quantity: "RestitutionCoefficient",
    unit: "1",
    description: "Coefficient of the series restitution law e = 1 - C_eps g^(1/5)",
};

static N_STAR_RATE: RealType = RealType {
    name: "ReducedNumberDensityRate",
    quantity: "ReducedNumberDensityRate",
    unit: "1/s",
    description: "Rate of change of n_star (1/d0^3) per second",
};

static T_STAR_RATE: RealType = RealType {
    name: "ReducedTemperatureRate",
    quantity: "ReducedTemperatureRate",
    unit: "1/s",
    description: "Rate of change of T_star (m0 v_ref^2) per second",
};

static DQ2_STAR_RATE: RealType = RealType {
    name: "ReducedChargeVarianceRate",
    quantity: "ReducedChargeVarianceRate",
    unit: "1/s",
    description: "Rate of change of dq2_star (q_ref^2) per second",
};

/// The continuous states (value references) every rate may depend on.
const ALL_STATES: &[u32] = &[
    Var::NStar as u32,
    Var::TemperatureStar as u32,
    Var::Dq2Star as u32,
    Var::MonomerDensityStar as u32,
];

crate::variable_table! {
    /// Value references of ChargedGasKinetic.
    pub enum Var;
    static VARIABLES;
    {
        Phi => common::PHI,
        K => common::K,
        E => common::E,
        D => common::D,
        CDq => common::C_DQ,
        Eta => common::ETA,
        T0Star => common::T0_STAR,
        D0 => common::D0,
        M0 => common::M0,
        VRef => common::V_REF,
        Variant => Variable::enum_parameter(
            "variant",
            &VARIANT_TYPE,
            1,
            "Rate functions: integrals (default) or table (the paper's Table I)",
        ),
        Aggregation => Variable::boolean_parameter(
            "aggregation",
            true,
            "false: restitution only (n and d stay fixed)",
        ),
        Restitution => Variable::enum_parameter(
            "restitution",
            &RESTITUTION_TYPE,
            1,
            "Restitution law; exact is not available with variant = table",
        ),
        Rtol => Variable::real_parameter(
            "rtol",
            1e-8,
            &RELATIVE_TOLERANCE,
            Bounds::of(crate::kinetic::params::RTOL_RANGE),
            "Relative tolerance of the stiff integrator",
        ),
        CEps => Variable::calculated_real(
            "C_eps",
            &RESTITUTION_COEFFICIENT,
            "Series restitution coefficient C_eps computed from E and D (never stale)",
        ),
        QRef => common::Q_REF,
        TRef => common::T_REF,
        N => common::N_OUT.depending_on(&[Var::NStar as u32]),
        T => common::T_OUT.depending_on(&[Var::TemperatureStar as u32]),
        Dq2 => common::DQ2_OUT.depending_on(&[Var::Dq2Star as u32]),
        B => common::B_OUT.depending_on(ALL_STATES),
        Diameter => common::D_OUT.depending_on(&[Var::NStar as u32, Var::MonomerDensityStar as u32]),
        TStar => common::T_STAR_OUT,
        NStar => common::N_STAR_OUT.depending_on(&[Var::NStar as u32]),
        TemperatureStar => common::T_STAR_TEMP_OUT.depending_on(&[Var::TemperatureStar as u32]),
        Dq2Star => common::DQ2_STAR_OUT.depending_on(&[Var::Dq2Star as u32]),
        DStar => common::D_STAR_OUT.depending_on(&[Var::NStar as u32, Var::MonomerDensityStar as u32]),
        MStar => common::M_STAR_OUT.depending_on(&[Var::NStar as u32, Var::MonomerDensityStar as u32]),
        // Model Exchange: the continuous states are n_star, T_star, dq2_star (the reduced
        // outputs above); their derivatives per second of FMU time, appended (vr 28-30).
        DerNStar => Variable::real_derivative(
            "der(n_star)",
            &N_STAR_RATE,
            Var::NStar as u32,
            "Time derivative of the continuous state n_star (Eq. 5), per second",
        )
        .depending_on(&[
            Var::NStar as u32,
            Var::TemperatureStar as u32,
            Var::Dq2Star as u32,
            Var::MonomerDensityStar as u32,
            Var::Dilution as u32,
            Var::MonomerSource as u32,
        ]),
        DerTStar => Variable::real_derivative(
            "der(T_star)",
            &T_STAR_RATE,
            Var::TemperatureStar as u32,
            "Time derivative of the continuous state T_star (Eq. 6), per second",
        )
        .depending_on(&[
            Var::NStar as u32,
            Var::TemperatureStar as u32,
            Var::Dq2Star as u32,
            Var::MonomerDensityStar as u32,
            Var::Heating as u32,
            Var::Dilution as u32,
            Var::MonomerSource as u32,
        ]),
        DerDq2Star => Variable::real_derivative(
            "der(dq2_star)",
            &DQ2_STAR_RATE,
            Var::Dq2Star as u32,
            "Time derivative of the continuous state dq2_star (Eq. 7), per second",
        )
        .depending_on(&[
            Var::NStar as u32,
            Var::TemperatureStar as u32,
            Var::Dq2Star as u32,
            Var::MonomerDensityStar as u32,
            Var::ChargeRelaxation as u32,
            Var::MonomerSource as u32,
        ]),
        // Appended (vr 31): the Enskog contact value on the collision rates.
        Enskog => Variable::enum_parameter(
            "enskog",
            &ENSKOG_TYPE,
            1,
            "Enskog contact value chi(phi) on the collision rates; on is not available with \
             variant = table",
        ),
        // Appended (vr 32-43): two-way coupling (docs/coupling.md).
        Heating => common::HEATING_IN,
        ChargeRelaxation => common::CHARGE_RELAXATION_IN,
        Dilution => common::DILUTION_IN,
        MonomerSource => common::MONOMER_SOURCE_IN,
        TSourceStar => common::T_SOURCE_STAR,
        Dq20Star => common::DQ2_0_STAR,
        MonomerMassDensity => common::MONOMER_MASS_DENSITY_OUT
            .depending_on(&[Var::MonomerDensityStar as u32]),
        AggregationRate => common::AGGREGATION_RATE_OUT.depending_on(ALL_STATES),
        CollisionRate => common::COLLISION_RATE_OUT.depending_on(ALL_STATES),
        DissipationRate => common::DISSIPATION_RATE_OUT.depending_on(ALL_STATES),
        // The fourth continuous state: the total monomer density of the Eq. 8 closure.
        MonomerDensityStar => Variable::real_output(
            "monomer_density_star",
            &common::REDUCED_NUMBER_DENSITY,
            "Total monomer number density (free or in aggregates) in 1/d0^3; n0* = 6 phi/pi \
             without source and dilution",
        )
        .depending_on(&[Var::MonomerDensityStar as u32]),
        DerMonomerDensityStar => Variable::real_derivative(
            "der(monomer_density_star)",
            &N_STAR_RATE,
            Var::MonomerDensityStar as u32,
            "Time derivative of the total monomer density: monomer_source - dilution times it \
             (reduced, per second)",
        )
        .depending_on(&[
            Var::MonomerDensityStar as u32,
            Var::Dilution as u32,
            Var::MonomerSource as u32,
        ]),
        // Appended: B and <dq^2>* without percolating aggregates (equal to B, dq2_star here).
        BFinite => common::B_FINITE_OUT.depending_on(ALL_STATES),
        Dq2FiniteStar => common::DQ2_FINITE_STAR_OUT.depending_on(ALL_STATES),
        // Appended: the `table` variant lets n rise above the monomer density (docs/kinetic-g1-g3-sign.md).
        NAboveMonomerDensity => Variable::boolean_output(
            "n_above_monomer_density",
            "True while n_star exceeds the monomer density (m_star < 1: aggregates lighter than \
             a monomer), which Table I's printed g1 < 0 below B = 0.978 causes in the table \
             variant; not aggregation. Never true in integrals",
        )
        .depending_on(&[Var::NStar as u32, Var::MonomerDensityStar as u32]),
        // Appended: the soft contacts' duration on the collision rates.
        ContactDuration => Variable::enum_parameter(
            "contact_duration",
            &CONTACT_DURATION_TYPE,
            1,
            "Finite duration of the Hertz contacts on the collision rates (a pair in contact \
             starts no new collision); on is not available with variant = table",
        ),
        // Appended: the co-simulation integrator's method (docs/kinetic-integration.md).
        Integrator => Variable::enum_parameter(
            "integrator",
            &INTEGRATOR_TYPE,
            1,
            "Method of the co-simulation integrator (not used in Model Exchange)",
        ),
        // Appended: oblique impacts in the restitutive loss (docs/kinetic-oblique-contacts.md).
        ObliqueContacts => Variable::enum_parameter(
            "oblique_contacts",
            &OBLIQUE_CONTACTS_TYPE,
            1,
            "Centrifugal force of oblique impacts in the restitutive loss (soft oblique contacts \
             lose less than the head-on law); on is not available with variant = table or \
             restitution = series",
        ),
    }
}

/// The continuous states of Model Exchange, in the order of their derivative rows.
const STATES: [Var; 4] = [
    Var::NStar,
    Var::TemperatureStar,
    Var::Dq2Star,
    Var::MonomerDensityStar,
];

/// The default experiment: to t* = 1e4 with the default scales (Table III: t_ref = 4.78 ms),
/// 1000 steps of t* = 10. Written as decimals (a quotient such as 47.8/1000 prints as
/// 0.047799999999999995).
const DEFAULT_STOP: f64 = 47.8;
const DEFAULT_STEP: f64 = 0.0478;

pub static DESCRIPTION: ModelDescription = ModelDescription {
    model_name: "ChargedGasKinetic",
    author: common::AUTHOR,
    copyright: common::COPYRIGHT,
    license: common::LICENSE,
    model_identifier: "ChargedGasKinetic",
    guid: "{f448af27-ac08-409d-a281-16d1a5085e31}",
    description: "Reduced kinetic model of a charged, aggregating granular gas \
                  (Singh & Mazza, Eqs. 5-8): n, T, <dq^2>, B, d",
    version: env!("CARGO_PKG_VERSION"),
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: DEFAULT_STOP,
        tolerance: None,
        step_size: DEFAULT_STEP,
    },
    units: &common::UNITS_WITH_COUPLING,
    enum_types: &[
        &VARIANT_TYPE,
        &RESTITUTION_TYPE,
        &ENSKOG_TYPE,
        &CONTACT_DURATION_TYPE,
        &INTEGRATOR_TYPE,
        &OBLIQUE_CONTACTS_TYPE,
    ],
    variables: &VARIABLES,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    model_exchange: true,
    // One step is one bounded integrator call, not cut into chunks: no intermediate updates.
    intermediate_update: false,
};

/// The model's text for documentation/index.html ([`ModelDescription::to_html`]); only the
/// packager uses it, so the FMU binary does not carry it.
pub const DOCUMENTATION: &str = "\
<h2>Model</h2>\
<p>The reduced kinetic model of Singh &amp; Mazza, Eqs. 5-8: the number density n, granular \
temperature T and charge variance &lt;dq^2&gt; of a quasi-monodisperse population of aggregates, \
with the Bjerrum number B = k_e&lt;dq^2&gt;/(T d) and the aggregate size d from mass conservation \
(Eq. 8). It starts from neutral monomers at the filling fraction phi and temperature T0_star and is \
integrated with the relative tolerance rtol by DOP853 while the gas is not stiff and Rodas5P where \
it is (integrator = auto; rodas5p: Rodas5P throughout); every communication point is hit \
exactly.</p>\
<h2>Variants</h2>\
<ul>\
<li><b>integrals</b> (default): the rates re-derived from the paper's appendix with its defects \
corrected (per-aggregate normalisation, dissipative signs of the aggregation terms, the linear \
charging term, reduced mass, exact viscoelastic restitution for E and D). Finite and smooth for \
every B &gt;= 0.</li>\
<li><b>table</b>: the paper's Table I as printed with only the sign of g4 reversed (as printed it \
drives &lt;dq^2&gt; negative from a neutral start). Its g5 has a pole at B = 1, which the integrator \
approaches but never passes; restitution is the series 1 - C_eps g^(1/5).</li>\
</ul>\
<p><b>aggregation = false</b> keeps n and d fixed (restitution only): B then grows without \
bound. <b>restitution</b>: auto = exact for integrals, series for table; exact is refused with \
table.</p>\
<p><b>enskog</b>: auto = on for integrals, off for table; on multiplies every collision rate \
(collision frequency, aggregation, restitutive cooling, charging) by the Carnahan-Starling contact \
value chi = (1 - phi/2)/(1 - phi)^3 of hard spheres at the filling fraction of the aggregates, \
which by Eq. 8 stays phi (1.219 at phi = 0.076); on is refused with table (the paper's dilute \
model).</p>\
<p><b>contact_duration</b>: auto = on for integrals, off for table; on multiplies every collision \
rate by 1/(1 + nu_E tau_c/2), nu_E the collision frequency of an aggregate and tau_c the Hertz \
contact duration averaged over Maxwellian impacts (a pair in contact starts no new collision; \
0.91 at the defaults' start, nearer 1 as the gas cools); on is refused with table.</p>\
<p><b>oblique_contacts</b>: auto = on for integrals with the exact restitution law, off \
otherwise; on takes the centrifugal force of the relative motion into the restitutive loss of \
oblique impacts (frictionless soft spheres: an oblique contact is compressed less and loses less \
than the head-on law e(g_n) says; about 6 % less at the defaults' start, 4 % at T0/4), to first \
order in the force; on is refused with table and with restitution = series.</p>\
<h2>Interfaces</h2>\
<p>Co-simulation (the FMU integrates with its own solver and tolerance rtol) and Model Exchange \
(the importer's solver integrates; rtol is not used), both in FMI 2.0 (ChargedGasKinetic.fmu) and \
FMI 3.0 (ChargedGasKinetic3.fmu), with the same numbers. In Model Exchange the continuous states are \
n_star, T_star, dq2_star and monomer_density_star (reduced units), their derivatives per second; \
nominals n0* = 6 phi/pi, T0_star, T0_star/K (1 for K = 0), n0*; no event indicators. A state \
outside the model's domain (not finite, n_star &lt;= 0 or above monomer_density_star by more than \
1e-6 in the integrals variant, T_star &lt;= 0, dq2_star &lt; 0, monomer_density_star &lt;= 0, and \
with the table variant and aggregation B &gt;= 1, its pole) is refused by fmi2SetContinuousStates \
(fmi3SetContinuousStates) with an error and a message naming the state; the states stay as they \
were.</p>\
<h2>Coupling (inputs)</h2>\
<p>Inputs, start 0 = off, settable also in step mode and held over the next step: heating (W/kg, \
per monomer mass; dT/dt += (2/3) heating m0 per aggregate), charge_relaxation (1/s; \
d&lt;dq^2&gt;/dt += -2 rate &lt;dq^2&gt;), dilution (1/s, volume strain rate, + expansion; \
dn/dt += -rate n, dT/dt += -(2/3) rate T) and monomer_source (1/(m3 s), neutral monomers at \
T_source_star). With a source or dilution the size closure (Eq. 8) follows the total monomer \
density (output monomer_density_star, monomer_mass_density). Rate outputs: aggregation_rate, \
collision_rate (1/(m3 s)), dissipation_rate (W/m3). dq2_0_star starts the gas charged. A step \
over which dilution or source would take the aggregates' filling fraction outside 1e-12 ... 0.5 is \
refused before any work. Details: docs/coupling.md of the source.</p>\
<h2>Limits</h2>\
<p>K = 0 sets the charge scale q_ref to 0, so the SI dq2 output is 0 while dq2_star still \
records the reduced charge. A step the integrator cannot complete (for example the table \
variant pinned at its pole) returns fmi2Error with the reason; the instance can then be restored \
from a saved FMU state or reset.</p>";

/// The kinetic model behind the FMU: the simulation plus the scales for SI conversion, and in
/// Model Exchange the importer's state.
#[derive(Clone, Debug)]
pub struct KineticFmu {
    sim: KineticSim,
    scales: ReferenceScales,
    /// Model Exchange: the states and time the importer set (created from the simulation's
    /// start state at the first Model Exchange call; `None` in co-simulation).
    me: Option<MeState>,
    /// Whether the warning that n rose above the monomer density was logged (once per
    /// instance; not part of the FMU state, so a restored state may warn again).
    growth_warned: bool,
    /// That warning, until the instance takes it ([`Model::take_warning`]).
    pending_warning: Option<String>,
}

/// The state of a Model Exchange run: reduced time t* and y = (n*, T*, ⟨δq²⟩*, ρ*), exactly
/// as the importer set them (the simulation's own state is kept in logarithms, which would not
/// round-trip); ρ* is the total monomer density of the Eq. 8 closure.
#[derive(Clone, Copy, Debug, PartialEq)]
struct MeState {
    t: f64,
    y: [f64; 4],
}

/// The first three states (n*, T*, ⟨δq²⟩*) of a Model Exchange state.
fn gas(y: &[f64; 4]) -> [f64; 3] {
    [y[0], y[1], y[2]]
}

/// The drive in reduced units from the inputs (SI) and T_source_star.
fn drive_of(p: &ParameterValues, s: &ReferenceScales) -> Drive {
    let x = |input: CouplingInput, vr: Var| input.from_si(s, p.real(vr));
    Drive {
        heating: x(CouplingInput::Heating, Var::Heating),
        charge_relaxation: x(CouplingInput::ChargeRelaxation, Var::ChargeRelaxation),
        dilution: x(CouplingInput::Dilution, Var::Dilution),
        monomer_source: x(CouplingInput::MonomerSource, Var::MonomerSource),
        source_temperature: p.real(Var::TSourceStar),
    }
}

fn kinetic_params(p: &ParameterValues) -> KineticParams {
    KineticParams {
        phi: p.real(Var::Phi),
        coulomb_strength: p.real(Var::K),
        elastic_strength: p.real(Var::E),
        dissipative_strength: p.real(Var::D),
        charge_exchange: p.real(Var::CDq),
        charge_exchange_exponent: p.real(Var::Eta),
        initial_temperature: p.real(Var::T0Star),
        variant: match p.integer(Var::Variant) {
            2 => Variant::Table,
            _ => Variant::Integrals,
        },
        aggregation: p.boolean(Var::Aggregation),
        restitution: match p.integer(Var::Restitution) {
            2 => Restitution::Exact,
            3 => Restitution::Series,
            _ => Restitution::Auto,
        },
        enskog: correction(p.integer(Var::Enskog)),
        contact_duration: correction(p.integer(Var::ContactDuration)),
        oblique_contacts: correction(p.integer(Var::ObliqueContacts)),
        rtol: p.real(Var::Rtol),
        integrator: match p.integer(Var::Integrator) {
            2 => KineticIntegrator::Rodas5P,
            _ => KineticIntegrator::Auto,
        },
    }
}

/// A correction's enumeration value (1 auto, 2 on, 3 off; the table rejects others).
fn correction(value: i32) -> Correction {
    match value {
        2 => Correction::On,
        3 => Correction::Off,
        _ => Correction::Auto,
    }
}

/// Reduced times that agree but for the rounding of the SI ↔ reduced conversion.
fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()) || a == b
}

/// The common-contract variable behind `var` (`None` for this FMU's own ones).
fn common_var(var: Var) -> Option<CommonVar> {
    Some(match var {
        Var::QRef => CommonVar::QRef,
        Var::TRef => CommonVar::TRef,
        Var::N => CommonVar::N,
        Var::T => CommonVar::T,
        Var::Dq2 => CommonVar::Dq2,
        Var::B => CommonVar::B,
        Var::Diameter => CommonVar::D,
        Var::TStar => CommonVar::TStar,
        Var::NStar => CommonVar::NStar,
        Var::TemperatureStar => CommonVar::TemperatureStar,
        Var::Dq2Star => CommonVar::Dq2Star,
        Var::DStar => CommonVar::DStar,
        Var::MStar => CommonVar::MStar,
        Var::BFinite => CommonVar::BFinite,
        Var::Dq2FiniteStar => CommonVar::Dq2FiniteStar,
        _ => return None,
    })
}

fn scales(p: &ParameterValues) -> Result<ReferenceScales, ModelError> {
    common::scales_of(p, &DESCRIPTION)
}

impl KineticFmu {
    /// Reduced time and state: the importer's in Model Exchange, the simulation's otherwise.
    fn current(&self) -> MeState {
        self.me.unwrap_or_else(|| {
            let [n, t, s] = self.sim.state();
            MeState {
                t: self.sim.time(),
                y: [n, t, s, self.sim.monomer_density()],
            }
        })
    }

    fn outputs(&self) -> CommonOutputs {
        let MeState { t, y } = self.current();
        let rhs = self.sim.rhs();
        let rho = y[3];
        let bjerrum = rhs.bjerrum_at(&gas(&y), rho);
        CommonOutputs {
            t_star: t,
            n_star: y[0],
            temperature_star: y[1],
            dq2_star: y[2],
            d_star: rhs.diameter_at(y[0], rho),
            bjerrum,
            m_star: rhs.aggregate_mass_at(y[0], rho),
            // A homogeneous gas of aggregates: nothing percolates.
            bjerrum_finite: bjerrum,
            dq2_finite_star: y[2],
        }
    }

    /// Whether n* exceeds the monomer density ρ* by more than the slack an importer's state
    /// may have (the `table` variant's printed g1 < 0 makes n grow; integrals never does).
    fn n_above_monomer_density(&self) -> bool {
        let y = self.current().y;
        y[0] > y[3] * (1.0 + self.n_slack(y[3]))
    }

    /// The slack on n* ≤ ρ* for an importer's state (difference quotients; once driven, the
    /// integration error of n against ρ too).
    fn n_slack(&self, rho: f64) -> f64 {
        N_SLACK_FOR_IMPORTERS.max(self.sim.rhs().n_slack(rho))
    }

    /// The coupling outputs in SI: aggregation rate, collision rate (1/(m3 s)), dissipation
    /// (W/m3) at the current state.
    fn volume_rate(&self, var: Var) -> Result<f64, ModelError> {
        let y = self.current().y;
        let r = self.sim.rhs().volume_rates(&gas(&y), y[3]).map_err(|e| {
            ModelError(format!(
                "{} is undefined: {e}",
                DESCRIPTION.variables[var as usize].name
            ))
        })?;
        Ok(match var {
            Var::AggregationRate => self.scales.volume_rate_to_si(r.aggregation),
            Var::CollisionRate => self.scales.volume_rate_to_si(r.collisions),
            _ => self.scales.power_density_to_si(r.dissipation),
        })
    }

    /// The Model Exchange state, started from the simulation's state at the first use.
    fn me_state(&mut self) -> &mut MeState {
        let start = self.current();
        self.me.get_or_insert(start)
    }

    /// dy/dt in reduced values per second at `y` (the library's right-hand side, Eqs. 5–8
    /// with the drive's terms, and dρ/dt = S − rρ, per reduced time, divided by t_ref).
    fn rates(&self, y: &[f64; 4]) -> Result<[f64; 4], ModelError> {
        let rhs = self.sim.rhs();
        let rho = y[3];
        let f = rhs
            .rhs_driven_with_slack(&gas(y), rho, self.n_slack(rho))
            .map_err(|e| ModelError(format!("the right-hand side is undefined: {e}")))?;
        let t_ref = self.scales.time();
        Ok([f[0], f[1], f[2], rhs.drive().monomer_density_rate(rho)].map(|v| v / t_ref))
    }

    /// Refuses a Model Exchange state outside the model's domain, naming the state, its value
    /// and what is valid: each finite, n* > 0 (and at most the monomer density ρ*, plus the
    /// slack [`KineticFmu::n_slack`], in the integrals variant: aggregates are never lighter
    /// than a monomer), T* > 0, dq2* >= 0, ρ* > 0, and the right-hand side finite there (the
    /// table variant with aggregation: B < 1, its g5 pole).
    fn check_me_state(&self, y: &[f64; 4]) -> Result<(), ModelError> {
        let rhs = self.sim.rhs();
        let rho = y[3];
        let slack = self.n_slack(rho);
        let integrals = rhs.params().variant == Variant::Integrals;
        // ρ* first: the bound on n* refers to it.
        for (i, (&var, &x)) in STATES.iter().zip(y).enumerate().rev() {
            let name = DESCRIPTION.variables[var as usize].name;
            let valid = match var {
                Var::NStar if integrals => format!(
                    "0 < n_star <= monomer_density_star·(1 + {slack:e}), monomer_density_star \
                     = {} (aggregates hold at least one monomer; the slack admits an importer's \
                     difference quotients; n0* = 6 phi/pi = {})",
                    num(rho),
                    num(rhs.initial_number_density())
                ),
                Var::NStar => "0 < n_star (finite)".to_string(),
                Var::TemperatureStar => "0 < T_star (finite)".to_string(),
                Var::MonomerDensityStar => "0 < monomer_density_star (finite)".to_string(),
                _ => "0 <= dq2_star (finite)".to_string(),
            };
            let ok = x.is_finite()
                && match var {
                    Var::NStar if integrals => x > 0.0 && x <= rho * (1.0 + slack),
                    Var::NStar | Var::TemperatureStar | Var::MonomerDensityStar => x > 0.0,
                    _ => x >= 0.0,
                };
            if !ok {
                return Err(ModelError(format!(
                    "continuous state {name} (x[{i}]) = {} is {}; valid: {valid}",
                    num(x),
                    if x.is_finite() {
                        "invalid"
                    } else {
                        "not finite"
                    }
                )));
            }
        }
        let p = rhs.params();
        if p.variant == Variant::Table && p.aggregation {
            let b = rhs.bjerrum_at(&gas(y), rho);
            if b.is_nan() || b >= 1.0 {
                return Err(ModelError(format!(
                    "continuous states n_star = {}, T_star = {}, dq2_star = {} give B = {} >= 1: \
                     the table variant's g5 has its pole at B = 1 (docs/kinetic-g5-pole.md), so \
                     its derivative is undefined there; valid: B < 1 (or variant = integrals, \
                     defined for every B >= 0)",
                    num(y[0]),
                    num(y[1]),
                    num(y[2]),
                    num(b)
                )));
            }
        }
        let f = self.rates(y).map_err(|e| {
            ModelError(format!(
                "continuous states n_star = {}, T_star = {}, dq2_star = {}: {}",
                num(y[0]),
                num(y[1]),
                num(y[2]),
                e.0
            ))
        })?;
        if let Some(i) = f.iter().position(|v| !v.is_finite()) {
            let der = DESCRIPTION.states()[i].1;
            return Err(ModelError(format!(
                "continuous states n_star = {}, T_star = {}, dq2_star = {}, monomer_density_star \
                 = {} give a non-finite derivative {} = {}",
                num(y[0]),
                num(y[1]),
                num(y[2]),
                num(y[3]),
                DESCRIPTION.variables[der as usize].name,
                f[i]
            )));
        }
        Ok(())
    }

    /// Refuses a reduced time the model cannot represent (not finite, past the horizon).
    fn check_time(&self, t_si: f64) -> Result<f64, ModelError> {
        let t = self.scales.time_from_si(t_si);
        if !t.is_finite() {
            return Err(ModelError(format!(
                "t = {} s is {} in reduced time (t_ref = {} s)",
                num(t_si),
                num(t),
                num(self.scales.time())
            )));
        }
        let horizon = self.sim.horizon();
        if t > horizon {
            return Err(ModelError(format!(
                "t = {} s is past the kinetic model's horizon {} s ({:e} initial mean free \
                 times: aggregates of ~1e17 monomers); valid: t <= {} s",
                num(t_si),
                num(self.scales.time_to_si(horizon)),
                crate::kinetic::sim::HORIZON_MEAN_FREE_TIMES,
                num(self.scales.time_to_si(horizon))
            )));
        }
        Ok(t)
    }
}

impl Model for KineticFmu {
    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn validate(p: &ParameterValues) -> Result<(), ModelError> {
        kinetic_params(p).validate()?;
        let s = scales(p)?;
        common::check_coupling(p, &DESCRIPTION)?;
        drive_of(p, &s).validate_kinetic()?;
        Ok(())
    }

    fn new(p: &ParameterValues, start_time: f64) -> Result<Self, ModelError> {
        let scales = scales(p)?;
        let mut sim = KineticSim::with_initial_charge(
            &kinetic_params(p),
            scales.time_from_si(start_time),
            p.real(Var::Dq20Star),
        )?;
        sim.set_drive(drive_of(p, &scales))?;
        Ok(Self {
            sim,
            scales,
            me: None,
            growth_warned: false,
            pending_warning: None,
        })
    }

    /// The inputs in reduced units replace the drive from the current time on (Model
    /// Exchange: the derivatives use them at once).
    fn set_inputs(&mut self, p: &ParameterValues) -> Result<(), ModelError> {
        self.sim
            .set_drive(drive_of(p, &self.scales))
            .map_err(|e| ModelError(format!("input refused: {e}")))
    }

    fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        let t = self.check_time(t_end)?;
        self.sim.check_advance(t).map_err(|e| match e {
            KineticError::Drive(why) => {
                let d = self.sim.rhs().drive();
                ModelError(format!(
                    "inputs dilution = {} 1/s and monomer_source = {} 1/(m3.s): {why}",
                    num(self.scales.rate_to_si(d.dilution)),
                    num(self.scales.volume_rate_to_si(d.monomer_source))
                ))
            }
            other => ModelError(other.to_string()),
        })
    }

    /// One integrator call of bounded work (`MAX_STEPS_PER_CALL`): no progress lines, no
    /// intermediate updates (the description does not declare them).
    fn advance_to(&mut self, t_end: f64, _: &mut dyn StepControl) -> Result<f64, ModelError> {
        self.sim.advance_to(self.scales.time_from_si(t_end))?;
        if !self.growth_warned && self.n_above_monomer_density() {
            self.growth_warned = true;
            let y = self.current().y;
            self.pending_warning = Some(format!(
                "n_star = {} exceeds the monomer density {} at t* = {} (m_star = {}): the \
                 table variant's printed g1 < 0 below B = 0.978 splits aggregates; this is not \
                 aggregation (output n_above_monomer_density is true while it lasts; variant = \
                 integrals has no such growth)",
                num(y[0]),
                num(y[3]),
                num(self.current().t),
                num(y[3] / y[0])
            ));
        }
        Ok(t_end)
    }

    fn take_warning(&mut self) -> Option<String> {
        self.pending_warning.take()
    }

    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelError> {
        match Var::from_vr(vr) {
            Some(Var::NAboveMonomerDensity) => Ok(self.n_above_monomer_density()),
            _ => Err(ModelError(format!(
                "no Boolean output with value reference {vr}"
            ))),
        }
    }

    fn check_times(&self, start: f64, time: f64) -> Result<(), ModelError> {
        for (what, fmi, reduced) in [
            ("start time", start, self.sim.start_time()),
            ("time", time, self.current().t),
        ] {
            let own = self.scales.time_from_si(fmi);
            if !same_time(own, reduced) {
                return Err(ModelError(format!(
                    "FMI {what} {} s is t* = {} but the kinetic state is at t* = {}",
                    num(fmi),
                    num(own),
                    num(reduced)
                )));
            }
        }
        Ok(())
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        let var =
            Var::from_vr(vr).ok_or_else(|| ModelError(format!("unknown value reference {vr}")))?;
        match var {
            Var::CEps => Ok(self.sim.series_coefficient()),
            Var::DerNStar | Var::DerTStar | Var::DerDq2Star | Var::DerMonomerDensityStar => {
                let f = self.rates(&self.current().y)?;
                let i = DESCRIPTION
                    .states()
                    .iter()
                    .position(|&(_, der)| der == vr)
                    .ok_or_else(|| ModelError(format!("internal: {vr} is no derivative")))?;
                Ok(f[i])
            }
            Var::MonomerDensityStar => Ok(self.current().y[3]),
            Var::MonomerMassDensity => Ok(self.scales.mass_density_to_si(self.current().y[3])),
            Var::AggregationRate | Var::CollisionRate | Var::DissipationRate => {
                self.volume_rate(var)
            }
            _ => common_var(var)
                .map(|c| self.outputs().value_of(c, &self.scales))
                .ok_or_else(|| ModelError(format!("variable #{vr} is not an output"))),
        }
    }

    fn continuous_states(&mut self) -> Result<Vec<f64>, ModelError> {
        Ok(self.me_state().y.to_vec())
    }

    fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), ModelError> {
        let y: [f64; 4] = x
            .try_into()
            .map_err(|_| ModelError(format!("{} states given; this FMU has 4", x.len())))?;
        self.check_me_state(&y)?;
        self.me_state().y = y;
        Ok(())
    }

    fn set_time(&mut self, t: f64) -> Result<(), ModelError> {
        let t = self.check_time(t)?;
        self.me_state().t = t;
        Ok(())
    }

    fn derivatives(&mut self) -> Result<Vec<f64>, ModelError> {
        let y = self.me_state().y;
        Ok(self.rates(&y)?.to_vec())
    }

    /// n0* and T0* (the start values: n* only falls from n0*, T* starts at T0*), for
    /// dq2* the charge variance at which B = 1 at the start, T0*·d0*/K (d0* = 1; where the
    /// charge starts to matter), or 1 (q_ref²) when K = 0, and n0* for the monomer density.
    fn nominals(&mut self) -> Result<Vec<f64>, ModelError> {
        let p = self.sim.rhs().params();
        let dq2 = if p.coulomb_strength > 0.0 {
            p.initial_temperature / p.coulomb_strength
        } else {
            1.0
        };
        let n0 = self.sim.rhs().initial_number_density();
        Ok(vec![n0, p.initial_temperature, dq2, n0])
    }

    /// The simulation's blob after a tag: 0, or 1 and the Model Exchange state (t*, y; 40
    /// bytes, little-endian).
    fn save(&self) -> Result<Vec<u8>, ModelError> {
        let mut out = Vec::new();
        match self.me {
            None => out.push(0),
            Some(MeState { t, y }) => {
                out.push(1);
                for x in [t, y[0], y[1], y[2], y[3]] {
                    out.extend_from_slice(&x.to_le_bytes());
                }
            }
        }
        out.extend_from_slice(&self.sim.save()?);
        Ok(out)
    }

    fn restore(p: &ParameterValues, bytes: &[u8]) -> Result<Self, ModelError> {
        let scales = scales(p)?;
        let mut b = bytes;
        let malformed = || ModelError("the kinetic FMU state is truncated or malformed".into());
        let me = match take(&mut b, 1).ok_or_else(malformed)?[0] {
            0 => None,
            1 => {
                let mut v = [0.0; 5];
                for x in &mut v {
                    *x = f64::from_le_bytes(
                        take(&mut b, 8)
                            .ok_or_else(malformed)?
                            .try_into()
                            .map_err(|_| malformed())?,
                    );
                }
                Some(MeState {
                    t: v[0],
                    y: [v[1], v[2], v[3], v[4]],
                })
            }
            _ => return Err(malformed()),
        };
        let sim = KineticSim::restore(&kinetic_params(p), b)?;
        if *sim.rhs().drive() != drive_of(p, &scales) {
            return Err(ModelError(format!(
                "the kinetic state's drive {:?} disagrees with the FMU state's inputs {:?}",
                sim.rhs().drive(),
                drive_of(p, &scales)
            )));
        }
        let fmu = Self {
            sim,
            scales,
            me,
            growth_warned: false,
            pending_warning: None,
        };
        if let Some(me) = me {
            fmu.check_time(fmu.scales.time_to_si(me.t))?;
            if me.t.is_nan() || me.t < fmu.sim.start_time() {
                return Err(ModelError(format!(
                    "the Model Exchange time t* = {} is before the start t* = {}",
                    num(me.t),
                    num(fmu.sim.start_time())
                )));
            }
            fmu.check_me_state(&me.y)?;
        }
        Ok(fmu)
    }
}
