//! ⟨D_f⟩ on synthetic populations of known dimension (paper, fractal section; the choice of
//! regression is pinned in docs/analysis-fractal-fit.md).

use chargedgas::analysis::synthetic::{
    ballistic_cluster_cluster, diffusion_limited, ideal_random_walk, lattice_ball, pack,
    self_avoiding_walk, square_sheet, straight_chain, SplitMix64,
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

/// Reference dimensions of the synthetic aggregates and the spread of the published values and
/// finite-size corrections at these sizes (docs/analysis-fractal-fit.md).
const BCCA_DF: f64 = 1.9;
const BCCA_DF_SPREAD: f64 = 0.05;
const DLA_DF: f64 = 2.5;
const DLA_DF_SPREAD: f64 = 0.05;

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
            min_fit_mass_range: 1.0,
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

/// The three regressions on one population: (mass on radius, radius on mass, reduced major axis).
fn all_fits(shapes: &[Vec<[f64; 3]>]) -> [FractalFit; 3] {
    [
        FitMethod::MassOnRadius,
        FitMethod::RadiusOnMass,
        FitMethod::ReducedMajorAxis,
    ]
    .map(|m| fit_with(shapes, m))
}

fn report(name: &str, fits: &[FractalFit; 3]) {
    for (method, f) in ["mass on radius", "radius on mass", "reduced major axis"]
        .iter()
        .zip(fits)
    {
        println!(
            "{name}: {method}: D_f = {:.3} ± {:.3}, r² = {:.3}, {} clusters, m = {}..{}",
            f.dimension, f.standard_error, f.r_squared, f.clusters_used, f.mass_min, f.mass_max
        );
    }
}

#[test]
fn the_default_fit_is_radius_on_mass_and_the_three_fits_are_tied_by_r() {
    assert_eq!(
        AnalysisParams::default().fit_method,
        FitMethod::RadiusOnMass
    );
    let mut rng = SplitMix64::new(3);
    let shapes: Vec<_> = (0..300)
        .map(|_| {
            let m = (10.0 * 30f64.powf(rng.uniform())) as usize;
            ideal_random_walk(m, SPACING, &mut rng)
        })
        .collect();
    let [mor, rom, rma] = all_fits(&shapes);
    // RMA is the geometric mean of the two ordinary regressions: D_RMA = |r| D_RoM = D_MoR/|r|.
    let r = rom.r_squared.sqrt();
    assert!((rma.dimension - r * rom.dimension).abs() < 1e-12 * rom.dimension);
    assert!((rma.dimension - (mor.dimension * rom.dimension).sqrt()).abs() < 1e-12);
    assert_eq!(
        dimension(&shapes, FitMethod::default()),
        FractalDimension::Fit(rom)
    );
    assert!(rom.mass_min >= 10 && rom.mass_max as f64 >= 10.0 * rom.mass_min as f64);
}

/// Hierarchical ballistic cluster–cluster aggregates (4 hierarchies of 512 monomers, the
/// clusters of 16 … 512 monomers): D_f ≈ 1.9 with ln R_g regressed on ln m.
#[test]
fn ballistic_cluster_cluster_aggregates_have_dimension_near_1_9() {
    let mut rng = SplitMix64::new(21);
    let shapes: Vec<_> = (0..4)
        .flat_map(|_| ballistic_cluster_cluster(9, SPACING, 16, &mut rng))
        .collect();
    let fits = all_fits(&shapes);
    report("BCCA", &fits);
    let f = fits[1];
    assert_eq!(f.clusters_used, 4 * (32 + 16 + 8 + 4 + 2 + 1));
    assert!((f.mass_min, f.mass_max) == (16, 512), "{f:?}");
    assert!(
        (f.dimension - BCCA_DF).abs() < 3.0 * f.standard_error + BCCA_DF_SPREAD,
        "{f:?}"
    );
    // R_g scatters at fixed m here (r² ≈ 0.9): the paper's reading misses by > 3 errors.
    let m = fits[0];
    assert!(
        BCCA_DF - BCCA_DF_SPREAD - m.dimension > 3.0 * m.standard_error,
        "{m:?}"
    );
}

/// Off-lattice diffusion-limited particle–cluster aggregates (Witten–Sander), m log-uniform in
/// [30, 3000]: D_f ≈ 2.5.
#[test]
fn diffusion_limited_aggregates_have_dimension_near_2_5() {
    let mut rng = SplitMix64::new(5);
    let shapes: Vec<_> = (0..40)
        .map(|_| {
            let m = (30.0 * 100f64.powf(rng.uniform())) as usize;
            diffusion_limited(m, SPACING, &mut rng)
        })
        .collect();
    let fits = all_fits(&shapes);
    report("DLA", &fits);
    let f = fits[1];
    assert!(
        (f.dimension - DLA_DF).abs() < 3.0 * f.standard_error + DLA_DF_SPREAD,
        "{f:?}"
    );
}

/// Random walks and chains with the default fit: 2 and 1 within three standard errors.
#[test]
fn random_walks_and_chains_with_the_default_fit() {
    let mut rng = SplitMix64::new(17);
    let walks: Vec<_> = (0..1000)
        .map(|_| {
            let m = (10.0 * 100f64.powf(rng.uniform())) as usize;
            ideal_random_walk(m, SPACING, &mut rng)
        })
        .collect();
    let fits = all_fits(&walks);
    report("random walks", &fits);
    let f = fits[1];
    assert!((f.dimension - 2.0).abs() < 3.0 * f.standard_error, "{f:?}");
    // The symmetric fit is biased low by |r| here: more than 3 standard errors below 2.
    assert!(
        2.0 - fits[2].dimension > 3.0 * fits[2].standard_error,
        "{:?}",
        fits[2]
    );
    let chains: Vec<_> = (0..24)
        .map(|k| straight_chain(10 + 20 * k, SPACING))
        .collect();
    let c = fit_with(&chains, FitMethod::default());
    assert!((c.dimension - 1.0).abs() < 0.01, "{c:?}");
}

#[test]
fn a_narrow_mass_range_leaves_the_dimension_undefined() {
    // Chains of 10 … 39 monomers: a factor 3.9 in mass.
    let shapes: Vec<_> = (10..40).map(|m| straight_chain(m, SPACING)).collect();
    let (snap, _) = pack(&shapes, 2.5);
    for (range, defined) in [(10.0, false), (3.9, true), (4.0, false)] {
        let mut a = Analyzer::new(AnalysisParams {
            min_fit_mass_range: range,
            ..AnalysisParams::default()
        })
        .unwrap();
        let d = a
            .analyze(&snap.view(), &FIT_ONLY)
            .unwrap()
            .fractal_dimension
            .unwrap();
        assert_eq!(d.mass_range(), Some((10, 39)));
        assert_eq!(d.eligible_clusters(), 30);
        if defined {
            assert!(d.fit().is_some(), "{d:?}");
        } else {
            assert_eq!(
                d,
                FractalDimension::NarrowMassRange {
                    clusters: 30,
                    mass_min: 10,
                    mass_max: 39,
                    required_ratio: range
                }
            );
        }
    }
    assert!(Analyzer::new(AnalysisParams {
        min_fit_mass_range: 0.5,
        ..AnalysisParams::default()
    })
    .is_err());
}

/// Why a mass range is required: the same number of clusters fitted over a narrower range of
/// masses gives a standard error that grows like 1/ln(m_max/m_min) and, for small clusters,
/// the local slope of short aggregates rather than D_f. Ideal random walks (D_f = 2) and
/// diffusion-limited aggregates (D_f ≈ 2.5), 200 and 40 clusters log-uniform in [10, 10·ratio].
#[test]
fn narrow_mass_ranges_blur_the_dimension() {
    let mut errors = Vec::new();
    for ratio in [2.0f64, 4.0, 10.0, 100.0] {
        let mut rng = SplitMix64::new(29);
        let walks: Vec<_> = (0..200)
            .map(|_| {
                let m = (10.0 * ratio.powf(rng.uniform())).round() as usize;
                ideal_random_walk(m, SPACING, &mut rng)
            })
            .collect();
        let dla: Vec<_> = (0..40)
            .map(|_| {
                let m = (10.0 * ratio.powf(rng.uniform())).round() as usize;
                diffusion_limited(m, SPACING, &mut rng)
            })
            .collect();
        let fit = |shapes: &[Vec<[f64; 3]>]| {
            let (snap, _) = pack(shapes, 2.5);
            let mut a = Analyzer::new(AnalysisParams {
                min_fit_mass_range: 1.0,
                ..AnalysisParams::default()
            })
            .unwrap();
            *a.analyze(&snap.view(), &FIT_ONLY)
                .unwrap()
                .fractal_dimension
                .unwrap()
                .fit()
                .unwrap()
        };
        let (w, d) = (fit(&walks), fit(&dla));
        println!(
            "m in [10, {:.0}]: random walks D_f = {:.3} ± {:.3}; DLA D_f = {:.3} ± {:.3}",
            10.0 * ratio,
            w.dimension,
            w.standard_error,
            d.dimension,
            d.standard_error
        );
        errors.push(w.standard_error);
    }
    // The error at a factor 2 in mass is several times that at a decade.
    assert!(errors[0] > 3.0 * errors[2], "{errors:?}");
}
