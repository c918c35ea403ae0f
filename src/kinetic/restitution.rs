//! The viscoelastic restitution coefficient ε(g) of the paper's contact law (section "Granular MD
//! simulations"): the relative coordinate ξ of two unit-mass monomers obeys
//! ξ'' = −2Eξ^{3/2} − 2Dξ^{1/2}ξ', ξ(0) = 0, ξ'(0) = g, and ε = −ξ'(t_end)/g at the first return to
//! ξ = 0 (no clamping of the attractive end of the force; docs/kinetic-restitution-law.md).
//!
//! Scaling ξ = (g²/E)^{2/5} X, t = (g²/E)^{2/5} s/g gives X'' = −2X^{3/2} − 2δ X^{1/2} X' with the
//! single parameter δ = D g^{1/5} E^{−3/5}: ε = F(δ) is universal. F is computed by integrating
//! the scaled ODE (analytic variables at both ends, RK4 with Richardson extrapolation) and
//! tabulated on piecewise Chebyshev panels shared by the whole process (each computed once, on
//! first use: a lazily evaluated constant); nothing depends on E or D but the factor that turns
//! g into δ, which the callers take from the parameters.
//!
//! Oblique impacts (docs/kinetic-oblique-contacts.md): the centrifugal force of the pair's
//! rotation adds −λ(1 − ξX)^{−3} to the scaled equation ([`oblique_collision`]); the model keeps
//! it to first order through the sensitivities H_k ([`centrifugal_sensitivities`]) and their
//! hemisphere moments M_k ([`RestitutionTable::centrifugal_moments`]), tabulated like ε.
//!
//! Series: ε = 1 − C₁ A κ^{2/5} g^{1/5} + …, with A = 2D/(3E), κ = (3/2)^{5/2}E/m_eff, m_eff = ½,
//! C₁ = √π Γ(3/5)/(2^{1/5} 5^{2/5} Γ(21/10)); A κ^{2/5} = 2^{2/5} D E^{−3/5}, so the leading
//! coefficient is C_ε = C₁ 2^{2/5} δ/g^{1/5} (1.4453 for E = 278, D = 27.8).

use super::quad::GaussLegendre;
use std::sync::OnceLock;

/// C₁ = √π Γ(3/5) / (2^{1/5} 5^{2/5} Γ(21/10)) of the viscoelastic series (Ramírez et al. 1999).
pub fn series_c1() -> f64 {
    std::f64::consts::PI.sqrt() * libm::tgamma(0.6)
        / (2f64.powf(0.2) * 5f64.powf(0.4) * libm::tgamma(2.1))
}

/// δ/g^{1/5} = D E^{−3/5} for monomers (the scaled damping per unit g^{1/5}).
pub fn delta_per_g15(elastic: f64, dissipative: f64) -> f64 {
    dissipative * elastic.powf(-0.6)
}

/// C_ε of ε = 1 − C_ε g^{1/5} for monomers, from E and D.
pub fn series_coefficient(elastic: f64, dissipative: f64) -> f64 {
    series_c1() * 2f64.powf(0.4) * delta_per_g15(elastic, dissipative)
}

/// I = ∫₀¹ dx/√(1 − x^{5/2}) = (2/5) B(2/5, 1/2) of the elastic Hertz contact duration
/// τ_H(g) = 2 I ξ_max/g, ξ_max = (5 m_eff g²/(4E))^{2/5} (two monomers, m_eff = ½; the MD's
/// `hertz_contact_duration`).
const HERTZ_HALF_INTEGRAL: f64 = 1.471_636_098_8;

/// The elastic Hertz contact duration of two monomers averaged over the impact speeds of a
/// Maxwellian gas at temperature T (flux-weighted normal speeds, density g/(2T) e^{−g²/(4T)}):
/// ⟨τ_H⟩ = 2 I (5/(8E))^{2/5} ⟨g^{−1/5}⟩, ⟨g^{−1/5}⟩ = (4T)^{−1/10} Γ(9/10)
/// (docs/kinetic-contact-duration.md). Returned as the coefficient c with ⟨τ_H⟩ = c T^{−1/10}.
pub fn mean_hertz_duration_coefficient(elastic: f64) -> f64 {
    2.0 * HERTZ_HALF_INTEGRAL
        * (5.0 / (8.0 * elastic)).powf(0.4)
        * libm::tgamma(0.9)
        * 4f64.powf(-0.1)
}

/// Result of one scaled pair collision.
#[derive(Clone, Copy, Debug)]
pub struct ScaledCollision {
    /// ε = F(δ).
    pub epsilon: f64,
    /// G = (1 − ε)/δ, accurate also as δ → 0 (from the dissipated energy, not from 1 − ε).
    pub loss_per_delta: f64,
}

type State = [f64; 3]; // X (or w), V, K = ∫ √X V² dt

