//! The adaptive integrator: Rosenbrock methods for stiff problems, DOP853 for non-stiff ones and
//! `Method::Auto` switching between the two; error control per component (rtol, atol[i]), a PI
//! step-size controller, exact landing on requested times, rejection of steps whose stages leave
//! the domain or turn non-finite, and all state in one plain `Copy` struct.
//!
//! No heap allocation happens per step: every vector is a `[f64; N]` on the stack. (An
//! [`OutOfDomain`] reason string is only built when a right-hand side reports one.)

#![allow(clippy::needless_range_loop)] // index loops read like the matrix algebra they are

use super::dop853;
use super::linalg::Lu;
use super::tableau::{Tableau, RODAS4, RODAS5P};
use super::{serde_array, OdeSystem, OutOfDomain};
use serde::{Deserialize, Serialize};
use std::fmt;

/// Which method advances the solution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Rodas5P (Steinebach 2023), order 5(4), 8 stages, 1 Jacobian and 1 LU per step. The
    /// default: fewest steps for rtol ≤ 1e-6 among the stiff methods (see
    /// `docs/solver-work-precision.md`).
    #[default]
    Rodas5P,
    /// Rodas4 (Hairer & Wanner), order 4(3), 6 stages, 1 Jacobian and 1 LU per step.
    Rodas4,
    /// DOP853 (Dormand & Prince), explicit, order 8 with 5th- and 3rd-order error estimates,
    /// 12 stages (11 new f evaluations per step), no Jacobian: the fewest f evaluations on a
    /// non-stiff problem at tight tolerances; on a stiff one its steps are bounded by stability.
    Dop853,
    /// DOP853 while the problem is not stiff, Rodas5P while it is. Starts with DOP853; switches
    /// to Rodas5P when DOP853's stiffness test (h·|λ| > 4.5 along the step) fires on 15 accepted
    /// steps without 6 calm ones in a row between them (Hairer's rule in DOP853, there with 6.1),
    /// and back when h·ρ ≤ 3 on 15 Rodas5P steps in a row, ρ bounding the Jacobian's spectral
    /// radius (row sums of |J| in the error weights' scaling). See `docs/solver.md`.
    Auto,
}

impl Method {
    /// Classical order of the solution (Auto: of its explicit half).
    pub fn order(self) -> u32 {
        Family::first_of(self).order()
    }
}

/// The method one step is taken with: Auto is DOP853 or Rodas5P at any one time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Family {
    Rodas5P,
    Rodas4,
    Dop853,
}

impl Family {
    /// The family a method's first step is taken with.
    fn first_of(method: Method) -> Self {
        match method {
            Method::Rodas5P => Family::Rodas5P,
            Method::Rodas4 => Family::Rodas4,
            Method::Dop853 | Method::Auto => Family::Dop853,
        }
    }

    fn order(self) -> u32 {
        match self {
            Family::Rodas5P => 5,
            Family::Rodas4 => 4,
            Family::Dop853 => 8,
        }
    }

    /// The step-size controller's exponent is 1/k with this k: the error estimate is O(h^k).
    fn error_order(self) -> f64 {
        f64::from(match self {
            Family::Rodas5P => RODAS5P.error_order,
            Family::Rodas4 => RODAS4.error_order,
            Family::Dop853 => 8,
        })
    }

    /// Stages per step: a failure at stage `stages()` is one at the step's end point.
    fn stages(self) -> usize {
        match self {
            Family::Rodas5P => 8,
            Family::Rodas4 => 6,
            Family::Dop853 => dop853::STAGES,
        }
    }
}

/// [`Method::Auto`]'s switching test: which half takes the next step and the counts of its
/// rule (see [`Method::Auto`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AutoSwitch {
    /// Rodas5P takes the next step.
    pub stiff: bool,
    /// DOP853: accepted steps whose stiffness test fired since the count was last cleared.
    pub stiff_steps: u32,
    /// DOP853: accepted steps in a row whose test did not fire (6 clear `stiff_steps`);
    /// Rodas5P: accepted steps in a row with h·ρ ≤ 3.
    pub calm_steps: u32,
}

/// DOP853 → Rodas5P after this many accepted steps with h·|λ| > `dop853::STIFF_H_LAMBDA`
/// (Hairer's DOP853).
const STIFF_STEPS_TO_SWITCH: u32 = 15;
/// This many calm DOP853 steps in a row clear the count of stiff ones (Hairer's DOP853).
const CALM_STEPS_TO_CLEAR: u32 = 6;
/// Rodas5P → DOP853 after this many accepted steps in a row with h·ρ ≤ `CALM_H_RHO`.
const CALM_STEPS_TO_SWITCH: u32 = 15;
/// Half of DOP853's stability limit on the negative real axis (≈ 6): hysteresis against
/// switching back and forth.
const CALM_H_RHO: f64 = 3.0;

/// Error tolerances: a step is accepted when the RMS over components of
/// `err_i / (atol[i] + rtol·max(|y_i|, |y_new,i|))` is ≤ 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Tolerances<const N: usize> {
    /// Relative tolerance, in [`Tolerances::RTOL_MIN`, `Tolerances::RTOL_MAX`].
    pub rtol: f64,
    /// Absolute tolerance per component, finite and > 0.
    #[serde(with = "serde_array")]
    pub atol: [f64; N],
}

impl<const N: usize> Tolerances<N> {
    /// Below this, round-off in the stages dominates the error estimate.
    pub const RTOL_MIN: f64 = 1e-14;
    /// Above this, the error control means nothing.
    pub const RTOL_MAX: f64 = 1.0;

    /// Validated tolerances.
    pub fn new(rtol: f64, atol: [f64; N]) -> Result<Self, SolveError> {
        let tol = Self { rtol, atol };
        tol.validate()?;
        Ok(tol)
    }

    /// The same absolute tolerance for every component.
    pub fn uniform(rtol: f64, atol: f64) -> Result<Self, SolveError> {
        Self::new(rtol, [atol; N])
    }

    /// Checks the ranges; the error names the parameter, its value and the valid range.
    pub fn validate(&self) -> Result<(), SolveError> {
        if !(self.rtol >= Self::RTOL_MIN && self.rtol <= Self::RTOL_MAX) {
            return Err(SolveError::InvalidParameter {
                name: "rtol".into(),
                value: self.rtol,
                valid_range: "1e-14 <= rtol <= 1",
            });
        }
        for (i, &a) in self.atol.iter().enumerate() {
            if !(a > 0.0 && a.is_finite()) {
                return Err(SolveError::InvalidParameter {
                    name: format!("atol[{i}]"),
                    value: a,
                    valid_range: "finite and > 0",
                });
            }
        }
        Ok(())
    }
}

