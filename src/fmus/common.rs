//! The part of the FMU contract (`interface.md`) that both FMUs share: the common parameters,
//! the common outputs, the units, and the conversion of reduced results into SI outputs.

use crate::fmi::{
    Bounds, DisplayUnit, ModelDescription, ModelError, ParameterValues, RealType, UnitDefinition,
    Variable,
};
use crate::params::ranges::{self, DEFAULT_CHARGE_EXCHANGE};
use crate::params::ParamError;
use crate::units::{ReferenceScales, DEFAULT_D0, DEFAULT_M0, DEFAULT_V_REF};

/// Metadata every FMU of this library carries.
pub const AUTHOR: &str = "the chargedgas developers";
pub const COPYRIGHT: &str = "Copyright 2026 the chargedgas developers";
/// The crate's license (Cargo.toml).
pub const LICENSE: &str = env!("CARGO_PKG_LICENSE");

const fn real_type(
    name: &'static str,
    quantity: &'static str,
    unit: &'static str,
    description: &'static str,
) -> RealType {
    RealType {
        name,
        quantity,
        unit,
        description,
    }
}

// The Real types of the common contract: SI ones, then dimensionless ones (unit "1"), then the
// reduced (starred) values, dimensionless in units of the reference scales.
pub static LENGTH: RealType = real_type("Length", "Length", "m", "Length (SI)");
pub static MASS: RealType = real_type("Mass", "Mass", "kg", "Mass (SI)");
pub static VELOCITY: RealType = real_type("Velocity", "Velocity", "m/s", "Velocity (SI)");
pub static TIME: RealType = real_type("Time", "Time", "s", "Time (SI)");
pub static NUMBER_DENSITY: RealType = real_type(
    "NumberDensity",
    "NumberDensity",
    "1/m3",
    "Number per volume (SI)",
);
pub static ENERGY: RealType = real_type(
    "Energy",
    "Energy",
    "J",
    "Energy (SI); the granular temperature is an energy",
);
pub static CHARGE: RealType = real_type("ElectricCharge", "ElectricCharge", "C", "Charge (SI)");
pub static CHARGE_VARIANCE: RealType = real_type(
    "ElectricChargeVariance",
    "ElectricChargeVariance",
    "C2",
    "Variance of a charge (SI)",
);
pub static VOLUME_FRACTION: RealType = real_type(
    "VolumeFraction",
    "VolumeFraction",
    "1",
    "Fraction of the volume filled by monomers",
);
pub static COULOMB_STRENGTH: RealType = real_type(
    "CoulombStrength",
    "CoulombStrength",
    "1",
    "Dimensionless Coulomb strength k_e q_ref^2/(m0 v_ref^2 d0)",
);
pub static CONTACT_STRENGTH: RealType = real_type(
    "ContactStrength",
    "ContactStrength",
    "1",
    "Dimensionless strength of the Hertz contact (elastic or dissipative)",
);
pub static CHARGE_EXCHANGE_COEFFICIENT: RealType = real_type(
    "ChargeExchangeCoefficient",
    "ChargeExchangeCoefficient",
    "1",
    "Charge exchanged per collision in q_ref per v_ref^eta",
);
pub static EXPONENT: RealType = real_type("Exponent", "Exponent", "1", "A power-law exponent");
pub static BJERRUM_NUMBER: RealType = real_type(
    "BjerrumNumber",
    "BjerrumNumber",
    "1",
    "Ratio of the Coulomb energy of two aggregates at contact to their thermal energy",
);
pub static REDUCED_TIME: RealType = real_type(
    "ReducedTime",
    "ReducedTime",
    "1",
    "Time in units of t_ref = d0/v_ref",
);
pub static REDUCED_LENGTH: RealType = real_type(
    "ReducedLength",
    "ReducedLength",
    "1",
    "Length in units of the monomer diameter d0",
);
pub static REDUCED_MASS: RealType = real_type(
    "ReducedMass",
    "ReducedMass",
    "1",
    "Mass in units of the monomer mass m0",
);
pub static REDUCED_NUMBER_DENSITY: RealType = real_type(
    "ReducedNumberDensity",
    "ReducedNumberDensity",
    "1",
    "Number density in units of 1/d0^3",
);
pub static REDUCED_TEMPERATURE: RealType = real_type(
    "ReducedTemperature",
    "ReducedTemperature",
    "1",
    "Granular temperature in units of m0 v_ref^2",
);
pub static REDUCED_CHARGE: RealType = real_type(
    "ReducedCharge",
    "ReducedCharge",
    "1",
    "Charge in units of q_ref",
);
pub static REDUCED_CHARGE_VARIANCE: RealType = real_type(
    "ReducedChargeVariance",
    "ReducedChargeVariance",
    "1",
    "Charge variance in units of q_ref^2",
);

