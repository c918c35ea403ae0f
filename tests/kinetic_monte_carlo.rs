//! The `integrals` right-hand side checked against a Monte-Carlo estimate of the collision
//! integral itself (docs/kinetic-integrals-reduction.md): sample pairs of aggregates from the
//! Maxwellian and the Gaussian charge distribution, a contact normal uniformly on the sphere,
//! apply the collision rule of the model (Coulomb barrier and focusing with the reduced mass,
//! viscoelastic restitution with the exact ε(g), charge exchange Δq = C|g·n|^η sign(q_i − q_j),
//! aggregation of slow attractive pairs), and average the changes of the particle number, the
//! kinetic energy and Σq² weighted by the collision kernel. This shares no algebra with the
//! reduced rate functions, only the model's definitions.

use chargedgas::kinetic::restitution::{delta_per_g15, RestitutionTable};
use chargedgas::kinetic::{
    ContactDuration, Enskog, KineticParams, KineticRhs, ObliqueContacts, Restitution, Variant,
};
use chargedgas::ode::OdeSystem;
use std::f64::consts::PI;

/// splitmix64: small, seeded, reproducible.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
    }
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Per-volume rates (dn/dt, de/dt, d(n⟨δq²⟩)/dt) and their standard errors.
fn monte_carlo(p: &KineticParams, y: &[f64; 3], samples: usize, seed: u64) -> ([f64; 3], [f64; 3]) {
    let [n, t, s] = *y;
    let n0 = p.initial_number_density();
    let m = if p.aggregation { n0 / n } else { 1.0 };
    let d = m.cbrt();
    let k = p.coulomb_strength;
    let (c, eta) = (p.charge_exchange, p.charge_exchange_exponent);
    let table = RestitutionTable::new(4.0);
    let dpg = delta_per_g15(p.elastic_strength, p.dissipative_strength);
    let series = p.effective_restitution() == Restitution::Series;
    let c_eps = chargedgas::kinetic::restitution::series_coefficient(
        p.elastic_strength,
        p.dissipative_strength,
    );
    let sd_v = (t / m).sqrt();
    let sd_q = s.sqrt();
    let mut rng = Rng(seed);
    let (mut sum, mut sum2) = ([0.0; 3], [0.0; 3]);
    for _ in 0..samples {
        let vi = [
            rng.normal() * sd_v,
            rng.normal() * sd_v,
            rng.normal() * sd_v,
        ];
        let vj = [
            rng.normal() * sd_v,
            rng.normal() * sd_v,
            rng.normal() * sd_v,
        ];
        let (qi, qj) = (rng.normal() * sd_q, rng.normal() * sd_q);
        // Uniform normal on the sphere.
        let z = 2.0 * rng.uniform() - 1.0;
        let ph = 2.0 * PI * rng.uniform();
        let r = (1.0 - z * z).sqrt();
        let nn = [r * ph.cos(), r * ph.sin(), z];
        let g = [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]];
        let gn = dot(&g, &nn);
        let mut delta = [0.0; 3];
        if gn < 0.0 {
            let g2 = dot(&g, &g);
            let e_rel = 0.25 * m * g2; // ½ μ g², μ = m/2
            let u_pot = k * qi * qj / d;
            let focus = 1.0 - u_pot / e_rel;
            let weight = 4.0 * PI * d * d * gn.abs() * focus;
            if e_rel > u_pot.abs() {
                // Restitution with ε(|g·n|) and charge exchange.
                let gabs = gn.abs();
                let one_minus_eps2 = if series {
                    2.0 * c_eps * gabs.powf(0.2) / d
                } else {
                    let e = table.epsilon(dpg * gabs.powf(0.2) / d);
                    1.0 - e * e
                };
                let de = if series {
                    // The series' leading term exceeds 1 − ε² ≤ 1 at large g (no ε exists
                    // there): use the energy loss −(μ/2)(1 − ε²)(g·n)² it defines.
                    -0.25 * m * one_minus_eps2 * gn * gn
                } else {
                    // Apply the collision rule to the velocities.
                    let eps = (1.0 - one_minus_eps2).sqrt();
                    let j = 0.5 * (1.0 + eps) * gn;
                    let vi2 = [vi[0] - j * nn[0], vi[1] - j * nn[1], vi[2] - j * nn[2]];
                    let vj2 = [vj[0] + j * nn[0], vj[1] + j * nn[1], vj[2] + j * nn[2]];
                    0.5 * m * (dot(&vi2, &vi2) + dot(&vj2, &vj2) - dot(&vi, &vi) - dot(&vj, &vj))
                };
                let sign = if qi > qj {
                    1.0
                } else if qi < qj {
                    -1.0
                } else if rng.uniform() < 0.5 {
                    1.0
                } else {
                    -1.0
                };
                let dq = c * gabs.powf(eta) * sign;
                let dq2 = (qi + dq).powi(2) + (qj - dq).powi(2) - qi * qi - qj * qj;
                delta = [0.0, weight * de, weight * dq2];
            } else if u_pot < 0.0 && p.aggregation {
                // Aggregation (dropped with aggregation = false, like the RHS): momentum-conserving
                // merger, charges add.
                let vc = [
                    0.5 * (vi[0] + vj[0]),
                    0.5 * (vi[1] + vj[1]),
                    0.5 * (vi[2] + vj[2]),
                ];
                let de =
                    0.5 * (2.0 * m) * dot(&vc, &vc) - 0.5 * m * (dot(&vi, &vi) + dot(&vj, &vj));
                let dq2 = (qi + qj).powi(2) - qi * qi - qj * qj;
                delta = [-weight, weight * de, weight * dq2];
            }
        }
        for i in 0..3 {
            // ½ n² for unordered pairs per unit volume.
            let v = 0.5 * n * n * delta[i];
            sum[i] += v;
            sum2[i] += v * v;
        }
    }
    let ns = samples as f64;
    let mut mean = [0.0; 3];
    let mut err = [0.0; 3];
    for i in 0..3 {
        mean[i] = sum[i] / ns;
        err[i] = ((sum2[i] / ns - mean[i] * mean[i]).max(0.0) / ns).sqrt();
    }
    (mean, err)
}

