//! Cost of `KineticRhs::new` and of one right-hand-side call, per configuration
//! (docs/kinetic-rhs-tables.md). Run: `cargo bench --bench kinetic_rhs`.
//!
//! - "first": the first `KineticRhs::new` in a fresh process (this binary re-runs itself with
//!   `--first <config>`; best of 3 processes), i.e. including any process-wide table build.
//! - "1st pass": in that fresh process, one pass of `rhs` over all the states below (123 calls),
//!   which computes the D_T (and, with the oblique-contact correction, C_k) cells those states
//!   need on first use (docs/kinetic-rhs-tables.md). "integrals/head-on": the default with
//!   `oblique_contacts = off` (docs/kinetic-oblique-contacts.md).
//! - "next": later instances in the same process (median of repeated builds).
//! - "sweep": instances with E, D, T0 (and K, C_dq, phi) varied over a grid, in one process after
//!   the first (what a parameter sweep pays per instance on average).
//! - "rhs": ns per `rhs` call averaged over states with B = 0 and 1e-3 ≤ B ≤ 50, monomers and
//!   aggregates; "rhs B<=10" over those with 1e-3 ≤ B ≤ 10 only (for `table` only B < 1: g5's
//!   pole is the edge of its domain).
//!
//! Times are CPU time of the calling thread (`CLOCK_THREAD_CPUTIME_ID`), so other load on the
//! machine inflates them less than wall time.

use chargedgas::kinetic::{Correction, KineticParams, KineticRhs, Restitution, Variant};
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

const CONFIGS: [&str; 6] = [
    "integrals/exact",
    "integrals/head-on",
    "integrals/series",
    "integrals/eta=0.5",
    "integrals/eta=5",
    "table",
];

fn params(config: &str) -> KineticParams {
    let d = KineticParams::default();
    match config {
        "integrals/exact" => d,
        // The oblique-contact correction off (docs/kinetic-oblique-contacts.md): the model before it.
        "integrals/head-on" => KineticParams {
            oblique_contacts: Correction::Off,
            ..d
        },
        "integrals/series" => KineticParams {
            restitution: Restitution::Series,
            ..d
        },
        "integrals/eta=0.5" => KineticParams {
            charge_exchange_exponent: 0.5,
            ..d
        },
        // Beyond the η-universal grids (η ≤ 4): tabulates its own Q₂, Q₁.
        "integrals/eta=5" => KineticParams {
            charge_exchange_exponent: 5.0,
            ..d
        },
        "table" => KineticParams {
            variant: Variant::Table,
            ..d
        },
        other => panic!("unknown configuration {other}"),
    }
}

/// CPU seconds of one `KineticRhs::new`.
fn time_new(p: &KineticParams) -> f64 {
    let t0 = cpu_seconds();
    let rhs = KineticRhs::new(black_box(p)).expect("valid parameters");
    let t = cpu_seconds() - t0;
    black_box(&rhs);
    t
}

/// In a fresh process: one `new` and one cold pass of `rhs` over [`states`] (CPU seconds).
fn child(config: &str) -> (f64, f64) {
    let p = params(config);
    let t_new = time_new(&p);
    let rhs = KineticRhs::new(&p).expect("valid parameters");
    let t0 = cpu_seconds();
    for y in states(&rhs) {
        black_box(rhs.rhs(0.0, black_box(&y)).ok());
    }
    (t_new, cpu_seconds() - t0)
}

/// The first construction and the first pass in a fresh process: best of 3 child processes.
fn first_in_process(config: &str) -> (f64, f64) {
    let exe = std::env::current_exe().expect("own executable");
    (0..3)
        .map(|_| {
            let out = Command::new(&exe)
                .args(["--first", config])
                .output()
                .expect("child process");
            let text = String::from_utf8_lossy(&out.stdout);
            let v: Vec<f64> = text
                .split_whitespace()
                .map(|w| w.parse().unwrap_or(f64::NAN))
                .collect();
            match v[..] {
                [a, b] => (a, b),
                _ => panic!("child printed {text:?}"),
            }
        })
        .fold((f64::INFINITY, f64::INFINITY), |(a, b), (c, d)| {
            (a.min(c), b.min(d))
        })
}

/// Median CPU time of later constructions (at most ~1 s of them).
fn next_in_process(p: &KineticParams) -> f64 {
    let first = time_new(p);
    let reps = ((1.0 / first.max(1e-7)) as usize).clamp(5, 2000);
    let mut ts: Vec<f64> = (0..reps).map(|_| time_new(p)).collect();
    ts.sort_by(f64::total_cmp);
    ts[reps / 2]
}