/// Settings of the integrator besides the tolerances.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    pub method: Method,
    /// Most accepted steps one call of [`Integrator::advance_to`] may take (≥ 1).
    pub max_steps_per_call: u64,
    /// Largest step size (> 0; `f64::MAX` for none — finite so that JSON can carry it).
    pub h_max: f64,
    /// First step size; 0 selects it automatically (Hairer & Wanner's starting-step algorithm).
    pub h_init: f64,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            method: Method::default(),
            max_steps_per_call: 100_000,
            h_max: f64::MAX,
            h_init: 0.0,
        }
    }
}

impl Settings {
    fn validate(&self) -> Result<(), SolveError> {
        if self.max_steps_per_call == 0 {
            return Err(SolveError::InvalidParameter {
                name: "max_steps_per_call".into(),
                value: 0.0,
                valid_range: ">= 1",
            });
        }
        if !(self.h_max > 0.0 && self.h_max.is_finite()) {
            return Err(SolveError::InvalidParameter {
                name: "h_max".into(),
                value: self.h_max,
                valid_range: "finite and > 0",
            });
        }
        if !(self.h_init >= 0.0 && self.h_init.is_finite()) {
            return Err(SolveError::InvalidParameter {
                name: "h_init".into(),
                value: self.h_init,
                valid_range: "finite and >= 0 (0 = automatic)",
            });
        }
        Ok(())
    }
}

/// Work counters, cumulative over the life of the integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Steps rejected by the error test.
    pub rejected_error: u64,
    /// Steps rejected because a stage or the end point was non-finite or out of the domain, or
    /// the iteration matrix was singular.
    pub rejected_domain: u64,
    /// Calls of `OdeSystem::rhs` made by the integrator itself (the finite-difference Jacobian
    /// and ∂f/∂t defaults make N + 1 more per Jacobian evaluation; they are not counted here).
    pub rhs_evals: u64,
    /// Calls of `OdeSystem::jacobian` (each accompanied by one `time_derivative`).
    pub jac_evals: u64,
    /// LU decompositions of the iteration matrix.
    pub lu_decomps: u64,
    /// Accepted steps taken with DOP853 (all of them for `Method::Dop853`).
    #[serde(default)]
    pub explicit_steps: u64,
    /// `Method::Auto`'s switches between DOP853 and Rodas5P.
    #[serde(default)]
    pub switches: u64,
}

impl Stats {
    /// All rejected steps.
    pub fn rejected(&self) -> u64 {
        self.rejected_error + self.rejected_domain
    }
}

/// Everything the integrator knows: save it, serialize it, restore it with
/// [`Integrator::from_state`], and the run continues bit-identically.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct IntegratorState<const N: usize> {
    /// Current time.
    pub t: f64,
    /// Current solution.
    #[serde(with = "serde_array")]
    pub y: [f64; N],
    /// Step size proposed for the next step; 0 until the first step size has been chosen.
    pub h: f64,
    /// Controller memory: the error norm of the last accepted step (≥ 1e-4).
    pub err_prev: f64,
    /// Whether the last attempt was rejected (then the next step may not grow).
    pub last_rejected: bool,
    pub tolerances: Tolerances<N>,
    pub settings: Settings,
    pub stats: Stats,
    /// `Method::Auto`'s switching test (unused by the other methods).
    #[serde(default)]
    pub auto: AutoSwitch,
}

/// Why one step attempt failed.
#[derive(Clone, Debug, PartialEq)]
pub enum StepFailure {
    /// The error estimate exceeded the tolerance (normalised error norm `norm` > 1).
    ErrorTest { norm: f64 },
    /// Stage `stage` (0-based; `stage == stages` is the step's end point) produced a non-finite
    /// value in `component`.
    NonFinite { stage: usize, component: usize },
    /// The right-hand side rejected stage `stage` (`stage == stages`: the end point).
    OutOfDomain { stage: usize, reason: OutOfDomain },
    /// The iteration matrix I/(hγ) − J was singular or non-finite.
    SingularMatrix,
    /// The Jacobian or ∂f/∂t at the current state failed or was non-finite (fixed step only).
    Jacobian { reason: String },
}

impl fmt::Display for StepFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepFailure::ErrorTest { norm } => {
                write!(f, "error estimate {norm:.3e} times the tolerance")
            }
            StepFailure::NonFinite { stage, component } => {
                write!(f, "stage {stage} gave a non-finite y'[{component}]")
            }
            StepFailure::OutOfDomain { stage, reason } => {
                write!(f, "stage {stage} left the domain: {reason}")
            }
            StepFailure::SingularMatrix => write!(f, "iteration matrix singular or non-finite"),
            StepFailure::Jacobian { reason } => write!(f, "Jacobian failed: {reason}"),
        }
    }
}

