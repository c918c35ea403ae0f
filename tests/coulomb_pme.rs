//! Particle-mesh Ewald: measured RMS force error against a tight plain-Ewald reference for the
//! requested absolute accuracy (random ± charges, charges grown by charge exchange, a clustered
//! configuration), zero net force, energy consistency, thread-count independence, bad input.
//! Accuracy measure: absolute RMS force error in K·q_rms²/d0² (docs/md-coulomb-accuracy.md).

use chargedgas::analysis::synthetic;
use chargedgas::md::coulomb::{
    estimate, Accelerations, ChargeSet, CoulombSolver, Ewald, MeshParameters, Pme,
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

/// Absolute RMS force error in K q_rms²/d0².
fn rms_error(f: &[Vec<f64>; 3], reference: &[Vec<f64>; 3], q: &[f64]) -> f64 {
    let n = q.len() as f64;
    let q2 = q.iter().map(|q| q * q).sum::<f64>() / n;
    let sum: f64 = (0..q.len())
        .map(|i| {
            (0..3)
                .map(|c| (f[c][i] - reference[c][i]).powi(2))
                .sum::<f64>()
        })
        .sum();
    (sum / n).sqrt() / q2
}

#[test]
fn measured_error_matches_request_on_random_gas() {
    for (n, targets) in [
        (1000, vec![1e-3, 1e-4, 1e-5, 1e-6]),
        (5000, vec![1e-4, 1e-5]),
    ] {
        let c = Config::gas(n, 7);
        let (f_ref, e_ref) = reference(&c);
        for &target in &targets {
            let mut pme = Pme::new(c.box_len, n, target).expect("valid");
            let (f, e) = forces(&mut pme, &c, 2);
            let err = rms_error(&f, &f_ref, &c.q);
            let p = pme.parameters();
            println!(
                "N {n} target {target:.1e}: alpha {:.4} r_c {:.3} mesh {} order {} est {:.2e} (real {:.2e} mesh {:.2e}) measured {err:.3e} ratio {:.2} dE/E {:.1e}",
                p.alpha, p.r_cut, p.mesh, p.order,
                p.estimated_error() / estimate::mean_spacing(c.box_len, n).powi(2),
                p.real_error, p.mesh_error, err / target, (e - e_ref).abs() / e_ref.abs()
            );
            assert!(
                err <= 2.0 * target && err >= target / 2.0,
                "{err} vs {target}"
            );
        }
    }
}
