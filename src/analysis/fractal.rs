//! Mean fractal dimension ⟨D_f⟩ of one snapshot's clusters from the scaling m ∼ R_g^{D_f}
//! (paper, fractal section and Fig. 4): a straight line through (ln R_g, ln m) over the
//! non-percolating clusters with m ≥ m_min, reported only when their masses span at least a
//! given ratio. Which line is fitted matters when R_g scatters at fixed m (random aggregates):
//! the default regresses ln R_g on ln m (m is exact, the scatter sits in R_g); see
//! `docs/analysis-fractal-fit.md`.

/// Fewest clusters for which a fit (with a standard error, n − 2 ≥ 1) is reported.
pub const MIN_FIT_CLUSTERS: usize = 3;

/// Below this variance of ln m or ln R_g over the fitted clusters there is no spread to fit.
const MIN_LOG_VARIANCE: f64 = 1e-12;

/// How the line through (ln R_g, ln m) is fitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FitMethod {
    /// Regress ln m on ln R_g, D_f = slope (the paper's reading of m ∼ R_g^{D_f}; the MD FMU's
    /// D_f before issue 11). Scatter of R_g at fixed m attenuates the slope by the factor r²
    /// (errors in the regressor).
    MassOnRadius,
    /// Regress ln R_g on ln m, D_f = 1/slope: m is exact and the scatter sits in R_g, so this is
    /// the consistent estimator of ⟨ln R_g⟩(m) = ln R_g,0 + (1/D_f) ln m. The default.
    #[default]
    RadiusOnMass,
    /// Reduced major axis (geometric-mean regression), D_f = sign(r) (s_m/s_R): symmetric in the
    /// two variables, the geometric mean of the other two, biased low by the factor |r| when only
    /// R_g scatters.
    ReducedMajorAxis,
}

/// A successful fit m = k₀ R_g^{D_f}.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FractalFit {
    /// ⟨D_f⟩.
    pub dimension: f64,
    /// Its standard error from the fit residuals (delta method for `RadiusOnMass`).
    pub standard_error: f64,
    /// The prefactor k₀.
    pub prefactor: f64,
    /// Number of clusters in the fit.
    pub clusters_used: usize,
    /// Smallest and largest mass among the fitted clusters (m_max/m_min ≥ the required range).
    pub mass_min: u32,
    pub mass_max: u32,
    /// Squared correlation r² of ln m and ln R_g. The regressions are tied by
    /// D_f(MassOnRadius) = r² · D_f(RadiusOnMass) and D_f(ReducedMajorAxis) = |r| ·
    /// D_f(RadiusOnMass), so any one converts into the others.
    pub r_squared: f64,
}

/// The fractal dimension, or why none is reported.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FractalDimension {
    Fit(FractalFit),
    /// Fewer than [`MIN_FIT_CLUSTERS`] clusters with m ≥ m_min (percolating ones excluded).
    NotEnoughClusters {
        eligible: usize,
        required: usize,
    },
    /// The eligible clusters all have (nearly) the same m or the same R_g: no slope is defined.
    NoSpread {
        clusters: usize,
    },
    /// The eligible clusters' masses span less than the required ratio m_max/m_min: a slope
    /// over so short a range measures the local shape of small clusters, not a power law.
    NarrowMassRange {
        clusters: usize,
        mass_min: u32,
        mass_max: u32,
        required_ratio: f64,
    },
}

impl FractalDimension {
    /// The fit, if there is one.
    pub fn fit(&self) -> Option<&FractalFit> {
        match self {
            Self::Fit(f) => Some(f),
            _ => None,
        }
    }

    /// (m_min, m_max) of the fitted clusters, or of the eligible ones when their range is too
    /// narrow; `None` for fewer than [`MIN_FIT_CLUSTERS`] eligible clusters or no spread.
    pub fn mass_range(&self) -> Option<(u32, u32)> {
        match *self {
            Self::Fit(f) => Some((f.mass_min, f.mass_max)),
            Self::NarrowMassRange {
                mass_min, mass_max, ..
            } => Some((mass_min, mass_max)),
            _ => None,
        }
    }

