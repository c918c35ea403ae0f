//! Homogeneous cooling of the neutral gas (no Coulomb, no charges): the viscoelastic Haff law
//! (design note md-engine.md) with weak damping, and the local cooling exponent with the paper's
//! damping.

use chargedgas::md::{MdParams, Simulation};

const E: f64 = 278.0;

fn gas(n: usize, e: f64, d: f64, seed: u64) -> Simulation {
    Simulation::new(&MdParams {
        n_particles: n,
        phi: 0.076,
        elastic_strength: e,
        dissipative_strength: d,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        seed,
        threads: 2,
        ..Default::default()
    })
    .unwrap()
}

/// Leading-order restitution coefficient γ₁ of ε = 1 − γ₁ g^{1/5} (tests/md_collision.rs checks
/// it against the engine): γ₁ = C₁ A κ^{2/5}, A = 2D/(3E), κ = (3/2)^{5/2} E/m_eff, m_eff = 1/2.
fn gamma1(e: f64, d: f64) -> f64 {
    const C1: f64 = 1.153_44;
    C1 * (2.0 * d / (3.0 * e)) * (1.5f64.powf(2.5) * e / 0.5).powf(0.4)
}

/// Haff time τ₀ for dT/dt = −c T^{8/5}: 1/τ₀ = (3/5) c T₀^{3/5}, with
/// c = (1/6)(10π/21) 4^{8/5} [Γ(31/10)/Γ(3/2)] n g₂ σ² γ₁ (σ = m = 1), derived in
/// docs/md-cooling.md from the energy lost per collision, m_eff γ₁ g_n^{11/5}, averaged over the
/// Maxwellian collision rate with the Enskog contact value g₂ = (1 − φ/2)/(1 − φ)³.
fn haff_time(phi: f64, e: f64, d: f64, t0: f64) -> f64 {
    const GAMMA_31_10: f64 = 2.197_620_278_392_476;
    const GAMMA_3_2: f64 = 0.886_226_925_452_758;
    let n = 6.0 * phi / std::f64::consts::PI;
    let g2 = (1.0 - phi / 2.0) / (1.0 - phi).powi(3);
    let c = (10.0 * std::f64::consts::PI / 21.0) * 4f64.powf(1.6) * (GAMMA_31_10 / GAMMA_3_2) / 6.0
        * n
        * g2
        * gamma1(e, d);
    1.0 / (0.6 * c * t0.powf(0.6))
}

#[test]
fn weakly_damped_gas_follows_the_viscoelastic_haff_law() {
    // Kinetic theory assumes instantaneous collisions and the leading term of ε(g). Both hold
    // to ~2 % only with stiff contacts and weak damping (docs/md-cooling.md): at E = 278 a
    // contact lasts ~0.3, a fifth of the free flight time, and collisions are ~10 % rarer than
    // Enskog's rate (pinned below). So: E = 100·278 (contacts 6.3× shorter) and D chosen for
    // γ₁ = 0.02 (next order of ε changes the loss rate by ~1.1 γ₁ g^{1/5} ≈ 2 %).
    let e = 100.0 * E;
    let d = 0.02 / gamma1(e, 1.0);
    let mut sim = gas(1000, e, d, 21);
    let t0 = sim.temperature();
    let tau0 = haff_time(0.076, e, d, t0);
    let t_end = 1.4 * tau0 * (2f64.powf(0.6) - 1.0); // T falls by 2× at τ₀(2^{3/5} − 1)
    let mut worst: f64 = 0.0;
    let mut k = 0;
    while sim.time() < t_end {
        k += 1;
        sim.advance_to(k as f64 * t_end / 20.0).unwrap();
        let haff = t0 * (1.0 + sim.time() / tau0).powf(-5.0 / 3.0);
        let rel = sim.temperature() / haff - 1.0;
        println!(
            "t = {:8.2}: T = {:.6}, Haff {haff:.6}, rel {rel:+.4}",
            sim.time(),
            sim.temperature()
        );
        worst = worst.max(rel.abs());
    }
    let fall = t0 / sim.temperature();
    println!("tau0 = {tau0}, T fell {fall}×, worst deviation {worst}");
    assert!(fall >= 2.0, "T fell only {fall}×");
    assert!(
        worst < 0.05,
        "worst relative deviation from Haff's law {worst}"
    );
}

#[test]
fn paper_damping_local_cooling_exponent_lies_between_1_5_and_1_8() {
    let mut sim = gas(1000, E, 27.8, 5);
    let mut samples = Vec::new();
    for t in [20.0, 45.0, 100.0, 200.0] {
        sim.advance_to(t).unwrap();
        samples.push((sim.time().ln(), sim.temperature().ln()));
    }
    let slope = |a: (f64, f64), b: (f64, f64)| (b.1 - a.1) / (b.0 - a.0);
    // The design note's "about −1.5 to −1.8": we measure ≈ −1.45 early and ≈ −1.75 late
    // (docs/md-cooling.md), so each window gets ±0.05 around that range.
    for w in samples.windows(2) {
        let s = slope(w[0], w[1]);
        println!(
            "t = {:.0}..{:.0}: d ln T / d ln t = {s:.3}",
            w[0].0.exp(),
            w[1].0.exp()
        );
        assert!((-1.85..=-1.40).contains(&s), "local slope {s}");
    }
    let overall = slope(samples[0], samples[3]);
    println!("t = 20..200: {overall:.3}");
    assert!(
        (-1.8..=-1.5).contains(&overall),
        "slope over 20..200: {overall}"
    );
    // Cooling steepens towards (and past) Haff's −5/3 as ε → 1 at low speed.
    assert!(slope(samples[2], samples[3]) < slope(samples[0], samples[1]));
}

/// Enskog collision rate per particle, ω = 4 n g₂ σ² √(π T/m).
fn enskog_rate(phi: f64, t: f64) -> f64 {
    let n = 6.0 * phi / std::f64::consts::PI;
    let g2 = (1.0 - phi / 2.0) / (1.0 - phi).powi(3);
    4.0 * n * g2 * (std::f64::consts::PI * t).sqrt()
}

#[test]
fn soft_paper_contacts_collide_less_often_than_enskog_predicts() {
    // Elastic gas (D = 0, T constant): collisions per unit time against Enskog. With E = 278 a
    // contact lasts τ_c ≈ 0.26 at g = 1 and the gas spends ~ωτ_c ≈ 20 % of the time in
    // contacts, so the rate falls ~10 % short; stiff contacts recover Enskog.
    let shortfall = |e: f64| {
        let mut sim = gas(1000, e, 0.0, 8);
        let t = sim.temperature();
        sim.advance_to(10.0).unwrap();
        let rate = 2.0 * sim.collisions() as f64 / (1000.0 * sim.time());
        1.0 - rate / enskog_rate(0.076, t)
    };
    let (soft, stiff) = (shortfall(E), shortfall(100.0 * E));
    println!("collision-rate shortfall vs Enskog: E = 278: {soft:.3}, E = 27800: {stiff:.3}");
    assert!((0.04..0.15).contains(&soft), "{soft}");
    assert!(stiff.abs() < 0.04, "{stiff}");
}
