//! ChargedGasKinetic: the reduced kinetic model (paper Eqs. 5–8) as an FMU. This file is its
//! variable table and the glue between FMI values and [`crate::kinetic::KineticSim`].

use super::common::{self, CommonOutputs, CommonVar};
use crate::fmi::{
    Bounds, DefaultExperiment, EnumType, Model, ModelDescription, ModelError, ParameterValues,
    RealType, Variable,
};
use crate::kinetic::{KineticParams, KineticSim, Restitution, Variant};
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
    }
}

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
    units: common::UNITS,
    enum_types: &[&VARIANT_TYPE, &RESTITUTION_TYPE],
    variables: &VARIABLES,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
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
<h2>Limits</h2>\
<p>K = 0 sets the charge scale q_ref to 0, so the SI dq2 output is 0 while dq2_star still \
records the reduced charge. A step the integrator cannot complete (for example the table \
variant pinned at its pole) returns fmi2Error with the reason; the instance can then be restored \
from a saved FMU state or reset.</p>";

/// The kinetic model behind the FMU: the simulation plus the scales for SI conversion.
#[derive(Clone, Debug)]
pub struct KineticFmu {
    sim: KineticSim,
    scales: ReferenceScales,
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
    fn outputs(&self) -> CommonOutputs {
        let o = self.sim.observables();
        CommonOutputs {
            t_star: self.sim.time(),
            n_star: o.n,
            temperature_star: o.temperature,
            dq2_star: o.dq2,
            d_star: o.diameter,
            bjerrum: o.bjerrum,
            m_star: o.mass,
        }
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
        Ok(Self { sim, scales })
    }

    fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        let t = self.scales.time_from_si(t_end);
        if !t.is_finite() {
            return Err(ModelError(format!(
                "t = {} s is {} in reduced time (t_ref = {} s)",
                num(t_end),
                num(t),
                num(self.scales.time())
            )));
        }
        let horizon = self.sim.horizon();
        if t > horizon {
            return Err(ModelError(format!(
                "t = {} s is past the kinetic model's horizon {} s ({:e} initial mean free \
                 times: aggregates of ~1e17 monomers); valid: t <= {} s",
                num(t_end),
                num(self.scales.time_to_si(horizon)),
                crate::kinetic::sim::HORIZON_MEAN_FREE_TIMES,
                num(self.scales.time_to_si(horizon))
            )));
        }
        Ok(())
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
            ("time", time, self.sim.time()),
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
            _ => common_var(var)
                .map(|c| self.outputs().value_of(c, &self.scales))
                .ok_or_else(|| ModelError(format!("variable #{vr} is not an output"))),
        }
    }

    fn save(&self) -> Result<Vec<u8>, ModelError> {
        Ok(self.sim.save()?)
    }

    fn restore(p: &ParameterValues, bytes: &[u8]) -> Result<Self, ModelError> {
        let scales = scales(p)?;
        let sim = KineticSim::restore(&kinetic_params(p), bytes)?;
        Ok(Self { sim, scales })
    }
}