/// Why the integrator cannot proceed. The integrator's state is left at the last accepted step.
#[derive(Clone, Debug, PartialEq)]
pub enum SolveError {
    /// A setting or tolerance is out of range.
    InvalidParameter {
        name: String,
        value: f64,
        valid_range: &'static str,
    },
    /// A component of the state is NaN or infinite.
    NonFiniteState { component: usize, value: f64 },
    /// A time (start, end, output time) is NaN or infinite.
    NonFiniteTime { name: &'static str, value: f64 },
    /// The requested end time lies before the current time (the integrator only goes forward).
    EndBeforeCurrent { t: f64, t_end: f64 },
    /// Output times must be non-decreasing; `index` is the first offending one.
    OutputTimesNotSorted {
        index: usize,
        previous: f64,
        value: f64,
    },
    /// The output buffer does not have one entry per output time.
    OutputLength { times: usize, outputs: usize },
    /// The right-hand side fails (or is non-finite) at the current state itself.
    RhsAtCurrentState { t: f64, reason: String },
    /// The Jacobian or ∂f/∂t at the current state failed or was non-finite.
    JacobianFailed { t: f64, reason: String },
    /// Rejections drove the step size below what time resolution allows at t; `last` is the
    /// reason of the last rejection (e.g. stages keep leaving the domain: a pole or a domain
    /// boundary just ahead).
    StepSizeUnderflow { t: f64, h: f64, last: StepFailure },
    /// `max_steps` accepted steps did not reach t_end.
    TooManySteps { t: f64, t_end: f64, max_steps: u64 },
}

impl fmt::Display for SolveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use SolveError::*;
        match self {
            InvalidParameter {
                name,
                value,
                valid_range,
            } => {
                write!(f, "invalid {name} = {value}: valid range is {valid_range}")
            }
            NonFiniteState { component, value } => {
                write!(f, "state component y[{component}] = {value} is not finite")
            }
            NonFiniteTime { name, value } => write!(f, "{name} = {value} is not finite"),
            EndBeforeCurrent { t, t_end } => {
                write!(f, "t_end = {t_end} lies before the current time t = {t}")
            }
            OutputTimesNotSorted {
                index,
                previous,
                value,
            } => write!(
                f,
                "output times must be non-decreasing: times[{index}] = {value} < {previous}"
            ),
            OutputLength { times, outputs } => {
                write!(f, "{times} output times but {outputs} output slots")
            }
            RhsAtCurrentState { t, reason } => {
                write!(
                    f,
                    "right-hand side fails at the current state (t = {t}): {reason}"
                )
            }
            JacobianFailed { t, reason } => write!(f, "Jacobian fails at t = {t}: {reason}"),
            StepSizeUnderflow { t, h, last } => write!(
                f,
                "step size underflow at t = {t} (h = {h:.3e}); last rejection: {last}"
            ),
            TooManySteps {
                t,
                t_end,
                max_steps,
            } => write!(
                f,
                "{max_steps} steps did not reach t_end = {t_end} (stopped at t = {t})"
            ),
        }
    }
}

impl std::error::Error for SolveError {}

/// Result of one fixed step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult<const N: usize> {
    /// The solution after the step.
    pub y: [f64; N],
    /// The embedded local error estimate (unscaled; DOP853: its 5th-order one, O(h^6)).
    pub error_estimate: [f64; N],
    /// The step's continuous extension (Rodas5P; `None` for Rodas4, which has none here, and
    /// for DOP853, whose extension needs three more evaluations of f).
    pub interpolant: Option<Interpolant<N>>,
}

/// The continuous extension of one step from `t0` to `t0 + h` (Rodas5P: Steinebach's, 4th
/// order): y(t0 + θh) = (1 − θ) y0 + θ (y1 + (1 − θ)(K_1 + θ (K_2 + θ K_3))), the K_r fixed
/// combinations of the step's stages. Exactly y0 at θ = 0 and y1 at θ = 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interpolant<const N: usize> {
    pub t0: f64,
    pub h: f64,
    pub y0: [f64; N],
    pub y1: [f64; N],
    pub k: [[f64; N]; 3],
}

impl<const N: usize> Interpolant<N> {
    /// The interpolated solution at t (meant for t0 ≤ t ≤ t0 + h).
    pub fn at(&self, t: f64) -> [f64; N] {
        let theta = (t - self.t0) / self.h;
        let theta1 = 1.0 - theta;
        let k = &self.k;
        std::array::from_fn(|i| {
            theta1 * self.y0[i]
                + theta * (self.y1[i] + theta1 * (k[0][i] + theta * (k[1][i] + theta * k[2][i])))
        })
    }
}

/// One step of size `h` of `method` from (t, y) (Rosenbrock methods with a fresh Jacobian;
/// Auto: its first half, DOP853): for order checks and experiments. The adaptive integrator
/// does the same arithmetic.
pub fn fixed_step<const N: usize>(
    method: Method,
    sys: &(impl OdeSystem<N> + ?Sized),
    t: f64,
    y: &[f64; N],
    h: f64,
) -> Result<StepResult<N>, StepFailure> {
    let f0 = checked_rhs(sys, t, y, 0)?;
    let mut rhs_evals = 0;
    let family = Family::first_of(method);
    if family == Family::Dop853 {
        let step = dop853::step(sys, t, y, &f0, h, &mut rhs_evals)?;
        return Ok(StepResult {
            y: step.y,
            error_estimate: step.error_estimate_5(),
            interpolant: None,
        });
    }
    let frozen = Frozen::at(sys, t, y, f0).map_err(|reason| StepFailure::Jacobian { reason })?;
    rosenbrock_stages(family, sys, &frozen, h, &mut rhs_evals)
}

/// The stages of one step of a Rosenbrock family.
fn rosenbrock_stages<const N: usize>(
    family: Family,
    sys: &(impl OdeSystem<N> + ?Sized),
    frozen: &Frozen<N>,
    h: f64,
    rhs_evals: &mut u64,
) -> Result<StepResult<N>, StepFailure> {
    match family {
        Family::Rodas4 => stages(&RODAS4, sys, frozen, h, rhs_evals),
        _ => stages(&RODAS5P, sys, frozen, h, rhs_evals),
    }
}

/// f, J and ∂f/∂t at the start of a step: they do not depend on h, so retries reuse them.
struct Frozen<const N: usize> {
    t: f64,
    y: [f64; N],
    f0: [f64; N],
    jac: [[f64; N]; N],
    dfdt: [f64; N],
}

impl<const N: usize> Frozen<N> {
    fn at(
        sys: &(impl OdeSystem<N> + ?Sized),
        t: f64,
        y: &[f64; N],
        f0: [f64; N],
    ) -> Result<Self, String> {
        let jac = sys.jacobian(t, y, &f0).map_err(|e| e.reason)?;
        if let Some((i, j)) = (0..N)
            .flat_map(|i| (0..N).map(move |j| (i, j)))
            .find(|&(i, j)| !jac[i][j].is_finite())
        {
            return Err(format!("∂f{i}/∂y{j} = {} is not finite", jac[i][j]));
        }
        let dfdt = sys.time_derivative(t, y, &f0).map_err(|e| e.reason)?;
        if let Some(i) = (0..N).find(|&i| !dfdt[i].is_finite()) {
            return Err(format!("∂f{i}/∂t = {} is not finite", dfdt[i]));
        }
        Ok(Self {
            t,
            y: *y,
            f0,
            jac,
            dfdt,
        })
    }
}

/// f(t, y), mapping a domain error or a non-finite component to the stage's `StepFailure`.
pub(super) fn checked_rhs<const N: usize>(
    sys: &(impl OdeSystem<N> + ?Sized),
    t: f64,
    y: &[f64; N],
    stage: usize,
) -> Result<[f64; N], StepFailure> {
    let f = sys
        .rhs(t, y)
        .map_err(|reason| StepFailure::OutOfDomain { stage, reason })?;
    match f.iter().position(|v| !v.is_finite()) {
        Some(component) => Err(StepFailure::NonFinite { stage, component }),
        None => Ok(f),
    }
}

