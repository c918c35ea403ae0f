//! Speed of the cluster analysis on 50 000-monomer snapshots (a random hard-sphere gas and a gas
//! of random-walk aggregates, both at φ = 0.076), part by part, single-threaded; then the
//! coarse-graining error of the flow removal for a sinusoidal shear. Run:
//! `cargo bench --bench analysis` (results in docs/analysis-benchmark.md).

use chargedgas::analysis::synthetic::{
    ideal_random_walk, lattice_ball, pack, random_gas, random_walk_gas, self_avoiding_walk,
    square_sheet, straight_chain, OwnedSnapshot, SplitMix64,
};
use chargedgas::analysis::{AnalysisParams, Analyzer, FitMethod, Observables, Request};
use std::f64::consts::PI;
use std::time::Instant;

const N: usize = 50_000;
const PHI: f64 = 0.076;
const REPEATS: usize = 40;

/// CPU time of the calling thread in ms (immune to being descheduled on a shared machine).
fn thread_cpu_ms() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec to write into.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 * 1e3 + t.tv_nsec as f64 * 1e-6
}

/// Timings (ms) of `REPEATS` warm analyses.
struct Timing {
    cpu_min: f64,
    cpu_median: f64,
    wall_min: f64,
}

fn time(a: &mut Analyzer, s: &OwnedSnapshot, request: Request) -> (Timing, Observables) {
    let mut obs = a.analyze(&s.view(), &request).expect("analysis");
    let (mut cpu, mut wall) = (Vec::new(), Vec::new());
    for _ in 0..REPEATS {
        let (start, c0) = (Instant::now(), thread_cpu_ms());
        obs = a.analyze(&s.view(), &request).expect("analysis");
        cpu.push(thread_cpu_ms() - c0);
        wall.push(start.elapsed().as_secs_f64() * 1e3);
    }
    cpu.sort_by(f64::total_cmp);
    wall.sort_by(f64::total_cmp);
    let t = Timing {
        cpu_min: cpu[0],
        cpu_median: cpu[REPEATS / 2],
        wall_min: wall[0],
    };
    (t, obs)
}

fn speed_table(name: &str, s: &OwnedSnapshot) {
    let mut a = Analyzer::new(AnalysisParams::default()).expect("default parameters");
    let population = Request::POPULATION;
    let geometry = Request {
        geometry: true,
        ..population
    };
    let rows = [
        (
            "clusters; mass, charge, v; n, d, ⟨δq²⟩, T (mean flow)",
            "POPULATION",
            population,
            None,
        ),
        (
            "+ unwrap, centre of mass, R_g, percolation",
            "+geometry",
            geometry,
            Some(0),
        ),
        (
            "+ local flow (T, Ma on the flow-cell grid)",
            "+local_flow",
            Request {
                local_flow: true,
                ..geometry
            },
            Some(1),
        ),
        (
            "+ D_f fit",
            "+fractal_dimension",
            Request {
                fractal_dimension: true,
                ..geometry
            },
            Some(1),
        ),
        ("full analysis", "ALL", Request::ALL, None),
    ];
    let mut timings: Vec<Timing> = Vec::new();
    let mut last = None;
    for (_, _, request, _) in rows {
        let (t, obs) = time(&mut a, s, request);
        timings.push(t);
        last = Some(obs);
    }
    let obs = last.expect("rows");
    println!(
        "\n{name}: N = {}, L = {:.2}, N_agg = {}, largest = {}, percolating = {:?}, D_f = {:?}",
        obs.monomers,
        s.box_len,
        obs.aggregates,
        obs.largest_cluster,
        obs.percolating_clusters,
        obs.fractal_dimension
            .and_then(|f| f.fit().map(|f| (f.dimension, f.standard_error)))
    );
    println!("| request | CPU ms min | CPU ms median | wall ms min | part (CPU min − its base) |");
    println!("|---|---|---|---|---|");
    for (k, (what, label, _, base)) in rows.iter().enumerate() {
        let t = &timings[k];
        let part = base.map_or(String::new(), |b| {
            format!("{:.2}", t.cpu_min - timings[b].cpu_min)
        });
        println!(
            "| {label}: {what} | {:.2} | {:.2} | {:.2} | {part} |",
            t.cpu_min, t.cpu_median, t.wall_min
        );
    }
}

