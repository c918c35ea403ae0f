//! Time integration of the kinetic model: the right-hand side of the chosen variant
//! ([`KineticRhs`]) advanced by the stiff Rosenbrock integrator ([`crate::ode::Integrator`]).
//!
//! The integrator works on z = (ln n, ln T, ⟨δq²⟩): n and T change by orders of magnitude
//! (T falls like t^{−5/3}), and in logarithms one relative tolerance controls their relative
//! error at every scale, while positivity holds by construction. ⟨δq²⟩ starts at exactly 0, so
//! it stays linear with an absolute tolerance.
//!
//! It steps in logarithmic time s = ln(1 + (t − t0)/t_c), t_c the initial mean free time
//! ([`LogTime`]): the gas's time scales grow like t (Haff's law, the aggregation), so in t the
//! step size must grow every step, and the integrator's PI controller then settles at an error
//! norm far below 1 that depends on rtol — the global error stopped being proportional to rtol
//! (measured: 10–33× per 100× rtol from rtol 1e-4 … 1e-7 on). In s the steps are nearly constant
//! and the error follows rtol (`docs/kinetic-integration.md`).

use super::drive::{Drive, MonomerPath};
use super::restitution::series_coefficient;
use super::rhs::{KineticRhs, VolumeRates};
use super::{KineticParams, ParamError};
use crate::ode::{
    check_time_grid, Integrator, IntegratorState, OdeSystem, OutOfDomain, Settings, SolveError,
    Tolerances,
};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Latest time a run may be advanced to, in initial mean free times t_c after its start: by
/// then (defaults) the aggregates hold ~1e17 monomers and n is 1e-19 of n0, far past any gas the
/// model describes; near 1e180 t_c the state leaves the double range and the integrator
/// stalls (measured: 100 000 steps, 40 s, then a failure). A later end time is refused.
pub const HORIZON_MEAN_FREE_TIMES: f64 = 1e30;

/// Most integrator steps one advance may take: the whole horizon takes ≈ 900 steps at
/// rtol = 1e-8 and ≈ 15 000 at rtol = 1e-14 (steps ∝ rtol^{-1/5}); a call past it fails in
/// seconds rather than a minute.
pub const MAX_STEPS_PER_CALL: u64 = 20_000;

/// Shortest advance in s that is integrated (shorter ones only move the clock; the integrator's
/// step-size floor is f64::MIN_POSITIVE).
const MIN_RESOLVED_STEP: f64 = 1e-290;

/// Absolute tolerance of ⟨δq²⟩ (q_ref²) per unit of rtol.
pub const DQ2_ATOL_PER_RTOL: f64 = 1e-10;

/// Why a kinetic simulation could not be built or advanced.
#[derive(Clone, Debug, PartialEq)]
pub enum KineticError {
    Param(ParamError),
    Solve(SolveError),
    /// A saved state could not be read back.
    State(String),
    /// The drive would take the gas out of the model's domain during the advance (the message
    /// names the input, the state it would reach and what is valid).
    Drive(String),
    /// A quantity is undefined at the current state (the reason says where).
    Domain(String),
}

impl fmt::Display for KineticError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KineticError::Param(e) => write!(f, "{e}"),
            KineticError::Solve(e) => write!(f, "the kinetic model cannot proceed: {e}"),
            KineticError::State(e) => write!(f, "saved kinetic state unusable: {e}"),
            KineticError::Drive(e) => write!(f, "{e}"),
            KineticError::Domain(e) => write!(f, "undefined at the current state: {e}"),
        }
    }
}

impl std::error::Error for KineticError {}

impl From<ParamError> for KineticError {
    fn from(e: ParamError) -> Self {
        KineticError::Param(e)
    }
}

impl From<SolveError> for KineticError {
    fn from(e: SolveError) -> Self {
        KineticError::Solve(e)
    }
}

