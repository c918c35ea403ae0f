//! The simulation object: state, integrator, force evaluation, run API.
//!
//! Integrator (docs/md-integrator.md): velocity Verlet with a predicted velocity for the
//! velocity-dependent damping. One step of size h:
//! 1. v ← v + (h/2) a(t); x ← x + h v (wrapped);
//! 2. predicted v̂(t+h) = v + (h/2) a(t);
//! 3. a(t+h) = contacts(x(t+h), v̂) + Coulomb(x(t+h), q); charge exchange at contact onsets;
//! 4. v ← v + (h/2) a(t+h).
//!
//! For velocity-independent forces this is exactly velocity Verlet (symplectic, time-reversible);
//! with damping v̂ is off by O(h²), which keeps the scheme second order.
//!
//! Multiple time stepping (docs/md-mts.md, `MdParams::mts_interval`): an outer step of j inner
//! steps kicks v += (j h/2)·a_long, runs j steps of the scheme above with the fast forces
//! (contacts + short-range Coulomb), recomputes a_long at the new positions and kicks again
//! (impulse r-RESPA, Tuckerman, Berne & Martyna 1992). Every call (`run_steps`, `advance_to`)
//! ends on a whole outer step, so a returned state is always synchronised.
//!
//! Adaptive step (docs/md-adaptive-step.md, `MdParams::adaptive_time_step`): h is set at outer
//! step starts from the fastest possible contact ([`adaptive_time_step`]).
//!
//! Drive (docs/md-coupling-drive.md, [`Simulation::set_drive`]): per inner step, after the drift
//! the box and the positions are scaled by e^{r h/3} (dilution) and the charges relaxed, after the
//! last half kick the peculiar velocities are scaled by e^{−r h/3} and the heating kick added;
//! the source inserts its monomers at outer-step ends.

use super::contact::{collapsing, elastic_energy, normal_force, ChargeExchange, MAX_OVERLAP};
use super::coulomb::{
    Accelerations, ChargeSet, CoulombError, CoulombSolver, LongRangeRate, Workload,
};
use super::drive::{self, Drive, DriveTotals, COULOMB_REBUILD_TOLERANCE, DRIVE_PHI_MAX};
use super::neighbours::{VerletList, CHUNK, DEFAULT_SKIN};
use super::params::{CoulombMethod, MdError, MdParams};
use super::start;
use crate::geometry::{min_image, wrap, wrap_near};
use crate::params::ParamError;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// What a Coulomb solver is built for.
#[derive(Clone, Debug, PartialEq)]
pub struct CoulombSetup {
    pub box_length: f64,
    pub n_particles: usize,
    /// Target absolute RMS force error (K·q_rms²/d0²).
    pub accuracy: f64,
    pub method: CoulombMethod,
    /// What the parameters are chosen for (the uniform gas, long range every step, until the
    /// engine has measured the configuration: [`TUNE_INTERVAL`]).
    pub workload: Workload,
}

/// Builds the Coulomb solver of a simulation (called again on clone and restore).
pub type CoulombFactory =
    Arc<dyn Fn(&CoulombSetup) -> Result<Box<dyn CoulombSolver>, String> + Send + Sync>;

/// The production Coulomb solver for `K > 0`, as `method` says: particle-mesh Ewald
/// ([`super::coulomb::Pme`]) or plain Ewald ([`super::coulomb::Ewald`]), with parameters
/// chosen for the requested absolute RMS force error.
pub fn default_coulomb_factory() -> CoulombFactory {
    Arc::new(|setup: &CoulombSetup| {
        let (l, n, accuracy) = (setup.box_length, setup.n_particles, setup.accuracy);
        let solver = match setup.method {
            CoulombMethod::Mesh => {
                super::coulomb::Pme::for_workload(l, n, accuracy, &setup.workload)
                    .map(|s| Box::new(s) as Box<dyn CoulombSolver>)
            }
            CoulombMethod::Ewald => super::coulomb::Ewald::new(l, n, accuracy)
                .map(|s| Box::new(s) as Box<dyn CoulombSolver>),
        };
        // The solvers name their accuracy argument; the simulation's parameter is coulomb_accuracy.
        solver.map_err(|e| match e.name {
            "rms_force_error" => CoulombError {
                name: "coulomb_accuracy",
                ..e
            }
            .to_string(),
            _ => e.to_string(),
        })
    })
}

/// Elastic Hertz contact duration at normal approach speed `v` for two unit masses
/// (m_eff = 1/2): τ = 2 I ξ_max / v with ξ_max = (5 m_eff v²/(4E))^{2/5} and
/// I = ∫₀¹ dx/√(1 − x^{5/2}) = (2/5) B(2/5, 1/2) = 1.471 63…
pub fn hertz_contact_duration(elastic_strength: f64, v: f64) -> f64 {
    const HALF_INTEGRAL: f64 = 1.471_636_098_8;
    let xi_max = (5.0 * 0.5 * v * v / (4.0 * elastic_strength)).powf(0.4);
    2.0 * HALF_INTEGRAL * xi_max / v
}

/// Fewest particle chunks ([`CHUNK`]) per parallel task of the per-particle passes (drift,
/// kick, contacts): a pass over fewer than twice this many runs on the calling thread, where
/// handing work to the other threads would cost more than the work (N = 5000 on 2 threads:
/// 0.09 ms per contacts-only step split, 0.06 serial). Results do not depend on it (each chunk
/// is computed alone and combined in chunk order).
const MIN_CHUNKS_PER_TASK: usize = 8;

/// Steps per contact in the default time step.
pub const STEPS_PER_CONTACT: f64 = 50.0;

/// Default time step: 1/50 of the elastic Hertz contact duration at the initial RMS speed
/// √(3 T0) (contacts only lengthen as the gas cools, τ ∝ v^{-1/5}). 0.00513 at the defaults.
pub fn default_time_step(params: &MdParams) -> f64 {
    let v_rms = (3.0 * params.initial_temperature).sqrt();
    hertz_contact_duration(params.elastic_strength, v_rms) / STEPS_PER_CONTACT
}

/// Inner steps per contact of the fastest possible contact in the adaptive step
/// (docs/md-adaptive-step.md).
pub const TAIL_STEPS_PER_CONTACT: f64 = 40.0;

/// Largest relative growth of the adaptive step at one change.
pub const STEP_GROWTH: f64 = 1.1;

/// Steps between two growths of the adaptive step (shrinking happens at any outer-step start).
pub const STEP_GROWTH_INTERVAL: u64 = 16;

/// Smallest speed the adaptive step is computed for (a gas at rest would otherwise get an
/// unbounded step; τ_H(1e-3)/40 = 0.025).
const SPEED_FLOOR: f64 = 1e-3;

/// Upper bound of the approach speed at contact of any pair (docs/md-adaptive-step.md):
/// two particles approach at most at 2·v_max, and falling from afar onto contact the Coulomb
/// attraction of opposite charges adds at most 2·K|q_i q_j|/m_eff = 4K q_max² to the squared
/// relative speed (unit masses, m_eff = ½, contact at r = 1): v_c = √((2 v_max)² + 4 K q_max²).
pub fn contact_speed_bound(v_max: f64, coulomb_strength: f64, q_max: f64) -> f64 {
    ((2.0 * v_max).powi(2) + 4.0 * coulomb_strength * q_max * q_max).sqrt()
}

/// The adaptive step's target: [`TAIL_STEPS_PER_CONTACT`] steps in the elastic Hertz contact
/// at the bound [`contact_speed_bound`] (τ_H ∝ v^{-1/5}: the step grows as the gas cools).
pub fn adaptive_time_step(
    elastic_strength: f64,
    coulomb_strength: f64,
    v_max: f64,
    q_max: f64,
) -> f64 {
    let v = contact_speed_bound(v_max, coulomb_strength, q_max).max(SPEED_FLOOR);
    hertz_contact_duration(elastic_strength, v) / TAIL_STEPS_PER_CONTACT
}

/// Largest displacement per outer step, as a fraction of the long-range length
/// ([`CoulombSolver::long_range_length`]), in the automatic MTS interval (docs/md-mts.md).
pub const MTS_DISPLACEMENT: f64 = 0.025;

/// Largest automatic MTS interval: keeps the outer step (16 h ≈ 0.08 at the default h) well
/// below the shortest contact (≈ 0.19 at the start), away from impulse-MTS resonances with
/// contacts that persist inside aggregates (docs/md-mts.md).
pub const MAX_AUTO_MTS_INTERVAL: u32 = 16;

/// The rate of the automatic MTS interval: the fastest particle (speed `v_max`, step `h`) moves
/// at most [`MTS_DISPLACEMENT`]·ℓ_long per outer step, at most [`MAX_AUTO_MTS_INTERVAL`] steps.
pub fn auto_mts_rate(v_max: f64, h: f64) -> LongRangeRate {
    LongRangeRate {
        fraction: MTS_DISPLACEMENT,
        displacement_per_step: v_max * h,
        max_interval: MAX_AUTO_MTS_INTERVAL,
    }
}

