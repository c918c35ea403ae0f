//! Two-body head-on collisions in the engine against an independent integration of the pair
//! equation ξ'' = −2Eξ^{3/2} − 2Dξ^{1/2}ξ' (unit masses, m_eff = 1/2), and the leading
//! viscoelastic series coefficient (design note md-engine.md, "Facts you can use to test").

use chargedgas::md::{hertz_contact_duration, MdParams, Particles, Simulation};

const E: f64 = 278.0;
const D: f64 = 27.8;

/// Box edge 6 for two particles.
fn two_body_params(e: f64, d: f64, dt: f64) -> MdParams {
    MdParams {
        n_particles: 2,
        phi: 2.0 * std::f64::consts::PI / (6.0 * 216.0),
        elastic_strength: e,
        dissipative_strength: d,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        time_step: Some(dt),
        ..Default::default()
    }
}

/// Restitution coefficient measured in the engine: head-on along x at relative speed g, contact
/// starting a fraction of a step after t = 0, run until the pair has separated.
fn engine_restitution(e: f64, d: f64, g: f64, steps_per_contact: f64) -> f64 {
    let dt = hertz_contact_duration(e, g) / steps_per_contact;
    let gap = 0.37 * g * dt;
    let c = 3.0;
    let particles = Particles {
        pos: [
            vec![c - 0.5 - gap / 2.0, c + 0.5 + gap / 2.0],
            vec![c, c],
            vec![c, c],
        ],
        vel: [vec![g / 2.0, -g / 2.0], vec![0.0, 0.0], vec![0.0, 0.0]],
        q: vec![0.0, 0.0],
    };
    let mut sim = Simulation::with_particles(&two_body_params(e, d, dt), particles).unwrap();
    let max_steps = (20.0 * steps_per_contact) as u64;
    while sim.collisions() == 0 || sim.contacts() > 0 {
        sim.step();
        assert!(sim.steps_taken() < max_steps, "no separation at g = {g}");
    }
    let v = sim.velocities();
    (v[0][1] - v[0][0]) / g
}

/// The pair ODE in (ξ, ξ') by classical RK4 with `steps_per_contact`·(contact time) resolution,
/// from ξ = 0, ξ' = g to the return to ξ = 0 (located by cubic Hermite interpolation).
/// `clamp`: force floored at zero (no tensile force), to show which law the engine follows.
fn ode_restitution(e: f64, d: f64, g: f64, clamp: bool) -> f64 {
    let accel = |xi: f64, v: f64| {
        let s = xi.max(0.0).sqrt();
        let force = s * (e * xi.max(0.0) + d * v);
        -2.0 * if clamp { force.max(0.0) } else { force }
    };
    let h = hertz_contact_duration(e, g) / 200_000.0;
    let (mut xi, mut v) = (0.0, g);
    loop {
        let k1 = (v, accel(xi, v));
        let k2 = (
            v + 0.5 * h * k1.1,
            accel(xi + 0.5 * h * k1.0, v + 0.5 * h * k1.1),
        );
        let k3 = (
            v + 0.5 * h * k2.1,
            accel(xi + 0.5 * h * k2.0, v + 0.5 * h * k2.1),
        );
        let k4 = (v + h * k3.1, accel(xi + h * k3.0, v + h * k3.1));
        let xi_new = xi + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0);
        let v_new = v + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1);
        if xi_new <= 0.0 && v_new < 0.0 {
            // Crossing inside the step: linear interpolation of ξ' at the root of the cubic
            // Hermite ξ(s) (secant start, Newton refinement).
            let (a0, a1) = (accel(xi, v), accel(xi_new.max(0.0), v_new));
            let xi_at = |s: f64| {
                let (h00, h10, h01, h11) = (
                    2.0 * s.powi(3) - 3.0 * s * s + 1.0,
                    s.powi(3) - 2.0 * s * s + s,
                    -2.0 * s.powi(3) + 3.0 * s * s,
                    s.powi(3) - s * s,
                );
                h00 * xi + h10 * h * v + h01 * xi_new + h11 * h * v_new
            };
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                if xi_at(mid) > 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            let s = 0.5 * (lo + hi);
            // ξ'(s) from the Hermite interpolant of ξ' with slopes a0, a1.
            let (h00, h10, h01, h11) = (
                2.0 * s.powi(3) - 3.0 * s * s + 1.0,
                s.powi(3) - 2.0 * s * s + s,
                -2.0 * s.powi(3) + 3.0 * s * s,
                s.powi(3) - s * s,
            );
            let v_end = h00 * v + h10 * h * a0 + h01 * v_new + h11 * h * a1;
            return -v_end / g;
        }
        xi = xi_new;
        v = v_new;
    }
}

