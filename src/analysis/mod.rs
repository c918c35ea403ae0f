//! Clusters and population observables of a particle snapshot (paper, "Results and Discussion",
//! the fractal section and the Supplementary's Mach number), in reduced units (monomer diameter 1,
//! monomer mass 1). Used by the MD FMU at communication points; works offline on any snapshot.
//!
//! - Clusters ([`Analyzer::analyze`]): monomers whose centres are ≤ `cutoff` apart — with
//!   [`AggregateRule::Bound`] only pairs whose two-body energy (relative kinetic, Hertz elastic,
//!   Coulomb) is negative (`docs/analysis-bound-aggregates.md`) — joined transitively under
//!   periodic boundaries (cell list + union-find, O(N)); each cluster is unwrapped across the
//!   boundary and one that winds around the box is flagged as percolating
//!   (`docs/analysis-clusters.md`).
//! - [`Aggregates`]: mass, charge, centre-of-mass position and velocity, radius of gyration.
//! - [`Observables`]: N_agg, n = N_agg/L³, d = (N/N_agg)^{1/3} (Eq. 8), ⟨δq²⟩, T with the local
//!   advective velocity removed and Ma ([`FlowStats`], `docs/analysis-flow.md`),
//!   B = K⟨δq²⟩/(T d), the largest cluster, the size distribution and ⟨D_f⟩ ([`FractalDimension`],
//!   `docs/analysis-fractal-fit.md`).
//! - [`SizeBins`]: the aggregates in logarithmic mass bins with their mean and mean squared
//!   charge per bin.
//!
//! [`Analyzer`] keeps its buffers between calls (no allocation once warmed up on a given N) and
//! computes only what a [`Request`] asks for. [`synthetic`] builds snapshots of known structure
//! (chains, sheets, balls, random walks, a hard-sphere gas) for tests and benchmarks.
//!
//! ```
//! use chargedgas::analysis::{synthetic, AnalysisParams, Analyzer, Request};
//! let (snap, _) = synthetic::pack(&[synthetic::straight_chain(12, 0.99)], 2.5);
//! let mut analyzer = Analyzer::new(AnalysisParams::default()).unwrap();
//! let obs = analyzer.analyze(&snap.view(), &Request::POPULATION).unwrap();
//! assert_eq!((obs.aggregates, obs.largest_cluster), (1, 12));
//! ```

mod aggregates;
mod clusters;
mod flow;
mod fractal;
mod size_bins;
pub mod synthetic;

pub use aggregates::Aggregates;
pub use flow::FlowStats;
pub use fractal::{FitMethod, FractalDimension, FractalFit, MIN_FIT_CLUSTERS};
pub use size_bins::SizeBins;

use crate::params::{ParamError, Range};
use aggregates::AggregateBuffers;
use clusters::{Binding, ClusterFinder, Geometry};
use flow::{FlowGrid, FlowInput};
use std::fmt;

/// A borrowed structure-of-arrays snapshot: monomer positions (in [0, L) or unwrapped: they are
/// wrapped here), velocities and charges, all of the same length N, and the box edge L.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub vx: &'a [f64],
    pub vy: &'a [f64],
    pub vz: &'a [f64],
    pub q: &'a [f64],
    pub box_len: f64,
}

/// Which pairs of monomers belong to the same aggregate (docs/analysis-bound-aggregates.md).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum AggregateRule {
    /// Pairs within `cutoff` whose two-body energy — relative kinetic energy, Hertz elastic
    /// energy and Coulomb energy — is negative: pairs that stay together. The MD FMU's default.
    Bound,
    /// The paper's rule (Fig. 1): every pair within `cutoff`, colliding or not. The library's
    /// default, for geometric snapshots without velocities or charges.
    #[default]
    Distance,
}

