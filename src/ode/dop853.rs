//! Dormand & Prince's explicit Runge–Kutta pair of order 8 with error estimators of orders 5
//! and 3, "DOP853" (Hairer, Nørsett & Wanner, Solving Ordinary Differential Equations I, 2nd ed.
//! 1993, §II.5 and §II.10, and their code DOP853), with its continuous extension of order 7
//! (three more stages, evaluated only for steps that cover an output time) and that code's
//! stiffness test. [`super::Integrator`] uses it for [`super::Method::Dop853`] and, while the
//! problem is not stiff, for [`super::Method::Auto`].
//!
//! The coefficients are the published ones (30 significant digits in the original code, here
//! rounded to the nearest f64, as SciPy's `dop853_coefficients.py` lists them too); the tests
//! below check them against the order conditions.

#![allow(clippy::needless_range_loop)] // index loops read like the sums they are

use super::solver::{checked_rhs, error_scale, StepFailure};
use super::{OdeSystem, Tolerances};

/// Stages of one step; stage 12 is f at the step's end (first same as last).
pub(super) const STAGES: usize = 12;
/// Stiffness test: an accepted step with h·|λ| above this sits within ≈ 25 % of DOP853's
/// stability limit on the negative real axis (≈ 6), i.e. stability, not accuracy, sets its
/// size. Hairer's code uses 6.1; on stiff kinetic scenes the accepted steps sit at h·|λ| ≈ 5–6.1
/// and that test rarely fires (examples/kinetic_integrator_scan: with 6.1 Auto needs 13 % more f
/// evaluations than Rodas5P over 200 random scenes, with 4.5 24 % fewer; docs/solver.md).
pub(super) const STIFF_H_LAMBDA: f64 = 4.5;