#[test]
fn engine_restitution_matches_the_pair_ode_from_1e_3_to_10() {
    for g in [1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0, 10.0] {
        let engine = engine_restitution(E, D, g, 400.0);
        let reference = ode_restitution(E, D, g, false);
        let rel = (engine / reference - 1.0).abs();
        println!("g = {g:>6}: engine {engine:.8}, ode {reference:.8}, rel {rel:.2e}");
        assert!(rel <= 1e-3, "g = {g}: engine {engine}, ODE {reference}");
    }
}

#[test]
fn tensile_end_of_contact_is_not_clamped() {
    // docs/md-contact-force.md: the force may turn attractive at the end of a contact. The
    // clamped law gives a measurably different ε; the engine follows the unclamped one.
    for g in [0.01, 1.0] {
        let engine = engine_restitution(E, D, g, 400.0);
        let free = ode_restitution(E, D, g, false);
        let clamped = ode_restitution(E, D, g, true);
        println!("g = {g}: engine {engine}, unclamped {free}, clamped {clamped}");
        assert!((engine - free).abs() < 0.2 * (clamped - free).abs());
    }
}

/// C₁ = √π Γ(3/5) / (2^{1/5} 5^{2/5} Γ(21/10)) (Brilliantov & Pöschel).
fn c1() -> f64 {
    const GAMMA_3_5: f64 = 1.489_192_248_812_817;
    const GAMMA_21_10: f64 = 1.046_485_846_853_560_5;
    std::f64::consts::PI.sqrt() * GAMMA_3_5 / (2f64.powf(0.2) * 5f64.powf(0.4) * GAMMA_21_10)
}

#[test]
fn leading_series_coefficient_is_recovered_at_small_g() {
    // ε = 1 − γ₁ g^{1/5} + γ₂ g^{2/5} − …, γ₁ = C₁ A κ^{2/5}, A = 2D/(3E),
    // κ = (3/2)^{5/2} E / m_eff with m_eff = 1/2.
    let a = 2.0 * D / (3.0 * E);
    let kappa = 1.5f64.powf(2.5) * E / 0.5;
    let gamma1 = c1() * a * kappa.powf(0.4);
    assert!((gamma1 - 1.445).abs() < 2e-3, "γ₁ = {gamma1}");
    // y(s) = (1 − ε)/s with s = g^{1/5} is γ₁ − γ₂ s + O(s²): quadratic extrapolation to s = 0.
    let samples: Vec<(f64, f64)> = [1e-9, 1e-8, 1e-7]
        .iter()
        .map(|&g| {
            let s = f64::powf(g, 0.2);
            (s, (1.0 - engine_restitution(E, D, g, 2000.0)) / s)
        })
        .collect();
    let [(s0, y0), (s1, y1), (s2, y2)] = [samples[0], samples[1], samples[2]];
    let at_zero = y0 * s1 * s2 / ((s0 - s1) * (s0 - s2))
        + y1 * s0 * s2 / ((s1 - s0) * (s1 - s2))
        + y2 * s0 * s1 / ((s2 - s0) * (s2 - s1));
    println!("samples {samples:?}; extrapolated γ₁ = {at_zero}, theory {gamma1}");
    assert!(
        (at_zero / gamma1 - 1.0).abs() < 2e-3,
        "{at_zero} vs {gamma1}"
    );
    // The next coefficient has the predicted sign and size, γ₂ = (3/5) γ₁².
    let gamma2 = 0.6 * gamma1 * gamma1;
    let slope = -(y1 - y0) / (s1 - s0);
    assert!(
        (slope / gamma2 - 1.0).abs() < 0.1,
        "γ₂ ≈ {slope} vs {gamma2}"
    );
}

#[test]
fn default_time_step_is_a_fiftieth_of_a_contact() {
    let p = MdParams::default();
    let dt = chargedgas::md::default_time_step(&p);
    assert!((dt - 0.005).abs() < 3e-4, "{dt}");
    // At the default step the engine's ε at g = 1 is still within 1 % of the exact value.
    let engine = engine_restitution(E, D, 1.0, hertz_contact_duration(E, 1.0) / dt);
    let reference = ode_restitution(E, D, 1.0, false);
    println!("default dt = {dt}: engine ε(1) = {engine}, exact {reference}");
    assert!((engine / reference - 1.0).abs() < 1e-2);
}
