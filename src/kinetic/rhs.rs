//! The right-hand side of Eqs. 5–7 (with Eq. 8 for d) for either variant, as an
//! [`OdeSystem<3>`] on y = [n, T, ⟨δq²⟩] in reduced units (d0 = m0 = v_ref = 1, charge in q_ref,
//! k_e → K). Aggregates of n0/n monomers have mass m = n0/n and diameter d = (n0/n)^{1/3}
//! (Eq. 8, n0 = 6φ/π); B = K⟨δq²⟩/(T d) (Eq. bjerrum).
//!
//! `integrals` (docs/kinetic-n-normalisation.md and siblings): per unit volume the collision
//! moments give ∂(nψ̄)/∂t = ½n²⟨Ω Δ[ψ_i + ψ_j]⟩; per aggregate
//!   dn/dt = −R_n,  R_n = π n² d² √(T/m) A_n
//!   dT/dt = (2/3)(ė_res + ė_agg)/n + T R_n/n,  ė_res = −2π n² d² T √(T/m) D_T,
//!           ė_agg = −π n² d² T √(T/m) A_E
//!   d⟨δq²⟩/dt = (Ṡ_res + Ṡ_agg)/n + ⟨δq²⟩ R_n/n,
//!           Ṡ_res = π n² d² [2C²(2√(T/m))^{1+2η} Q₂/(2+2η) + 2C√⟨δq²⟩(2√(T/m))^{1+η} Q₁/(2+η)],
//!           Ṡ_agg = 2π n² d² √(T/m) ⟨δq²⟩ A_q
//! with the pair averages of [`IntegralRates`]; each of these collision rates is multiplied by the
//! Enskog contact value χ(φ_agg) unless `enskog` is off (docs/kinetic-enskog.md), and by the
//! contact-duration factor 1/(1 + ν_E τ̄_c/2) unless `contact_duration` is off
//! (docs/kinetic-contact-duration.md). With the exact law D_T carries the centrifugal force of
//! oblique impacts unless `oblique_contacts` is off (docs/kinetic-oblique-contacts.md):
//! D_T → D_T²/(D_T + Σ_k ξ_th^{k+1} C_k), ξ_th = (g²/E)^{2/5} at g = 2√(T/m).
//!
//! `table`: Eqs. 5–7 as printed with Table I's prefactors, g4's sign reversed
//! (docs/kinetic-g4-sign.md); g5's pole at B = 1 is the edge of the domain.

use super::drive::Drive;
use super::integrals::IntegralRates;
use super::params::{KineticParams, ParamError, Restitution, Variant};
use super::restitution::{
    delta_per_g15, mean_hertz_duration_coefficient, series_coefficient, RestitutionTable,
    CENTRIFUGAL_TERMS,
};
use super::table::{TableFn, TableShapes};
use super::tables::{ln_or_nan, LazyLogDeltaGrid, LogTable, LogTableSet};
use crate::ode::{OdeSystem, OutOfDomain};

/// 2^{1/5}, for (T/m)^{−1/10} = 2^{1/5}/g^{1/5} (g = 2√(T/m)).
const TWO_TO_THE_FIFTH: f64 = 1.148_698_354_997_035;
use std::borrow::Cow;
use std::f64::consts::PI;
use std::sync::LazyLock;

/// Relative slack on n ≤ n0 for round-off (integrals variant).
const N_ROUNDOFF: f64 = 1e-9;

/// Relative slack on n ≤ n0 of [`KineticRhs::rhs_with_n_slack`] for an importer's own solver
/// (Model Exchange): its difference-quotient Jacobian perturbs n upwards by √ε ≈ 1.5e-8 of n,
/// and with aggregation off n stays at n0, so every Jacobian is taken at that edge. Beyond n0
/// the same formulas continue smoothly (aggregates a little lighter than a monomer); 1e-6 of
/// n0 admits those perturbations and nothing a solution could reach (n only falls).
pub const N_SLACK_FOR_IMPORTERS: f64 = 1e-6;

/// Relative slack on n ≤ ρ once a drive has moved the total monomer density ρ away from n0
/// (docs/kinetic-monomer-density.md): ρ is exact ([`super::MonomerPath`]) while n carries the
/// integrator's error, so n ≈ ρ (no aggregation yet, or aggregation off, under dilution or a
/// source) drifts above ρ by the tolerance. The formulas continue smoothly there; 1e-3 of ρ
/// (aggregates of 0.999 monomers) admits any such drift and no solution (n − ρ never grows:
/// d(n − ρ)/dt = −r(n − ρ) − R_n).
pub const N_SLACK_DRIVEN: f64 = 1e-3;

#[derive(Clone, Debug)]
enum Law {
    /// ε = 1 − C_ε g^{1/5}/d, dissipation from its leading term (C_ε of monomers).
    Series { c_eps: f64 },
    /// Exact viscoelastic ε(δ), δ = D E^{−3/5} g^{1/5}/d.
    Exact {
        delta_per_g15: f64,
        table: RestitutionTable,
        /// E^{−2/5}, the overlap scale ξ = (g²/E)^{2/5} per g^{4/5}, when the oblique-contact
        /// correction is on.
        overlap_per_g45: Option<f64>,
    },
}

