//! ⟨D_f⟩ on synthetic populations of known dimension (paper, fractal section; the choice of
//! regression is pinned in docs/analysis-fractal-fit.md).

use chargedgas::analysis::synthetic::{
    ideal_random_walk, lattice_ball, pack, self_avoiding_walk, square_sheet, straight_chain,
    SplitMix64,
};
use chargedgas::analysis::{
    AnalysisParams, Analyzer, FitMethod, FractalDimension, FractalFit, Request, MIN_FIT_CLUSTERS,
};

/// Geometry and D_f only: packed boxes are large, the flow grid is not wanted.
const FIT_ONLY: Request = Request {
    geometry: true,
    local_flow: false,
    fractal_dimension: true,
    size_distribution: false,
};

fn dimension(shapes: &[Vec<[f64; 3]>], method: FitMethod) -> FractalDimension {
    let (snap, _) = pack(shapes, 2.5);
    let mut a = Analyzer::new(AnalysisParams {
        fit_method: method,
        ..AnalysisParams::default()
    })
    .unwrap();
    let obs = a.analyze(&snap.view(), &FIT_ONLY).unwrap();
    assert_eq!(obs.aggregates, shapes.len(), "shapes must stay separate");
    obs.fractal_dimension.unwrap()
}

fn fit_with(shapes: &[Vec<[f64; 3]>], method: FitMethod) -> FractalFit {
    match dimension(shapes, method) {
        FractalDimension::Fit(f) => f,
        other => panic!("expected a fit, got {other:?}"),
    }
}

// Spacing 0.99: lattice neighbours are joined robustly (0.99 < cutoff 1), lattice diagonals
// (≥ 1.40) are not.
const SPACING: f64 = 0.99;

#[test]
fn straight_chains_have_dimension_one() {
    let shapes: Vec<_> = (0..24)
        .map(|k| straight_chain(10 + 20 * k, SPACING))
        .collect();
    for method in [FitMethod::MassOnRadius, FitMethod::RadiusOnMass] {
        let f = fit_with(&shapes, method);
        assert_eq!(f.clusters_used, 24);
        assert!((f.dimension - 1.0).abs() < 0.05, "{method:?} {f:?}");
    }
}

#[test]
fn square_sheets_have_dimension_two() {
    let shapes: Vec<_> = (4..=30).map(|s| square_sheet(s, SPACING)).collect();
    let f = fit_with(&shapes, FitMethod::MassOnRadius);
    assert_eq!(f.clusters_used, 27);
    assert!((f.dimension - 2.0).abs() < 0.05, "{f:?}");
}

#[test]
fn compact_balls_have_dimension_three() {
    let shapes: Vec<_> = (0..20)
        .map(|k| lattice_ball(2.0 + 0.5 * k as f64, SPACING))
        .collect();
    let f = fit_with(&shapes, FitMethod::MassOnRadius);
    assert!((f.dimension - 3.0).abs() < 0.05, "{f:?}");
}

/// 1000 ideal random walks (overlaps allowed), m log-uniform in [10, 1000]. Regressing ln R_g on
/// the exact ln m recovers D_f = 2 within its standard error; regressing ln m on the scattered
/// ln R_g (the paper's reading) is attenuated by the R_g scatter, here to ≈ 1.79.
#[test]
fn ideal_random_walks_have_dimension_two_when_radius_is_regressed_on_mass() {
    let mut rng = SplitMix64::new(7);
    let shapes: Vec<_> = (0..1000)
        .map(|_| {
            let m = (10.0 * 100f64.powf(rng.uniform())) as usize;
            ideal_random_walk(m, SPACING, &mut rng)
        })
        .collect();
    let r = fit_with(&shapes, FitMethod::RadiusOnMass);
    assert!(r.standard_error < 0.04, "{r:?}");
    assert!((r.dimension - 2.0).abs() < 3.0 * r.standard_error, "{r:?}");
    let m = fit_with(&shapes, FitMethod::MassOnRadius);
    assert!(2.0 - m.dimension > 5.0 * m.standard_error, "{m:?}");
    // The two slopes are tied by r² (the attenuation factor).
    assert!((m.dimension - m.r_squared * r.dimension).abs() < 1e-12);
    assert!(m.r_squared < 0.95 && m.r_squared == r.r_squared);
}

/// Self-avoiding growth walks of touching hard spheres, m log-uniform in [10, 500]: clearly below
/// the ideal 2, near the self-avoiding 1/ν ≈ 1.70 (finite chains run somewhat above it).
#[test]
fn self_avoiding_walks_are_less_than_two_dimensional() {
    let mut rng = SplitMix64::new(11);
    let shapes: Vec<_> = (0..200)
        .map(|_| {
            let m = (10.0 * 50f64.powf(rng.uniform())) as usize;
            self_avoiding_walk(m, SPACING, 1.0, &mut rng).expect("a walk")
        })
        .collect();
    let r = fit_with(&shapes, FitMethod::RadiusOnMass);
    assert!(2.0 - r.dimension > 3.0 * r.standard_error, "{r:?}");
    assert!(r.dimension > 1.6 && r.dimension < 1.9, "{r:?}");
}

#[test]
fn too_few_clusters_is_reported_not_fitted() {
    // Two large chains plus many monomers and small clusters below m_min = 10.
    let mut shapes = vec![straight_chain(20, SPACING), straight_chain(40, SPACING)];
    shapes.extend((0..30).map(|k| straight_chain(1 + k % 9, SPACING)));
    assert_eq!(
        dimension(&shapes, FitMethod::MassOnRadius),
        FractalDimension::NotEnoughClusters {
            eligible: 2,
            required: MIN_FIT_CLUSTERS
        }
    );
}

#[test]
fn identical_clusters_have_no_spread() {
    let shapes: Vec<_> = (0..10).map(|_| lattice_ball(3.0, SPACING)).collect();
    for method in [FitMethod::MassOnRadius, FitMethod::RadiusOnMass] {
        assert_eq!(
            dimension(&shapes, method),
            FractalDimension::NoSpread { clusters: 10 }
        );
    }
}

#[test]
fn min_fit_mass_selects_clusters() {
    let shapes: Vec<_> = (2..40).map(|m| straight_chain(m, SPACING)).collect();
    let (snap, _) = pack(&shapes, 2.5);
    for min_fit_mass in [2, 10, 30] {
        let mut a = Analyzer::new(AnalysisParams {
            min_fit_mass,
            ..AnalysisParams::default()
        })
        .unwrap();
        let obs = a.analyze(&snap.view(), &FIT_ONLY).unwrap();
        let f = *obs.fractal_dimension.unwrap().fit().unwrap();
        assert_eq!(f.clusters_used, 40 - min_fit_mass);
    }
}

#[test]
fn fit_is_skipped_unless_requested() {
    let shapes: Vec<_> = (10..20).map(|m| straight_chain(m, SPACING)).collect();
    let (snap, _) = pack(&shapes, 2.5);
    let mut a = Analyzer::new(AnalysisParams::default()).unwrap();
    let obs = a
        .analyze(
            &snap.view(),
            &Request {
                fractal_dimension: false,
                ..FIT_ONLY
            },
        )
        .unwrap();
    assert_eq!(obs.fractal_dimension, None);
}