pub const PHI: Variable = Variable::real_parameter(
    "phi",
    0.076,
    &VOLUME_FRACTION,
    Bounds::of(ranges::PHI),
    "Monomer filling fraction",
);
pub const K: Variable = Variable::real_parameter(
    "K",
    1.0,
    &COULOMB_STRENGTH,
    Bounds::of(ranges::K),
    "Coulomb strength K = k_e q_ref^2/(m0 v_ref^2 d0); 0 switches Coulomb off",
);
pub const E: Variable = Variable::real_parameter(
    "E",
    278.0,
    &CONTACT_STRENGTH,
    Bounds::of(ranges::E),
    "Elastic strength of the Hertz contact (reduced)",
);
pub const D: Variable = Variable::real_parameter(
    "D",
    27.8,
    &CONTACT_STRENGTH,
    Bounds::of(ranges::D),
    "Dissipative strength of the contact (reduced); 0 is elastic",
);
pub const C_DQ: Variable = Variable::real_parameter(
    "C_dq",
    DEFAULT_CHARGE_EXCHANGE,
    &CHARGE_EXCHANGE_COEFFICIENT,
    Bounds::of(ranges::C_DQ),
    "Charge-exchange coefficient (q_ref per v_ref^eta)",
);
pub const ETA: Variable = Variable::real_parameter(
    "eta",
    0.8,
    &EXPONENT,
    Bounds::of(ranges::ETA),
    "Charge-exchange exponent: dq = C_dq |v.n|^eta",
);
pub const T0_STAR: Variable = Variable::real_parameter(
    "T0_star",
    1.0 / 3.0,
    &REDUCED_TEMPERATURE,
    Bounds::of(ranges::T0_STAR),
    "Initial temperature in m0 v_ref^2 (1/3 means <v^2> = v_ref^2)",
);
pub const D0: Variable = Variable::real_parameter(
    "d0",
    DEFAULT_D0,
    &LENGTH,
    Bounds::of(ranges::D0),
    "Monomer diameter (length scale)",
);
pub const M0: Variable = Variable::real_parameter(
    "m0",
    DEFAULT_M0,
    &MASS,
    Bounds::of(ranges::M0),
    "Monomer mass (mass scale)",
);
pub const V_REF: Variable = Variable::real_parameter(
    "v_ref",
    DEFAULT_V_REF,
    &VELOCITY,
    Bounds::of(ranges::V_REF),
    "Reference velocity (velocity scale)",
);

pub const Q_REF: Variable = Variable::calculated_real(
    "q_ref",
    &CHARGE,
    "Charge scale q_ref = sqrt(K m0 v_ref^2 d0 / k_e) (0 when K = 0)",
);
pub const T_REF: Variable = Variable::calculated_real("t_ref", &TIME, "Time scale d0/v_ref");

pub const N_OUT: Variable =
    Variable::real_output("n", &NUMBER_DENSITY, "Number density of aggregates");
pub const T_OUT: Variable =
    Variable::real_output("T", &ENERGY, "Granular temperature of aggregates");
