//! ChargedGasMD: the 3-D molecular dynamics ([`crate::md`]) with the cluster analysis of its
//! snapshots ([`crate::analysis`]) as an FMU, on the same contract as ChargedGasKinetic
//! (`src/fmus/common.rs`). This file is its variable table and the glue.
//!
//! Work happens only where it is needed: the MD advances in `fmi2DoStep`; the analysis runs when
//! an output that needs it is read, once per communication point, and only as deep as the
//! outputs read so far require (clusters for n, d, ⟨δq²⟩; the local flow for T, B, Ma; the
//! unwrapped geometry and the fit for D_f).

use super::common::{self, CommonOutputs};
use crate::analysis::{AnalysisParams, Analyzer, FitMethod, Observables, Request, Snapshot};
use crate::fmi::EnumType;
use crate::fmi::{
    Bounds, DefaultExperiment, Model, ModelDescription, ModelError, ParameterValues, Variable,
};
use crate::md::coulomb::ABSOLUTE_ACCURACY_RANGE;
use crate::md::params::DEFAULT_COULOMB_ACCURACY;
use crate::md::{CoulombMethod, MdParams, MdState, Simulation};
use crate::params::ParamError;
use crate::units::ReferenceScales;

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
            "",
            Bounds::between(ABSOLUTE_ACCURACY_RANGE.0, ABSOLUTE_ACCURACY_RANGE.1),
            "Target RMS Coulomb force error in units of K q_rms^2/d0^2 (the force between two \
             r.m.s. charges one diameter apart; for unit charges LAMMPS' kspace accuracy)",
        ),
        TimeStep => Variable::real_parameter(
            "dt_star",
            0.0,
            "",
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
            "",
            Bounds::min(0.0),
            "Monomers whose centres are at most this far apart (in d0) share a cluster",
        ),
        FlowCell => Variable::real_parameter(
            "flow_cell",
            10.0,
            "",
            Bounds::min(0.0),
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
        BoxLength => Variable::calculated_real("L", "m", "Box edge L = d0 (N pi/(6 phi))^(1/3)"),
        TimeStepUsed => Variable::calculated_real("dt_used", "s", "MD time step in use"),
        NOut => common::N_OUT,
        T => common::T_OUT,
        Dq2 => common::DQ2_OUT,
        B => common::B_OUT,
        Diameter => common::D_OUT,
        TStar => common::T_STAR_OUT,
        NStar => common::N_STAR_OUT,
        TemperatureStar => common::T_STAR_TEMP_OUT,
        Dq2Star => common::DQ2_STAR_OUT,
        DStar => common::D_STAR_OUT,
        NAgg => Variable::integer_output("N_agg", "Number of aggregates (monomers count)"),
        LargestCluster => Variable::integer_output(
            "largest_cluster",
            "Monomers in the largest aggregate",
        ),
        FractalDimension => Variable::real_output(
            "D_f",
            "",
            "Fractal dimension: slope of log m on log R_g over clusters >= min_fit_mass \
             (0 when fewer than 3 such clusters)",
        ),
        FractalDimensionError => Variable::real_output(
            "D_f_error",
            "",
            "Standard error of D_f (0 when D_f is undefined)",
        ),
        FractalClusters => Variable::integer_output(
            "D_f_clusters",
            "Clusters used in the D_f fit (0: D_f undefined)",
        ),
        Mach => Variable::real_output(
            "Ma",
            "",
            "Mach number of the local advective flow <V^2>^(1/2)/v_T",
        ),
        Collisions => Variable::integer_output(
            "collisions",
            "Contacts begun so far (each exchanges charge once); saturates at 2^31-1",
        ),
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
    }
}

/// Most monomers one FMU instance accepts (memory: ~0.5 kB per monomer with its neighbour list
/// and analysis buffers; an allocation failure would abort the host, so the bound is explicit).
pub const MAX_FMU_PARTICLES: i32 = 2_000_000;

/// Smallest explicit time step (a smaller one would make one communication step endless).
const MIN_TIME_STEP: f64 = 1e-6;

/// Stop time of the default experiment: t* = 100 with the default scales (100 · d0/v_ref).
const DEFAULT_STOP: f64 = 0.478;

pub static DESCRIPTION: ModelDescription = ModelDescription {
    model_name: "ChargedGasMD",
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
        step_size: DEFAULT_STOP / 100.0,
    },
    units: common::UNITS,
    enum_types: &[&COULOMB_SOLVER_TYPE],
    variables: &VARIABLES,
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
    documentation: DOCUMENTATION,
};

const DOCUMENTATION: &str = "\
<h2>Model</h2>\
<p>N monomers (diameter d0, mass m0) in a periodic cube at filling fraction phi, with \
viscoelastic Hertz contacts (E, D), charge exchange dq = C_dq |v.n|^eta once per collision, and \
periodic Coulomb forces of strength K (particle-mesh or plain Ewald, coulomb_solver, to \
coulomb_accuracy in K q_rms^2/d0^2; none at K = 0). \
The start is random and non-overlapping, Maxwellian at T0_star, neutral. Same parameters and \
seed give the same numbers whatever the thread count.</p>\
<h2>Outputs</h2>\
<p>At each communication point the snapshot is analysed into aggregates (monomers closer than \
cluster_cutoff, transitively, across the periodic boundary): n, d = d0 (N/N_agg)^(1/3) (Eq. 8), \
&lt;dq^2&gt; and T of the aggregates, T with the local advective velocity (averaged over cells of \
edge flow_cell) removed, B = K&lt;dq^2&gt;*/(T* d*), Ma, the largest cluster and the fractal \
dimension D_f. Only the outputs that are read are computed. With dt_star = 0 the time step \
adapts to the fastest possible contact and each communication point is reached exactly; with a \
fixed dt_star the MD advances in whole steps and reaches each point to within half a step. \
mts_interval sets how often the long-range Coulomb force is evaluated.</p>";