fn rk4_step<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    x: f64,
    y: &[f64; N],
    h: f64,
) -> [f64; N] {
    let add = |a: &[f64; N], b: &[f64; N], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
    let k1 = f(x, y);
    let k2 = f(x + 0.5 * h, &add(y, &k1, 0.5 * h));
    let k3 = f(x + 0.5 * h, &add(y, &k2, 0.5 * h));
    let k4 = f(x + h, &add(y, &k3, h));
    std::array::from_fn(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

fn rk4<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    x0: f64,
    x1: f64,
    y0: [f64; N],
    n: usize,
) -> [f64; N] {
    let h = (x1 - x0) / n as f64;
    let mut y = y0;
    for i in 0..n {
        y = rk4_step(f, x0 + i as f64 * h, &y, h);
    }
    y
}

/// RK4 with n and 2n steps, Richardson-extrapolated (error O(h⁵) for smooth problems).
fn rk4_richardson<const N: usize>(
    f: &impl Fn(f64, &[f64; N]) -> [f64; N],
    x0: f64,
    x1: f64,
    y0: [f64; N],
    n: usize,
) -> [f64; N] {
    let a = rk4(f, x0, x1, y0, n);
    let b = rk4(f, x0, x1, y0, 2 * n);
    std::array::from_fn(|i| b[i] + (b[i] - a[i]) / 15.0)
}

/// Integrates one scaled collision X'' = −2X^{3/2} − 2δX^{1/2}X', X(0) = 0, X'(0) = 1.
///
/// The right-hand side is not smooth in X at X = 0 (X^{1/2}), which would cost RK4 its order, so
/// the contact is split in three phases whose variables keep everything analytic:
/// A: compression from w = √X = 0 until V has fallen to ½, with w as independent variable
///    (dV/dw = −4w⁴/V − 4δw²);
/// B: through maximum compression until X is back below X_A, in time (X bounded away from 0);
/// C: the end of restitution from w_B down to 0, again in w (V < 0 there).
/// Each phase is RK4 with Richardson extrapolation; the switch points come from a coarse first
/// pass. K = ∫ √X V² dt is carried along: ½(1 − ε²) = 2δK. If the separation velocity reaches 0
/// before contact ends (a sticking pair, δ ≫ 1) the result is ε = 0.
pub fn scaled_collision(delta: f64, steps: usize) -> ScaledCollision {
    collision_with(delta, steps, |_| 0.0, None).0
}

/// Where the phases of [`collision_with`] meet: the end w_A of phase A and the duration t_B
/// of phase B.
#[derive(Clone, Copy, Debug)]
struct PhaseSwitches {
    w_a: f64,
    t_b: f64,
}

/// [`scaled_collision`] with a conservative extra acceleration `extra`(X) added to
/// X'' = −2X^{3/2} − 2δX^{1/2}X'. A force with a potential leaves ½(1 − ε²) = 2δK intact (the
/// potential is the same at both ends of the contact), so ε comes from the dissipated energy as
/// before.
///
/// The switch points come from coarse passes unless `given`; the ones used are returned (`None`
/// for a sticking pair). Difference quotients in a parameter of `extra` reuse them, so that the
/// discretisation does not jump between the perturbed collisions.
fn collision_with(
    delta: f64,
    steps: usize,
    extra: impl Fn(f64) -> f64,
    given: Option<PhaseSwitches>,
) -> (ScaledCollision, Option<PhaseSwitches>) {
    // dV/dw = (dV/dt)/(dw/dt) with dw/dt = V/(2w).
    let in_w = |w: f64, y: &State| -> State {
        let v = y[1];
        [
            0.0,
            -4.0 * w * w * (w * w / v + delta) + 2.0 * w * extra(w * w) / v,
            2.0 * w * w * v,
        ]
    };
    let in_t = |_t: f64, y: &State| -> State {
        let (x, v) = (y[0].max(0.0), y[1]);
        let sx = x.sqrt();
        [v, -2.0 * sx * (x + delta * v) + extra(x), sx * v * v]
    };
    let stuck = (
        ScaledCollision {
            epsilon: 0.0,
            loss_per_delta: if delta > 0.0 {
                1.0 / delta
            } else {
                f64::INFINITY
            },
        },
        None,
    );
    let w_a = match given {
        Some(sw) => sw.w_a,
        None => {
            // Coarse pass: w_A where V falls below ½ (the elastic w_max is (5/8)^{1/5} ≈ 0.91).
            let hw = 1.0 / steps as f64;
            let (mut w_a, mut y) = (0.0, [0.0, 1.0, 0.0]);
            loop {
                let next = rk4_step(&in_w, w_a, &y, hw);
                if next[1] < 0.5 || w_a > 10.0 {
                    break;
                }
                y = next;
                w_a += hw;
            }
            w_a
        }
    };
    let a = rk4_richardson(&in_w, 0.0, w_a, [0.0, 1.0, 0.0], steps);
    let x_a = w_a * w_a;
    let t_b = match given {
        Some(sw) => sw.t_b,
        None => {
            // Coarse pass for t_B: X back below X_A with V < 0.
            let ht = 4.0 / steps as f64;
            let (mut t_b, mut y) = (0.0, [x_a, a[1], a[2]]);
            loop {
                let next = rk4_step(&in_t, t_b, &y, ht);
                if (next[1] < 0.0 && next[0] < x_a) || next[0] <= 0.0 || t_b > 1e3 {
                    break;
                }
                y = next;
                t_b += ht;
            }
            if y[1] >= 0.0 {
                return stuck;
            }
            t_b
        }
    };
    let b = rk4_richardson(&in_t, 0.0, t_b, [x_a, a[1], a[2]], steps);
    if b[1] >= 0.0 {
        return stuck;
    }
    let w_b = b[0].max(0.0).sqrt();
    // Phase C, guarding against a sticking pair (V → 0⁻).
    let mut probe = [0.0, b[1], b[2]];
    let hc = w_b / steps as f64;
    for i in 0..steps {
        probe = rk4_step(&in_w, w_b - i as f64 * hc, &probe, -hc);
        if probe[1] >= -1e-12 {
            return stuck;
        }
    }
    let end = rk4_richardson(&in_w, w_b, 0.0, [0.0, b[1], b[2]], steps);
    let epsilon = -end[1];
    // ½(1 − ε²) = 2δK  ⇒  (1 − ε)/δ = 4K/(1 + ε)
    (
        ScaledCollision {
            epsilon,
            loss_per_delta: 4.0 * end[2] / (1.0 + epsilon),
        },
        Some(PhaseSwitches { w_a, t_b }),
    )
}

/// One oblique collision (docs/kinetic-oblique-contacts.md): the relative motion of two
/// frictionless spheres in contact is planar with conserved angular momentum, and its radial
/// part carries the centrifugal acceleration g_t²/r³. Scaled as [`scaled_collision`] with the
/// normal speed g_n, it is X'' = −2X^{3/2} − 2δX^{1/2}X' − λ(1 − ξX)^{−3}, with
/// λ = (g_t/g_n)² ξ and ξ = (g_n²/E)^{2/5} (the overlap scale over the diameter). ε is the ratio
/// of the normal speeds at separation and at contact (the tangential speed is the same at both,
/// r being the same).
pub fn oblique_collision(delta: f64, lambda: f64, overlap: f64, steps: usize) -> ScaledCollision {
    collision_with(
        delta,
        steps,
        |x| -lambda / (1.0 - overlap * x).powi(3),
        None,
    )
    .0
}

/// Terms kept of the centrifugal series (1 − ξX)^{−3} = Σ_k c_k (ξX)^k, c_k = (k+1)(k+2)/2,
/// in the oblique-contact correction: k = 0, 1, 2 (the first left out, 10 ξ³X³, is ≤ 0.7 % of
/// the centrifugal force at ξX ≤ 0.09, a head-on contact at g_n = 1 and E = 278).
pub const CENTRIFUGAL_TERMS: usize = 3;

/// Where the oblique-contact correction is faded out: fully kept for δ ≤ 8 (ε(8) = 4e-5),
/// none from δ = 16 (ε = 1.2e-6), with the smoothstep 1 − (35t⁴ − 84t⁵ + 70t⁶ − 20t⁷),
/// t = (δ − 8)/8, in between (continuous with three derivatives at both ends, so the tables
/// interpolate it like the rest). Such contacts nearly stick and the correction is negligible
/// (δH_0 = 6e-4 at δ = 8, 1.6e-5 at 20, against 1 − ε² = 1), and beyond δ ≈ 12 the 600-step
/// collisions no longer resolve H_k (rel. error 3e-7 at 12, 1e-4 at 20, 3e-2 at 32; both from
/// `cargo run --release --example oblique_first_order`).
const FADE_START: f64 = 8.0;
const FADE_END: f64 = 16.0;

/// The fade of [`FADE_START`] … [`FADE_END`]: 1 below, 0 above.
fn fade(delta: f64) -> f64 {
    if delta <= FADE_START {
        1.0
    } else if delta >= FADE_END {
        0.0
    } else {
        let t = (delta - FADE_START) / (FADE_END - FADE_START);
        let t4 = t * t * t * t;
        1.0 - t4 * (35.0 - 84.0 * t + 70.0 * t * t - 20.0 * t * t * t)
    }
}

/// [`centrifugal_sensitivities`] at the table's accuracy, faded out for nearly sticking pairs
/// ([`FADE_START`]): the H_k that the tables and their direct check use.
fn faded_sensitivities(delta: f64) -> [f64; CENTRIFUGAL_TERMS] {
    match fade(delta) {
        0.0 => [0.0; CENTRIFUGAL_TERMS],
        f => centrifugal_sensitivities(delta, TABLE_STEPS).map(|h| f * h),
    }
}

/// H_k(δ) = (∂ε²/∂λ)/δ at λ = 0 for the perturbation X'' += −λ c_k X^k (one term of the
/// centrifugal series, see [`CENTRIFUGAL_TERMS`]): the first-order response of ε² to an oblique
/// impact. See [`centrifugal_sensitivities`], which gives all k at once.
pub fn centrifugal_sensitivity(delta: f64, k: usize, steps: usize) -> f64 {
    centrifugal_sensitivities(delta, steps)[k]
}

/// Forcing c_k X^k of term k of the centrifugal series, c_k = (k+1)(k+2)/2.
fn centrifugal_force(k: usize, x: f64) -> f64 {
    ((k + 1) * (k + 2) / 2) as f64 * x.powi(k as i32)
}

/// H_k(δ) for every k < [`CENTRIFUGAL_TERMS`]. From ε² = 1 − 4δK, H_k = −4 ∂K/∂λ_k, with the
/// ∂K/∂λ_k from the variational equations integrated alongside the head-on collision on its own
/// phases and switch points (so as accurate as ε itself; a sticking pair gives 0).
pub fn centrifugal_sensitivities(delta: f64, steps: usize) -> [f64; CENTRIFUGAL_TERMS] {
    const M: usize = CENTRIFUGAL_TERMS;
    let Some(PhaseSwitches { w_a, t_b }) = collision_with(delta, steps, |_| 0.0, None).1 else {
        return [0.0; M];
    };
    // In w (phases A and C), y = [V, K, ∂V/∂λ_k…, ∂K/∂λ_k…] at λ = 0, from
    // dV/dw = −4w²(w²/V + δ) − 2wλ s_k(w²)/V and dK/dw = 2w²V.
    let in_w = |w: f64, y: &[f64; 2 + 2 * M]| -> [f64; 2 + 2 * M] {
        let v = y[0];
        let w2 = w * w;
        let mut out = [0.0; 2 + 2 * M];
        out[0] = -4.0 * w2 * (w2 / v + delta);
        out[1] = 2.0 * w2 * v;
        for k in 0..M {
            let dv = y[2 + k];
            out[2 + k] = 4.0 * w2 * w2 / (v * v) * dv - 2.0 * w * centrifugal_force(k, w2) / v;
            out[2 + M + k] = 2.0 * w2 * dv;
        }
        out
    };
    // In t (phase B), y = [X, V, K, ∂X/∂λ_k…, ∂V/∂λ_k…, ∂K/∂λ_k…], from
    // V' = −2√X(X + δV) − λ s_k(X).
    let in_t = |_t: f64, y: &[f64; 3 + 3 * M]| -> [f64; 3 + 3 * M] {
        let (x, v) = (y[0].max(0.0), y[1]);
        let sx = x.sqrt();
        let mut out = [0.0; 3 + 3 * M];
        out[0] = v;
        out[1] = -2.0 * sx * (x + delta * v);
        out[2] = sx * v * v;
        for k in 0..M {
            let (dx, dv) = (y[3 + k], y[3 + M + k]);
            out[3 + k] = dv;
            out[3 + M + k] =
                -(3.0 * sx + delta * v / sx) * dx - 2.0 * delta * sx * dv - centrifugal_force(k, x);
            out[3 + 2 * M + k] = 0.5 * v * v / sx * dx + 2.0 * sx * v * dv;
        }
        out
    };
    let mut start_a = [0.0; 2 + 2 * M];
    start_a[0] = 1.0;
    let a = rk4_richardson(&in_w, 0.0, w_a, start_a, steps);
    let mut start_b = [0.0; 3 + 3 * M];
    start_b[0] = w_a * w_a;
    start_b[1] = a[0];
    start_b[2] = a[1];
    start_b[3 + M..3 + 2 * M].copy_from_slice(&a[2..2 + M]);
    start_b[3 + 2 * M..].copy_from_slice(&a[2 + M..]);
    let b = rk4_richardson(&in_t, 0.0, t_b, start_b, steps);
    // Phase C starts at w_B = √X_B, which moves with λ: at the fixed w_B the perturbed V and K
    // differ by their sensitivities at t_B less their w-slopes times ∂w_B/∂λ = (∂X/∂λ)/(2w_B).
    let w_b = b[0].max(0.0).sqrt();
    let mut start_c = [0.0; 2 + 2 * M];
    start_c[0] = b[1];
    start_c[1] = b[2];
    let slope = in_w(w_b, &start_c);
    for k in 0..M {
        // (w_B = 0: phase B ended at separation, phase C is empty and nothing moves.)
        let dw_b = if w_b > 0.0 {
            b[3 + k] / (2.0 * w_b)
        } else {
            0.0
        };
        start_c[2 + k] = b[3 + M + k] - slope[0] * dw_b;
        start_c[2 + M + k] = b[3 + 2 * M + k] - slope[1] * dw_b;
    }
    let end = rk4_richardson(&in_w, w_b, 0.0, start_c, steps);
    std::array::from_fn(|k| -4.0 * end[2 + M + k])
}

/// Steps per phase of the table's collisions (RK4 + Richardson; ~1e-14 in ε).
const TABLE_STEPS: usize = 600;
/// Chebyshev nodes per panel.
const PANEL_NODES: usize = 32;
/// First panel [0, FIRST_PANEL]; then panels doubling in length.
const FIRST_PANEL: f64 = 0.5;
/// Largest δ tabulated (ε(64) < 1e-6: pairs that hit this hard barely bounce).
pub const TABLE_DELTA_CAP: f64 = 64.0;
/// Panels [0, ½], [½, 1], [1, 2], …, [32, 64].
const PANELS: usize = 8;

/// Edges of panel k: [0, a] for k = 0, [a 2^{k−1}, a 2^k] after.
fn panel_edges(k: usize) -> (f64, f64) {
    let hi = FIRST_PANEL * (1u64 << k) as f64;
    (if k == 0 { 0.0 } else { 0.5 * hi }, hi)
}

/// Index of the panel holding 0 ≤ x ≤ [`TABLE_DELTA_CAP`], `None` outside (or NaN).
#[inline]
fn panel_of(x: f64) -> Option<usize> {
    if !(0.0..=TABLE_DELTA_CAP).contains(&x) {
        return None;
    }
    Some(if x <= FIRST_PANEL {
        0
    } else {
        ((x / FIRST_PANEL).log2().ceil() as usize).min(PANELS - 1)
    })
}

/// The PANEL_NODES Chebyshev points on [a, b], in the order [`chebyshev_coefficients`] takes.
fn chebyshev_nodes(a: f64, b: f64) -> Vec<f64> {
    let n = PANEL_NODES;
    (0..n)
        .map(|k| {
            let t = (std::f64::consts::PI * (k as f64 + 0.5) / n as f64).cos();
            0.5 * (a + b) + 0.5 * (b - a) * t
        })
        .collect()
}

/// Chebyshev coefficients from the values at [`chebyshev_nodes`].
fn chebyshev_coefficients(vals: &[f64]) -> [f64; PANEL_NODES] {
    let n = PANEL_NODES;
    let mut c = [0.0; PANEL_NODES];
    for (j, cj) in c.iter_mut().enumerate() {
        let mut s = 0.0;
        for (k, v) in vals.iter().enumerate() {
            s += v * (std::f64::consts::PI * j as f64 * (k as f64 + 0.5) / n as f64).cos();
        }
        *cj = 2.0 * s / n as f64;
    }
    c[0] *= 0.5;
    c
}

/// Chebyshev coefficients on [a, b] of f at the PANEL_NODES Chebyshev points.
fn chebyshev_fit(a: f64, b: f64, f: impl Fn(f64) -> f64) -> [f64; PANEL_NODES] {
    let vals: Vec<f64> = chebyshev_nodes(a, b).into_iter().map(f).collect();
    chebyshev_coefficients(&vals)
}

/// Clenshaw sum of `c` at x ∈ [a, b].
#[inline]
fn chebyshev_eval(c: &[f64; PANEL_NODES], (a, b): (f64, f64), x: f64) -> f64 {
    let t = (2.0 * x - a - b) / (b - a);
    let (mut b1, mut b2) = (0.0, 0.0);
    for cj in c.iter().skip(1).rev() {
        let b0 = 2.0 * t * b1 - b2 + cj;
        b2 = b1;
        b1 = b0;
    }
    t * b1 - b2 + c[0]
}

/// One panel of the universal tables: G(δ) = (1 − ε)/δ and Ĵ(δ) = J(δ)/δ.
#[derive(Debug)]
struct Panel {
    loss: [f64; PANEL_NODES],
    moment: [f64; PANEL_NODES],
}

/// The panels, each computed on first use and never changed: F(δ) is universal (module docs),
/// so a panel is a constant of the program, the same whichever instance or thread asks first.
/// This is a lazily evaluated constant, not mutable state.
static SHARED_PANELS: [OnceLock<Panel>; PANELS] = [const { OnceLock::new() }; PANELS];

fn panel(k: usize) -> &'static Panel {
    SHARED_PANELS[k].get_or_init(|| build_panel(k))
}

