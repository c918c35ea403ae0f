//! Parameter validation shared by every model: [`Range`] checks a value against its valid range,
//! [`ParamError`] names the parameter, the offending value and what is valid. The valid ranges of
//! the parameters both models share live here ([`ranges`]): the models' validators, the FMU
//! variable tables (and so the XML's min/max and the per-value check of fmi2Set), the docs and
//! the tests all read them from this one place.

use std::fmt;

/// A parameter outside its valid range (or a combination that cannot run).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    /// The parameter's name in the FMU contract (`phi`, `K`, …).
    pub name: &'static str,
    /// The offending value, as text (numbers, or an enumeration literal).
    pub value: String,
    /// What is valid, in words (`0 < phi <= 0.5`).
    pub valid: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "parameter {} = {} is invalid; valid: {}",
            self.name, self.value, self.valid
        )
    }
}

impl std::error::Error for ParamError {}

/// Checks `lo < x <= hi` style ranges and finiteness in one place.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub name: &'static str,
    pub lo: f64,
    pub lo_inclusive: bool,
    pub hi: f64,
    pub hi_inclusive: bool,
}

impl Range {
    pub const fn positive(name: &'static str) -> Self {
        Self {
            name,
            lo: 0.0,
            lo_inclusive: false,
            hi: f64::INFINITY,
            hi_inclusive: false,
        }
    }
    pub const fn non_negative(name: &'static str) -> Self {
        Self {
            name,
            lo: 0.0,
            lo_inclusive: true,
            hi: f64::INFINITY,
            hi_inclusive: false,
        }
    }

    /// `lo <= name <= hi`.
    pub const fn closed(name: &'static str, lo: f64, hi: f64) -> Self {
        Self {
            name,
            lo,
            lo_inclusive: true,
            hi,
            hi_inclusive: true,
        }
    }

    pub fn describe(&self) -> String {
        let lo = if self.lo_inclusive { "<=" } else { "<" };
        let hi = if self.hi_inclusive { "<=" } else { "<" };
        if self.hi.is_infinite() {
            format!("{} {lo} {} (finite)", num(self.lo), self.name)
        } else {
            format!("{} {lo} {} {hi} {}", num(self.lo), self.name, num(self.hi))
        }
    }

    /// Values just outside the range (at an exclusive end, below/above an inclusive one), and
    /// the non-finite ones: what the tests feed every validator.
    pub fn outside_examples(&self) -> Vec<f64> {
        let mut xs = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        if self.lo.is_finite() {
            xs.push(if self.lo_inclusive {
                self.lo - (self.lo.abs() * 1e-9).max(1e-300)
            } else {
                self.lo
            });
        }
        if self.hi.is_finite() {
            xs.push(if self.hi_inclusive {
                self.hi + (self.hi.abs() * 1e-9).max(1e-300)
            } else {
                self.hi
            });
        }
        xs
    }

    /// Whether `x` is finite and inside the range.
    pub fn contains(&self, x: f64) -> bool {
        self.check(x).is_ok()
    }

    pub fn check(&self, x: f64) -> Result<(), ParamError> {
        let above = if self.lo_inclusive {
            x >= self.lo
        } else {
            x > self.lo
        };
        let below = if self.hi_inclusive {
            x <= self.hi
        } else {
            x < self.hi
        };
        if x.is_finite() && above && below {
            Ok(())
        } else {
            Err(ParamError {
                name: self.name,
                value: num(x),
                valid: self.describe(),
            })
        }
    }
}

/// A number for a message: plain where that is short (0.076, 278, 1e-4 as 0.0001), otherwise
/// scientific with the shortest round-trip mantissa (1e300, 1e-310, 1.2345678901234567e20):
/// never the 300-digit decimal that `{}` prints for 1e300.
pub fn num(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e6).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The valid ranges of the parameters both models share (FMU names), each with the physical
/// reason for its bounds (docs/fmi.md, "Parameter ranges"). Upper bounds exist so that every
/// valid parameter set has finite outputs and a bounded first step.
pub mod ranges {
    use super::Range;

    /// Default charge-exchange coefficient; see `docs/kinetic-charge-exchange-default.md`.
    pub const DEFAULT_CHARGE_EXCHANGE: f64 = 0.01;