/// The MD model behind the FMU: the simulation, the analysis engine, and the analysis of the
/// current step once it has been asked for.
pub struct MdFmu {
    sim: Simulation,
    analyzer: Analyzer,
    scales: ReferenceScales,
    /// Reduced time of the FMU's start time (the MD clock counts from 0 there).
    t0_star: f64,
    cache: Option<Analysed>,
}

/// The analysis of one MD step and how much of it was computed.
struct Analysed {
    step: u64,
    request: Request,
    observables: Observables,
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
        flow_cell: p.real(Var::FlowCell),
        min_fit_mass: p.integer(Var::MinFitMass).max(0) as usize,
        coulomb_strength: p.real(Var::K),
        fit_method: FitMethod::MassOnRadius,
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
        | Var::NAgg
        | Var::LargestCluster => Some(Request::POPULATION),
        Var::T | Var::TemperatureStar | Var::B | Var::Mach => Some(FLOW),
        Var::FractalDimension | Var::FractalDimensionError | Var::FractalClusters => Some(FRACTAL),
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

impl MdFmu {
    fn assemble(sim: Simulation, p: &ParameterValues, t0_star: f64) -> Result<Self, ModelError> {
        let analyzer = Analyzer::new(analysis_params(p))?;
        Ok(Self {
            sim,
            analyzer,
            scales: scales(p)?,
            t0_star,
            cache: None,
        })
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
            let observables = self.analyzer.analyze(&snapshot, &request)?;
            self.cache = Some(Analysed {
                step,
                request,
                observables,
            });
        }
        self.cache
            .as_ref()
            .map(|c| &c.observables)
            .ok_or_else(|| ModelError("internal: analysis missing".into()))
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
        })
    }
}

/// A parameter error with the engine's field name replaced by the FMU variable's name.
fn fmu_names(mut e: ParamError) -> ParamError {
    e.name = match e.name {
        "cutoff" => "cluster_cutoff",
        "dt" => "dt_star",
        other => other,
    };
    e.valid = e
        .valid
        .replace(" cutoff ", " cluster_cutoff ")
        .replace(" dt ", " dt_star ");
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
        scales(p)?;
        Ok(())
    }

    fn new(p: &ParameterValues, start_time: f64) -> Result<Self, ModelError> {
        let sim = Simulation::new(&md_params(p))?;
        Self::assemble(sim, p, scales(p)?.time_from_si(start_time))
    }

    fn advance_to(&mut self, t_end: f64) -> Result<(), ModelError> {
        let elapsed = self.scales.time_from_si(t_end) - self.t0_star;
        self.sim.advance_to(elapsed)?;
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
            Var::FractalDimension | Var::FractalDimensionError => {
                let o = self.analysed(FRACTAL)?;
                let fit = o.fractal_dimension.as_ref().and_then(|f| f.fit());
                Ok(match (var, fit) {
                    (Var::FractalDimension, Some(f)) => f.dimension,
                    (_, Some(f)) => f.standard_error,
                    (_, None) => 0.0,
                })
            }
            Var::TStar => Ok(self.t_star()),
            Var::QRef => Ok(scales.charge()),
            Var::TRef => Ok(scales.time()),
            _ => {
                let need = needed(var)
                    .ok_or_else(|| ModelError(format!("variable #{vr} is not a Real output")))?;
                self.common_outputs(need)?
                    .value_of(&VARIABLES[vr as usize], &scales)
                    .ok_or_else(|| ModelError(format!("variable #{vr} is not a Real output")))
            }
        }
    }

    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelError> {
        let var =
            Var::from_vr(vr).ok_or_else(|| ModelError(format!("unknown value reference {vr}")))?;
        match var {
            Var::Collisions => Ok(integer(self.sim.collisions())),
            Var::NAgg | Var::LargestCluster | Var::FractalClusters => {
                let o = self.analysed(needed(var).unwrap_or(Request::POPULATION))?;
                Ok(match var {
                    Var::NAgg => integer(o.aggregates),
                    Var::LargestCluster => integer(o.largest_cluster),
                    _ => integer(
                        o.fractal_dimension
                            .as_ref()
                            .and_then(|f| f.fit())
                            .map_or(0, |f| f.clusters_used),
                    ),
                })
            }
            _ => Err(ModelError(format!(
                "variable {} is not an Integer output",
                VARIABLES[vr as usize].name
            ))),
        }
    }

    fn save(&self) -> Result<Vec<u8>, ModelError> {
        bincode::serialize(&(self.t0_star, self.sim.state()))
            .map_err(|e| ModelError(format!("the MD state could not be serialized: {e}")))
    }

    fn restore(p: &ParameterValues, bytes: &[u8]) -> Result<Self, ModelError> {
        let (t0_star, state): (f64, MdState) = bincode::deserialize(bytes)
            .map_err(|e| ModelError(format!("saved MD state unreadable: {e}")))?;
        if *state.params() != md_params(p) {
            return Err(ModelError(
                "the saved MD state belongs to other parameters than the FMU state's".into(),
            ));
        }
        Self::assemble(Simulation::from_state(state)?, p, t0_star)
    }
}
