use chargedgas::md::coulomb::{Accelerations, ChargeSet, CoulombSolver, MeshParameters, Pme};
use chargedgas::md::{start, MdParams};
fn cpu() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}
#[test]
fn timing() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let n = 50016usize;
    let l = MdParams {
        n_particles: n,
        phi: 0.076,
        ..Default::default()
    }
    .box_length();
    let (x, y, z) = start::positions(n, 0.076, l, 3).unwrap();
    let q = start::random_halves(n, 1.0, 3);
    let set = ChargeSet {
        x: &x,
        y: &y,
        z: &z,
        q: &q,
    };
    let (mut ax, mut ay, mut az) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for (m, p, rc) in [
        (64, 3, 5.0),
        (64, 5, 6.0),
        (64, 7, 7.0),
        (100, 5, 8.0),
        (128, 5, 5.0),
        (128, 3, 5.0),
        (96, 4, 5.0),
    ] {
        let params = MeshParameters::given(l, n, 0.5, rc, m, p).unwrap();
        let mut pme = Pme::with_parameters(l, n, params).unwrap();
        let mut best = [f64::MAX; 2];
        for _ in 0..3 {
            let t = cpu();
            pme.add_short_range(
                set,
                1.0,
                Accelerations {
                    ax: &mut ax,
                    ay: &mut ay,
                    az: &mut az,
                },
                &pool,
            );
            best[0] = best[0].min(cpu() - t);
            let t = cpu();
            pme.add_long_range(
                set,
                1.0,
                Accelerations {
                    ax: &mut ax,
                    ay: &mut ay,
                    az: &mut az,
                },
                &pool,
            );
            best[1] = best[1].min(cpu() - t);
        }
        let pairs =
            n as f64 * (n as f64 / l.powi(3)) * 2.0 * std::f64::consts::PI / 3.0 * rc.powi(3);
        println!(
            "M {m} p {p} r_c {rc}: real {:.2} ms ({:.1} ns/pair) mesh {:.2} ms",
            best[0] * 1e3,
            best[0] / pairs * 1e9,
            best[1] * 1e3
        );
    }
}
