//! Collision rate of the elastic MD gas against the Enskog rate (docs/study-kinetic-vs-md.md,
//! "The Enskog factor over-counts collisions"): N monomers at φ, contact strength E, no
//! damping, no Coulomb, T0; after 3 free-flight times, collision onsets are counted over 20.
//! Prints the rate over the dilute (Boltzmann) one 2Nn√(πT), that over Carnahan–Starling χ, and
//! ν_E τ_c (Enskog collision frequency times the elastic Hertz contact duration at √(πT)).
//!
//! `cargo run --release --example md_collision_rate -- N PHI E T0`

use chargedgas::md::{hertz_contact_duration, MdParams, Simulation};
use std::f64::consts::PI;

fn arg(i: usize, name: &str) -> Result<f64, String> {
    let s = std::env::args().nth(i).ok_or(format!(
        "usage: md_collision_rate N PHI E T0 (missing {name})"
    ))?;
    s.parse()
        .map_err(|_| format!("{name}: not a number: {s:?}"))
}

fn run() -> Result<(), String> {
    let (n, phi, e, t0) = (
        arg(1, "N")? as usize,
        arg(2, "PHI")?,
        arg(3, "E")?,
        arg(4, "T0")?,
    );
    let params = MdParams {
        n_particles: n,
        phi,
        elastic_strength: e,
        dissipative_strength: 0.0,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        initial_temperature: t0,
        threads: 2,
        seed: 3,
        ..Default::default()
    };
    let md = |e: chargedgas::md::MdError| e.to_string();
    let mut sim = Simulation::new(&params).map_err(md)?;
    let density = 6.0 * phi / PI;
    let chi = (1.0 - phi / 2.0) / (1.0 - phi).powi(3);
    let free_time = 1.0 / (4.0 * density * chi * (PI * t0).sqrt());
    sim.advance_to(3.0 * free_time).map_err(md)?;
    let (c0, t_start, t) = (sim.collisions(), sim.time(), sim.temperature());
    sim.advance_to(t_start + 20.0 * free_time).map_err(md)?;
    let rate = (sim.collisions() - c0) as f64 / (sim.time() - t_start);
    let dilute = 2.0 * n as f64 * density * (PI * t).sqrt();
    let nu_tau = 4.0 * density * chi * (PI * t).sqrt() * hertz_contact_duration(e, (PI * t).sqrt());
    println!(
        "N {n} phi {phi} E {e} T {t:.4}: rate/dilute {:.4}, chi_CS {chi:.4}, rate/Enskog {:.4}, \
         nu_E tau_c {nu_tau:.4}, 1/(1 + nu_E tau_c/2) {:.4}",
        rate / dilute,
        rate / dilute / chi,
        1.0 / (1.0 + 0.5 * nu_tau)
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("md_collision_rate: {e}");
        std::process::exit(1);
    }
}