fn check(p: KineticParams, y: [f64; 3], samples: usize, seed: u64) {
    let rhs = KineticRhs::new(&p).unwrap();
    let f = rhs.rhs(0.0, &y).unwrap();
    let (mc, err) = monte_carlo(&p, &y, samples, seed);
    let [n, t, s] = y;
    // Per aggregate, as the RHS: dT/dt = (2/3) ė/n − T ṅ/n, dS/dt = Ṡ/n − S ṅ/n.
    let mc_rhs = [
        mc[0],
        (2.0 / 3.0) * mc[1] / n - t * mc[0] / n,
        mc[2] / n - s * mc[0] / n,
    ];
    let mc_err = [
        err[0],
        ((2.0 / 3.0 * err[1] / n).powi(2) + (t * err[0] / n).powi(2)).sqrt(),
        ((err[2] / n).powi(2) + (s * err[0] / n).powi(2)).sqrt(),
    ];
    println!(
        "B = {:.3}: rhs {f:?}\n            mc  {mc_rhs:?}\n            ±   {mc_err:?}",
        rhs.bjerrum(&y)
    );
    for i in 0..3 {
        let dev = (f[i] - mc_rhs[i]).abs();
        assert!(
            dev <= 5.0 * mc_err[i] + 1e-14 * f[i].abs(),
            "component {i}: rhs {} vs Monte Carlo {} ± {} (B = {})",
            f[i],
            mc_rhs[i],
            mc_err[i],
            rhs.bjerrum(&y)
        );
    }
}

fn params(aggregation: bool, restitution: Restitution) -> KineticParams {
    KineticParams {
        charge_exchange: 0.05,
        coulomb_strength: 1.0,
        variant: Variant::Integrals,
        aggregation,
        restitution,
        // The Monte Carlo samples the dilute (Boltzmann) collision integral: no contact value
        // (χ is pinned in tests/kinetic_enskog.rs), of instantaneous collisions (the contact
        // duration in tests/kinetic_contact_duration.rs), applying the head-on law ε(g·n) at
        // every angle (the oblique-contact correction in tests/kinetic_oblique_contacts.rs).
        enskog: Enskog::Off,
        contact_duration: ContactDuration::Off,
        oblique_contacts: ObliqueContacts::Off,
        ..Default::default()
    }
}

#[test]
fn integrals_rhs_matches_monte_carlo_collision_integral_at_several_b() {
    let n0 = KineticParams::default().initial_number_density();
    // (n, T, dq2): monomers at B ≈ 0.3, aggregates of 2 and 8 monomers at B ≈ 1 and 3.
    let states = [
        [n0, 0.2, 0.06],
        [0.5 * n0, 0.1, 0.126],
        [0.125 * n0, 0.05, 0.30],
    ];
    for (i, y) in states.iter().enumerate() {
        check(params(true, Restitution::Auto), *y, 400_000, 17 + i as u64);
    }
}

#[test]
fn restitution_only_and_series_law_match_monte_carlo() {
    let n0 = KineticParams::default().initial_number_density();
    check(params(false, Restitution::Auto), [n0, 0.1, 0.2], 300_000, 5);
    check(
        params(true, Restitution::Series),
        [0.5 * n0, 0.02, 0.03],
        300_000,
        7,
    );
}
