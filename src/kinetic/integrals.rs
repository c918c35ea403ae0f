//! The `integrals` variant's rate functions: the appendix's moments of the collision integral
//! (Eq. avg_rate_of_change with Δψ of Eqs. delta_psi_n … delta_psi_q_agg) re-derived over
//! Maxwellian relative velocities and Gaussian charges, with the corrections of
//! `docs/kinetic-*.md`: reduced mass in the barrier and focusing (b = B|xy|), the linear charging
//! term, full relative kinetic energy lost on aggregation.
//!
//! Notation: u = |v_ij|/(2√(T/m)) (density (4/√π)u²e^{−u²}), x, y = q/√⟨δq²⟩ (standard normal),
//! b = B|xy|, a = B·xy. A pair collides restitutively if u² > b, aggregates if u² < b and xy < 0,
//! and misses otherwise; the Coulomb-focused cross-section carries (1 − a/u²). Every function is
//! a dimensionless pair average E[·] of that kernel:
//! - `aggregation_number`  A_n = E[u(1 + b/u²) 1_agg]
//! - `aggregation_energy`  A_E = E[u³(1 + b/u²) 1_agg]
//! - `aggregation_charge`  A_q = E[xy u(1 + b/u²) 1_agg]  (< 0)
//! - `exchange_quadratic`  Q₂ = E[u^{1+2η}(1 − a/u²) 1_res]
//! - `exchange_linear`     Q₁ = E[|x−y| u^{1+η}(1 − a/u²) 1_res]
//! - `dissipation_series`  S_T = E[u^{3+1/5}(1 − a/u²) 1_res]
//! - `dissipation_exact`   D_T = E[u³ J(δ u^{1/5}) (1 − a/u²) 1_res], J from [`RestitutionTable`].
//!
//! Reductions (docs/kinetic-integrals-reduction.md): in polar coordinates (r, θ) of (x, y) the
//! radial integral is closed form; with p = B sin 2θ the aggregation kernels become
//! p²(3+p)/(1+p)², p³(5+p)/(1+p)³, p³(9+7p+2p²)/(B(1+p)³) and the power-law restitution kernels
//! Γ(s)[1 − (p/(1+p))^s] (the focusing term cancels between attractive and repulsive pairs), left
//! as one angular average done by Gauss–Legendre on panels that resolve the 1/B scale near θ = 0.
//! Q₁ and D_T do not reduce that far; they are one integral over u of closed-form charge averages
//! (L(a) and P(z) of [`super::special`]).

use super::quad::GaussLegendre;
use super::restitution::{RestitutionTable, CENTRIFUGAL_TERMS};
use super::special::{abs_diff_barrier, prob_product_below};
use super::tables::LogTable;
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::LazyLock;

/// Exponent 1/5 of the viscoelastic series.
const SERIES_EXPONENT: f64 = 0.2;
/// Upper end of the speed integral in s = u² (e^{−60} s³ < 1e-20).
const S_MAX: f64 = 60.0;
/// Enough for every panel layout of `speed_nodes` (≤ 24 panels of 10 plus 16).
const MAX_SPEED_NODES: usize = 300;

/// The integrals variant's pair averages for one charge-exchange exponent η.
#[derive(Clone, Debug)]
pub struct IntegralRates {
    eta: f64,
    gamma_q2: f64,
    gamma_series: f64,
    gamma_q1: f64,
    first_panel: GaussLegendre,
    panel: GaussLegendre,
    speed: GaussLegendre,
}

/// P(z) tabulated on ln-z panels for 1e-10 ≤ z ≤ 700 (direct outside): a universal function,
/// computed once per process on first use and never changed (a lazily evaluated constant).
static PROB: LazyLock<LogTable> =
    LazyLock::new(|| LogTable::build(1e-10, 700.0, prob_product_below));

impl IntegralRates {
    pub fn new(eta: f64) -> Self {
        Self {
            eta,
            gamma_q2: libm::tgamma(2.0 + eta),
            gamma_series: libm::tgamma(3.0 + 0.5 * SERIES_EXPONENT),
            gamma_q1: libm::tgamma(2.0 + 0.5 * eta),
            first_panel: GaussLegendre::new(16),
            panel: GaussLegendre::new(12),
            speed: GaussLegendre::new(10),
        }
    }

    /// The charge-exchange exponent η.
    pub fn eta(&self) -> f64 {
        self.eta
    }

    #[inline]
    fn prob(&self, z: f64) -> f64 {
        PROB.eval(z).unwrap_or_else(|| prob_product_below(z))
    }

