//! ChargedGasKinetic: the reduced kinetic model (paper Eqs. 5–8) as an FMU. This file is its
//! variable table and the glue between FMI values and [`crate::kinetic::KineticSim`].

use super::common::{self, CommonOutputs, CommonVar};
use crate::fmi::model::take;
use crate::fmi::{
    Bounds, DefaultExperiment, EnumType, Model, ModelDescription, ModelError, ParameterValues,
    RealType, UnitDefinition, Variable,
};
use crate::kinetic::rhs::N_SLACK_FOR_IMPORTERS;
use crate::kinetic::{Enskog, KineticParams, KineticSim, Restitution, Variant};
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

/// The common units and 1/s (the state derivatives: reduced values per second).
static UNITS: [UnitDefinition; common::UNITS.len() + 1] = {
    let mut units = [UnitDefinition {
        name: "1/s",
        kg: 0,
        m: 0,
        s: -1,
        a: 0,
        display_units: &[],
    }; common::UNITS.len() + 1];
    let mut i = 0;
    while i < common::UNITS.len() {
        units[i] = common::UNITS[i];
        i += 1;
    }
    units
};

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
        N => common::N_OUT,
        T => common::T_OUT,
        Dq2 => common::DQ2_OUT,
        B => common::B_OUT,
        Diameter => common::D_OUT,
        TStar => common::T_STAR_OUT,
        NStar => common::N_STAR_OUT,
        TemperatureStar => common::T_STAR_TEMP_OUT,
        Dq2Star => common::DQ2_STAR_OUT,
        DStar => common::D_STAR_OUT,
        MStar => common::M_STAR_OUT,
        // Model Exchange: the continuous states are n_star, T_star, dq2_star (the reduced
        // outputs above); their derivatives per second of FMU time, appended (vr 28-30).
        DerNStar => Variable::real_derivative(
            "der(n_star)",
            &N_STAR_RATE,
            Var::NStar as u32,
            "Time derivative of the continuous state n_star (Eq. 5), per second",
        ),
        DerTStar => Variable::real_derivative(
            "der(T_star)",
            &T_STAR_RATE,
            Var::TemperatureStar as u32,
            "Time derivative of the continuous state T_star (Eq. 6), per second",
        ),
        DerDq2Star => Variable::real_derivative(
            "der(dq2_star)",
            &DQ2_STAR_RATE,
            Var::Dq2Star as u32,
            "Time derivative of the continuous state dq2_star (Eq. 7), per second",
        ),
        // Appended (vr 31): the Enskog contact value on the collision rates.
        Enskog => Variable::enum_parameter(
            "enskog",
            &ENSKOG_TYPE,
            1,
            "Enskog contact value chi(phi) on the collision rates; on is not available with \
             variant = table",
        ),
    }
}

/// The continuous states of Model Exchange, in the order of their derivative rows.
const STATES: [Var; 3] = [Var::NStar, Var::TemperatureStar, Var::Dq2Star];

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
    units: &UNITS,
    enum_types: &[&VARIANT_TYPE, &RESTITUTION_TYPE, &ENSKOG_TYPE],
    variables: &VARIABLES,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    model_exchange: true,
    documentation: DOCUMENTATION,
};

const DOCUMENTATION: &str = "\
<h2>Model</h2>\
<p>The reduced kinetic model of Singh &amp; Mazza, Eqs. 5-8: the number density n, granular \
temperature T and charge variance &lt;dq^2&gt; of a quasi-monodisperse population of aggregates, \
with the Bjerrum number B = k_e&lt;dq^2&gt;/(T d) and the aggregate size d from mass conservation \
(Eq. 8). It starts from neutral monomers at the filling fraction phi and temperature T0_star and is \
integrated by a stiff Rosenbrock method (Rodas5P) with the relative tolerance rtol; every \
communication point is hit exactly.</p>\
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
<h2>Interfaces</h2>\
<p>Co-simulation (the FMU integrates with its own solver and tolerance rtol) and Model Exchange \
(the importer's solver integrates; rtol is not used). In Model Exchange the continuous states are \
n_star, T_star and dq2_star (reduced units), their derivatives der(n_star), der(T_star), \
der(dq2_star) per second; nominals n0* = 6 phi/pi, T0_star, T0_star/K (1 for K = 0); no event \
indicators. A state outside the model's domain (not finite, n_star &lt;= 0 or above n0* by more \
than 1e-6 in the integrals variant, T_star &lt;= 0, dq2_star &lt; 0, and with the table variant \
and aggregation B &gt;= 1, its pole) is refused by fmi2SetContinuousStates with fmi2Error and a \
message naming the state; the states stay as they were.</p>\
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
}

/// The state of a Model Exchange run: reduced time t* and y = (n*, T*, ⟨δq²⟩*), exactly as the
/// importer set them (the simulation's own state is kept in logarithms, which would not
/// round-trip).
#[derive(Clone, Copy, Debug, PartialEq)]
struct MeState {
    t: f64,
    y: [f64; 3],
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
        enskog: match p.integer(Var::Enskog) {
            2 => Enskog::On,
            3 => Enskog::Off,
            _ => Enskog::Auto,
        },
        rtol: p.real(Var::Rtol),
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
        _ => return None,
    })
}

fn scales(p: &ParameterValues) -> Result<ReferenceScales, ModelError> {
    common::scales_of(p, &DESCRIPTION)
}

impl KineticFmu {
    /// Reduced time and state: the importer's in Model Exchange, the simulation's otherwise.
    fn current(&self) -> MeState {
        self.me.unwrap_or_else(|| MeState {
            t: self.sim.time(),
            y: self.sim.state(),
        })
    }

