//! The oblique-contact restitution of `integrals` (docs/kinetic-oblique-contacts.md): the
//! oblique pair equation against an independent integration and against one collision in the MD
//! engine, its first-order response against difference quotients, the tables against their
//! direct quadratures, the model's Maxwellian loss ratio against the exact average
//! (tests/reference/oblique.py), its scaling, and the switch (off is the model before it, bit
//! for bit).

use chargedgas::kinetic::restitution::{
    centrifugal_sensitivity, delta_per_g15, oblique_collision, scaled_collision, RestitutionTable,
    CENTRIFUGAL_TERMS,
};
use chargedgas::kinetic::{KineticParams, KineticRhs, KineticSim, ObliqueContacts};

#[allow(dead_code)]
#[path = "../examples/md_oblique_restitution.rs"]
mod oblique_example;

/// Rows of tests/data/oblique.csv of one kind: (a, b, c, value).
fn reference(kind: &str) -> Vec<[f64; 4]> {
    let text = include_str!("data/oblique.csv");
    text.lines()
        .skip(1)
        .filter_map(|line| {
            let f: Vec<&str> = line.split(',').collect();
            (f[0] == kind).then(|| std::array::from_fn(|i| f[i + 1].parse().unwrap()))
        })
        .collect()
}

#[test]
fn oblique_collisions_match_an_independent_integration() {
    let rows = reference("collision");
    assert!(rows.len() >= 5);
    for [delta, lambda, xi, want] in rows {
        let got = oblique_collision(delta, lambda, xi, 600).epsilon;
        assert!(
            (got - want).abs() < 1e-10,
            "δ = {delta}, λ = {lambda}, ξ = {xi}: {got} vs SciPy {want}"
        );
    }
}

#[test]
fn the_engine_loses_what_the_oblique_pair_equation_says() {
    // One collision in the MD engine (frictionless Hertz contacts, 400 steps per contact) at
    // g = 1, E = 278, D = 27.8: the loss over the head-on law's is that of the oblique pair
    // equation (measured within 0.003), far from the head-on law's 1 at grazing angles.
    let (e, d, g) = (278.0, 27.8, 1.0);
    for deg in [30.0f64, 60.0, 80.0] {
        let theta = deg.to_radians();
        let (g_n, g_t) = (g * theta.cos(), g * theta.sin());
        let eps = RestitutionTable::new(0.0).epsilon(delta_per_g15(e, d) * g_n.powf(0.2));
        let head_on = 0.25 * (1.0 - eps * eps) * g_n * g_n;
        let engine = oblique_example::engine_loss(e, d, g, theta).unwrap() / head_on;
        let (exact, first) = oblique_example::pair_equation_ratios(e, d, g_n, g_t);
        assert!(
            (engine - exact).abs() < 0.005,
            "θ = {deg}°: engine {engine} vs pair equation {exact}"
        );
        // First order is close where the centrifugal term is small, and errs towards more loss.
        if deg <= 60.0 {
            assert!(
                (first - exact).abs() < 0.003,
                "θ = {deg}°: {first} vs {exact}"
            );
        }
        assert!(
            first <= exact + 1e-4 && exact < 1.0,
            "θ = {deg}°: {first}, {exact}"
        );
    }
}

#[test]
fn first_order_response_matches_difference_quotients_of_the_pair_equation() {
    // ∂ε²/∂λ at λ = 0 of X'' = … − λ(1 − ξX)^{−3} is δ Σ_k ξ^k H_k up to O(ξ³).
    let (lambda, xi) = (1e-6, 0.02);
    for delta in [0.3, 0.9, 2.0] {
        let eps2 = |l: f64| oblique_collision(delta, l, xi, 800).epsilon.powi(2);
        let quotient = (eps2(lambda) - eps2(-lambda)) / (2.0 * lambda * delta);
        let series: f64 = (0..CENTRIFUGAL_TERMS)
            .map(|k| xi.powi(k as i32) * centrifugal_sensitivity(delta, k, 600))
            .sum();
        assert!(
            (series - quotient).abs() < 1e-4 * quotient,
            "δ = {delta}: {series} vs {quotient}"
        );
    }
    // An elastic contact responds but loses nothing; a sticking one does not respond.
    assert!((centrifugal_sensitivity(0.0, 0, 600) - 4.0).abs() < 1e-9);
    assert_eq!(scaled_collision(1e4, 600).epsilon, 0.0);
    assert_eq!(centrifugal_sensitivity(1e4, 0, 600), 0.0);
}

#[test]
fn moment_tables_match_their_direct_quadrature_and_continue_past_the_table() {
    let t = RestitutionTable::new(2.0);
    for delta in [0.05, 0.7, 1.9, 5.0, 11.0] {
        let (tab, direct, j) = (
            t.centrifugal_moments(delta),
            RestitutionTable::centrifugal_moments_direct(delta),
            t.loss_moment(delta),
        );
        for k in 0..CENTRIFUGAL_TERMS {
            assert!(
                (tab[k] - direct[k]).abs() < 1e-11 * j,
                "δ = {delta}, k = {k}: {} vs {}",
                tab[k],
                direct[k]
            );
        }
    }
    // Continuous across the table's end (δ = 64), and fading towards 0 beyond.
    let (inside, outside) = (
        t.centrifugal_moments(64.0),
        t.centrifugal_moments(64.0 + 1e-9),
    );
    for k in 0..CENTRIFUGAL_TERMS {
        assert!((inside[k] - outside[k]).abs() < 1e-14, "k = {k}");
    }
    assert!(t.centrifugal_moments(1e3)[0] < 1e-3 * inside[0]);
}

