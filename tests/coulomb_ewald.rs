//! Ewald solver: Madelung constant, forces against an independent image sum, energy/force
//! consistency, invariances, thread-count independence and input validation.
//! Accuracy measure: see `chargedgas::md::coulomb::estimate` and docs/md-coulomb.md.

use chargedgas::md::coulomb::estimate::force_scale;
use chargedgas::md::coulomb::{Accelerations, ChargeSet, CoulombSolver, Ewald};
use std::f64::consts::PI;

/// splitmix64: a tiny deterministic generator for test configurations.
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

#[derive(Clone)]
struct System {
    box_len: f64,
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    q: Vec<f64>,
}

impl System {
    /// N spheres of diameter 1 at filling fraction φ, inserted without overlap (minimum image);
    /// charges ±1 on random halves, or uniform in [−1, 1] shifted to zero total.
    fn random(n: usize, phi: f64, seed: u64, unit_charges: bool) -> Self {
        let box_len = (n as f64 * PI / (6.0 * phi)).cbrt();
        let mut rng = Rng(seed);
        let (mut x, mut y, mut z) = (Vec::new(), Vec::new(), Vec::new());
        while x.len() < n {
            let p = [
                rng.next_f64() * box_len,
                rng.next_f64() * box_len,
                rng.next_f64() * box_len,
            ];
            let free = (0..x.len()).all(|j| {
                let d = [p[0] - x[j], p[1] - y[j], p[2] - z[j]];
                d.iter()
                    .map(|c: &f64| {
                        let c = c - box_len * (c / box_len).round();
                        c * c
                    })
                    .sum::<f64>()
                    >= 1.0
            });
            if free {
                x.push(p[0]);
                y.push(p[1]);
                z.push(p[2]);
            }
        }
        let q = if unit_charges {
            let mut q: Vec<f64> = (0..n).map(|i| if i < n / 2 { 1.0 } else { -1.0 }).collect();
            for i in (1..n).rev() {
                let j = (rng.next_f64() * (i + 1) as f64) as usize;
                q.swap(i, j.min(i));
            }
            q
        } else {
            let q: Vec<f64> = (0..n).map(|_| 2.0 * rng.next_f64() - 1.0).collect();
            let mean = q.iter().sum::<f64>() / n as f64;
            q.iter().map(|v| v - mean).collect()
        };
        Self {
            box_len,
            x,
            y,
            z,
            q,
        }
    }

    fn n(&self) -> usize {
        self.q.len()
    }
}

struct Result {
    energy: f64,
    f: Vec<[f64; 3]>,
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
}

fn evaluate(solver: &mut Ewald, s: &System, pool: &rayon::ThreadPool) -> Result {
    let n = s.n();
    let (mut ax, mut ay, mut az) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let energy = solver.add_accelerations(
        ChargeSet {
            x: &s.x,
            y: &s.y,
            z: &s.z,
            q: &s.q,
        },
        1.0,
        Accelerations {
            ax: &mut ax,
            ay: &mut ay,
            az: &mut az,
        },
        pool,
    );
    Result {
        energy,
        f: (0..n).map(|i| [ax[i], ay[i], az[i]]).collect(),
    }
}

/// C^∞ weight: 1 for t ≤ ½, 0 for t ≥ 1.
fn smooth_weight(t: f64) -> f64 {
    if t <= 0.5 {
        return 1.0;
    }
    if t >= 1.0 {
        return 0.0;
    }
    let u = 2.0 * (t - 0.5);
    let (a, b) = ((-1.0 / (1.0 - u)).exp(), (-1.0 / u).exp());
    a / (a + b)
}

