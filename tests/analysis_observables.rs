//! Population observables: T with the advective flow removed, Ma, ⟨δq²⟩, n, d, B
//! (src/analysis/flow.rs and mod.rs; coarse-graining decision in docs/analysis-flow.md).

use chargedgas::analysis::synthetic::{
    pack, random_gas, straight_chain, OwnedSnapshot, SplitMix64,
};
use chargedgas::analysis::{AnalysisParams, Analyzer, Observables, Request};
use std::f64::consts::PI;

fn analyze(s: &OwnedSnapshot, flow_cell: f64, request: Request) -> Observables {
    Analyzer::new(AnalysisParams {
        flow_cell,
        coulomb_strength: 2.5,
        ..AnalysisParams::default()
    })
    .unwrap()
    .analyze(&s.view(), &request)
    .unwrap()
}

const GLOBAL: Request = Request {
    local_flow: false,
    ..Request::ALL
};

/// A random gas of separate monomers with Maxwellian velocities at T = 1, total momentum zero.
fn gas(n: usize, seed: u64) -> OwnedSnapshot {
    let mut s = random_gas(n, 0.076, 1.0, &mut SplitMix64::new(seed)).unwrap();
    for v in [&mut s.vx, &mut s.vy, &mut s.vz] {
        let mean = v.iter().sum::<f64>() / n as f64;
        v.iter_mut().for_each(|a| *a -= mean);
    }
    s
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn uniform_flow_leaves_temperature_unchanged() {
    let s = gas(5000, 1);
    let u = [3.0, -2.0, 5.0];
    let mut moved = s.clone();
    for (v, du) in [
        (&mut moved.vx, u[0]),
        (&mut moved.vy, u[1]),
        (&mut moved.vz, u[2]),
    ] {
        v.iter_mut().for_each(|a| *a += du);
    }
    for (cell, request) in [(6.0, Request::ALL), (6.0, GLOBAL)] {
        let (a, b) = (analyze(&s, cell, request), analyze(&moved, cell, request));
        let (ta, tb) = (a.flow.temperature.unwrap(), b.flow.temperature.unwrap());
        assert!(rel(tb, ta) < 1e-12, "{ta} {tb}");
        assert_eq!(a.flow.occupied_cells, b.flow.occupied_cells);
        assert!(rel(b.bjerrum.unwrap(), a.bjerrum.unwrap()) < 1e-12);
    }
    // With only the mean velocity removed (one cell), V = U exactly: Ma = |U|/v_T as built.
    let b = analyze(&moved, 6.0, GLOBAL);
    assert_eq!(b.flow.cells_per_edge, 1);
    let speed = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    let v_t = (3.0 * b.flow.temperature.unwrap() / b.mean_mass).sqrt();
    assert!(rel(b.flow.thermal_velocity.unwrap(), v_t) < 1e-15);
    assert!(rel(b.flow.mach.unwrap(), speed / v_t) < 1e-12);
    // The gas was built at T = 1; one degree of freedom per dimension is removed.
    assert!((b.flow.temperature.unwrap() - 1.0).abs() < 0.05);
    assert_eq!(b.flow.thermal_aggregates, 4999);
}

/// Cells of a 4×4×4 grid each hold two aggregates (chains of m₁ and m₂ monomers) moving at
/// V_c + w_c/m₁ and V_c − w_c/m₂: the cell's mass-weighted velocity is exactly V_c, the peculiar
/// energy exactly |w_c|²(1/m₁ + 1/m₂). T, ⟨V²⟩ and Ma must come out as constructed.
#[test]
fn constructed_cell_flow_gives_exact_temperature_and_mach() {
    let l = 40.0;
    let mut rng = SplitMix64::new(5);
    let mut p = Vec::new();
    let mut vel = Vec::new();
    let (mut peculiar, mut flow, mut monomers) = (0.0, 0.0, 0usize);
    for c in 0..64usize {
        let o = [
            (c % 4) as f64 * 10.0,
            ((c / 4) % 4) as f64 * 10.0,
            (c / 16) as f64 * 10.0,
        ];
        let (m1, m2) = (1 + c % 5, 2 + c % 3);
        let v = [0.7 * rng.normal(), 0.7 * rng.normal(), 0.7 * rng.normal()];
        let w = [rng.normal(), rng.normal(), rng.normal()];
        let w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        peculiar += w2 / m1 as f64 + w2 / m2 as f64;
        flow += (m1 + m2) as f64 * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        monomers += m1 + m2;
        for (m, y, sign) in [(m1, 2.0, 1.0), (m2, 6.0, -1.0)] {
            for q in straight_chain(m, 0.99) {
                p.push([o[0] + 1.0 + q[0], o[1] + y, o[2] + y]);
                vel.push([0, 1, 2].map(|d| v[d] + sign * w[d] / m as f64));
            }
        }
    }
    let mut s = OwnedSnapshot::at_rest(&p, l);
    for (i, v) in vel.iter().enumerate() {
        (s.vx[i], s.vy[i], s.vz[i]) = (v[0], v[1], v[2]);
    }
    let obs = analyze(&s, 10.0, Request::ALL);
    assert_eq!(obs.aggregates, 128);
    assert_eq!(obs.flow.cells_per_edge, 4);
    assert_eq!(obs.flow.occupied_cells, 64);
    let t = peculiar / (3.0 * 64.0);
    let mean_flow_sq = flow / monomers as f64;
    let v_t = (3.0 * t / (monomers as f64 / 128.0)).sqrt();
    assert!(rel(obs.flow.temperature.unwrap(), t) < 1e-12);
    assert!(rel(obs.flow.temperature_uncorrected, peculiar / (3.0 * 128.0)) < 1e-12);
    assert!(rel(obs.flow.mean_flow_sq, mean_flow_sq) < 1e-12);
    assert!(rel(obs.flow.mach.unwrap(), mean_flow_sq.sqrt() / v_t) < 1e-12);
    assert_eq!(obs.flow.mach_noise_floor, 0.5f64.sqrt());
}

/// Sinusoidal shear u_x = A sin(ky), k = 2π/L, on a thermal gas. Cells of edge h leave the
/// within-cell variance of u: δT = A²(1 − sinc²(kh/2))/6 ≈ (Akh)²/72 (docs/analysis-flow.md).
#[test]
fn shear_flow_is_removed_to_the_coarse_graining_error() {
    let thermal = gas(20000, 2);
    let l = thermal.box_len;
    let (amp, k) = (2.0, 2.0 * PI / l);
    let shear = |s: &mut OwnedSnapshot| {
        for i in 0..s.len() {
            s.vx[i] += amp * (k * s.y[i]).sin();
        }
    };
    let mut pure = thermal.clone();
    pure.vx.iter_mut().for_each(|v| *v = 0.0);
    pure.vy.iter_mut().for_each(|v| *v = 0.0);
    pure.vz.iter_mut().for_each(|v| *v = 0.0);
    shear(&mut pure);
    let mut sheared = thermal.clone();
    shear(&mut sheared);

    // Removing only the mean leaves the whole shear energy A²/2 per monomer: δT = A²/6.
    let global = analyze(&pure, 5.0, GLOBAL).flow.temperature.unwrap();
    assert!(rel(global, amp * amp / 6.0) < 0.02, "{global}");

    let t0 = analyze(&thermal, 5.0, Request::ALL)
        .flow
        .temperature
        .unwrap();
    let mut previous = f64::INFINITY;
    for cell in [12.0, 6.0, 4.0] {
        let obs = analyze(&pure, cell, Request::ALL);
        let h = obs.flow.cell_edge;
        let x = 0.5 * k * h;
        let predicted = amp * amp * (1.0 - (x.sin() / x).powi(2)) / 6.0;
        let residual = obs.flow.temperature.unwrap();
        assert!(
            rel(residual, predicted) < 0.05,
            "h = {h}: {residual} vs {predicted}"
        );
        assert!(residual < previous, "the residual falls with h");
        previous = residual;
        // On top of thermal motion: T − T₀ is the same residual, up to the thermal–shear cross
        // term (standard deviation (2/3)√(T₀ δT·3/N) for N monomers).
        let t = analyze(&sheared, cell, Request::ALL)
            .flow
            .temperature
            .unwrap();
        let cross = 2.0 / 3.0 * (t0 * 3.0 * predicted / 20000.0).sqrt();
        assert!(
            (t - t0 - predicted).abs() < 4.0 * cross,
            "h = {h}: {t} − {t0} vs {predicted}"
        );
    }
}

#[test]
fn charge_variance_size_density_and_bjerrum_follow_their_formulas() {
    // Four monomers, a dimer and a trimer, with integer charges.
    let shapes = vec![
        straight_chain(1, 0.99),
        straight_chain(1, 0.99),
        straight_chain(1, 0.99),
        straight_chain(1, 0.99),
        straight_chain(2, 0.99),
        straight_chain(3, 0.99),
    ];
    let (mut s, ranges) = pack(&shapes, 2.5);
    let charges = [1.0, -1.0, 3.0, 5.0, 1.0, 2.0, -2.0, -2.0, 0.0];
    s.q.copy_from_slice(&charges);
    let mut rng = SplitMix64::new(9);
    for r in ranges {
        let v = [rng.normal(), rng.normal(), rng.normal()];
        for i in r {
            (s.vx[i], s.vy[i], s.vz[i]) = (v[0], v[1], v[2]);
        }
    }
    let obs = analyze(&s, 1e9, GLOBAL);
    assert_eq!(obs.aggregates, 6);
    assert_eq!(obs.monomers, 9);
    // Aggregate charges 1, −1, 3, 5, 3, −4: ⟨q⟩ = 7/6, ⟨δq²⟩ = 61/6 − 49/36 = 317/36.
    assert!(rel(obs.mean_charge, 7.0 / 6.0) < 1e-15);
    assert!(rel(obs.charge_variance, 317.0 / 36.0) < 1e-14);
    let l = s.box_len;
    assert!(rel(obs.number_density, 6.0 / (l * l * l)) < 1e-15);
    assert!(rel(obs.size, 1.5f64.cbrt()) < 1e-15);
    assert_eq!(obs.mean_mass, 1.5);
    // T by hand: one cell, V the mass-weighted mean velocity, N_agg − 1 degrees of freedom.
    let g = Analyzer::new(AnalysisParams::default())
        .map(|mut a| {
            a.analyze(&s.view(), &GLOBAL).unwrap();
            let g = a.aggregates();
            (g.mass.to_vec(), g.vx.to_vec(), g.vy.to_vec(), g.vz.to_vec())
        })
        .unwrap();
    let (mass, vx, vy, vz) = g;
    let total: f64 = mass.iter().map(|&m| m as f64).sum();
    let mean = |v: &[f64]| mass.iter().zip(v).map(|(&m, a)| m as f64 * a).sum::<f64>() / total;
    let (ux, uy, uz) = (mean(&vx), mean(&vy), mean(&vz));
    let peculiar: f64 = (0..6)
        .map(|k| {
            mass[k] as f64 * ((vx[k] - ux).powi(2) + (vy[k] - uy).powi(2) + (vz[k] - uz).powi(2))
        })
        .sum();
    let t = peculiar / (3.0 * 5.0);
    assert!(rel(obs.flow.temperature.unwrap(), t) < 1e-12);
    assert!(
        rel(
            obs.bjerrum.unwrap(),
            2.5 * (317.0 / 36.0) / (t * 1.5f64.cbrt())
        ) < 1e-12
    );
}

#[test]
fn zero_temperature_has_no_bjerrum_number() {
    let shapes = vec![straight_chain(1, 0.99), straight_chain(2, 0.99)];
    let (mut s, _) = pack(&shapes, 2.5);
    s.q.copy_from_slice(&[1.0, -0.5, 0.0]);
    let obs = analyze(&s, 1e9, GLOBAL);
    assert_eq!(obs.flow.temperature, Some(0.0));
    assert_eq!(obs.flow.mach, None);
    assert_eq!(obs.bjerrum, None);
    assert!(obs.charge_variance > 0.0);
}

#[test]
fn lone_aggregates_carry_no_thermal_degree_of_freedom() {
    // Two monomers far apart in a 2×2×2 grid of cells: each alone in its cell.
    let s = {
        let mut s = OwnedSnapshot::at_rest(&[[1.0, 1.0, 1.0], [11.0, 11.0, 11.0]], 20.0);
        s.vx[0] = 1.0;
        s
    };
    let obs = analyze(&s, 10.0, Request::ALL);
    assert_eq!(obs.flow.occupied_cells, 2);
    assert_eq!(obs.flow.temperature, None);
    assert_eq!(obs.bjerrum, None);
    assert_eq!(obs.flow.temperature_uncorrected, 0.0);
}