/// The restitutive loss with the first-order oblique-contact deficit Δ, resummed as
/// D²/(D + Δ): equal to D − Δ to first order, and it stays in (0, D] whatever Δ ≥ 0 (the
/// centrifugal force never makes a contact lose more; docs/kinetic-oblique-contacts.md).
#[inline]
fn oblique_loss(head_on: f64, deficit: f64) -> f64 {
    if head_on > 0.0 {
        head_on * head_on / (head_on + deficit)
    } else {
        head_on
    }
}

/// Range in B of every table (outside, and at B = 0 for the 1-D ones, the direct quadratures).
const B_LO: f64 = 1e-6;
const B_HI: f64 = 1e6;
/// δ_th panels of the exact-law D_T(B, δ_th): the first holds the default parameters'
/// δ_th ≤ 1.05 (E = 278, D = 27.8, monomers at 2 T0 = 2/3); doubling panels up to 20 (δ_th u^{1/5}
/// stays inside the restitution table's 64 for u² ≤ 60). Each reproduces the direct quadrature to
/// ~3e-14 (docs/kinetic-rhs-tables.md); [20, 40] would only reach 1e-12, so beyond 20 it is direct.
const DT_DELTA_EDGES: [f64; 6] = [0.0, 1.25, 2.5, 5.0, 10.0, 20.0];

/// The charge-exchange averages Q₂, Q₁, which depend on η (only).
#[derive(Clone, Debug)]
struct ExchangeTables {
    q2: LogTable,
    q1: LogTable,
}

impl ExchangeTables {
    fn build(rates: &IntegralRates) -> Self {
        Self {
            q2: LogTable::build(B_LO, B_HI, |b| rates.exchange_quadratic(b)),
            q1: LogTable::build(B_LO, B_HI, |b| rates.exchange_linear(b)),
        }
    }
}

/// A_n, A_E, A_q: no parameter.
#[derive(Debug)]
struct AggregationTables {
    a_n: LogTable,
    a_e: LogTable,
    a_q: LogTable,
}

/// η of the FMU default, whose exchange tables are shared by the whole process.
const DEFAULT_ETA: f64 = 0.8;
/// η panels of the η-universal Q₂(B, η), Q₁(B, η) from which other η get their 1-D tables
/// (both are entire in η: e.g. Q₂ = (2/√π)Γ(2+η)[1 − ⟨(p/(1+p))^{2+η}⟩]); beyond 4 they are
/// built per instance from the direct quadratures.
const ETA_EDGES: [f64; 5] = [0.0, 1.0, 2.0, 3.0, 4.0];

/// Process-wide tables of universal functions (no parameter, or η = [`DEFAULT_ETA`]): each is
/// computed once, on first use, from fixed inputs and never changed afterwards, so it is a lazily
/// evaluated constant, not mutable state: every instance sees the same numbers whichever instance
/// or thread triggered the computation (tests/kinetic_rhs.rs pins this).
static DEFAULT_RATES: LazyLock<IntegralRates> = LazyLock::new(|| IntegralRates::new(DEFAULT_ETA));
static AGGREGATION: LazyLock<AggregationTables> = LazyLock::new(|| {
    let r = &*DEFAULT_RATES;
    AggregationTables {
        a_n: LogTable::build(B_LO, B_HI, |b| r.aggregation_number(b)),
        a_e: LogTable::build(B_LO, B_HI, |b| r.aggregation_energy(b)),
        a_q: LogTable::build(B_LO, B_HI, |b| r.aggregation_charge(b)),
    }
});
static SERIES_DISSIPATION: LazyLock<LogTable> =
    LazyLock::new(|| LogTable::build(B_LO, B_HI, |b| DEFAULT_RATES.dissipation_series(b)));
static DEFAULT_EXCHANGE: LazyLock<ExchangeTables> =
    LazyLock::new(|| ExchangeTables::build(&DEFAULT_RATES));
/// Q₂(B, η), Q₁(B, η): cells computed when the first instance with an η of that panel needs
/// them.
static EXCHANGE_QUADRATIC: LazyLock<LazyLogDeltaGrid> = LazyLock::new(|| {
    LazyLogDeltaGrid::new(B_LO, B_HI, &ETA_EDGES, |b, etas, out| {
        DEFAULT_RATES.exchange_quadratic_many(b, etas, out)
    })
});
static EXCHANGE_LINEAR: LazyLock<LazyLogDeltaGrid> = LazyLock::new(|| {
    LazyLogDeltaGrid::new(B_LO, B_HI, &ETA_EDGES, |b, etas, out| {
        DEFAULT_RATES.exchange_linear_many(b, etas, out)
    })
});
/// D_T(B, δ_th)/δ_th of the exact law: cells computed when an RHS call first needs them.
static EXACT_DISSIPATION: LazyLock<LazyLogDeltaGrid> =
    LazyLock::new(|| LazyLogDeltaGrid::new(B_LO, B_HI, &DT_DELTA_EDGES, exact_dissipation_nodes));