pub const DQ2_OUT: Variable = Variable::real_output(
    "dq2",
    &CHARGE_VARIANCE,
    "Charge variance of aggregates <dq^2>",
);
pub const B_OUT: Variable =
    Variable::real_output("B", &BJERRUM_NUMBER, "Bjerrum number k_e <dq^2>/(T d)");
pub const D_OUT: Variable = Variable::real_output(
    "d",
    &LENGTH,
    "Aggregate size from mass conservation (Eq. 8)",
);
pub const T_STAR_OUT: Variable =
    Variable::real_output("t_star", &REDUCED_TIME, "Reduced time t v_ref/d0");
pub const N_STAR_OUT: Variable = Variable::real_output(
    "n_star",
    &REDUCED_NUMBER_DENSITY,
    "Number density in 1/d0^3",
);
pub const T_STAR_TEMP_OUT: Variable =
    Variable::real_output("T_star", &REDUCED_TEMPERATURE, "Temperature in m0 v_ref^2");
pub const DQ2_STAR_OUT: Variable = Variable::real_output(
    "dq2_star",
    &REDUCED_CHARGE_VARIANCE,
    "Charge variance in q_ref^2",
);
pub const D_STAR_OUT: Variable =
    Variable::real_output("d_star", &REDUCED_LENGTH, "Aggregate size in d0");
/// Mean aggregate mass in m0: N/N_agg monomers per aggregate (kinetic: n0/n; 1 without
/// aggregation), so m_star = d_star^3 (Eq. 8).
pub const M_STAR_OUT: Variable = Variable::real_output(
    "m_star",
    &REDUCED_MASS,
    "Aggregate mass in monomer masses m0 (mean number of monomers per aggregate)",
);

// Two-way coupling (docs/coupling.md): the inputs, their parameters and the rate outputs, the
// same names, units and meaning in every FMU that has them.
pub static SPECIFIC_POWER: RealType = real_type(
    "SpecificPower",
    "SpecificPower",
    "W/kg",
    "Power per unit mass (SI)",
);
pub static RATE: RealType = real_type("Rate", "Rate", "1/s", "Rate per second (SI)");
pub static STRAIN_RATE: RealType = real_type(
    "VolumeStrainRate",
    "VolumeStrainRate",
    "1/s",
    "Relative rate of change of the volume, (dV/dt)/V (SI)",
);
pub static VOLUME_RATE: RealType = real_type(
    "VolumetricRate",
    "VolumetricRate",
    "1/(m3.s)",
    "Events per volume and time (SI)",
);
pub static MASS_DENSITY: RealType = real_type(
    "MassDensity",
    "MassDensity",
    "kg/m3",
    "Mass per volume (SI)",
);
pub static POWER_DENSITY: RealType = real_type(
    "PowerDensity",
    "PowerDensity",
    "W/m3",
    "Power per volume (SI)",
);