/// G on panel k from its loss coefficients, below it from the finished panels.
fn loss_below(k: usize, loss_k: &[f64; PANEL_NODES], x: f64) -> f64 {
    match panel_of(x) {
        Some(j) if j < k => chebyshev_eval(&panel(j).loss, panel_edges(j), x),
        Some(_) => chebyshev_eval(loss_k, panel_edges(k), x),
        None => 0.0,
    }
}

fn build_panel(k: usize) -> Panel {
    let (a, b) = panel_edges(k);
    let loss = chebyshev_fit(a, b, |d| scaled_collision(d, TABLE_STEPS).loss_per_delta);
    let gl = GaussLegendre::new(32);
    let moment = chebyshev_fit(a, b, |d| {
        // Ĵ(δ) = 5 ∫₀¹ v^{20} G(δv) (2 − δv G(δv)) dv   (c = v⁵)
        gl.integrate(0.0, 1.0, |v| {
            let g = loss_below(k, &loss, d * v);
            5.0 * v.powi(20) * g * (2.0 - d * v * g)
        })
    });
    Panel { loss, moment }
}

/// One panel of the oblique-contact tables: H_k(δ) ([`centrifugal_sensitivity`]) and the
/// hemisphere moments M_k(δ)/δ = 5∫₀¹ v^{14+4k}(1 − v^{10}) H_k(δv) dv (c = v⁵), so that an
/// impact at speed g loses J(δ) − Σ_k ξ^{k+1} M_k(δ) to first order in the centrifugal force
/// (δ, ξ at g; docs/kinetic-oblique-contacts.md).
#[derive(Debug)]
struct CentrifugalPanel {
    sensitivity: [[f64; PANEL_NODES]; CENTRIFUGAL_TERMS],
    moment: [[f64; PANEL_NODES]; CENTRIFUGAL_TERMS],
}