/// D_T(B, δ)/δ at the δ nodes (interior Chebyshev points, never 0). Divided by δ because
/// J(δ) = δĴ(δ): the quotient is as smooth, keeps its relative accuracy as δ_th → 0 and makes
/// an elastic contact (D = 0) lose exactly nothing.
fn exact_dissipation_nodes(b: f64, deltas: &[f64], out: &mut [f64]) {
    // δ_th u^{1/5} ≤ 20 · 60^{1/10} < 32: the restitution panels up to 32 (built on first use).
    let table = RestitutionTable::new(0.0);
    DEFAULT_RATES.dissipation_exact_many(b, deltas, &table, out);
    for (o, d) in out.iter_mut().zip(deltas) {
        *o /= d;
    }
}

/// C_k(B, δ_th)/δ_th of the oblique-contact deficit, one grid per term of the centrifugal
/// series: cells computed when an RHS call with the correction on first needs them.
static CENTRIFUGAL_DEFICIT: [LazyLock<LazyLogDeltaGrid>; CENTRIFUGAL_TERMS] = [
    LazyLock::new(|| centrifugal_grid(centrifugal_nodes::<0>)),
    LazyLock::new(|| centrifugal_grid(centrifugal_nodes::<1>)),
    LazyLock::new(|| centrifugal_grid(centrifugal_nodes::<2>)),
];

/// δ_th panels of the C_k grids: those of D_T and one more, up to [`CENTRIFUGAL_DELTA_MAX`].
const CENTRIFUGAL_DELTA_EDGES: [f64; 7] = [0.0, 1.25, 2.5, 5.0, 10.0, 20.0, 40.0];

/// Beyond δ_th = 40 the oblique-contact deficit is left out: C_0/D_T is 1.6e-7 at δ_th = 20
/// and 1e-11 at 40 (B = 0; times ξ_th < 1; `examples/oblique_first_order`), below any
/// tolerance, and the direct quadrature would cost every right-hand side call ~0.1 ms.
const CENTRIFUGAL_DELTA_MAX: f64 = 40.0;

/// The C_k grids' cells drop coefficients up to 1e-10 of their largest instead of D_T's
/// 1e-14 ([`LazyLogDeltaGrid::with_truncation`]): each keeps about half as many, which is most
/// of an evaluation's cost (`cargo bench --bench kinetic_rhs`: 968 → 775 ns, docs/kinetic-rhs-tables.md). The deficit is a correction (6 % of
/// D_T at the defaults' start), and the right-hand side stays within 1.3e-11 of the direct
/// quadrature (1e-10 asserted, tests/kinetic_rhs.rs; 4e-13 without the correction).
const CENTRIFUGAL_TRUNCATION: f64 = 1e-10;

fn centrifugal_grid(f: fn(f64, &[f64], &mut [f64])) -> LazyLogDeltaGrid {
    LazyLogDeltaGrid::with_truncation(
        B_LO,
        B_HI,
        &CENTRIFUGAL_DELTA_EDGES,
        f,
        CENTRIFUGAL_TRUNCATION,
    )
}

/// C_K(B, δ)/δ at the δ nodes (as [`exact_dissipation_nodes`]).
fn centrifugal_nodes<const K: usize>(b: f64, deltas: &[f64], out: &mut [f64]) {
    let table = RestitutionTable::new(0.0);
    DEFAULT_RATES.centrifugal_deficit_many(b, K, deltas, &table, out);
    for (o, d) in out.iter_mut().zip(deltas) {
        *o /= d;
    }
}

/// Tabulated pair averages (docs/kinetic-rhs-tables.md): 1-D in ln B for B ∈ [B_LO, B_HI],
/// the exact-law dissipation 2-D in (ln B, δ_th); outside, and at B = 0 for the 1-D ones, the
/// direct quadratures of [`IntegralRates`] are used.
#[derive(Clone, Debug)]
struct FastRates {
    /// A_n, A_E, A_q, Q₂, Q₁ (in [`PairAverage`] order), evaluated together at one B.
    averages: LogTableSet<5>,
    s_t: Option<&'static LogTable>,
    d_t: Option<&'static LazyLogDeltaGrid>,
    /// The C_k grids when the oblique-contact correction is on.
    centrifugal: Option<[&'static LazyLogDeltaGrid; CENTRIFUGAL_TERMS]>,
}

/// The lanes of [`FastRates::averages`].
#[derive(Clone, Copy)]
enum PairAverage {
    AggregationNumber,
    AggregationEnergy,
    AggregationCharge,
    ExchangeQuadratic,
    ExchangeLinear,
}

impl FastRates {
    fn build(rates: &IntegralRates, law: &Law) -> Self {
        let (s_t, d_t) = match law {
            Law::Series { .. } => (Some(&*SERIES_DISSIPATION), None),
            Law::Exact { .. } => (None, Some(&*EXACT_DISSIPATION)),
        };
        let centrifugal = matches!(
            law,
            Law::Exact {
                overlap_per_g45: Some(_),
                ..
            }
        )
        .then(|| CENTRIFUGAL_DEFICIT.each_ref().map(|g| &**g));
        // Exact comparison on purpose: only η = 0.8 itself shares the default tables; other η
        // in [0, 4] slice the η-universal grids, larger η tabulate their own quadratures.
        let eta = rates.eta();
        let exchange = if eta == DEFAULT_ETA {
            Cow::Borrowed(&*DEFAULT_EXCHANGE)
        } else if let (Some(q2), Some(q1)) =
            (EXCHANGE_QUADRATIC.slice(eta), EXCHANGE_LINEAR.slice(eta))
        {
            Cow::Owned(ExchangeTables { q2, q1 })
        } else {
            Cow::Owned(ExchangeTables::build(rates))
        };
        let a = &*AGGREGATION;
        let averages = LogTableSet::new([&a.a_n, &a.a_e, &a.a_q, &exchange.q2, &exchange.q1])
            .expect("every 1-D rate table spans [B_LO, B_HI]");
        Self {
            averages,
            s_t,
            d_t,
            centrifugal,
        }
    }
}

#[derive(Clone, Debug)]
enum Model {
    Integrals {
        rates: Box<IntegralRates>,
        law: Law,
        fast: Box<FastRates>,
    },
    Table {
        shapes: Box<TableShapes>,
        c_eps: f64,
        g4_sign: f64,
    },
}

/// Eqs. 5–8 of the chosen variant, with everything that depends on the parameters precomputed.
#[derive(Clone, Debug)]
pub struct KineticRhs {
    params: KineticParams,
    n0: f64,
    /// Enskog contact value χ(φ_agg) on every collision rate of `integrals` (1 when off, and
    /// for `table`).
    chi: f64,
    /// c of the mean contact duration τ̄_c = c d (T/m)^{−1/10} when the contact-duration factor
    /// is on (docs/kinetic-contact-duration.md), `None` when off.
    contact_duration: Option<f64>,
    model: Model,
    /// The external drive (zero unless set; docs/coupling.md).
    drive: Drive,
}

/// The collision terms of Eqs. 5–7 per volume and reduced time at one state (integrals
/// variant; the table variant fills what Table I defines).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Terms {
    /// Aggregation rate R_n = −dn/dt of the collisions.
    r_n: f64,
    /// Restitutive and aggregation energy changes ė_res, ė_agg (≤ 0).
    e_res: f64,
    e_agg: f64,
    /// Charge-variance production Ṡ_res, Ṡ_agg.
    s_res: f64,
    s_agg: f64,
}

