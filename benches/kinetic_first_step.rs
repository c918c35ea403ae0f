//! The cost of the kinetic FMU's first communication step (issue 8: at most ~1 s for every valid
//! parameter set) over a grid of valid E and D, each point in a fresh process, so that it pays
//! for every process-wide table it needs, as a first instance in an importer would.
//!
//! `cargo bench --bench kinetic_first_step` prints one line per point: the time of
//! fmi2ExitInitializationMode (model construction) and of the first fmi2DoStep of the default
//! experiment (47.8 s / 1000), and the maximum of their sum; it exits non-zero if that exceeds 1 s.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::importer::Importer;
use chargedgas::fmus::{kinetic, FMU_TYPES};
use std::process::Command;
use std::time::Instant;

const ES: [f64; 7] = [1e-6, 1e-3, 1.0, 278.0, 1e5, 1e8, 1e12];
const DS: [f64; 8] = [0.0, 1e-6, 1e-2, 27.8, 3e3, 1e6, 1e9, 1e12];

fn point(e: f64, d: f64) -> Result<(f64, f64), String> {
    let f = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).ok_or("instantiate")?;
    let vrs = [kinetic::Var::E as u32, kinetic::Var::D as u32];
    if f.set_real(&vrs, &[e, d]) != fmi2Status::OK {
        return Err(f.last_message());
    }
    let t = Instant::now();
    if f.initialize(None) != fmi2Status::OK {
        return Err(f.last_message());
    }
    let init = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let h = kinetic::DESCRIPTION.default_experiment.step_size;
    if f.do_step(0.0, h) != fmi2Status::OK {
        return Err(f.last_message());
    }
    Ok((init, t.elapsed().as_secs_f64()))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--point") {
        let (e, d): (f64, f64) = (
            args[i + 1].parse().unwrap_or(f64::NAN),
            args[i + 2].parse().unwrap_or(f64::NAN),
        );
        match point(e, d) {
            Ok((init, step)) => println!("{init} {step}"),
            Err(msg) => println!("error {msg}"),
        }
        return;
    }
    let exe = std::env::current_exe().expect("own path");
    let mut worst = (0.0, 0.0, 0.0);
    let mut failures = 0;
    println!("| E | D | construction (s) | first step (s) | sum (s) |");
    println!("|---|---|---|---|---|");
    for e in ES {
        for d in DS {
            let out = Command::new(&exe)
                .args(["--point", &e.to_string(), &d.to_string()])
                .output()
                .expect("run a point");
            let text = String::from_utf8_lossy(&out.stdout).trim().to_string();
            let nums: Vec<f64> = text
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            if let [init, step] = nums[..] {
                println!(
                    "| {e:e} | {d:e} | {init:.3} | {step:.3} | {:.3} |",
                    init + step
                );
                if init + step > worst.2 {
                    worst = (e, d, init + step);
                }
            } else {
                failures += 1;
                println!("| {e:e} | {d:e} | failed: {text} | | |");
            }
        }
    }
    println!(
        "\nmax construction + first step: {:.3} s at E = {:e}, D = {:e}; {} points, {failures} failed",
        worst.2,
        worst.0,
        worst.1,
        ES.len() * DS.len()
    );
    if worst.2 > 1.0 || failures > 0 {
        std::process::exit(1);
    }
}