/// Built on first use, like [`SHARED_PANELS`] (universal functions of δ: a lazily evaluated
/// constant), and only by instances that use the oblique-contact correction.
static CENTRIFUGAL_PANELS: [OnceLock<CentrifugalPanel>; PANELS] =
    [const { OnceLock::new() }; PANELS];

fn centrifugal_panel(k: usize) -> &'static CentrifugalPanel {
    CENTRIFUGAL_PANELS[k].get_or_init(|| build_centrifugal_panel(k))
}

fn build_centrifugal_panel(p: usize) -> CentrifugalPanel {
    let (a, b) = panel_edges(p);
    let gl = GaussLegendre::new(32);
    // H_k at the panel's Chebyshev nodes, every k from one integration per node.
    let at_nodes: Vec<[f64; CENTRIFUGAL_TERMS]> = chebyshev_nodes(a, b)
        .into_iter()
        .map(faded_sensitivities)
        .collect();
    let mut sensitivity = [[0.0; PANEL_NODES]; CENTRIFUGAL_TERMS];
    let mut moment = [[0.0; PANEL_NODES]; CENTRIFUGAL_TERMS];
    for k in 0..CENTRIFUGAL_TERMS {
        let values: Vec<f64> = at_nodes.iter().map(|h| h[k]).collect();
        sensitivity[k] = chebyshev_coefficients(&values);
        let here = &sensitivity[k];
        // H_k at x = δv ≤ δ: from the finished panels below p, or from this one.
        let below = |x: f64| match panel_of(x) {
            Some(j) if j < p => {
                chebyshev_eval(&centrifugal_panel(j).sensitivity[k], panel_edges(j), x)
            }
            _ => chebyshev_eval(here, panel_edges(p), x),
        };
        let power = 14 + 4 * k as i32;
        moment[k] = chebyshev_fit(a, b, |d| {
            gl.integrate(0.0, 1.0, |v| {
                5.0 * v.powi(power) * (1.0 - v.powi(10)) * below(d * v)
            })
        });
    }
    CentrifugalPanel {
        sensitivity,
        moment,
    }
}