/// The automatic MTS interval: the largest k with k·h·v_max ≤ [`MTS_DISPLACEMENT`]·ℓ_long (the
/// fastest particle moves at most that fraction of the length over which the long-range force
/// varies), in 1 ..= [`MAX_AUTO_MTS_INTERVAL`]; 1 when the solver names no length.
pub fn auto_mts_interval(long_range_length: Option<f64>, v_max: f64, h: f64) -> u32 {
    auto_mts_rate(v_max, h).interval(long_range_length)
}

/// Steps between two re-tunings of the Coulomb solver to the measured workload
/// ([`Workload`], docs/md-coulomb-mesh.md).
pub const TUNE_INTERVAL: u64 = 2000;

/// A re-tuned solver replaces the current one only when its modelled cost is below this
/// fraction of the current one's (each swap changes the force field within the error target,
/// so swaps should be rare and worth it).
pub const TUNE_GAIN: f64 = 0.9;

/// Particle data handed to [`Simulation::with_particles`], structure of arrays.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    pub pos: [Vec<f64>; 3],
    pub vel: [Vec<f64>; 3],
    pub q: Vec<f64>,
}

/// Everything needed to continue a run bit for bit (serde; the thread pool, neighbour list and
/// Coulomb solver are rebuilt from it). Obtain it with [`Simulation::state`], restore it with
/// [`Simulation::from_state`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MdState {
    params: MdParams,
    time_step: f64,
    step: u64,
    pos: [Vec<f64>; 3],
    vel: [Vec<f64>; 3],
    acc: [Vec<f64>; 3],
    q: Vec<f64>,
    /// Pairs in contact after the last force evaluation, i < j, as sorted keys `i << 32 | j`
    /// ([`contact_key`]). Contacts are rare at gas densities, so a sparse sorted
    /// list beats per-particle offsets.
    contacts: Vec<u64>,
    collisions: u64,
    contact_energy: f64,
    /// Coulomb energy: the total without MTS, the short-range part with it.
    coulomb_energy: f64,
    /// Time since the start: accumulated with the adaptive step; with a fixed step the time is
    /// `step · time_step` and this field is not used.
    #[serde(default)]
    time: f64,
    /// With MTS: the long-range accelerations at the current positions (empty otherwise).
    #[serde(default)]
    acc_slow: [Vec<f64>; 3],
    /// With MTS: the long-range Coulomb energy at the current positions (0 otherwise).
    #[serde(default)]
    long_range_energy: f64,
    /// Step count at the last change of the adaptive step.
    #[serde(default)]
    last_step_change: u64,
    /// The MTS interval planned for the last outer step (1 without MTS).
    #[serde(default)]
    mts_interval: u32,
    /// The measured workload the Coulomb solver's parameters were last chosen for (`None`:
    /// the uniform gas, long range every step).
    #[serde(default)]
    coulomb_workload: Option<Workload>,
    /// Step at which the workload is next measured.
    #[serde(default)]
    next_tune_step: u64,
    /// The drive's rates (docs/md-coupling-drive.md).
    drive: Drive,
    /// Cumulative totals of the dissipation and the drive.
    totals: DriveTotals,
    /// Box edge now (the start's `params.box_length()` until a dilution changes it); N is the
    /// length of the particle arrays (`params.n_particles` until the source adds monomers).
    box_length: f64,
    /// Box edge and N the Coulomb solver was built for (it runs on the rescaled box in between).
    coulomb_box: f64,
    coulomb_n: usize,
    /// Fractional accumulator of the source: monomers owed, S·V·dt summed, less those inserted.
    source_pending: f64,
    /// Damping power Σ D ξ^{1/2} ξ̇² at the last force evaluation (trapezoidal accumulation).
    dissipation_power: f64,
}

impl MdState {
    pub fn params(&self) -> &MdParams {
        &self.params
    }

    /// The drive in force ([`Simulation::set_drive`]).
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// The same state run on `threads` threads (results do not depend on the count; the
    /// count is checked when the state is restored).
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.params.threads = threads;
        self
    }
}

/// A running MD simulation with its own thread pool.
pub struct Simulation {
    state: MdState,
    /// Box edge the neighbour list was last built in (its reference positions are in it).
    list_box: f64,
    list: VerletList,
    /// Shared only so a whole run can execute inside it (one `install` per call, not per pass).
    pool: Arc<rayon::ThreadPool>,
    coulomb: Option<Box<dyn CoulombSolver>>,
    factory: CoulombFactory,
    /// Whether any charge is non-zero (Coulomb is skipped entirely otherwise).
    charged: bool,
    /// Multiple time stepping on: a Coulomb solver and `mts_interval != 1`.
    split: bool,
    /// Predicted velocities v̂(t+h) and per-step charge gains (scratch).
    vel_pred: [Vec<f64>; 3],
    dq: Vec<f64>,
    /// The first contact found deeper than [`MAX_OVERLAP`] or collapsing
    /// ([`super::contact::collapsing`]) since the last advance checked (the advance then stops
    /// with [`MdError::Overlap`]).
    overlap: Option<OverlapFault>,
    /// Rescaled positions and Coulomb accelerations while the box differs from the solver's.
    scaled: ScaledCoulomb,
}

/// A contact deeper than [`MAX_OVERLAP`] or collapsing: where the model stopped holding.
#[derive(Clone, Copy, Debug, PartialEq)]
struct OverlapFault {
    xi: f64,
    i: usize,
    j: usize,
    q_i: f64,
    q_j: f64,
    step: u64,
}

/// Scratch of [`add_coulomb`] on a rescaled box.
#[derive(Default)]
struct ScaledCoulomb {
    pos: [Vec<f64>; 3],
    acc: [Vec<f64>; 3],
}

/// Which part of the Coulomb force [`add_coulomb`] adds.
#[derive(Clone, Copy, PartialEq)]
enum CoulombPart {
    All,
    Short,
    Long,
}

/// Adds `part` of the Coulomb force with prefactor `k` to `acc` and returns its energy, for
/// particles in a box of edge `l` with a solver built for the edge `built`
/// (docs/md-coupling-drive.md, "Coulomb solver"). Coulomb is homogeneous: in the box scaled by
/// λ = built/l the same charges at λ·x feel λ^{-2}·F and have energy λ^{-1}·E, so the solver runs
/// on the scaled positions and its result is scaled back, exactly. With l = built the solver
/// runs directly (the trajectory without dilution is unchanged).
#[allow(clippy::too_many_arguments)]
fn add_coulomb(
    solver: &mut dyn CoulombSolver,
    part: CoulombPart,
    pos: [&[f64]; 3],
    q: &[f64],
    l: f64,
    built: f64,
    k: f64,
    acc: Accelerations<'_>,
    scratch: &mut ScaledCoulomb,
    pool: &rayon::ThreadPool,
) -> f64 {
    let call =
        |solver: &mut dyn CoulombSolver, charges: ChargeSet<'_>, acc: Accelerations<'_>| match part
        {
            CoulombPart::All => solver.add_accelerations(charges, k, acc, pool),
            CoulombPart::Short => solver.add_short_range(charges, k, acc, pool),
            CoulombPart::Long => solver.add_long_range(charges, k, acc, pool),
        };
    if l == built {
        let charges = ChargeSet {
            x: pos[0],
            y: pos[1],
            z: pos[2],
            q,
        };
        return call(solver, charges, acc);
    }
    let lambda = built / l;
    let n = q.len();
    for ((sp, sa), x) in scratch.pos.iter_mut().zip(&mut scratch.acc).zip(pos) {
        sp.clear();
        sp.extend(x.iter().map(|x| wrap_near(x * lambda, built)));
        sa.clear();
        sa.resize(n, 0.0);
    }
    let charges = ChargeSet {
        x: &scratch.pos[0],
        y: &scratch.pos[1],
        z: &scratch.pos[2],
        q,
    };
    let [ax, ay, az] = &mut scratch.acc;
    let energy = call(solver, charges, Accelerations { ax, ay, az });
    let l2 = lambda * lambda;
    for (a, s) in [&mut *acc.ax, &mut *acc.ay, &mut *acc.az]
        .into_iter()
        .zip(&scratch.acc)
    {
        a.iter_mut().zip(s).for_each(|(a, s)| *a += l2 * s);
    }
    lambda * energy
}

impl std::fmt::Debug for Simulation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Simulation")
            .field("params", &self.state.params)
            .field("time", &self.time())
            .field("coulomb", &self.coulomb)
            .finish_non_exhaustive()
    }
}

fn bad_state(what: String) -> MdError {
    MdError::State { what }
}

fn check_lengths(n: usize, named: &[(&str, usize)]) -> Result<(), MdError> {
    for &(name, len) in named {
        if len != n {
            return Err(bad_state(format!("{name} has {len} entries, N = {n}")));
        }
    }
    Ok(())
}

fn check_finite(named: &[(&str, &[f64])]) -> Result<(), MdError> {
    for &(name, v) in named {
        if let Some(i) = v.iter().position(|x| !x.is_finite()) {
            return Err(bad_state(format!("{name}[{i}] = {} is not finite", v[i])));
        }
    }
    Ok(())
}