/// The observables of the current state, in reduced units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observables {
    /// Aggregate number density n* (per d0³).
    pub n: f64,
    /// Granular temperature T* (m0 v_ref²).
    pub temperature: f64,
    /// Charge variance ⟨δq²⟩* (q_ref²).
    pub dq2: f64,
    /// Bjerrum number B = K⟨δq²⟩/(T d).
    pub bjerrum: f64,
    /// Aggregate diameter d* from Eq. 8.
    pub diameter: f64,
    /// Aggregate mass in monomer masses.
    pub mass: f64,
    /// Total monomer number density ρ* (per d0³; n0 = 6φ/π without source and dilution).
    pub monomer_density: f64,
}

/// The right-hand side in z = (ln n, ln T, ⟨δq²⟩): the system the simulation integrates (public so
/// that benchmarks can hand exactly this system to other integrators).
pub struct LogCoordinates<'a>(pub &'a KineticRhs);

impl LogCoordinates<'_> {
    /// z of a state y = (n, T, ⟨δq²⟩).
    pub fn to_z(y: &[f64; 3]) -> [f64; 3] {
        [y[0].ln(), y[1].ln(), y[2]]
    }
    /// y = (n, T, ⟨δq²⟩) of z.
    pub fn from_z(z: &[f64; 3]) -> [f64; 3] {
        from_z(z)
    }
}

fn from_z(z: &[f64; 3]) -> [f64; 3] {
    [z[0].exp(), z[1].exp(), z[2]]
}

impl OdeSystem<3> for LogCoordinates<'_> {
    fn rhs(&self, t: f64, z: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        let y = from_z(z);
        let f = self.0.rhs(t, &y)?;
        Ok([f[0] / y[0], f[1] / y[1], f[2]])
    }

    /// ln n at its upper edge n = ρ (monomers, the start of every run): difference backwards.
    fn difference_side(&self, j: usize) -> f64 {
        if j == 0 {
            -1.0
        } else {
            1.0
        }
    }

    fn time_derivative(
        &self,
        _t: f64,
        _z: &[f64; 3],
        _f0: &[f64; 3],
    ) -> Result<[f64; 3], OutOfDomain> {
        Ok([0.0; 3]) // Eqs. 5–7 are autonomous.
    }
}

/// [`LogCoordinates`] in logarithmic time s = ln(1 + (t − t0)/t_c): dz/ds = t_c e^s f(z)
/// (Eqs. 5–7 are autonomous, so t0 does not enter f). The system KineticSim integrates.
pub struct LogTime<'a> {
    pub system: LogCoordinates<'a>,
    /// Time scale t_c (reduced units).
    pub time_scale: f64,
}

impl LogTime<'_> {
    /// s of t for a run started at t0.
    pub fn s_of(&self, t0: f64, t: f64) -> f64 {
        ((t - t0) / self.time_scale).ln_1p()
    }
    /// t of s for a run started at t0.
    pub fn t_of(&self, t0: f64, s: f64) -> f64 {
        t0 + self.time_scale * s.exp_m1()
    }
}

impl OdeSystem<3> for LogTime<'_> {
    fn rhs(&self, s: f64, z: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        let dt_ds = self.time_scale * s.exp();
        Ok(self.system.rhs(0.0, z)?.map(|v| v * dt_ds))
    }

    fn difference_side(&self, j: usize) -> f64 {
        self.system.difference_side(j)
    }

    /// ∂/∂s of t_c e^s f(z) is the right-hand side itself.
    fn time_derivative(
        &self,
        _s: f64,
        _z: &[f64; 3],
        f0: &[f64; 3],
    ) -> Result<[f64; 3], OutOfDomain> {
        Ok(*f0)
    }
}

/// The time scale t_c of [`LogTime`]: the initial mean free time of the monomers,
/// 1/(4√π n0 d0² √(T0/m0)) (1.68 for the defaults).
pub fn initial_mean_free_time(params: &KineticParams) -> f64 {
    let n0 = params.initial_number_density();
    1.0 / (4.0 * std::f64::consts::PI.sqrt() * n0 * params.initial_temperature.sqrt())
}