/// Analysis parameters (snapshot-independent; the ranges that depend on L are checked per call).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AnalysisParams {
    /// Contact distance for cluster membership: centres ≤ `cutoff` apart join (with
    /// [`AggregateRule::Bound`] only if they are bound as well). Default 1 (one diameter, as in
    /// the paper). Valid: 0 < cutoff < L/2.
    pub cutoff: f64,
    /// Which pairs within `cutoff` join. Default [`AggregateRule::Distance`] (the MD FMU
    /// defaults to [`AggregateRule::Bound`]).
    pub aggregate_rule: AggregateRule,
    /// Elastic strength E of the Hertz contact, for the contact energy (2/5) E ξ^{5/2} of the
    /// bound rule. Default 278 (the paper's). Valid: ≥ 0, finite.
    pub elastic_strength: f64,
    /// Flow-cell size ℓ of the local advective velocity (`docs/analysis-flow.md`). Default 10.
    /// Valid: positive and finite; with `local_flow` requested also L/64 ≤ ℓ (at most 64 cells
    /// per edge). ℓ ≥ L means one cell (V = the mean velocity).
    pub flow_cell: f64,
    /// Smallest cluster mass m_min in the D_f fit. Default 10 (the paper's Fig. 1 and 4).
    /// Valid: ≥ 2 (a monomer has R_g = 0).
    pub min_fit_mass: usize,
    /// Least ratio m_max/m_min of the largest to the smallest fitted cluster for which D_f is
    /// reported (a power law needs a range; docs/analysis-fractal-fit.md). Default
    /// [`DEFAULT_MIN_FIT_MASS_RANGE`]. Valid: ≥ 1, finite.
    pub min_fit_mass_range: f64,
    /// Coulomb strength K for B = K⟨δq²⟩/(T d). Default 1. Valid: ≥ 0, finite.
    pub coulomb_strength: f64,
    /// Regression used for D_f.
    pub fit_method: FitMethod,
}

/// Most flow cells per box edge (64³ cells ≈ 8 MB of accumulators).
pub const MAX_FLOW_CELLS_PER_EDGE: usize = 64;

/// Default of [`AnalysisParams::min_fit_mass_range`]: one decade in mass.
pub const DEFAULT_MIN_FIT_MASS_RANGE: f64 = 10.0;

impl Default for AnalysisParams {
    fn default() -> Self {
        Self {
            cutoff: 1.0,
            aggregate_rule: AggregateRule::Distance,
            elastic_strength: 278.0,
            flow_cell: 10.0,
            min_fit_mass: 10,
            min_fit_mass_range: DEFAULT_MIN_FIT_MASS_RANGE,
            coulomb_strength: 1.0,
            fit_method: FitMethod::default(),
        }
    }
}

impl AnalysisParams {
    /// The MD FMU's defaults for a gas of contact strength E and Coulomb strength K: the bound
    /// rule, everything else as [`AnalysisParams::default`].
    pub fn bound(elastic_strength: f64, coulomb_strength: f64) -> Self {
        Self {
            aggregate_rule: AggregateRule::Bound,
            elastic_strength,
            coulomb_strength,
            ..Self::default()
        }
    }

    /// Checks the parameters that do not depend on the box.
    pub fn validate(&self) -> Result<(), ParamError> {
        Range::positive("cutoff").check(self.cutoff)?;
        Range::positive("flow_cell").check(self.flow_cell)?;
        Range::non_negative("K").check(self.coulomb_strength)?;
        Range::non_negative("E").check(self.elastic_strength)?;
        Range {
            name: "min_fit_mass_range",
            lo: 1.0,
            lo_inclusive: true,
            hi: f64::INFINITY,
            hi_inclusive: false,
        }
        .check(self.min_fit_mass_range)?;
        if self.min_fit_mass < 2 {
            return Err(ParamError {
                name: "min_fit_mass",
                value: self.min_fit_mass.to_string(),
                valid: "min_fit_mass >= 2".into(),
            });
        }
        Ok(())
    }

    /// Checks the parameters against a box of edge `box_len` (itself positive and finite); the
    /// flow-cell grid's bound only when the local flow is wanted.
    pub fn validate_for_box(&self, box_len: f64, local_flow: bool) -> Result<(), ParamError> {
        self.validate()?;
        Range {
            name: "cutoff",
            lo: 0.0,
            lo_inclusive: false,
            hi: 0.5 * box_len,
            hi_inclusive: false,
        }
        .check(self.cutoff)?;
        if !local_flow {
            return Ok(());
        }
        Range {
            name: "flow_cell",
            lo: box_len / MAX_FLOW_CELLS_PER_EDGE as f64,
            lo_inclusive: true,
            hi: f64::INFINITY,
            hi_inclusive: false,
        }
        .check(self.flow_cell)
    }
}

