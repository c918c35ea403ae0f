//! The figures behind the accuracy and cut-off statements of docs/kinetic-oblique-contacts.md
//! and of the constants in src/kinetic/restitution.rs and rhs.rs:
//! 1. the hemisphere-averaged loss at one impact speed, J_obl(δ, ξ)/J(δ), exact (the oblique
//!    pair equation, `oblique_collision`) against the model's first order (resummed);
//! 2. how well 600-step collisions resolve H_k (against 2400 steps) as contacts near sticking;
//! 3. the size of the deficit C_0/D_T at large δ_th (B = 0), where rhs.rs drops it.
//!
//! `cargo run --release --example oblique_first_order` (about a minute)

use chargedgas::kinetic::restitution::{
    centrifugal_sensitivities, oblique_collision, scaled_collision, RestitutionTable,
    CENTRIFUGAL_TERMS,
};
use chargedgas::kinetic::IntegralRates;

/// ∫₀¹ f(v) dv by composite Simpson on `n` (even) intervals.
fn simpson(n: usize, f: impl Fn(f64) -> f64) -> f64 {
    let h = 1.0 / n as f64;
    let inner: f64 = (1..n)
        .map(|i| f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    h / 3.0 * (f(0.0) + f(1.0) + inner)
}

fn main() {
    let table = RestitutionTable::new(0.0);
    println!("1. J_obl/J at one speed (c = v^5; loss c^3 (1 - eps^2))");
    println!(
        "{:>5} {:>5} {:>9} {:>11} {:>9}",
        "delta", "xi", "exact", "first ord.", "diff"
    );
    for delta in [0.5, 1.0, 1.5, 2.0, 3.0] {
        for xi in [0.03, 0.1] {
            let weight = |v: f64| 5.0 * v.powi(4) * v.powi(15);
            let head = simpson(200, |v| {
                weight(v) * (1.0 - scaled_collision(delta * v, 600).epsilon.powi(2))
            });
            let exact = simpson(200, |v| {
                if v == 0.0 {
                    return 0.0;
                }
                let c = v.powi(5);
                let xn = xi * c.powf(0.8);
                let lam = (1.0 - c * c) / (c * c) * xn;
                weight(v) * (1.0 - oblique_collision(delta * v, lam, xn, 600).epsilon.powi(2))
            });
            let m = table.centrifugal_moments(delta);
            let deficit: f64 = (0..CENTRIFUGAL_TERMS)
                .map(|k| xi.powi(k as i32 + 1) * m[k])
                .sum();
            let j = table.loss_moment(delta);
            let first = 1.0 / (1.0 + deficit / j);
            let exact = exact / head;
            println!(
                "{delta:5} {xi:5} {exact:9.5} {first:11.5} {:+9.5}",
                first - exact
            );
        }
    }
    println!("\n2. delta*H_k at 600 steps, relative change at 2400");
    for delta in [4.0, 8.0, 12.0, 20.0, 32.0] {
        let (h, fine) = (
            centrifugal_sensitivities(delta, 600),
            centrifugal_sensitivities(delta, 2400),
        );
        println!(
            "delta {delta:4}: eps {:.2e}, delta*H_0 {:.2e}, rel. change {:?}",
            scaled_collision(delta, 600).epsilon,
            delta * h[0],
            (0..CENTRIFUGAL_TERMS)
                .map(|k| format!("{:.1e}", (h[k] - fine[k]) / fine[k]))
                .collect::<Vec<_>>()
        );
    }
    println!("\n3. C_k/D_T at B = 0 and large delta_th (multiply by xi_th^(k+1) for the deficit)");
    let rates = IntegralRates::new(0.8);
    for delta_th in [5.0, 10.0, 20.0, 40.0] {
        let c = rates.centrifugal_deficit(0.0, delta_th, &table);
        let d = rates.dissipation_exact(0.0, delta_th, &table);
        println!(
            "delta_th {delta_th:4}: {:?}",
            c.iter()
                .map(|x| format!("{:.1e}", x / d))
                .collect::<Vec<_>>()
        );
    }
}