/// The S stages of one Rosenbrock step of size h (see `tableau` for the formulation).
fn stages<const N: usize, const S: usize>(
    tab: &Tableau<S>,
    sys: &(impl OdeSystem<N> + ?Sized),
    fr: &Frozen<N>,
    h: f64,
    rhs_evals: &mut u64,
) -> Result<StepResult<N>, StepFailure> {
    let inv_hg = 1.0 / (h * tab.gamma);
    let mut w = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..N {
            w[i][j] = -fr.jac[i][j];
        }
        w[i][i] += inv_hg;
    }
    let lu = Lu::factor(w).ok_or(StepFailure::SingularMatrix)?;
    let mut u = [[0.0; N]; S];
    for s in 0..S {
        let f = if s == 0 {
            fr.f0
        } else {
            let mut ys = fr.y;
            for (j, uj) in u.iter().enumerate().take(s) {
                let a = tab.a[s][j];
                if a != 0.0 {
                    for k in 0..N {
                        ys[k] += a * uj[k];
                    }
                }
            }
            *rhs_evals += 1;
            checked_rhs(sys, fr.t + tab.c[s] * h, &ys, s)?
        };
        let mut r = f;
        let hd = h * tab.d[s];
        if hd != 0.0 {
            for k in 0..N {
                r[k] += hd * fr.dfdt[k];
            }
        }
        for (j, uj) in u.iter().enumerate().take(s) {
            let c = tab.c_coupling[s][j] / h;
            for k in 0..N {
                r[k] += c * uj[k];
            }
        }
        u[s] = lu.solve(r);
        if let Some(component) = u[s].iter().position(|v| !v.is_finite()) {
            return Err(StepFailure::NonFinite {
                stage: s,
                component,
            });
        }
    }
    let mut y = fr.y;
    let mut error_estimate = [0.0; N];
    for (s, us) in u.iter().enumerate() {
        for k in 0..N {
            y[k] += tab.b[s] * us[k];
            error_estimate[k] += tab.b_err[s] * us[k];
        }
    }
    let interpolant = tab.dense.map(|weights| {
        let mut k = [[0.0; N]; 3];
        for (kr, wr) in k.iter_mut().zip(&weights) {
            for (us, &w) in u.iter().zip(wr) {
                for i in 0..N {
                    kr[i] += w * us[i];
                }
            }
        }
        Interpolant {
            t0: fr.t,
            h,
            y0: fr.y,
            y1: y,
            k,
        }
    });
    Ok(StepResult {
        y,
        error_estimate,
        interpolant,
    })
}

// Step-size controller constants (Hairer & Wanner I, §II.4 and IV.2; Gustafsson's PI form).
const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 6.0;
/// Shrink factor after a domain/non-finite rejection.
const FAC_DOMAIN: f64 = 0.25;
/// PI exponents (× 1/k): h_new = h·SAFETY·err^(−α/k)·err_prev^(β/k), the classical (0.7, 0.4).
/// Measured alternatives (benches/work_precision.rs, Rodas5P): (0.8, 0.2) needs 15–25 % less
/// CPU time at equal error on the Haff and Robertson scenes but breaks tolerance
/// proportionality at loose rtol (tests/ode_accuracy.rs: 16× instead of ≥ 30× from rtol 1e-4 to
/// 1e-6); the pure I controller (1, 0) is within ±15 % of (0.8, 0.2).
const PI_ALPHA: f64 = 0.7;
const PI_BETA: f64 = 0.4;
/// A step within this fraction above the remaining interval is stretched to land on t_end.
const STRETCH: f64 = 1.01;

/// The adaptive integrator for an N-dimensional system. All of its state is an
/// [`IntegratorState`]; it holds no reference to the system, which is passed to each call (so the
/// caller may change the system's inputs between calls).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Integrator<const N: usize> {
    state: IntegratorState<N>,
}

impl<const N: usize> Integrator<N> {
    /// Starts at (t0, y0) with default [`Settings`] (Rodas5P).
    pub fn new(t0: f64, y0: [f64; N], tolerances: Tolerances<N>) -> Result<Self, SolveError> {
        Self::with_settings(t0, y0, tolerances, Settings::default())
    }

    /// Starts at (t0, y0) with explicit settings.
    pub fn with_settings(
        t0: f64,
        y0: [f64; N],
        tolerances: Tolerances<N>,
        settings: Settings,
    ) -> Result<Self, SolveError> {
        Self::from_state(IntegratorState {
            t: t0,
            y: y0,
            h: settings.h_init,
            err_prev: 1e-4,
            last_rejected: false,
            tolerances,
            settings,
            stats: Stats::default(),
            auto: AutoSwitch::default(),
        })
    }