pub const HEATING_IN: Variable = Variable::real_input(
    "heating",
    &SPECIFIC_POWER,
    Bounds::of(ranges::HEATING),
    "Granular heating per monomer mass (stirring, vibration): white-noise forcing of every \
     monomer; an aggregate's centre of mass gains heating*m0 per second whatever its size",
);
pub const CHARGE_RELAXATION_IN: Variable = Variable::real_input(
    "charge_relaxation",
    &RATE,
    Bounds::of(ranges::CHARGE_RELAXATION),
    "Rate at which charges leak to the surroundings: dq/dt = -rate q",
);
pub const DILUTION_IN: Variable = Variable::real_input(
    "dilution",
    &STRAIN_RATE,
    Bounds::of(ranges::DILUTION),
    "Volume strain rate (dV/dt)/V: positive expands (n falls as exp(-rate t)), negative \
     compresses",
);
pub const MONOMER_SOURCE_IN: Variable = Variable::real_input(
    "monomer_source",
    &VOLUME_RATE,
    Bounds::of(ranges::MONOMER_SOURCE),
    "Fresh neutral monomers inserted per volume and time, at temperature T_source_star",
);
pub const T_SOURCE_STAR: Variable = Variable::real_parameter(
    "T_source_star",
    1.0 / 3.0,
    &REDUCED_TEMPERATURE,
    Bounds::of(ranges::T_SOURCE_STAR),
    "Temperature of the monomers the source inserts, in m0 v_ref^2",
);
pub const DQ2_0_STAR: Variable = Variable::real_parameter(
    "dq2_0_star",
    0.0,
    &REDUCED_CHARGE_VARIANCE,
    Bounds::of(ranges::DQ2_0_STAR),
    "Initial charge variance in q_ref^2 (0: neutral start)",
);
pub const MONOMER_MASS_DENSITY_OUT: Variable = Variable::real_output(
    "monomer_mass_density",
    &MASS_DENSITY,
    "Mass of all monomers (free or in aggregates) per volume",
);
pub const AGGREGATION_RATE_OUT: Variable = Variable::real_output(
    "aggregation_rate",
    &VOLUME_RATE,
    "Aggregates lost to sticking collisions per volume and time (-dn/dt without dilution and \
     source)",
);
pub const COLLISION_RATE_OUT: Variable = Variable::real_output(
    "collision_rate",
    &VOLUME_RATE,
    "Pair collisions (bouncing and sticking) per volume and time",
);
pub const DISSIPATION_RATE_OUT: Variable = Variable::real_output(
    "dissipation_rate",
    &POWER_DENSITY,
    "Kinetic energy dissipated by collisions per volume and time",
);
/// B and ⟨δq²⟩* over the aggregates that do not percolate (docs/analysis-percolation.md): a
/// box-spanning cluster is no particle of the gas, and its net charge dominates B once it
/// exists. The kinetic model has no percolation: there they equal B and dq2_star.
pub const B_FINITE_OUT: Variable = Variable::real_output(
    "B_finite",
    &BJERRUM_NUMBER,
    "Bjerrum number over the aggregates that do not span the box (MD; kinetic: B)",
);
pub const DQ2_FINITE_STAR_OUT: Variable = Variable::real_output(
    "dq2_finite_star",
    &REDUCED_CHARGE_VARIANCE,
    "Charge variance in q_ref^2 over the aggregates that do not span the box (MD; kinetic: \
     dq2_star)",
);

/// The four coupling inputs, with their one SI → reduced conversion (both FMUs convert with
/// it, so a script that swaps FMUs drives both alike).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CouplingInput {
    Heating,
    ChargeRelaxation,
    Dilution,
    MonomerSource,
}

impl CouplingInput {
    pub const ALL: [CouplingInput; 4] = [
        CouplingInput::Heating,
        CouplingInput::ChargeRelaxation,
        CouplingInput::Dilution,
        CouplingInput::MonomerSource,
    ];

    /// The table row.
    pub fn variable(self) -> &'static Variable {
        match self {
            CouplingInput::Heating => &HEATING_IN,
            CouplingInput::ChargeRelaxation => &CHARGE_RELAXATION_IN,
            CouplingInput::Dilution => &DILUTION_IN,
            CouplingInput::MonomerSource => &MONOMER_SOURCE_IN,
        }
    }

    /// The SI value `x` in reduced units (v_ref³/d0, 1/t_ref, 1/t_ref, 1/(d0³ t_ref)).
    pub fn from_si(self, s: &ReferenceScales, x: f64) -> f64 {
        match self {
            CouplingInput::Heating => s.specific_power_from_si(x),
            CouplingInput::ChargeRelaxation | CouplingInput::Dilution => s.rate_from_si(x),
            CouplingInput::MonomerSource => s.volume_rate_from_si(x),
        }
    }

    /// The reduced value `x` in SI (the inverse of [`CouplingInput::from_si`], for messages).
    pub fn to_si(self, s: &ReferenceScales, x: f64) -> f64 {
        x / self.from_si(s, 1.0)
    }
}

