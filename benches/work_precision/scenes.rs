//! Scenes of the work-precision benchmark: one right-hand side each, shared by the Rust bench
//! (`work_precision.rs`) and, through the C ABI of `work_precision/ffi.rs`, by SciPy — so every
//! solver integrates the very same compiled f and Jacobian.
//!
//! Adding a scene: one variant in [`Scene`] (it may carry data, e.g. a kinetic model — it must
//! be `Clone`), one arm in `rhs` (and in `exact` where there is a closed form), one entry in
//! [`Scene::new`] and [`Scene::spec`]. All scenes have N = 3 (the kinetic state (n, T, ⟨δq²⟩)
//! has three components).
//!
//! The kinetic scenes integrate exactly what `KineticSim` integrates: [`LogTime`] of
//! [`LogCoordinates`] of a [`KineticRhs`] — z = (ln n, ln T, ⟨δq²⟩) in s = ln(1 + t/t_c) — with
//! KineticSim's tolerances (atol = rtol·[1, 1, DQ2_ATOL_PER_RTOL]); the solvers integrate in s
//! ([`Scene::integration_time`]). Their errors are measured on the physical state
//! (n, T, ⟨δq²⟩) ([`Scene::observe`]) at 100 log-spaced output times 1e-2 … 1e4 (the dynamics
//! span decades). The `KineticRhs` is built once per scene (≈ 0.1 s for the exact-restitution
//! tables); the timed runs only integrate.

#![allow(dead_code)] // each of the two targets that include this module uses a different part

use chargedgas::kinetic::sim::{
    initial_mean_free_time, LogCoordinates, LogTime, DQ2_ATOL_PER_RTOL,
};
use chargedgas::kinetic::{KineticParams, KineticRhs, Variant};
use chargedgas::ode::{OdeSystem, OutOfDomain};

pub const N: usize = 3;

#[derive(Clone, Debug)]
pub enum Scene {
    /// Three viscoelastic Haff laws y_i' = −c_i·y_i^{8/5}, c = (1, 0.1, 0.01): closed form.
    Haff,
    /// Robertson's chemical kinetics (stiff; rates 0.04, 1e4, 3e7).
    Robertson,
    /// Decay chain A → B → C → ∅ with rates 1e2, 1e-2, 1e-4 (time scales 1e-2 … 1e4): closed form.
    Chain,
    /// The kinetic model (paper Eqs. 5–8) in KineticSim's coordinates; see [`KineticScene`].
    Kinetic(Box<KineticScene>),
}

/// One kinetic-model scene: its name and the right-hand side built from its parameters.
#[derive(Clone, Debug)]
pub struct KineticScene {
    pub name: &'static str,
    pub rhs: KineticRhs,
    /// t_c of s = ln(1 + t/t_c), as KineticSim chooses it.
    pub time_scale: f64,
}

impl KineticScene {
    fn system(&self) -> LogTime<'_> {
        LogTime {
            system: LogCoordinates(&self.rhs),
            time_scale: self.time_scale,
        }
    }
}

/// The kinetic scenes of issue 2, in report order.
const KINETIC_SCENES: [&str; 3] = ["kinetic_haff", "table_stiff", "integrals_default"];

/// Parameters of the kinetic scene `name` (one of [`KINETIC_SCENES`]).
pub fn kinetic_params(name: &str) -> KineticParams {
    let defaults = KineticParams::default();
    match name {
        // `table` at B = 0: K = 0 and no charge exchange, so ⟨δq²⟩ stays 0, n = n0 and T follows
        // Haff's closed form (KineticRhs::haff_temperature).
        "kinetic_haff" => KineticParams {
            variant: Variant::Table,
            coulomb_strength: 0.0,
            charge_exchange: 0.0,
            ..defaults
        },
        // `table` with C_Δq = 30: stiff approach to g5's pole at B = 1.
        "table_stiff" => KineticParams {
            variant: Variant::Table,
            charge_exchange: 30.0,
            ..defaults
        },
        "integrals_default" => defaults,
        other => panic!("no kinetic scene {other}"),
    }
}

