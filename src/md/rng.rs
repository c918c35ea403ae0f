//! Counter-based random numbers: every draw is a pure function of (seed, stream, counters), so
//! results do not depend on the order in which threads ask (no shared sequential generator).

/// One round of the SplitMix64 finaliser (Steele, Lea & Flood 2014), a bijective 64-bit mixer.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Independent random streams of one simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Random sequential insertion of the start positions.
    Insertion = 1,
    /// Lattice start: choice of occupied sites and Monte Carlo shuffle.
    Lattice = 2,
    /// Maxwellian start velocities.
    Velocity = 3,
    /// Sign of the charge exchange between equal charges.
    ChargeSign = 4,
    /// Initial Gaussian charges (`MdParams::initial_charge_variance`).
    Charge = 5,
    /// White-noise heating kicks (docs/md-coupling-drive.md).
    Heating = 6,
    /// Positions and velocities of monomers inserted by the source.
    Source = 7,
}

/// A 64-bit random word for (seed, stream, a, b).
pub fn hash(seed: u64, stream: Stream, a: u64, b: u64) -> u64 {
    Keyed::new(seed, stream, a).word(b)
}

/// The part of [`hash`] fixed by (seed, stream, a), for many draws with the same key (one mix
/// per draw instead of four): `Keyed::new(s, st, a).word(b) == hash(s, st, a, b)`.
#[derive(Clone, Copy, Debug)]
pub struct Keyed(u64);

impl Keyed {
    pub fn new(seed: u64, stream: Stream, a: u64) -> Self {
        Self(mix(mix(seed ^ mix(stream as u64)) ^ a))
    }

    pub fn word(&self, b: u64) -> u64 {
        mix(self.0 ^ b.rotate_left(32))
    }

    /// Uniform in [0, 1) with 53 random bits, as [`uniform`].
    pub fn uniform(&self, b: u64) -> f64 {
        (self.word(b) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// Uniform in [0, 1) with 53 random bits.
pub fn uniform(seed: u64, stream: Stream, a: u64, b: u64) -> f64 {
    (hash(seed, stream, a, b) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// A standard normal number for (seed, stream, a, b) (Box–Muller from the uniforms at
/// counters 2b and 2b + 1, one of the pair).
pub fn normal(seed: u64, stream: Stream, a: u64, b: u64) -> f64 {
    let u1 = 1.0 - uniform(seed, stream, a, 2 * b); // (0, 1]
    let u2 = uniform(seed, stream, a, 2 * b + 1);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A sequential generator over one stream (used by the serial start-state builders).
#[derive(Clone, Debug)]
pub struct Counter {
    seed: u64,
    stream: Stream,
    key: u64,
    count: u64,
}

impl Counter {
    pub fn new(seed: u64, stream: Stream, key: u64) -> Self {
        Self {
            seed,
            stream,
            key,
            count: 0,
        }
    }

    /// Next uniform number in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        self.count += 1;
        uniform(self.seed, self.stream, self.key, self.count)
    }

    /// Next standard normal number (Box–Muller, one of the pair).
    pub fn normal(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    /// Uniform integer in 0..n (n > 0), by rejection-free multiply-shift (bias < 2^-32 for
    /// n < 2^32).
    pub fn below(&mut self, n: usize) -> usize {
        ((self.uniform() * n as f64) as usize).min(n - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_has_the_right_mean_and_streams_differ() {
        let n = 100_000;
        let mean: f64 = (0..n)
            .map(|i| uniform(7, Stream::Insertion, i, 0))
            .sum::<f64>()
            / n as f64;
        assert!((mean - 0.5).abs() < 5e-3, "{mean}");
        assert_ne!(
            hash(7, Stream::Insertion, 1, 2),
            hash(7, Stream::Velocity, 1, 2)
        );
        assert_ne!(
            hash(7, Stream::Insertion, 1, 2),
            hash(7, Stream::Insertion, 2, 1)
        );
    }

    #[test]
    fn keyed_draws_are_the_hash() {
        let k = Keyed::new(9, Stream::Heating, 123);
        for b in [0, 1, 77, u64::MAX] {
            assert_eq!(k.word(b), hash(9, Stream::Heating, 123, b));
            assert_eq!(k.uniform(b), uniform(9, Stream::Heating, 123, b));
        }
    }

    #[test]
    fn normal_has_unit_variance() {
        let mut c = Counter::new(3, Stream::Velocity, 0);
        let n = 100_000;
        let v: Vec<f64> = (0..n).map(|_| c.normal()).collect();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.02,
            "{mean} {var}"
        );
    }
}