    /// Filling fraction: 1e-12 ≤ phi ≤ 0.5 (a dilute gas; random close packing is 0.64). Zero
    /// has no gas; FMI's min is inclusive, so the strict physical bound 0 < phi is stated as the
    /// smallest accepted value [`PHI_MIN`].
    pub const PHI: Range = Range::closed("phi", PHI_MIN, 0.5);
    /// The smallest accepted filling fraction: protoplanetary-disk dust, the most dilute use of
    /// the model, fills ~1e-12 of the volume (the MD needs more anyway: its box edge is at most
    /// 1e6 d0, i.e. phi ≥ 5.2e-19 N).
    pub const PHI_MIN: f64 = 1e-12;
    /// Coulomb strength. Only K·C_dq² (and K·q²) enter the dynamics: q → λq, C_dq → λC_dq,
    /// K → K/λ² changes nothing, so K ≤ 1e6 loses no physical system.
    pub const K: Range = Range::closed("K", 0.0, 1e6);
    /// Hertz elastic strength E ≈ Y/(ρ v_ref²): 1e12 is the stiffest solid (Y ≈ 1e12 Pa,
    /// ρ ≈ 3.5e3 kg/m³) at v_ref = 1 mm/s; below 1e-6 the contact overlap (T0/E)^{2/5} is
    /// hundreds of diameters, no longer a contact.
    pub const E: Range = Range::closed("E", 1e-6, 1e12);
    /// Hertz dissipative strength, same scale as E (the damping time is never shorter than
    /// the contact); 0 is elastic.
    pub const D: Range = Range::closed("D", 0.0, 1e12);
    /// Charge-exchange coefficient in q_ref per v_ref^eta (the same rescaling as K applies).
    pub const C_DQ: Range = Range::closed("C_dq", 0.0, 1e6);
    /// Charge-exchange exponent (measured tribocharging exponents are 0.5 … 1.5).
    pub const ETA: Range = Range::closed("eta", 0.0, 10.0);
    /// Initial temperature in m0 v_ref²: outside [1e-6, 1e6] choose v_ref nearer the thermal
    /// speed (the rms speed would be 1e-3 … 1.7e3 v_ref).
    pub const T0_STAR: Range = Range::closed("T0_star", 1e-6, 1e6);
    /// Monomer diameter (m): 1 nm … 1 km.
    pub const D0: Range = Range::closed("d0", 1e-9, 1e3);
    /// Monomer mass (kg): 1e-27 kg (a nucleon) … 1e9 kg.
    pub const M0: Range = Range::closed("m0", 1e-27, 1e9);
    /// Reference velocity (m/s): 1 nm/s … 1e8 m/s (below the speed of light).
    pub const V_REF: Range = Range::closed("v_ref", 1e-9, 1e8);

    /// MD cluster cutoff (centre distance, in d0) of the FMU: at least 1e-3 d0. Touching monomers
    /// are one diameter apart; a cutoff below 1e-3 would join only monomers overlapping by
    /// 99.9 % of a diameter, i.e. none (the strict engine bound is 0 < cutoff; the engine also
    /// needs cutoff < L/2, a combination with N and phi).
    pub const CLUSTER_CUTOFF: Range = Range::closed("cluster_cutoff", 1e-3, f64::INFINITY);
    /// Edge (in d0) of the cells over which the MD FMU averages the local flow: at least the
    /// smallest box's edge over the most cells per edge (2 d0 / 64); the bound for a given box,
    /// L/64, is a combination with N and phi, checked with them.
    pub const FLOW_CELL: Range = Range::closed(
        "flow_cell",
        crate::md::params::MIN_BOX_LENGTH / crate::analysis::MAX_FLOW_CELLS_PER_EDGE as f64,
        f64::INFINITY,
    );
    /// Target RMS Coulomb force error of the MD FMU (K q_rms²/d0²). The solvers take an absolute
    /// error down to `ABSOLUTE_ACCURACY_RANGE.0` but also need the relative error it means,
    /// absolute × a² (a: the mean spacing in d0), to be at least `ACCURACY_RANGE.0`; a ≥ 1 for
    /// every phi ≤ 0.5, so absolute ≥ `ACCURACY_RANGE.0` (1e-10) is accepted for every valid
    /// phi and N, and that is the FMU's bound (a smaller one would be refused or not depending
    /// on phi). The upper end is the solvers'.
    pub const COULOMB_ACCURACY: Range = {
        use crate::md::coulomb::{ABSOLUTE_ACCURACY_RANGE as ABSOLUTE, ACCURACY_RANGE as RELATIVE};
        let lo = if RELATIVE.0 > ABSOLUTE.0 {
            RELATIVE.0
        } else {
            ABSOLUTE.0
        };
        Range::closed("coulomb_accuracy", lo, ABSOLUTE.1)
    };