/// Stage times c_i (12 stages, then the 4 of the continuous extension: 12 = the end point).
const C: [f64; 16] = [
    0.0,
    0.05260015195876773,
    0.0789002279381516,
    0.1183503419072274,
    0.2816496580927726,
    0.3333333333333333,
    0.25,
    0.3076923076923077,
    0.6512820512820513,
    0.6,
    0.8571428571428571,
    1.0,
    1.0,
    0.1,
    0.2,
    0.7777777777777778,
];
/// Stage coefficients a_ij (row i, j < i).
const A: [[f64; 16]; 16] = [
    [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ],
    [
        0.05260015195876773,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.0197250569845379,
        0.0591751709536137,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.02958758547680685,
        0.0,
        0.08876275643042054,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.2413651341592667,
        0.0,
        -0.8845494793282861,
        0.924834003261792,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037037037037037035,
        0.0,
        0.0,
        0.17082860872947386,
        0.12546768756682242,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.037109375,
        0.0,
        0.0,
        0.17025221101954405,
        0.06021653898045596,
        -0.017578125,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03709200011850479,
        0.0,
        0.0,
        0.17038392571223998,
        0.10726203044637328,
        -0.015319437748624402,
        0.008273789163814023,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.6241109587160757,
        0.0,
        0.0,
        -3.3608926294469414,
        -0.868219346841726,
        27.59209969944671,
        20.154067550477894,
        -43.48988418106996,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.47766253643826434,
        0.0,
        0.0,
        -2.4881146199716677,
        -0.590290826836843,
        21.230051448181193,
        15.279233632882423,
        -33.28821096898486,
        -0.020331201708508627,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        -0.9371424300859873,
        0.0,
        0.0,
        5.186372428844064,
        1.0914373489967295,
        -8.149787010746927,
        -18.52006565999696,
        22.739487099350505,
        2.4936055526796523,
        -3.0467644718982196,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        2.273310147516538,
        0.0,
        0.0,
        -10.53449546673725,
        -2.0008720582248625,
        -17.9589318631188,
        27.94888452941996,
        -2.8589982771350235,
        -8.87285693353063,
        12.360567175794303,
        0.6433927460157636,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.054293734116568765,
        0.0,
        0.0,
        0.0,
        0.0,
        4.450312892752409,
        1.8915178993145003,
        -5.801203960010585,
        0.3111643669578199,
        -0.1521609496625161,
        0.20136540080403034,
        0.04471061572777259,
        0.0,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.056167502283047954,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.25350021021662483,
        -0.2462390374708025,
        -0.12419142326381637,
        0.15329179827876568,
        0.00820105229563469,
        0.007567897660545699,
        -0.008298,
        0.0,
        0.0,
        0.0,
    ],
    [
        0.03183464816350214,
        0.0,
        0.0,
        0.0,
        0.0,
        0.028300909672366776,
        0.053541988307438566,
        -0.05492374857139099,
        0.0,
        0.0,
        -0.00010834732869724932,
        0.0003825710908356584,
        -0.00034046500868740456,
        0.1413124436746325,
        0.0,
        0.0,
    ],
    [
        -0.42889630158379194,
        0.0,
        0.0,
        0.0,
        0.0,
        -4.697621415361164,
        7.683421196062599,
        4.06898981839711,
        0.3567271874552811,
        0.0,
        0.0,
        0.0,
        -0.0013990241651590145,
        2.9475147891527724,
        -9.15095847217987,
        0.0,
    ],
];
/// Weights of the 8th-order solution: row 12 of `A` (stage 12 is f at the solution).
const B: [f64; STAGES] = {
    let mut b = [0.0; STAGES];
    let mut i = 0;
    while i < STAGES {
        b[i] = A[STAGES][i];
        i += 1;
    }
    b
};
/// Weights of the 3rd-order error estimate.
const E3: [f64; 12] = [
    -0.18980075407240762,
    0.0,
    0.0,
    0.0,
    0.0,
    4.450312892752409,
    1.8915178993145003,
    -5.801203960010585,
    -0.4226823213237919,
    -0.1521609496625161,
    0.20136540080403034,
    0.02265179219836082,
];
/// Weights of the 5th-order error estimate.
const E5: [f64; 12] = [
    0.01312004499419488,
    0.0,
    0.0,
    0.0,
    0.0,
    -1.2251564463762044,
    -0.4957589496572502,
    1.6643771824549864,
    -0.35032884874997366,
    0.3341791187130175,
    0.08192320648511571,
    -0.022355307863886294,
];
/// Coefficients of the continuous extension's last four terms.
const D: [[f64; 16]; 4] = [
    [
        -8.428938276109013,
        0.0,
        0.0,
        0.0,
        0.0,
        0.5667149535193777,
        -3.0689499459498917,
        2.38466765651207,
        2.117034582445028,
        -0.871391583777973,
        2.2404374302607883,
        0.6315787787694688,
        -0.08899033645133331,
        18.148505520854727,
        -9.194632392478356,
        -4.436036387594894,
    ],
    [
        10.427508642579134,
        0.0,
        0.0,
        0.0,
        0.0,
        242.28349177525817,
        165.20045171727028,
        -374.5467547226902,
        -22.113666853125306,
        7.733432668472264,
        -30.674084731089398,
        -9.332130526430229,
        15.697238121770845,
        -31.139403219565178,
        -9.35292435884448,
        35.81684148639408,
    ],
    [
        19.985053242002433,
        0.0,
        0.0,
        0.0,
        0.0,
        -387.0373087493518,
        -189.17813819516758,
        527.8081592054236,
        -11.57390253995963,
        6.8812326946963,
        -1.0006050966910838,
        0.7777137798053443,
        -2.778205752353508,
        -60.19669523126412,
        84.32040550667716,
        11.99229113618279,
    ],
    [
        -25.69393346270375,
        0.0,
        0.0,
        0.0,
        0.0,
        -154.18974869023643,
        -231.5293791760455,
        357.6391179106141,
        93.40532418362432,
        -37.45832313645163,
        104.0996495089623,
        29.8402934266605,
        -43.53345659001114,
        96.32455395918828,
        -39.17726167561544,
        -149.72683625798564,
    ],
];