/// What to compute. Clusters, masses, charges, velocities, N_agg, n, d, ⟨δq²⟩, T, B and the
/// largest cluster are always computed (they are O(N) and cheap); the rest only on request.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Request {
    /// Unwrap clusters: centre-of-mass positions, R_g, percolation. Implied by `local_flow` and
    /// `fractal_dimension`.
    pub geometry: bool,
    /// Remove the local advective velocity on the flow-cell grid; otherwise only the system's
    /// mean velocity is removed (one cell).
    pub local_flow: bool,
    /// Fit ⟨D_f⟩.
    pub fractal_dimension: bool,
    /// Fill the size distribution (histogram of masses).
    pub size_distribution: bool,
}

impl Request {
    /// Everything.
    pub const ALL: Self = Self {
        geometry: true,
        local_flow: true,
        fractal_dimension: true,
        size_distribution: true,
    };
    /// Only what is always computed.
    pub const POPULATION: Self = Self {
        geometry: false,
        local_flow: false,
        fractal_dimension: false,
        size_distribution: false,
    };

    fn needs_geometry(&self) -> bool {
        self.geometry || self.local_flow || self.fractal_dimension
    }
}

impl Default for Request {
    fn default() -> Self {
        Self::ALL
    }
}

/// Why a snapshot could not be analysed.
#[derive(Clone, Debug, PartialEq)]
pub enum AnalysisError {
    /// N = 0: there is no population.
    NoMonomers,
    /// More monomers than the u32 indices hold.
    TooManyMonomers { len: usize, max: usize },
    /// A field's length differs from that of `x`.
    LengthMismatch {
        field: &'static str,
        len: usize,
        expected: usize,
    },
    /// A NaN or infinite coordinate, velocity or charge.
    NonFinite {
        field: &'static str,
        index: usize,
        value: f64,
    },
    /// A parameter (or the box edge `box_len`) outside its valid range.
    Parameter(ParamError),
}

impl fmt::Display for AnalysisError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoMonomers => write!(f, "snapshot has no monomers (N = 0); valid: N >= 1"),
            Self::TooManyMonomers { len, max } => {
                write!(f, "snapshot has {len} monomers; valid: N <= {max}")
            }
            Self::LengthMismatch {
                field,
                len,
                expected,
            } => write!(
                f,
                "snapshot field {field} has length {len}; valid: {expected} (the length of x)"
            ),
            Self::NonFinite {
                field,
                index,
                value,
            } => write!(
                f,
                "snapshot field {field}[{index}] = {value}; valid: a finite number"
            ),
            Self::Parameter(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for AnalysisError {}

impl From<ParamError> for AnalysisError {
    fn from(e: ParamError) -> Self {
        Self::Parameter(e)
    }
}

/// The population observables of one snapshot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observables {
    /// N, the number of monomers.
    pub monomers: usize,
    /// N_agg, the number of aggregates (monomers count as aggregates of mass 1).
    pub aggregates: usize,
    /// n = N_agg/L³.
    pub number_density: f64,
    /// m̄ = N/N_agg.
    pub mean_mass: f64,
    /// d = (N/N_agg)^{1/3} (Eq. 8: mass conservation with compact aggregates).
    pub size: f64,
    /// ⟨q⟩ = (1/N_agg) Σ q_k.
    pub mean_charge: f64,
    /// ⟨δq²⟩ = (1/N_agg) Σ (q_k − ⟨q⟩)².
    pub charge_variance: f64,
    /// Mass of the largest aggregate.
    pub largest_cluster: usize,
    /// Number of percolating aggregates; `None` when geometry was not computed.
    pub percolating_clusters: Option<usize>,
    /// T, ⟨V²⟩, Ma (local flow if requested, else the mean velocity only).
    pub flow: FlowStats,
    /// B = K⟨δq²⟩/(T d) with `flow.temperature`; `None` when T is undefined or zero.
    pub bjerrum: Option<f64>,
    /// ⟨D_f⟩; `None` when not requested.
    pub fractal_dimension: Option<FractalDimension>,
    /// The same population observables over the aggregates that do not percolate; `None` when
    /// geometry was not computed (docs/analysis-percolation.md).
    pub finite: Option<FiniteAggregates>,
}

