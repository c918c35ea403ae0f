//! The aggregate size distribution in logarithmic mass bins, with the first two moments of the
//! aggregates' net charge per bin (the paper's charge variance grows with aggregate size: the
//! per-size moments show how). Bin b holds the aggregates of 2^b ≤ m < 2^(b+1) monomers; the
//! last bin also holds every larger one (open above), so every aggregate is counted once and
//! the counts sum to N_agg, the monomers to N.

use super::Aggregates;

/// Counts and charge sums per bin of one snapshot's aggregates ([`SizeBins::logarithmic`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SizeBins {
    /// Aggregates per bin.
    pub count: Vec<usize>,
    /// Monomers in the aggregates of each bin.
    pub monomers: Vec<usize>,
    /// Σ q_k over the bin's aggregates (q_k: an aggregate's net charge).
    pub charge_sum: Vec<f64>,
    /// Σ q_k² over the bin's aggregates.
    pub charge_squared_sum: Vec<f64>,
}

impl SizeBins {
    /// Bins the aggregates into `bins` logarithmic mass bins (sums in aggregate order, so the
    /// result is reproducible). `bins = 0` gives no bins.
    pub fn logarithmic(aggregates: &Aggregates<'_>, bins: usize) -> Self {
        let mut s = Self {
            count: vec![0; bins],
            monomers: vec![0; bins],
            charge_sum: vec![0.0; bins],
            charge_squared_sum: vec![0.0; bins],
        };
        if bins == 0 {
            return s;
        }
        for (&m, &q) in aggregates.mass.iter().zip(aggregates.charge) {
            let b = Self::bin_of(m, bins);
            s.count[b] += 1;
            s.monomers[b] += m as usize;
            s.charge_sum[b] += q;
            s.charge_squared_sum[b] += q * q;
        }
        s
    }

    /// The bin of an aggregate of `mass` ≥ 1 monomers among `bins` ≥ 1: ⌊log2 mass⌋, at most
    /// the last (a mass of 0, which no aggregate has, goes to bin 0).
    pub fn bin_of(mass: u32, bins: usize) -> usize {
        let log2 = mass.checked_ilog2().unwrap_or(0) as usize;
        log2.min(bins.saturating_sub(1))
    }

    /// The smallest mass (monomers) of bin `b`: 2^b.
    pub fn lower_edge(b: usize) -> f64 {
        2f64.powi(b.min(i32::MAX as usize) as i32)
    }

    /// The number of bins.
    pub fn len(&self) -> usize {
        self.count.len()
    }

    pub fn is_empty(&self) -> bool {
        self.count.is_empty()
    }

    /// Mean net charge ⟨q⟩ of the aggregates of bin `b`; 0 for an empty bin.
    pub fn mean_charge(&self, b: usize) -> f64 {
        self.mean(&self.charge_sum, b)
    }

    /// Mean squared net charge ⟨q²⟩ of the aggregates of bin `b`; 0 for an empty bin.
    pub fn mean_squared_charge(&self, b: usize) -> f64 {
        self.mean(&self.charge_squared_sum, b)
    }

    fn mean(&self, sums: &[f64], b: usize) -> f64 {
        match self.count.get(b) {
            Some(&n) if n > 0 => sums[b] / n as f64,
            _ => 0.0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_are_powers_of_two_with_the_last_open() {
        let mass = [1, 1, 2, 3, 4, 7, 8, 100];
        let charge = [1.0, -1.0, 2.0, 0.5, -3.0, 0.0, 4.0, -2.0];
        let empty: [f64; 0] = [];
        let agg = Aggregates {
            mass: &mass,
            charge: &charge,
            vx: &empty,
            vy: &empty,
            vz: &empty,
            x: &empty,
            y: &empty,
            z: &empty,
            radius_of_gyration: &empty,
            percolates: &[],
        };
        let s = SizeBins::logarithmic(&agg, 4);
        assert_eq!(s.count, [2, 2, 2, 2]);
        assert_eq!(s.monomers, [2, 5, 11, 108]);
        assert_eq!(s.mean_charge(0), 0.0);
        assert_eq!(s.mean_squared_charge(0), 1.0);
        assert_eq!(s.mean_charge(1), 1.25);
        assert_eq!(s.mean_squared_charge(3), 10.0);
        assert_eq!(SizeBins::lower_edge(3), 8.0);
        let wide = SizeBins::logarithmic(&agg, 10);
        assert_eq!(wide.count, [2, 2, 2, 1, 0, 0, 1, 0, 0, 0]);
        assert_eq!(
            (wide.mean_charge(5), wide.mean_squared_charge(9)),
            (0.0, 0.0)
        );
        assert!(SizeBins::logarithmic(&agg, 0).is_empty());
    }
}