/// One DOP853 step of size h from (t, y0), f0 = f(t, y0): the solution and what the error
/// estimate, the stiffness test and the continuous extension need.
#[derive(Clone, Copy, Debug)]
pub(super) struct Step<const N: usize> {
    t: f64,
    h: f64,
    y0: [f64; N],
    /// The 8th-order solution at t + h.
    pub(super) y: [f64; N],
    /// Stage derivatives k_0 … k_11 (k_0 = f0).
    k: [[f64; N]; STAGES],
    /// The argument of stage 11 (c = 1), for the stiffness test.
    y_stage11: [f64; N],
}

/// The 12 stages of one step (11 evaluations of f; `rhs_evals` counts them). A stage that
/// leaves the domain or is non-finite fails the step with that stage's number.
pub(super) fn step<const N: usize>(
    sys: &(impl OdeSystem<N> + ?Sized),
    t: f64,
    y0: &[f64; N],
    f0: &[f64; N],
    h: f64,
    rhs_evals: &mut u64,
) -> Result<Step<N>, StepFailure> {
    let mut k = [[0.0; N]; STAGES];
    k[0] = *f0;
    let mut ys = *y0;
    for s in 1..STAGES {
        ys = combination(y0, h, &A[s][..s], &k[..s]);
        *rhs_evals += 1;
        k[s] = checked_rhs(sys, t + C[s] * h, &ys, s)?;
    }
    let y = combination(y0, h, &B, &k);
    Ok(Step {
        t,
        h,
        y0: *y0,
        y,
        k,
        y_stage11: ys,
    })
}

/// y0 + h·Σ_j w_j k_j.
fn combination<const N: usize>(y0: &[f64; N], h: f64, w: &[f64], k: &[[f64; N]]) -> [f64; N] {
    let mut sum = [0.0; N];
    for (&wj, kj) in w.iter().zip(k) {
        if wj != 0.0 {
            for i in 0..N {
                sum[i] += wj * kj[i];
            }
        }
    }
    std::array::from_fn(|i| y0[i] + h * sum[i])
}

impl<const N: usize> Step<N> {
    /// DOP853's error norm: with e5, e3 the 5th- and 3rd-order estimates scaled per component
    /// (atol_i + rtol·max(|y0_i|, |y_i|)), |h|·‖e5‖² / √(N (‖e5‖² + 0.01 ‖e3‖²)). It behaves like
    /// the 5th-order estimate where that is small and is O(h^8) as h → 0, so the controller uses
    /// the exponent 1/8.
    pub(super) fn error_norm(&self, tol: &Tolerances<N>) -> f64 {
        let (mut e5_sq, mut e3_sq) = (0.0, 0.0);
        for i in 0..N {
            let sc = error_scale(tol, i, self.y0[i], self.y[i]);
            let (mut e5, mut e3) = (0.0, 0.0);
            for s in 0..STAGES {
                e5 += E5[s] * self.k[s][i];
                e3 += E3[s] * self.k[s][i];
            }
            e5_sq += (e5 / sc).powi(2);
            e3_sq += (e3 / sc).powi(2);
        }
        let denominator = e5_sq + 0.01 * e3_sq;
        let denominator = if denominator > 0.0 { denominator } else { 1.0 };
        self.h.abs() * e5_sq / (N as f64 * denominator).sqrt()
    }

