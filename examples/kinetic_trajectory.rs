//! Prints the kinetic model's trajectory at given reduced times as CSV, straight from the
//! library (no FMI). The FMPy suite compares the FMU against it.
//!
//! ```text
//! cargo run --release --example kinetic_trajectory -- --phi 0.1 --K 2 --variant table \
//!     --times times.txt
//! ```
//! Options: --phi --K --E --D --C_dq --eta --T0_star --rtol (numbers), --variant
//! integrals|table, --aggregation true|false, --restitution auto|exact|series, --enskog
//! auto|on|off, --times FILE (one reduced time per line, increasing).

use chargedgas::kinetic::{Enskog, KineticParams, KineticSim, Restitution, Variant};
use std::process::ExitCode;

fn parse(args: &[String]) -> Result<(KineticParams, Vec<f64>), String> {
    let mut p = KineticParams::default();
    let mut times = Vec::new();
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let value = it
            .next()
            .ok_or_else(|| format!("{flag} needs a value"))?
            .as_str();
        let number = || {
            value
                .parse::<f64>()
                .map_err(|e| format!("{flag} {value}: {e}"))
        };
        match flag.as_str() {
            "--phi" => p.phi = number()?,
            "--K" => p.coulomb_strength = number()?,
            "--E" => p.elastic_strength = number()?,
            "--D" => p.dissipative_strength = number()?,
            "--C_dq" => p.charge_exchange = number()?,
            "--eta" => p.charge_exchange_exponent = number()?,
            "--T0_star" => p.initial_temperature = number()?,
            "--rtol" => p.rtol = number()?,
            "--variant" => {
                p.variant = match value {
                    "integrals" => Variant::Integrals,
                    "table" => Variant::Table,
                    _ => return Err(format!("--variant {value}: integrals or table")),
                }
            }
            "--aggregation" => {
                p.aggregation = value
                    .parse()
                    .map_err(|_| format!("--aggregation {value}: true or false"))?
            }
            "--restitution" => {
                p.restitution = match value {
                    "auto" => Restitution::Auto,
                    "exact" => Restitution::Exact,
                    "series" => Restitution::Series,
                    _ => return Err(format!("--restitution {value}: auto, exact or series")),
                }
            }
            "--enskog" => {
                p.enskog = match value {
                    "auto" => Enskog::Auto,
                    "on" => Enskog::On,
                    "off" => Enskog::Off,
                    _ => return Err(format!("--enskog {value}: auto, on or off")),
                }
            }
            "--times" => {
                let text = std::fs::read_to_string(value).map_err(|e| format!("{value}: {e}"))?;
                for line in text.lines().filter(|l| !l.trim().is_empty()) {
                    times.push(
                        line.trim()
                            .parse::<f64>()
                            .map_err(|e| format!("{value}: {line}: {e}"))?,
                    );
                }
            }
            _ => return Err(format!("unknown option {flag}")),
        }
    }
    Ok((p, times))
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (params, times) = parse(&args)?;
    let mut sim = KineticSim::new(&params, 0.0).map_err(|e| e.to_string())?;
    println!("t_star,n_star,T_star,dq2_star,B,d_star");
    for t in times {
        if t > sim.time() {
            sim.advance_to(t).map_err(|e| e.to_string())?;
        }
        let o = sim.observables();
        println!(
            "{:?},{:?},{:?},{:?},{:?},{:?}",
            sim.time(),
            o.n,
            o.temperature,
            o.dq2,
            o.bjerrum,
            o.diameter
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("kinetic_trajectory: {e}");
            ExitCode::FAILURE
        }
    }
}