/// Checks the coupling inputs and parameters against their contract ranges (`ranges::COUPLING`,
/// the XML's min/max), each found by name in `description`.
pub fn check_coupling(
    p: &ParameterValues,
    description: &ModelDescription,
) -> Result<(), ModelError> {
    for range in ranges::COUPLING {
        let vr = description.value_reference(range.name).ok_or_else(|| {
            ModelError(format!(
                "internal: {} has no variable {}",
                description.model_name, range.name
            ))
        })?;
        range.check(p.real(vr))?;
    }
    Ok(())
}

/// The units of the coupling rows (an FMU with them appends these to [`UNITS`]).
pub const COUPLING_UNITS: &[UnitDefinition] = &[
    unit("W/kg", 0, 2, -3, 0, &[]),
    unit("1/s", 0, 0, -1, 0, &[]),
    unit("1/(m3.s)", 0, -3, -1, 0, &[]),
    unit("kg/m3", 1, -3, 0, 0, &[]),
    unit("W/m3", 1, -1, -3, 0, &[]),
];

/// The common units and the coupling ones of an FMU with the coupling rows (1/s is also
/// the unit of the kinetic FMU's state derivatives: reduced values per second).
pub static UNITS_WITH_COUPLING: [UnitDefinition; UNITS.len() + COUPLING_UNITS.len()] = {
    let mut units = [UNITS[0]; UNITS.len() + COUPLING_UNITS.len()];
    let mut i = 0;
    while i < UNITS.len() {
        units[i] = UNITS[i];
        i += 1;
    }
    while i < units.len() {
        units[i] = COUPLING_UNITS[i - UNITS.len()];
        i += 1;
    }
    units
};

/// Units used by the tables (name, kg, m, s, A exponents, display units): lengths may be given
/// in mm or µm, times in ms (FMPy: `start_values={"d0": (4.78, "mm")}`).
pub const UNITS: &[UnitDefinition] = &[
    unit("1", 0, 0, 0, 0, &[]),
    unit(
        "m",
        0,
        1,
        0,
        0,
        &[
            DisplayUnit {
                name: "mm",
                factor: 1e3,
            },
            DisplayUnit {
                name: "\u{b5}m",
                factor: 1e6,
            },
        ],
    ),
    unit("kg", 1, 0, 0, 0, &[]),
    unit(
        "s",
        0,
        0,
        1,
        0,
        &[DisplayUnit {
            name: "ms",
            factor: 1e3,
        }],
    ),
    unit("m/s", 0, 1, -1, 0, &[]),
    unit("1/m3", 0, -3, 0, 0, &[]),
    unit("J", 1, 2, -2, 0, &[]),
    unit("C", 0, 0, 1, 1, &[]),
    unit("C2", 0, 0, 2, 2, &[]),
];

const fn unit(
    name: &'static str,
    kg: i32,
    m: i32,
    s: i32,
    a: i32,
    display_units: &'static [DisplayUnit],
) -> UnitDefinition {
    UnitDefinition {
        name,
        kg,
        m,
        s,
        a,
        display_units,
    }
}

/// The reference scales from an FMU's common parameters (`d0`, `m0`, `v_ref`, `K`), validated.
pub fn scales_of(
    p: &ParameterValues,
    description: &ModelDescription,
) -> Result<ReferenceScales, ModelError> {
    let value = |name: &str| {
        description
            .value_reference(name)
            .map(|vr| p.real(vr))
            .ok_or_else(|| {
                ModelError(format!(
                    "internal: {} has no parameter {name}",
                    description.model_name
                ))
            })
    };
    Ok(reference_scales(
        value("d0")?,
        value("m0")?,
        value("v_ref")?,
        value("K")?,
    )?)
}

