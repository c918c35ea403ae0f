//! The pair laws acting at contact (paper, "Granular MD simulations"; design note md-engine.md):
//! the frictionless viscoelastic Hertz force and the collisional charge exchange.

use super::rng::{hash, Stream};

/// Normal force magnitude along n_ji (positive = repulsive) at overlap ξ = 1 − r > 0 and overlap
/// rate ξ̇ = dξ/dt: F = E ξ^{3/2} + D ξ^{1/2} ξ̇. The damping term opposes the relative normal
/// motion (the paper prints −D ξ^{1/2} ξ̇, which would pump energy in; see
/// docs/md-contact-force.md). Not clamped: near the end of a contact F may be negative
/// (tensile), as in LAMMPS and the Brilliantov–Pöschel theory the restitution law comes from.
#[inline]
pub fn normal_force(e: f64, d: f64, xi: f64, xi_dot: f64) -> f64 {
    xi.sqrt() * (e * xi + d * xi_dot)
}

/// Deepest overlap ξ (in diameters) the engine accepts from any pair (docs/md-overlap-limit.md):
/// centres a tenth of a diameter apart, two spheres passing through each other.
pub const MAX_OVERLAP: f64 = 0.9;

/// The overlap ξ = 3/7 where the Hertz push E ξ^{3/2} is weakest against a Coulomb pull
/// K|q_i q_j|/(1 − ξ)² (unit diameter, centre distance 1 − ξ): their ratio ξ^{3/2}(1 − ξ)²
/// peaks there and falls monotonically to 0 beyond.
pub const COLLAPSE_ONSET: f64 = 3.0 / 7.0;

/// max over ξ ∈ (0, 1) of ξ^{3/2} (1 − ξ)², at [`COLLAPSE_ONSET`]: opposite charges with
/// K|q_i q_j| above this times E are pulled together at any overlap.
pub const COLLAPSE_COEFFICIENT: f64 = 0.091_613_341_673_419_5;

/// Whether a pair in contact at overlap ξ has fallen past its barrier: deeper than
/// [`COLLAPSE_ONSET`] and pulled together by its charges harder than the Hertz contact of
/// strength `e` pushes, which then holds at every deeper overlap too (the point charges fall
/// into each other: docs/md-overlap-limit.md).
#[inline]
pub fn collapsing(e: f64, coulomb_strength: f64, xi: f64, q_i: f64, q_j: f64) -> bool {
    xi > COLLAPSE_ONSET && -coulomb_strength * q_i * q_j > e * xi * xi.sqrt() * (1.0 - xi).powi(2)
}

/// Elastic energy (2/5) E ξ^{5/2} of one contact.
#[inline]
pub fn elastic_energy(e: f64, xi: f64) -> f64 {
    0.4 * e * xi * xi * xi.sqrt()
}

/// Charges are kept on this grid (2^-32) so that sums of charges are exact in f64 as long as
/// every partial sum stays below 2^21 in magnitude; see docs/md-charge-exchange.md.
pub const CHARGE_QUANTUM: f64 = 1.0 / 4_294_967_296.0;

/// Rounds a charge transfer to the charge grid.
#[inline]
pub fn quantize_charge(dq: f64) -> f64 {
    (dq / CHARGE_QUANTUM).round() * CHARGE_QUANTUM
}

/// The charge-exchange law with its constants and seed.
#[derive(Clone, Copy, Debug)]
pub struct ChargeExchange {
    pub coefficient: f64,
    pub exponent: f64,
    pub seed: u64,
}

impl ChargeExchange {
    /// Charge gained by particle `i` when it starts touching `j` at step `step` with normal
    /// approach speed `approach` (paper, equation for q_i' − q_i):
    /// Δq_i = C_Δq |v_ij·n|^η sign(q_i − q₀), q₀ = (q_i + q_j)/2, and Δq_j = −Δq_i bit for bit
    /// (the transfer is computed for the ordered pair (min, max) and negated for the partner).
    /// For q_i = q_j the sign is a fair coin from a counter-based hash of (seed, pair, step), so
    /// it does not depend on which thread asks first.
    pub fn gain(&self, step: u64, i: u32, j: u32, q_i: f64, q_j: f64, approach: f64) -> f64 {
        let (lo, hi, q_lo, q_hi) = if i < j {
            (i, j, q_i, q_j)
        } else {
            (j, i, q_j, q_i)
        };
        let size = quantize_charge(self.coefficient * approach.abs().powf(self.exponent));
        let lo_gains = if q_lo == q_hi {
            hash(
                self.seed,
                Stream::ChargeSign,
                (u64::from(lo) << 32) | u64::from(hi),
                step,
            ) & 1
                == 0
        } else {
            q_lo > q_hi
        };
        let gain_lo = if lo_gains { size } else { -size };
        if i == lo {
            gain_lo
        } else {
            -gain_lo
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collapse_coefficient_is_the_largest_hertz_push_times_r_squared() {
        // Hertz push E ξ^{3/2} against the Coulomb pull K|q_i q_j|/(1 − ξ)²: their ratio's
        // largest value over the overlaps, scanned.
        let best = (1..100_000)
            .map(|k| {
                let xi = f64::from(k) / 100_000.0;
                xi.powf(1.5) * (1.0 - xi).powi(2)
            })
            .fold(0.0, f64::max);
        assert!((best - COLLAPSE_COEFFICIENT).abs() < 1e-9, "{best}");
        let at = 3.0f64 / 7.0;
        assert!((at.powf(1.5) * (1.0 - at).powi(2) - COLLAPSE_COEFFICIENT).abs() < 1e-15);
    }

    #[test]
    fn damping_opposes_approach_and_tensile_force_is_kept() {
        // Approaching (ξ̇ > 0): more repulsion than the elastic part.
        assert!(normal_force(278.0, 27.8, 0.01, 0.5) > normal_force(278.0, 0.0, 0.01, 0.5));
        // Separating fast at small overlap: the total force is attractive and is not clamped.
        let f = normal_force(278.0, 27.8, 1e-4, -0.5);
        let expected = 1e-2 * (278.0 * 1e-4 - 27.8 * 0.5);
        assert!(f < 0.0 && (f - expected).abs() < 1e-15, "{f}");
    }

    #[test]
    fn exchange_is_antisymmetric_and_the_more_positive_partner_gains() {
        let x = ChargeExchange {
            coefficient: 0.1,
            exponent: 0.8,
            seed: 3,
        };
        let g = x.gain(5, 2, 9, 0.3, -0.2, 0.7);
        assert!(g > 0.0);
        assert_eq!(x.gain(5, 9, 2, -0.2, 0.3, 0.7), -g);
        assert!((g - 0.1 * 0.7f64.powf(0.8)).abs() <= CHARGE_QUANTUM);
        assert_eq!(g, quantize_charge(g));
    }

    #[test]
    fn equal_charges_get_a_fair_reproducible_coin() {
        let x = ChargeExchange {
            coefficient: 1.0,
            exponent: 0.0,
            seed: 11,
        };
        let wins = (0..10_000u64)
            .filter(|&s| x.gain(s, 4, 7, 0.0, 0.0, 1.0) > 0.0)
            .count();
        assert!((4_800..=5_200).contains(&wins), "{wins}");
        for s in 0..100 {
            assert_eq!(
                x.gain(s, 4, 7, 0.0, 0.0, 1.0),
                -x.gain(s, 7, 4, 0.0, 0.0, 1.0)
            );
        }
    }
}