impl Simulation {
    /// The design note's start state: random non-overlapping positions, Maxwellian velocities
    /// with ⟨v²⟩ = 3 T0 and zero momentum, all charges zero, or with
    /// `initial_charge_variance` > 0 Gaussian charges of that variance and zero total
    /// ([`drive::gaussian_charges`], docs/md-coupling-drive.md).
    pub fn new(params: &MdParams) -> Result<Self, MdError> {
        Self::new_with_coulomb(params, default_coulomb_factory())
    }

    /// As [`Simulation::new`] with another Coulomb solver.
    pub fn new_with_coulomb(params: &MdParams, factory: CoulombFactory) -> Result<Self, MdError> {
        params.validate()?;
        let (n, l) = (params.n_particles, params.box_length());
        let (x, y, z) = start::positions(n, params.phi, l, params.seed)?;
        let (vx, vy, vz) = start::velocities(n, params.initial_temperature, params.seed);
        let particles = Particles {
            pos: [x, y, z],
            vel: [vx, vy, vz],
            q: drive::gaussian_charges(n, params.initial_charge_variance, params.seed),
        };
        Self::with_particles_and_coulomb(params, particles, factory)
    }

    /// A simulation from given particles (positions are wrapped into the box). Pairs that
    /// overlap already count as collisions in progress: no charge exchange for them.
    pub fn with_particles(params: &MdParams, particles: Particles) -> Result<Self, MdError> {
        Self::with_particles_and_coulomb(params, particles, default_coulomb_factory())
    }

    /// As [`Simulation::with_particles`] with another Coulomb solver.
    pub fn with_particles_and_coulomb(
        params: &MdParams,
        particles: Particles,
        factory: CoulombFactory,
    ) -> Result<Self, MdError> {
        params.validate()?;
        let n = params.n_particles;
        let Particles { mut pos, vel, q } = particles;
        let names = ["x", "y", "z"];
        let vnames = ["vx", "vy", "vz"];
        let mut lens: Vec<(&str, usize)> = Vec::new();
        for c in 0..3 {
            lens.push((names[c], pos[c].len()));
            lens.push((vnames[c], vel[c].len()));
        }
        lens.push(("q", q.len()));
        check_lengths(n, &lens)?;
        let mut fin: Vec<(&str, &[f64])> = Vec::new();
        for c in 0..3 {
            fin.push((names[c], &pos[c]));
            fin.push((vnames[c], &vel[c]));
        }
        fin.push(("q", &q));
        check_finite(&fin)?;
        let l = params.box_length();
        let dt = match params.time_step {
            Some(dt) => dt,
            None if params.adaptive_time_step => adaptive_time_step(
                params.elastic_strength,
                params.coulomb_strength,
                max_speed_serial(&vel),
                q.iter().fold(0.0f64, |m, q| m.max(q.abs())),
            ),
            None => default_time_step(params),
        };
        let fastest = vel.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        if fastest * dt >= 0.5 * l {
            return Err(bad_state(format!(
                "speed {fastest} covers half the box edge {l} in one time step {dt}"
            )));
        }
        for p in &mut pos {
            p.iter_mut().for_each(|x| *x = wrap(*x, l));
        }
        let state = MdState {
            params: *params,
            time_step: dt,
            step: 0,
            pos,
            vel,
            acc: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            q,
            contacts: Vec::new(),
            collisions: 0,
            contact_energy: 0.0,
            coulomb_energy: 0.0,
            time: 0.0,
            // Filled by `evaluate_slow` below when MTS is on.
            acc_slow: if params.coulomb_strength > 0.0 && params.mts_interval != 1 {
                [vec![0.0; n], vec![0.0; n], vec![0.0; n]]
            } else {
                Default::default()
            },
            long_range_energy: 0.0,
            last_step_change: 0,
            mts_interval: 1,
            coulomb_workload: None,
            next_tune_step: 0,
            drive: Drive::default(),
            totals: DriveTotals::default(),
            box_length: l,
            coulomb_box: l,
            coulomb_n: n,
            source_pending: 0.0,
            dissipation_power: 0.0,
        };
        let mut sim = Self::assemble(state, factory)?;
        // Forces at t = 0; present overlaps become the contact bookkeeping without exchange.
        let vel_now = sim.state.vel.clone();
        sim.evaluate_forces(&vel_now, false);
        sim.evaluate_slow();
        Ok(sim)
    }

    /// Restores a saved state (with the default Coulomb solver).
    pub fn from_state(state: MdState) -> Result<Self, MdError> {
        Self::from_state_with_coulomb(state, default_coulomb_factory())
    }

    /// Restores a saved state with another Coulomb solver.
    pub fn from_state_with_coulomb(
        state: MdState,
        factory: CoulombFactory,
    ) -> Result<Self, MdError> {
        state.params.validate()?;
        state.drive.validate_md()?;
        let n = state.pos[0].len();
        if !(2..=super::params::MAX_PARTICLES).contains(&n) {
            return Err(bad_state(format!("N = {n} particles")));
        }
        let l = state.box_length;
        let (lo, hi) = (super::params::MIN_BOX_LENGTH, super::params::MAX_BOX_LENGTH);
        if !(l > lo && l <= hi) {
            return Err(bad_state(format!("box edge {l} is not in ({lo}, {hi}]")));
        }
        let phi = drive::filling_fraction(n, l);
        if !crate::params::ranges::PHI.contains(phi) {
            return Err(bad_state(format!(
                "filling fraction {phi} (N = {n}, L = {l}) is outside {}",
                crate::params::ranges::PHI.describe()
            )));
        }
        if !(state.coulomb_box.is_finite() && state.coulomb_box > lo && state.coulomb_n >= 1) {
            return Err(bad_state(format!(
                "Coulomb solver box {} with {} particles",
                state.coulomb_box, state.coulomb_n
            )));
        }
        let counters = [
            ("source accumulator", state.source_pending),
            ("damping power", state.dissipation_power),
            ("dissipated energy", state.totals.dissipated_energy),
            ("heating energy", state.totals.heating_energy),
        ];
        if let Some((name, v)) = counters.iter().find(|(_, v)| !v.is_finite() || *v < 0.0) {
            return Err(bad_state(format!("{name} {v} is not a finite number >= 0")));
        }
        let mut lens: Vec<(&str, usize)> = Vec::new();
        let mut fin: Vec<(&str, &[f64])> = Vec::new();
        for (c, name) in ["x", "y", "z"].iter().enumerate() {
            lens.extend([
                (*name, state.pos[c].len()),
                ("velocity", state.vel[c].len()),
                ("acceleration", state.acc[c].len()),
            ]);
            fin.extend([
                (*name, &state.pos[c][..]),
                ("velocity", &state.vel[c][..]),
                ("acceleration", &state.acc[c][..]),
            ]);
        }
        lens.push(("q", state.q.len()));
        fin.push(("q", &state.q));
        check_lengths(n, &lens)?;
        check_finite(&fin)?;
        let keys_ok = state.contacts.windows(2).all(|w| w[0] < w[1])
            && state.contacts.iter().all(|&k| {
                let (i, j) = ((k >> 32) as usize, (k & 0xFFFF_FFFF) as usize);
                i < j && j < n
            });
        if !keys_ok {
            return Err(bad_state("contact bookkeeping is inconsistent".into()));
        }
        if !(state.time_step.is_finite() && state.time_step > 0.0) {
            return Err(bad_state(format!(
                "time step {} is not > 0",
                state.time_step
            )));
        }
        if !(state.time.is_finite() && state.time >= 0.0) {
            return Err(bad_state(format!("time {} is not >= 0", state.time)));
        }
        let sim = Self::assemble(state, factory)?;
        if sim.split {
            let s = &sim.state;
            check_lengths(
                n,
                &[
                    ("long-range acceleration x", s.acc_slow[0].len()),
                    ("long-range acceleration y", s.acc_slow[1].len()),
                    ("long-range acceleration z", s.acc_slow[2].len()),
                ],
            )?;
            check_finite(&[
                ("long-range acceleration x", &s.acc_slow[0]),
                ("long-range acceleration y", &s.acc_slow[1]),
                ("long-range acceleration z", &s.acc_slow[2]),
            ])?;
        }
        Ok(sim)
    }

    /// Pool, Coulomb solver and neighbour list around a checked state.
    fn assemble(state: MdState, factory: CoulombFactory) -> Result<Self, MdError> {
        let p = state.params;
        let (n, l) = (state.pos[0].len(), state.box_length);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(p.threads)
            .build()
            .map_err(|e| MdError::ThreadPool(e.to_string()))
            .map(Arc::new)?;
        let coulomb = if p.coulomb_strength > 0.0 {
            let setup = CoulombSetup {
                box_length: state.coulomb_box,
                n_particles: state.coulomb_n,
                accuracy: p.coulomb_accuracy,
                method: p.coulomb_solver,
                workload: state
                    .coulomb_workload
                    .clone()
                    .unwrap_or_else(Workload::uniform),
            };
            Some(factory(&setup).map_err(MdError::Coulomb)?)
        } else {
            None
        };
        let mut list = VerletList::new(l, DEFAULT_SKIN);
        list.build([&state.pos[0], &state.pos[1], &state.pos[2]], l, &pool);
        let charged = state.q.iter().any(|&q| q != 0.0);
        let split = coulomb.is_some() && p.mts_interval != 1;
        Ok(Self {
            state,
            list_box: l,
            list,
            pool,
            coulomb,
            factory,
            charged,
            split,
            vel_pred: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            dq: vec![0.0; n],
            overlap: None,
            scaled: ScaledCoulomb::default(),
        })
    }