    /// Restores a saved state (validated: finite t, y, h and valid tolerances and settings).
    pub fn from_state(state: IntegratorState<N>) -> Result<Self, SolveError> {
        state.tolerances.validate()?;
        state.settings.validate()?;
        if !state.t.is_finite() {
            return Err(SolveError::NonFiniteTime {
                name: "t",
                value: state.t,
            });
        }
        if let Some(component) = state.y.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::NonFiniteState {
                component,
                value: state.y[component],
            });
        }
        if !(state.h >= 0.0 && state.h.is_finite()) {
            return Err(SolveError::InvalidParameter {
                name: "h".into(),
                value: state.h,
                valid_range: "finite and >= 0",
            });
        }
        if !(state.err_prev > 0.0 && state.err_prev.is_finite()) {
            return Err(SolveError::InvalidParameter {
                name: "err_prev".into(),
                value: state.err_prev,
                valid_range: "finite and > 0",
            });
        }
        Ok(Self { state })
    }

    /// A copy of the complete state.
    pub fn state(&self) -> IntegratorState<N> {
        self.state
    }

    pub fn t(&self) -> f64 {
        self.state.t
    }

    pub fn y(&self) -> [f64; N] {
        self.state.y
    }

    pub fn stats(&self) -> Stats {
        self.state.stats
    }

    /// The step size the next step will try (0 before the first step).
    pub fn step_size(&self) -> f64 {
        self.state.h
    }

    /// Replaces the state vector at the current time (an event, a reset by the co-simulation
    /// master). The step-size history is kept; the next step re-evaluates f and J.
    pub fn set_y(&mut self, y: [f64; N]) -> Result<(), SolveError> {
        if let Some(component) = y.iter().position(|v| !v.is_finite()) {
            return Err(SolveError::NonFiniteState {
                component,
                value: y[component],
            });
        }
        self.state.y = y;
        Ok(())
    }

    /// Changes the tolerances from the next step on.
    pub fn set_tolerances(&mut self, tolerances: Tolerances<N>) -> Result<(), SolveError> {
        tolerances.validate()?;
        self.state.tolerances = tolerances;
        Ok(())
    }

    /// Advances to exactly `t_end` (the final step is shortened so that `t()` equals `t_end`
    /// bit for bit); the step-size history continues across calls.
    pub fn advance_to(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        t_end: f64,
    ) -> Result<(), SolveError> {
        self.check_end(t_end)?;
        if t_end == self.state.t {
            return Ok(());
        }
        let mut f = self.rhs_at_current(sys)?;
        self.advance_with(sys, t_end, &mut f)
    }

    /// Advances through the non-decreasing `times` (each ≥ t()), writing y at each into
    /// `outputs` (one slot per time). Bit-identical to calling [`Self::advance_to`] for each
    /// time in turn. On error, the outputs reached so far are filled and the state is at the
    /// last accepted step.
    pub fn advance_through(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        times: &[f64],
        outputs: &mut [[f64; N]],
    ) -> Result<(), SolveError> {
        self.check_output_times(times, outputs.len())?;
        let mut f = None;
        for (&t_out, out) in times.iter().zip(outputs.iter_mut()) {
            if t_out > self.state.t {
                // f(t, y) is a pure function of the state, so evaluating it once and carrying
                // it over gives the same bits as advance_to's fresh evaluation at each call.
                let f = match f.as_mut() {
                    Some(f) => f,
                    None => f.insert(self.rhs_at_current(sys)?),
                };
                self.advance_with(sys, t_out, f)?;
            }
            *out = self.state.y;
        }
        Ok(())
    }

    /// Like [`Self::advance_through`], but lands only on the last time: the steps follow the
    /// error control alone, and y at the earlier times comes from the continuous extension of
    /// the step that covers each (Rodas5P's, 4th order; DOP853's, 7th order, three more f
    /// evaluations for each step that covers an output time; exactly y where a time equals a
    /// step's end). Ends at `times.last()` bit for bit, the same state [`Self::advance_to`] of
    /// that time reaches. `max_steps_per_call` bounds the steps of the whole call. Rodas4 has
    /// no continuous extension here: it lands on every time, as [`Self::advance_through`]. On
    /// error, the outputs reached so far are filled and the state is at the last accepted step.
    pub fn advance_through_interpolated(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        times: &[f64],
        outputs: &mut [[f64; N]],
    ) -> Result<(), SolveError> {
        if self.state.settings.method == Method::Rodas4 {
            return self.advance_through(sys, times, outputs);
        }
        self.check_output_times(times, outputs.len())?;
        let Some(&t_last) = times.last() else {
            return Ok(());
        };
        let mut next = times.iter().take_while(|&&t| t == self.state.t).count();
        outputs[..next].fill(self.state.y);
        if next == times.len() {
            return Ok(());
        }
        let mut f = self.rhs_at_current(sys)?;
        if self.state.h == 0.0 {
            self.state.h = self.initial_step(sys, &f, t_last);
        }
        let max_steps = self.state.settings.max_steps_per_call;
        let mut taken = 0;
        while next < times.len() {
            if taken == max_steps {
                return Err(SolveError::TooManySteps {
                    t: self.state.t,
                    t_end: t_last,
                    max_steps,
                });
            }
            let dense = self.accepted_step(sys, t_last, &mut f)?;
            taken += 1;
            let mut extension = None;
            while next < times.len() && times[next] <= self.state.t {
                outputs[next] = if times[next] < self.state.t {
                    let extension = match extension {
                        Some(ref e) => e,
                        None => extension.insert(self.extension(sys, &dense, &f)),
                    };
                    match extension {
                        Some(e) => e.at(times[next]),
                        None => self.state.y,
                    }
                } else {
                    self.state.y
                };
                next += 1;
            }
        }
        Ok(())
    }

    /// The continuous extension of the step just accepted (`f_end`: f at its end), `None` for a
    /// method without one.
    fn extension(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        dense: &StepDense<N>,
        f_end: &[f64; N],
    ) -> Option<Extension<N>> {
        match dense {
            StepDense::Rosenbrock(p) => p.map(Extension::Rosenbrock),
            StepDense::Dop853(step) => Some(
                match step.dense(sys, f_end, &mut self.state.stats.rhs_evals) {
                    Ok(p) => Extension::Dop853(p),
                    Err(_) => Extension::Hermite(step.hermite(f_end)),
                },
            ),
        }
    }

    /// [`Self::advance_through_interpolated`] into a new vector.
    pub fn solve_at_interpolated(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        times: &[f64],
    ) -> Result<Vec<[f64; N]>, SolveError> {
        let mut outputs = vec![[0.0; N]; times.len()];
        self.advance_through_interpolated(sys, times, &mut outputs)?;
        Ok(outputs)
    }

    /// Output times must be finite, non-decreasing and ≥ t(), one output slot each.
    fn check_output_times(&self, times: &[f64], outputs: usize) -> Result<(), SolveError> {
        if times.len() != outputs {
            return Err(SolveError::OutputLength {
                times: times.len(),
                outputs,
            });
        }
        check_time_grid(self.state.t, times)
    }

    /// [`Self::advance_through`] into a new vector.
    pub fn solve_at(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        times: &[f64],
    ) -> Result<Vec<[f64; N]>, SolveError> {
        let mut outputs = vec![[0.0; N]; times.len()];
        self.advance_through(sys, times, &mut outputs)?;
        Ok(outputs)
    }

    /// Takes exactly one accepted step towards `t_end` (landing on it if within reach),
    /// retrying with smaller steps after rejections. For callers that watch every step.
    pub fn step(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        t_end: f64,
    ) -> Result<(), SolveError> {
        self.check_end(t_end)?;
        if t_end == self.state.t {
            return Ok(());
        }
        let mut f = self.rhs_at_current(sys)?;
        if self.state.h == 0.0 {
            self.state.h = self.initial_step(sys, &f, t_end);
        }
        self.accepted_step(sys, t_end, &mut f)?;
        Ok(())
    }

    fn check_end(&self, t_end: f64) -> Result<(), SolveError> {
        if !t_end.is_finite() {
            return Err(SolveError::NonFiniteTime {
                name: "t_end",
                value: t_end,
            });
        }
        if t_end < self.state.t {
            return Err(SolveError::EndBeforeCurrent {
                t: self.state.t,
                t_end,
            });
        }
        Ok(())
    }

    fn rhs_at_current(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
    ) -> Result<[f64; N], SolveError> {
        self.state.stats.rhs_evals += 1;
        checked_rhs(sys, self.state.t, &self.state.y, 0).map_err(|e| {
            SolveError::RhsAtCurrentState {
                t: self.state.t,
                reason: e.to_string(),
            }
        })
    }

    /// Steps until t == t_end; `f` is f(t, y) on entry and on exit.
    fn advance_with(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        t_end: f64,
        f: &mut [f64; N],
    ) -> Result<(), SolveError> {
        if self.state.h == 0.0 {
            self.state.h = self.initial_step(sys, f, t_end);
        }
        let max_steps = self.state.settings.max_steps_per_call;
        let mut taken = 0;
        while self.state.t < t_end {
            if taken == max_steps {
                return Err(SolveError::TooManySteps {
                    t: self.state.t,
                    t_end,
                    max_steps,
                });
            }
            self.accepted_step(sys, t_end, f)?;
            taken += 1;
        }
        Ok(())
    }

    /// The family the next step is taken with.
    fn family(&self) -> Family {
        match self.state.settings.method {
            Method::Auto if self.state.auto.stiff => Family::Rodas5P,
            method => Family::first_of(method),
        }
    }

    /// One accepted step (after as many rejected attempts as needed) from the current state
    /// towards t_end. `f` is f(t, y) on entry and is updated to f at the new state. Returns what
    /// the accepted step's continuous extension needs.
    fn accepted_step(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        t_end: f64,
        f: &mut [f64; N],
    ) -> Result<StepDense<N>, SolveError> {
        let family = self.family();
        let st = &mut self.state;
        let frozen = if family == Family::Dop853 {
            None
        } else {
            st.stats.jac_evals += 1;
            Some(
                Frozen::at(sys, st.t, &st.y, *f)
                    .map_err(|reason| SolveError::JacobianFailed { t: st.t, reason })?,
            )
        };
        let k = family.error_order();
        let end_stage = family.stages();
        loop {
            let h = st.h.min(st.settings.h_max);
            let remaining = t_end - st.t;
            let lands = h * STRETCH >= remaining;
            let h_step = if lands { remaining } else { h };
            let attempt = match &frozen {
                Some(frozen) => {
                    st.stats.lu_decomps += 1;
                    rosenbrock_stages(family, sys, frozen, h_step, &mut st.stats.rhs_evals).map(
                        |step| {
                            let norm =
                                error_norm(&st.tolerances, &st.y, &step.y, &step.error_estimate);
                            (step.y, norm, StepDense::Rosenbrock(step.interpolant))
                        },
                    )
                }
                None => {
                    dop853::step(sys, st.t, &st.y, f, h_step, &mut st.stats.rhs_evals).map(|step| {
                        let norm = step.error_norm(&st.tolerances);
                        (step.y, norm, StepDense::Dop853(step))
                    })
                }
            };
            let t_new = if lands { t_end } else { st.t + h_step };
            let failure = match attempt {
                Ok((y_new, norm, dense)) => {
                    if let Some(component) = y_new.iter().position(|v| !v.is_finite()) {
                        StepFailure::NonFinite {
                            stage: end_stage,
                            component,
                        }
                    } else if norm.is_nan() || norm > 1.0 {
                        StepFailure::ErrorTest { norm }
                    } else {
                        st.stats.rhs_evals += 1;
                        // The end point must be inside the domain too: it becomes the state.
                        match checked_rhs(sys, t_new, &y_new, end_stage) {
                            Ok(f_new) => {
                                let err = norm.max(1e-10);
                                let mut fac = SAFETY
                                    * err.powf(-PI_ALPHA / k)
                                    * st.err_prev.powf(PI_BETA / k);
                                fac = fac.clamp(FAC_MIN, FAC_MAX);
                                if st.last_rejected {
                                    fac = fac.min(1.0);
                                }
                                let mut h_next = h_step * fac;
                                if lands && h_step < h && fac >= 1.0 {
                                    // A step shortened to land on t_end says little about the
                                    // step size the solution allows: keep the longer one.
                                    h_next = h_next.max(h);
                                }
                                st.err_prev = norm.max(1e-4);
                                if st.settings.method == Method::Auto {
                                    let h_lambda = match (&frozen, &dense) {
                                        (Some(frozen), _) => {
                                            h_step * spectral_bound(&st.tolerances, frozen)
                                        }
                                        (None, StepDense::Dop853(step)) => step.h_lambda(&f_new),
                                        (None, _) => 0.0,
                                    };
                                    if st.auto.record(h_lambda) {
                                        // The controller's memory belongs to the other half.
                                        st.stats.switches += 1;
                                        st.err_prev = 1e-4;
                                    }
                                }
                                if family == Family::Dop853 {
                                    st.stats.explicit_steps += 1;
                                }
                                st.t = t_new;
                                st.y = y_new;
                                st.h = h_next;
                                st.last_rejected = false;
                                st.stats.steps += 1;
                                *f = f_new;
                                return Ok(dense);
                            }
                            Err(failure) => failure,
                        }
                    }
                }
                Err(failure) => failure,
            };
            let fac = match failure {
                StepFailure::ErrorTest { norm } => {
                    st.stats.rejected_error += 1;
                    if norm.is_finite() {
                        (SAFETY * norm.powf(-1.0 / k)).clamp(FAC_MIN, SAFETY)
                    } else {
                        FAC_MIN
                    }
                }
                _ => {
                    st.stats.rejected_domain += 1;
                    FAC_DOMAIN
                }
            };
            st.h = h_step * fac;
            st.last_rejected = true;
            // Below this, t + h rounds to (nearly) t: no further progress is possible.
            let h_min = (16.0 * f64::EPSILON * st.t.abs()).max(f64::MIN_POSITIVE);
            if st.h < h_min && st.h < remaining {
                return Err(SolveError::StepSizeUnderflow {
                    t: st.t,
                    h: st.h,
                    last: failure,
                });
            }
        }
    }

    /// Starting step size (Hairer, Nørsett & Wanner I, §II.4): an explicit-Euler probe of the
    /// solution's curvature, capped by the interval and h_max.
    fn initial_step(
        &mut self,
        sys: &(impl OdeSystem<N> + ?Sized),
        f0: &[f64; N],
        t_end: f64,
    ) -> f64 {
        let st = self.state;
        let span = (t_end - st.t).min(st.settings.h_max);
        let tol = st.tolerances;
        let rms = |v: &dyn Fn(usize) -> f64| {
            let sum: f64 = (0..N)
                .map(|i| (v(i) / (tol.atol[i] + tol.rtol * st.y[i].abs())).powi(2))
                .sum();
            (sum / N as f64).sqrt()
        };
        let d0 = rms(&|i| st.y[i]);
        let d1 = rms(&|i| f0[i]);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        }
        .min(span);
        let mut y1 = st.y;
        for i in 0..N {
            y1[i] += h0 * f0[i];
        }
        self.state.stats.rhs_evals += 1;
        let f1 = match checked_rhs(sys, st.t + h0, &y1, 0) {
            Ok(f1) => f1,
            Err(_) => return (0.1 * h0).max(f64::MIN_POSITIVE),
        };
        let d2 = rms(&|i| f1[i] - f0[i]) / h0;
        let p1 = (self.family().order() + 1) as f64;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / p1)
        };
        (100.0 * h0).min(h1).min(span).max(f64::MIN_POSITIVE)
    }
}