/// Rates per volume and reduced time a process model needs as sink/source terms
/// (docs/coupling.md), reduced: per d0³ per t_ref, energy in m0 v_ref².
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeRates {
    /// Aggregation rate of the collisions, R_n = −(dn/dt) without the drive's terms.
    pub aggregation: f64,
    /// Pair collisions (restitutive and aggregating) per volume and time.
    pub collisions: f64,
    /// Kinetic energy dissipated per volume and time, −(ė_res + ė_agg) ≥ 0.
    pub dissipation: f64,
}

impl KineticRhs {
    /// Validates `params` and precomputes C_ε or the ε(g) table from E and D.
    pub fn new(params: &KineticParams) -> Result<Self, ParamError> {
        Self::build(params, 1.0)
    }

    /// The `table` variant with g4 exactly as printed (negative): only to demonstrate the
    /// paper's defect (docs/kinetic-g4-sign.md); it drives ⟨δq²⟩ below zero from a neutral start.
    pub fn new_literal_table(params: &KineticParams) -> Result<Self, ParamError> {
        let p = KineticParams {
            variant: Variant::Table,
            ..*params
        };
        Self::build(&p, -1.0)
    }

    fn build(params: &KineticParams, g4_sign: f64) -> Result<Self, ParamError> {
        params.validate()?;
        let (e, d) = (params.elastic_strength, params.dissipative_strength);
        let model = match params.variant {
            Variant::Table => Model::Table {
                shapes: Box::new(TableShapes::new()),
                c_eps: series_coefficient(e, d),
                g4_sign,
            },
            Variant::Integrals => {
                let law = match params.effective_restitution() {
                    Restitution::Series => Law::Series {
                        c_eps: series_coefficient(e, d),
                    },
                    _ => Law::Exact {
                        delta_per_g15: delta_per_g15(e, d),
                        // Universal panels, each computed on first use in the process.
                        table: RestitutionTable::new(0.0),
                        overlap_per_g45: params.effective_oblique_contacts().then(|| e.powf(-0.4)),
                    },
                };
                let rates = IntegralRates::new(params.charge_exchange_exponent);
                let fast = Box::new(FastRates::build(&rates, &law));
                Model::Integrals {
                    rates: Box::new(rates),
                    law,
                    fast,
                }
            }
        };
        Ok(Self {
            params: *params,
            n0: params.initial_number_density(),
            chi: params.enskog_factor(),
            contact_duration: params
                .effective_contact_duration()
                .then(|| mean_hertz_duration_coefficient(e)),
            model,
            drive: Drive::default(),
        })
    }

    /// Replaces the external drive (validated; the rates hold until the next call).
    pub fn set_drive(&mut self, drive: Drive) -> Result<(), ParamError> {
        drive.validate_kinetic()?;
        self.drive = drive;
        Ok(())
    }

    /// The external drive.
    pub fn drive(&self) -> &Drive {
        &self.drive
    }

    /// χ at the total monomer density ρ: the aggregates fill φ_agg = π ρ/6 (n d³ = ρ); exactly
    /// the run's constant χ(φ) at ρ = n0.
    fn chi_at(&self, rho: f64) -> f64 {
        if rho == self.n0 || !self.params.effective_enskog() {
            self.chi
        } else {
            super::params::carnahan_starling_contact(PI * rho / 6.0)
        }
    }