/// δ × (the panel's Chebyshev sum at δ) for several δ at once, `coefficients(k)` being panel
/// k's, and `beyond(δ)` outside the panels: the Clenshaw sums of up to 8 arguments run in
/// lockstep, so that their latency-bound chains overlap; each is bit-identical to
/// [`chebyshev_eval`] of its own.
fn lockstep_moments<'a>(
    deltas: &[f64],
    out: &mut [f64],
    coefficients: impl Fn(usize) -> &'a [f64; PANEL_NODES],
    beyond: impl Fn(f64) -> f64,
) {
    const LANES: usize = 8;
    for (ds, os) in deltas.chunks(LANES).zip(out.chunks_mut(LANES)) {
        let mut coeffs: [&[f64; PANEL_NODES]; LANES] = [&[0.0; PANEL_NODES]; LANES];
        let mut t = [0.0; LANES];
        let mut tabulated = [false; LANES];
        for (l, &d) in ds.iter().enumerate() {
            if let Some(k) = panel_of(d) {
                let (a, b) = panel_edges(k);
                coeffs[l] = coefficients(k);
                t[l] = (2.0 * d - a - b) / (b - a);
                tabulated[l] = true;
            }
        }
        let (mut b1, mut b2) = ([0.0; LANES], [0.0; LANES]);
        for j in (1..PANEL_NODES).rev() {
            for l in 0..LANES {
                let b0 = 2.0 * t[l] * b1[l] - b2[l] + coeffs[l][j];
                b2[l] = b1[l];
                b1[l] = b0;
            }
        }
        for (l, (o, &d)) in os.iter_mut().zip(ds).enumerate() {
            *o = if tabulated[l] {
                d * (t[l] * b1[l] - b2[l] + coeffs[l][0])
            } else {
                beyond(d)
            };
        }
    }
}

