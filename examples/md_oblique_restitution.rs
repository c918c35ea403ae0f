//! One oblique two-body collision in the MD engine against the kinetic model's head-on law ε(g_n)
//! (docs/kinetic-contact-duration.md, "Oblique soft contacts"): two monomers approach at relative
//! speed g along x and touch with their line of centres at angle θ to it (normal speed
//! g_n = g cos θ, tangential g_t = g sin θ). Printed per θ: the energy the contact dissipated,
//! ¼(g_n,in² − g_n,out²) (g_n,out along the line of centres at separation), over ¼(1 − ε(g_n)²)g_n²
//! of the head-on pair equation, and λ = (g_t/g_n)² g_n^{4/5} E^{−2/5}, the centrifugal term of the
//! relative motion in the units of the Hertz force.
//!
//! `cargo run --release --example md_oblique_restitution -- [G] [E] [D]`

use chargedgas::kinetic::restitution::{delta_per_g15, RestitutionTable};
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
fn engine_loss(e: f64, d: f64, g: f64, theta: f64) -> Result<f64, String> {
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

fn run() -> Result<(), String> {
    let (g, e, d) = (arg(1, "G", 1.0)?, arg(2, "E", 278.0)?, arg(3, "D", 27.8)?);
    let law = RestitutionTable::new(0.0);
    println!("g {g} E {e} D {d}");
    println!(
        "{:>6} {:>8} {:>8} {:>10} {:>12}",
        "theta", "g_n", "lambda", "eps(g_n)", "loss/model"
    );
    for deg in [0.0, 15.0, 30.0, 45.0, 60.0, 70.0, 80.0] {
        let theta = f64::to_radians(deg);
        let g_n = g * theta.cos();
        let eps = law.epsilon(delta_per_g15(e, d) * g_n.powf(0.2));
        let model = 0.25 * (1.0 - eps * eps) * g_n * g_n;
        let lambda = theta.tan().powi(2) * g_n.powf(0.8) * e.powf(-0.4);
        println!(
            "{deg:6.0} {g_n:8.4} {lambda:8.4} {eps:10.5} {:12.5}",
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
