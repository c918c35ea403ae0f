//! One-time cost of the kinetic model's process-wide tables (docs/kinetic-rhs-tables.md,
//! "Cost"): in a fresh process, the first `KineticRhs::new` of an instance, its first RHS call
//! at the initial state, and its first whole run (`KineticSim`, t = 0 → 1e4 landing on 100
//! log-spaced outputs from 1e-2, as the FMU and the work-precision bench do), which builds the
//! lazily computed 2-D cells it touches; then the same for a second, identical instance in the
//! same process, which finds every table ready.
//!
//! Run: `cargo run --release --example kinetic_first_call -- [--oblique auto|on|off]
//! [--variant integrals|table] [--processes N]`. Each of N fresh processes (default 5; this
//! binary re-runs itself) prints one line; the last lines give the minimum and the median.
//! Times are CPU time of the calling thread (`CLOCK_THREAD_CPUTIME_ID`), in ms.

use chargedgas::kinetic::{Correction, KineticParams, KineticRhs, KineticSim, Variant};
use chargedgas::ode::OdeSystem;
use std::hint::black_box;
use std::process::Command;

fn cpu_seconds() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec into the valid pointer given.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64
}

const COLUMNS: [&str; 6] = [
    "1st new", "1st rhs", "1st run", "2nd new", "2nd rhs", "2nd run",
];

/// `KineticRhs::new`, one `rhs` at the initial state, one whole run: CPU ms each.
fn instance(p: &KineticParams, times: &[f64]) -> [f64; 3] {
    let t0 = cpu_seconds();
    let rhs = KineticRhs::new(black_box(p)).expect("valid parameters");
    let t1 = cpu_seconds();
    black_box(rhs.rhs(0.0, black_box(&rhs.initial_state())).expect("rhs"));
    let t2 = cpu_seconds();
    let mut sim = KineticSim::new(p, 0.0).expect("valid parameters");
    for &t in times {
        sim.advance_to(t).expect("integration");
    }
    black_box(sim.state());
    let t3 = cpu_seconds();
    [t1 - t0, t2 - t1, t3 - t2].map(|s| s * 1e3)
}

fn child(p: &KineticParams) -> [f64; 6] {
    let times: Vec<f64> = (0..100)
        .map(|i| (1e-2 * 1e6_f64.powf(i as f64 / 99.0)).min(1e4))
        .collect();
    let a = instance(p, &times);
    let b = instance(p, &times);
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mut p = KineticParams::default();
    let mut processes = 5usize;
    let mut is_child = false;
    let mut forwarded = Vec::new();
    let mut it = args.iter().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--child" => is_child = true,
            "--processes" => {
                processes = it
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|&n: &usize| n >= 1)
                    .expect("--processes N (N >= 1)")
            }
            "--oblique" | "--variant" => {
                let v = it.next().expect("a value").clone();
                match (a.as_str(), v.as_str()) {
                    ("--oblique", "auto") => p.oblique_contacts = Correction::Auto,
                    ("--oblique", "on") => p.oblique_contacts = Correction::On,
                    ("--oblique", "off") => p.oblique_contacts = Correction::Off,
                    ("--variant", "integrals") => p.variant = Variant::Integrals,
                    ("--variant", "table") => p.variant = Variant::Table,
                    _ => panic!("{a} {v}: --oblique auto|on|off, --variant integrals|table"),
                }
                forwarded.extend([a.clone(), v]);
            }
            other => panic!("unknown option {other}"),
        }
    }
    p.validate().expect("valid parameters");
    if is_child {
        let v = child(&p);
        println!(
            "{}",
            v.map(|x| format!("{x:.4}"))
                .iter()
                .map(String::as_str)
                .collect::<Vec<_>>()
                .join(" ")
        );
        return;
    }
    println!(
        "{:?} variant, oblique_contacts {:?} (applies: {}); CPU ms per fresh process",
        p.variant,
        p.oblique_contacts,
        p.effective_oblique_contacts()
    );
    let header: Vec<String> = COLUMNS.iter().map(|c| format!("{c:>9}")).collect();
    println!("{:>8} {}", "process", header.join(" "));
    let exe = std::env::current_exe().expect("own executable");
    let mut rows: Vec<[f64; 6]> = Vec::new();
    for k in 0..processes {
        let out = Command::new(&exe)
            .arg("--child")
            .args(&forwarded)
            .output()
            .expect("child process");
        let text = String::from_utf8_lossy(&out.stdout);
        let v: Vec<f64> = text
            .split_whitespace()
            .map(|w| w.parse().unwrap_or(f64::NAN))
            .collect();
        let row: [f64; 6] = v
            .try_into()
            .unwrap_or_else(|_| panic!("child printed {text:?}"));
        let cells: Vec<String> = row.iter().map(|x| format!("{x:>9.3}")).collect();
        println!("{:>8} {}", k + 1, cells.join(" "));
        rows.push(row);
    }
    for (name, pick) in [("min", 0usize), ("median", 1)] {
        let cells: Vec<String> = (0..6)
            .map(|j| {
                let mut col: Vec<f64> = rows.iter().map(|r| r[j]).collect();
                col.sort_by(f64::total_cmp);
                let x = if pick == 0 {
                    col[0]
                } else {
                    col[col.len() / 2]
                };
                format!("{x:>9.3}")
            })
            .collect();
        println!("{name:>8} {}", cells.join(" "));
    }
}
