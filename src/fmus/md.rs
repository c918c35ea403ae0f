//! ChargedGasMD: the 3-D molecular dynamics ([`crate::md`]) with the cluster analysis of its
//! snapshots ([`crate::analysis`]) as an FMU, on the same contract as ChargedGasKinetic
//! (`src/fmus/common.rs`). This file is its variable table and the glue.
//!
//! Work happens only where it is needed: the MD advances in `fmi2DoStep`; the analysis runs when
//! an output that needs it is read, once per communication point, and only as deep as the
//! outputs read so far require (clusters for n, d, ⟨δq²⟩; the local flow for T, B, Ma; the
//! unwrapped geometry and the fit for D_f).

use super::common::{self, CommonOutputs, CommonVar, CouplingInput};
use crate::analysis::{
    AggregateRule, AnalysisParams, Analyzer, FitMethod, Observables, Request, SizeBins, Snapshot,
    DEFAULT_MIN_FIT_MASS_RANGE,
};
use crate::fmi::EnumType;
use crate::fmi::{
    Bounds, DefaultExperiment, Model, ModelDescription, ModelError, ParameterValues, RealType,
    StepControl, Variable,
};
use crate::md::params::DEFAULT_COULOMB_ACCURACY;
use crate::md::{default_time_step, CoulombMethod, Drive, MdError, MdParams, MdState, Simulation};
use crate::params::{num, ranges, ParamError, Range};
use crate::units::ReferenceScales;
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

pub static COULOMB_SOLVER_TYPE: EnumType = EnumType {
    name: "CoulombSolver",
    items: &[
        (
            "mesh",
            "Particle-mesh Ewald: B-spline mesh with the optimal influence function, O(N log N)",
        ),
        (
            "ewald",
            "Plain Ewald summation, O(N^1.5): the reference solver",
        ),
    ],
};

static FORCE_ERROR: RealType = RealType {
    name: "ReducedForceError",
    quantity: "ReducedForceError",
    unit: "1",
    description: "RMS force error in units of K q_rms^2/d0^2 (the force between two r.m.s. \
                  charges one diameter apart)",
};

static FRACTAL_DIMENSION: RealType = RealType {
    name: "FractalDimension",
    quantity: "FractalDimension",
    unit: "1",
    description: "Mass-radius exponent of aggregates (m ~ R_g^D_f)",
};

static MASS_RATIO: RealType = RealType {
    name: "MassRatio",
    quantity: "MassRatio",
    unit: "1",
    description: "A ratio of two cluster masses",
};

static COEFFICIENT_OF_DETERMINATION: RealType = RealType {
    name: "CoefficientOfDetermination",
    quantity: "CoefficientOfDetermination",
    unit: "1",
    description: "Squared correlation coefficient of a fit, 0 to 1",
};

static COUNT: RealType = RealType {
    name: "Count",
    quantity: "Count",
    unit: "1",
    description: "A number of aggregates or of monomers",
};

static MACH_NUMBER: RealType = RealType {
    name: "MachNumber",
    quantity: "MachNumber",
    unit: "1",
    description: "Speed of a flow over the thermal speed",
};

pub static AGGREGATE_RULE_TYPE: EnumType = EnumType {
    name: "AggregateRule",
    items: &[
        (
            "bound",
            "Monomers in contact whose two-body energy (relative kinetic + Hertz + Coulomb) is \
             negative: pairs that stay together",
        ),
        (
            "distance",
            "The paper's rule: every pair whose centres are at most cluster_cutoff apart, \
             colliding or not",
        ),
    ],
};

pub static FRACTAL_FIT_TYPE: EnumType = EnumType {
    name: "FractalFit",
    items: &[
        (
            "radius_on_mass",
            "Regress log R_g on log m, D_f = 1/slope (m exact, the scatter sits in R_g)",
        ),
        (
            "mass_on_radius",
            "Regress log m on log R_g, D_f = slope (biased low by r^2 for random aggregates)",
        ),
        (
            "reduced_major_axis",
            "Geometric-mean regression, symmetric (biased low by |r| for random aggregates)",
        ),
    ],
};