    /// An independent deep copy (new thread pool and Coulomb solver, same trajectory).
    pub fn try_clone(&self) -> Result<Self, MdError> {
        Self::assemble(self.state.clone(), self.factory.clone())
    }

    /// Contacts (and charge exchange when `exchange`) plus Coulomb at the current positions,
    /// with `vel` the velocities the damping sees. Overwrites the accelerations.
    fn evaluate_forces(&mut self, vel: &[Vec<f64>; 3], exchange: bool) {
        let s = &mut self.state;
        let p = s.params;
        let law = ChargeExchange {
            coefficient: p.charge_exchange,
            exponent: p.charge_exchange_exponent,
            seed: p.seed,
        };
        let input = ContactInput {
            pos: [&s.pos[0], &s.pos[1], &s.pos[2]],
            vel: [&vel[0], &vel[1], &vel[2]],
            q: &s.q,
            list: &self.list,
            prev_contacts: &s.contacts,
            l: s.box_length,
            elastic: p.elastic_strength,
            damping: p.dissipative_strength,
            coulomb: if self.coulomb.is_some() {
                p.coulomb_strength
            } else {
                0.0
            },
            exchange: (exchange && p.charge_exchange > 0.0).then_some(law),
            step: s.step,
        };
        let [ax, ay, az] = &mut s.acc;
        let out = contact_pass(&input, [ax, ay, az], &mut self.dq, &self.pool);
        s.contacts = out.contacts;
        s.contact_energy = out.energy;
        s.collisions += out.onsets;
        if let (Some((xi, key)), None) = (out.fault, self.overlap) {
            let (i, j) = ((key >> 32) as usize, (key & 0xFFFF_FFFF) as usize);
            self.overlap = Some(OverlapFault {
                xi,
                i,
                j,
                q_i: s.q[i],
                q_j: s.q[j],
                step: s.step,
            });
        }
        s.dissipation_power = out.damping_power;
        if out.exchanged {
            s.q.iter_mut().zip(&self.dq).for_each(|(q, dq)| *q += dq);
            self.charged = s.q.iter().any(|&q| q != 0.0);
        }
        s.coulomb_energy = 0.0;
        if self.charged {
            if let Some(solver) = self.coulomb.as_mut() {
                let [ax, ay, az] = &mut s.acc;
                let part = if self.split {
                    CoulombPart::Short
                } else {
                    CoulombPart::All
                };
                s.coulomb_energy = add_coulomb(
                    solver.as_mut(),
                    part,
                    [&s.pos[0], &s.pos[1], &s.pos[2]],
                    &s.q,
                    s.box_length,
                    s.coulomb_box,
                    p.coulomb_strength,
                    Accelerations { ax, ay, az },
                    &mut self.scaled,
                    &self.pool,
                );
            }
        }
    }

    /// With MTS: the long-range accelerations and energy at the current positions and charges
    /// (overwriting the previous ones). Without MTS: nothing.
    fn evaluate_slow(&mut self) {
        if !self.split {
            return;
        }
        let s = &mut self.state;
        s.acc_slow.iter_mut().for_each(|a| a.fill(0.0));
        s.long_range_energy = 0.0;
        if self.charged {
            if let Some(solver) = self.coulomb.as_mut() {
                let [ax, ay, az] = &mut s.acc_slow;
                s.long_range_energy = add_coulomb(
                    solver.as_mut(),
                    CoulombPart::Long,
                    [&s.pos[0], &s.pos[1], &s.pos[2]],
                    &s.q,
                    s.box_length,
                    s.coulomb_box,
                    s.params.coulomb_strength,
                    Accelerations { ax, ay, az },
                    &mut self.scaled,
                    &self.pool,
                );
            }
        }
    }

    /// The largest particle speed (exact: a maximum does not depend on the reduction order).
    fn max_speed(&self) -> f64 {
        let work = chunks3(&self.state.vel);
        let v2 = self.pool.install(|| {
            work.into_par_iter()
                .with_min_len(MIN_CHUNKS_PER_TASK)
                .map(|[x, y, z]| {
                    x.iter()
                        .zip(y)
                        .zip(z)
                        .fold(0.0f64, |m, ((x, y), z)| m.max(x * x + y * y + z * z))
                })
                .reduce(|| 0.0, f64::max)
        });
        v2.sqrt()
    }

    /// At an outer-step start: updates the adaptive step (shrinks at once, grows by at most
    /// [`STEP_GROWTH`] and only [`STEP_GROWTH_INTERVAL`] steps after the last change) and returns
    /// the step h and the MTS interval k for the next outer step.
    fn plan_outer_step(&mut self) -> (f64, u64) {
        let p = self.state.params;
        let automatic_k = self.split && p.mts_interval == 0;
        let v_max = if p.adaptive_time_step || automatic_k {
            // The heating kicks raise speeds within the outer step: the bound sees the margin.
            let heating = self.state.drive.heating;
            let steps = match (self.split, p.mts_interval) {
                (false, _) => 1,
                (true, 0) => u64::from(MAX_AUTO_MTS_INTERVAL),
                (true, k) => u64::from(k),
            };
            let margin = if heating > 0.0 {
                drive::heating_speed_margin(heating, self.state.time_step, steps)
            } else {
                0.0
            };
            self.max_speed() + margin
        } else {
            0.0
        };
        if p.adaptive_time_step {
            let s = &mut self.state;
            let k_coulomb = if self.coulomb.is_some() {
                p.coulomb_strength
            } else {
                0.0
            };
            let q_max = s.q.iter().fold(0.0f64, |m, q| m.max(q.abs()));
            let target = adaptive_time_step(p.elastic_strength, k_coulomb, v_max, q_max);
            if target < s.time_step {
                s.time_step = target;
                s.last_step_change = s.step;
            } else if target > s.time_step && s.step - s.last_step_change >= STEP_GROWTH_INTERVAL {
                s.time_step = target.min(STEP_GROWTH * s.time_step);
                s.last_step_change = s.step;
            }
        }
        let h = self.state.time_step;
        let rate = if !self.split {
            LongRangeRate::EVERY_STEP
        } else if automatic_k {
            auto_mts_rate(v_max, h)
        } else {
            LongRangeRate::fixed(p.mts_interval)
        };
        self.follow_box_coulomb(false);
        if self.state.step >= self.state.next_tune_step {
            self.retune_coulomb(rate);
        }
        // The solver's length in its own box, scaled to the current one.
        let stretch = self.state.box_length / self.state.coulomb_box;
        let length = self
            .coulomb
            .as_ref()
            .and_then(|c| c.long_range_length())
            .map(|len| len * stretch);
        let k = if self.split { rate.interval(length) } else { 1 };
        self.state.mts_interval = k;
        (h, u64::from(k))
    }

    /// Re-tunes the Coulomb solver (docs/md-coulomb-mesh.md, "Tuning to the workload"): measures
    /// the workload ([`Workload::measure`]); when it has changed since the solver was chosen,
    /// lets the solver calibrate its error estimates on the current configuration
    /// ([`CoulombSolver::tune`]) and asks the factory for the solver of the calibrated
    /// workload, which replaces the current one when it is modelled at least [`TUNE_GAIN`]
    /// cheaper. Called at an outer-step start every [`TUNE_INTERVAL`] steps, so swaps are part
    /// of the trajectory (thread-count independent: forces and counts are); the state records
    /// the workload, and a restore rebuilds the same solver from it.
    fn retune_coulomb(&mut self, rate: LongRangeRate) {
        self.state.next_tune_step = self.state.step + TUNE_INTERVAL;
        // Tuning measures on the real box: a solver on a rescaled box is rebuilt first.
        self.follow_box_coulomb(true);
        let s = &mut self.state;
        let Some(current) = self.coulomb.as_ref() else {
            return;
        };
        // Without charges there is no error to measure (nor a force to get wrong).
        if !self.charged {
            return;
        }
        let tuned_for = s.coulomb_workload.clone().unwrap_or_else(Workload::uniform);
        let pos = [&s.pos[0][..], &s.pos[1][..], &s.pos[2][..]];
        let workload = Workload {
            // Start from the last calibration.
            real_error_scale: tuned_for.real_error_scale,
            mesh_error_scale: tuned_for.mesh_error_scale,
            ..Workload::measure(pos, s.box_length, rate, &self.pool)
        };
        let (Some(now), Some(before)) = (
            current.modelled_cost(&workload),
            current.modelled_cost(&tuned_for),
        ) else {
            return;
        };
        // The workload has not changed much since the solver was chosen: nothing to gain.
        if (now / before - 1.0).abs() < 1.0 - TUNE_GAIN {
            return;
        }
        let p = s.params;
        let charges = ChargeSet {
            x: &s.pos[0],
            y: &s.pos[1],
            z: &s.pos[2],
            q: &s.q,
        };
        let Some(calibrated) = current.tune(charges, &workload, p.coulomb_accuracy, &self.pool)
        else {
            return;
        };
        let setup = CoulombSetup {
            box_length: s.box_length,
            n_particles: s.pos[0].len(),
            accuracy: p.coulomb_accuracy,
            method: p.coulomb_solver,
            workload: calibrated.clone(),
        };
        let Ok(tuned) = (self.factory)(&setup) else {
            return;
        };
        match tuned.modelled_cost(&workload) {
            Some(cost) if cost < TUNE_GAIN * now => {}
            _ => return,
        }
        self.swap_coulomb(tuned, Some(calibrated));
    }

