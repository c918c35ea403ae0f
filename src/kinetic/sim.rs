//! Time integration of the kinetic model: the right-hand side of the chosen variant
//! ([`KineticRhs`]) advanced by the stiff Rosenbrock integrator ([`crate::ode::Integrator`]).
//!
//! The integrator works on z = (ln n, ln T, ⟨δq²⟩): n and T change by orders of magnitude
//! (T falls like t^{−5/3}), and in logarithms one relative tolerance controls their relative
//! error at every scale, while positivity holds by construction. ⟨δq²⟩ starts at exactly 0, so
//! it stays linear with an absolute tolerance (`docs/kinetic-integration.md`).

use super::restitution::series_coefficient;
use super::rhs::KineticRhs;
use super::{KineticParams, ParamError};
use crate::ode::{Integrator, IntegratorState, OdeSystem, OutOfDomain, SolveError, Tolerances};
use std::fmt;

/// Absolute tolerance of ⟨δq²⟩ (q_ref²) per unit of rtol.
pub const DQ2_ATOL_PER_RTOL: f64 = 1e-10;

/// Why a kinetic simulation could not be built or advanced.
#[derive(Clone, Debug, PartialEq)]
pub enum KineticError {
    Param(ParamError),
    Solve(SolveError),
    /// A saved state could not be read back.
    State(String),
}

impl fmt::Display for KineticError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            KineticError::Param(e) => write!(f, "{e}"),
            KineticError::Solve(e) => write!(f, "the kinetic model cannot proceed: {e}"),
            KineticError::State(e) => write!(f, "saved kinetic state unusable: {e}"),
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

    fn time_derivative(
        &self,
        _t: f64,
        _z: &[f64; 3],
        _f0: &[f64; 3],
    ) -> Result<[f64; 3], OutOfDomain> {
        Ok([0.0; 3]) // Eqs. 5–7 are autonomous.
    }
}

/// A running kinetic simulation.
#[derive(Clone, Debug)]
pub struct KineticSim {
    rhs: KineticRhs,
    integrator: Integrator<3>,
}

impl KineticSim {
    /// Starts the gas of `params` (validated) at reduced time `t0`.
    pub fn new(params: &KineticParams, t0: f64) -> Result<Self, KineticError> {
        let rhs = KineticRhs::new(params)?;
        let y0 = rhs.initial_state();
        let z0 = LogCoordinates::to_z(&y0);
        let rtol = params.rtol;
        let tolerances = Tolerances::new(rtol, [rtol, rtol, rtol * DQ2_ATOL_PER_RTOL])?;
        let integrator = Integrator::new(t0, z0, tolerances)?;
        Ok(Self { rhs, integrator })
    }

    /// Advances to reduced time `t` (≥ the current time), landing on it exactly.
    pub fn advance_to(&mut self, t: f64) -> Result<(), KineticError> {
        self.integrator
            .advance_to(&LogCoordinates(&self.rhs), t)
            .map_err(KineticError::from)
    }

    /// Current reduced time t*.
    pub fn time(&self) -> f64 {
        self.integrator.t()
    }

    /// Current state (n, T, ⟨δq²⟩) in reduced units.
    pub fn state(&self) -> [f64; 3] {
        from_z(&self.integrator.y())
    }

    pub fn observables(&self) -> Observables {
        let y = self.state();
        Observables {
            n: y[0],
            temperature: y[1],
            dq2: y[2],
            bjerrum: self.rhs.bjerrum(&y),
            diameter: self.rhs.diameter(y[0]),
            mass: self.rhs.aggregate_mass(y[0]),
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
    pub fn save(&self) -> Vec<u8> {
        bincode::serialize(&self.integrator.state()).unwrap_or_default()
    }

    /// Rebuilds a simulation from its parameters and a blob written by [`KineticSim::save`].
    pub fn restore(params: &KineticParams, bytes: &[u8]) -> Result<Self, KineticError> {
        let rhs = KineticRhs::new(params)?;
        let state: IntegratorState<3> =
            bincode::deserialize(bytes).map_err(|e| KineticError::State(e.to_string()))?;
        if state.tolerances.rtol != params.rtol {
            return Err(KineticError::State(format!(
                "the state was saved with rtol = {}, the parameters say {}",
                state.tolerances.rtol, params.rtol
            )));
        }
        let integrator = Integrator::from_state(state)?;
        Ok(Self { rhs, integrator })
    }
}
