//! Small dense ODE systems y' = f(t, y) of fixed dimension N, and the stiff, error-controlled
//! integrator that advances them (see `solver`). Knows nothing of the physics that defines f.

use std::fmt;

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

/// A system y' = f(t, y) of dimension N.
pub trait OdeSystem<const N: usize> {
    /// dy/dt at (t, y). Returns `Err` when y is outside the domain of the model.
    fn rhs(&self, t: f64, y: &[f64; N]) -> Result<[f64; N], OutOfDomain>;

    /// ∂f/∂y at (t, y), row-major (`jac[i][j] = ∂f_i/∂y_j`); `f0 = f(t, y)` is passed so a
    /// finite-difference default needs only N more evaluations. Override with an analytic
    /// Jacobian where one is cheap.
    fn jacobian(&self, t: f64, y: &[f64; N], f0: &[f64; N]) -> Result<[[f64; N]; N], OutOfDomain> {
        let mut jac = [[0.0; N]; N];
        for j in 0..N {
            let h = f64::EPSILON.sqrt() * y[j].abs().max(1e-300_f64.max(f64::EPSILON.sqrt()));
            let mut yp = *y;
            yp[j] += h;
            let h = yp[j] - y[j];
            let fp = self.rhs(t, &yp)?;
            for i in 0..N {
                jac[i][j] = (fp[i] - f0[i]) / h;
            }
        }
        Ok(jac)
    }
}