crate::variable_table! {
    /// Value references of ChargedGasMD.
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
        N => Variable::integer_parameter(
            "N",
            2000,
            Bounds::between(2.0, MAX_FMU_PARTICLES as f64),
            "Number of monomers; the box edge follows from N and phi",
        ),
        Seed => Variable::integer_parameter(
            "seed",
            1,
            Bounds::min(0.0),
            "Seed of the start state and of the random charge-exchange signs",
        ),
        CoulombAccuracy => Variable::real_parameter(
            "coulomb_accuracy",
            DEFAULT_COULOMB_ACCURACY,
            &FORCE_ERROR,
            Bounds::of(ranges::COULOMB_ACCURACY),
            "Target RMS Coulomb force error in units of K q_rms^2/d0^2 (the force between two \
             r.m.s. charges one diameter apart; for unit charges LAMMPS' kspace accuracy)",
        ),
        TimeStep => Variable::real_parameter(
            "dt_star",
            0.0,
            &common::REDUCED_TIME,
            Bounds::min(0.0),
            "MD time step in d0/v_ref; 0 = adaptive (follows the fastest possible contact, \
             lands on each communication point), else a fixed step >= 1e-6",
        ),
        Threads => Variable::integer_parameter(
            "threads",
            1,
            Bounds::between(1.0, 1024.0),
            "Size of this instance's own thread pool (results do not depend on it)",
        ),
        ClusterCutoff => Variable::real_parameter(
            "cluster_cutoff",
            1.0,
            &common::REDUCED_LENGTH,
            Bounds::of(ranges::CLUSTER_CUTOFF),
            "Monomers whose centres are at most this far apart (in d0) share a cluster",
        ),
        FlowCell => Variable::real_parameter(
            "flow_cell",
            10.0,
            &common::REDUCED_LENGTH,
            Bounds::of(ranges::FLOW_CELL),
            "Edge of the cells (in d0) over which the local advective velocity is averaged",
        ),
        MinFitMass => Variable::integer_parameter(
            "min_fit_mass",
            10,
            Bounds::min(2.0),
            "Smallest cluster (monomers) in the fractal-dimension fit",
        ),
        QRef => common::Q_REF,
        TRef => common::T_REF,
        BoxLength => Variable::calculated_real("L", &common::LENGTH, "Box edge L = d0 (N pi/(6 phi))^(1/3)"),
        TimeStepUsed => Variable::calculated_real("dt_used", &common::TIME, "MD time step in use"),
        NOut => common::N_OUT.depending_on(NO_INPUT),
        T => common::T_OUT.depending_on(NO_INPUT),
        Dq2 => common::DQ2_OUT.depending_on(NO_INPUT),
        B => common::B_OUT.depending_on(NO_INPUT),
        Diameter => common::D_OUT.depending_on(NO_INPUT),
        TStar => common::T_STAR_OUT.depending_on(NO_INPUT),
        NStar => common::N_STAR_OUT.depending_on(NO_INPUT),
        TemperatureStar => common::T_STAR_TEMP_OUT.depending_on(NO_INPUT),
        Dq2Star => common::DQ2_STAR_OUT.depending_on(NO_INPUT),
        DStar => common::D_STAR_OUT.depending_on(NO_INPUT),
        NAgg => Variable::integer_output("N_agg", "Number of aggregates (monomers count)")
        .depending_on(NO_INPUT),
        LargestCluster => Variable::integer_output(
            "largest_cluster",
            "Monomers in the largest aggregate",
        )
        .depending_on(NO_INPUT),
        FractalDimension => Variable::real_output(
            "D_f",
            &FRACTAL_DIMENSION,
            "Fractal dimension: slope of log m on log R_g over clusters >= min_fit_mass \
             (0 when fewer than 3 such clusters)",
        )
        .depending_on(NO_INPUT),
        FractalDimensionError => Variable::real_output(
            "D_f_error",
            &FRACTAL_DIMENSION,
            "Standard error of D_f (0 when D_f is undefined)",
        )
        .depending_on(NO_INPUT),
        FractalClusters => Variable::integer_output(
            "D_f_clusters",
            "Clusters used in the D_f fit (0: D_f undefined)",
        )
        .depending_on(NO_INPUT),
        Mach => Variable::real_output(
            "Ma",
            &MACH_NUMBER,
            "Mach number of the local advective flow <V^2>^(1/2)/v_T",
        )
        .depending_on(NO_INPUT),
        Collisions => Variable::integer_output(
            "collisions",
            "Contacts begun so far (each exchanges charge once); saturates at 2^31-1",
        )
        .depending_on(NO_INPUT),
        // Added after the first release: appended, so earlier value references stay valid.
        CoulombSolver => Variable::enum_parameter(
            "coulomb_solver",
            &COULOMB_SOLVER_TYPE,
            1,
            "Periodic Coulomb solver: mesh (particle-mesh Ewald, default) or ewald (plain Ewald, \
             the reference)",
        ),
        MtsInterval => Variable::integer_parameter(
            "mts_interval",
            crate::md::params::DEFAULT_MTS_INTERVAL as i32,
            Bounds::between(0.0, crate::md::params::MAX_MTS_INTERVAL as f64),
            "Multiple time stepping: long-range Coulomb force every k steps; \
             0 = automatic k, 1 = off",
        ),
        // Added with the metadata of issue 10: the kinetic FMU's m_star, same definition.
        MStar => common::M_STAR_OUT.depending_on(NO_INPUT),
        // Issue 11: appended, so earlier value references stay valid.
        AggregateRuleParam => Variable::enum_parameter(
            "aggregate_rule",
            &AGGREGATE_RULE_TYPE,
            1,
            "Which monomers form an aggregate: bound (pairs in contact with negative two-body \
             energy, default) or distance (every pair within cluster_cutoff, the paper's rule)",
        ),
        FractalFitParam => Variable::enum_parameter(
            "D_f_fit",
            &FRACTAL_FIT_TYPE,
            1,
            "Regression behind D_f: radius_on_mass (default), mass_on_radius (the output before \
             issue 11) or reduced_major_axis",
        ),
        MinFitMassRange => Variable::real_parameter(
            "min_fit_mass_range",
            DEFAULT_MIN_FIT_MASS_RANGE,
            &MASS_RATIO,
            Bounds::min(1.0),
            "Least ratio m_max/m_min of the fitted clusters' masses for which D_f is defined",
        ),
        FractalRSquared => Variable::real_output(
            "D_f_r2",
            &COEFFICIENT_OF_DETERMINATION,
            "Squared correlation of log m and log R_g over the fitted clusters (0 when D_f is \
             undefined)",
        )
        .depending_on(NO_INPUT),
        FractalMassMin => Variable::integer_output(
            "D_f_mass_min",
            "Smallest cluster mass in the D_f fit, or of the eligible clusters when their mass \
             range is too narrow (0 when fewer than 3 are eligible)",
        )
        .depending_on(NO_INPUT),
        FractalMassMax => Variable::integer_output(
            "D_f_mass_max",
            "Largest cluster mass in the D_f fit, or of the eligible clusters when their mass \
             range is too narrow (0 when fewer than 3 are eligible)",
        )
        .depending_on(NO_INPUT),
        FractalDefined => Variable::integer_output(
            "D_f_defined",
            "1 when D_f is defined (at least 3 clusters >= min_fit_mass spanning \
             min_fit_mass_range in mass), else 0 and D_f = 0",
        )
        .depending_on(NO_INPUT),
        PercolatingClusters => Variable::integer_output(
            "percolating_clusters",
            "Aggregates that wrap around the periodic box (0: none percolates)",
        )
        .depending_on(NO_INPUT),
        MachNoiseFloor => Variable::real_output(
            "Ma_noise_floor",
            &MACH_NUMBER,
            "Ma of a gas with no flow at all, sqrt(N_occupied_cells/N_agg): Ma measures flow only \
             well above it",
        )
        .depending_on(NO_INPUT),
        // Issue 9 (two-way coupling, docs/coupling.md): appended, the kinetic FMU's rows.
        Heating => common::HEATING_IN,
        ChargeRelaxation => common::CHARGE_RELAXATION_IN,
        Dilution => common::DILUTION_IN,
        MonomerSource => common::MONOMER_SOURCE_IN,
        TSourceStar => common::T_SOURCE_STAR,
        Dq20Star => common::DQ2_0_STAR,
        MonomerMassDensity => common::MONOMER_MASS_DENSITY_OUT.depending_on(NO_INPUT),
        AggregationRate => common::AGGREGATION_RATE_OUT.depending_on(NO_INPUT),
        CollisionRate => common::COLLISION_RATE_OUT.depending_on(NO_INPUT),
        DissipationRate => common::DISSIPATION_RATE_OUT.depending_on(NO_INPUT),
        // Appended: B and <dq^2>* without percolating aggregates (docs/analysis-percolation.md).
        BFinite => common::B_FINITE_OUT.depending_on(NO_INPUT),
        Dq2FiniteStar => common::DQ2_FINITE_STAR_OUT.depending_on(NO_INPUT),
        // FMI 3.0 arrays (docs/fmi.md, "Arrays"): appended; the 2.0 description leaves them out.
        SizeBinsParam => Variable::structural_parameter(
            "size_bins",
            DEFAULT_SIZE_BINS,
            Bounds::between(1.0, MAX_SIZE_BINS as f64),
            "Number of aggregate-size bins of the size_bin_* arrays: bin b holds the aggregates \
             of 2^b <= m < 2^(b+1) monomers, the last bin also every larger one",
        ),
        SizeBinLowerMass => Variable::calculated_real(
            "size_bin_lower_mass",
            &common::REDUCED_MASS,
            "Smallest aggregate mass of each size bin in m0 (monomers): 2^b",
        )
        .sized_by(SIZE_BINS),
        SizeBinCount => Variable::real_output(
            "size_bin_count",
            &COUNT,
            "Aggregates per size bin (sums to N_agg)",
        )
        .sized_by(SIZE_BINS)
        .depending_on(NO_INPUT),
        SizeBinMonomers => Variable::real_output(
            "size_bin_monomers",
            &COUNT,
            "Monomers in the aggregates of each size bin (sums to N)",
        )
        .sized_by(SIZE_BINS)
        .depending_on(NO_INPUT),
        SizeBinChargeStar => Variable::real_output(
            "size_bin_q_star",
            &common::REDUCED_CHARGE,
            "Mean net charge of the aggregates of each size bin in q_ref (0 for an empty bin)",
        )
        .sized_by(SIZE_BINS)
        .depending_on(NO_INPUT),
        SizeBinCharge => Variable::real_output(
            "size_bin_q",
            &common::CHARGE,
            "Mean net charge of the aggregates of each size bin (0 for an empty bin)",
        )
        .sized_by(SIZE_BINS)
        .depending_on(NO_INPUT),
        SizeBinChargeSquaredStar => Variable::real_output(
            "size_bin_q2_star",
            &common::REDUCED_CHARGE_VARIANCE,
            "Mean squared net charge of the aggregates of each size bin in q_ref^2 (0 for an \
             empty bin)",
        )
        .sized_by(SIZE_BINS)
        .depending_on(NO_INPUT),
        SizeBinChargeSquared => Variable::real_output(
            "size_bin_q2",
            &common::CHARGE_VARIANCE,
            "Mean squared net charge of the aggregates of each size bin (0 for an empty bin)",
        )
        .sized_by(SIZE_BINS)
        .depending_on(NO_INPUT),
    }
}