fn shear_table(s: &OwnedSnapshot) {
    let l = s.box_len;
    let (amp, k) = (1.0, 2.0 * PI / l);
    let mut pure = s.clone();
    for i in 0..pure.len() {
        pure.vx[i] = amp * (k * pure.y[i]).sin();
        pure.vy[i] = 0.0;
        pure.vz[i] = 0.0;
    }
    println!("\nsinusoidal shear u_x = A sin(2πy/L), A = 1, no thermal motion, random gas:");
    println!("| flow_cell ℓ | cells/edge | h | monomers/cell | measured δT | predicted A²(1−sinc²(kh/2))/6 | ratio |");
    println!("|---|---|---|---|---|---|---|");
    for cell in [20.0, 10.0, 5.0, 2.5, 1.5] {
        let mut a = Analyzer::new(AnalysisParams {
            flow_cell: cell,
            ..AnalysisParams::default()
        })
        .expect("parameters");
        let obs = a.analyze(&pure.view(), &Request::ALL).expect("analysis");
        let h = obs.flow.cell_edge;
        let x = 0.5 * k * h;
        let predicted = amp * amp * (1.0 - (x.sin() / x).powi(2)) / 6.0;
        let measured = obs.flow.temperature.unwrap_or(f64::NAN);
        let m = obs.flow.cells_per_edge;
        println!(
            "| {cell} | {m} | {h:.3} | {:.1} | {measured:.3e} | {predicted:.3e} | {:.3} |",
            N as f64 / (m * m * m) as f64,
            measured / predicted
        );
    }
}

/// Monomer positions of one synthetic cluster.
type Shape = Vec<[f64; 3]>;

/// ⟨D_f⟩ of synthetic populations (the same as tests/analysis_fractal.rs builds), both
/// regressions.
fn fractal_table() {
    let spacing = 0.99;
    let mut rng = SplitMix64::new(7);
    let walks: Vec<_> = (0..1000)
        .map(|_| {
            let m = (10.0 * 100f64.powf(rng.uniform())) as usize;
            ideal_random_walk(m, spacing, &mut rng)
        })
        .collect();
    let mut rng = SplitMix64::new(11);
    let saws: Vec<_> = (0..200)
        .map(|_| {
            let m = (10.0 * 50f64.powf(rng.uniform())) as usize;
            self_avoiding_walk(m, spacing, 1.0, &mut rng).expect("a walk")
        })
        .collect();
    let populations: [(&str, f64, Vec<Shape>); 5] = [
        (
            "24 straight chains, m = 10..470",
            1.0,
            (0..24)
                .map(|k| straight_chain(10 + 20 * k, spacing))
                .collect(),
        ),
        (
            "27 square sheets, m = 16..900",
            2.0,
            (4..=30).map(|s| square_sheet(s, spacing)).collect(),
        ),
        (
            "20 lattice balls, R = 2..11.5",
            3.0,
            (0..20)
                .map(|k| lattice_ball(2.0 + 0.5 * k as f64, spacing))
                .collect(),
        ),
        ("1000 ideal random walks, m = 10..1000", 2.0, walks),
        ("200 self-avoiding walks, m = 10..500", 1.70, saws),
    ];
    println!("\n⟨D_f⟩ of synthetic populations (m_min = 10), both regressions:");
    println!("| population | expected | ln m on ln R_g (default) | ln R_g on ln m | r² |");
    println!("|---|---|---|---|---|");
    for (name, expected, shapes) in populations {
        let (snap, _) = pack(&shapes, 2.5);
        let fits = [FitMethod::MassOnRadius, FitMethod::RadiusOnMass].map(|fit_method| {
            let mut a = Analyzer::new(AnalysisParams {
                fit_method,
                ..AnalysisParams::default()
            })
            .expect("parameters");
            let request = Request {
                local_flow: false,
                ..Request::ALL
            };
            let obs = a.analyze(&snap.view(), &request).expect("analysis");
            obs.fractal_dimension
                .and_then(|f| f.fit().copied())
                .expect("a fit")
        });
        let [m, r] = fits;
        println!(
            "| {name} | {expected} | {:.3} ± {:.3} | {:.3} ± {:.3} | {:.3} |",
            m.dimension, m.standard_error, r.dimension, r.standard_error, m.r_squared
        );
    }
}

fn main() {
    let mut rng = SplitMix64::new(2024);
    let gas = random_gas(N, PHI, 1.0, &mut rng).expect("insertion at φ = 0.076");
    let clustered = random_walk_gas(N, 50, PHI, 1.0, &mut rng);
    println!("single thread, {REPEATS} warm repeats per row (thread CPU time and wall time)");
    speed_table("random gas", &gas);
    speed_table("random-walk aggregates (chains of 50)", &clustered);
    shear_table(&gas);
    fractal_table();
}