/// Independent reference (no Ewald): direct Coulomb sum over whole periodic images of the
/// (neutral) box, weighted by a smooth spherical window of radius `radius` boxes. That is the
/// sum over an expanding sphere in vacuum, free of the lattice-point noise of a sharp sphere;
/// converted to the tin-foil boundary by the dipole term: F_i += (4π/3V) q_i M,
/// E −= (2π/3V) M², M = Σ q_i r_i.
fn image_sum_reference(s: &System, radius: f64) -> Result {
    let n = s.n();
    let l = s.box_len;
    let reach = radius.ceil() as i64;
    let mut f = vec![[0.0; 3]; n];
    let mut energy = 0.0;
    for bx in -reach..=reach {
        for by in -reach..=reach {
            for bz in -reach..=reach {
                let b2 = (bx * bx + by * by + bz * bz) as f64;
                let w = smooth_weight(b2.sqrt() / radius);
                if w == 0.0 {
                    continue;
                }
                let shift = [bx as f64 * l, by as f64 * l, bz as f64 * l];
                for (i, f_i) in f.iter_mut().enumerate() {
                    let mut fi = [0.0; 3];
                    let mut ei = 0.0;
                    for j in 0..n {
                        if b2 == 0.0 && i == j {
                            continue;
                        }
                        let d = [
                            s.x[i] - s.x[j] - shift[0],
                            s.y[i] - s.y[j] - shift[1],
                            s.z[i] - s.z[j] - shift[2],
                        ];
                        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                        let r = r2.sqrt();
                        let c = s.q[j] / (r2 * r);
                        fi[0] += c * d[0];
                        fi[1] += c * d[1];
                        fi[2] += c * d[2];
                        ei += s.q[j] / r;
                    }
                    for (acc, part) in f_i.iter_mut().zip(fi) {
                        *acc += w * s.q[i] * part;
                    }
                    energy += 0.5 * w * s.q[i] * ei;
                }
            }
        }
    }
    let volume = l.powi(3);
    let m = [
        s.q.iter().zip(&s.x).map(|(q, x)| q * x).sum::<f64>(),
        s.q.iter().zip(&s.y).map(|(q, y)| q * y).sum::<f64>(),
        s.q.iter().zip(&s.z).map(|(q, z)| q * z).sum::<f64>(),
    ];
    for (f_i, q_i) in f.iter_mut().zip(&s.q) {
        for (acc, m_k) in f_i.iter_mut().zip(m) {
            *acc += 4.0 * PI / (3.0 * volume) * q_i * m_k;
        }
    }
    energy -= 2.0 * PI / (3.0 * volume) * (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    Result { energy, f }
}

/// Σ_i |F_i − G_i|² (sum, not mean).
fn squared_force_difference(a: &Result, b: &Result) -> f64 {
    a.f.iter()
        .zip(&b.f)
        .map(|(p, r)| (0..3).map(|k| (p[k] - r[k]).powi(2)).sum::<f64>())
        .sum()
}

/// Relative RMS force error of `a` against `b` (the measure the solver's targets use).
fn relative_rms_error(s: &System, a: &Result, b: &Result) -> f64 {
    (squared_force_difference(a, b) / s.n() as f64).sqrt() / force_scale(s.box_len, &s.q)
}

#[test]
fn madelung_constant_of_rock_salt() {
    // M = 1.747 564 594 633 182 190 636 212 ... (e.g. OEIS A085469).
    let madelung = 1.747_564_594_633_182;
    for cells in [1_usize, 2] {
        let side = 2 * cells;
        let mut s = System {
            box_len: side as f64,
            x: vec![],
            y: vec![],
            z: vec![],
            q: vec![],
        };
        for i in 0..side {
            for j in 0..side {
                for k in 0..side {
                    s.x.push(i as f64);
                    s.y.push(j as f64);
                    s.z.push(k as f64);
                    s.q.push(if (i + j + k) % 2 == 0 { 1.0 } else { -1.0 });
                }
            }
        }
        let mut ewald = Ewald::with_relative_accuracy(s.box_len, s.n(), 1e-10).expect("valid");
        let r = evaluate(&mut ewald, &s, &pool(1));
        // E = −N M/(2 r0) with r0 = 1.
        let m = -2.0 * r.energy / s.n() as f64;
        println!("{} ions: M = {m:.15}, error {:.1e}", s.n(), m - madelung);
        assert!((m - madelung).abs() < 1e-8, "{} ions: M = {m:.15}", s.n());
        let f_max = r.f.iter().flatten().fold(0.0_f64, |a, &b| a.max(b.abs()));
        assert!(
            f_max < 1e-9,
            "ions of a perfect crystal feel no force: {f_max:e}"
        );
    }
}

#[test]
fn forces_match_image_sum_at_requested_accuracy() {
    let systems: Vec<System> = (0..3)
        .map(|k| System::random(40, 0.076, 11 + k, k != 1))
        .collect();
    let references: Vec<Result> = systems
        .iter()
        .map(|s| {
            let coarse = image_sum_reference(s, 16.0);
            let fine = image_sum_reference(s, 20.0);
            let converged = relative_rms_error(s, &coarse, &fine);
            assert!(converged < 3e-7, "image sum not converged: {converged:e}");
            let de = (coarse.energy - fine.energy).abs();
            assert!(de < 3e-8 * fine.energy.abs(), "image-sum energy: {de:e}");
            fine
        })
        .collect();
    let p = pool(1);
    for target in [1e-3, 1e-4, 1e-6] {
        let mut sum_sq = 0.0;
        let mut count = 0.0;
        let mut ewald =
            Ewald::with_relative_accuracy(systems[0].box_len, 40, target).expect("valid");
        for (s, reference) in systems.iter().zip(&references) {
            let r = evaluate(&mut ewald, s, &p);
            let scale = force_scale(s.box_len, &s.q);
            sum_sq += squared_force_difference(&r, reference) / scale.powi(2);
            count += s.n() as f64;
        }
        let measured = (sum_sq / count).sqrt();
        let par = ewald.parameters();
        println!(
            "target {target:e}: alpha {:.4} r_c {:.3} k_max {} estimate {:.2e} measured {measured:.2e} ratio {:.2}",
            par.alpha,
            par.r_cut,
            par.k_max_index,
            par.estimated_error(),
            measured / target
        );
        assert!(
            measured <= target,
            "target {target:e}: measured {measured:e}"
        );
        assert!(
            measured >= target / 20.0,
            "target {target:e}: wasteful, measured {measured:e}"
        );
    }
    // A very accurate Ewald agrees with the image sum (R = 20) to 1e-8 in force and energy.
    let mut ewald = Ewald::with_relative_accuracy(systems[0].box_len, 40, 1e-10).expect("valid");
    for (s, reference) in systems.iter().zip(&references) {
        let r = evaluate(&mut ewald, s, &p);
        let err = relative_rms_error(s, &r, reference);
        assert!(err < 1e-8, "1e-10 Ewald vs image sum: {err:e}");
        let de = (r.energy - reference.energy).abs();
        assert!(
            de < 1e-8 * reference.energy.abs(),
            "energy {} vs {}",
            r.energy,
            reference.energy
        );
    }
}

/// The image sum converges to the Ewald result as the window grows (R in box lengths; error
/// 4e-7, 7e-8, 2e-9, 1e-10 at R = 12, 16, 20, 32 for this system): the two methods share nothing
/// but the definition of the periodic Coulomb sum with tin-foil boundary.
#[test]
fn image_sum_converges_to_ewald() {
    let s = System::random(40, 0.076, 11, true);
    let mut ewald = Ewald::with_relative_accuracy(s.box_len, 40, 1e-10).expect("valid");
    let r = evaluate(&mut ewald, &s, &pool(1));
    let reference = image_sum_reference(&s, 32.0);
    let err = relative_rms_error(&s, &r, &reference);
    assert!(err < 5e-10, "force error {err:e}");
    let de = (r.energy - reference.energy).abs() / reference.energy.abs();
    assert!(de < 1e-10, "energy error {de:e}");
}

/// Ewald with a given α and cutoffs at α r_c = 5.5, k_c/(2α) = 5.5 (estimated error < 1e-11).
fn accurate_ewald(s: &System, alpha: f64) -> Ewald {
    let k_max = (11.0 * alpha * s.box_len / (2.0 * PI)).ceil() as u32;
    let e = Ewald::with_parameters(s.box_len, s.n(), alpha, 5.5 / alpha, k_max).expect("valid");
    assert!(e.parameters().estimated_error() < 1e-11);
    e
}

/// On a larger box (r_c well below L/2, many k-vectors) the accuracy is checked against an
/// Ewald sum of 1e-10 accuracy with a very different split (α halved: mostly real space), so a
/// wrong α-dependent term in either would show.
#[test]
fn larger_system_against_high_accuracy_ewald_with_other_alpha() {
    let s = System::random(500, 0.076, 5, true);
    let p = pool(2);
    let auto = Ewald::with_relative_accuracy(s.box_len, s.n(), 1e-10).expect("valid");
    let mut reference_solver = accurate_ewald(&s, 0.5 * auto.parameters().alpha);
    let reference = evaluate(&mut reference_solver, &s, &p);
    let r = evaluate(&mut auto.clone(), &s, &p);
    let err = relative_rms_error(&s, &r, &reference);
    assert!(err < 1e-10, "two splits disagree: {err:e}");
    let de = (r.energy - reference.energy).abs() / reference.energy.abs();
    assert!(
        de < 1e-10,
        "energies {} vs {}: {de:e}",
        r.energy,
        reference.energy
    );
    for target in [1e-3, 1e-4, 1e-6] {
        let mut ewald = Ewald::with_relative_accuracy(s.box_len, s.n(), target).expect("valid");
        let measured = relative_rms_error(&s, &evaluate(&mut ewald, &s, &p), &reference);
        let par = ewald.parameters();
        println!(
            "N 500 target {target:e}: alpha {:.4} r_c {:.3} k_max {} measured {measured:.2e} ratio {:.2}",
            par.alpha,
            par.r_cut,
            par.k_max_index,
            measured / target
        );
        assert!(
            measured <= target && measured >= target / 20.0,
            "{target:e}: {measured:e}"
        );
    }
}

#[test]
fn forces_are_minus_energy_gradient() {
    let s = System::random(30, 0.076, 3, false);
    let mut ewald = Ewald::with_relative_accuracy(s.box_len, s.n(), 1e-10).expect("valid");
    let p = pool(1);
    let r = evaluate(&mut ewald, &s, &p);
    let h = 1e-4;
    for (i, axis) in [(0, 0), (7, 1), (19, 2), (29, 0)] {
        let displaced = |delta: f64| {
            let mut d = s.clone();
            match axis {
                0 => d.x[i] += delta,
                1 => d.y[i] += delta,
                _ => d.z[i] += delta,
            }
            d
        };
        let (plus, minus) = (displaced(h), displaced(-h));
        let dedx = (evaluate(&mut ewald, &plus, &p).energy
            - evaluate(&mut ewald, &minus, &p).energy)
            / (2.0 * h);
        let f = r.f[i][axis];
        assert!(
            (f + dedx).abs() < 1e-7 * f.abs().max(force_scale(s.box_len, &s.q)),
            "particle {i} axis {axis}: F = {f}, -dE/dx = {}",
            -dedx
        );
    }
}

#[test]
fn translation_invariance_wrapping_and_zero_total_force() {
    let s = System::random(200, 0.076, 8, true);
    let mut ewald = Ewald::with_relative_accuracy(s.box_len, s.n(), 1e-6).expect("valid");
    let p = pool(2);
    let r = evaluate(&mut ewald, &s, &p);
    let mut moved = s.clone();
    let shift = [0.37 * s.box_len, -1.3, 2.9 * s.box_len];
    for i in 0..s.n() {
        moved.x[i] = (moved.x[i] + shift[0]).rem_euclid(s.box_len);
        moved.y[i] = (moved.y[i] + shift[1]).rem_euclid(s.box_len);
        moved.z[i] = (moved.z[i] + shift[2]).rem_euclid(s.box_len);
    }
    let rm = evaluate(&mut ewald, &moved, &p);
    let err = relative_rms_error(&s, &r, &rm);
    assert!(err < 1e-12, "translated forces differ: {err:e}");
    assert!((r.energy - rm.energy).abs() < 1e-12 * r.energy.abs());
    // Positions outside [0, L) are wrapped by the solver.
    let mut outside = s.clone();
    for i in 0..s.n() {
        outside.x[i] += shift[0];
        outside.y[i] += shift[1];
        outside.z[i] += shift[2];
    }
    let ro = evaluate(&mut ewald, &outside, &p);
    assert!(relative_rms_error(&s, &r, &ro) < 1e-12);
    assert!((r.energy - ro.energy).abs() < 1e-12 * r.energy.abs());
    let scale = force_scale(s.box_len, &s.q);
    for k in 0..3 {
        let total: f64 = r.f.iter().map(|f| f[k]).sum();
        assert!(
            total.abs() < 1e-11 * scale * s.n() as f64,
            "total force {total:e}"
        );
    }
}

/// Bit-identical for 1 and 2 threads, with the automatic parameters and with a short cutoff
/// (16 real-space slabs whose windows wrap around the periodic boundary; 12 k-space chunks).
#[test]
fn one_and_two_threads_bit_identical() {
    let s = System::random(3000, 0.076, 21, true);
    let solvers = [
        Ewald::with_relative_accuracy(s.box_len, s.n(), 1e-4).expect("valid"),
        Ewald::with_parameters(s.box_len, s.n(), 0.6, 5.0, 8).expect("valid"),
    ];
    for mut ewald in solvers {
        let a = evaluate(&mut ewald, &s, &pool(1));
        let b = evaluate(&mut ewald, &s, &pool(2));
        assert_eq!(a.energy.to_bits(), b.energy.to_bits());
        for (fa, fb) in a.f.iter().zip(&b.f) {
            for k in 0..3 {
                assert_eq!(fa[k].to_bits(), fb[k].to_bits());
            }
        }
    }
}

/// A non-neutral box is neutralised by a uniform background: energy and forces are then
/// independent of the splitting parameter (the background term −π Q²/(2Vα²) depends on α).
#[test]
fn non_neutral_box_uses_neutralising_background() {
    let mut s = System::random(60, 0.076, 4, false);
    for q in s.q.iter_mut().take(10) {
        *q += 0.5;
    }
    let p = pool(1);
    let (mut a, mut b) = (accurate_ewald(&s, 1.2), accurate_ewald(&s, 0.45));
    let (ra, rb) = (evaluate(&mut a, &s, &p), evaluate(&mut b, &s, &p));
    assert!(
        (ra.energy - rb.energy).abs() < 1e-10 * ra.energy.abs(),
        "{} vs {}",
        ra.energy,
        rb.energy
    );
    assert!(relative_rms_error(&s, &ra, &rb) < 1e-9);
}

#[test]
fn zero_prefactor_or_charges_do_nothing_and_prefactor_scales() {
    let s = System::random(50, 0.076, 9, true);
    let mut ewald = Ewald::with_relative_accuracy(s.box_len, s.n(), 1e-4).expect("valid");
    let p = pool(1);
    let n = s.n();
    let (mut ax, mut ay, mut az) = (vec![1.0; n], vec![2.0; n], vec![3.0; n]);
    let charges = ChargeSet {
        x: &s.x,
        y: &s.y,
        z: &s.z,
        q: &s.q,
    };
    let acc = Accelerations {
        ax: &mut ax,
        ay: &mut ay,
        az: &mut az,
    };
    assert_eq!(ewald.add_accelerations(charges, 0.0, acc, &p), 0.0);
    assert!(
        ax.iter().all(|&a| a == 1.0)
            && ay.iter().all(|&a| a == 2.0)
            && az.iter().all(|&a| a == 3.0)
    );
    let zero = vec![0.0; n];
    let acc = Accelerations {
        ax: &mut ax,
        ay: &mut ay,
        az: &mut az,
    };
    let none = ChargeSet {
        q: &zero,
        ..charges
    };
    assert_eq!(ewald.add_accelerations(none, 5.0, acc, &p), 0.0);
    assert!(ax.iter().all(|&a| a == 1.0));
    let unit = evaluate(&mut ewald, &s, &p);
    let (mut bx, mut by, mut bz) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let acc = Accelerations {
        ax: &mut bx,
        ay: &mut by,
        az: &mut bz,
    };
    let e5 = ewald.add_accelerations(charges, 5.0, acc, &p);
    assert!((e5 - 5.0 * unit.energy).abs() < 1e-12 * e5.abs());
    assert!((bx[3] - 5.0 * unit.f[3][0]).abs() < 1e-12 * bx[3].abs().max(1e-3));
}

#[test]
fn bad_input_is_a_typed_error() {
    use chargedgas::md::coulomb::CoulombError;
    let name = |r: std::result::Result<Ewald, CoulombError>| r.map(|_| ()).unwrap_err().name;
    for l in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert_eq!(name(Ewald::with_relative_accuracy(l, 10, 1e-4)), "box_len");
    }
    assert_eq!(
        name(Ewald::with_relative_accuracy(10.0, 0, 1e-4)),
        "n_particles"
    );
    for t in [0.0, 0.5, 1e-11, f64::NAN, -1e-4] {
        assert_eq!(
            name(Ewald::with_relative_accuracy(10.0, 10, t)),
            "target_relative_rms_force_error"
        );
    }
    assert_eq!(
        name(Ewald::with_parameters(10.0, 10, -1.0, 3.0, 5)),
        "alpha"
    );
    assert_eq!(
        name(Ewald::with_parameters(10.0, 10, 1.0, f64::NAN, 5)),
        "r_cut"
    );
    assert_eq!(
        name(Ewald::with_parameters(10.0, 10, 1.0, 3.0, 0)),
        "k_max_index"
    );
    let err = Ewald::with_relative_accuracy(10.0, 10, 0.5).unwrap_err();
    assert!(err.to_string().contains("0.5") && err.to_string().contains("1e-1"));
}

/// The automatic choice never exceeds the k-space limit of plain Ewald (it moves work to real
/// space instead), so huge systems do not allocate huge k-space buffers.
#[test]
fn automatic_choice_respects_k_space_limit() {
    use chargedgas::md::coulomb::estimate::MAX_K_INDEX;
    let l = (1e9 * PI / (6.0 * 0.076)).cbrt();
    let e = Ewald::with_relative_accuracy(l, 1_000_000_000, 1e-10).expect("valid");
    assert!(
        e.parameters().k_max_index <= MAX_K_INDEX,
        "{:?}",
        e.parameters()
    );
    assert!(
        e.parameters().estimated_error() <= 1e-10,
        "{:?}",
        e.parameters()
    );
}