/// ε(δ) and the hemisphere moment of the energy loss, from universal Chebyshev panels for
/// δ ∈ [0, [`TABLE_DELTA_CAP`]] (beyond it they are computed directly from the ODE: slow but
/// never wrong). A handle: the panels are shared by every table in the process; `new` computes
/// those up to `delta_max` if no earlier table did, the rest are computed on first use.
#[derive(Clone, Debug)]
pub struct RestitutionTable {
    delta_max: f64,
}

impl RestitutionTable {
    /// Tables covering 0 ≤ δ ≤ `delta_max` (rounded up to the panel edges) made ready now.
    /// `delta_max` is capped at [`TABLE_DELTA_CAP`] (extreme E, D: the rest is computed directly).
    pub fn new(delta_max: f64) -> Self {
        let delta_max = if delta_max.is_finite() {
            delta_max.clamp(FIRST_PANEL, TABLE_DELTA_CAP)
        } else {
            TABLE_DELTA_CAP
        };
        let last = panel_of(delta_max).unwrap_or(PANELS - 1);
        for k in 0..=last {
            panel(k);
        }
        Self {
            delta_max: panel_edges(last).1,
        }
    }

    /// Upper end of the panels made ready by [`Self::new`] (the table itself reaches
    /// [`TABLE_DELTA_CAP`]).
    pub fn delta_max(&self) -> f64 {
        self.delta_max
    }