    /// Rebuilds the Coulomb solver for the current box and N (same workload) when they differ
    /// from the solver's by more than [`COULOMB_REBUILD_TOLERANCE`], or by anything when
    /// `exactly` (docs/md-coupling-drive.md, "Coulomb solver"). A factory failure keeps the
    /// solver on the rescaled box (exact physics, its error scaled by (L_built/L)²).
    fn follow_box_coulomb(&mut self, exactly: bool) {
        let s = &self.state;
        let (l, n) = (s.box_length, s.pos[0].len());
        if self.coulomb.is_none() || (l == s.coulomb_box && n == s.coulomb_n) {
            return;
        }
        let tol = COULOMB_REBUILD_TOLERANCE;
        let off = (l / s.coulomb_box).ln().abs() > tol.ln_1p()
            || (n as f64 / s.coulomb_n as f64).ln().abs() > tol.ln_1p();
        if !(off || exactly) {
            return;
        }
        let setup = CoulombSetup {
            box_length: l,
            n_particles: n,
            accuracy: s.params.coulomb_accuracy,
            method: s.params.coulomb_solver,
            workload: s.coulomb_workload.clone().unwrap_or_else(Workload::uniform),
        };
        if let Ok(solver) = (self.factory)(&setup) {
            let workload = self.state.coulomb_workload.clone();
            self.swap_coulomb(solver, workload);
        }
    }

    /// Replaces the Coulomb solver by `new`, built for the current box and N: its forces replace
    /// the old one's in the accelerations (the old solver's subtracted), the long-range part is
    /// re-evaluated with MTS, and the state records what the new one was built for.
    fn swap_coulomb(&mut self, mut new: Box<dyn CoulombSolver>, workload: Option<Workload>) {
        let s = &mut self.state;
        let k = s.params.coulomb_strength;
        let part = if self.split {
            CoulombPart::Short
        } else {
            CoulombPart::All
        };
        if self.charged {
            if let Some(old) = self.coulomb.as_mut() {
                let pos = [&s.pos[0][..], &s.pos[1][..], &s.pos[2][..]];
                let [ax, ay, az] = &mut s.acc;
                let mut acc = Accelerations { ax, ay, az };
                let (l, built) = (s.box_length, s.coulomb_box);
                let scratch = &mut self.scaled;
                let pool = &self.pool;
                add_coulomb(
                    old.as_mut(),
                    part,
                    pos,
                    &s.q,
                    l,
                    built,
                    -k,
                    acc.reborrow(),
                    scratch,
                    pool,
                );
                s.coulomb_energy =
                    add_coulomb(new.as_mut(), part, pos, &s.q, l, l, k, acc, scratch, pool);
            }
        }
        s.coulomb_box = s.box_length;
        s.coulomb_n = s.pos[0].len();
        s.coulomb_workload = workload;
        self.coulomb = Some(new);
        self.evaluate_slow();
    }

    /// One outer step of `j` inner steps of size `h` (without MTS: `j` plain steps).
    fn outer_step(&mut self, j: u64, h: f64) {
        let slow_half = 0.5 * j as f64 * h;
        if self.split {
            kick(
                &mut self.state.vel,
                &self.state.acc_slow,
                slow_half,
                &self.pool,
            );
        }
        for inner in 0..j {
            if self.split {
                // Only the last inner step's short-range energy can be observed.
                if let Some(c) = self.coulomb.as_mut() {
                    c.set_short_range_energy_wanted(inner + 1 == j);
                }
            }
            self.step_in_pool(h);
        }
        if self.split {
            self.evaluate_slow();
            kick(
                &mut self.state.vel,
                &self.state.acc_slow,
                slow_half,
                &self.pool,
            );
        }
        if self.state.source_pending >= 1.0 {
            self.insert_monomers();
        }
    }

    /// Inserts the whole monomers the source owes (docs/md-coupling-drive.md, "Source"): each at a
    /// random free place ([`drive::free_position`]), neutral, with a Maxwellian velocity at the
    /// source temperature; then every particle loses the inserted momentum over N, so the total
    /// momentum is kept. A neutral monomer one diameter from all others feels no force and
    /// exerts none, so its accelerations are zero and nobody else's change. An insertion that
    /// finds no place, or would push phi above [`DRIVE_PHI_MAX`], is deferred (counted in
    /// [`DriveTotals::deferred_insertions`], still owed).
    fn insert_monomers(&mut self) {
        let s = &mut self.state;
        let l = s.box_length;
        let (seed, t_source) = (s.params.seed, s.drive.source_temperature);
        let mut momentum = [0.0; 3];
        let mut added = 0u64;
        let mut grid = None;
        while s.source_pending >= 1.0 {
            let n = s.pos[0].len();
            if n >= super::params::MAX_PARTICLES
                || drive::filling_fraction(n + 1, l) > DRIVE_PHI_MAX
            {
                s.totals.deferred_insertions += 1;
                break;
            }
            let index = s.totals.inserted;
            let pos = [&s.pos[0][..], &s.pos[1][..], &s.pos[2][..]];
            let grid = grid.get_or_insert_with(|| drive::InsertionGrid::new(pos, l));
            let Some(x) = drive::free_position(grid, seed, index, s.step) else {
                s.totals.deferred_insertions += 1;
                break;
            };
            grid.add(x);
            let v = drive::source_velocity(t_source, seed, index);
            for c in 0..3 {
                s.pos[c].push(x[c]);
                s.vel[c].push(v[c]);
                s.acc[c].push(0.0);
                if self.split {
                    s.acc_slow[c].push(0.0);
                }
                self.vel_pred[c].push(0.0);
                momentum[c] += v[c];
            }
            s.q.push(0.0);
            self.dq.push(0.0);
            s.totals.inserted += 1;
            s.source_pending -= 1.0;
            added += 1;
        }
        if added == 0 {
            return;
        }
        let n = s.pos[0].len() as f64;
        for (v, p) in s.vel.iter_mut().zip(momentum) {
            let shift = p / n;
            v.iter_mut().for_each(|v| *v -= shift);
        }
        let pos = [&s.pos[0][..], &s.pos[1][..], &s.pos[2][..]];
        self.list.build(pos, l, &self.pool);
        self.list_box = l;
    }

    /// One time step (see the module docs for the scheme).
    pub fn step(&mut self) {
        self.run_steps(1);
    }

    /// Runs `n` steps (with MTS: outer steps of k, the last one shortened to end on step n).
    pub fn run_steps(&mut self, n: u64) {
        // Entering the pool once per call: nested parallel passes then run without cross-thread
        // hand-offs, which otherwise dominate the cost of small systems.
        let pool = Arc::clone(&self.pool);
        pool.install(|| {
            let mut left = n;
            while left > 0 {
                let (h, k) = self.plan_outer_step();
                let j = k.min(left);
                self.outer_step(j, h);
                left -= j;
            }
        });
    }

