//! Reproducer for the rate noise that limits the `table` variant near the g5 pole
//! (docs/kinetic-integration.md, "What limits it"): the state of `table` with C_Δq = 30 at
//! t* = 10 (B ≈ 0.977), the right-hand side on a scan of ⟨δq²⟩ with relative steps of 1e-9,
//! and the largest third difference relative to f (smooth f: ~1e-15, the round-off of f); then
//! the same for g1, g4, g5 of Table I on B-scans.
//!
//! Run: `cargo run --release --example kinetic_rhs_noise`

use chargedgas::kinetic::{KineticParams, KineticRhs, KineticSim, TableFn, TableShapes, Variant};
use chargedgas::ode::OdeSystem;

/// max over the scan of |Δ³v|/|v|.
fn third_difference_noise(v: &[f64]) -> (f64, usize) {
    let mut worst = (0.0, 0);
    for k in 0..v.len() - 3 {
        let d3 = v[k + 3] - 3.0 * v[k + 2] + 3.0 * v[k + 1] - v[k];
        let r = (d3 / v[k + 1]).abs();
        if r > worst.0 {
            worst = (r, k + 1);
        }
    }
    worst
}

fn main() {
    let p = KineticParams {
        variant: Variant::Table,
        charge_exchange: 30.0,
        ..Default::default()
    };
    let rhs = KineticRhs::new(&p).expect("valid parameters");
    let mut sim = KineticSim::new(&p, 0.0).expect("valid parameters");
    sim.advance_to(10.0).expect("integration");
    let y = sim.state();
    println!(
        "table, C_dq = 30, t* = 10: y = {y:?}, B = {:.6}",
        sim.observables().bjerrum
    );
    let scan: Vec<[f64; 3]> = (0..401)
        .map(|k| {
            let mut yk = y;
            yk[2] *= 1.0 + 1e-9 * (k as f64 - 200.0);
            rhs.rhs(0.0, &yk).expect("inside the domain")
        })
        .collect();
    for (c, name) in ["dn/dt", "dT/dt", "d<dq2>/dt"].iter().enumerate() {
        let v: Vec<f64> = scan.iter().map(|f| f[c]).collect();
        let (noise, _) = third_difference_noise(&v);
        println!(
            "  {name:<10} = {:+.6e}: max |Δ³f|/|f| on the <dq2> scan = {noise:.1e}",
            v[200]
        );
    }
    let shapes = TableShapes::new();
    for f in [TableFn::G1, TableFn::G4, TableFn::G5] {
        for (lo, hi) in [(0.5, 0.6), (0.97, 0.98), (0.985, 0.995)] {
            let n = 20001;
            let h = (hi - lo) / (n - 1) as f64;
            let v: Vec<f64> = (0..n)
                .map(|k| shapes.printed(f, lo + h * k as f64).expect("B < 1"))
                .collect();
            let (noise, at) = third_difference_noise(&v);
            println!(
                "  {f:?} on B in [{lo}, {hi}] (step {h:.0e}): max |Δ³g|/|g| = {noise:.1e} at B = {:.5}",
                lo + h * at as f64
            );
        }
    }
}