/// Mean CPU time per instance over a grid of E, D, T0, K, C_dq, phi (built after the first).
fn sweep(base: &KineticParams) -> (f64, usize) {
    let mut total = 0.0;
    let mut count = 0;
    for e in [100.0, 278.0, 1000.0] {
        for d in [10.0, 27.8, 50.0] {
            for t0 in [0.1, 1.0 / 3.0, 1.0] {
                for (k, c, phi) in [(1.0, 0.01, 0.076), (0.3, 0.05, 0.2)] {
                    let p = KineticParams {
                        elastic_strength: e,
                        dissipative_strength: d,
                        initial_temperature: t0,
                        coulomb_strength: k,
                        charge_exchange: c,
                        phi,
                        ..*base
                    };
                    total += time_new(&p);
                    count += 1;
                }
            }
        }
    }
    (total / count as f64, count)
}

/// States with B = 0 and B log-spaced in [1e-3, 50], for n = n0, 0.3 n0, 0.03 n0.
fn states(rhs: &KineticRhs) -> Vec<[f64; 3]> {
    let n0 = rhs.initial_number_density();
    let mut ys = Vec::new();
    for (n, t) in [(n0, 0.3), (0.3 * n0, 0.02), (0.03 * n0, 1e-3)] {
        ys.push([n, t, 0.0]);
        for i in 0..40 {
            let b = 1e-3 * (5e4f64).powf(i as f64 / 39.0);
            let s = b * t * rhs.diameter(n) / rhs.params().coulomb_strength;
            ys.push([n, t, s]);
        }
    }
    ys
}

/// Mean CPU ns per `rhs` call over those `states` with B in `b_range` (repeated for ~0.3 s).
fn ns_per_rhs(rhs: &KineticRhs, b_range: std::ops::RangeInclusive<f64>) -> f64 {
    // `table` with aggregation ends at g5's pole B = 1: only states inside the domain count.
    let ys: Vec<[f64; 3]> = states(rhs)
        .into_iter()
        .filter(|y| b_range.contains(&rhs.bjerrum(y)) && rhs.rhs(0.0, y).is_ok())
        .collect();
    let mut calls = 0usize;
    let t0 = cpu_seconds();
    let mut acc = 0.0;
    while cpu_seconds() - t0 < 0.3 {
        for y in &ys {
            let f = rhs.rhs(0.0, black_box(y)).unwrap_or([0.0; 3]);
            acc += f[1];
        }
        calls += ys.len();
    }
    black_box(acc);
    (cpu_seconds() - t0) / calls as f64 * 1e9
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--first") {
        let config = args.get(i + 1).map(String::as_str).unwrap_or("");
        let (t_new, t_pass) = child(config);
        println!("{t_new:e} {t_pass:e}");
        return;
    }
    println!("KineticRhs cost (CPU time of the calling thread, release build)");
    println!(
        "{:<20} {:>11} {:>14} {:>11} {:>16} {:>9} {:>14}",
        "configuration",
        "first [ms]",
        "1st pass [ms]",
        "next [ms]",
        "sweep [ms/inst]",
        "rhs [ns]",
        "rhs B<=10 [ns]"
    );
    for config in CONFIGS {
        let p = params(config);
        let (first, first_pass) = first_in_process(config);
        let next = next_in_process(&p);
        let (sweep_mean, _) = sweep(&p);
        let rhs = KineticRhs::new(&p).expect("valid parameters");
        let ns = ns_per_rhs(&rhs, 0.0..=f64::INFINITY);
        let ns_mid = ns_per_rhs(&rhs, 1e-3..=10.0);
        println!(
            "{config:<20} {:>11.3} {:>14.1} {:>11.4} {:>16.4} {:>9.0} {:>14.0}",
            first * 1e3,
            first_pass * 1e3,
            next * 1e3,
            sweep_mean * 1e3,
            ns,
            ns_mid
        );
    }
    println!(
        "sweep: {} instances over E in {{100, 278, 1000}}, D in {{10, 27.8, 50}}, \
         T0 in {{0.1, 1/3, 1}}, (K, C_dq, phi) in {{(1, 0.01, 0.076), (0.3, 0.05, 0.2)}}",
        3 * 3 * 3 * 2
    );
}
