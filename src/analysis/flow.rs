//! Granular temperature with the local advective velocity removed, and the Mach number
//! (paper, Results: (3/2)T = (1/N_agg) Σ ½ m_i (v_i − V)²; Supplementary: Ma = ⟨V²⟩^{1/2}/v_T).
//!
//! Coarse-graining (decision and its error: `docs/analysis-flow.md`): the box is tiled by
//! M = max(1, ⌊L/ℓ⌋) cubic cells per edge (edge h = L/M ≥ ℓ, ℓ the flow-cell size). Every
//! aggregate belongs to the cell holding its centre of mass; the local velocity of a cell is its
//! mass-weighted mean, V_c = Σ_{i∈c} m_i v_i / Σ_{i∈c} m_i, the aggregate itself included. Empty
//! cells carry no velocity (no aggregate needs one). Removing V_c uses up one velocity degree of
//! freedom per occupied cell: for an equipartitioned gas E[Σ_{i∈c} m_i (v_i − V_c)²] = 3T(N_c − 1),
//! whatever the masses, so the estimator divides by N_agg − N_occupied instead of N_agg. With
//! M = 1 (flow not requested, or ℓ ≥ L) V is the mean velocity of the whole system.

use crate::geometry::cell_coord;

/// Temperature and flow statistics of one snapshot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlowStats {
    /// Cells per box edge M of the coarse-graining grid (1: V is the system's mean velocity).
    pub cells_per_edge: usize,
    /// Cell edge h = L/M.
    pub cell_edge: f64,
    /// Occupied cells N_occ.
    pub occupied_cells: usize,
    /// Σ_i m_i |v_i − V(r_i)|², the peculiar kinetic energy times 2.
    pub peculiar_sum: f64,
    /// Thermal degrees of freedom per dimension, N_agg − N_occ.
    pub thermal_aggregates: usize,
    /// T = Σ m_i |v_i − V|² / (3 (N_agg − N_occ)); `None` when N_agg = N_occ (no aggregate shares
    /// a cell, so no velocity is measured relative to a local flow).
    pub temperature: Option<f64>,
    /// The paper's normalisation read literally, Σ m_i |v_i − V|² / (3 N_agg): biased low by the
    /// factor (N_agg − N_occ)/N_agg.
    pub temperature_uncorrected: f64,
    /// ⟨V²⟩ = Σ_i m_i |V(r_i)|² / Σ_i m_i, mass-weighted over aggregates.
    pub mean_flow_sq: f64,
    /// v_T = √(3T/m̄), m̄ = N/N_agg the mean aggregate mass: the r.m.s. thermal speed of an
    /// aggregate of mean mass. `None` when T is.
    pub thermal_velocity: Option<f64>,
    /// Ma = ⟨V²⟩^{1/2}/v_T; then Ma² = (flow kinetic energy)/(thermal kinetic energy) with the
    /// degree-of-freedom-corrected T. `None` when T is `None` or zero.
    pub mach: Option<f64>,
    /// √(N_occ/N_agg): the expected Ma of an equipartitioned gas with no flow at all (the cell
    /// means' own thermal noise). Ma is a measurement of flow only when well above this.
    pub mach_noise_floor: f64,
}

/// Reusable per-cell accumulators.
#[derive(Default)]
pub(crate) struct FlowGrid {
    mass: Vec<f64>,
    px: Vec<f64>,
    py: Vec<f64>,
    pz: Vec<f64>,
    /// Cell of every aggregate.
    cell: Vec<u32>,
}

/// Per-aggregate inputs.
pub(crate) struct FlowInput<'a> {
    pub mass: &'a [u32],
    pub vx: &'a [f64],
    pub vy: &'a [f64],
    pub vz: &'a [f64],
    /// Centre-of-mass positions in [0, L); may be empty when `cells_per_edge == 1`.
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub box_len: f64,
    pub monomers: usize,
}

/// Cells per edge for flow-cell size `cell` in a box of edge `box_len`, in 1..=`max`.
pub(crate) fn cells_per_edge(box_len: f64, cell: f64, max: usize) -> usize {
    ((box_len / cell).floor() as usize).clamp(1, max)
}

impl FlowGrid {
    pub(crate) fn compute(&mut self, a: &FlowInput<'_>, m_cells: usize) -> FlowStats {
        let n_agg = a.mass.len();
        let cells = m_cells * m_cells * m_cells;
        if self.mass.len() != cells {
            // Fresh zeroed grid; otherwise cells are re-zeroed after use (only those touched).
            for v in [&mut self.mass, &mut self.px, &mut self.py, &mut self.pz] {
                v.clear();
                v.resize(cells, 0.0);
            }
        }
        let h = a.box_len / m_cells as f64;
        let scale = m_cells as f64 / a.box_len;
        let coord = |w: f64| cell_coord(w, scale, m_cells);
        self.cell.clear();
        for k in 0..n_agg {
            let c = if m_cells == 1 {
                0
            } else {
                (coord(a.z[k]) * m_cells + coord(a.y[k])) * m_cells + coord(a.x[k])
            };
            self.cell.push(c as u32);
            let m = a.mass[k] as f64;
            self.mass[c] += m;
            self.px[c] += m * a.vx[k];
            self.py[c] += m * a.vy[k];
            self.pz[c] += m * a.vz[k];
        }
        let mut occupied = 0usize;
        for &c in &self.cell {
            let c = c as usize;
            if self.mass[c] > 0.0 {
                // Turn sums into the cell velocity once; mark done by flipping the mass sign.
                let inv = 1.0 / self.mass[c];
                self.px[c] *= inv;
                self.py[c] *= inv;
                self.pz[c] *= inv;
                self.mass[c] = -self.mass[c];
                occupied += 1;
            }
        }
        let mut peculiar = 0.0;
        let mut flow = 0.0;
        for k in 0..n_agg {
            let c = self.cell[k] as usize;
            let m = a.mass[k] as f64;
            let (ux, uy, uz) = (self.px[c], self.py[c], self.pz[c]);
            let (dx, dy, dz) = (a.vx[k] - ux, a.vy[k] - uy, a.vz[k] - uz);
            peculiar += m * (dx * dx + dy * dy + dz * dz);
            flow += m * (ux * ux + uy * uy + uz * uz);
        }
        for &c in &self.cell {
            let c = c as usize;
            self.mass[c] = 0.0;
            self.px[c] = 0.0;
            self.py[c] = 0.0;
            self.pz[c] = 0.0;
        }
        let thermal = n_agg - occupied;
        let temperature = (thermal > 0).then(|| peculiar / (3.0 * thermal as f64));
        let mean_mass = a.monomers as f64 / n_agg as f64;
        let thermal_velocity = temperature.map(|t| (3.0 * t / mean_mass).sqrt());
        let mean_flow_sq = flow / a.monomers as f64;
        FlowStats {
            cells_per_edge: m_cells,
            cell_edge: h,
            occupied_cells: occupied,
            peculiar_sum: peculiar,
            thermal_aggregates: thermal,
            temperature,
            temperature_uncorrected: peculiar / (3.0 * n_agg as f64),
            mean_flow_sq,
            thermal_velocity,
            mach: thermal_velocity
                .filter(|&v| v > 0.0)
                .map(|v| mean_flow_sq.sqrt() / v),
            mach_noise_floor: (occupied as f64 / n_agg as f64).sqrt(),
        }
    }
}
