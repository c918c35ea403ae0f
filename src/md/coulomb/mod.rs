//! Periodic Coulomb interactions in a cubic box (tin-foil boundary), behind one trait so that the
//! engine does not care whether the sum is done by Ewald or by a mesh method.

/// Borrowed structure-of-arrays view of the charged particles (positions in [0, L)).
#[derive(Clone, Copy, Debug)]
pub struct ChargeSet<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub q: &'a [f64],
}

/// Accelerations buffers (unit masses), structure-of-arrays, one entry per particle.
#[derive(Debug)]
pub struct Accelerations<'a> {
    pub ax: &'a mut [f64],
    pub ay: &'a mut [f64],
    pub az: &'a mut [f64],
}

/// A periodic Coulomb solver for a fixed box and particle count.
pub trait CoulombSolver: Send + Sync + std::fmt::Debug {
    /// Adds `prefactor · Σ_k Σ_b' q_i q_k (r_ki + bL)/|r_ki + bL|³` (paper, MD equation of motion,
    /// with prefactor = K and unit masses) to `acc`, and returns the Coulomb energy
    /// `prefactor · ½ Σ_i Σ_k Σ_b' q_i q_k / |r_ki + bL|` (tin-foil boundary). Work runs on `pool`.
    fn add_accelerations(
        &mut self,
        particles: ChargeSet<'_>,
        prefactor: f64,
        acc: Accelerations<'_>,
        pool: &rayon::ThreadPool,
    ) -> f64;
}
