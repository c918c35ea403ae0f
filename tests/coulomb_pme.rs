//! Particle-mesh Ewald: measured RMS force error against a tight plain-Ewald reference for the
//! requested absolute accuracy (random ± charges, charges grown by charge exchange, a clustered
//! configuration), zero net force, energy consistency, thread-count independence, bad input.
//! Accuracy measure: absolute RMS force error in K·q_rms²/d0² (docs/md-coulomb-accuracy.md).

use chargedgas::analysis::synthetic;
use chargedgas::md::coulomb::{
    estimate, rms_force_error, Accelerations, ChargeSet, CoulombError, CoulombSolver, Ewald,
    LongRangeRate, MeshParameters, Pme, Workload,
};
use chargedgas::md::{start, MdParams, Simulation};

/// A configuration: box edge, positions, charges.
struct Config {
    box_len: f64,
    pos: [Vec<f64>; 3],
    q: Vec<f64>,
}

impl Config {
    fn n(&self) -> usize {
        self.q.len()
    }

    fn set(&self) -> ChargeSet<'_> {
        ChargeSet {
            x: &self.pos[0],
            y: &self.pos[1],
            z: &self.pos[2],
            q: &self.q,
        }
    }

    /// The gas start state at φ = 0.076 with ±1 charges on random halves.
    fn gas(n: usize, seed: u64) -> Self {
        let phi = 0.076;
        let box_len = MdParams {
            n_particles: n,
            phi,
            ..Default::default()
        }
        .box_length();
        let (x, y, z) = start::positions(n, phi, box_len, seed).expect("gas fits");
        Config {
            box_len,
            pos: [x, y, z],
            q: start::random_halves(n, 1.0, seed),
        }
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool")
}

/// Forces (unit prefactor) and energy of `solver` on `c`.
fn forces(solver: &mut dyn CoulombSolver, c: &Config, threads: usize) -> ([Vec<f64>; 3], f64) {
    let n = c.n();
    let (mut ax, mut ay, mut az) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let e = solver.add_accelerations(
        c.set(),
        1.0,
        Accelerations {
            ax: &mut ax,
            ay: &mut ay,
            az: &mut az,
        },
        &pool(threads),
    );
    ([ax, ay, az], e)
}

/// Reference forces: plain Ewald at relative accuracy 1e-10.
fn reference(c: &Config) -> ([Vec<f64>; 3], f64) {
    let tight = 1e-10;
    let mut ewald =
        Ewald::with_relative_accuracy(c.box_len, c.n(), tight).expect("valid reference");
    forces(&mut ewald, c, 2)
}

/// Absolute RMS force error in K q_rms²/d0² (the engine's accuracy measure).
fn rms_error(f: &[Vec<f64>; 3], reference: &[Vec<f64>; 3], q: &[f64]) -> f64 {
    rms_force_error(f, reference, q)
}

/// The gas after charge exchange has grown its charges: N monomers at φ = 0.076, K = 1,
/// C_dq = 0.1, run for `steps` steps from the neutral start.
fn exchanged(n: usize, steps: u64) -> Config {
    let mut sim = Simulation::new(&MdParams {
        n_particles: n,
        phi: 0.076,
        charge_exchange: 0.1,
        seed: 3,
        threads: 2,
        ..Default::default()
    })
    .expect("valid");
    sim.run_steps(steps);
    let [x, y, z] = sim.positions();
    Config {
        box_len: sim.box_length(),
        pos: [x.to_vec(), y.to_vec(), z.to_vec()],
        q: sim.charges().to_vec(),
    }
}

/// Aggregates: self-avoiding walks of touching unit spheres (50 monomers each) started at
/// random points of the φ = 0.076 box; each aggregate carries a random net charge spread over
/// its monomers plus monomer noise, the total shifted to zero. Charges are thus correlated
/// with positions, unlike the random gas the estimates assume.
fn clustered(n: usize, seed: u64) -> Config {
    let mut rng = synthetic::SplitMix64::new(seed);
    let box_len = synthetic::box_for_filling(n, 0.076);
    let (mut pos, mut q): ([Vec<f64>; 3], Vec<f64>) = Default::default();
    while q.len() < n {
        let m = 50.min(n - q.len());
        let walk = synthetic::self_avoiding_walk(m, 1.0, 0.999, &mut rng).expect("walk");
        let start = [
            rng.uniform() * box_len,
            rng.uniform() * box_len,
            rng.uniform() * box_len,
        ];
        let cluster_charge = 2.0 * rng.normal();
        for p in walk {
            for c in 0..3 {
                pos[c].push((start[c] + p[c]).rem_euclid(box_len));
            }
            q.push(cluster_charge / m as f64 + 0.3 * rng.normal());
        }
    }
    let mean = q.iter().sum::<f64>() / n as f64;
    q.iter_mut().for_each(|q| *q -= mean);
    Config { box_len, pos, q }
}

