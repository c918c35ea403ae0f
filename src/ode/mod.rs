//! Small dense ODE systems y' = f(t, y) of fixed dimension N, and the stiff, error-controlled
//! integrator that advances them (see [`Integrator`]). Knows nothing of the physics that defines f.
//!
//! - [`OdeSystem`]: the right-hand side, its Jacobian and ∂f/∂t (finite-difference defaults).
//! - [`Integrator`]: adaptive integration (Rosenbrock: Rodas5P by default, Rodas4; explicit:
//!   DOP853; [`Method::Auto`]: DOP853 while the problem is not stiff, Rodas5P while it is) that
//!   lands exactly on requested times, rejects steps whose stages leave the domain or turn
//!   non-finite, and keeps all its state in one plain, serializable [`IntegratorState`].
//! - [`fixed_step`]: one fixed step of a method, for order checks and experiments.
//! - [`Interpolant`]: Rodas5P's continuous extension of a step (4th order);
//!   [`Integrator::advance_through_interpolated`] uses it, or DOP853's (7th order), for outputs
//!   between its steps.
//!
//! Design notes and measurements: `docs/solver.md`, `docs/solver-work-precision.md`.

use std::fmt;

mod dop853;
mod linalg;
mod serde_array;
mod solver;
mod tableau;

pub use solver::{
    check_time_grid, fixed_step, AutoSwitch, Integrator, IntegratorState, Interpolant, Method,
    Settings, SolveError, Stats, StepFailure, StepResult, Tolerances,
};

/// The right-hand side left the model's domain (a rate is non-finite, a state component is
/// outside its valid range). The integrator treats this as a rejected stage, never as a result.
#[derive(Clone, Debug, PartialEq)]
pub struct OutOfDomain {
    /// What went wrong, for the error message.
    pub reason: String,
}

impl fmt::Display for OutOfDomain {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.reason)
    }
}

/// Relative finite-difference increment, √ε: balances truncation and round-off error of a
/// one-sided difference.
const FD_REL: f64 = 1.4901161193847656e-8;

/// A system y' = f(t, y) of dimension N.
pub trait OdeSystem<const N: usize> {
    /// dy/dt at (t, y). Returns `Err` when y is outside the domain of the model.
    fn rhs(&self, t: f64, y: &[f64; N]) -> Result<[f64; N], OutOfDomain>;

    /// ∂f/∂y at (t, y), row-major (`jac[i][j] = ∂f_i/∂y_j`); `f0 = f(t, y)` is passed so a
    /// finite-difference default needs only N more evaluations. Override with an analytic
    /// Jacobian where one is cheap.
    ///
    /// The default perturbs each component by √ε·max(|y_j|, √ε) (rounded so the increment is
    /// exactly representable) on the side [`Self::difference_side`] names. Where that point is
    /// outside the domain (a state at a domain boundary), it differences on the other side
    /// instead; only if both sides fail is the error returned.
    fn jacobian(&self, t: f64, y: &[f64; N], f0: &[f64; N]) -> Result<[[f64; N]; N], OutOfDomain> {
        let mut jac = [[0.0; N]; N];
        for j in 0..N {
            let delta = self.difference_side(j) * FD_REL * y[j].abs().max(FD_REL);
            let (h, fp) = forward_or_backward(y[j], delta, |yj| {
                let mut yp = *y;
                yp[j] = yj;
                self.rhs(t, &yp)
            })?;
            for i in 0..N {
                jac[i][j] = (fp[i] - f0[i]) / h;
            }
        }
        Ok(jac)
    }

    /// The side (+1.0 forwards, −1.0 backwards) on which the finite-difference default of
    /// [`Self::jacobian`] perturbs component `j` first. Forwards by default; a system whose
    /// solutions sit on an upper edge of the domain in component j says −1.0 there, which saves
    /// the rejected evaluation (and its error message) of every Jacobian taken at that edge.
    fn difference_side(&self, _j: usize) -> f64 {
        1.0
    }

    /// ∂f/∂t at (t, y), needed by Rosenbrock methods for non-autonomous systems. The default is a
    /// one-sided finite difference (one extra `rhs` call per step), which is exactly zero for an
    /// autonomous system; an autonomous system may override it to return `[0.0; N]` and save
    /// that call.
    fn time_derivative(
        &self,
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
    ) -> Result<[f64; N], OutOfDomain> {
        let delta = FD_REL * t.abs().max(1.0);
        let (h, fp) = forward_or_backward(t, delta, |tp| self.rhs(tp, y))?;
        let mut dfdt = [0.0; N];
        for i in 0..N {
            dfdt[i] = (fp[i] - f0[i]) / h;
        }
        Ok(dfdt)
    }
}

/// Evaluates `eval(x + delta)`, or `eval(x − delta)` where that point is rejected or
/// non-finite (δ of either sign); returns the increment actually taken (representable:
/// (x ± δ) − x) and the value.
fn forward_or_backward<const N: usize>(
    x: f64,
    delta: f64,
    eval: impl Fn(f64) -> Result<[f64; N], OutOfDomain>,
) -> Result<(f64, [f64; N]), OutOfDomain> {
    let xp = x + delta;
    match eval(xp) {
        Ok(f) if f.iter().all(|v| v.is_finite()) => return Ok((xp - x, f)),
        _ => {}
    }
    let xm = x - delta;
    let f = eval(xm)?;
    Ok((xm - x, f))
}