    pub fn params(&self) -> &KineticParams {
        &self.params
    }

    /// The contact-duration factor 1/(1 + ν_E τ̄_c/2) on every collision rate at number density
    /// n, temperature T and aggregate mass m (diameter d = m^{1/3}), with the contact value χ
    /// (docs/kinetic-contact-duration.md): ν_E = 4nχd²√(πT/m) is the collision frequency of an
    /// aggregate (Eq. 5's kernel per aggregate), τ̄_c = c d (T/m)^{−1/10} the Hertz contact
    /// duration of two aggregates averaged over Maxwellian impacts. 1 when the factor is off.
    pub fn contact_duration_factor(&self, n: f64, t: f64, m: f64, chi: f64) -> f64 {
        let vth = (t / m).sqrt();
        self.contact_duration_factor_at(n, m.cbrt(), vth, (0.2 * (2.0 * vth).ln()).exp(), chi)
    }

    /// [`Self::contact_duration_factor`] from the pieces the rate equations have at hand: the
    /// diameter d, √(T/m) and g^{1/5} with g = 2√(T/m), so that (T/m)^{−1/10} = 2^{1/5}/g^{1/5}
    /// costs no further power.
    fn contact_duration_factor_at(&self, n: f64, d: f64, vth: f64, g_fifth: f64, chi: f64) -> f64 {
        match self.contact_duration {
            Some(c) => {
                let nu_e = 4.0 * n * chi * d * d * PI.sqrt() * vth;
                let tau = c * d * TWO_TO_THE_FIFTH / g_fifth;
                1.0 / (1.0 + 0.5 * nu_e * tau)
            }
            None => 1.0,
        }
    }

    /// The factor χ(φ_agg) on the collision rates (1 without the Enskog correction).
    pub fn enskog_factor(&self) -> f64 {
        self.chi
    }

    /// Filling fraction of the aggregates φ_agg = n π d³/6 (spheres of the Eq. 8 diameter; equal
    /// to φ at every n, since n d³ = n0).
    pub fn aggregate_filling_fraction(&self, n: f64) -> f64 {
        n * PI * self.diameter(n).powi(3) / 6.0
    }

    /// n0 = 6φ/π.
    pub fn initial_number_density(&self) -> f64 {
        self.n0
    }

    /// [n0, T0, 0]: monomers, Maxwellian, neutral.
    pub fn initial_state(&self) -> [f64; 3] {
        [self.n0, self.params.initial_temperature, 0.0]
    }

    /// Aggregate mass m = n0/n in monomer masses (Eq. 8, mass conservation); 1 without
    /// aggregation.
    pub fn aggregate_mass(&self, n: f64) -> f64 {
        self.aggregate_mass_at(n, self.n0)
    }

    /// Aggregate mass m = ρ/n at the total monomer density ρ (Eq. 8 with ρ for n0:
    /// docs/kinetic-monomer-density.md); 1 without aggregation.
    pub fn aggregate_mass_at(&self, n: f64, rho: f64) -> f64 {
        if self.params.aggregation {
            rho / n
        } else {
            1.0
        }
    }

    /// Aggregate diameter d = (n0/n)^{1/3} in d0 (Eq. 8); 1 without aggregation.
    pub fn diameter(&self, n: f64) -> f64 {
        self.aggregate_mass(n).cbrt()
    }

    /// Aggregate diameter d = (ρ/n)^{1/3} at the total monomer density ρ.
    pub fn diameter_at(&self, n: f64, rho: f64) -> f64 {
        self.aggregate_mass_at(n, rho).cbrt()
    }

    /// Bjerrum number B = K⟨δq²⟩/(T d).
    pub fn bjerrum(&self, y: &[f64; 3]) -> f64 {
        self.bjerrum_at(y, self.n0)
    }

    /// Bjerrum number at the total monomer density ρ.
    pub fn bjerrum_at(&self, y: &[f64; 3], rho: f64) -> f64 {
        self.params.coulomb_strength * y[2] / (y[1] * self.diameter_at(y[0], rho))
    }

    /// C^T_res of Table I for aggregates of mass m and diameter d (monomer C_ε).
    fn table_c_t_res(c_eps: f64, m: f64, d: f64) -> f64 {
        Self::table_c_t_res_monomers(c_eps) * d * d * m / m.powf(1.6)
    }

    /// C^T_res of Table I for monomers (m = d = 1).
    fn table_c_t_res_monomers(c_eps: f64) -> f64 {
        80.0 * 0.2f64.exp2() * c_eps / (21.0 * PI.sqrt())
    }

    /// Haff's law for the `table` variant at B = 0 (K = 0 or C_Δq = 0):
    /// T(t) = [T0^{−3/5} + (π/5) C^T_res n0² t]^{−5/3}, from (3/2)dT/dt = −n0² T^{8/5} g2(0),
    /// g2(0) = (π/2) C^T_res. `None` for the `integrals` variant.
    pub fn haff_temperature(&self, t: f64) -> Option<f64> {
        match &self.model {
            Model::Table { c_eps, .. } => {
                let c = Self::table_c_t_res(*c_eps, 1.0, 1.0);
                let t0 = self.params.initial_temperature;
                Some((t0.powf(-0.6) + PI / 5.0 * c * self.n0 * self.n0 * t).powf(-5.0 / 3.0))
            }
            Model::Integrals { .. } => None,
        }
    }