/// [`LogTime`] of [`LogCoordinates`] with the drive and the exact monomer density ρ(t) of the
/// current advance ([`MonomerPath`]): the system [`KineticSim`] integrates. With a constant ρ
/// (no source, no dilution) it computes exactly what `LogTime` does (same operations), and
/// with the zero drive exactly today's Eqs. 5–8.
struct DrivenLogTime<'a> {
    rhs: &'a KineticRhs,
    time_scale: f64,
    t0: f64,
    path: MonomerPath,
}

impl DrivenLogTime<'_> {
    fn t_of(&self, s: f64) -> f64 {
        self.t0 + self.time_scale * s.exp_m1()
    }
}

impl OdeSystem<3> for DrivenLogTime<'_> {
    fn rhs(&self, s: f64, z: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        let y = from_z(z);
        let rho = self.path.at(self.t_of(s));
        let f = self.rhs.rhs_driven(&y, rho)?;
        let dt_ds = self.time_scale * s.exp();
        Ok([f[0] / y[0], f[1] / y[1], f[2]].map(|v| v * dt_ds))
    }

    fn difference_side(&self, j: usize) -> f64 {
        LogCoordinates(self.rhs).difference_side(j)
    }

    /// With ρ constant, ∂/∂s of t_c e^s f(z) is the right-hand side itself; otherwise a
    /// one-sided difference in s (ρ(t(s)) moves).
    fn time_derivative(
        &self,
        s: f64,
        z: &[f64; 3],
        f0: &[f64; 3],
    ) -> Result<[f64; 3], OutOfDomain> {
        if self.path.is_constant() {
            return Ok(*f0);
        }
        let ds = 1.4901161193847656e-8 * s.abs().max(1.0);
        let f1 = self.rhs(s + ds, z)?;
        Ok(std::array::from_fn(|i| (f1[i] - f0[i]) / ds))
    }
}

/// What [`KineticSim::save`] writes: the integrator's state in s and the physical clock.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct SavedState {
    /// The parameters the state belongs to (compared with the restoring parameters).
    params: KineticParams,
    t: f64,
    t0: f64,
    time_scale: f64,
    integrator: IntegratorState<3>,
    /// Total monomer density ρ* at t and the drive in force.
    monomer_density: f64,
    drive: Drive,
}

/// A running kinetic simulation.
#[derive(Clone, Debug)]
pub struct KineticSim {
    rhs: KineticRhs,
    /// Start time t0 and time scale t_c of s = ln(1 + (t − t0)/t_c).
    t0: f64,
    time_scale: f64,
    /// The current time exactly as requested (s ↦ t does not round-trip bit for bit).
    t: f64,
    integrator: Integrator<3>,
    /// Total monomer density ρ* at `t` (exact: [`MonomerPath`] over each advance).
    rho: f64,
}

impl KineticSim {
    /// Starts the gas of `params` (validated) at reduced time `t0`: neutral monomers.
    pub fn new(params: &KineticParams, t0: f64) -> Result<Self, KineticError> {
        Self::with_initial_charge(params, t0, 0.0)
    }