    /// ε(δ).
    pub fn epsilon(&self, delta: f64) -> f64 {
        1.0 - self.one_minus_epsilon(delta)
    }

    /// 1 − ε(δ), with full relative accuracy as δ → 0.
    pub fn one_minus_epsilon(&self, delta: f64) -> f64 {
        match panel_of(delta) {
            Some(k) => delta * chebyshev_eval(&panel(k).loss, panel_edges(k), delta),
            None => delta * scaled_collision(delta, TABLE_STEPS).loss_per_delta,
        }
    }

    /// [`Self::loss_moment`] at several δ at once (`out[i]` for `deltas[i]`), bit-identical to
    /// it (Clenshaw sums in lockstep; this is the inner loop of the D_T tables' construction).
    pub fn loss_moment_many(&self, deltas: &[f64], out: &mut [f64]) {
        lockstep_moments(deltas, out, |k| &panel(k).moment, |d| self.loss_moment(d));
    }

    /// J(δ) = ∫₀¹ c³ (1 − ε(δ c^{1/5})²) dc: the normal-impact moment of the energy loss.
    ///
    /// Beyond the table (δ > [`TABLE_DELTA_CAP`] = 64, e.g. D = 3000 or E = 0.001) it is closed
    /// form: with c* = (64/δ)⁵, every impact with c > c* has δc^{1/5} > 64 and so ε < 1e-6
    /// (1 − ε² = 1 to 1e-12), and the substitution c = c* s maps the rest onto J(64):
    /// J(δ) = c*⁴ J(64) + (1 − c*⁴)/4. Cost: one table evaluation, whatever δ (it used to be a
    /// Gauss–Legendre quadrature of 32 full collision integrations per call).
    #[inline]
    pub fn loss_moment(&self, delta: f64) -> f64 {
        match panel_of(delta) {
            Some(k) => delta * chebyshev_eval(&panel(k).moment, panel_edges(k), delta),
            None if delta > TABLE_DELTA_CAP => {
                let c4 = (TABLE_DELTA_CAP / delta).powi(20);
                c4 * self.loss_moment(TABLE_DELTA_CAP) + 0.25 * (1.0 - c4)
            }
            None => f64::NAN,
        }
    }

    /// M_k(δ), k < [`CENTRIFUGAL_TERMS`]: the hemisphere moments of the first-order
    /// oblique-contact deficit (moments of H_k over the hemisphere), with H_k faded out from δ = 8 to 16.
    pub fn centrifugal_moments(&self, delta: f64) -> [f64; CENTRIFUGAL_TERMS] {
        std::array::from_fn(|k| self.centrifugal_moment(delta, k))
    }

    /// [`Self::centrifugal_moment`] at several δ at once, bit-identical to it (the inner loop
    /// of the C_k tables' construction).
    pub fn centrifugal_moment_many(&self, deltas: &[f64], k: usize, out: &mut [f64]) {
        lockstep_moments(
            deltas,
            out,
            |p| &centrifugal_panel(p).moment[k],
            |d| self.centrifugal_moment(d, k),
        );
    }