    /// One inner step of size `h` with the fast forces (all forces without MTS).
    fn step_in_pool(&mut self, h: f64) {
        let half = 0.5 * h;
        let l = self.state.box_length;
        let inv_l = 1.0 / l;
        // The list's reference positions, scaled from the box they were taken in to this one.
        let ref_scale = l / self.list_box;
        let s = &mut self.state;
        let drive = s.drive;
        // Kick, drift, predict; and the largest squared displacement since the list was built.
        let reference = self.list.reference_positions();
        let moved2 = if reference[0].len() == s.pos[0].len() {
            let work: Vec<_> = chunks3_mut(&mut s.pos)
                .into_iter()
                .zip(chunks3_mut(&mut s.vel))
                .zip(chunks3_mut(&mut self.vel_pred))
                .zip(chunks3(&s.acc))
                .zip(chunks3_slices(reference))
                .collect();
            self.pool.install(|| {
                work.into_par_iter()
                    .with_min_len(MIN_CHUNKS_PER_TASK)
                    .map(|((((x, v), vp), a), r)| {
                        // Component by component over equal-length slices, so the loops
                        // vectorise and carry no bounds checks.
                        let n = x[0].len();
                        let mut d2 = [0.0; CHUNK];
                        let d2 = &mut d2[..n];
                        for c in 0..3 {
                            let (x, v, vp) = (&mut x[c][..n], &mut v[c][..n], &mut vp[c][..n]);
                            let (a, r) = (&a[c][..n], &r[c][..n]);
                            for k in 0..n {
                                let vk = v[k] + half * a[k];
                                v[k] = vk;
                                vp[k] = vk + half * a[k];
                                let xk = wrap_near(x[k] + h * vk, l);
                                x[k] = xk;
                                let d = min_image(xk - ref_scale * r[k], l, inv_l);
                                d2[k] += d * d;
                            }
                        }
                        d2.iter().fold(0.0, |m: f64, &d| m.max(d))
                    })
                    .reduce(|| 0.0, f64::max)
            })
        } else {
            f64::INFINITY
        };
        s.step += 1;
        if s.params.adaptive_time_step {
            s.time += h;
        }
        let mut moved2 = moved2;
        // Dilution (docs/md-coupling-drive.md): the box and the positions grow by e^{r h/3}
        // (the predicted velocities lose the factor the velocities lose below).
        let mut diluted = false;
        if drive.dilution != 0.0 {
            let grow = (drive.dilution * h / 3.0).exp();
            let l_new = l * grow;
            let phi_new = drive::filling_fraction(s.pos[0].len(), l_new);
            let out = phi_new > DRIVE_PHI_MAX && grow < 1.0
                || phi_new < crate::params::ranges::PHI_MIN
                || !(l_new > super::params::MIN_BOX_LENGTH
                    && l_new <= super::params::MAX_BOX_LENGTH);
            if out {
                s.totals.skipped_dilutions += 1;
            } else {
                let shrink = (-drive.dilution * h / 3.0).exp();
                let work: Vec<_> = chunks3_mut(&mut s.pos)
                    .into_iter()
                    .zip(chunks3_mut(&mut self.vel_pred))
                    .collect();
                self.pool.install(|| {
                    work.into_par_iter().for_each(|(x, vp)| {
                        for c in 0..3 {
                            x[c].iter_mut()
                                .for_each(|x| *x = wrap_near(*x * grow, l_new));
                            vp[c].iter_mut().for_each(|v| *v *= shrink);
                        }
                    })
                });
                s.box_length = l_new;
                moved2 *= grow * grow;
                diluted = true;
            }
        }
        let l = s.box_length;
        // A pair outside the list was at least `range` apart at the build; compressed since by
        // c < 1 it is at least c·range − 2·(largest displacement) apart: the list holds while
        // that exceeds the contact distance 1.
        let c = l / self.list_box;
        let threshold2 = if c >= 1.0 {
            self.list.rebuild_threshold2()
        } else {
            (0.5 * (c * self.list.range() - 1.0)).max(0.0).powi(2)
        };
        if moved2 > threshold2 || threshold2 <= 0.0 {
            let pos = [&s.pos[0][..], &s.pos[1][..], &s.pos[2][..]];
            if l != self.list_box {
                self.list.set_box(l);
            }
            self.list.build(pos, l, &self.pool);
            self.list_box = l;
        }
        if drive.charge_relaxation > 0.0 && self.charged {
            drive::relax_charges(&mut s.q, (-drive.charge_relaxation * h).exp(), s.step);
            self.charged = s.q.iter().any(|&q| q != 0.0);
        }
        let power_before = self.state.dissipation_power;
        let vel_pred = std::mem::take(&mut self.vel_pred);
        self.evaluate_forces(&vel_pred, true);
        self.vel_pred = vel_pred;
        let s = &mut self.state;
        s.totals.dissipated_energy += half * (power_before + s.dissipation_power);
        kick(&mut s.vel, &s.acc, half, &self.pool);
        if diluted {
            // Peculiar velocities: dv/dt = −(r/3) v, exactly over the step.
            let shrink = (-drive.dilution * h / 3.0).exp();
            let work = chunks3_mut(&mut s.vel);
            self.pool.install(|| {
                work.into_par_iter().for_each(|v| {
                    for c in 0..3 {
                        v[c].iter_mut().for_each(|v| *v *= shrink);
                    }
                })
            });
        }
        if drive.heating > 0.0 {
            s.totals.heating_energy += drive::heating_kick(
                &mut s.vel,
                &mut self.vel_pred,
                drive.heating,
                h,
                s.params.seed,
                s.step,
                &self.pool,
            );
        }
        if drive.monomer_source > 0.0 {
            s.source_pending += drive.monomer_source * l * l * l * h;
        }
    }

    /// Advances to `t`. With a fixed step: to the time-step grid point nearest to `t` (so
    /// |time() − t| ≤ dt/2; without MTS the trajectory does not depend on how a run is cut into
    /// calls). With the adaptive step: exactly to `t`, the last outer step shortened to land
    /// (docs/md-adaptive-step.md); a `t` below the current time by at most 1e-12·max(1, t) is
    /// taken as the current time.
    pub fn advance_to(&mut self, t: f64) -> Result<(), MdError> {
        self.advance_to_observed(t, &mut |_| true).map(|_| ())
    }

    /// As [`Simulation::advance_to`], calling `observe` between outer steps (for progress
    /// reports and sanity checks of a long call); `observe` returning false stops the run there
    /// (then `Ok(false)`). Observing does not change the trajectory: the outer steps are the
    /// ones a single `advance_to` takes.
    pub fn advance_to_observed(
        &mut self,
        t: f64,
        observe: &mut dyn FnMut(&Simulation) -> bool,
    ) -> Result<bool, MdError> {
        // The fixed step may land up to half a step beyond t.
        self.check_drive_to(t)?;
        if self.state.params.adaptive_time_step {
            return self.advance_adaptive(t, observe);
        }
        let h = self.state.time_step;
        let target = (t / h).round();
        if !t.is_finite() || target < self.state.step as f64 || target > u64::MAX as f64 {
            return Err(MdError::Param(crate::params::ParamError {
                name: "t",
                value: format!("{t}"),
                valid: format!("finite, >= current time {} - dt/2", self.time()),
            }));
        }
        let left = target as u64 - self.state.step;
        self.run_steps_observed(left, observe)
    }