/// ⟨δq²⟩, d and B over the aggregates that do not span the box: once one cluster percolates
/// it is no longer a particle of the gas the kinetic model describes, and its net charge
/// (weight 1/N_agg in ⟨δq²⟩) dominates B (docs/analysis-percolation.md). Without a
/// percolating aggregate these equal the fields of [`Observables`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FiniteAggregates {
    /// Their number, and the monomers they hold.
    pub aggregates: usize,
    pub monomers: usize,
    /// ⟨δq²⟩ over them (about their own mean charge); 0 when there are none.
    pub charge_variance: f64,
    /// d = (monomers/aggregates)^{1/3} over them; 0 when there are none.
    pub size: f64,
    /// B = K⟨δq²⟩/(T d) with the temperature of [`Observables::flow`] (one percolating
    /// aggregate among N_agg moves T by O(1/N_agg)); `None` when that B is undefined or no
    /// aggregate is finite.
    pub bjerrum: Option<f64>,
}

/// Reusable analysis engine: parameters plus every buffer (cell list, union-find arrays,
/// per-aggregate arrays, flow grid, histogram).
pub struct Analyzer {
    params: AnalysisParams,
    finder: ClusterFinder,
    aggregates: AggregateBuffers,
    flow: FlowGrid,
    histogram: Vec<usize>,
    geometry_valid: bool,
}

impl Analyzer {
    /// A new analyzer; fails on parameters outside their (box-independent) ranges.
    pub fn new(params: AnalysisParams) -> Result<Self, AnalysisError> {
        params.validate()?;
        Ok(Self {
            params,
            finder: ClusterFinder::default(),
            aggregates: AggregateBuffers::default(),
            flow: FlowGrid::default(),
            histogram: Vec::new(),
            geometry_valid: false,
        })
    }

    pub fn params(&self) -> &AnalysisParams {
        &self.params
    }

    /// Analyses one snapshot. On error the per-aggregate views are left empty.
    pub fn analyze(
        &mut self,
        snap: &Snapshot<'_>,
        request: &Request,
    ) -> Result<Observables, AnalysisError> {
        self.aggregates.clear();
        self.finder.labels.clear();
        self.histogram.clear();
        self.geometry_valid = false;
        let n = validate_snapshot(snap)?;
        let l = snap.box_len;
        self.params.validate_for_box(l, request.local_flow)?;
        let geometry = request.needs_geometry();

        let n_agg = self.finder.find(
            &Geometry {
                x: snap.x,
                y: snap.y,
                z: snap.z,
                box_len: l,
                cutoff: self.params.cutoff,
                binding: (self.params.aggregate_rule == AggregateRule::Bound).then_some(Binding {
                    vx: snap.vx,
                    vy: snap.vy,
                    vz: snap.vz,
                    q: snap.q,
                    elastic_strength: self.params.elastic_strength,
                    coulomb_strength: self.params.coulomb_strength,
                }),
            },
            geometry,
        );
        self.aggregates
            .compute_dynamics(&self.finder.labels, n_agg, snap);
        if geometry {
            self.aggregates.compute_geometry(&self.finder, l);
            self.geometry_valid = true;
        }
        let agg = &self.aggregates;

        let largest_cluster = agg.mass.iter().copied().max().unwrap_or(0) as usize;
        if request.size_distribution {
            self.histogram.resize(largest_cluster + 1, 0);
            for &m in &agg.mass {
                self.histogram[m as usize] += 1;
            }
        }

        let nf = n_agg as f64;
        let mean_charge = agg.charge.iter().sum::<f64>() / nf;
        let charge_variance = agg
            .charge
            .iter()
            .map(|q| (q - mean_charge) * (q - mean_charge))
            .sum::<f64>()
            / nf;
        let mean_mass = n as f64 / nf;
        let size = mean_mass.cbrt();

        let cells = if request.local_flow {
            flow::cells_per_edge(l, self.params.flow_cell, MAX_FLOW_CELLS_PER_EDGE)
        } else {
            1
        };
        let flow = self.flow.compute(
            &FlowInput {
                mass: &agg.mass,
                vx: &agg.vx,
                vy: &agg.vy,
                vz: &agg.vz,
                x: &agg.x,
                y: &agg.y,
                z: &agg.z,
                box_len: l,
                monomers: n,
            },
            cells,
        );
        let bjerrum = flow
            .temperature
            .filter(|&t| t > 0.0)
            .map(|t| self.params.coulomb_strength * charge_variance / (t * size));

        let finite = geometry.then(|| {
            let keep = || (0..n_agg).filter(|&k| !agg.percolates[k]);
            let count = keep().count();
            let monomers: usize = keep().map(|k| agg.mass[k] as usize).sum();
            if count == 0 {
                return FiniteAggregates {
                    aggregates: 0,
                    monomers: 0,
                    charge_variance: 0.0,
                    size: 0.0,
                    bjerrum: None,
                };
            }
            let c = count as f64;
            let mean = keep().map(|k| agg.charge[k]).sum::<f64>() / c;
            let charge_variance = keep()
                .map(|k| (agg.charge[k] - mean) * (agg.charge[k] - mean))
                .sum::<f64>()
                / c;
            let size = (monomers as f64 / c).cbrt();
            FiniteAggregates {
                aggregates: count,
                monomers,
                charge_variance,
                size,
                bjerrum: flow
                    .temperature
                    .filter(|&t| t > 0.0)
                    .map(|t| self.params.coulomb_strength * charge_variance / (t * size)),
            }
        });

        let fractal_dimension = request.fractal_dimension.then(|| {
            fractal::fit(
                &agg.mass,
                &agg.rg,
                self.params.min_fit_mass,
                self.params.min_fit_mass_range,
                self.params.fit_method,
            )
        });

        Ok(Observables {
            monomers: n,
            aggregates: n_agg,
            number_density: nf / (l * l * l),
            mean_mass,
            size,
            mean_charge,
            charge_variance,
            largest_cluster,
            percolating_clusters: geometry.then(|| agg.percolates.iter().filter(|&&p| p).count()),
            flow,
            bjerrum,
            fractal_dimension,
            finite,
        })
    }