    /// Starts the gas of `params` at `t0` with the charge variance ⟨δq²⟩*(t0) = `dq2_0`
    /// (≥ 0, finite; 0 is [`Self::new`]'s neutral start).
    pub fn with_initial_charge(
        params: &KineticParams,
        t0: f64,
        dq2_0: f64,
    ) -> Result<Self, KineticError> {
        crate::params::ranges::DQ2_0_STAR.check(dq2_0)?;
        let rhs = KineticRhs::new(params)?;
        if !t0.is_finite() {
            return Err(SolveError::NonFiniteTime {
                name: "t0",
                value: t0,
            }
            .into());
        }
        let mut y0 = rhs.initial_state();
        y0[2] = dq2_0;
        let rho = rhs.initial_number_density();
        let z0 = LogCoordinates::to_z(&y0);
        let rtol = params.rtol;
        let tolerances = Tolerances::new(rtol, [rtol, rtol, rtol * DQ2_ATOL_PER_RTOL])?;
        // Auto: DOP853 while the gas is not stiff (the default scene throughout), Rodas5P where
        // the charge relaxation makes it stiff (large C_Δq): docs/kinetic-integration.md.
        let settings = Settings {
            method: params.integrator.method(),
            max_steps_per_call: MAX_STEPS_PER_CALL,
            ..Settings::default()
        };
        let integrator = Integrator::with_settings(0.0, z0, tolerances, settings)?;
        let time_scale = initial_mean_free_time(params);
        if !(time_scale.is_finite() && time_scale > 0.0) {
            return Err(ParamError {
                name: "phi",
                value: format!(
                    "{} (with T0_star = {})",
                    params.phi, params.initial_temperature
                ),
                valid: "phi·√T0_star large enough for a finite mean free time".into(),
            }
            .into());
        }
        Ok(Self {
            rhs,
            t0,
            time_scale,
            t: t0,
            integrator,
            rho,
        })
    }