/// The structural parameter that sizes the `size_bin_*` arrays.
const SIZE_BINS: u32 = Var::SizeBinsParam as u32;

/// Default and largest number of size bins: 16 bins reach 2^15 = 32 768 monomers per aggregate
/// (the last bin open above); 64 bins reach past any N an instance accepts (2^21 > 2e6), so
/// more would only add empty bins.
pub const DEFAULT_SIZE_BINS: u64 = 16;
pub const MAX_SIZE_BINS: u64 = 64;

/// The direct dependencies of every output: none. An output at a communication point is a
/// function of the MD state there (or of the interval just finished); an input set at that
/// point acts only over the next step (docs/coupling.md, "MD FMU").
const NO_INPUT: &[u32] = &[];

/// Most monomers one FMU instance accepts (memory: ~0.5 kB per monomer with its neighbour list
/// and analysis buffers; an allocation failure would abort the host, so the bound is explicit).
pub const MAX_FMU_PARTICLES: i32 = 2_000_000;

/// Smallest explicit time step (a smaller one would make one communication step endless).
const MIN_TIME_STEP: f64 = 1e-6;

/// Most particle-steps ((N + [`STEP_OVERHEAD`]) × MD steps) one `fmi2DoStep` may take: a step
/// needing more is refused up front, with the largest communication step that fits
/// (docs/fmi.md, "Bounded work"). At N = 2000 that is 3.3e5 MD steps: ≈ 30 s without Coulomb
/// and ≈ 1 h with Ewald Coulomb on one core (docs/md-benchmark.md); such steps log progress.
pub const MAX_PARTICLE_STEPS_PER_DO_STEP: u64 = 1_000_000_000;

/// The fixed cost of one MD step (thread-pool entry, neighbour-list check, Coulomb setup) in
/// monomer-equivalents, so that small systems get a cap in seconds too (N = 4: 1e6 steps).
pub const STEP_OVERHEAD: u64 = 1000;

/// Most MD steps one `fmi2DoStep` may take for `n` monomers.
pub fn max_steps_per_do_step(n: usize) -> u64 {
    (MAX_PARTICLE_STEPS_PER_DO_STEP / (n as u64 + STEP_OVERHEAD)).max(1)
}

/// A model failure if the dynamic state has left the finite numbers (e.g. a force overflow).
fn check_finite(sim: &Simulation) -> Result<(), ModelError> {
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    for (name, v) in [
        ("x", x),
        ("y", y),
        ("z", z),
        ("vx", vx),
        ("vy", vy),
        ("vz", vz),
        ("q", sim.charges()),
    ] {
        if let Some(i) = v.iter().position(|a| !a.is_finite()) {
            return Err(ModelError(format!(
                "the MD state is not finite at step {} ({name} of monomer {i} = {}): \
                 the forces overflowed for these parameters",
                sim.steps_taken(),
                v[i]
            )));
        }
    }
    Ok(())
}

/// Smallest adaptive time step, as a fraction of the automatic step at the start: below it the
/// MD fails with a message instead of crawling (the adaptive step follows the fastest possible
/// contact, which runaway charges or forces make arbitrarily short).
const MIN_ADAPTIVE_STEP_FRACTION: f64 = 1e-3;

/// Seconds between two progress lines of a long `fmi2DoStep`.
const PROGRESS_INTERVAL: Duration = Duration::from_secs(5);

/// Least wall time between two FMI 3.0 intermediate updates of one step after its first chunk
/// (the chunks themselves are 0.05 to 0.1 s; docs/fmi.md, "FMI 3.0").
const INTERMEDIATE_UPDATE_INTERVAL: Duration = Duration::from_millis(100);

/// The default experiment: to t* = 100 with the default scales (100 · d0/v_ref), 100 steps of
/// t* = 1, written as decimals (0.478/100 would print as 0.0047799999999999995).
const DEFAULT_STOP: f64 = 0.478;
const DEFAULT_STEP: f64 = 0.00478;

pub static DESCRIPTION: ModelDescription = ModelDescription {
    model_name: "ChargedGasMD",
    author: common::AUTHOR,
    copyright: common::COPYRIGHT,
    license: common::LICENSE,
    model_identifier: "ChargedGasMD",
    guid: "{81bcadf2-dff4-4388-8ced-c037e69715bc}",
    description: "3-D molecular dynamics of a charged, aggregating granular gas \
                  (Singh & Mazza): Hertz contacts, collisional charging, particle-mesh Coulomb, \
                  cluster analysis",
    version: env!("CARGO_PKG_VERSION"),
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: DEFAULT_STOP,
        tolerance: None,
        step_size: DEFAULT_STEP,
    },
    units: &common::UNITS_WITH_COUPLING,
    enum_types: &[
        &COULOMB_SOLVER_TYPE,
        &AGGREGATE_RULE_TYPE,
        &FRACTAL_FIT_TYPE,
    ],
    variables: &VARIABLES,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    model_exchange: false,
    // Long steps: intermediate updates after each chunk of MD steps, early return on request.
    intermediate_update: true,
};