    /// The stiffness test's h·|λ|: h‖f(t + h, y) − k_11‖ / ‖y − y_stage11‖ (both points at
    /// t + h), an estimate of h times the dominant eigenvalue of ∂f/∂y along the step. 0 where
    /// the two points coincide.
    pub(super) fn h_lambda(&self, f_end: &[f64; N]) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..N {
            num += (f_end[i] - self.k[STAGES - 1][i]).powi(2);
            den += (self.y[i] - self.y_stage11[i]).powi(2);
        }
        if den > 0.0 {
            self.h.abs() * (num / den).sqrt()
        } else {
            0.0
        }
    }

    /// The 5th-order error estimate h·Σ e5_s k_s (unscaled), O(h^6).
    pub(super) fn error_estimate_5(&self) -> [f64; N] {
        let zero = [0.0; N];
        combination(&zero, self.h, &E5, &self.k)
    }

    /// Cubic Hermite interpolation of the step's end points and slopes (`f_end` = f at the
    /// end), for where the continuous extension's stages fail.
    pub(super) fn hermite(&self, f_end: &[f64; N]) -> Hermite<N> {
        Hermite {
            t0: self.t,
            h: self.h,
            y0: self.y0,
            y1: self.y,
            f0: self.k[0],
            f1: *f_end,
        }
    }

    /// The continuous extension of order 7 over the step (three more evaluations of f;
    /// `f_end` = f(t + h, y), the step's stage 12).
    pub(super) fn dense(
        &self,
        sys: &(impl OdeSystem<N> + ?Sized),
        f_end: &[f64; N],
        rhs_evals: &mut u64,
    ) -> Result<Dense<N>, StepFailure> {
        let mut k = [[0.0; N]; 16];
        k[..STAGES].copy_from_slice(&self.k);
        k[STAGES] = *f_end;
        for s in STAGES + 1..16 {
            let ys = combination(&self.y0, self.h, &A[s][..s], &k[..s]);
            *rhs_evals += 1;
            k[s] = checked_rhs(sys, self.t + C[s] * self.h, &ys, s)?;
        }
        let mut coef = [[0.0; N]; 7];
        for i in 0..N {
            let dy = self.y[i] - self.y0[i];
            coef[0][i] = dy;
            coef[1][i] = self.h * self.k[0][i] - dy;
            coef[2][i] = 2.0 * dy - self.h * (f_end[i] + self.k[0][i]);
        }
        for (r, d) in D.iter().enumerate() {
            coef[3 + r] = combination(&[0.0; N], self.h, d, &k);
        }
        Ok(Dense {
            t0: self.t,
            h: self.h,
            y0: self.y0,
            coef,
        })
    }
}

/// DOP853's continuous extension of one step: with θ = (t − t0)/h,
/// y = y0 + θ(c0 + (1 − θ)(c1 + θ(c2 + (1 − θ)(c3 + θ(c4 + (1 − θ)(c5 + θ c6)))))),
/// exactly y0 at θ = 0 and the step's solution at θ = 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Dense<const N: usize> {
    t0: f64,
    h: f64,
    y0: [f64; N],
    coef: [[f64; N]; 7],
}

impl<const N: usize> Dense<N> {
    pub(super) fn at(&self, t: f64) -> [f64; N] {
        let theta = (t - self.t0) / self.h;
        let theta1 = 1.0 - theta;
        std::array::from_fn(|i| {
            let mut v = self.coef[6][i];
            for r in (0..6).rev() {
                v = self.coef[r][i] + v * if r % 2 == 0 { theta1 } else { theta };
            }
            self.y0[i] + theta * v
        })
    }
}

/// Cubic Hermite interpolation over one step: exact at both ends, slopes f0, f1 there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Hermite<const N: usize> {
    t0: f64,
    h: f64,
    y0: [f64; N],
    y1: [f64; N],
    f0: [f64; N],
    f1: [f64; N],
}