    /// (2/π)∫₀^{π/2} h(B sin φ, sin φ) dφ: panel [0, φ_c] (φ_c = min(π/2, 1/B)) mapped by
    /// φ = φ_c t³ (smooths the p^s terms at φ = 0), then panels growing 4× to π/2.
    fn angular_mean(&self, b: f64, h: impl Fn(f64, f64) -> f64) -> f64 {
        let phi_c = if b * FRAC_PI_2 > 1.0 {
            1.0 / b
        } else {
            FRAC_PI_2
        };
        let mut sum = self.first_panel.integrate(0.0, 1.0, |t| {
            let phi = phi_c * t * t * t;
            let w = phi.sin();
            3.0 * phi_c * t * t * h(b * w, w)
        });
        let mut lo = phi_c;
        while lo < FRAC_PI_2 {
            let hi = (4.0 * lo).min(FRAC_PI_2);
            sum += self.panel.integrate(lo, hi, |phi| {
                let w = phi.sin();
                h(b * w, w)
            });
            lo = hi;
        }
        sum / FRAC_PI_2
    }

    /// A_n = E[u(1 + b/u²) 1_agg].
    pub fn aggregation_number(&self, b: f64) -> f64 {
        if b == 0.0 {
            return 0.0;
        }
        let k = 1.0 / PI.sqrt();
        self.angular_mean(b, |p, _| k * p * p * (3.0 + p) / ((1.0 + p) * (1.0 + p)))
    }

    /// A_E = E[u³(1 + b/u²) 1_agg].
    pub fn aggregation_energy(&self, b: f64) -> f64 {
        if b == 0.0 {
            return 0.0;
        }
        let k = 1.0 / PI.sqrt();
        self.angular_mean(b, |p, _| {
            let q = 1.0 + p;
            k * p * p * p * (5.0 + p) / (q * q * q)
        })
    }

    /// A_q = E[xy u(1 + b/u²) 1_agg] (negative: aggregating pairs are oppositely charged).
    pub fn aggregation_charge(&self, b: f64) -> f64 {
        if b == 0.0 {
            return 0.0;
        }
        let k = 1.0 / PI.sqrt();
        self.angular_mean(b, |p, w| {
            let q = 1.0 + p;
            -k * w * p * p * (9.0 + 7.0 * p + 2.0 * p * p) / (q * q * q)
        })
    }

    /// (2/√π)Γ(s)[1 − ⟨(p/(1+p))^s⟩]: E[u^{2s−3}(1 − a/u²) 1_res] for the power u^{2s−3}.
    fn power_restitution(&self, b: f64, s: f64, gamma_s: f64) -> f64 {
        let k = 2.0 / PI.sqrt() * gamma_s;
        if b == 0.0 {
            return k;
        }
        // 1 − ρ^s = −expm1(−s ln(1 + 1/p)), accurate for small and large p.
        k * self.angular_mean(b, |p, _| {
            if p == 0.0 {
                1.0
            } else {
                -(-s * (1.0 / p).ln_1p()).exp_m1()
            }
        })
    }

    /// R_c = E[u(1 − a/u²) 1_res]: the restitutive collisions per π n² d² √(T/m) (2/√π at
    /// B = 0, the hard-sphere collision rate 2√π n² d² √(T/m) per volume).
    pub fn collision_number(&self, b: f64) -> f64 {
        self.power_restitution(b, 2.0, 1.0)
    }

    /// Q₂ = E[u^{1+2η}(1 − a/u²) 1_res].
    pub fn exchange_quadratic(&self, b: f64) -> f64 {
        self.power_restitution(b, 2.0 + self.eta, self.gamma_q2)
    }

    /// S_T = E[u^{3+1/5}(1 − a/u²) 1_res].
    pub fn dissipation_series(&self, b: f64) -> f64 {
        self.power_restitution(b, 3.0 + 0.5 * SERIES_EXPONENT, self.gamma_series)
    }

    /// ∫₀^∞ (4/√π) u^k e^{−u²} f(u) du = (2/√π)∫₀^∞ s^{(k−1)/2} e^{−s} f(√s) ds on panels of s:
    /// fixed ones for e^{−s}, geometric ones around s = B (where the barrier switches on), the
    /// first one mapped by s = s₁t^{10} (smooths the powers s^{1/10} of J and s^{η/2}).
    fn speed_integral(&self, b: f64, k: f64, f: impl Fn(f64) -> f64) -> f64 {
        let mut nodes = [(0.0, 0.0); MAX_SPEED_NODES];
        let n = self.speed_nodes(b, k, &mut nodes);
        nodes[..n].iter().map(|&(u, w)| w * f(u)).sum()
    }