/// The model's text for documentation/index.html ([`ModelDescription::to_html`]); only the
/// packager uses it, so the FMU binary does not carry it.
pub const DOCUMENTATION: &str = "\
<h2>Model</h2>\
<p>N monomers (diameter d0, mass m0) in a periodic cube at filling fraction phi, with \
viscoelastic Hertz contacts (E, D), charge exchange dq = C_dq |v.n|^eta once per collision, and \
periodic Coulomb forces of strength K (particle-mesh or plain Ewald, coulomb_solver, to \
coulomb_accuracy in K q_rms^2/d0^2; none at K = 0). \
The start is random and non-overlapping, Maxwellian at T0_star, neutral. Same parameters and \
seed give the same numbers whatever the thread count.</p>\
<h2>Outputs</h2>\
<p>At each communication point the snapshot is analysed into aggregates (aggregate_rule = bound, \
the default: monomers within cluster_cutoff whose two-body energy, relative kinetic + Hertz + \
Coulomb, is negative; distance: every pair within cluster_cutoff, the paper's rule; transitively, \
across the periodic boundary): n, d = d0 (N/N_agg)^(1/3) (Eq. 8), \
&lt;dq^2&gt; and T of the aggregates, T with the local advective velocity (averaged over cells of \
edge flow_cell) removed, B = K&lt;dq^2&gt;*/(T* d*), Ma and its noise floor, the largest \
cluster, the number of percolating clusters and the fractal dimension D_f (log R_g regressed on \
log m by default, D_f_fit; defined only over at least min_fit_mass_range in mass, D_f_defined; \
with r^2 and the mass range used); m_star = N/N_agg, the monomers per aggregate (the kinetic FMU's \
m_star). Only the outputs that are read are computed. With dt_star = 0 the time step \
adapts to the fastest possible contact and each communication point is reached exactly; with a \
fixed dt_star the MD advances in whole steps and reaches each point to within half a step. \
mts_interval sets how often the long-range Coulomb force is evaluated.</p>\
<h2>Coupling (docs/coupling.md)</h2>\
<p>Inputs, start 0 = off, settable also in step mode and held over the next step, the kinetic \
FMU's names and units: heating (W/kg, white-noise kicks on every monomer, momentum conserving), \
charge_relaxation (1/s, q_i relaxes exactly as exp(-rate t) about the mean charge), dilution \
(1/s, the box and the positions scale affinely, N fixed) and monomer_source (1/(m3 s), neutral \
monomers at T_source_star inserted without overlap). Besides the contract ranges the MD engine \
bounds each input in reduced units; a value outside is refused naming its SI range at these \
scales. dq2_0_star starts the gas with Gaussian charges. Outputs: monomer_mass_density (kg/m3, \
at the communication point) and, averaged over the last communication interval (0 before the \
first step), aggregation_rate (net aggregates lost per volume and time, the source's monomers \
counted as new aggregates), collision_rate (contacts begun per volume and time) and \
dissipation_rate (W/m3, the energy the contact damping dissipated).</p>";

/// The MD model behind the FMU: the simulation, the analysis engine, and the analysis of the
/// current step once it has been asked for.
pub struct MdFmu {
    sim: Simulation,
    analyzer: Analyzer,
    scales: ReferenceScales,
    /// Reduced time of the FMU's start time (the MD clock counts from 0 there).
    t0_star: f64,
    cache: Option<Analysed>,
    /// The coupling rates over the last communication interval (0 before the first step).
    interval: IntervalRates,
    /// The inputs in force, SI (for messages).
    inputs_si: [f64; 4],
}

/// The coupling rates averaged over the last communication interval [t1, t2], reduced (per
/// d0³ and t_ref; energy in m0 v_ref²), each a difference of two readings of the engine's
/// cumulative totals over ∫V dt (docs/coupling.md, "MD FMU"). All 0 before the first step, and
/// after a step that took no MD step (no interval to average over).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct IntervalRates {
    /// Net aggregates lost per volume and time: (N_agg(t1) + inserted − N_agg(t2))/∫V dt.
    aggregation: f64,
    /// Contacts begun per volume and time: Δcollisions/∫V dt.
    collisions: f64,
    /// Energy dissipated by the contact damping per volume and time.
    dissipation: f64,
}

/// The readings at the start of an interval.
struct IntervalStart {
    time: f64,
    volume: f64,
    aggregates: usize,
    collisions: u64,
    inserted: u64,
    dissipated: f64,
}

/// ∫V dt over an interval of length `dt` from volume `v1` to `v2`, the box changing
/// exponentially in between (a constant dilution over the step: V = v1·e^{r t}), computed from
/// the two volumes so that a tiny rate loses no digits: dt·v1·(e^x − 1)/x, x = ln(v2/v1).
fn volume_time(v1: f64, v2: f64, dt: f64) -> f64 {
    let x = (v2 / v1).ln();
    if x == 0.0 {
        v1 * dt
    } else {
        v1 * dt * x.exp_m1() / x
    }
}

/// The inputs with the engine's range of each (reduced units, `ranges::MD_*`).
const ENGINE_INPUTS: [(CouplingInput, Var, Range); 4] = [
    (CouplingInput::Heating, Var::Heating, ranges::MD_HEATING),
    (
        CouplingInput::ChargeRelaxation,
        Var::ChargeRelaxation,
        ranges::MD_CHARGE_RELAXATION,
    ),
    (CouplingInput::Dilution, Var::Dilution, ranges::MD_DILUTION),
    (
        CouplingInput::MonomerSource,
        Var::MonomerSource,
        ranges::MD_MONOMER_SOURCE,
    ),
];

/// The MD drive in reduced units from the inputs (SI) and T_source_star.
fn drive_of(p: &ParameterValues, s: &ReferenceScales) -> Drive {
    let x = |i: usize| ENGINE_INPUTS[i].0.from_si(s, p.real(ENGINE_INPUTS[i].1));
    Drive {
        heating: x(0),
        charge_relaxation: x(1),
        dilution: x(2),
        monomer_source: x(3),
        source_temperature: p.real(Var::TSourceStar),
    }
}

/// Refuses an input (in the contract's SI range) that the MD engine does not take at these
/// scales, naming the input, its SI value and the engine's range converted to SI.
fn check_engine_inputs(p: &ParameterValues, s: &ReferenceScales) -> Result<(), ModelError> {
    for (input, var, range) in ENGINE_INPUTS {
        let si = p.real(var);
        if !range.contains(input.from_si(s, si)) {
            let v = input.variable();
            let unit = v.unit().unwrap_or("");
            return Err(ModelError(format!(
                "input {} = {} {unit} is invalid for ChargedGasMD at these scales; valid: {} <= \
                 {} <= {} {unit} (the MD engine's {} in reduced units, 1 = {} {unit})",
                v.name,
                num(si),
                num(six_digits(input.to_si(s, range.lo), Round::Up)),
                v.name,
                num(six_digits(input.to_si(s, range.hi), Round::Down)),
                range.describe(),
                num(six_digits(input.to_si(s, 1.0), Round::Nearest)),
            )));
        }
    }
    Ok(())
}

enum Round {
    Up,
    Down,
    Nearest,
}

/// `x` to six significant digits for a message, rounded as asked (a range's ends inwards, so
/// that the printed ends are accepted).
fn six_digits(x: f64, round: Round) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let e = x.abs().log10().floor() as i32 - 5;
    let m = x / 10f64.powi(e);
    let m = match round {
        Round::Up => m.ceil(),
        Round::Down => m.floor(),
        Round::Nearest => m.round(),
    };
    format!("{m}e{e}").parse().unwrap_or(x)
}

