//! Per-aggregate properties from the cluster labels: mass (monomer count), charge, centre-of-mass
//! velocity, and — when geometry is requested — centre-of-mass position and radius of gyration
//! R_g = [(1/m) Σ (r_i − r_mean)²]^{1/2} (paper, fractal section) of the unwrapped cluster.

use super::clusters::ClusterFinder;
use super::Snapshot;
use crate::geometry::wrap;

/// Structure-of-arrays per-aggregate data, indexed by cluster id (ids number clusters in order of
/// their smallest monomer index). Monomer mass is 1, so masses are monomer counts.
#[derive(Clone, Copy, Debug)]
pub struct Aggregates<'a> {
    /// m_k, the number of monomers of aggregate k.
    pub mass: &'a [u32],
    /// q_k, the sum of its monomers' charges.
    pub charge: &'a [f64],
    /// Centre-of-mass velocity v_k.
    pub vx: &'a [f64],
    pub vy: &'a [f64],
    pub vz: &'a [f64],
    /// Centre-of-mass position, wrapped into [0, L). Empty unless geometry was requested.
    /// For a percolating aggregate it is that of one arbitrary unwrapping (see `percolates`).
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    /// Radius of gyration; NaN for a percolating aggregate. Empty unless geometry was requested.
    pub radius_of_gyration: &'a [f64],
    /// Whether the aggregate contains a loop of bonds winding around the periodic box (it spans
    /// the box and is infinite under periodic boundaries). Empty unless geometry was requested.
    pub percolates: &'a [bool],
}

impl Aggregates<'_> {
    /// Number of aggregates N_agg.
    pub fn len(&self) -> usize {
        self.mass.len()
    }
    pub fn is_empty(&self) -> bool {
        self.mass.is_empty()
    }
    /// R_g of aggregate k, `None` when it percolates or geometry was not requested.
    pub fn radius_of_gyration(&self, k: usize) -> Option<f64> {
        self.radius_of_gyration
            .get(k)
            .copied()
            .filter(|r| r.is_finite())
    }
}

/// Owned buffers behind [`Aggregates`], reused between analyses.
#[derive(Default)]
pub(crate) struct AggregateBuffers {
    pub mass: Vec<u32>,
    pub charge: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub vz: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub rg: Vec<f64>,
    pub percolates: Vec<bool>,
}

fn refill<T: Clone>(v: &mut Vec<T>, n: usize, value: T) {
    v.clear();
    v.resize(n, value);
}

impl AggregateBuffers {
    pub(crate) fn clear(&mut self) {
        for v in [
            &mut self.charge,
            &mut self.vx,
            &mut self.vy,
            &mut self.vz,
            &mut self.x,
            &mut self.y,
            &mut self.z,
            &mut self.rg,
        ] {
            v.clear();
        }
        self.mass.clear();
        self.percolates.clear();
    }

    pub(crate) fn view(&self) -> Aggregates<'_> {
        Aggregates {
            mass: &self.mass,
            charge: &self.charge,
            vx: &self.vx,
            vy: &self.vy,
            vz: &self.vz,
            x: &self.x,
            y: &self.y,
            z: &self.z,
            radius_of_gyration: &self.rg,
            percolates: &self.percolates,
        }
    }

    /// Mass, charge and centre-of-mass velocity of every cluster (sums in monomer order, so the
    /// result is reproducible).
    pub(crate) fn compute_dynamics(&mut self, labels: &[u32], n_clusters: usize, s: &Snapshot<'_>) {
        refill(&mut self.mass, n_clusters, 0);
        refill(&mut self.charge, n_clusters, 0.0);
        refill(&mut self.vx, n_clusters, 0.0);
        refill(&mut self.vy, n_clusters, 0.0);
        refill(&mut self.vz, n_clusters, 0.0);
        for (i, &k) in labels.iter().enumerate() {
            let k = k as usize;
            self.mass[k] += 1;
            self.charge[k] += s.q[i];
            self.vx[k] += s.vx[i];
            self.vy[k] += s.vy[i];
            self.vz[k] += s.vz[i];
        }
        for k in 0..n_clusters {
            let inv = 1.0 / self.mass[k] as f64;
            self.vx[k] *= inv;
            self.vy[k] *= inv;
            self.vz[k] *= inv;
        }
    }

    /// Centre of mass and R_g from the unwrapped offsets of `finder` (after an unwrapping search).
    /// Sums are taken relative to each cluster's anchor, so R_g carries no cancellation error of
    /// the order of the box size.
    pub(crate) fn compute_geometry(&mut self, finder: &ClusterFinder, box_len: f64) {
        let n_clusters = self.mass.len();
        self.x.clear();
        self.y.clear();
        self.z.clear();
        self.rg.clear();
        self.percolates.clear();
        for k in 0..n_clusters {
            let inv = 1.0 / self.mass[k] as f64;
            let sums = finder.offset_sums(k);
            let mean = [sums[0] * inv, sums[1] * inv, sums[2] * inv];
            let a = finder.anchor(k);
            self.x.push(wrap(a[0] + mean[0], box_len));
            self.y.push(wrap(a[1] + mean[1], box_len));
            self.z.push(wrap(a[2] + mean[2], box_len));
            let percolates = finder.percolates(k);
            self.percolates.push(percolates);
            let rg2 = sums[3] * inv - (mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]);
            self.rg.push(if percolates {
                f64::NAN
            } else {
                rg2.max(0.0).sqrt()
            });
        }
    }
}