    /// Inputs of two-way coupling (docs/coupling.md), SI, start 0 = off. Their upper ends bound
    /// the drive far beyond any process (and keep every reduced rate finite); a drive that
    /// would take the gas out of the model's domain within a step (a compression or a source
    /// that fills more than phi = 0.5, a dilution below phi = 1e-12) is refused per step.
    ///
    /// Granular heating per monomer mass (W/kg): 1e12 W/kg heats a grain to 1e6 m/s in 1 s.
    pub const HEATING: Range = Range::closed("heating", 0.0, 1e12);
    /// Charge relaxation rate (1/s): up to 1e12 1/s (a picosecond: faster than any dielectric
    /// or ionic relaxation).
    pub const CHARGE_RELAXATION: Range = Range::closed("charge_relaxation", 0.0, 1e12);
    /// Volume strain rate (1/s), + expansion, − compression: |rate| ≤ 1e12 1/s.
    pub const DILUTION: Range = Range::closed("dilution", -1e12, 1e12);
    /// Fresh monomers per volume and time (1/(m3 s)): 1e40 fills the closest packing of the
    /// smallest monomers (d0 = 1 nm, 1.2e27 per m3) in a picosecond.
    pub const MONOMER_SOURCE: Range = Range::closed("monomer_source", 0.0, 1e40);
    /// Temperature of the inserted monomers in m0 v_ref² (0: inserted at rest); the upper end
    /// is T0_star's.
    pub const T_SOURCE_STAR: Range = Range::closed("T_source_star", 0.0, 1e6);
    /// Initial charge variance in q_ref² (0: neutral start). Only K·dq2 enters (the rescaling
    /// of K), so 1e12 with K ≤ 1e6 reaches B0 = K dq2/T0 far past every regime.
    pub const DQ2_0_STAR: Range = Range::closed("dq2_0_star", 0.0, 1e12);
    /// The coupling ranges (docs/coupling.md lists them; a test keeps the two in step).
    pub const COUPLING: [Range; 6] = [
        HEATING,
        CHARGE_RELAXATION,
        DILUTION,
        MONOMER_SOURCE,
        T_SOURCE_STAR,
        DQ2_0_STAR,
    ];

    /// Engine ranges of the MD drive (reduced units m0, d0, v_ref; docs/md-coupling-drive.md).
    /// The SI ranges above are the contract (the XML's min/max in both FMUs); the MD FMU
    /// converts its SI inputs to reduced units and also refuses a value outside these, naming
    /// this range converted to SI at the instance's scales (docs/coupling.md, "MD FMU"). The
    /// source temperature has one range for both, [`T_SOURCE_STAR`]. Heating per unit mass (v_ref³/d0): 1e6 puts
    /// 1e6 T0 per unit time into a gas at T0 = 1, beyond any thermal step.
    pub const MD_HEATING: Range = Range::closed("heating", 0.0, 1e6);
    /// Charge relaxation rate (v_ref/d0): the exact exponential takes any rate; 1e6 empties
    /// the charges within one step of any gas.
    pub const MD_CHARGE_RELAXATION: Range = Range::closed("charge_relaxation", 0.0, 1e6);
    /// Volume strain rate (v_ref/d0), + expansion: |rate| ≤ 10, i.e. the volume changes by at
    /// most e^{±10·h} per step, 5 % at the default step h = 0.005.
    pub const MD_DILUTION: Range = Range::closed("dilution", -10.0, 10.0);
    /// Monomer source (monomers per d0³ and per v_ref/d0): 1e3 fills an empty box to phi = 0.3
    /// in 6e-4 time units; faster is no longer a gas being fed.
    pub const MD_MONOMER_SOURCE: Range = Range::closed("monomer_source", 0.0, 1e3);
    /// Initial charge variance ⟨δq²⟩(0) in q_ref² (0: all charges zero, the paper's start);
    /// 1e4 keeps partial sums of N ≤ 1e5 charges below 2^21, where sums on the charge grid are
    /// exact (docs/md-charge-exchange.md).
    pub const MD_DQ2_0: Range = Range::closed("dq2_0", 0.0, 1e4);

    /// The MD engine's drive ranges (docs/coupling.md, "MD FMU", lists them; a test keeps the
    /// two in step).
    pub const MD_DRIVE: [Range; 5] = [
        MD_HEATING,
        MD_CHARGE_RELAXATION,
        MD_DILUTION,
        MD_MONOMER_SOURCE,
        MD_DQ2_0,
    ];

    /// Every shared range (docs/fmi.md lists them; a test keeps the two in step).
    pub const ALL: [Range; 10] = [PHI, K, E, D, C_DQ, ETA, T0_STAR, D0, M0, V_REF];
    /// The MD FMU's own ranges kept here (docs/fmi.md lists them too).
    pub const MD_FMU: [Range; 3] = [CLUSTER_CUTOFF, FLOW_CELL, COULOMB_ACCURACY];
}