impl<const N: usize> Hermite<N> {
    pub(super) fn at(&self, t: f64) -> [f64; N] {
        let theta = (t - self.t0) / self.h;
        let (t2, t3) = (theta * theta, theta * theta * theta);
        let (h00, h10, h01, h11) = (
            2.0 * t3 - 3.0 * t2 + 1.0,
            t3 - 2.0 * t2 + theta,
            -2.0 * t3 + 3.0 * t2,
            t3 - t2,
        );
        std::array::from_fn(|i| {
            h00 * self.y0[i] + self.h * (h10 * self.f0[i] + h11 * self.f1[i]) + h01 * self.y1[i]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::OutOfDomain;

    #[test]
    fn coefficients_satisfy_the_row_sum_and_quadrature_conditions() {
        for s in 1..16 {
            let row: f64 = A[s][..s].iter().sum();
            assert!(
                (row - C[s]).abs() < 1e-14,
                "row {s}: Σa = {row}, c = {}",
                C[s]
            );
        }
        // Σ b_i c_i^(q−1) = 1/q up to the order, 8.
        for q in 1..=8 {
            let sum: f64 = (0..STAGES).map(|i| B[i] * C[i].powi(q - 1)).sum();
            assert!((sum - 1.0 / f64::from(q)).abs() < 1e-14, "q = {q}: {sum}");
        }
        // Both error estimates vanish on y' = const.
        assert!(E5.iter().sum::<f64>().abs() < 1e-14);
        assert!(E3.iter().sum::<f64>().abs() < 1e-14);
    }

    /// y' = y·cos t, y = e^{sin t}.
    struct Smooth;
    impl OdeSystem<1> for Smooth {
        fn rhs(&self, t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
            Ok([y[0] * t.cos()])
        }
    }
    fn exact(t: f64) -> f64 {
        t.sin().exp()
    }

    /// One step of Smooth from its exact solution at t0, and f at the step's end.
    fn exact_step(t0: f64, h: f64) -> (Step<1>, [f64; 1]) {
        let y0 = [exact(t0)];
        let f0 = Smooth.rhs(t0, &y0).expect("rhs");
        let step = step(&Smooth, t0, &y0, &f0, h, &mut 0).expect("step");
        let f_end = Smooth.rhs(t0 + h, &step.y).expect("rhs");
        (step, f_end)
    }

    #[test]
    fn one_step_has_local_error_of_order_9_and_its_extension_of_order_8() {
        let t0 = 0.3;
        let local = |h: f64| {
            let (step, f_end) = exact_step(t0, h);
            let dense = step.dense(&Smooth, &f_end, &mut 0).expect("extension");
            let mid = t0 + 0.37 * h;
            (
                (step.y[0] - exact(t0 + h)).abs(),
                (dense.at(mid)[0] - exact(mid)).abs(),
                (dense.at(t0 + h)[0] - step.y[0]).abs(),
            )
        };
        let (e1, d1, end1) = local(0.4);
        let (e2, d2, _) = local(0.2);
        let order = (e1 / e2).log2();
        let dense_order = (d1 / d2).log2();
        // Pre-asymptotic ratios scatter by about one order around p + 1.
        assert!(order > 8.0 && order < 10.5, "local error order {order:.2}");
        assert!(
            dense_order > 7.0 && dense_order < 9.5,
            "extension order {dense_order:.2}"
        );
        assert!(
            end1 < 1e-15,
            "extension at θ = 1 is the step's solution: {end1:e}"
        );
    }

    #[test]
    fn hermite_fallback_is_exact_at_the_ends_and_third_order_inside() {
        let t0 = 0.3;
        let err = |h: f64| {
            let (step, f_end) = exact_step(t0, h);
            let p = step.hermite(&f_end);
            assert_eq!(p.at(t0)[0], exact(t0));
            assert!((p.at(t0 + h)[0] - step.y[0]).abs() < 1e-15);
            (p.at(t0 + 0.5 * h)[0] - exact(t0 + 0.5 * h)).abs()
        };
        let order = (err(0.2) / err(0.1)).log2();
        assert!(
            order > 3.5 && order < 4.6,
            "Hermite local error order {order:.2}"
        );
    }

    #[test]
    fn stiffness_test_measures_h_lambda_of_a_linear_decay() {
        // y' = −λ y: f(y_end) − f(y_stage11) = −λ (y_end − y_stage11), so h|λ| exactly.
        struct Decay;
        impl OdeSystem<1> for Decay {
            fn rhs(&self, _t: f64, y: &[f64; 1]) -> Result<[f64; 1], OutOfDomain> {
                Ok([-50.0 * y[0]])
            }
        }
        let y0 = [1.0];
        let f0 = Decay.rhs(0.0, &y0).expect("rhs");
        let step = step(&Decay, 0.0, &y0, &f0, 0.1, &mut 0).expect("step");
        let f_end = Decay.rhs(0.1, &step.y).expect("rhs");
        let h_lambda = step.h_lambda(&f_end);
        assert!((h_lambda - 5.0).abs() < 1e-9, "h|λ| = {h_lambda}");
    }
}