    /// Nodes u_i and weights w_i with Σ w_i f(u_i) ≈ ∫₀^∞ (4/√π) u^k e^{−u²} f(u) du
    /// = (2/√π)∫₀^∞ s^{(k−1)/2} e^{−s} f(√s) ds, on panels of s: a geometric sequence (ratio 4)
    /// from s₁ = B/64 (or 1/4) up to 1, so that no panel sees the branch point at s = 0 closer
    /// than its own length; fixed edges for e^{−s}; B/4, B, 4B where the barrier switches on
    /// above s = 1. The first panel [0, s₁] is mapped by s = s₁t^{10} (smooths s^{1/10}, s^{η/2}).
    fn speed_nodes(&self, b: f64, k: f64, out: &mut [(f64, f64); MAX_SPEED_NODES]) -> usize {
        let mut edges = [0.0; 40];
        let mut n = 0;
        let mut e = if b / 64.0 > 1e-7 {
            (b / 64.0).min(0.25)
        } else {
            0.25
        };
        while e < 1.0 {
            edges[n] = e;
            n += 1;
            e *= 4.0;
        }
        for e in [1.0, 2.5, 5.0, 9.0, 15.0, 24.0, 36.0, S_MAX] {
            edges[n] = e;
            n += 1;
        }
        for f in [0.25, 1.0, 4.0] {
            let e = b * f;
            if e > 1.0 && e < S_MAX {
                edges[n] = e;
                n += 1;
            }
        }
        let edges = &mut edges[..n];
        edges.sort_by(|x, y| x.total_cmp(y));
        let alpha = 0.5 * (k - 1.0);
        let norm = 2.0 / PI.sqrt();
        let mut m = 0;
        let s1 = edges[0];
        for (x, w) in self.first_panel.x.iter().zip(&self.first_panel.w) {
            let t = 0.5 * (x + 1.0);
            let t9 = t.powi(9);
            let s = s1 * t9 * t;
            out[m] = (
                s.sqrt(),
                norm * 0.5 * w * 10.0 * s1 * t9 * s.powf(alpha) * (-s).exp(),
            );
            m += 1;
        }
        let mut lo = s1;
        for &hi in edges.iter().skip(1) {
            if hi > lo * 1.05 {
                let (h, c) = (0.5 * (hi - lo), 0.5 * (hi + lo));
                for (x, w) in self.speed.x.iter().zip(&self.speed.w) {
                    let s = c + h * x;
                    out[m] = (s.sqrt(), norm * h * w * s.powf(alpha) * (-s).exp());
                    m += 1;
                }
                lo = hi;
            }
        }
        m
    }

    /// D_T at one B for several δ_th at once (shares the speed nodes and P): `out[i]` for
    /// `deltas[i]`. Used to build the right-hand side's tables.
    pub fn dissipation_exact_many(
        &self,
        b: f64,
        deltas: &[f64],
        table: &RestitutionTable,
        out: &mut [f64],
    ) {
        self.restitution_average_many(
            b,
            deltas,
            out,
            |_| 1.0,
            |args, moments| table.loss_moment_many(args, moments),
        );
    }

    /// E[u³ w(u^{1/5}) m(δ_i u^{1/5}) (1 − a/u²) 1_res] for every δ_i of `deltas`, the moments m
    /// of all arguments filled by `moments` at once: the speed integral of D_T and of the C_k.
    fn restitution_average_many(
        &self,
        b: f64,
        deltas: &[f64],
        out: &mut [f64],
        weight: impl Fn(f64) -> f64,
        moments: impl Fn(&[f64], &mut [f64]),
    ) {
        let mut nodes = [(0.0, 0.0); MAX_SPEED_NODES];
        let n = self.speed_nodes(b, 5.0, &mut nodes);
        out.iter_mut().for_each(|o| *o = 0.0);
        let mut args = vec![0.0; deltas.len()];
        let mut values = vec![0.0; deltas.len()];
        for &(u, w) in &nodes[..n] {
            let wp = if b == 0.0 {
                w
            } else {
                w * self.prob(u * u / b)
            };
            let u15 = u.powf(SERIES_EXPONENT);
            let wk = wp * weight(u15);
            for (a, d) in args.iter_mut().zip(deltas) {
                *a = d * u15;
            }
            moments(&args, &mut values);
            for (o, m) in out.iter_mut().zip(&values) {
                *o += wk * m;
            }
        }
    }

    /// Q₂ at one B > 0 for several η at once (whatever `self`'s η): `out[j]` for `etas[j]`.
    /// Used to build the η-universal tables of the right-hand side.
    pub fn exchange_quadratic_many(&self, b: f64, etas: &[f64], out: &mut [f64]) {
        for (o, &eta) in out.iter_mut().zip(etas) {
            *o = self.power_restitution(b, 2.0 + eta, libm::tgamma(2.0 + eta));
        }
    }

