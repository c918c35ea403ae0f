//! Time per Coulomb force evaluation (Ewald) at the paper's filling fraction φ = 0.076.
//!
//! `cargo bench --bench coulomb` — N ≈ 5000 and ≈ 50000, accuracy 1e-4, 1 and 2 threads.
//! Arguments after `--`: particle counts (default `5000 50000`), e.g.
//! `cargo bench --bench coulomb -- 5000`. Set `COULOMB_BENCH_TARGET` to change the accuracy.
//! The measured accuracy is the relative RMS force error (docs/md-coulomb.md) against an Ewald
//! sum of 100× smaller target. Times are the best of a few calls (the machine is shared): wall
//! time, and process CPU time (all threads). The real-space part is timed alone; the per-pair
//! and per-(particle, k-vector) CPU costs calibrate `estimate::COST_PER_KVECTOR`.
//! With `COULOMB_BENCH_SCAN=1` a second table times, on one thread, r_c at 0.7–1.4× the chosen
//! value (α and k_max re-chosen for the same error budget), to show where the optimum lies.

use chargedgas::md::coulomb::estimate::{self, force_scale};
use chargedgas::md::coulomb::real_space::RealSpace;
use chargedgas::md::coulomb::{Accelerations, ChargeSet, CoulombSolver, Ewald};
use std::f64::consts::PI;
use std::time::Instant;

const PHI: f64 = 0.076;

/// splitmix64.
struct Rng(u64);
impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

struct Gas {
    box_len: f64,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    q: Vec<f64>,
}

/// Random sequential insertion of unit spheres (no overlaps), charges ±1 on random halves.
fn gas(n: usize, seed: u64) -> Gas {
    let box_len = (n as f64 * PI / (6.0 * PHI)).cbrt();
    let side = box_len.floor() as usize;
    let cell_len = box_len / side as f64;
    let mut grid: Vec<Vec<usize>> = vec![Vec::new(); side * side * side];
    let mut rng = Rng(seed);
    let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
    let cell = |c: f64| ((c / cell_len) as usize).min(side - 1);
    while x.len() < n {
        let p = [0, 1, 2].map(|_| rng.next_f64() * box_len);
        let c = p.map(cell);
        let mut free = true;
        'search: for dx in [side - 1, 0, 1] {
            for dy in [side - 1, 0, 1] {
                for dz in [side - 1, 0, 1] {
                    let (cx, cy, cz) = ((c[0] + dx) % side, (c[1] + dy) % side, (c[2] + dz) % side);
                    for &j in &grid[(cx * side + cy) * side + cz] {
                        let d2: f64 = [p[0] - x[j], p[1] - y[j], p[2] - z[j]]
                            .iter()
                            .map(|d: &f64| {
                                let d = d - box_len * (d / box_len).round();
                                d * d
                            })
                            .sum();
                        if d2 < 1.0 {
                            free = false;
                            break 'search;
                        }
                    }
                }
            }
        }
        if free {
            grid[(c[0] * side + c[1]) * side + c[2]].push(x.len());
            x.push(p[0]);
            y.push(p[1]);
            z.push(p[2]);
        }
    }
    let mut q: Vec<f64> = (0..n).map(|i| if i < n / 2 { 1.0 } else { -1.0 }).collect();
    for i in (1..n).rev() {
        let j = ((rng.next_f64() * (i + 1) as f64) as usize).min(i);
        q.swap(i, j);
    }
    Gas {
        box_len,
        x,
        y,
        z,
        q,
    }
}

fn forces(
    solver: &mut impl FnMut(ChargeSet<'_>, Accelerations<'_>) -> f64,
    g: &Gas,
) -> (f64, Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = g.q.len();
    let (mut ax, mut ay, mut az) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let e = solver(
        ChargeSet {
            x: &g.x,
            y: &g.y,
            z: &g.z,
            q: &g.q,
        },
        Accelerations {
            ax: &mut ax,
            ay: &mut ay,
            az: &mut az,
        },
    );
    (e, ax, ay, az)
}

/// CPU time of the whole process (all threads), in seconds.
fn process_cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime only writes the timespec we pass.
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
}

/// Best (smallest) wall time and process CPU time in ms over `reps` calls, after a warm-up
/// call. The machine is shared, so the best of a few is the least disturbed.
fn time_ms(reps: usize, mut f: impl FnMut()) -> (f64, f64) {
    f();
    let (mut wall, mut cpu) = (f64::MAX, f64::MAX);
    for _ in 0..reps {
        let (start, cpu0) = (Instant::now(), process_cpu_seconds());
        f();
        wall = wall.min(start.elapsed().as_secs_f64() * 1e3);
        cpu = cpu.min((process_cpu_seconds() - cpu0) * 1e3);
    }
    (wall, cpu)
}