    /// Runs `n` steps as [`Simulation::run_steps`], calling `observe` between batches of whole
    /// outer steps; stops early (returning false) when it returns false, and with
    /// [`MdError::Overlap`] after an outer step that found a contact deeper than
    /// [`MAX_OVERLAP`].
    fn run_steps_observed(
        &mut self,
        n: u64,
        observe: &mut dyn FnMut(&Simulation) -> bool,
    ) -> Result<bool, MdError> {
        let pool = Arc::clone(&self.pool);
        let mut left = n;
        let mut batch = ObservationBatch::new();
        self.overlap = None;
        while left > 0 {
            let outer_steps = batch.size();
            pool.install(|| {
                for _ in 0..outer_steps {
                    if left == 0 || self.overlap.is_some() {
                        break;
                    }
                    let (h, k) = self.plan_outer_step();
                    let j = k.min(left);
                    self.outer_step(j, h);
                    left -= j;
                }
            });
            self.check_overlap()?;
            batch.done();
            if !observe(self) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The error for a contact deeper than [`MAX_OVERLAP`] found since the last check.
    fn check_overlap(&mut self) -> Result<(), MdError> {
        let Some(f) = self.overlap.take() else {
            return Ok(());
        };
        let p = &self.state.params;
        Err(MdError::Overlap {
            xi: f.xi,
            monomers: (f.i, f.j),
            charges: (f.q_i, f.q_j),
            step: f.step,
            coulomb_strength: p.coulomb_strength,
            elastic_strength: p.elastic_strength,
        })
    }

    fn advance_adaptive(
        &mut self,
        t: f64,
        observe: &mut dyn FnMut(&Simulation) -> bool,
    ) -> Result<bool, MdError> {
        let now = self.state.time;
        if !t.is_finite() || t < now - 1e-12 * t.abs().max(1.0) {
            return Err(MdError::Param(crate::params::ParamError {
                name: "t",
                value: format!("{t}"),
                valid: format!("finite, >= current time {now}"),
            }));
        }
        let pool = Arc::clone(&self.pool);
        let mut batch = ObservationBatch::new();
        self.overlap = None;
        while self.state.time < t {
            let outer_steps = batch.size();
            pool.install(|| {
                for _ in 0..outer_steps {
                    if self.state.time >= t || self.overlap.is_some() {
                        break;
                    }
                    let (h, k) = self.plan_outer_step();
                    let left = t - self.state.time;
                    if left <= k as f64 * h {
                        // The last outer step: j ≤ k equal steps of h' = left/j ≤ h land on t.
                        let j = (left / h).ceil().max(1.0);
                        self.outer_step(j as u64, left / j);
                        self.state.time = t;
                    } else {
                        self.outer_step(k, h);
                    }
                }
            });
            self.check_overlap()?;
            batch.done();
            if !observe(self) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    // ---- read-only snapshot -------------------------------------------------------------

    pub fn params(&self) -> &MdParams {
        &self.state.params
    }
    /// The complete state, for save/restore ([`Simulation::from_state`]).
    pub fn state(&self) -> &MdState {
        &self.state
    }
    pub fn time(&self) -> f64 {
        if self.state.params.adaptive_time_step {
            self.state.time
        } else {
            self.state.step as f64 * self.state.time_step
        }
    }
    /// The time step: the fixed one, or the adaptive step's current value (the step the next
    /// outer step uses unless it is shortened to land on an `advance_to` target).
    pub fn time_step(&self) -> f64 {
        self.state.time_step
    }
    /// The MTS interval k of the last outer step (1 without MTS).
    /// The Coulomb solver in use (`None` without Coulomb), e.g. for its
    /// [`CoulombSolver::long_range_length`]; it changes when the engine re-tunes it.
    pub fn coulomb_solver(&self) -> Option<&dyn CoulombSolver> {
        self.coulomb.as_deref()
    }

    /// The measured workload the Coulomb solver was last re-tuned for (`None`: not yet, the
    /// parameters are those of the uniform gas).
    pub fn coulomb_workload(&self) -> Option<&Workload> {
        self.state.coulomb_workload.as_ref()
    }

    pub fn mts_interval(&self) -> u32 {
        self.state.mts_interval
    }
    /// Whether multiple time stepping is on (a Coulomb solver and `mts_interval != 1`).
    pub fn multiple_time_stepping(&self) -> bool {
        self.split
    }
    pub fn steps_taken(&self) -> u64 {
        self.state.step
    }
    /// Box edge now (changes with the dilution).
    pub fn box_length(&self) -> f64 {
        self.state.box_length
    }
    /// Monomers now (grows with the source).
    pub fn n_particles(&self) -> usize {
        self.state.pos[0].len()
    }
    /// Filling fraction now, Nπ/(6L³).
    pub fn filling_fraction(&self) -> f64 {
        drive::filling_fraction(self.n_particles(), self.state.box_length)
    }
    /// The drive in force ([`Simulation::set_drive`]).
    pub fn drive(&self) -> &Drive {
        &self.state.drive
    }
    /// Cumulative dissipation and drive totals since the start.
    pub fn drive_totals(&self) -> &DriveTotals {
        &self.state.totals
    }
    /// Monomers the source owes but has not inserted yet (the fractional accumulator, < 1
    /// unless insertions were deferred).
    pub fn source_pending(&self) -> f64 {
        self.state.source_pending
    }
    /// Box edge the Coulomb solver was built for (it runs on the rescaled box while the two
    /// differ, docs/md-coupling-drive.md).
    pub fn coulomb_box_length(&self) -> f64 {
        self.state.coulomb_box
    }

    /// Sets the drive's rates, held until the next call (docs/md-coupling-drive.md). Refused
    /// with the state kept: a rate outside its range (`MdError::Param` naming it), or a
    /// compression or source while phi already exceeds [`DRIVE_PHI_MAX`].
    pub fn set_drive(&mut self, drive: Drive) -> Result<(), MdError> {
        drive.validate_md()?;
        let phi = self.filling_fraction();
        if drive.fills() && phi > DRIVE_PHI_MAX {
            let (name, value) = if drive.dilution < 0.0 {
                ("dilution", drive.dilution)
            } else {
                ("monomer_source", drive.monomer_source)
            };
            return Err(MdError::Param(ParamError {
                name,
                value: crate::params::num(value),
                valid: format!(
                    "no compression or source while phi = {} exceeds {DRIVE_PHI_MAX} \
                     (docs/md-coupling-drive.md)",
                    crate::params::num(phi)
                ),
            }));
        }
        self.state.drive = drive;
        Ok(())
    }

    /// Whether [`Simulation::advance_to`]`(t)` would refuse the drive in force (the check it
    /// makes before any step), without running: for a caller that must refuse a step with the
    /// state untouched (the FMU's `check_step`).
    pub fn check_drive_to(&self, t: f64) -> Result<(), MdError> {
        if t.is_finite() {
            self.check_filling(t - self.time() + self.state.time_step)?;
        }
        Ok(())
    }

    /// Refuses a run of length `dt` whose compression or source would push phi above
    /// [`DRIVE_PHI_MAX`] (an upper bound of phi at its end: the source at the larger of the two
    /// volumes, plus the monomers owed), or whose dilution would take the box edge out of
    /// (`MIN_BOX_LENGTH`, `MAX_BOX_LENGTH`] or phi below `PHI_MIN`.
    fn check_filling(&self, dt: f64) -> Result<(), MdError> {
        let d = self.state.drive;
        if dt <= 0.0 || (d.dilution == 0.0 && d.monomer_source == 0.0) {
            return Ok(());
        }
        let l = self.state.box_length;
        let l_end = l * (d.dilution * dt / 3.0).exp();
        let (lo, hi) = (super::params::MIN_BOX_LENGTH, super::params::MAX_BOX_LENGTH);
        let phi_end_now_n = drive::filling_fraction(self.n_particles(), l_end);
        if !(l_end > lo && l_end <= hi) || phi_end_now_n < crate::params::ranges::PHI_MIN {
            return Err(MdError::Param(ParamError {
                name: "dilution",
                value: crate::params::num(d.dilution),
                valid: format!(
                    "a rate that keeps the box edge in ({lo}, {hi:e}] and phi >= {:e} over the \
                     next {} time units (the edge would reach {})",
                    crate::params::ranges::PHI_MIN,
                    crate::params::num(dt),
                    crate::params::num(l_end)
                ),
            }));
        }
        if !d.fills() {
            return Ok(());
        }
        let v_max = l.max(l_end).powi(3);
        let n_end =
            self.n_particles() as f64 + self.state.source_pending + d.monomer_source * v_max * dt;
        let phi_end = n_end * std::f64::consts::PI / (6.0 * l_end.powi(3));
        if phi_end <= DRIVE_PHI_MAX {
            return Ok(());
        }
        let (name, value) = if d.dilution < 0.0 {
            ("dilution", d.dilution)
        } else {
            ("monomer_source", d.monomer_source)
        };
        Err(MdError::Param(ParamError {
            name,
            value: crate::params::num(value),
            valid: format!(
                "a rate that keeps phi <= {DRIVE_PHI_MAX} over the next {} time units \
                 (phi would reach {}; now {})",
                crate::params::num(dt),
                crate::params::num(phi_end),
                crate::params::num(self.filling_fraction())
            ),
        }))
    }
    /// Positions x, y, z, wrapped into [0, L).
    pub fn positions(&self) -> [&[f64]; 3] {
        [&self.state.pos[0], &self.state.pos[1], &self.state.pos[2]]
    }
    pub fn velocities(&self) -> [&[f64]; 3] {
        [&self.state.vel[0], &self.state.vel[1], &self.state.vel[2]]
    }
    /// Accelerations at the current positions: all forces without MTS, the fast ones (contacts
    /// and short-range Coulomb) with it.
    pub fn accelerations(&self) -> [&[f64]; 3] {
        [&self.state.acc[0], &self.state.acc[1], &self.state.acc[2]]
    }
    pub fn charges(&self) -> &[f64] {
        &self.state.q
    }
    /// Collisions (contact onsets) since the start.
    pub fn collisions(&self) -> u64 {
        self.state.collisions
    }
    /// Pairs in contact now.
    pub fn contacts(&self) -> usize {
        self.state.contacts.len()
    }
    /// Neighbour-list builds so far (in this object; restarts at 1 after a restore).
    pub fn neighbour_list_builds(&self) -> u64 {
        self.list.builds()
    }
    pub fn kinetic_energy(&self) -> f64 {
        0.5 * self.state.vel.iter().flatten().map(|v| v * v).sum::<f64>()
    }
    /// Elastic energy Σ (2/5) E ξ^{5/2} of the contacts.
    pub fn contact_energy(&self) -> f64 {
        self.state.contact_energy
    }
    /// Coulomb energy (K-weighted, tin-foil); 0 when K = 0 or all charges vanish. With MTS the
    /// sum of the short-range part (every step) and the long-range part (at the last outer-step
    /// end, which every call ends on).
    pub fn coulomb_energy(&self) -> f64 {
        self.state.coulomb_energy + self.state.long_range_energy
    }
    /// The long-range part of [`Simulation::coulomb_energy`] with MTS (0 without).
    pub fn long_range_energy(&self) -> f64 {
        self.state.long_range_energy
    }
    pub fn total_energy(&self) -> f64 {
        self.kinetic_energy() + self.contact_energy() + self.coulomb_energy()
    }
    /// Granular temperature of the monomers, T = ⟨v²⟩/3 (unit masses, no flow subtracted).
    pub fn temperature(&self) -> f64 {
        2.0 * self.kinetic_energy() / (3.0 * self.n_particles() as f64)
    }
    pub fn total_momentum(&self) -> [f64; 3] {
        let [x, y, z] = &self.state.vel;
        [x.iter().sum(), y.iter().sum(), z.iter().sum()]
    }
    pub fn total_charge(&self) -> f64 {
        self.state.q.iter().sum()
    }
}

/// v += c·a, in parallel over chunks (element-wise, so thread-count independent).
fn kick(vel: &mut [Vec<f64>; 3], acc: &[Vec<f64>; 3], c: f64, pool: &rayon::ThreadPool) {
    let work: Vec<_> = chunks3_mut(vel).into_iter().zip(chunks3(acc)).collect();
    pool.install(|| {
        work.into_par_iter()
            .with_min_len(MIN_CHUNKS_PER_TASK)
            .for_each(|(v, a)| {
                for c3 in 0..3 {
                    v[c3]
                        .iter_mut()
                        .zip(a[c3].iter())
                        .for_each(|(v, a)| *v += c * a);
                }
            })
    });
}

/// The largest speed of `vel`, serially.
fn max_speed_serial(vel: &[Vec<f64>; 3]) -> f64 {
    let [x, y, z] = vel;
    x.iter()
        .zip(y)
        .zip(z)
        .fold(0.0f64, |m, ((x, y), z)| m.max(x * x + y * y + z * z))
        .sqrt()
}

/// How many outer steps run between two observations of an observed run: doubling from 1 while
/// a batch takes under [`ObservationBatch::TARGET`], so small systems do not pay a pool entry per
/// outer step. Batches hold whole outer steps, so their size never changes the trajectory.
struct ObservationBatch {
    size: u64,
    started: std::time::Instant,
}

impl ObservationBatch {
    const TARGET: std::time::Duration = std::time::Duration::from_millis(50);

    fn new() -> Self {
        Self {
            size: 1,
            started: std::time::Instant::now(),
        }
    }

    fn size(&mut self) -> u64 {
        self.started = std::time::Instant::now();
        self.size
    }

    fn done(&mut self) {
        if self.started.elapsed() < Self::TARGET {
            self.size = self.size.saturating_mul(2);
        }
    }
}

/// The three components of a vector field, cut into [`CHUNK`]-sized mutable pieces.
fn chunks3_mut(a: &mut [Vec<f64>; 3]) -> Vec<[&mut [f64]; 3]> {
    let [x, y, z] = a;
    x.chunks_mut(CHUNK)
        .zip(y.chunks_mut(CHUNK))
        .zip(z.chunks_mut(CHUNK))
        .map(|((x, y), z)| [x, y, z])
        .collect()
}

fn chunks3(a: &[Vec<f64>; 3]) -> Vec<[&[f64]; 3]> {
    chunks3_slices([&a[0], &a[1], &a[2]])
}

fn chunks3_slices(a: [&[f64]; 3]) -> Vec<[&[f64]; 3]> {
    let [x, y, z] = a;
    x.chunks(CHUNK)
        .zip(y.chunks(CHUNK))
        .zip(z.chunks(CHUNK))
        .map(|((x, y), z)| [x, y, z])
        .collect()
}

/// Read-only inputs of one contact pass.
struct ContactInput<'a> {
    pos: [&'a [f64]; 3],
    vel: [&'a [f64]; 3],
    q: &'a [f64],
    list: &'a VerletList,
    prev_contacts: &'a [u64],
    l: f64,
    elastic: f64,
    damping: f64,
    /// K, for the collapse test of deep contacts.
    coulomb: f64,
    exchange: Option<ChargeExchange>,
    step: u64,
}

struct ContactOutput {
    contacts: Vec<u64>,
    energy: f64,
    /// Damping power Σ D ξ^{1/2} ξ̇² of the pairs in contact.
    damping_power: f64,
    onsets: u64,
    exchanged: bool,
    /// The first pair in list order deeper than [`MAX_OVERLAP`] or collapsing: its overlap ξ
    /// and key.
    fault: Option<(f64, u64)>,
}

/// One pair in contact, found from its lower-index partner i.
struct PairContact {
    /// `contact_key(i, j)`, i < j.
    key: u64,
    /// Force on i (unit masses: acceleration); j gets its negative.
    force: [f64; 3],
    /// Charge gained by i at a collision onset; j gains its negative.
    gain: f64,
}

/// Per chunk: its pairs in contact (ascending keys), elastic energy, onsets, damping power and
/// first faulty contact (overlap, key).
type ChunkResult = (Vec<PairContact>, f64, u64, f64, Option<(f64, u64)>);

/// Sort key of the pair (i, j), i < j, in the contact bookkeeping.
#[inline]
pub(crate) fn contact_key(i: usize, j: u32) -> u64 {
    ((i as u64) << 32) | u64::from(j)
}

/// Contact forces (overwriting `acc`), charge gains `dq` at onsets, and the new contact
/// bookkeeping, in two phases. (1) In parallel over chunks of i, each pair i < j of the half
/// Verlet list is tested once; pairs in contact yield their force and charge gain, and each
/// chunk zeroes its own accelerations. (2) Serially, the pairs are applied in ascending (i, j)
/// order: +force/+gain to i, −force/−gain to j (bit for bit opposite). Every sum therefore runs in
/// the same order for any thread count. Contacts are rare at gas densities, so the serial phase
/// is short; the expensive part, testing list pairs, is parallel and done once per pair.
fn contact_pass(
    inp: &ContactInput<'_>,
    acc: [&mut [f64]; 3],
    dq: &mut [f64],
    pool: &rayon::ThreadPool,
) -> ContactOutput {
    let (l, inv_l) = (inp.l, 1.0 / inp.l);
    let [x, y, z] = inp.pos;
    let [vx, vy, vz] = inp.vel;
    let [ax, ay, az] = acc;
    let exchanging = inp.exchange.is_some();
    let chunks: Vec<ChunkResult> = pool.install(|| {
        ax.par_chunks_mut(CHUNK)
            .zip(ay.par_chunks_mut(CHUNK))
            .zip(az.par_chunks_mut(CHUNK))
            .zip(dq.par_chunks_mut(CHUNK))
            .enumerate()
            .with_min_len(MIN_CHUNKS_PER_TASK)
            .map(|(chunk, (((ax, ay), az), dq))| {
                ax.fill(0.0);
                ay.fill(0.0);
                az.fill(0.0);
                if exchanging {
                    dq.fill(0.0);
                }
                let mut pairs = Vec::new();
                let (mut energy, mut onsets, mut power) = (0.0, 0u64, 0.0);
                let mut fault = None;
                let first = chunk * CHUNK;
                let (owners, partners) = inp.list.pairs_of(first, first + ax.len());
                let separation = |i: usize, j: usize| {
                    [
                        min_image(x[i] - x[j], l, inv_l),
                        min_image(y[i] - y[j], l, inv_l),
                        min_image(z[i] - z[j], l, inv_l),
                    ]
                };
                // Pairs in blocks of 64: a branch-free pass marks those in contact (r² < 1,
                // r² ≠ 0; most list pairs are not), then the marked ones are worked out in
                // list order.
                for (own, part) in owners.chunks(64).zip(partners.chunks(64)) {
                    let mut touching = 0u64;
                    for (b, (&i, &j)) in own.iter().zip(part).enumerate() {
                        let d = separation(i as usize, j as usize);
                        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                        let apart = (r2 >= 1.0) | (r2 == 0.0);
                        touching |= u64::from(!apart) << b;
                    }
                    while touching != 0 {
                        let b = touching.trailing_zeros() as usize;
                        touching &= touching - 1;
                        let (i, j) = (own[b] as usize, part[b]);
                        let ju = j as usize;
                        let d = separation(i, ju);
                        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                        let dv = [vx[i] - vx[ju], vy[i] - vy[ju], vz[i] - vz[ju]];
                        // ξ̇ = −dr/dt; d points from j to i (n_ji = d / r).
                        let xi_dot = -(d[0] * dv[0] + d[1] * dv[1] + d[2] * dv[2]) / r;
                        let xi = 1.0 - r;
                        let fr = normal_force(inp.elastic, inp.damping, xi, xi_dot) / r;
                        energy += elastic_energy(inp.elastic, xi);
                        power += inp.damping * xi.sqrt() * xi_dot * xi_dot;
                        let key = contact_key(i, j);
                        if fault.is_none()
                            && (xi > MAX_OVERLAP
                                || collapsing(inp.elastic, inp.coulomb, xi, inp.q[i], inp.q[ju]))
                        {
                            fault = Some((xi, key));
                        }
                        let mut gain = 0.0;
                        if inp.prev_contacts.binary_search(&key).is_err() {
                            onsets += 1;
                            if let Some(law) = inp.exchange {
                                gain = law.gain(inp.step, i as u32, j, inp.q[i], inp.q[ju], xi_dot);
                            }
                        }
                        pairs.push(PairContact {
                            key,
                            force: [fr * d[0], fr * d[1], fr * d[2]],
                            gain,
                        });
                    }
                }
                (pairs, energy, onsets, power, fault)
            })
            .collect()
    });
    let mut out = ContactOutput {
        contacts: Vec::with_capacity(inp.prev_contacts.len() + 16),
        energy: 0.0,
        damping_power: 0.0,
        onsets: 0,
        exchanged: false,
        fault: None,
    };
    // Chunks hold ascending i, partners ascending j: the concatenation is sorted.
    for (pairs, energy, onsets, power, fault) in chunks {
        out.fault = out.fault.or(fault);
        for p in &pairs {
            let (i, j) = ((p.key >> 32) as usize, (p.key & 0xFFFF_FFFF) as usize);
            ax[i] += p.force[0];
            ay[i] += p.force[1];
            az[i] += p.force[2];
            ax[j] -= p.force[0];
            ay[j] -= p.force[1];
            az[j] -= p.force[2];
            if p.gain != 0.0 {
                dq[i] += p.gain;
                dq[j] -= p.gain;
                out.exchanged = true;
            }
            out.contacts.push(p.key);
        }
        out.energy += energy;
        out.onsets += onsets;
        out.damping_power += power;
    }
    out
}