    /// Number of clusters with m ≥ m_min and a finite R_g (used or not).
    pub fn eligible_clusters(&self) -> usize {
        match *self {
            Self::Fit(f) => f.clusters_used,
            Self::NotEnoughClusters { eligible, .. } => eligible,
            Self::NoSpread { clusters } | Self::NarrowMassRange { clusters, .. } => clusters,
        }
    }
}

/// Fits over clusters with `mass ≥ min_mass`, finite R_g > 0, if their masses span at least
/// `min_mass_range` (m_max/m_min).
pub(crate) fn fit(
    mass: &[u32],
    radius_of_gyration: &[f64],
    min_mass: usize,
    min_mass_range: f64,
    method: FitMethod,
) -> FractalDimension {
    let eligible = |k: &usize| {
        mass[*k] as usize >= min_mass
            && radius_of_gyration[*k].is_finite()
            && radius_of_gyration[*k] > 0.0
    };
    let points = || {
        (0..mass.len())
            .filter(eligible)
            .map(|k| (radius_of_gyration[k].ln(), (mass[k] as f64).ln()))
    };
    // Two passes (means, then centred sums) for accuracy.
    let (mut n, mut sum_r, mut sum_m) = (0usize, 0.0, 0.0);
    let (mut mass_min, mut mass_max) = (u32::MAX, 0u32);
    for k in (0..mass.len()).filter(eligible) {
        mass_min = mass_min.min(mass[k]);
        mass_max = mass_max.max(mass[k]);
    }
    for (r, m) in points() {
        n += 1;
        sum_r += r;
        sum_m += m;
    }
    if n < MIN_FIT_CLUSTERS {
        return FractalDimension::NotEnoughClusters {
            eligible: n,
            required: MIN_FIT_CLUSTERS,
        };
    }
    let (mean_r, mean_m) = (sum_r / n as f64, sum_m / n as f64);
    let (mut srr, mut smm, mut srm) = (0.0, 0.0, 0.0);
    for (r, m) in points() {
        let (dr, dm) = (r - mean_r, m - mean_m);
        srr += dr * dr;
        smm += dm * dm;
        srm += dr * dm;
    }
    let nf = n as f64;
    if srr <= MIN_LOG_VARIANCE * nf || smm <= MIN_LOG_VARIANCE * nf {
        return FractalDimension::NoSpread { clusters: n };
    }
    // m_max < ratio · m_min with exact integer masses: one rounding, in the product.
    if (mass_max as f64) < min_mass_range * mass_min as f64 {
        return FractalDimension::NarrowMassRange {
            clusters: n,
            mass_min,
            mass_max,
            required_ratio: min_mass_range,
        };
    }
    let r_squared = srm * srm / (srr * smm);
    let dof = nf - 2.0;
    let (dimension, standard_error, ln_prefactor) = match method {
        FitMethod::MassOnRadius => {
            let slope = srm / srr;
            let residual = (smm - slope * srm).max(0.0);
            (
                slope,
                (residual / dof / srr).sqrt(),
                mean_m - slope * mean_r,
            )
        }
        FitMethod::RadiusOnMass => {
            let slope = srm / smm;
            let residual = (srr - slope * srm).max(0.0);
            let slope_error = (residual / dof / smm).sqrt();
            let d = 1.0 / slope;
            (d, slope_error * d * d, mean_m - d * mean_r)
        }
        FitMethod::ReducedMajorAxis => {
            // Standard error of the geometric-mean slope: |b| √((1 − r²)/(n − 2)).
            let d = srm.signum() * (smm / srr).sqrt();
            (
                d,
                d.abs() * ((1.0 - r_squared).max(0.0) / dof).sqrt(),
                mean_m - d * mean_r,
            )
        }
    };
    FractalDimension::Fit(FractalFit {
        dimension,
        standard_error,
        prefactor: ln_prefactor.exp(),
        clusters_used: n,
        mass_min,
        mass_max,
        r_squared,
    })
}