/// What the benchmark needs to know of a scene besides f.
pub struct SceneSpec {
    pub name: &'static str,
    pub y0: [f64; N],
    pub t_end: f64,
    /// Magnitude below which a component's error does not matter: atol_i = rtol·scale_i, and
    /// the reported error is max over outputs and components of |Δ|/(|y_ref| + scale_i).
    pub scale: [f64; N],
    /// Error floor of the observed state ([`Scene::observe`]): the reported error is max over
    /// outputs and components of |Δ|/(|ref| + error_floor_i).
    pub error_floor: [f64; N],
    /// The tightest rtol of the sweep 1e-3 … (1e-12 unless the scene cannot go that far).
    pub tightest_rtol: f64,
    /// rtol of the reference run (scenes without a closed form; Rodas5P).
    pub reference_rtol: f64,
}

const HAFF_C: [f64; N] = [1.0, 0.1, 0.01];
const CHAIN_K: [f64; N] = [1e2, 1e-2, 1e-4];

impl Scene {
    /// Number of scenes (C ABI indices 0 … count − 1).
    pub fn count() -> usize {
        3 + KINETIC_SCENES.len()
    }

    /// Scene `index` in the order of the report (and of the C ABI's indices); builds only that
    /// scene (a kinetic one costs ≈ 0.1 s).
    pub fn new(index: usize) -> Option<Scene> {
        Some(match index {
            0 => Scene::Haff,
            1 => Scene::Robertson,
            2 => Scene::Chain,
            k => {
                let name = *KINETIC_SCENES.get(k - 3)?;
                let params = kinetic_params(name);
                let rhs = KineticRhs::new(&params).expect("valid scene parameters");
                let time_scale = initial_mean_free_time(&params);
                Scene::Kinetic(Box::new(KineticScene {
                    name,
                    rhs,
                    time_scale,
                }))
            }
        })
    }

    /// Every scene, in the order of the report.
    pub fn all() -> Vec<Scene> {
        (0..Self::count()).filter_map(Self::new).collect()
    }

    pub fn spec(&self) -> SceneSpec {
        match self {
            Scene::Haff => SceneSpec {
                name: "haff",
                y0: [1.0; N],
                t_end: 1e4,
                scale: [1e-10; N],
                error_floor: [1e-10; N],
                tightest_rtol: 1e-12,
                reference_rtol: 1e-14,
            },
            Scene::Robertson => SceneSpec {
                name: "robertson",
                y0: [1.0, 0.0, 0.0],
                t_end: 1e4,
                scale: [1e-8, 1e-14, 1e-8],
                error_floor: [1e-8, 1e-14, 1e-8],
                tightest_rtol: 1e-12,
                reference_rtol: 1e-14,
            },
            Scene::Chain => SceneSpec {
                name: "chain",
                y0: [1.0, 0.0, 0.0],
                t_end: 1e4,
                scale: [1e-10; N],
                error_floor: [1e-10; N],
                tightest_rtol: 1e-12,
                reference_rtol: 1e-14,
            },
            Scene::Kinetic(k) => SceneSpec {
                name: k.name,
                y0: LogCoordinates::to_z(&k.rhs.initial_state()),
                t_end: 1e4,
                // KineticSim's tolerances: atol = rtol·[1, 1, DQ2_ATOL_PER_RTOL] in z.
                scale: [1.0, 1.0, DQ2_ATOL_PER_RTOL],
                // Relative error in n and T; ⟨δq²⟩ relative above the same floor as its atol.
                error_floor: [0.0, 0.0, DQ2_ATOL_PER_RTOL],
                // table_stiff: the rate g5 near its pole carries ~1e-10 relative noise into
                // d⟨δq²⟩/dt (docs/kinetic-integration.md), so below rtol 1e-9 the steps collapse
                // (rtol 1e-10: 44 635 steps instead of 1264 at 1e-9).
                tightest_rtol: if k.name == "table_stiff" { 1e-9 } else { 1e-12 },
                reference_rtol: if k.name == "table_stiff" {
                    1e-10
                } else {
                    1e-13
                },
            },
        }
    }

    /// The observed state of the integrated one: (n, T, ⟨δq²⟩) for the kinetic scenes (which
    /// integrate z = (ln n, ln T, ⟨δq²⟩)), y itself for the others.
    pub fn observe(&self, y: &[f64; N]) -> [f64; N] {
        match self {
            Scene::Kinetic(_) => LogCoordinates::from_z(y),
            _ => *y,
        }
    }

