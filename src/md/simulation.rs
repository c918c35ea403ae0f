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

use super::contact::{collapsing, elastic_energy, normal_force, ChargeExchange, MAX_OVERLAP};
use super::coulomb::{
    Accelerations, ChargeSet, CoulombError, CoulombSolver, LongRangeRate, Workload,
};
use super::neighbours::{VerletList, CHUNK, DEFAULT_SKIN};
use super::params::{CoulombMethod, MdError, MdParams};
use super::start;
use crate::geometry::{min_image, wrap, wrap_near};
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
}

impl MdState {
    pub fn params(&self) -> &MdParams {
        &self.params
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
    box_length: f64,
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
    /// with ⟨v²⟩ = 3 T0 and zero momentum, all charges zero.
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
            q: vec![0.0; n],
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
        let n = state.params.n_particles;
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
        let (n, l) = (p.n_particles, p.box_length());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(p.threads)
            .build()
            .map_err(|e| MdError::ThreadPool(e.to_string()))
            .map(Arc::new)?;
        let coulomb = if p.coulomb_strength > 0.0 {
            let setup = CoulombSetup {
                box_length: l,
                n_particles: n,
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
            box_length: l,
            list,
            pool,
            coulomb,
            factory,
            charged,
            split,
            vel_pred: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            dq: vec![0.0; n],
            overlap: None,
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
            l: self.box_length,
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
        if out.exchanged {
            s.q.iter_mut().zip(&self.dq).for_each(|(q, dq)| *q += dq);
            self.charged = s.q.iter().any(|&q| q != 0.0);
        }
        s.coulomb_energy = 0.0;
        if self.charged {
            if let Some(solver) = self.coulomb.as_mut() {
                let [ax, ay, az] = &mut s.acc;
                let charges = ChargeSet {
                    x: &s.pos[0],
                    y: &s.pos[1],
                    z: &s.pos[2],
                    q: &s.q,
                };
                let acc = Accelerations { ax, ay, az };
                s.coulomb_energy = if self.split {
                    solver.add_short_range(charges, p.coulomb_strength, acc, &self.pool)
                } else {
                    solver.add_accelerations(charges, p.coulomb_strength, acc, &self.pool)
                };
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
                s.long_range_energy = solver.add_long_range(
                    ChargeSet {
                        x: &s.pos[0],
                        y: &s.pos[1],
                        z: &s.pos[2],
                        q: &s.q,
                    },
                    s.params.coulomb_strength,
                    Accelerations { ax, ay, az },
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
            self.max_speed()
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
        if self.state.step >= self.state.next_tune_step {
            self.retune_coulomb(rate);
        }
        let length = self.coulomb.as_ref().and_then(|c| c.long_range_length());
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
        let s = &mut self.state;
        s.next_tune_step = s.step + TUNE_INTERVAL;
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
            ..Workload::measure(pos, self.box_length, rate, &self.pool)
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
            box_length: self.box_length,
            n_particles: p.n_particles,
            accuracy: p.coulomb_accuracy,
            method: p.coulomb_solver,
            workload: calibrated.clone(),
        };
        let Ok(mut tuned) = (self.factory)(&setup) else {
            return;
        };
        match tuned.modelled_cost(&workload) {
            Some(cost) if cost < TUNE_GAIN * now => {}
            _ => return,
        }
        let k = p.coulomb_strength;
        let [ax, ay, az] = &mut s.acc;
        let mut acc = Accelerations { ax, ay, az };
        if let Some(old) = self.coulomb.as_mut() {
            if self.split {
                old.add_short_range(charges, -k, acc.reborrow(), &self.pool);
                s.coulomb_energy = tuned.add_short_range(charges, k, acc, &self.pool);
            } else {
                old.add_accelerations(charges, -k, acc.reborrow(), &self.pool);
                s.coulomb_energy = tuned.add_accelerations(charges, k, acc, &self.pool);
            }
        }
        self.coulomb = Some(tuned);
        self.state.coulomb_workload = Some(calibrated);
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
        let l = self.box_length;
        let inv_l = 1.0 / l;
        let s = &mut self.state;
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
                                let d = min_image(xk - r[k], l, inv_l);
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
        if moved2 > self.list.rebuild_threshold2() {
            let pos = [&s.pos[0][..], &s.pos[1][..], &s.pos[2][..]];
            self.list.build(pos, l, &self.pool);
        }
        let vel_pred = std::mem::take(&mut self.vel_pred);
        self.evaluate_forces(&vel_pred, true);
        self.vel_pred = vel_pred;
        kick(&mut self.state.vel, &self.state.acc, half, &self.pool);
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
    pub fn box_length(&self) -> f64 {
        self.box_length
    }
    pub fn n_particles(&self) -> usize {
        self.state.params.n_particles
    }
    /// Positions x, y, z, wrapped into [0, L).
    pub fn positions(&self) -> [&[f64]; 3] {
        [&self.state.pos[0], &self.state.pos[1], &self.state.pos[2]]
    }
    pub fn velocities(&self) -> [&[f64]; 3] {
        [&self.state.vel[0], &self.state.vel[1], &self.state.vel[2]]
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

/// Per chunk: its pairs in contact (ascending keys), elastic energy, onsets.
/// A chunk's contacts, elastic energy, onsets and first faulty contact.
type ChunkResult = (Vec<PairContact>, f64, u64, Option<(f64, u64)>);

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
                let (mut energy, mut onsets) = (0.0, 0u64);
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
                (pairs, energy, onsets, fault)
            })
            .collect()
    });
    let mut out = ContactOutput {
        contacts: Vec::with_capacity(inp.prev_contacts.len() + 16),
        energy: 0.0,
        onsets: 0,
        exchanged: false,
        fault: None,
    };
    // Chunks hold ascending i, partners ascending j: the concatenation is sorted.
    for (pairs, energy, onsets, fault) in chunks {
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
    }
    out
}