/// A refusal of the engine's drive check (`set_drive`, `check_drive_to`) with the input named
/// and its SI value (the engine names the reduced field and value).
fn input_refused(e: MdError, si: &[f64; 4]) -> ModelError {
    match e {
        MdError::Param(e) => match ENGINE_INPUTS
            .iter()
            .position(|r| r.0.variable().name == e.name)
        {
            Some(i) => ModelError(format!(
                "input {} = {} {} is refused: valid: {}",
                e.name,
                num(si[i]),
                ENGINE_INPUTS[i].0.variable().unit().unwrap_or(""),
                e.valid
            )),
            None => ModelError(e.to_string()),
        },
        other => ModelError(other.to_string()),
    }
}

/// The analysis of one MD step and how much of it was computed.
struct Analysed {
    step: u64,
    request: Request,
    observables: Observables,
    /// The size distribution of the same aggregates, once an array output asked for it.
    size_bins: Option<SizeBins>,
}

fn md_params(p: &ParameterValues) -> MdParams {
    let dt = p.real(Var::TimeStep);
    MdParams {
        n_particles: p.integer(Var::N).max(0) as usize,
        phi: p.real(Var::Phi),
        elastic_strength: p.real(Var::E),
        dissipative_strength: p.real(Var::D),
        coulomb_strength: p.real(Var::K),
        charge_exchange: p.real(Var::CDq),
        charge_exchange_exponent: p.real(Var::Eta),
        initial_temperature: p.real(Var::T0Star),
        initial_charge_variance: p.real(Var::Dq20Star),
        seed: p.integer(Var::Seed).max(0) as u64,
        time_step: (dt != 0.0).then_some(dt),
        adaptive_time_step: dt == 0.0,
        mts_interval: p.integer(Var::MtsInterval).max(0) as u32,
        threads: p.integer(Var::Threads).max(0) as usize,
        coulomb_accuracy: p.real(Var::CoulombAccuracy),
        coulomb_solver: match p.integer(Var::CoulombSolver) {
            2 => CoulombMethod::Ewald,
            _ => CoulombMethod::Mesh,
        },
    }
}

fn analysis_params(p: &ParameterValues) -> AnalysisParams {
    AnalysisParams {
        cutoff: p.real(Var::ClusterCutoff),
        aggregate_rule: match p.integer(Var::AggregateRuleParam) {
            2 => AggregateRule::Distance,
            _ => AggregateRule::Bound,
        },
        elastic_strength: p.real(Var::E),
        flow_cell: p.real(Var::FlowCell),
        min_fit_mass: p.integer(Var::MinFitMass).max(0) as usize,
        min_fit_mass_range: p.real(Var::MinFitMassRange),
        coulomb_strength: p.real(Var::K),
        fit_method: match p.integer(Var::FractalFitParam) {
            2 => FitMethod::MassOnRadius,
            3 => FitMethod::ReducedMajorAxis,
            _ => FitMethod::RadiusOnMass,
        },
    }
}

fn scales(p: &ParameterValues) -> Result<ReferenceScales, ModelError> {
    common::scales_of(p, &DESCRIPTION)
}

/// The analysis depth behind T, B and Ma.
const FLOW: Request = Request {
    local_flow: true,
    ..Request::POPULATION
};
/// The analysis depth behind the percolation count.
const GEOMETRY: Request = Request {
    geometry: true,
    ..Request::POPULATION
};
/// The analysis depth behind D_f.
const FRACTAL: Request = Request {
    geometry: true,
    fractal_dimension: true,
    ..Request::POPULATION
};

/// What the analysis must have computed to answer `var` (`None`: no analysis needed).
fn needed(var: Var) -> Option<Request> {
    match var {
        Var::NOut
        | Var::NStar
        | Var::Dq2
        | Var::Dq2Star
        | Var::Diameter
        | Var::DStar
        | Var::MStar
        | Var::NAgg
        | Var::LargestCluster => Some(Request::POPULATION),
        Var::T | Var::TemperatureStar | Var::B | Var::Mach | Var::MachNoiseFloor => Some(FLOW),
        Var::FractalDimension
        | Var::FractalDimensionError
        | Var::FractalClusters
        | Var::FractalRSquared
        | Var::FractalMassMin
        | Var::FractalMassMax
        | Var::FractalDefined => Some(FRACTAL),
        Var::PercolatingClusters | Var::Dq2FiniteStar => Some(GEOMETRY),
        Var::BFinite => Some(union(&FLOW, &GEOMETRY)),
        _ => None,
    }
}

fn covers(have: &Request, need: &Request) -> bool {
    (have.geometry || !need.geometry)
        && (have.local_flow || !need.local_flow)
        && (have.fractal_dimension || !need.fractal_dimension)
        && (have.size_distribution || !need.size_distribution)
}

fn union(a: &Request, b: &Request) -> Request {
    Request {
        geometry: a.geometry || b.geometry,
        local_flow: a.local_flow || b.local_flow,
        fractal_dimension: a.fractal_dimension || b.fractal_dimension,
        size_distribution: a.size_distribution || b.size_distribution,
    }
}

/// Reduced times that agree but for the rounding of the SI ↔ reduced conversion.
fn same_time(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
}