impl AutoSwitch {
    /// Records one accepted step's stiffness measure — DOP853's h·|λ| or Rodas5P's h·ρ — and
    /// returns whether the next step is taken with the other half.
    fn record(&mut self, h_lambda: f64) -> bool {
        if self.stiff {
            self.calm_steps = if h_lambda <= CALM_H_RHO {
                self.calm_steps.saturating_add(1)
            } else {
                0
            };
            if self.calm_steps >= CALM_STEPS_TO_SWITCH {
                *self = AutoSwitch::default();
                return true;
            }
        } else if h_lambda > dop853::STIFF_H_LAMBDA {
            self.calm_steps = 0;
            self.stiff_steps = self.stiff_steps.saturating_add(1);
            if self.stiff_steps >= STIFF_STEPS_TO_SWITCH {
                *self = AutoSwitch {
                    stiff: true,
                    ..AutoSwitch::default()
                };
                return true;
            }
        } else {
            self.calm_steps = self.calm_steps.saturating_add(1);
            // ≥, not ==: a restored state may carry any counts.
            if self.calm_steps >= CALM_STEPS_TO_CLEAR {
                self.stiff_steps = 0;
            }
        }
        false
    }
}

/// A bound on h·ρ(J)'s ρ, the spectral radius of the step's Jacobian: the largest row sum of
/// |J| in the error weights' scaling (D⁻¹|J|D, D = diag(atol_i + rtol·|y_i|)), which has J's
/// eigenvalues and measures every component in units of its tolerance.
fn spectral_bound<const N: usize>(tol: &Tolerances<N>, frozen: &Frozen<N>) -> f64 {
    let scale: [f64; N] = std::array::from_fn(|i| error_scale(tol, i, frozen.y[i], frozen.y[i]));
    (0..N)
        .map(|i| {
            (0..N)
                .map(|j| (frozen.jac[i][j] * scale[j]).abs())
                .sum::<f64>()
                / scale[i]
        })
        .fold(0.0, f64::max)
}

