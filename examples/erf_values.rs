//! Prints, for x = 0, 0.0003, …, 6, the crate's erf-type functions at full precision, one line
//! each: x, libm::erf, libm::erfc, x·G(x) (the series of the Coulomb kernel), G(x) = erf(x)/x
//! and H(x) = (erf x − 2x e^{−x²}/√π)/x³ from that series. Input of
//! tests/reference/erf_accuracy.py, which measures their errors (docs/special-functions.md):
//!
//! `cargo run --release --example erf_values > /tmp/erf.txt`

use chargedgas::md::coulomb::special::{erf_over_r, erf_residual_over_r3};

fn main() {
    let n = 20_000;
    for k in 0..=n {
        let x = 6.0 * f64::from(k) / f64::from(n);
        let g = erf_over_r(1.0, x);
        println!(
            "{x:e} {:e} {:e} {:e} {g:e} {:e}",
            libm::erf(x),
            libm::erfc(x),
            x * g,
            erf_residual_over_r3(1.0, x)
        );
    }
}