    /// The closed-form solution (observed state), where there is one.
    pub fn exact(&self, t: f64) -> Option<[f64; N]> {
        match self {
            Scene::Kinetic(k) if k.name == "kinetic_haff" => Some([
                k.rhs.initial_number_density(),
                k.rhs.haff_temperature(t)?,
                0.0,
            ]),
            Scene::Kinetic(_) => None,
            Scene::Haff => Some(HAFF_C.map(|c| (1.0 + 0.6 * c * t).powf(-5.0 / 3.0))),
            Scene::Robertson => None,
            Scene::Chain => {
                let [k1, k2, k3] = CHAIN_K;
                let (e1, e2, e3) = ((-k1 * t).exp(), (-k2 * t).exp(), (-k3 * t).exp());
                Some([
                    e1,
                    k1 / (k2 - k1) * (e1 - e2),
                    k1 * k2
                        * (e1 / ((k2 - k1) * (k3 - k1))
                            + e2 / ((k1 - k2) * (k3 - k2))
                            + e3 / ((k1 - k3) * (k2 - k3))),
                ])
            }
        }
    }

    /// 100 output times: t_end/100, 2·t_end/100, …, t_end (equidistant), except for the kinetic
    /// scenes: log-spaced 1e-2 … t_end (their dynamics span decades).
    pub fn output_times(&self) -> Vec<f64> {
        let t_end = self.spec().t_end;
        match self {
            Scene::Kinetic(_) => {
                let t_first: f64 = 1e-2;
                (0..100)
                    .map(|k| t_first * (t_end / t_first).powf(k as f64 / 99.0))
                    .map(|t| t.min(t_end))
                    .collect()
            }
            _ => (1..=100).map(|k| t_end * k as f64 / 100.0).collect(),
        }
    }

    /// The solvers' independent variable at physical time t: s = ln(1 + t/t_c) for the kinetic
    /// scenes (KineticSim's log time), t for the others.
    pub fn integration_time(&self, t: f64) -> f64 {
        match self {
            Scene::Kinetic(k) => k.system().s_of(0.0, t),
            _ => t,
        }
    }

    /// [`Self::output_times`] as values of the independent variable.
    pub fn integration_output_times(&self) -> Vec<f64> {
        self.output_times()
            .into_iter()
            .map(|t| self.integration_time(t))
            .collect()
    }
}

/// A scene with the trait's finite-difference Jacobian (the default, which `Scene` overrides).
struct DefaultJacobian<'a>(&'a Scene);

impl OdeSystem<N> for DefaultJacobian<'_> {
    fn rhs(&self, t: f64, y: &[f64; N]) -> Result<[f64; N], OutOfDomain> {
        self.0.rhs(t, y)
    }
}

impl OdeSystem<N> for Scene {
    fn rhs(&self, t: f64, y: &[f64; N]) -> Result<[f64; N], OutOfDomain> {
        match self {
            Scene::Kinetic(k) => k.system().rhs(t, y),
            Scene::Haff => Ok([0, 1, 2].map(|i| -HAFF_C[i] * y[i].powf(1.6))),
            Scene::Robertson => {
                let a = 0.04 * y[0];
                let b = 1e4 * y[1] * y[2];
                let c = 3e7 * y[1] * y[1];
                Ok([-a + b, a - b - c, c])
            }
            Scene::Chain => {
                let [k1, k2, k3] = CHAIN_K;
                Ok([-k1 * y[0], k1 * y[0] - k2 * y[1], k2 * y[1] - k3 * y[2]])
            }
        }
    }

    // The Jacobian of a kinetic scene is its system's (as KineticSim uses it), the trait's
    // finite-difference default for the others: SciPy gets the same one through the C ABI.
    fn jacobian(&self, t: f64, y: &[f64; N], f0: &[f64; N]) -> Result<[[f64; N]; N], OutOfDomain> {
        match self {
            Scene::Kinetic(k) => k.system().jacobian(t, y, f0),
            _ => DefaultJacobian(self).jacobian(t, y, f0),
        }
    }

    fn time_derivative(
        &self,
        t: f64,
        y: &[f64; N],
        f0: &[f64; N],
    ) -> Result<[f64; N], OutOfDomain> {
        match self {
            // In log time the kinetic system is not autonomous: ∂/∂s (t_c e^s f) = itself.
            Scene::Kinetic(k) => k.system().time_derivative(t, y, f0),
            _ => Ok([0.0; N]), // the other scenes are autonomous
        }
    }
}