/// What an accepted step's continuous extension is made from.
enum StepDense<const N: usize> {
    /// A Rosenbrock step's extension (Rodas5P's; `None` for Rodas4).
    Rosenbrock(Option<Interpolant<N>>),
    /// A DOP853 step, whose extension costs three more evaluations of f: made only where an
    /// output time falls inside the step.
    Dop853(dop853::Step<N>),
}

/// The continuous extension of one accepted step.
enum Extension<const N: usize> {
    Rosenbrock(Interpolant<N>),
    Dop853(dop853::Dense<N>),
    /// DOP853's extension stages failed (left the domain): cubic Hermite interpolation of the
    /// step's end points and slopes, 3rd order, instead.
    Hermite(dop853::Hermite<N>),
}

impl<const N: usize> Extension<N> {
    fn at(&self, t: f64) -> [f64; N] {
        match self {
            Extension::Rosenbrock(p) => p.at(t),
            Extension::Dop853(p) => p.at(t),
            Extension::Hermite(p) => p.at(t),
        }
    }
}

/// The weight of component i in the error norm: atol_i + rtol·max(|y_i|, |y_new,i|).
pub(super) fn error_scale<const N: usize>(
    tol: &Tolerances<N>,
    i: usize,
    y: f64,
    y_new: f64,
) -> f64 {
    tol.atol[i] + tol.rtol * y.abs().max(y_new.abs())
}

/// RMS over components of err_i / (atol_i + rtol·max(|y_i|, |y_new,i|)).
fn error_norm<const N: usize>(
    tol: &Tolerances<N>,
    y: &[f64; N],
    y_new: &[f64; N],
    err: &[f64; N],
) -> f64 {
    let mut sum = 0.0;
    for i in 0..N {
        sum += (err[i] / error_scale(tol, i, y[i], y_new[i])).powi(2);
    }
    (sum / N as f64).sqrt()
}

