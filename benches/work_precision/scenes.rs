//! Scenes of the work-precision benchmark: one right-hand side each, shared by the Rust bench
//! (`work_precision.rs`) and, through the C ABI of `work_precision/ffi.rs`, by SciPy — so every
//! solver integrates the very same compiled f and Jacobian.
//!
//! Adding a scene: one variant in [`Scene`] (it may carry data, e.g. a kinetic model — it must
//! be `Clone`), one arm in `rhs` (and in `exact` where there is a closed form), one entry in
//! [`Scene::all`] and [`Scene::spec`]. All scenes have N = 3 (the kinetic state (n, T, ⟨δq²⟩)
//! has three components).

#![allow(dead_code)] // each of the two targets that include this module uses a different part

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
}

/// What the benchmark needs to know of a scene besides f.
pub struct SceneSpec {
    pub name: &'static str,
    pub y0: [f64; N],
    pub t_end: f64,
    /// Magnitude below which a component's error does not matter: atol_i = rtol·scale_i, and
    /// the reported error is max over outputs and components of |Δ|/(|y_ref| + scale_i).
    pub scale: [f64; N],
}

const HAFF_C: [f64; N] = [1.0, 0.1, 0.01];
const CHAIN_K: [f64; N] = [1e2, 1e-2, 1e-4];

impl Scene {
    /// Every scene, in the order of the report (and of the C ABI's indices).
    pub fn all() -> Vec<Scene> {
        vec![Scene::Haff, Scene::Robertson, Scene::Chain]
    }

    pub fn spec(&self) -> SceneSpec {
        match self {
            Scene::Haff => SceneSpec {
                name: "haff",
                y0: [1.0; N],
                t_end: 1e4,
                scale: [1e-10; N],
            },
            Scene::Robertson => SceneSpec {
                name: "robertson",
                y0: [1.0, 0.0, 0.0],
                t_end: 1e4,
                scale: [1e-8, 1e-14, 1e-8],
            },
            Scene::Chain => SceneSpec {
                name: "chain",
                y0: [1.0, 0.0, 0.0],
                t_end: 1e4,
                scale: [1e-10; N],
            },
        }
    }

    /// The closed-form solution, where there is one.
    pub fn exact(&self, t: f64) -> Option<[f64; N]> {
        match self {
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

    /// The 100 output times t_end/100, 2·t_end/100, …, t_end.
    pub fn output_times(&self) -> Vec<f64> {
        let t_end = self.spec().t_end;
        (1..=100).map(|k| t_end * k as f64 / 100.0).collect()
    }
}

impl OdeSystem<N> for Scene {
    fn rhs(&self, _t: f64, y: &[f64; N]) -> Result<[f64; N], OutOfDomain> {
        match self {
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

    // The Jacobian is the trait's finite-difference default for every scene (as the kinetic
    // model will use): SciPy gets the same one through the C ABI.

    fn time_derivative(
        &self,
        _t: f64,
        _y: &[f64; N],
        _f0: &[f64; N],
    ) -> Result<[f64; N], OutOfDomain> {
        Ok([0.0; N]) // all scenes are autonomous
    }
}