/// Measures the mesh solver's error at `targets` on `c` against the 1e-10 Ewald reference and
/// checks it is within a factor 2 of the request.
fn check_accuracy(label: &str, c: &Config, targets: &[f64]) {
    let (f_ref, e_ref) = reference(c);
    for &target in targets {
        let mut pme = Pme::new(c.box_len, c.n(), target).expect("valid");
        let (f, e) = forces(&mut pme, c, 2);
        let err = rms_error(&f, &f_ref, &c.q);
        let p = pme.parameters();
        let a2 = estimate::mean_spacing(c.box_len, c.n()).powi(2);
        println!(
            "{label} N {} target {target:.1e}: alpha {:.4} r_c {:.3} mesh {} order {}, \
             estimate {:.2e}, measured {err:.3e}, measured/target {:.2}, energy rel. diff {:.1e}",
            c.n(),
            p.alpha,
            p.r_cut,
            p.mesh,
            p.order,
            p.estimated_error() / a2,
            err / target,
            (e - e_ref).abs() / e_ref.abs()
        );
        assert!(
            err <= 2.0 * target && err >= target / 2.0,
            "{label}: measured {err} for target {target}"
        );
    }
}

#[test]
fn measured_error_within_factor_two_on_random_gas() {
    check_accuracy(
        "gas",
        &Config::gas(1000, 7),
        &[1e-3, 1e-4, 3e-5, 1e-5, 1e-6],
    );
    check_accuracy("gas", &Config::gas(5000, 8), &[1e-4, 3e-5, 1e-5]);
}

#[test]
fn measured_error_within_factor_two_at_paper_size() {
    check_accuracy("gas", &Config::gas(50_016, 9), &[3e-5]);
}

#[test]
fn measured_error_within_factor_two_with_exchanged_charges() {
    let c = exchanged(1000, 600);
    assert!(c.q.iter().filter(|&&q| q != 0.0).count() > 300);
    check_accuracy("exchanged", &c, &[1e-4, 3e-5, 1e-5]);
}

#[test]
fn measured_error_within_factor_two_on_aggregates() {
    check_accuracy("clustered", &clustered(5000, 4), &[1e-4, 3e-5, 1e-5]);
}

#[test]
fn net_force_vanishes_and_results_do_not_depend_on_threads() {
    let c = Config::gas(3000, 5);
    let mut one = Pme::new(c.box_len, c.n(), 3e-5).expect("valid");
    let mut two = one.clone();
    let (f1, e1) = forces(&mut one, &c, 1);
    let (f2, e2) = forces(&mut two, &c, 2);
    assert_eq!(f1, f2);
    assert_eq!(e1.to_bits(), e2.to_bits());
    let rms = (f1.iter().flatten().map(|f| f * f).sum::<f64>() / c.n() as f64).sqrt();
    for f in &f1 {
        let total: f64 = f.iter().sum();
        assert!(
            total.abs() < 1e-12 * rms * c.n() as f64,
            "net force {total}, rms {rms}"
        );
    }
}

#[test]
fn forces_are_minus_the_energy_gradient_up_to_the_removed_mean() {
    // Mesh (B-spline derivatives) and shifted-force real space are both exact gradients of
    // the energy the solver returns; the solver then subtracts the mean mesh force (for exact
    // momentum conservation), the same vector for every particle.
    let mut c = Config::gas(500, 6);
    let mut pme = Pme::new(c.box_len, c.n(), 1e-4).expect("valid");
    let (f, _) = forces(&mut pme, &c, 1);
    let h = 1e-5;
    for (axis, f_axis) in f.iter().enumerate() {
        let mut offsets = Vec::new();
        for i in [0, 17, 250, 499] {
            let x0 = c.pos[axis][i];
            c.pos[axis][i] = x0 + h;
            let (_, e_plus) = forces(&mut pme, &c, 1);
            c.pos[axis][i] = x0 - h;
            let (_, e_minus) = forces(&mut pme, &c, 1);
            c.pos[axis][i] = x0;
            offsets.push(-(e_plus - e_minus) / (2.0 * h) - f_axis[i]);
        }
        let spread = offsets
            .iter()
            .fold(0.0f64, |m, o| m.max((o - offsets[0]).abs()));
        println!("axis {axis}: -dE/dx - F = {offsets:?}");
        assert!(spread < 1e-7, "axis {axis}: offsets {offsets:?}");
        assert!(offsets[0].abs() < 1e-4, "mean mesh force {}", offsets[0]);
    }
}