    fn check_state(&self, y: &[f64; 3]) -> Result<(), OutOfDomain> {
        self.check_state_with(y, self.n0, N_ROUNDOFF)
    }

    fn check_state_with(&self, y: &[f64; 3], rho: f64, n_slack: f64) -> Result<(), OutOfDomain> {
        let [n, t, s] = *y;
        let bad = |why: &str| {
            Err(OutOfDomain {
                reason: format!("state [n, T, dq2] = [{n:e}, {t:e}, {s:e}]: {why}"),
            })
        };
        if !(n.is_finite() && t.is_finite() && s.is_finite()) {
            return bad("not finite");
        }
        if !(rho.is_finite() && rho > 0.0) {
            return Err(OutOfDomain {
                reason: format!("monomer density {rho:e} is not finite and > 0"),
            });
        }
        if n <= 0.0 {
            return bad("n <= 0");
        }
        // The printed g1 is negative for B < 0.978, so the table variant's n may exceed n0
        // (docs/kinetic-g1-g3-sign.md); the integrals variant never increases n.
        if matches!(self.model, Model::Integrals { .. }) && n > rho * (1.0 + n_slack) {
            return bad("n > the monomer density (aggregates lighter than a monomer)");
        }
        if t <= 0.0 {
            return bad("T <= 0");
        }
        if s < 0.0 {
            return bad("dq2 < 0");
        }
        Ok(())
    }

    fn rhs_integrals(
        &self,
        rates: &IntegralRates,
        law: &Law,
        fast: Option<&FastRates>,
        y: &[f64; 3],
        rho: f64,
    ) -> [f64; 3] {
        let [n, t, s] = *y;
        let Terms {
            r_n,
            e_res,
            e_agg,
            s_res,
            s_agg,
        } = self.terms_integrals(rates, law, fast, y, rho);
        let src = self.drive.source_terms(y);
        [
            -r_n + src[0],
            (2.0 / 3.0) * (e_res + e_agg) / n + t * r_n / n + src[1],
            (s_res + s_agg) / n + s * r_n / n + src[2],
        ]
    }

    /// The collision terms of the integrals variant at y and total monomer density ρ.
    fn terms_integrals(
        &self,
        rates: &IntegralRates,
        law: &Law,
        fast: Option<&FastRates>,
        y: &[f64; 3],
        rho: f64,
    ) -> Terms {
        let p = &self.params;
        let [n, t, s] = *y;
        let aggregation = p.aggregation;
        let m = self.aggregate_mass_at(n, rho);
        let d = m.cbrt();
        let b = p.coulomb_strength * s / (t * d);
        let ln_b = ln_or_nan(b);
        let averages = fast.map_or([None; 5], |f| f.averages.eval_ln(ln_b));
        let average = |which: PairAverage, direct: &dyn Fn(f64) -> f64| {
            averages[which as usize].unwrap_or_else(|| direct(b))
        };
        let vth = (t / m).sqrt();
        let n2d2 = n * n * d * d;
        // Every term below is a collision rate (pairs meeting at contact per volume and time,
        // ∝ n²d²: R_n, ė_res, ė_agg, Ṡ_res, Ṡ_agg; the +T R_n/n, +S R_n/n terms inherit R_n):
        // in a dense gas each carries the Enskog contact value χ(φ_agg) (docs/kinetic-enskog.md),
        // with soft contacts the contact-duration factor (docs/kinetic-contact-duration.md).
        // Powers of the thermal relative speed g = 2√(T/m) from one logarithm.
        let g = 2.0 * vth;
        let ln_g = g.ln();
        let g_fifth = (0.2 * ln_g).exp();
        let chi = self.chi_at(rho);
        let contact = chi * PI * n2d2 * self.contact_duration_factor_at(n, d, vth, g_fifth, chi);
        let collision = contact * vth;
        // Restitutive energy loss per volume.
        let d_t = match law {
            Law::Series { c_eps } => {
                let s_t = fast
                    .and_then(|f| f.s_t)
                    .and_then(|t| t.eval_ln(ln_b))
                    .unwrap_or_else(|| rates.dissipation_series(b));
                10.0 / 21.0 * c_eps / d * g_fifth * s_t
            }
            Law::Exact {
                delta_per_g15,
                table,
                overlap_per_g45,
            } => {
                let delta_th = delta_per_g15 * g_fifth / d;
                let head_on = fast
                    .and_then(|f| f.d_t)
                    .and_then(|t| t.eval(b, ln_b, delta_th))
                    .map(|per_delta| delta_th * per_delta)
                    .unwrap_or_else(|| rates.dissipation_exact(b, delta_th, table));
                match overlap_per_g45 {
                    Some(per_g45) if delta_th > 0.0 && delta_th <= CENTRIFUGAL_DELTA_MAX => {
                        // ξ_th = (g²/E)^{2/5}: the overlap scale over the diameter is the same
                        // for compact aggregates at the same speed (docs/kinetic-oblique-contacts.md).
                        let g45 = g_fifth * g_fifth * g_fifth * g_fifth;
                        let xi = per_g45 * g45;
                        let tabulated = fast.and_then(|f| f.centrifugal).and_then(|grids| {
                            let per_delta = grids.map(|g| g.eval(b, ln_b, delta_th));
                            per_delta
                                .iter()
                                .all(Option::is_some)
                                .then(|| per_delta.map(|c| delta_th * c.unwrap_or(0.0)))
                        });
                        let terms = tabulated
                            .unwrap_or_else(|| rates.centrifugal_deficit(b, delta_th, table));
                        let deficit = terms.iter().rev().fold(0.0, |acc, c| (acc + c) * xi);
                        oblique_loss(head_on, deficit)
                    }
                    _ => head_on,
                }
            }
        };
        let e_res = -2.0 * collision * t * d_t;
        // Charge exchange per volume.
        let (c, eta) = (p.charge_exchange, p.charge_exchange_exponent);
        let s_res = if c > 0.0 {
            let g_eta = (eta * ln_g).exp();
            let quad = 2.0
                * c
                * c
                * (g * g_eta * g_eta)
                * average(PairAverage::ExchangeQuadratic, &|b| {
                    rates.exchange_quadratic(b)
                })
                / (2.0 + 2.0 * eta);
            let lin = if s > 0.0 {
                2.0 * c
                    * s.sqrt()
                    * (g * g_eta)
                    * average(PairAverage::ExchangeLinear, &|b| rates.exchange_linear(b))
                    / (2.0 + eta)
            } else {
                0.0
            };
            contact * (quad + lin)
        } else {
            0.0
        };
        let (r_n, e_agg, s_agg) = if aggregation && b > 0.0 {
            (
                collision
                    * average(PairAverage::AggregationNumber, &|b| {
                        rates.aggregation_number(b)
                    }),
                -collision
                    * t
                    * average(PairAverage::AggregationEnergy, &|b| {
                        rates.aggregation_energy(b)
                    }),
                2.0 * collision
                    * s
                    * average(PairAverage::AggregationCharge, &|b| {
                        rates.aggregation_charge(b)
                    }),
            )
        } else {
            (0.0, 0.0, 0.0)
        };
        Terms {
            r_n,
            e_res,
            e_agg,
            s_res,
            s_agg,
        }
    }