    fn system(&self) -> LogTime<'_> {
        LogTime {
            system: LogCoordinates(&self.rhs),
            time_scale: self.time_scale,
        }
    }

    /// The exact monomer density from now on under the current drive.
    fn path(&self) -> MonomerPath {
        MonomerPath::new(self.t, self.rho, self.rhs.drive())
    }

    /// Replaces the drive (validated), in force from the current time on (piecewise constant).
    pub fn set_drive(&mut self, drive: Drive) -> Result<(), KineticError> {
        Ok(self.rhs.set_drive(drive)?)
    }

    /// Refuses an advance to `t` that would take the aggregates' filling fraction π ρ/6 out of
    /// the valid range of phi (the drive's dilution or source; ρ(t) is exact and monotone over
    /// the advance, so its end decides), before any work.
    pub fn check_advance(&self, t: f64) -> Result<(), KineticError> {
        // A time that is not after the current one (or NaN) is no advance: advance_to refuses it.
        if self.path().is_constant() || t.partial_cmp(&self.t) != Some(std::cmp::Ordering::Greater)
        {
            return Ok(());
        }
        let rho = self.path().at(t);
        let phi = std::f64::consts::PI * rho / 6.0;
        let range = crate::params::ranges::PHI;
        if range.contains(phi) {
            return Ok(());
        }
        let d = self.rhs.drive();
        Err(KineticError::Drive(format!(
            "dilution = {} and monomer_source = {} (reduced) would take the filling fraction              of the aggregates from {} to {} by t* = {}; valid: {} throughout the step              (a shorter step, or a smaller compression or source)",
            crate::params::num(d.dilution),
            crate::params::num(d.monomer_source),
            crate::params::num(std::f64::consts::PI * self.rho / 6.0),
            crate::params::num(phi),
            crate::params::num(t),
            range.describe()
        )))
    }

    /// Advances to reduced time `t` (≥ the current time), landing on it exactly.
    pub fn advance_to(&mut self, t: f64) -> Result<(), KineticError> {
        if !t.is_finite() {
            return Err(SolveError::NonFiniteTime {
                name: "t_end",
                value: t,
            }
            .into());
        }
        if t < self.t {
            return Err(SolveError::EndBeforeCurrent {
                t: self.t,
                t_end: t,
            }
            .into());
        }
        if t == self.t {
            return Ok(());
        }
        if t > self.horizon() {
            return Err(KineticError::Param(ParamError {
                name: "t_end",
                value: format!("{} (reduced)", crate::params::num(t)),
                valid: format!(
                    "t_end <= {} (the model's horizon: {HORIZON_MEAN_FREE_TIMES:e} initial mean \
                     free times after the start)",
                    crate::params::num(self.horizon())
                ),
            }));
        }
        self.check_advance(t)?;
        let path = self.path();
        let system = DrivenLogTime {
            rhs: &self.rhs,
            time_scale: self.time_scale,
            t0: self.t0,
            path,
        };
        // s of t is increasing, so t > self.t gives s_end ≥ the integrator's s.
        let s_now = self.integrator.t();
        let s_end = self.system().s_of(self.t0, t).max(s_now);
        // A step too short for the integrator to resolve (a denormal h from t = 0, or below
        // the rounding of s) changes z by at most |dz/ds|·(s_end − s_now), far below rounding:
        // the clock moves, the state stays.
        if s_end - s_now <= (16.0 * f64::EPSILON * s_now.abs()).max(MIN_RESOLVED_STEP) {
            self.t = t;
            self.rho = path.at(t);
            return Ok(());
        }
        match self.integrator.advance_to(&system, s_end) {
            Ok(()) => {
                self.t = t;
                self.rho = path.at(t);
                Ok(())
            }
            Err(e) => {
                // The state is at the last accepted step: report its time.
                self.t = self.t_of_integrator();
                self.rho = path.at(self.t);
                Err(KineticError::from(e))
            }
        }
    }

    /// Advances to the last of the non-decreasing `times` (the first ≥ the current time) and
    /// returns (n, T, ⟨δq²⟩) at each: the steps follow the error control alone and land only on
    /// the last time (where the state then is, bit for bit, as after [`Self::advance_to`] of
    /// it), the earlier states come from Rodas5P's continuous extension (4th order,
    /// [`crate::ode::Integrator::advance_through_interpolated`]). For an output grid of the
    /// library (sweeps, plots): fewer steps than landing on every time
    /// (`docs/kinetic-integration.md`). The FMU lands on every communication point instead,
    /// where the importer may change the state. On error the state is at the last accepted step.
    pub fn trajectory(&mut self, times: &[f64]) -> Result<Vec<[f64; 3]>, KineticError> {
        let Some(&t_last) = times.last() else {
            return Ok(Vec::new());
        };
        check_time_grid(self.t, times)?;
        let s_times: Vec<f64> = times
            .iter()
            .map(|&t| self.system().s_of(self.t0, t).max(self.integrator.t()))
            .collect();
        // The checks of advance_to (horizon, drive, unresolvably short advance) on the last
        // time, then one interpolated integration through all of them.
        let z_now = self.integrator.y();
        let s_now = self.integrator.t();
        let s_last = s_times[s_times.len() - 1];
        if s_last - s_now <= (16.0 * f64::EPSILON * s_now.abs()).max(MIN_RESOLVED_STEP) {
            self.advance_to(t_last)?;
            return Ok(vec![from_z(&z_now); times.len()]);
        }
        if t_last > self.horizon() {
            // advance_to's error for it.
            return self.advance_to(t_last).map(|()| Vec::new());
        }
        self.check_advance(t_last)?;
        let path = self.path();
        let system = DrivenLogTime {
            rhs: &self.rhs,
            time_scale: self.time_scale,
            t0: self.t0,
            path,
        };
        let mut zs = vec![[0.0; 3]; times.len()];
        match self
            .integrator
            .advance_through_interpolated(&system, &s_times, &mut zs)
        {
            Ok(()) => {
                self.t = t_last;
                self.rho = path.at(t_last);
                Ok(zs.iter().map(from_z).collect())
            }
            Err(e) => {
                self.t = self.t_of_integrator();
                self.rho = path.at(self.t);
                Err(KineticError::from(e))
            }
        }
    }

    fn t_of_integrator(&self) -> f64 {
        self.system()
            .t_of(self.t0, self.integrator.t())
            .clamp(self.t0, f64::MAX)
    }

    /// Current reduced time t*.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Latest reduced time [`Self::advance_to`] accepts ([`HORIZON_MEAN_FREE_TIMES`]).
    pub fn horizon(&self) -> f64 {
        self.t0 + HORIZON_MEAN_FREE_TIMES * self.time_scale
    }

    /// The right-hand side the simulation integrates (Eqs. 5–8 of its variant, in y = (n, T,
    /// ⟨δq²⟩) and reduced time): what a Model Exchange importer's own solver integrates.
    pub fn rhs(&self) -> &KineticRhs {
        &self.rhs
    }

    /// Reduced start time t0 of the run.
    pub fn start_time(&self) -> f64 {
        self.t0
    }

    /// Current state (n, T, ⟨δq²⟩) in reduced units.
    pub fn state(&self) -> [f64; 3] {
        from_z(&self.integrator.y())
    }

    /// Total monomer number density ρ* at the current time (per d0³).
    pub fn monomer_density(&self) -> f64 {
        self.rho
    }

    /// The collisions' rates per volume at the current state (docs/coupling.md).
    pub fn volume_rates(&self) -> Result<VolumeRates, KineticError> {
        self.rhs
            .volume_rates(&self.state(), self.rho)
            .map_err(|e| KineticError::Domain(e.reason))
    }

    pub fn observables(&self) -> Observables {
        let y = self.state();
        Observables {
            n: y[0],
            temperature: y[1],
            dq2: y[2],
            bjerrum: self.rhs.bjerrum_at(&y, self.rho),
            diameter: self.rhs.diameter_at(y[0], self.rho),
            mass: self.rhs.aggregate_mass_at(y[0], self.rho),
            monomer_density: self.rho,
        }
    }

    /// The series restitution coefficient C_ε computed from E and D.
    pub fn series_coefficient(&self) -> f64 {
        let p = self.rhs.params();
        series_coefficient(p.elastic_strength, p.dissipative_strength)
    }

    /// Work done so far by the integrator.
    pub fn stats(&self) -> crate::ode::Stats {
        self.integrator.stats()
    }

    /// The dynamic state as a self-contained blob (the right-hand side is rebuilt from the
    /// parameters on restore).
    pub fn save(&self) -> Result<Vec<u8>, KineticError> {
        let saved = SavedState {
            params: *self.rhs.params(),
            t: self.t,
            t0: self.t0,
            time_scale: self.time_scale,
            integrator: self.integrator.state(),
            monomer_density: self.rho,
            drive: *self.rhs.drive(),
        };
        bincode::serialize(&saved).map_err(|e| KineticError::State(e.to_string()))
    }

    /// Rebuilds a simulation from its parameters and a blob written by [`KineticSim::save`].
    pub fn restore(params: &KineticParams, bytes: &[u8]) -> Result<Self, KineticError> {
        let mut rhs = KineticRhs::new(params)?;
        let saved: SavedState =
            bincode::deserialize(bytes).map_err(|e| KineticError::State(e.to_string()))?;
        if saved.params != *params {
            return Err(KineticError::State(format!(
                "the state was saved with other parameters ({:?}) than the restoring ones \
                 ({params:?})",
                saved.params
            )));
        }
        if saved.integrator.tolerances.rtol != params.rtol {
            return Err(KineticError::State(format!(
                "the state was saved with rtol = {}, the parameters say {}",
                saved.integrator.tolerances.rtol, params.rtol
            )));
        }
        let time_scale = initial_mean_free_time(params);
        if saved.time_scale != time_scale {
            return Err(KineticError::State(format!(
                "the state was saved with time scale t_c = {}, the parameters give {time_scale} \
                 (phi or T0_star changed)",
                saved.time_scale
            )));
        }
        if !(saved.t.is_finite() && saved.t0.is_finite() && saved.t >= saved.t0) {
            return Err(KineticError::State(format!(
                "saved times t = {}, t0 = {} are not finite with t >= t0",
                saved.t, saved.t0
            )));
        }
        let rho = saved.monomer_density;
        if !(rho.is_finite() && rho > 0.0) {
            return Err(KineticError::State(format!(
                "saved monomer density {rho} is not finite and > 0"
            )));
        }
        rhs.set_drive(saved.drive)?;
        let integrator = Integrator::from_state(saved.integrator)?;
        Ok(Self {
            rhs,
            t0: saved.t0,
            time_scale,
            t: saved.t,
            integrator,
            rho,
        })
    }
}
