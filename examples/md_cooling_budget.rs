//! Where the neutral-cooling gap between the MD and the kinetic `integrals` model comes from
//! (issue 11 item 2, docs/study-kinetic-vs-md.md "Neutral cooling"): the MD's cooling is split
//! into its collision rate and its energy loss per collision, each compared with the kinetic
//! model's at the MD's own temperature (not at equal time, so the comparison does not inherit
//! the temperature difference the gap has built up).
//!
//! Per window of Δt* the MD (K = 0, φ, E, D of the paper, N monomers, one seed) gives the
//! collision onsets per time ν_MD, the damping power P_MD (energy dissipated per time) and the
//! mean kinetic temperature T; the kinetic model gives, at (n0, T, ⟨δq²⟩ = 0), its collision
//! rate and dissipation per volume times the box volume (`KineticRhs::volume_rates`, Eqs. 5–6
//! with the exact ε(g) of docs/kinetic-restitution-law.md), with the Enskog factor on. Printed:
//! ν_MD/ν_kin, P_MD/P_kin and their quotient (loss per collision, MD over kinetic), the
//! contact-duration factor 1/(1 + ν_E τ_c/2) at that T, the share of energy held in
//! contacts, and the velocity distribution's kurtosis a₂ = (3/5)⟨v⁴⟩/⟨v²⟩² − 1 (0 for a
//! Maxwellian; < 0: a depleted high-speed tail, fewer of the most dissipative collisions).
//!
//! `cargo run --release --example md_cooling_budget -- N SEED T_END DT [E] [D]`

use chargedgas::kinetic::{KineticParams, KineticRhs};
use chargedgas::md::{hertz_contact_duration, MdParams, Simulation};
use std::f64::consts::PI;

fn arg(i: usize, name: &str, default: Option<f64>) -> Result<f64, String> {
    match std::env::args().nth(i) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("{name}: not a number: {s:?}")),
        None => default.ok_or(format!(
            "usage: md_cooling_budget N SEED T_END DT [E] [D] (missing {name})"
        )),
    }
}

fn run() -> Result<(), String> {
    let n = arg(1, "N", None)? as usize;
    let seed = arg(2, "SEED", None)? as u64;
    let (t_end, dt) = (arg(3, "T_END", None)?, arg(4, "DT", None)?);
    let (e, d) = (arg(5, "E", Some(278.0))?, arg(6, "D", Some(27.8))?);
    let phi = 0.076;
    let kinetic = KineticParams {
        phi,
        coulomb_strength: 0.0,
        elastic_strength: e,
        dissipative_strength: d,
        ..Default::default()
    };
    let rhs = KineticRhs::new(&kinetic).map_err(|e| e.to_string())?;
    let md_params = MdParams {
        n_particles: n,
        phi,
        elastic_strength: e,
        dissipative_strength: d,
        coulomb_strength: 0.0,
        initial_temperature: kinetic.initial_temperature,
        threads: 1,
        seed,
        ..Default::default()
    };
    let md_err = |e: chargedgas::md::MdError| e.to_string();
    let mut sim = Simulation::new(&md_params).map_err(md_err)?;
    let volume = sim.box_length().powi(3);
    let n0 = rhs.initial_number_density();
    let chi = rhs.enskog_factor();
    println!(
        "N {n} seed {seed} phi {phi} E {e} D {d} chi {chi:.4} load {:?}",
        load_average()
    );
    println!(
        "{:>6} {:>9} {:>8} {:>8} {:>8} {:>8} {:>9} {:>8}",
        "t*", "T", "nu/kin", "P/kin", "loss/kin", "1/(1+nt)", "contactE", "a2"
    );
    let windows = (t_end / dt).ceil().max(1.0) as usize;
    for w in 0..windows {
        let (t, t_next) = (sim.time(), (dt * (w + 1) as f64).min(t_end));
        let (c0, q0) = (sim.collisions(), sim.drive_totals().dissipated_energy);
        // Mean T over the window from ten samples (T falls by ≲ 10 % per window).
        let mut t_sum = 0.0;
        let mut contact_sum = 0.0;
        let mut a2_sum = 0.0;
        let samples = 10;
        for k in 1..=samples {
            sim.advance_to(t + (t_next - t) * k as f64 / samples as f64)
                .map_err(md_err)?;
            t_sum += sim.temperature();
            contact_sum += sim.contact_energy();
            a2_sum += kurtosis(sim.velocities());
        }
        let temp = t_sum / samples as f64;
        let elapsed = sim.time() - t;
        let nu_md = (sim.collisions() - c0) as f64 / elapsed;
        let p_md = (sim.drive_totals().dissipated_energy - q0) / elapsed;
        let rates = rhs
            .volume_rates(&[n0, temp, 0.0], n0)
            .map_err(|e| e.reason)?;
        let (nu_kin, p_kin) = (rates.collisions * volume, rates.dissipation * volume);
        let g = (PI * temp).sqrt();
        let nu_e = 4.0 * n0 * chi * g;
        let duration_factor = 1.0 / (1.0 + 0.5 * nu_e * hertz_contact_duration(e, g));
        let kinetic_energy = 1.5 * n as f64 * temp;
        let contact_share = contact_sum / samples as f64 / kinetic_energy;
        println!(
            "{:6.2} {:9.5} {:8.4} {:8.4} {:8.4} {:8.4} {:9.4} {:+8.4}",
            0.5 * (t + t_next),
            temp,
            nu_md / nu_kin,
            p_md / p_kin,
            (p_md / nu_md) / (p_kin / nu_kin),
            duration_factor,
            contact_share,
            a2_sum / samples as f64
        );
    }
    Ok(())
}

/// a₂ = (3/5)⟨v⁴⟩/⟨v²⟩² − 1 of the particle speeds (the first Sonine coefficient).
fn kurtosis([vx, vy, vz]: [&[f64]; 3]) -> f64 {
    let (mut m2, mut m4) = (0.0, 0.0);
    for i in 0..vx.len() {
        let v2 = vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
        m2 += v2;
        m4 += v2 * v2;
    }
    let n = vx.len() as f64;
    0.6 * (m4 / n) / (m2 / n).powi(2) - 1.0
}

fn load_average() -> Option<String> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
}

fn main() {
    if let Err(e) = run() {
        eprintln!("md_cooling_budget: {e}");
        std::process::exit(1);
    }
}