    fn rhs_table(
        &self,
        shapes: &TableShapes,
        c_eps: f64,
        g4_sign: f64,
        y: &[f64; 3],
        rho: f64,
    ) -> Result<([f64; 3], Terms), OutOfDomain> {
        let p = &self.params;
        let [n, t, s] = *y;
        let m = self.aggregate_mass_at(n, rho);
        // d = m^{1/3} (Eq. 8) from ln m, which the powers below need anyway (cheaper than cbrt).
        let (ln_t, ln_m) = (t.ln(), m.ln());
        let d = (ln_m / 3.0).exp();
        let b = p.coulomb_strength * s / (t * d);
        let all = shapes.printed_all(b);
        let g = |f: TableFn| {
            all[f as usize].ok_or_else(|| OutOfDomain {
                reason: format!("B = {b:e}: {f:?} of Table I is undefined (pole at B = 1)"),
            })
        };
        let (c, eta) = (p.charge_exchange, p.charge_exchange_exponent);
        let sm = (PI * m).sqrt();
        let n2 = n * n;
        // C^T_res T^{8/5} = C^T_res(monomers) d² m^{−3/5} T^{8/5} (table_c_t_res) and
        // C^q_res T^{η+1/2} = 1.4080 d² C² (2 + η) (4T/m)^{η+1/2}/π, each power from the logarithms.
        let c_t_res_t =
            Self::table_c_t_res_monomers(c_eps) * d * d * (1.6 * ln_t - 0.6 * ln_m).exp();
        let c_q_res_t = 1.4080 * d * d * c * c * (2.0 + eta) / PI
            * ((eta + 0.5) * (std::f64::consts::LN_2 * 2.0 + ln_t - ln_m)).exp();
        let sqrt_t = t.sqrt();
        let mut dn = 0.0;
        let restitutive_heat = -n2 * c_t_res_t * g(TableFn::G2)?;
        let mut heat = restitutive_heat;
        let mut dq = n2 * c_q_res_t * g4_sign * -g(TableFn::G4)?;
        if p.aggregation {
            let (c_n, c_t_agg, c_q_agg) =
                (d * d / (2.0 * sm), d * d / (8.0 * sm), 4.0 * d * d / sm);
            dn = -n2 * sqrt_t * c_n * g(TableFn::G1)?;
            heat += n2 * t * sqrt_t * c_t_agg * g(TableFn::G3)?;
            dq -= n2 * s * sqrt_t * c_q_agg * g(TableFn::G5)?;
        }
        // Table I's temperature equation is per aggregate, (3/2) dT/dt = heat: its restitutive
        // part is n·(3/2)·(its term) per volume; the aggregation terms of g1, g3 are not split
        // into a loss and a renormalisation, so only restitution counts as dissipation.
        let terms = Terms {
            r_n: -dn,
            e_res: n * restitutive_heat,
            ..Terms::default()
        };
        let src = self.drive.source_terms(y);
        Ok(([dn + src[0], heat / 1.5 + src[1], dq + src[2]], terms))
    }
}

