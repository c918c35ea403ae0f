//! Heating against cooling, restitution only (K = 0): the MD's steady granular temperature
//! against the kinetic model's closed form (docs/md-coupling-drive.md, "Heating").
//!
//! The kinetic model (integrals variant, its default restitution and Enskog factor) cools a
//! neutral monomer gas as dT/dt = −c T^{8/5}; the heating adds (2/3)·heating, so its steady
//! temperature is T_ss = (2·heating/(3c))^{5/8}. c is read off the kinetic RHS at the MD's φ, E,
//! D. The MD runs N monomers from T0 = T_ss with the heating on and averages T over the second
//! half of the run.
//!
//! `cargo run --release --example md_heated_steady -- [paper|stiff] [N] [t_end] [seeds...]`
//! (defaults: paper 2000 40 1 2). `paper`: E = 278, D = 27.8 (the paper's soft contacts, whose
//! contact duration slows the MD's collisions by ~8 %, docs/md-cooling.md); `stiff`:
//! E = 27 800 with D for C_ε = 0.05, where the kinetic theory's assumptions hold better.

use chargedgas::kinetic::{restitution::series_coefficient, KineticParams, KineticRhs};
use chargedgas::md::{Drive, MdParams, Simulation};
use chargedgas::ode::OdeSystem;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = args.first().map(String::as_str).unwrap_or("paper");
    let n: usize = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(2000);
    let t_end: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(40.0);
    let seeds: Vec<u64> = if args.len() > 3 {
        args[3..]
            .iter()
            .map(|s| s.parse())
            .collect::<Result<_, _>>()?
    } else {
        vec![1, 2]
    };
    let phi = 0.076;
    let (e, d) = match scene {
        "paper" => (278.0, 27.8),
        "stiff" => {
            let e = 27_800.0;
            (e, 0.05 * 27.8 / series_coefficient(e, 27.8))
        }
        other => return Err(format!("scene '{other}': expected paper or stiff").into()),
    };
    // The kinetic cooling constant c = −(dT/dt)/T^{8/5} at B = 0.
    let kinetic = KineticRhs::new(&KineticParams {
        phi,
        coulomb_strength: 0.0,
        elastic_strength: e,
        dissipative_strength: d,
        aggregation: false,
        ..KineticParams::default()
    })?;
    let n0 = kinetic.initial_number_density();
    let cooling = |t: f64| -> Result<f64, Box<dyn std::error::Error>> {
        let f = kinetic
            .rhs(0.0, &[n0, t, 0.0])
            .map_err(|e| format!("{e:?}"))?;
        Ok(-f[1] / t.powf(1.6))
    };
    // Heating for T_ss = 1/3 with the constant there.
    let t_target = 1.0 / 3.0;
    let heating = 1.5 * cooling(t_target)? * t_target.powf(1.6);
    let c = cooling(t_target)?;
    let t_ss = (2.0 * heating / (3.0 * c)).powf(5.0 / 8.0);
    // The leading-order (series) closed form, c = 5.682·n·χ(φ)·C_ε (docs/md-cooling.md).
    let c_series = (10.0 * std::f64::consts::PI / 21.0) / 6.0 * 4f64.powf(1.6) * libm::tgamma(3.1)
        / libm::tgamma(1.5)
        * n0
        * chargedgas::kinetic::params::carnahan_starling_contact(phi)
        * series_coefficient(e, d);
    let t_series = (2.0 * heating / (3.0 * c_series)).powf(5.0 / 8.0);
    println!(
        "scene {scene}: E = {e}, D = {d:.4}, phi = {phi}, N = {n}, heating = {heating:.6}; \
         kinetic c = {c:.6} at T_ss (at T = 0.01: {:.6}), kinetic steady T_ss = {t_ss:.6}; \
         leading-order closed form {t_series:.6}",
        cooling(0.01)?
    );
    for seed in seeds {
        let p = MdParams {
            n_particles: n,
            phi,
            elastic_strength: e,
            dissipative_strength: d,
            coulomb_strength: 0.0,
            charge_exchange: 0.0,
            initial_temperature: t_ss,
            seed,
            threads: 2,
            ..MdParams::default()
        };
        let mut sim = Simulation::new(&p)?;
        sim.set_drive(Drive {
            heating,
            ..Drive::default()
        })?;
        let started = std::time::Instant::now();
        let samples = 200;
        let (mut sum, mut sum2, mut count) = (0.0, 0.0, 0);
        for k in 1..=samples {
            let t = t_end * k as f64 / samples as f64;
            sim.advance_to(t)?;
            if 2 * k > samples {
                let temp = sim.temperature();
                sum += temp;
                sum2 += temp * temp;
                count += 1;
            }
        }
        let mean = sum / count as f64;
        let spread = (sum2 / count as f64 - mean * mean).max(0.0).sqrt();
        let totals = sim.drive_totals();
        println!(
            "seed {seed}: MD T over t = {:.0}..{t_end} = {mean:.5} (sample spread {spread:.5}), \
             T_MD/T_ss = {:.4}; injected {:.1}, dissipated {:.1}; {} steps in {:.0} s",
            t_end / 2.0,
            mean / t_ss,
            totals.heating_energy,
            totals.dissipated_energy,
            sim.steps_taken(),
            started.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