#[test]
fn bad_input_names_the_parameter() {
    let name = |r: Result<Pme, CoulombError>| r.map(|_| ()).unwrap_err().name;
    assert_eq!(name(Pme::new(f64::NAN, 10, 1e-4)), "box_len");
    assert_eq!(name(Pme::new(10.0, 0, 1e-4)), "n_particles");
    for bad in [0.0, -1.0, 1e-13, 0.1, f64::NAN, f64::INFINITY] {
        assert_eq!(name(Pme::new(10.0, 100, bad)), "rms_force_error", "{bad}");
    }
    let good = MeshParameters::choose(10.0, 100, 1e-4).expect("valid");
    for (mesh, order, what) in [
        (4, 5, "mesh"),
        (300, 5, "mesh"),
        (32, 1, "order"),
        (32, 11, "order"),
    ] {
        let p = MeshParameters {
            mesh,
            order,
            ..good
        };
        assert_eq!(name(Pme::with_parameters(10.0, 100, p)), what);
    }
}

#[test]
fn coarse_meshes_whose_splines_wrap_the_box_agree_with_their_estimate() {
    // M = 8 with p = 7: every spline covers most of the mesh and the spreading slabs wrap.
    let c = Config::gas(60, 2);
    let (f_ref, _) = reference(&c);
    let a2 = estimate::mean_spacing(c.box_len, c.n()).powi(2);
    for (mesh, order) in [(8, 7), (8, 3), (16, 7)] {
        let p = MeshParameters::given(c.box_len, c.n(), 0.9, 3.5, mesh, order).expect("valid");
        let mut pme = Pme::with_parameters(c.box_len, c.n(), p).expect("valid");
        let (f, _) = forces(&mut pme, &c, 2);
        let (measured, estimated) = (rms_error(&f, &f_ref, &c.q), p.estimated_error() / a2);
        println!("M {mesh} p {order}: measured {measured:.3e}, estimated {estimated:.3e}");
        assert!(measured < 2.0 * estimated && measured > estimated / 3.0);
    }
}

#[test]
fn an_unreachable_accuracy_is_refused_naming_the_simulation_parameter() {
    // 1e-12 K q²/d0² is a relative 3.6e-12 at φ = 0.076, below what the estimates cover.
    let err = Simulation::new(&MdParams {
        n_particles: 200,
        coulomb_accuracy: 1e-12,
        ..Default::default()
    })
    .map(|_| ())
    .unwrap_err();
    assert!(err.to_string().contains("coulomb_accuracy"), "{err}");
}

#[test]
fn calibrated_retuning_meets_the_target_on_aggregates_and_is_cheaper_with_mts() {
    // The measured workload of the clustered configuration with the long range every 16 steps:
    // the calibrated choice (its errors measured against a 30× tighter mesh) must meet the
    // target against Ewald at 1e-10 too, and be modelled cheaper than the uniform choice.
    let c = clustered(5000, 4);
    let (f_ref, _) = reference(&c);
    let pool = pool(2);
    let pos = [&c.pos[0][..], &c.pos[1][..], &c.pos[2][..]];
    let workload = Workload::measure(pos, c.box_len, LongRangeRate::fixed(16), &pool);
    for target in [1e-4, 3e-5] {
        let uniform = Pme::new(c.box_len, c.n(), target).expect("valid");
        let calibrated = uniform
            .tune(c.set(), &workload, target, &pool)
            .expect("a candidate meets the target");
        let mut tuned = Pme::for_workload(c.box_len, c.n(), target, &calibrated).expect("valid");
        let (f, _) = forces(&mut tuned, &c, 2);
        let err = rms_error(&f, &f_ref, &c.q);
        let (p, u) = (tuned.parameters(), uniform.parameters());
        let cost = |s: &Pme| s.modelled_cost(&workload).expect("mesh");
        println!(
            "clustered N {} target {target:.0e}, k = 16: tuned r_c {:.2} alpha {:.3} mesh {} \
             (uniform r_c {:.2} mesh {}), scales real {:.2} mesh {:.2}, measured {err:.3e} \
             ({:.2} of target), modelled cost {:.2} of the uniform choice",
            c.n(),
            p.r_cut,
            p.alpha,
            p.mesh,
            u.r_cut,
            u.mesh,
            calibrated.real_error_scale,
            calibrated.mesh_error_scale,
            err / target,
            cost(&tuned) / cost(&uniform)
        );
        assert!(
            err <= 1.1 * target && err >= target / 10.0,
            "{err} for {target}"
        );
        assert!(cost(&tuned) < cost(&uniform));
    }
}