impl KineticRhs {
    /// The right-hand side with every pair average from its direct quadrature instead of the
    /// interpolation tables (slow; for checking the tables). Same as `rhs` for `table`.
    pub fn rhs_direct(&self, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        match &self.model {
            Model::Integrals { rates, law, .. } => {
                self.check_state(y)?;
                Ok(self.rhs_integrals(rates, law, None, y, self.n0))
            }
            Model::Table { .. } => self.rhs(0.0, y),
        }
    }
}

impl KineticRhs {
    /// [`OdeSystem::rhs`] with n ≤ n0·(1 + `n_slack`) instead of the round-off slack 1e-9
    /// (the integrals variant; the table variant has no such bound): for an importer's solver,
    /// [`N_SLACK_FOR_IMPORTERS`]. Identical values wherever `rhs` is defined.
    pub fn rhs_with_n_slack(&self, y: &[f64; 3], n_slack: f64) -> Result<[f64; 3], OutOfDomain> {
        self.rhs_driven_with_slack(y, self.n0, n_slack)
    }

    /// Eqs. 5–7 with the drive's source terms at y and the total monomer density ρ (Eq. 8 with
    /// m = ρ/n), n ≤ ρ·(1 + `n_slack`) in the integrals variant.
    pub fn rhs_driven_with_slack(
        &self,
        y: &[f64; 3],
        rho: f64,
        n_slack: f64,
    ) -> Result<[f64; 3], OutOfDomain> {
        self.check_state_with(y, rho, n_slack)?;
        self.rhs_unchecked(y, rho)
    }

    /// [`Self::rhs_driven_with_slack`] with the slack of the integrator: round-off at ρ = n0
    /// under a drive that keeps it, [`N_SLACK_DRIVEN`] otherwise.
    pub fn rhs_driven(&self, y: &[f64; 3], rho: f64) -> Result<[f64; 3], OutOfDomain> {
        self.rhs_driven_with_slack(y, rho, self.n_slack(rho))
    }

    /// The slack on n ≤ ρ of the integrator at ρ (see [`N_SLACK_DRIVEN`]).
    pub fn n_slack(&self, rho: f64) -> f64 {
        if rho == self.n0 && self.drive.keeps_monomer_density() {
            N_ROUNDOFF
        } else {
            N_SLACK_DRIVEN
        }
    }

    /// The rates per volume of the collisions at y and ρ (docs/coupling.md): R_n and the
    /// dissipation −(ė_res + ė_agg) of the variant (the table variant: its restitutive loss
    /// only), and the collision count π χ n² d² √(T/m) (E[u(1 − a/u²) 1_res] + A_n) of the
    /// integrals kinematics (Table I has no collision count; its own R_n replaces A_n).
    pub fn volume_rates(&self, y: &[f64; 3], rho: f64) -> Result<VolumeRates, OutOfDomain> {
        self.check_state_with(y, rho, N_SLACK_FOR_IMPORTERS.max(self.n_slack(rho)))?;
        let terms = match &self.model {
            Model::Integrals { rates, law, fast } => {
                self.terms_integrals(rates, law, Some(fast), y, rho)
            }
            Model::Table {
                shapes,
                c_eps,
                g4_sign,
            } => self.rhs_table(shapes, *c_eps, *g4_sign, y, rho)?.1,
        };
        let [n, t, s] = *y;
        let m = self.aggregate_mass_at(n, rho);
        let d = m.cbrt();
        let b = self.params.coulomb_strength * s / (t * d);
        let chi = self.chi_at(rho);
        let restitutive = chi
            * self.contact_duration_factor(n, t, m, chi)
            * PI
            * n
            * n
            * d
            * d
            * (t / m).sqrt()
            * DEFAULT_RATES.collision_number(b);
        let out = VolumeRates {
            aggregation: terms.r_n,
            collisions: restitutive + terms.r_n,
            dissipation: -(terms.e_res + terms.e_agg),
        };
        if [out.aggregation, out.collisions, out.dissipation]
            .iter()
            .all(|v| v.is_finite())
        {
            Ok(out)
        } else {
            Err(OutOfDomain {
                reason: format!("non-finite rates per volume {out:?} at state {y:?}"),
            })
        }
    }

    fn rhs_unchecked(&self, y: &[f64; 3], rho: f64) -> Result<[f64; 3], OutOfDomain> {
        let f = match &self.model {
            Model::Integrals { rates, law, fast } => {
                self.rhs_integrals(rates, law, Some(fast), y, rho)
            }
            Model::Table {
                shapes,
                c_eps,
                g4_sign,
            } => self.rhs_table(shapes, *c_eps, *g4_sign, y, rho)?.0,
        };
        if f.iter().all(|v| v.is_finite()) {
            Ok(f)
        } else {
            Err(OutOfDomain {
                reason: format!("non-finite rate {f:?} at state {y:?}"),
            })
        }
    }
}

/// Eqs. 5–7 at the constant monomer density n0 (with the drive's heating and relaxation if
/// one is set; a drive that changes the monomer density is integrated by
/// [`super::KineticSim`], which follows ρ(t)).
impl OdeSystem<3> for KineticRhs {
    fn rhs(&self, _t: f64, y: &[f64; 3]) -> Result<[f64; 3], OutOfDomain> {
        self.check_state(y)?;
        self.rhs_unchecked(y, self.n0)
    }
}