/// The common-contract variable behind `var` (`None` for this FMU's own ones).
fn common_var(var: Var) -> Option<CommonVar> {
    Some(match var {
        Var::QRef => CommonVar::QRef,
        Var::TRef => CommonVar::TRef,
        Var::NOut => CommonVar::N,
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

impl MdFmu {
    /// The MD step index at FMU time `t_end` and the steps from here to it, or why a step
    /// there is refused (not representable, backwards, or more work than one call may take).
    fn steps_to(&self, t_end: f64) -> Result<(u64, u64), ModelError> {
        let dt = self.sim.time_step();
        let elapsed = self.scales.time_from_si(t_end) - self.t0_star;
        let target = (elapsed / dt).round();
        let now = self.sim.steps_taken();
        if !(target.is_finite() && target < u64::MAX as f64) {
            return Err(ModelError(format!(
                "t = {} s is {} MD steps of dt_star = {} from the start: not representable",
                num(t_end),
                num(target),
                num(dt)
            )));
        }
        let target = (target as u64).max(now);
        let steps = target - now;
        let cap = max_steps_per_do_step(self.sim.n_particles());
        if steps > cap {
            let h_max = self.scales.time_to_si(cap as f64 * dt);
            return Err(ModelError(format!(
                "it needs {steps} MD steps of dt_star = {} and one fmi2DoStep may take at most \
                 {cap} (N = {} monomers, (N + {STEP_OVERHEAD}) x steps <= \
                 {MAX_PARTICLE_STEPS_PER_DO_STEP}); \
                 split it into at least {} calls of communicationStepSize <= {} s",
                num(dt),
                self.sim.n_particles(),
                steps.div_ceil(cap),
                num(h_max)
            )));
        }
        Ok((target, steps))
    }

    fn assemble(
        sim: Simulation,
        p: &ParameterValues,
        t0_star: f64,
        interval: IntervalRates,
    ) -> Result<Self, ModelError> {
        let analyzer = Analyzer::new(analysis_params(p))?;
        Ok(Self {
            sim,
            analyzer,
            scales: scales(p)?,
            t0_star,
            cache: None,
            interval,
            inputs_si: ENGINE_INPUTS.map(|r| p.real(r.1)),
        })
    }

    /// The readings the interval rates start from (the cluster count of the current step is
    /// the one the outputs read, computed here if no output asked for it).
    fn interval_start(&mut self) -> Result<IntervalStart, ModelError> {
        let aggregates = self.analysed(Request::POPULATION)?.aggregates;
        let totals = self.sim.drive_totals();
        Ok(IntervalStart {
            time: self.sim.time(),
            volume: self.sim.box_length().powi(3),
            aggregates,
            collisions: self.sim.collisions(),
            inserted: totals.inserted,
            dissipated: totals.dissipated_energy,
        })
    }

    /// The rates over the interval from `start` to now.
    fn interval_rates(&mut self, start: &IntervalStart) -> Result<IntervalRates, ModelError> {
        let dt = self.sim.time() - start.time;
        if dt <= 0.0 {
            return Ok(IntervalRates::default());
        }
        let aggregates = self.analysed(Request::POPULATION)?.aggregates;
        let totals = *self.sim.drive_totals();
        let vt = volume_time(start.volume, self.sim.box_length().powi(3), dt);
        let lost =
            start.aggregates as f64 + (totals.inserted - start.inserted) as f64 - aggregates as f64;
        let rates = IntervalRates {
            aggregation: lost / vt,
            collisions: (self.sim.collisions() - start.collisions) as f64 / vt,
            dissipation: (totals.dissipated_energy - start.dissipated) / vt,
        };
        let finite = [rates.aggregation, rates.collisions, rates.dissipation]
            .iter()
            .all(|x| x.is_finite());
        if !finite {
            return Err(ModelError(format!(
                "the interval rates are not finite ({rates:?} over t* = {} with V = {} d0^3)",
                num(dt),
                num(start.volume)
            )));
        }
        Ok(rates)
    }

    fn t_star(&self) -> f64 {
        self.t0_star + self.sim.time()
    }

    /// The analysis of the current step, computed (or deepened) to cover `need`.
    fn analysed(&mut self, need: Request) -> Result<&Observables, ModelError> {
        let step = self.sim.steps_taken();
        let request = match &self.cache {
            Some(c) if c.step == step && covers(&c.request, &need) => None,
            Some(c) if c.step == step => Some(union(&c.request, &need)),
            _ => Some(need),
        };
        if let Some(request) = request {
            let [x, y, z] = self.sim.positions();
            let [vx, vy, vz] = self.sim.velocities();
            let snapshot = Snapshot {
                x,
                y,
                z,
                vx,
                vy,
                vz,
                q: self.sim.charges(),
                box_len: self.sim.box_length(),
            };
            // A failed analysis leaves the analyzer's per-aggregate buffers empty: no cache
            // may then claim them.
            self.cache = None;
            let observables = self.analyzer.analyze(&snapshot, &request)?;
            self.cache = Some(Analysed {
                step,
                request,
                observables,
                size_bins: None,
            });
        }
        self.cache
            .as_ref()
            .map(|c| &c.observables)
            .ok_or_else(|| ModelError("internal: analysis missing".into()))
    }

    /// The size distribution of the current step's aggregates (the ones N_agg counts) in
    /// `bins` bins, binned once per step and bin count.
    fn size_bins(&mut self, bins: usize) -> Result<&SizeBins, ModelError> {
        self.analysed(Request::POPULATION)?;
        let cache = self
            .cache
            .as_mut()
            .ok_or_else(|| ModelError("internal: analysis missing".into()))?;
        let size_bins = match cache.size_bins.take() {
            Some(b) if b.len() == bins => b,
            _ => SizeBins::logarithmic(&self.analyzer.aggregates(), bins),
        };
        Ok(cache.size_bins.insert(size_bins))
    }

    fn common_outputs(&mut self, need: Request) -> Result<CommonOutputs, ModelError> {
        let t_star = self.t_star();
        let o = self.analysed(need)?;
        Ok(CommonOutputs {
            t_star,
            n_star: o.number_density,
            temperature_star: o.flow.temperature.unwrap_or(0.0),
            dq2_star: o.charge_variance,
            d_star: o.size,
            bjerrum: o.bjerrum.unwrap_or(0.0),
            m_star: o.mean_mass,
            // Requested with geometry (`needed`); without it the full population's values.
            bjerrum_finite: o.finite.map_or(o.bjerrum, |f| f.bjerrum).unwrap_or(0.0),
            dq2_finite_star: o.finite.map_or(o.charge_variance, |f| f.charge_variance),
        })
    }
}

/// A parameter error with the engine's field name replaced by the FMU variable's name.
fn fmu_names(mut e: ParamError) -> ParamError {
    e.name = match e.name {
        "cutoff" => "cluster_cutoff",
        "dt" => "dt_star",
        "dq2_0" => "dq2_0_star",
        other => other,
    };
    e.valid = e
        .valid
        .replace(" cutoff ", " cluster_cutoff ")
        .replace(" dt ", " dt_star ")
        .replace(" dq2_0 ", " dq2_0_star ");
    e
}

/// An FMI Integer from a count (saturating).
fn integer(x: impl TryInto<i32>) -> i32 {
    x.try_into().unwrap_or(i32::MAX)
}

impl Model for MdFmu {
    fn description() -> &'static ModelDescription {
        &DESCRIPTION
    }

    fn validate(p: &ParameterValues) -> Result<(), ModelError> {
        let md = md_params(p);
        for (name, vr, valid) in [
            ("N", Var::N, "N >= 2"),
            ("seed", Var::Seed, "seed >= 0"),
            ("threads", Var::Threads, "1 <= threads <= 1024"),
            ("min_fit_mass", Var::MinFitMass, "min_fit_mass >= 2"),
            ("mts_interval", Var::MtsInterval, "0 <= mts_interval <= 64"),
        ] {
            if p.integer(vr) < 0 {
                return Err(ModelError(format!(
                    "parameter {name} = {} is invalid; valid: {valid}",
                    p.integer(vr)
                )));
            }
        }
        let dt = p.real(Var::TimeStep);
        if dt != 0.0 && dt < MIN_TIME_STEP {
            return Err(ModelError(format!(
                "parameter dt_star = {dt} is invalid; valid: 0 (adaptive) or \
                 {MIN_TIME_STEP:e} <= dt_star"
            )));
        }
        if !(2..=MAX_FMU_PARTICLES).contains(&p.integer(Var::N)) {
            return Err(ModelError(format!(
                "parameter N = {} is invalid; valid: 2 <= N <= {MAX_FMU_PARTICLES}",
                p.integer(Var::N)
            )));
        }
        md.validate().map_err(fmu_names)?;
        analysis_params(p)
            .validate_for_box(md.box_length(), true)
            .map_err(fmu_names)?;
        let s = scales(p)?;
        common::check_coupling(p, &DESCRIPTION)?;
        check_engine_inputs(p, &s)?;
        drive_of(p, &s).validate_md()?;
        Ok(())
    }

    fn new(p: &ParameterValues, start_time: f64) -> Result<Self, ModelError> {
        let s = scales(p)?;
        let mut sim = Simulation::new(&md_params(p))?;
        let si = ENGINE_INPUTS.map(|r| p.real(r.1));
        sim.set_drive(drive_of(p, &s))
            .map_err(|e| input_refused(e, &si))?;
        Self::assemble(sim, p, s.time_from_si(start_time), IntervalRates::default())
    }

    /// The inputs in reduced units replace the drive from the current time on; a refusal
    /// (the engine's: a compression or source while phi > 0.3) keeps the drive in force.
    fn set_inputs(&mut self, p: &ParameterValues) -> Result<(), ModelError> {
        let si = ENGINE_INPUTS.map(|r| p.real(r.1));
        self.sim
            .set_drive(drive_of(p, &self.scales))
            .map_err(|e| input_refused(e, &si))?;
        self.inputs_si = si;
        Ok(())
    }

    /// Also refuses, before any work, a step over which the drive in force would overfill the
    /// box or take it out of its size range (the engine's own check of `advance_to`).
    fn check_step(&self, t_end: f64) -> Result<(), ModelError> {
        self.steps_to(t_end)?;
        let md_time = self.scales.time_from_si(t_end) - self.t0_star;
        self.sim
            .check_drive_to(md_time)
            .map_err(|e| input_refused(e, &self.inputs_si))
    }

    /// Runs the step in chunks of whole outer steps (the engine's observation batches, about
    /// 0.05 to 0.1 s of wall time each; they do not change the trajectory). After each the state
    /// is checked, a progress line logged every 5 s, and the importer is told (FMI 3.0
    /// intermediate update) after the first chunk and then at most every 0.1 s. An early-return
    /// request ends the step at the time it names if that lies ahead (the MD runs on to it:
    /// to the grid point nearest it with a fixed step, exactly with the adaptive one), else right
    /// where the MD stands; either way the step ends as one asked for up to there would, rates
    /// included (docs/fmi.md, "FMI 3.0").
    fn advance_to(&mut self, t_end: f64, control: &mut dyn StepControl) -> Result<f64, ModelError> {
        let (_, steps) = self.steps_to(t_end)?;
        let start = self.interval_start()?;
        let (scales, t0_star) = (self.scales, self.t0_star);
        let (t_from, step_from) = (self.sim.time(), self.sim.steps_taken());
        let cap = max_steps_per_do_step(self.sim.n_particles());
        let min_adaptive_step = MIN_ADAPTIVE_STEP_FRACTION * default_time_step(self.sim.params());
        let begun = Instant::now();
        let mut reported = begun;
        let mut updated: Option<Instant> = None;
        // The FMU time the step ends at: t_end, or the time an early-return request named.
        let mut end = t_end;
        loop {
            let md_end = scales.time_from_si(end) - t0_star;
            let (end_step, _) = self.steps_to(end)?;
            // The FMU time of the engine's state: `end` once it stands where a run to `end`
            // lands, else its own clock (before `end`).
            let fmu_time = |sim: &Simulation| {
                let arrived = if sim.params().adaptive_time_step {
                    sim.time() >= md_end
                } else {
                    sim.steps_taken() >= end_step
                };
                if arrived {
                    end
                } else {
                    scales.time_to_si(t0_star + sim.time()).min(end)
                }
            };
            let mut failure = None;
            // (time granted, intermediate time it was granted at)
            let mut early = None;
            // The engine reports back between batches of whole outer steps: a state that left
            // the finite numbers is caught while the step runs, a long step logs its progress,
            // and the importer hears of it.
            let finished = self
                .sim
                .advance_to_observed(md_end, &mut |sim| {
                    if let Err(e) = check_finite(sim) {
                        failure = Some(e);
                        return false;
                    }
                    // The adaptive step can shrink during the call (strong Coulomb infall): a
                    // step a thousand times below the start's contact resolution is a model
                    // failure, and the cap on the work of one call holds for the steps taken.
                    if sim.params().adaptive_time_step && sim.time_step() < min_adaptive_step {
                        failure = Some(ModelError(format!(
                            "the adaptive time step shrank to dt_star = {} (below {} = 1/{} of \
                             the start's step): the forces are too strong for these parameters",
                            num(sim.time_step()),
                            num(min_adaptive_step),
                            MIN_ADAPTIVE_STEP_FRACTION.recip()
                        )));
                        return false;
                    }
                    let taken = sim.steps_taken() - step_from;
                    if taken > cap {
                        failure = Some(ModelError(format!(
                            "the adaptive time step shrank to dt_star = {} during this step: it \
                             took {taken} MD steps, more than the {cap} one fmi2DoStep may take \
                             (N = {}); the forces are too strong for these parameters",
                            num(sim.time_step()),
                            sim.n_particles()
                        )));
                        return false;
                    }
                    if reported.elapsed() >= PROGRESS_INTERVAL {
                        reported = Instant::now();
                        let done = (sim.time() - t_from) / (md_end - t_from).max(f64::MIN_POSITIVE);
                        let secs = begun.elapsed().as_secs_f64();
                        control.progress(&format!(
                            "fmi2DoStep: MD step {} of about {steps} ({:.1} %), t* = {}, {secs:.0} \
                             s so far, about {:.0} s left",
                            sim.steps_taken() - step_from,
                            100.0 * done,
                            num(sim.time()),
                            secs * (1.0 - done) / done.max(1e-9)
                        ));
                    }
                    if updated.map_or(true, |u| u.elapsed() >= INTERMEDIATE_UPDATE_INTERVAL) {
                        updated = Some(Instant::now());
                        let t = fmu_time(sim);
                        if let Some(stop) = control.intermediate_update(t) {
                            early = Some((stop, t));
                            return false;
                        }
                    }
                    true
                })
                .map_err(|e| ModelError(e.to_string()))?;
            self.cache = None;
            match (failure, early) {
                (Some(e), _) => return Err(e),
                // Ahead: run on to it (the loop again, as a run to there from here).
                (None, Some((stop, t))) if stop > t => end = stop,
                // Here: the engine stands at the time reported.
                (None, Some((stop, _))) => {
                    end = stop;
                    break;
                }
                (None, None) if finished => break,
                (None, None) => return Err(ModelError("the MD run stopped early".into())),
            }
        }
        check_finite(&self.sim)?;
        self.interval = self.interval_rates(&start)?;
        Ok(end)
    }

    fn check_times(&self, start: f64, time: f64) -> Result<(), ModelError> {
        let start_star = self.scales.time_from_si(start);
        if !same_time(start_star, self.t0_star) {
            return Err(ModelError(format!(
                "FMI start time {} s is t* = {} but the MD state started at t* = {}",
                num(start),
                num(start_star),
                num(self.t0_star)
            )));
        }
        // The MD clock stands on its grid of whole steps: within half a step of the FMI time.
        let time_star = self.scales.time_from_si(time);
        let slack = 0.5 * self.sim.time_step() * (1.0 + 1e-9) + 1e-12 * time_star.abs();
        let gap = (time_star - self.t_star()).abs();
        if gap.is_nan() || gap > slack {
            return Err(ModelError(format!(
                "FMI time {} s is t* = {} but the MD state is at t* = {} (step {} of \
                 dt_star = {}); they must agree within half a step",
                num(time),
                num(time_star),
                num(self.t_star()),
                self.sim.steps_taken(),
                num(self.sim.time_step())
            )));
        }
        Ok(())
    }

    fn get_real(&mut self, vr: u32) -> Result<f64, ModelError> {
        let var =
            Var::from_vr(vr).ok_or_else(|| ModelError(format!("unknown value reference {vr}")))?;
        let scales = self.scales;
        match var {
            Var::BoxLength => Ok(scales.length_to_si(self.sim.box_length())),
            Var::TimeStepUsed => Ok(scales.time_to_si(self.sim.time_step())),
            Var::Mach => Ok(self.analysed(FLOW)?.flow.mach.unwrap_or(0.0)),
            Var::MachNoiseFloor => Ok(self.analysed(FLOW)?.flow.mach_noise_floor),
            Var::FractalDimension | Var::FractalDimensionError | Var::FractalRSquared => {
                let o = self.analysed(FRACTAL)?;
                let fit = o.fractal_dimension.as_ref().and_then(|f| f.fit());
                Ok(match (var, fit) {
                    (Var::FractalDimension, Some(f)) => f.dimension,
                    (Var::FractalRSquared, Some(f)) => f.r_squared,
                    (_, Some(f)) => f.standard_error,
                    (_, None) => 0.0,
                })
            }
            Var::TStar => Ok(self.t_star()),
            Var::MonomerMassDensity => Ok(scales
                .mass_density_to_si(self.sim.n_particles() as f64 / self.sim.box_length().powi(3))),
            Var::AggregationRate => Ok(scales.volume_rate_to_si(self.interval.aggregation)),
            Var::CollisionRate => Ok(scales.volume_rate_to_si(self.interval.collisions)),
            Var::DissipationRate => Ok(scales.power_density_to_si(self.interval.dissipation)),
            Var::QRef => Ok(scales.charge()),
            Var::TRef => Ok(scales.time()),
            _ => {
                let need = needed(var)
                    .ok_or_else(|| ModelError(format!("variable #{vr} is not a Real output")))?;
                let common = common_var(var)
                    .ok_or_else(|| ModelError(format!("variable #{vr} is not a Real output")))?;
                Ok(self.common_outputs(need)?.value_of(common, &scales))
            }
        }
    }

    fn get_real_array(&mut self, vr: u32, out: &mut [f64]) -> Result<(), ModelError> {
        let var =
            Var::from_vr(vr).ok_or_else(|| ModelError(format!("unknown value reference {vr}")))?;
        if var == Var::SizeBinLowerMass {
            for (b, o) in out.iter_mut().enumerate() {
                *o = SizeBins::lower_edge(b);
            }
            return Ok(());
        }
        let scales = self.scales;
        let bins = self.size_bins(out.len())?;
        for (b, o) in out.iter_mut().enumerate() {
            *o = match var {
                Var::SizeBinCount => bins.count[b] as f64,
                Var::SizeBinMonomers => bins.monomers[b] as f64,
                Var::SizeBinChargeStar => bins.mean_charge(b),
                Var::SizeBinCharge => scales.charge() * bins.mean_charge(b),
                Var::SizeBinChargeSquaredStar => bins.mean_squared_charge(b),
                Var::SizeBinChargeSquared => {
                    scales.charge_variance_to_si(bins.mean_squared_charge(b))
                }
                _ => {
                    return Err(ModelError(format!(
                        "variable {} is not an array output",
                        VARIABLES[vr as usize].name
                    )))
                }
            };
        }
        Ok(())
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        let var =
            Var::from_vr(vr).ok_or_else(|| ModelError(format!("unknown value reference {vr}")))?;
        match var {
            Var::Collisions => Ok(integer(self.sim.collisions())),
            Var::NAgg
            | Var::LargestCluster
            | Var::FractalClusters
            | Var::FractalMassMin
            | Var::FractalMassMax
            | Var::FractalDefined
            | Var::PercolatingClusters => {
                let o = self.analysed(needed(var).unwrap_or(Request::POPULATION))?;
                let fractal = o.fractal_dimension.as_ref();
                let range = fractal.and_then(|f| f.mass_range());
                Ok(match var {
                    Var::NAgg => integer(o.aggregates),
                    Var::LargestCluster => integer(o.largest_cluster),
                    Var::FractalMassMin => integer(range.map_or(0, |r| r.0)),
                    Var::FractalMassMax => integer(range.map_or(0, |r| r.1)),
                    Var::FractalDefined => i32::from(fractal.and_then(|f| f.fit()).is_some()),
                    Var::PercolatingClusters => integer(o.percolating_clusters.unwrap_or(0)),
                    _ => integer(fractal.and_then(|f| f.fit()).map_or(0, |f| f.clusters_used)),
                })
            }
            _ => Err(ModelError(format!(
                "variable {} is not an Integer output",
                VARIABLES[vr as usize].name
            ))),
        }
    }

    fn save(&self) -> Result<Vec<u8>, ModelError> {
        // A state that left the finite numbers (after a failed step) could never be restored.
        check_finite(&self.sim).map_err(|e| ModelError(format!("nothing to save: {}", e.0)))?;
        bincode::serialize(&(self.t0_star, self.sim.state(), self.interval))
            .map_err(|e| ModelError(format!("the MD state could not be serialized: {e}")))
    }

    fn restore(p: &ParameterValues, bytes: &[u8]) -> Result<Self, ModelError> {
        let (t0_star, state, interval): (f64, MdState, IntervalRates) = bincode::deserialize(bytes)
            .map_err(|e| ModelError(format!("saved MD state unreadable: {e}")))?;
        let params = md_params(p);
        if *state.params() != params {
            return Err(ModelError(
                "the saved MD state belongs to other parameters than the FMU state's".into(),
            ));
        }
        if !t0_star.is_finite() {
            return Err(ModelError(format!(
                "the saved MD start time t* = {t0_star} is not finite"
            )));
        }
        let scales = scales(p)?;
        if *state.drive() != drive_of(p, &scales) {
            return Err(ModelError(format!(
                "the MD state's drive {:?} disagrees with the FMU state's inputs {:?}",
                state.drive(),
                drive_of(p, &scales)
            )));
        }
        let rates = [
            interval.aggregation,
            interval.collisions,
            interval.dissipation,
        ];
        if !rates.iter().all(|x| x.is_finite()) {
            return Err(ModelError(format!(
                "the saved interval rates {interval:?} are not finite"
            )));
        }
        let sim = Simulation::from_state(state)?;
        // A derived value, recomputed and compared: the time step follows from the parameters
        // (the adaptive one lies between zero and its value at the speed floor).
        let dt = params
            .time_step
            .unwrap_or_else(|| default_time_step(&params));
        let dt_ok = if params.adaptive_time_step {
            let largest =
                crate::md::simulation::adaptive_time_step(params.elastic_strength, 0.0, 0.0, 0.0);
            sim.time_step() > 0.0 && sim.time_step() <= largest
        } else {
            sim.time_step() == dt
        };
        if !dt_ok {
            return Err(ModelError(format!(
                "the saved MD time step {} is not the one the parameters give ({})",
                num(sim.time_step()),
                num(dt)
            )));
        }
        Self::assemble(sim, p, t0_star, interval)
    }
}