    /// M_k(δ) alone (see [`Self::centrifugal_moments`]).
    pub fn centrifugal_moment(&self, delta: f64, k: usize) -> f64 {
        match panel_of(delta) {
            Some(p) => {
                delta * chebyshev_eval(&centrifugal_panel(p).moment[k], panel_edges(p), delta)
            }
            // Beyond the table only impacts with δv ≤ 16 contribute (v = c^{1/5}; H_k is faded
            // out above): the same moment integral over v ≤ 16/δ, with H_k from the panels.
            None if delta > TABLE_DELTA_CAP => {
                let power = 14 + 4 * k as i32;
                delta
                    * GaussLegendre::new(32).integrate(0.0, FADE_END / delta, |v| {
                        let x = delta * v;
                        let p = panel_of(x).unwrap_or(0);
                        let h =
                            chebyshev_eval(&centrifugal_panel(p).sensitivity[k], panel_edges(p), x);
                        5.0 * v.powi(power) * (1.0 - v.powi(10)) * h
                    })
            }
            None => f64::NAN,
        }
    }

    /// M_k(δ) by quadrature over direct sensitivities (slow; checks the tables).
    pub fn centrifugal_moments_direct(delta: f64) -> [f64; CENTRIFUGAL_TERMS] {
        let gl = GaussLegendre::new(32);
        std::array::from_fn(|k| {
            let power = 14 + 4 * k as i32;
            delta
                * gl.integrate(0.0, 1.0, |v| {
                    5.0 * v.powi(power) * (1.0 - v.powi(10)) * faded_sensitivities(delta * v)[k]
                })
        })
    }

    /// J(δ) by quadrature over direct collision integrations (slow; checks the closed form).
    pub fn loss_moment_direct(delta: f64) -> f64 {
        let gl = GaussLegendre::new(32);
        gl.integrate(0.0, 1.0, |v| {
            let dv = delta * v;
            let g = scaled_collision(dv, TABLE_STEPS).loss_per_delta;
            5.0 * v.powi(19) * dv * g * (2.0 - dv * g)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c1_and_the_paper_constants() {
        assert!((series_c1() - 1.15344).abs() < 1e-5, "{}", series_c1());
        let c = series_coefficient(278.0, 27.8);
        assert!((c - 1.4453).abs() < 1e-3, "{c}");
    }

    #[test]
    fn elastic_collision_is_elastic_and_table_matches_direct_ode() {
        let e = scaled_collision(0.0, 800);
        assert!((e.epsilon - 1.0).abs() < 1e-13, "{}", e.epsilon);
        let t = RestitutionTable::new(2.0);
        for d in [1e-3, 0.07, 0.3, 0.77, 1.3, 1.99] {
            let direct = scaled_collision(d, 2 * TABLE_STEPS);
            let exact = 1.0 - d * direct.loss_per_delta;
            let tab = t.epsilon(d);
            assert!((tab - exact).abs() < 1e-14, "δ = {d}: {tab} vs {exact}");
            assert!((direct.epsilon - exact).abs() < 1e-13);
        }
    }

    #[test]
    fn loss_moment_beyond_the_table_matches_the_direct_quadrature() {
        let t = RestitutionTable::new(TABLE_DELTA_CAP);
        for d in [64.5, 100.0] {
            let (closed, direct) = (t.loss_moment(d), RestitutionTable::loss_moment_direct(d));
            assert!(
                (closed - direct).abs() < 1e-9,
                "δ = {d}: {closed} vs {direct}"
            );
        }
        // Further out the direct route itself breaks down (at δ = 400 it returned −4e54, which
        // the RHS then used); the closed form stays between J(64) and the sticking limit 1/4.
        let mut last = t.loss_moment(TABLE_DELTA_CAP);
        for d in [400.0, 3e3, 1e5, 1e9] {
            let j = t.loss_moment(d);
            assert!(j >= last && j <= 0.25, "δ = {d}: {j}");
            last = j;
        }
        // The sticking limit: everything lost, J → 1/4.
        assert!((t.loss_moment(1e12) - 0.25).abs() < 1e-15);
        assert!(t.loss_moment(f64::NAN).is_nan());
    }

    #[test]
    fn batched_loss_moment_is_bit_identical_to_one_at_a_time() {
        let t = RestitutionTable::new(2.0);
        // Mixed panels, both ends, and beyond the table (direct) in one batch of 11.
        let ds = [0.0, 1e-9, 0.3, 0.5, 0.51, 1.0, 1.7, 3.9, 12.0, 63.9, 70.0];
        let mut out = [0.0; 11];
        t.loss_moment_many(&ds, &mut out);
        for (d, o) in ds.iter().zip(&out) {
            assert_eq!(o.to_bits(), t.loss_moment(*d).to_bits(), "δ = {d}");
        }
    }
}