    /// Q₁ at one B > 0 for several η at once (whatever `self`'s η), sharing the speed nodes
    /// and L: the weight of u^{3+η} is that of u³ times s^{η/2}, s = u².
    pub fn exchange_linear_many(&self, b: f64, etas: &[f64], out: &mut [f64]) {
        let mut nodes = [(0.0, 0.0); MAX_SPEED_NODES];
        let n = self.speed_nodes(b, 3.0, &mut nodes);
        out.iter_mut().for_each(|o| *o = 0.0);
        for &(u, w) in &nodes[..n] {
            let s = u * u;
            let wl = w * abs_diff_barrier(b / s);
            let half_ln_s = 0.5 * s.ln();
            for (o, eta) in out.iter_mut().zip(etas) {
                *o += wl * (eta * half_ln_s).exp();
            }
        }
    }

    /// Q₁ = E[|x−y| u^{1+η}(1 − a/u²) 1_res] = ∫ (4/√π)u^{3+η}e^{−u²} L(B/u²) du.
    pub fn exchange_linear(&self, b: f64) -> f64 {
        if b == 0.0 {
            return 2.0 / PI.sqrt() * self.gamma_q1 * 2.0 / PI.sqrt();
        }
        self.speed_integral(b, 3.0 + self.eta, |u| abs_diff_barrier(b / (u * u)))
    }

    /// D_T = E[u³ J(δ_th u^{1/5})(1 − a/u²) 1_res] = ∫ (4/√π)u⁵e^{−u²} J(δ_th u^{1/5}) P(u²/B) du,
    /// δ_th the scaled damping at g = 2√(T/m) (J(δ) = ∫₀¹c³(1 − ε(δc^{1/5})²)dc).
    pub fn dissipation_exact(&self, b: f64, delta_th: f64, table: &RestitutionTable) -> f64 {
        self.dissipation_with(b, delta_th, |d| table.loss_moment(d))
    }

    /// The oblique-contact deficit of D_T, term by term of the centrifugal series
    /// (docs/kinetic-oblique-contacts.md): C_k = E[u³ u^{4(k+1)/5} M_k(δ_th u^{1/5})(1 − a/u²) 1_res],
    /// M_k from [`RestitutionTable::centrifugal_moments`], so that D_T − Σ_k ξ_th^{k+1} C_k is
    /// D_T with the centrifugal force of oblique impacts to first order, ξ_th = (g²/E)^{2/5} at
    /// g = 2√(T/m).
    pub fn centrifugal_deficit(
        &self,
        b: f64,
        delta_th: f64,
        table: &RestitutionTable,
    ) -> [f64; CENTRIFUGAL_TERMS] {
        let mut out = [0.0; CENTRIFUGAL_TERMS];
        if delta_th == 0.0 {
            return out;
        }
        let mut nodes = [(0.0, 0.0); MAX_SPEED_NODES];
        let n = self.speed_nodes(b, 5.0, &mut nodes);
        for &(u, w) in &nodes[..n] {
            let wp = if b == 0.0 {
                w
            } else {
                w * self.prob(u * u / b)
            };
            let u15 = u.powf(SERIES_EXPONENT);
            let m = table.centrifugal_moments(delta_th * u15);
            for (k, o) in out.iter_mut().enumerate() {
                *o += wp * centrifugal_weight(u15, k) * m[k];
            }
        }
        out
    }

    /// Term k of [`Self::centrifugal_deficit`] at one B for several δ_th at once (`out[i]` for
    /// `deltas[i]`, all > 0). Used to build the right-hand side's tables.
    pub fn centrifugal_deficit_many(
        &self,
        b: f64,
        k: usize,
        deltas: &[f64],
        table: &RestitutionTable,
        out: &mut [f64],
    ) {
        self.restitution_average_many(
            b,
            deltas,
            out,
            |u15| centrifugal_weight(u15, k),
            |args, moments| table.centrifugal_moment_many(args, k, moments),
        );
    }

    /// D_T for any moment function J(δ) (the reduction is the same; used to cross-check it
    /// against the closed-form angular route with J linear, which gives S_T).
    pub fn dissipation_with(&self, b: f64, delta_th: f64, moment: impl Fn(f64) -> f64) -> f64 {
        self.speed_integral(b, 5.0, |u| {
            let j = moment(delta_th * u.powf(SERIES_EXPONENT));
            if b == 0.0 {
                j
            } else {
                j * self.prob(u * u / b)
            }
        })
    }
}

/// u^{4(k+1)/5} from u^{1/5}: the speed dependence of ξ^{k+1} (ξ ∝ g^{4/5}) in
/// [`IntegralRates::centrifugal_deficit`].
#[inline]
fn centrifugal_weight(u15: f64, k: usize) -> f64 {
    u15.powi(4 * (k as i32 + 1))
}
