//! One oblique two-body collision in the MD engine against the pair equations of the kinetic
//! model (docs/kinetic-oblique-contacts.md): two monomers approach at relative speed g along x
//! and touch with their line of centres at angle θ to it (normal speed g_n = g cos θ, tangential
//! g_t = g sin θ). Printed per θ: λ = (g_t/g_n)² ξ, ξ = (g_n²/E)^{2/5}, the centrifugal term of
//! the relative motion in the units of the Hertz force, and the energy the contact dissipated,
//! ¼(g_n,in² − g_n,out²) (g_n,out along the line of centres at separation), over ¼(1 − ε(g_n)²)g_n²
//! of the head-on pair equation for: the engine, the oblique pair equation
//! (`oblique_collision`, exact centrifugal force) and its first order in λ (the kinetic model's
//! `centrifugal_sensitivity`, series to (ξX)²).
//!
//! `cargo run --release --example md_oblique_restitution -- [G] [E] [D]`

use chargedgas::kinetic::restitution::{
    centrifugal_sensitivity, delta_per_g15, oblique_collision, RestitutionTable, CENTRIFUGAL_TERMS,
};
use chargedgas::md::{hertz_contact_duration, MdParams, Particles, Simulation};

fn arg(i: usize, name: &str, default: f64) -> Result<f64, String> {
    match std::env::args().nth(i) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("{name}: not a number: {s:?}")),
        None => Ok(default),
    }
}

/// Dissipated energy of one collision at relative speed g and contact angle θ, 400 steps per
/// elastic contact duration.
pub fn engine_loss(e: f64, d: f64, g: f64, theta: f64) -> Result<f64, String> {
    let dt = hertz_contact_duration(e, g * theta.cos()) / 400.0;
    let c = 3.0;
    let gap = 0.37 * g * dt;
    let (nx, ny) = (theta.cos(), theta.sin());
    let particles = Particles {
        pos: [
            vec![c - 0.5 * (nx + gap), c + 0.5 * (nx + gap)],
            vec![c - 0.5 * ny, c + 0.5 * ny],
            vec![c, c],
        ],
        vel: [vec![g / 2.0, -g / 2.0], vec![0.0, 0.0], vec![0.0, 0.0]],
        q: vec![0.0, 0.0],
    };
    let params = MdParams {
        n_particles: 2,
        phi: 2.0 * std::f64::consts::PI / (6.0 * 216.0),
        elastic_strength: e,
        dissipative_strength: d,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        time_step: Some(dt),
        ..Default::default()
    };
    let mut sim = Simulation::with_particles(&params, particles).map_err(|e| e.to_string())?;
    while sim.collisions() == 0 || sim.contacts() > 0 {
        sim.step();
        if sim.steps_taken() > 100_000 {
            return Err(format!("no separation at theta = {theta}"));
        }
    }
    let (p, v) = (sim.positions(), sim.velocities());
    let r = [0, 1, 2].map(|k| p[k][1] - p[k][0]);
    let len = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
    let g_out = (0..3)
        .map(|k| (v[k][1] - v[k][0]) * r[k] / len)
        .sum::<f64>();
    let g_in = g * theta.cos();
    Ok(0.25 * (g_in * g_in - g_out * g_out))
}

/// Loss over the head-on law's at (g_n, g_t) for the oblique pair equation and for its first
/// order: (exact, first order).
pub fn pair_equation_ratios(e: f64, d: f64, g_n: f64, g_t: f64) -> (f64, f64) {
    let delta = delta_per_g15(e, d) * g_n.powf(0.2);
    let xi = (g_n * g_n / e).powf(0.4);
    let lambda = (g_t / g_n).powi(2) * xi;
    let head_on = 1.0 - RestitutionTable::new(0.0).epsilon(delta).powi(2);
    let exact = 1.0 - oblique_collision(delta, lambda, xi, 600).epsilon.powi(2);
    let first: f64 = (0..CENTRIFUGAL_TERMS)
        .map(|k| xi.powi(k as i32) * centrifugal_sensitivity(delta, k, 600))
        .sum();
    (exact / head_on, 1.0 - lambda * delta * first / head_on)
}

fn run() -> Result<(), String> {
    let (g, e, d) = (arg(1, "G", 1.0)?, arg(2, "E", 278.0)?, arg(3, "D", 27.8)?);
    let law = RestitutionTable::new(0.0);
    println!("g {g} E {e} D {d}; loss over the head-on law's");
    println!(
        "{:>6} {:>8} {:>8} {:>10} {:>8} {:>9} {:>11}",
        "theta", "g_n", "lambda", "eps(g_n)", "engine", "pair eq.", "first order"
    );
    for deg in [0.0, 15.0, 30.0, 45.0, 60.0, 70.0, 80.0] {
        let theta = f64::to_radians(deg);
        let (g_n, g_t) = (g * theta.cos(), g * theta.sin());
        let eps = law.epsilon(delta_per_g15(e, d) * g_n.powf(0.2));
        let model = 0.25 * (1.0 - eps * eps) * g_n * g_n;
        let lambda = theta.tan().powi(2) * (g_n * g_n / e).powf(0.4);
        let (exact, first) = pair_equation_ratios(e, d, g_n, g_t);
        println!(
            "{deg:6.0} {g_n:8.4} {lambda:8.4} {eps:10.5} {:8.4} {exact:9.4} {first:11.4}",
            engine_loss(e, d, g, theta)? / model
        );
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("md_oblique_restitution: {e}");
        std::process::exit(1);
    }
}
