//! Where the charged gas's kinetic energy goes (docs/study-kinetic-vs-md.md, "Neutral cooling",
//! the charged scene): the MD's kinetic-energy balance split into the contacts' damping, their
//! elastic energy and the work of the Coulomb forces,
//!   W_C(t) = ΔKE + D(t) + ΔU_contact,
//! W_C < 0 when the Coulomb forces drain kinetic energy (charges exchanged at contact pull the
//! partners back as they separate; the kinetic model of Eqs. 5–7 has no such term). Printed per
//! t*, per monomer in units of T: T, the dissipated energy (2/3)D/N, the Coulomb work
//! (2/3)W_C/N, the Coulomb energy (2/3)U_C/N, ⟨δq²⟩ and B.
//!
//! `cargo run --release --example md_coulomb_work -- N SEED T_END [K] [C_DQ]` (the paper's scene:
//! φ = 0.076, E = 278, D = 27.8, T0 = 1/3; K = 1, C_Δq = 0.1 unless given; one thread)

use chargedgas::md::{MdParams, Simulation};

fn arg(i: usize, name: &str, default: Option<f64>) -> Result<f64, String> {
    match std::env::args().nth(i) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("{name}: not a number: {s:?}")),
        None => default.ok_or_else(|| format!("missing argument {name}")),
    }
}

fn run() -> Result<(), String> {
    let n = arg(1, "N", None)? as usize;
    let seed = arg(2, "SEED", None)? as u64;
    let t_end = arg(3, "T_END", None)?;
    let (k, c) = (arg(4, "K", Some(1.0))?, arg(5, "C_DQ", Some(0.1))?);
    let params = MdParams {
        n_particles: n,
        phi: 0.076,
        elastic_strength: 278.0,
        dissipative_strength: 27.8,
        coulomb_strength: k,
        charge_exchange: c,
        initial_temperature: 1.0 / 3.0,
        threads: 1,
        seed,
        ..Default::default()
    };
    let mut sim = Simulation::new(&params).map_err(|e| e.to_string())?;
    let per = 2.0 / (3.0 * n as f64);
    let (ke0, uc0) = (sim.kinetic_energy(), sim.contact_energy());
    println!("N {n} seed {seed} K {k} C_dq {c}");
    println!(
        "{:>6} {:>9} {:>10} {:>11} {:>10} {:>9} {:>8}",
        "t*", "T", "dissip", "Coulomb W", "U_C", "dq2", "W/T"
    );
    let mut t = 0.5;
    while t <= t_end + 1e-9 {
        sim.advance_to(t).map_err(|e| e.to_string())?;
        let dissipated = sim.drive_totals().dissipated_energy;
        let work = sim.kinetic_energy() - ke0 + dissipated + sim.contact_energy() - uc0;
        let q = sim.charges();
        let dq2 = q.iter().map(|x| x * x).sum::<f64>() / n as f64;
        let temp = sim.temperature();
        println!(
            "{t:6.2} {temp:9.5} {:10.5} {:11.5} {:10.5} {dq2:9.5} {:8.4}",
            per * dissipated,
            per * work,
            per * sim.coulomb_energy(),
            per * work / temp
        );
        t += 0.5;
    }
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("md_coulomb_work: {e}");
        std::process::exit(1);
    }
}
