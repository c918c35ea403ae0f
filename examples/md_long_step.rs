//! One long MD communication step through the C entry points, printing the progress lines the
//! FMU logs (category logStatusPending, every 5 s) and what a step past the cap is told.
//!
//! `cargo run --release --example md_long_step [-- SECONDS]` (default: a step of about 12 s at
//! the default N = 2000 with Coulomb; the step size is calibrated from a short first step).

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::importer::Importer;
use chargedgas::fmus::{md, FMU_TYPES};
use std::time::Instant;

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(12.0);
    let Some(mut f) = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid) else {
        eprintln!("cannot instantiate");
        std::process::exit(1);
    };
    if f.initialize(None) != fmi2Status::OK {
        eprintln!("{}", f.last_message());
        std::process::exit(1);
    }
    let (_, dt) = f.get_real(&[md::Var::TimeStepUsed as u32]);
    let t = Instant::now();
    let h0 = 20.0 * dt[0];
    if f.do_step(0.0, h0) != fmi2Status::OK {
        eprintln!("{}", f.last_message());
        std::process::exit(1);
    }
    let per_step = t.elapsed().as_secs_f64() / 20.0;
    let h = (seconds / per_step).round() * dt[0];
    println!(
        "N = 2000, dt = {:.3e} s, {:.1} ms per MD step: a step of h = {h:.4e} s ({:.0} MD steps)",
        dt[0],
        per_step * 1e3,
        h / dt[0]
    );
    f.clear_messages();
    let t = Instant::now();
    let status = f.do_step(h0, h);
    println!(
        "fmi2DoStep -> {status:?} after {:.1} s",
        t.elapsed().as_secs_f64()
    );
    for (s, cat, m) in f.messages() {
        println!("  [{cat} {s:?}] {m}");
    }
    f.clear_messages();
    let status = f.do_step(h0 + h, 1e6);
    println!("fmi2DoStep(h = 1e6 s) -> {status:?}: {}", f.last_message());
}