    fn outputs(&self) -> CommonOutputs {
        let MeState { t, y } = self.current();
        let rhs = self.sim.rhs();
        CommonOutputs {
            t_star: t,
            n_star: y[0],
            temperature_star: y[1],
            dq2_star: y[2],
            d_star: rhs.diameter(y[0]),
            bjerrum: rhs.bjerrum(&y),
            m_star: rhs.aggregate_mass(y[0]),
        }
    }

    /// The Model Exchange state, started from the simulation's state at the first use.
    fn me_state(&mut self) -> &mut MeState {
        let start = self.current();
        self.me.get_or_insert(start)
    }

    /// dy/dt in reduced values per second at `y` (the library's right-hand side, Eqs. 5–8,
    /// per reduced time, divided by t_ref).
    fn rates(&self, y: &[f64; 3]) -> Result<[f64; 3], ModelError> {
        let f = self
            .sim
            .rhs()
            .rhs_with_n_slack(y, N_SLACK_FOR_IMPORTERS)
            .map_err(|e| ModelError(format!("the right-hand side is undefined: {e}")))?;
        let t_ref = self.scales.time();
        Ok(f.map(|v| v / t_ref))
    }

    /// Refuses a Model Exchange state outside the model's domain, naming the state, its value
    /// and what is valid: each finite, n* > 0 (and at most n0* = 6 phi/pi, plus the slack
    /// [`N_SLACK_FOR_IMPORTERS`], in the integrals variant: aggregates are never lighter than a
    /// monomer), T* > 0, dq2* >= 0, and the
    /// right-hand side finite there (the table variant with aggregation: B < 1, its g5 pole).
    fn check_me_state(&self, y: &[f64; 3]) -> Result<(), ModelError> {
        let rhs = self.sim.rhs();
        let n0 = rhs.initial_number_density();
        let integrals = rhs.params().variant == Variant::Integrals;
        for (i, (&var, &x)) in STATES.iter().zip(y).enumerate() {
            let name = DESCRIPTION.variables[var as usize].name;
            let valid = match var {
                Var::NStar if integrals => format!(
                    "0 < n_star <= n0*·(1 + {N_SLACK_FOR_IMPORTERS:e}), n0* = 6 phi/pi = {} \
                     (aggregates hold at least one monomer; the slack admits an importer's \
                     difference quotients)",
                    num(n0)
                ),
                Var::NStar => "0 < n_star (finite)".to_string(),
                Var::TemperatureStar => "0 < T_star (finite)".to_string(),
                _ => "0 <= dq2_star (finite)".to_string(),
            };
            let ok = x.is_finite()
                && match var {
                    Var::NStar if integrals => x > 0.0 && x <= n0 * (1.0 + N_SLACK_FOR_IMPORTERS),
                    Var::NStar | Var::TemperatureStar => x > 0.0,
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
            let b = rhs.bjerrum(y);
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
            return Err(ModelError(format!(
                "continuous states n_star = {}, T_star = {}, dq2_star = {} give a non-finite \
                 derivative {} = {}",
                num(y[0]),
                num(y[1]),
                num(y[2]),
                DESCRIPTION.variables[Var::DerNStar as usize + i].name,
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
        scales(p)?;
        Ok(())
    }

    fn new(p: &ParameterValues, start_time: f64) -> Result<Self, ModelError> {
        let scales = scales(p)?;
        let sim = KineticSim::new(&kinetic_params(p), scales.time_from_si(start_time))?;
        Ok(Self {
            sim,
            scales,
            me: None,
        })
    }

    fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        self.check_time(t_end).map(|_| ())
    }

    fn advance_to(
        &mut self,
        t_end: f64,
        _progress: &mut dyn FnMut(&str),
    ) -> Result<(), ModelError> {
        Ok(self.sim.advance_to(self.scales.time_from_si(t_end))?)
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
            Var::DerNStar | Var::DerTStar | Var::DerDq2Star => {
                let f = self.rates(&self.current().y)?;
                Ok(f[var as usize - Var::DerNStar as usize])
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
        let y: [f64; 3] = x
            .try_into()
            .map_err(|_| ModelError(format!("{} states given; this FMU has 3", x.len())))?;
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

    /// n0* and T0* (the start values: n* only falls from n0*, T* starts at T0*), and for
    /// dq2* the charge variance at which B = 1 at the start, T0*·d0*/K (d0* = 1; where the
    /// charge starts to matter), or 1 (q_ref²) when K = 0.
    fn nominals(&mut self) -> Result<Vec<f64>, ModelError> {
        let p = self.sim.rhs().params();
        let dq2 = if p.coulomb_strength > 0.0 {
            p.initial_temperature / p.coulomb_strength
        } else {
            1.0
        };
        Ok(vec![
            self.sim.rhs().initial_number_density(),
            p.initial_temperature,
            dq2,
        ])
    }

    /// The simulation's blob after a tag: 0, or 1 and the Model Exchange state (t*, y; 32
    /// bytes, little-endian).
    fn save(&self) -> Result<Vec<u8>, ModelError> {
        let mut out = Vec::new();
        match self.me {
            None => out.push(0),
            Some(MeState { t, y }) => {
                out.push(1);
                for x in [t, y[0], y[1], y[2]] {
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
                let mut v = [0.0; 4];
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
                    y: [v[1], v[2], v[3]],
                })
            }
            _ => return Err(malformed()),
        };
        let sim = KineticSim::restore(&kinetic_params(p), b)?;
        let fmu = Self { sim, scales, me };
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