/// Output times must be finite, non-decreasing and ≥ `start` (the integrator's time or a
/// simulation's): the first offending time is named.
pub fn check_time_grid(start: f64, times: &[f64]) -> Result<(), SolveError> {
    let mut previous = start;
    for (index, &value) in times.iter().enumerate() {
        if !value.is_finite() {
            return Err(SolveError::NonFiniteTime {
                name: "output time",
                value,
            });
        }
        if value < previous {
            return Err(if index == 0 {
                SolveError::EndBeforeCurrent {
                    t: previous,
                    t_end: value,
                }
            } else {
                SolveError::OutputTimesNotSorted {
                    index,
                    previous,
                    value,
                }
            });
        }
        previous = value;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = A y, A = [[−1, 2], [−2, −1]]: y(t) = e^{−t} R(−2t) y0 (a damped rotation).
    struct Rotation;
    impl OdeSystem<2> for Rotation {
        fn rhs(&self, _t: f64, y: &[f64; 2]) -> Result<[f64; 2], OutOfDomain> {
            Ok([-y[0] + 2.0 * y[1], -2.0 * y[0] - y[1]])
        }
    }
    fn rotation_exact(t: f64) -> [f64; 2] {
        // From y0 = (1, 1): no zero component, where the finite-difference Jacobian's
        // increment (√ε·max(|y_j|, √ε)) would be ε and the Jacobian rounding noise.
        let (s, c) = (2.0 * t).sin_cos();
        [(-t).exp() * (c + s), (-t).exp() * (c - s)]
    }

    /// y' = t·y (non-autonomous: ∂f/∂t enters the stages): y = e^{t²/2}.
    struct Growth;
    impl OdeSystem<2> for Growth {
        fn rhs(&self, t: f64, y: &[f64; 2]) -> Result<[f64; 2], OutOfDomain> {
            Ok([t * y[0], -t * y[1]])
        }
    }
    fn growth_exact(t: f64) -> [f64; 2] {
        [(0.5 * t * t).exp(), (-0.5 * t * t).exp()] // from y0 = (1, 1) at t = 0
    }

    /// Haff's law y' = −y^{8/5} (nonlinear): y = (1 + 0.6 t)^{−5/3}.
    struct Haff;
    impl OdeSystem<2> for Haff {
        fn rhs(&self, _t: f64, y: &[f64; 2]) -> Result<[f64; 2], OutOfDomain> {
            Ok([-y[0].powf(1.6), -0.1 * y[1].powf(1.6)])
        }
    }
    fn haff_exact(t: f64) -> [f64; 2] {
        [
            (1.0 + 0.6 * t).powf(-5.0 / 3.0),
            (1.0 + 0.06 * t).powf(-5.0 / 3.0),
        ]
    }

    /// Largest error of one Rodas5P step's continuous extension inside the step (θ = 0.1 …
    /// 0.9) from the exact y0 at t = 0 against the exact solution.
    fn interpolation_error(sys: &impl OdeSystem<2>, exact: fn(f64) -> [f64; 2], h: f64) -> f64 {
        let step = fixed_step(Method::Rodas5P, sys, 0.0, &exact(0.0), h).expect("step");
        let p = step
            .interpolant
            .expect("Rodas5P has a continuous extension");
        assert_eq!(p.at(0.0), exact(0.0), "θ = 0 is y0");
        assert_eq!(p.at(h), step.y, "θ = 1 is the step's y");
        (1..10)
            .map(|j| {
                let t = 0.1 * j as f64 * h;
                let (y, e) = (p.at(t), exact(t));
                (0..2).map(|i| (y[i] - e[i]).abs()).fold(0.0, f64::max)
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn rodas5p_continuous_extension_is_fourth_order() {
        // A 4th-order continuous extension has a local error O(h^5): halving h divides it by
        // ≈ 32. A 3rd-order one (a wrong coefficient) would give ≈ 16, a mere Hermite cubic ≈ 16.
        let problems: [(&dyn Fn(f64) -> f64, &str); 3] = [
            (
                &|h| interpolation_error(&Rotation, rotation_exact, h),
                "rotation",
            ),
            (&|h| interpolation_error(&Growth, growth_exact, h), "t·y"),
            (&|h| interpolation_error(&Haff, haff_exact, h), "Haff"),
        ];
        for (error, name) in problems {
            let (e1, e2, e3) = (error(0.2), error(0.1), error(0.05));
            let (r1, r2) = (e1 / e2, e2 / e3);
            assert!(
                r1 > 24.0 && r2 > 24.0 && e3 < 1e-7,
                "{name}: errors {e1:.3e}, {e2:.3e}, {e3:.3e} (ratios {r1:.1}, {r2:.1})"
            );
        }
    }

    #[test]
    fn interpolated_outputs_land_only_on_the_last_time() {
        let tol = Tolerances::uniform(1e-8, 1e-12).expect("valid");
        let times: Vec<f64> = (0..=200).map(|k| 0.05 * k as f64).collect();
        let mut landing = Integrator::new(0.0, haff_exact(0.0), tol).expect("start");
        let landed = landing.solve_at(&Haff, &times).expect("runs");
        let mut dense = Integrator::new(0.0, haff_exact(0.0), tol).expect("start");
        let interpolated = dense.solve_at_interpolated(&Haff, &times).expect("runs");
        assert_eq!(dense.t(), 10.0, "ends on the last time bit for bit");
        assert_eq!(
            interpolated[0],
            haff_exact(0.0),
            "a time at the start is the start"
        );
        assert_eq!(interpolated[200], dense.y(), "the last output is the state");
        assert!(
            dense.stats().steps * 2 < landing.stats().steps,
            "steps: {} interpolated, {} landing on 201 times",
            dense.stats().steps,
            landing.stats().steps
        );
        for (k, (yi, yl)) in interpolated.iter().zip(&landed).enumerate() {
            let e = haff_exact(times[k]);
            for i in 0..2 {
                let (err_i, err_l) = ((yi[i] - e[i]).abs() / e[i], (yl[i] - e[i]).abs() / e[i]);
                assert!(
                    err_i < 1e-7 && err_l < 1e-7,
                    "t = {}: relative errors {err_i:.2e} (interpolated), {err_l:.2e} (landing)",
                    times[k]
                );
            }
        }
        // The same validation as advance_through.
        let mut out = [[0.0; 2]; 2];
        assert!(matches!(
            dense.advance_through_interpolated(&Haff, &[11.0, 10.5], &mut out),
            Err(SolveError::OutputTimesNotSorted { index: 1, .. })
        ));
        assert!(matches!(
            dense.advance_through_interpolated(&Haff, &[9.0, 11.0], &mut out),
            Err(SolveError::EndBeforeCurrent { .. })
        ));
        assert_eq!(dense.t(), 10.0, "a refused call changes nothing");
    }

    #[test]
    fn rodas4_interpolated_lands_on_every_time() {
        let tol = Tolerances::uniform(1e-8, 1e-12).expect("valid");
        let settings = Settings {
            method: Method::Rodas4,
            ..Settings::default()
        };
        let times = [0.5, 1.0, 2.0];
        let mut a = Integrator::with_settings(0.0, haff_exact(0.0), tol, settings).expect("ok");
        let mut b = a;
        let ya = a.solve_at(&Haff, &times).expect("runs");
        let yb = b.solve_at_interpolated(&Haff, &times).expect("runs");
        assert_eq!(ya, yb);
        assert_eq!(a.state(), b.state());
    }
}