    /// Per-aggregate data of the last successful analysis (geometry fields empty unless
    /// requested).
    pub fn aggregates(&self) -> Aggregates<'_> {
        self.aggregates.view()
    }

    /// Cluster id of every monomer of the last successful analysis (index into [`Aggregates`]).
    pub fn monomer_cluster(&self) -> &[u32] {
        &self.finder.labels
    }

    /// Size distribution of the last analysis: entry m is the number of aggregates of mass m
    /// (entry 0 is 0). Empty unless requested.
    pub fn size_distribution(&self) -> &[usize] {
        &self.histogram
    }

    /// Unwrapped position of monomer `i` (original index) in its cluster's frame, consistent
    /// across the periodic boundary: positions of one cluster differ by their bond vectors.
    /// `None` unless geometry was computed in the last analysis or `i` is out of range.
    pub fn unwrapped_position(&self, i: usize) -> Option<[f64; 3]> {
        if !self.geometry_valid || i >= self.finder.labels.len() {
            return None;
        }
        let k = self.finder.labels[i] as usize;
        let (a, o) = (self.finder.anchor(k), self.finder.offset(i));
        Some([a[0] + o[0], a[1] + o[1], a[2] + o[2]])
    }
}

/// Checks lengths, finiteness and the box; returns N.
fn validate_snapshot(s: &Snapshot<'_>) -> Result<usize, AnalysisError> {
    Range::positive("box_len").check(s.box_len)?;
    let n = s.x.len();
    let fields: [(&'static str, &[f64]); 7] = [
        ("x", s.x),
        ("y", s.y),
        ("z", s.z),
        ("vx", s.vx),
        ("vy", s.vy),
        ("vz", s.vz),
        ("q", s.q),
    ];
    for (field, v) in fields {
        if v.len() != n {
            return Err(AnalysisError::LengthMismatch {
                field,
                len: v.len(),
                expected: n,
            });
        }
    }
    if n == 0 {
        return Err(AnalysisError::NoMonomers);
    }
    let max = u32::MAX as usize - 1;
    if n > max {
        return Err(AnalysisError::TooManyMonomers { len: n, max });
    }
    for (field, v) in fields {
        if let Some(index) = v.iter().position(|a| !a.is_finite()) {
            return Err(AnalysisError::NonFinite {
                field,
                index,
                value: v[index],
            });
        }
    }
    Ok(n)
}