/// Restitutive loss with the correction over that without, at B = 0 and temperature T.
fn loss_ratio(e: f64, d: f64, temperature: f64) -> f64 {
    let loss = |oblique_contacts| {
        let p = KineticParams {
            elastic_strength: e,
            dissipative_strength: d,
            coulomb_strength: 0.0,
            aggregation: false,
            oblique_contacts,
            ..Default::default()
        };
        let rhs = KineticRhs::new(&p).unwrap();
        let n0 = p.initial_number_density();
        rhs.volume_rates(&[n0, temperature, 0.0], n0)
            .unwrap()
            .dissipation
    };
    loss(ObliqueContacts::On) / loss(ObliqueContacts::Off)
}

#[test]
fn the_model_loses_what_the_exact_oblique_average_says() {
    // The exact average of the reference keeps the whole centrifugal force; the model's first
    // order (resummed) is within 0.25 % of the loss at the paper's constants and at stiffer ones.
    let rows = reference("average");
    assert!(rows.len() >= 4);
    for [e, d, temperature, exact] in rows {
        let model = loss_ratio(e, d, temperature);
        eprintln!("E = {e}, D = {d}, T = {temperature}: model {model:.5}, exact {exact:.5}");
        assert!(
            (model - exact).abs() < 2.5e-3,
            "E = {e}, D = {d}, T = {temperature}: {model} vs exact {exact}"
        );
        assert!(exact < 0.99, "the correction matters here: {exact}");
    }
}

#[test]
fn the_correction_fades_as_the_gas_cools_and_the_contacts_stiffen() {
    // The deficit is of order ξ_th ∝ (T/E)^{2/5}: a quarter of T leaves 4^{−2/5} = 0.57 of it
    // (0.65 measured: its coefficient grows as δ_th ∝ T^{1/10} falls); ten times E at the same
    // δ (D ∝ E^{3/5}) leaves 10^{−2/5} = 0.40 (0.41: the higher terms of the series shrink too).
    let (e, d) = (278.0, 27.8);
    let hot = 1.0 - loss_ratio(e, d, 1.0 / 3.0);
    assert!((0.05..0.07).contains(&hot), "{hot}");
    let cold = (1.0 - loss_ratio(e, d, 1.0 / 12.0)) / hot;
    assert!((0.6..0.7).contains(&cold), "{cold}");
    let stiff = (1.0 - loss_ratio(10.0 * e, d * 10f64.powf(0.6), 1.0 / 3.0)) / hot;
    assert!((0.38..0.45).contains(&stiff), "{stiff}");
}

#[test]
fn off_is_the_model_before_the_correction_bit_for_bit() {
    // n, T, ⟨δq²⟩ at t* = 0.5, 2, 10 of the shipped model of commit e5f750c (χ, contact
    // duration, head-on law, Auto integrator), printed there with {:?} by a scratch example.
    let before: [(&str, KineticParams, [[f64; 3]; 3]); 3] = [
        (
            "default",
            KineticParams::default(),
            [
                [
                    0.14514930794124759,
                    0.30100206629593185,
                    5.282139690711516e-5,
                ],
                [
                    0.1451492889264818,
                    0.22773490782317513,
                    0.00024437330621436174,
                ],
                [
                    0.14514047816236794,
                    0.07893464377539537,
                    0.001108831033842111,
                ],
            ],
        ),
        (
            "K = 0",
            KineticParams {
                coulomb_strength: 0.0,
                ..Default::default()
            },
            [
                [
                    0.14514930809980853,
                    0.30100206596417367,
                    5.282076864490783e-5,
                ],
                [
                    0.14514930809980853,
                    0.22773487685435617,
                    0.00024434639528932405,
                ],
                [
                    0.14514930809980853,
                    0.0789294658545433,
                    0.0011073729734037367,
                ],
            ],
        ),
        (
            "φ = 0.137, K = 5, C_Δq = 0.1",
            KineticParams {
                phi: 0.137,
                coulomb_strength: 5.0,
                charge_exchange: 0.1,
                ..Default::default()
            },
            [
                [
                    0.26107779332706127,
                    0.2749073043347414,
                    0.011197949723729648,
                ],
                [0.2331102957754124, 0.1835844310157556, 0.03697647283529886],
                [
                    0.10768733496602094,
                    0.0856230730370449,
                    0.026601399492842858,
                ],
            ],
        ),
    ];
    for (scene, p, expected) in before {
        let off = KineticParams {
            oblique_contacts: ObliqueContacts::Off,
            ..p
        };
        let mut sim = KineticSim::new(&off, 0.0).unwrap();
        let mut shipped = KineticSim::new(&p, 0.0).unwrap();
        for (t, want) in [0.5, 2.0, 10.0].into_iter().zip(expected) {
            sim.advance_to(t).unwrap();
            let o = sim.observables();
            assert_eq!([o.n, o.temperature, o.dq2], want, "{scene} at t* = {t}");
            // And the correction (auto = on) cools more slowly.
            shipped.advance_to(t).unwrap();
            assert!(shipped.observables().temperature > o.temperature, "{scene}");
        }
    }
}