/// One-thread CPU time and accuracy for r_c = factor × the automatic choice, with α and k_max
/// chosen by the same rules (`estimate`) for the same target.
fn scan_cutoff(n: usize, target: f64) {
    let g = gas(n, 7);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let auto = *Ewald::with_relative_accuracy(g.box_len, n, target)
        .expect("valid parameters")
        .parameters();
    let mut reference =
        Ewald::with_relative_accuracy(g.box_len, n, target / 100.0).expect("valid parameters");
    let (_, rx, ry, rz) = forces(
        &mut |p, a| reference.add_accelerations(p, 1.0, a, &pool),
        &g,
    );
    let spacing = estimate::mean_spacing(g.box_len, n);
    let part = estimate::SAFETY * target / std::f64::consts::SQRT_2;
    println!(
        "\n| N | r_c / chosen | r_c | alpha | k_max | CPU ms/eval (1 thread) | measured error |"
    );
    println!("|---|---|---|---|---|---|---|");
    for factor in [0.7, 0.85, 1.0, 1.2, 1.4] {
        let r_cut = factor * auto.r_cut;
        let alpha = estimate::alpha_for_real_error(r_cut, spacing, part);
        let k_cut = estimate::k_cut_for_recip_error(alpha, spacing, part);
        let k_max = (k_cut * g.box_len / (2.0 * PI)).ceil() as u32;
        let mut ewald =
            Ewald::with_parameters(g.box_len, n, alpha, r_cut, k_max).expect("valid parameters");
        let (_, fx, fy, fz) = forces(&mut |p, a| ewald.add_accelerations(p, 1.0, a, &pool), &g);
        let sq: f64 = (0..n)
            .map(|i| (fx[i] - rx[i]).powi(2) + (fy[i] - ry[i]).powi(2) + (fz[i] - rz[i]).powi(2))
            .sum();
        let measured = (sq / n as f64).sqrt() / force_scale(g.box_len, &g.q);
        let (_, cpu) = time_ms(3, || {
            forces(&mut |p, a| ewald.add_accelerations(p, 1.0, a, &pool), &g);
        });
        println!(
            "| {n} | {factor:.2} | {r_cut:.2} | {alpha:.4} | {k_max} | {cpu:.1} | {measured:.2e} |"
        );
    }
}

fn main() {
    let sizes: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if sizes.is_empty() {
        vec![5000, 50000]
    } else {
        sizes
    };
    let target: f64 = std::env::var("COULOMB_BENCH_TARGET")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1e-4);
    println!(
        "| N | L | threads | alpha | r_c | k_max | k-vectors | wall ms/eval | CPU ms/eval | real-space CPU ms | ns/pair (CPU) | ns/(particle·k) (CPU) | measured error |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for n in sizes {
        let g = gas(n, 7);
        let mut ewald =
            Ewald::with_relative_accuracy(g.box_len, n, target).expect("valid parameters");
        let par = *ewald.parameters();
        let pool1 = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool");
        let pool2 = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .expect("pool");
        // Accuracy against a 100× more accurate Ewald sum.
        let mut reference =
            Ewald::with_relative_accuracy(g.box_len, n, target / 100.0).expect("valid parameters");
        let (_, rx, ry, rz) = forces(
            &mut |p, a| reference.add_accelerations(p, 1.0, a, &pool2),
            &g,
        );
        let (_, fx, fy, fz) = forces(&mut |p, a| ewald.add_accelerations(p, 1.0, a, &pool2), &g);
        let sq: f64 = (0..n)
            .map(|i| (fx[i] - rx[i]).powi(2) + (fy[i] - ry[i]).powi(2) + (fz[i] - rz[i]).powi(2))
            .sum();
        let measured = (sq / n as f64).sqrt() / force_scale(g.box_len, &g.q);
        let reps = if n > 20000 { 2 } else { 5 };
        let mut real = RealSpace::new(g.box_len, par.alpha, par.r_cut, n);
        for (threads, pool) in [(1, &pool1), (2, &pool2)] {
            let (total, cpu) = time_ms(reps, || {
                forces(&mut |p, a| ewald.add_accelerations(p, 1.0, a, pool), &g);
            });
            let (_, real_cpu) = time_ms(reps, || {
                forces(
                    &mut |p, mut a| real.add_accelerations(p, 1.0, &mut a, pool),
                    &g,
                );
            });
            // Pairs within r_c counted from both sides (the unit of the cost model).
            let pairs =
                n as f64 * n as f64 / g.box_len.powi(3) * 4.0 * PI / 3.0 * par.r_cut.powi(3);
            let k_work = n as f64 * ewald.n_kvectors() as f64;
            println!(
                "| {n} | {:.2} | {threads} | {:.4} | {:.3} | {} | {} | {total:.1} | {cpu:.1} | {real_cpu:.1} | {:.1} | {:.2} | {measured:.2e} |",
                g.box_len,
                par.alpha,
                par.r_cut,
                par.k_max_index,
                ewald.n_kvectors(),
                real_cpu * 1e6 / pairs,
                (cpu - real_cpu) * 1e6 / k_work,
            );
        }
        if std::env::var("COULOMB_BENCH_SCAN").is_ok_and(|v| v == "1") {
            scan_cutoff(n, target);
        }
    }
}