/// The reference scales from the parameter values, validated.
pub fn reference_scales(
    d0: f64,
    m0: f64,
    v_ref: f64,
    coulomb_strength: f64,
) -> Result<ReferenceScales, ParamError> {
    ranges::D0.check(d0)?;
    ranges::M0.check(m0)?;
    ranges::V_REF.check(v_ref)?;
    Ok(ReferenceScales {
        d0,
        m0,
        v_ref,
        coulomb_strength,
    })
}

/// The common outputs of one state, reduced and SI. Both adapters fill one of these and read
/// their common outputs from it, so the two FMUs convert identically.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommonOutputs {
    pub t_star: f64,
    pub n_star: f64,
    pub temperature_star: f64,
    pub dq2_star: f64,
    pub d_star: f64,
    pub bjerrum: f64,
    /// Mean aggregate mass in m0 (monomers per aggregate).
    pub m_star: f64,
    /// B and ⟨δq²⟩* over the aggregates that do not percolate ([`B_FINITE_OUT`]).
    pub bjerrum_finite: f64,
    pub dq2_finite_star: f64,
}

/// The outputs and calculated parameters of the common contract; each adapter maps its own
/// value-reference enum onto these.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CommonVar {
    N,
    T,
    Dq2,
    B,
    D,
    TStar,
    NStar,
    TemperatureStar,
    Dq2Star,
    DStar,
    MStar,
    QRef,
    TRef,
    BFinite,
    Dq2FiniteStar,
}

impl CommonVar {
    /// The table row of each (for the test that every adapter maps them by name too).
    pub fn variable(self) -> &'static Variable {
        match self {
            CommonVar::N => &N_OUT,
            CommonVar::T => &T_OUT,
            CommonVar::Dq2 => &DQ2_OUT,
            CommonVar::B => &B_OUT,
            CommonVar::D => &D_OUT,
            CommonVar::TStar => &T_STAR_OUT,
            CommonVar::NStar => &N_STAR_OUT,
            CommonVar::TemperatureStar => &T_STAR_TEMP_OUT,
            CommonVar::Dq2Star => &DQ2_STAR_OUT,
            CommonVar::DStar => &D_STAR_OUT,
            CommonVar::MStar => &M_STAR_OUT,
            CommonVar::QRef => &Q_REF,
            CommonVar::TRef => &T_REF,
            CommonVar::BFinite => &B_FINITE_OUT,
            CommonVar::Dq2FiniteStar => &DQ2_FINITE_STAR_OUT,
        }
    }
}

impl CommonOutputs {
    /// The value of a common output or calculated parameter.
    pub fn value_of(&self, var: CommonVar, s: &ReferenceScales) -> f64 {
        match var {
            CommonVar::N => self.n(s),
            CommonVar::T => self.temperature(s),
            CommonVar::Dq2 => self.dq2(s),
            CommonVar::B => self.bjerrum,
            CommonVar::D => self.d(s),
            CommonVar::TStar => self.t_star,
            CommonVar::NStar => self.n_star,
            CommonVar::TemperatureStar => self.temperature_star,
            CommonVar::Dq2Star => self.dq2_star,
            CommonVar::DStar => self.d_star,
            CommonVar::MStar => self.m_star,
            CommonVar::QRef => s.charge(),
            CommonVar::TRef => s.time(),
            CommonVar::BFinite => self.bjerrum_finite,
            CommonVar::Dq2FiniteStar => self.dq2_finite_star,
        }
    }

    pub fn n(&self, s: &ReferenceScales) -> f64 {
        s.number_density_to_si(self.n_star)
    }
    pub fn temperature(&self, s: &ReferenceScales) -> f64 {
        s.energy_to_si(self.temperature_star)
    }
    pub fn dq2(&self, s: &ReferenceScales) -> f64 {
        s.charge_variance_to_si(self.dq2_star)
    }
    pub fn d(&self, s: &ReferenceScales) -> f64 {
        s.length_to_si(self.d_star)
    }
}
