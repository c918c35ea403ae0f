//! The right-hand side of both variants: the paper's defects pinned (literal g4, g1/g3 signs),
//! normalisations checked against independent closed forms (Haff for `table`, the viscoelastic
//! cooling constant for `integrals`), the domain edges, restitution-only runs and bad input.

use chargedgas::kinetic::{
    ContactDuration, Enskog, KineticParams, KineticRhs, ObliqueContacts, Restitution, TableFn,
    TableShapes, Variant,
};
use chargedgas::ode::OdeSystem;
use std::f64::consts::PI;

fn table(p: KineticParams) -> KineticParams {
    KineticParams {
        variant: Variant::Table,
        ..p
    }
}

#[test]
fn literal_table_i_drives_the_charge_variance_negative_from_a_neutral_start() {
    // docs/kinetic-g4-sign.md: as printed, g4 < 0, so Eq. 7 gives d<dq²>/dt < 0 at <dq²> = 0.
    let p = table(KineticParams::default());
    let literal = KineticRhs::new_literal_table(&p).unwrap();
    let mut y = literal.initial_state();
    let f = literal.rhs(0.0, &y).unwrap();
    assert!(f[2] < 0.0, "literal d<dq²>/dt = {}", f[2]);
    // One explicit Euler step leaves the domain: <dq²> < 0, which the RHS then rejects.
    for i in 0..3 {
        y[i] += 0.1 * f[i];
    }
    assert!(y[2] < 0.0);
    assert!(literal.rhs(0.0, &y).is_err());
    // The table variant (g4 reversed) charges the gas up from the same state.
    let fixed = KineticRhs::new(&p).unwrap();
    let f = fixed.rhs(0.0, &fixed.initial_state()).unwrap();
    assert!(f[2] > 0.0);
    assert_eq!(
        f[2],
        -literal.rhs(0.0, &literal.initial_state()).unwrap()[2]
    );
}

#[test]
fn table_b0_cooling_is_hafs_law_with_the_documented_prefactor() {
    // K = 0 keeps B = 0: (3/2)dT/dt = −n0² T^{8/5} g2(0), g2(0) = (π/2)C^T_res, whose solution is
    // the closed form haff_temperature; its derivative must equal the RHS.
    let p = table(KineticParams {
        coulomb_strength: 0.0,
        ..Default::default()
    });
    let rhs = KineticRhs::new(&p).unwrap();
    for t in [0.0, 1.0, 100.0, 1e4] {
        let temp = rhs.haff_temperature(t).unwrap();
        let h = 1e-5 * (1.0 + t);
        let dtdt = (rhs.haff_temperature(t + h).unwrap() - rhs.haff_temperature(t - h).unwrap())
            / (2.0 * h);
        let y = [rhs.initial_number_density(), temp, 0.0];
        let f = rhs.rhs(t, &y).unwrap();
        assert!(
            (f[1] / dtdt - 1.0).abs() < 1e-6,
            "t = {t}: {} vs {dtdt}",
            f[1]
        );
        assert_eq!(f[0], 0.0);
        assert!(f[2] >= 0.0);
    }
    assert_eq!(rhs.haff_temperature(0.0).unwrap(), p.initial_temperature);
}

#[test]
fn integrals_b0_cooling_matches_the_viscoelastic_haff_constant() {
    // docs/kinetic-cross-section.md: with σ = π d² and the reduced mass, the leading-order
    // viscoelastic cooling of a Maxwellian gas is dT/dt = −c n γ₁ T^{8/5} with
    // c = (1/6)(10π/21) 4^{8/5} Γ(31/10)/Γ(3/2) ≈ 5.682 (Brilliantov & Pöschel, no contact value).
    let p = KineticParams {
        coulomb_strength: 0.0,
        restitution: Restitution::Series,
        // The dilute constant; with the default Enskog factor it is χ(φ) times this
        // (tests/kinetic_enskog.rs), with the contact duration f times that.
        enskog: Enskog::Off,
        contact_duration: ContactDuration::Off,
        ..Default::default()
    };
    let rhs = KineticRhs::new(&p).unwrap();
    let gamma1 = chargedgas::kinetic::restitution::series_coefficient(278.0, 27.8);
    let c = (10.0 * PI / 21.0) / 6.0 * 4f64.powf(1.6) * libm_tgamma(3.1) / libm_tgamma(1.5);
    assert!((c - 5.682).abs() < 1e-3);
    let n0 = rhs.initial_number_density();
    for temp in [1.0 / 3.0, 1e-3] {
        let f = rhs.rhs(0.0, &[n0, temp, 0.0]).unwrap();
        let expected = -c * n0 * gamma1 * temp.powf(1.6);
        assert!(
            (f[1] / expected - 1.0).abs() < 1e-13,
            "{} vs {expected}",
            f[1]
        );
    }
}

fn libm_tgamma(x: f64) -> f64 {
    libm::tgamma(x)
}

#[test]
fn integrals_never_multiply_aggregates_and_lose_energy_on_aggregation() {
    // docs/kinetic-g1-g3-sign.md: the printed g1 < 0 below B ≈ 0.978 (aggregates would
    // multiply) and the printed g3 > 0 (aggregation heats); the re-derived rates have
    // dn/dt ≤ 0 and an energy loss per volume on aggregation.
    let shapes = TableShapes::new();
    assert!(shapes.printed(TableFn::G1, 0.5).unwrap() < 0.0);
    assert!(shapes.printed(TableFn::G3, 0.5).unwrap() > 0.0);
    let r = chargedgas::kinetic::IntegralRates::new(0.8);
    for b in [1e-8, 1e-4, 0.5, 1.0, 2.0, 5.0, 50.0] {
        assert!(r.aggregation_number(b) > 0.0, "A_n({b})");
        assert!(r.aggregation_energy(b) > 0.0, "A_E({b})");
        assert!(r.aggregation_charge(b) < 0.0, "A_q({b})");
    }
    let p = KineticParams::default();
    let rhs = KineticRhs::new(&p).unwrap();
    let n0 = rhs.initial_number_density();
    for y in [
        [n0, 0.1, 0.05],
        [0.3 * n0, 0.01, 0.02],
        [0.01 * n0, 1e-4, 1e-3],
    ] {
        let f = rhs.rhs(0.0, &y).unwrap();
        assert!(f[0] < 0.0, "dn/dt at {y:?}");
    }
}

#[test]
fn linear_charging_term_scales_with_the_charge_spread() {
    // docs/kinetic-linear-charging.md: Δ⟨q²⟩ per collision = C²|g·n|^{2η} + 2C|g·n|^η|q_i − q0|;
    // at K = 0 (B = 0, no barrier) d<dq²>/dt = a + b√<dq²> exactly.
    let p = KineticParams {
        coulomb_strength: 0.0,
        aggregation: false,
        charge_exchange: 0.05,
        // The closed form below is the dilute rate (no contact value χ, instantaneous contacts).
        enskog: Enskog::Off,
        contact_duration: ContactDuration::Off,
        ..Default::default()
    };
    let rhs = KineticRhs::new(&p).unwrap();
    let n0 = rhs.initial_number_density();
    let rate = |s: f64| rhs.rhs(0.0, &[n0, 0.2, s]).unwrap()[2];
    let (a, s) = (rate(0.0), 0.01);
    let ratio = (rate(4.0 * s) - a) / (rate(s) - a);
    assert!(a > 0.0 && (ratio - 2.0).abs() < 1e-12, "ratio {ratio}");
    // Size of the linear term against the closed form πn d² 2C√S (2√T)^{1+η} Q₁(0)/(2+η),
    // Q₁(0) = E|x − y| · E u^{1+η} = (2/√π)·(2/√π)Γ(2 + η/2).
    let (c, eta, t) = (0.05_f64, 0.8_f64, 0.2_f64);
    let q1 = 4.0 / PI * libm_tgamma(2.0 + eta / 2.0);
    let lin = PI * n0 * 2.0 * c * s.sqrt() * (2.0 * t.sqrt()).powf(1.0 + eta) * q1 / (2.0 + eta);
    assert!(
        ((rate(s) - a) / lin - 1.0).abs() < 1e-10,
        "{} vs {lin}",
        rate(s) - a
    );
}

#[test]
fn domain_edges_are_reported_never_nan() {
    let p = KineticParams::default();
    let rhs = KineticRhs::new(&p).unwrap();
    let n0 = rhs.initial_number_density();
    for y in [
        [f64::NAN, 0.1, 0.0],
        [n0, f64::INFINITY, 0.0],
        [0.0, 0.1, 0.0],
        [-n0, 0.1, 0.0],
        [n0 * 1.001, 0.1, 0.0],
        [n0, 0.0, 0.0],
        [n0, -1.0, 0.0],
        [n0, 0.1, -1e-12],
    ] {
        let e = rhs.rhs(0.0, &y).expect_err("out of domain");
        assert!(!e.reason.is_empty());
    }
    // n at n0 up to round-off is fine.
    assert!(rhs.rhs(0.0, &[n0 * (1.0 + 1e-12), 0.1, 0.0]).is_ok());
    // Table with aggregation: g5's pole at B = 1 is the edge.
    let t = KineticRhs::new(&table(p)).unwrap();
    assert!(t.rhs(0.0, &[n0, 0.1, 0.1 * (1.0 - 1e-6)]).is_ok());
    assert!(t.rhs(0.0, &[n0, 0.1, 0.1]).is_err());
    assert!(t.rhs(0.0, &[n0, 0.1, 0.3]).is_err());
    // Table, restitution only: runs through B = 2 and beyond.
    let r = KineticRhs::new(&table(KineticParams {
        aggregation: false,
        ..p
    }))
    .unwrap();
    for b in [
        0.0,
        1e-8,
        0.5,
        1.0,
        1.5,
        2.0 - 1e-8,
        2.0,
        2.0 + 1e-8,
        5.0,
        50.0,
    ] {
        let y = [n0, 0.1, 0.1 * b];
        let f = r.rhs(0.0, &y).unwrap();
        assert!(
            f.iter().all(|v| v.is_finite()) && f[0] == 0.0,
            "B = {b}: {f:?}"
        );
    }
}

#[test]
fn every_variant_is_finite_on_the_b_grid() {
    let n0 = KineticParams::default().initial_number_density();
    for variant in [Variant::Integrals, Variant::Table] {
        for aggregation in [true, false] {
            let p = KineticParams {
                variant,
                aggregation,
                charge_exchange: 0.3,
                ..Default::default()
            };
            let rhs = KineticRhs::new(&p).unwrap();
            for b in [
                0.0,
                1e-8,
                1e-4,
                0.5,
                1.0 - 1e-8,
                1.0,
                1.5,
                2.0 - 1e-8,
                2.0,
                2.0 + 1e-8,
                5.0,
                50.0,
            ] {
                let n = 0.5 * n0;
                let t = 0.05;
                let y = [n, t, b * t * rhs.diameter(n)];
                assert!((rhs.bjerrum(&y) - b).abs() <= 1e-12 * b.max(1.0));
                match rhs.rhs(0.0, &y) {
                    Ok(f) => assert!(f.iter().all(|v| v.is_finite()), "{variant:?} B = {b}"),
                    Err(e) => assert!(
                        variant == Variant::Table && aggregation && b >= 1.0,
                        "{variant:?} agg={aggregation} B = {b}: {e}"
                    ),
                }
            }
        }
    }
}

#[test]
fn helpers_follow_eq_8_and_restitution_only_keeps_monomers() {
    let p = KineticParams::default();
    let rhs = KineticRhs::new(&p).unwrap();
    let n0 = rhs.initial_number_density();
    assert!((n0 - 6.0 * 0.076 / PI).abs() < 1e-15);
    assert_eq!(rhs.initial_state(), [n0, 1.0 / 3.0, 0.0]);
    assert!((rhs.aggregate_mass(n0 / 8.0) - 8.0).abs() < 1e-12);
    assert!((rhs.diameter(n0 / 8.0) - 2.0).abs() < 1e-12);
    let y = [n0 / 8.0, 0.1, 0.3];
    assert!((rhs.bjerrum(&y) - 1.0 * 0.3 / (0.1 * 2.0)).abs() < 1e-12);
    let r = KineticRhs::new(&KineticParams {
        aggregation: false,
        ..p
    })
    .unwrap();
    assert_eq!(r.diameter(n0 / 8.0), 1.0);
    assert_eq!(r.rhs(0.0, &[n0, 0.1, 0.3]).unwrap()[0], 0.0);
    // Clone + Debug, and the clone computes the same numbers.
    let c = rhs.clone();
    assert_eq!(c.rhs(0.0, &y).unwrap(), rhs.rhs(0.0, &y).unwrap());
    assert!(format!("{c:?}").contains("KineticRhs"));
}

#[test]
fn bad_parameters_give_a_typed_error_naming_them() {
    // The one list of bad inputs (src/kinetic/params.rs), generated from the ranges table.
    for (p, name) in chargedgas::kinetic::params::invalid_examples() {
        let e = KineticRhs::new(&p).expect_err(name);
        assert_eq!(e.name, name);
        assert!(e.to_string().contains("valid"));
        assert!(KineticRhs::new_literal_table(&p).is_err());
    }
}

#[test]
fn interpolation_tables_reproduce_the_direct_quadratures() {
    // docs/kinetic-rhs-tables.md: the tabulated RHS against the direct one on states spanning
    // B = 1e-12 … 3e4 (below B = 1e-6 the tables' small-B continuation), aggregated and not,
    // both restitution laws.
    // The oblique-contact deficit's tables are truncated at 1e-10 of their largest coefficient
    // (rhs.rs, CENTRIFUGAL_TRUNCATION): with it on the bound is 1e-10, without it 1e-12.
    let n0 = KineticParams::default().initial_number_density();
    let mut worst = [0.0_f64; 2];
    for (restitution, oblique_contacts) in [
        (Restitution::Exact, ObliqueContacts::Off),
        (Restitution::Exact, ObliqueContacts::On),
        (Restitution::Series, ObliqueContacts::Auto),
    ] {
        let on = oblique_contacts == ObliqueContacts::On;
        let bound = if on { 1e-10 } else { 1e-12 };
        let p = KineticParams {
            restitution,
            oblique_contacts,
            charge_exchange: 0.05,
            ..Default::default()
        };
        let rhs = KineticRhs::new(&p).unwrap();
        let mut b = 1e-12;
        while b < 3e4 {
            for (n, t) in [(n0, 0.3), (0.3 * n0, 0.01), (0.02 * n0, 1e-5)] {
                let y = [n, t, b * t * rhs.diameter(n)];
                let fast = rhs.rhs(0.0, &y).unwrap();
                let direct = rhs.rhs_direct(&y).unwrap();
                for i in 0..3 {
                    let scale = direct[i].abs().max(1e-300);
                    let err = (fast[i] - direct[i]).abs() / scale;
                    worst[usize::from(on)] = worst[usize::from(on)].max(err);
                    assert!(
                        err < bound,
                        "{oblique_contacts:?}: B = {b}, y = {y:?}, component {i}: {fast:?} vs \
                         {direct:?}"
                    );
                }
            }
            b *= 2.7;
        }
    }
    println!(
        "worst relative difference tables vs direct: {:.1e}, with oblique contacts {:.1e}",
        worst[0], worst[1]
    );
}

#[test]
fn extreme_contact_constants_build_and_never_return_nan() {
    // Valid but extreme E, D: the tables are capped, the rest computed directly; the RHS is
    // finite or reports OutOfDomain, never NaN.
    let n0 = KineticParams::default().initial_number_density();
    for (e, d) in [(1e-6, 27.8), (278.0, 1e4), (1e12, 0.0)] {
        let p = KineticParams {
            elastic_strength: e,
            dissipative_strength: d,
            ..Default::default()
        };
        let rhs = KineticRhs::new(&p).unwrap();
        if let Ok(f) = rhs.rhs(0.0, &[n0, 0.1, 0.01]) {
            assert!(f.iter().all(|v| v.is_finite()), "E = {e}, D = {d}: {f:?}");
        }
    }
}

/// Two parameter sets differing in E, D, η and T0 (and their δ_th panels: 0 and 2).
fn instance_params(which: char) -> KineticParams {
    match which {
        'A' => KineticParams {
            charge_exchange: 0.05,
            ..Default::default()
        },
        _ => KineticParams {
            elastic_strength: 100.0,
            dissipative_strength: 50.0,
            charge_exchange_exponent: 0.5,
            initial_temperature: 1.0,
            charge_exchange: 0.05,
            ..Default::default()
        },
    }
}

/// The RHS of instance `which` on states with B = 0 … 40, as bit patterns.
fn rhs_bits(which: char, rhs: &KineticRhs) -> Vec<u64> {
    let n0 = rhs.initial_number_density();
    let mut out = Vec::new();
    for (n, t) in [(n0, 0.5), (0.2 * n0, 0.02)] {
        for b in [0.0, 1e-3, 0.3, 5.0, 40.0] {
            let y = [n, t, b * t * rhs.diameter(n)];
            let f = rhs.rhs(0.0, &y).unwrap_or_else(|e| panic!("{which}: {e}"));
            out.extend(f.iter().map(|v| v.to_bits()));
        }
    }
    out
}

fn build_and_eval(which: char) -> Vec<u64> {
    let rhs = KineticRhs::new(&instance_params(which)).unwrap();
    rhs_bits(which, &rhs)
}

/// What a fresh process running `scenario` computes: "A" or "B" alone, "AB" / "BA" built in
/// that order, "par" both from two threads at once.
fn in_fresh_process(scenario: &str) -> Vec<(char, Vec<u64>)> {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "instances_never_affect_each_other",
            "--nocapture",
            "--test-threads=1",
        ])
        .env("KINETIC_RHS_SCENARIO", scenario)
        .output()
        .unwrap();
    assert!(out.status.success(), "{scenario}: {out:?}");
    String::from_utf8_lossy(&out.stdout)
        .lines()
        // The harness may print "test … ... " on the same line first.
        .filter_map(|l| l.find("RHS ").map(|i| &l[i + 4..]))
        .map(|l| {
            let mut it = l.split_whitespace();
            let which = it.next().unwrap().chars().next().unwrap();
            (
                which,
                it.map(|h| u64::from_str_radix(h, 16).unwrap()).collect(),
            )
        })
        .collect()
}

#[test]
fn instances_never_affect_each_other() {
    // docs/kinetic-rhs-tables.md: the tables shared by the process are lazily computed
    // constants. Whatever was built before, in which order or on which thread, an instance gives
    // bit-identical numbers to one built alone in a fresh process.
    if let Ok(scenario) = std::env::var("KINETIC_RHS_SCENARIO") {
        // Child: compute the scenario, print bit patterns, let the parent judge.
        let results: Vec<(char, Vec<u64>)> = if scenario == "par" {
            let barrier = std::sync::Barrier::new(2);
            std::thread::scope(|s| {
                let handles: Vec<_> = ['A', 'B']
                    .map(|w| {
                        let barrier = &barrier;
                        s.spawn(move || {
                            barrier.wait();
                            (w, build_and_eval(w))
                        })
                    })
                    .into_iter()
                    .collect();
                handles.into_iter().map(|h| h.join().unwrap()).collect()
            })
        } else {
            scenario.chars().map(|w| (w, build_and_eval(w))).collect()
        };
        for (w, bits) in results {
            let hex: Vec<String> = bits.iter().map(|b| format!("{b:x}")).collect();
            println!("RHS {w} {}", hex.join(" "));
        }
        return;
    }
    let alone_a = in_fresh_process("A");
    let alone_b = in_fresh_process("B");
    assert_eq!(alone_a.len(), 1);
    assert_eq!(alone_b.len(), 1);
    let alone = |w: char| {
        if w == 'A' {
            &alone_a[0].1
        } else {
            &alone_b[0].1
        }
    };
    assert_ne!(alone('A'), alone('B'), "the two parameter sets must differ");
    for scenario in ["AB", "BA", "par"] {
        let got = in_fresh_process(scenario);
        assert_eq!(got.len(), 2, "{scenario}");
        for (w, bits) in &got {
            assert_eq!(bits, alone(*w), "instance {w} in scenario {scenario}");
        }
    }
    // And in this process, whatever the other tests running beside this one built.
    for w in ['B', 'A'] {
        assert_eq!(
            &build_and_eval(w),
            alone(w),
            "instance {w} in the test process"
        );
    }
}

#[test]
fn interpolation_tables_hold_on_every_delta_panel() {
    // docs/kinetic-rhs-tables.md: D_T/δ_th is tabulated on δ_th panels [0, 1.25], [1.25, 2.5],
    // …, [10, 20]; contact constants whose δ_th (monomers at T0 = 1) fall in each of them, and
    // one beyond (direct quadrature), against the direct RHS.
    // With the oblique-contact deficit (truncated tables) the bound is 1e-10, without 1e-12.
    let n0 = KineticParams::default().initial_number_density();
    let mut worst = [0.0_f64; 2];
    for (d, oblique_contacts) in [27.8, 55.0, 110.0, 220.0, 440.0, 1000.0]
        .into_iter()
        .flat_map(|d| [(d, ObliqueContacts::Off), (d, ObliqueContacts::On)])
    {
        let on = oblique_contacts == ObliqueContacts::On;
        let bound = if on { 1e-10 } else { 1e-12 };
        let p = KineticParams {
            dissipative_strength: d,
            initial_temperature: 1.0,
            charge_exchange: 0.05,
            oblique_contacts,
            ..Default::default()
        };
        let rhs = KineticRhs::new(&p).unwrap();
        for b in [0.0, 1e-9, 3e-7, 2e-6, 1e-3, 0.4, 6.0, 300.0, 5e5] {
            for (n, t) in [(n0, 1.0), (0.2 * n0, 0.05)] {
                let y = [n, t, b * t * rhs.diameter(n)];
                let fast = rhs.rhs(0.0, &y).unwrap();
                let direct = rhs.rhs_direct(&y).unwrap();
                for i in 0..3 {
                    let err = (fast[i] - direct[i]).abs() / direct[i].abs().max(1e-300);
                    worst[usize::from(on)] = worst[usize::from(on)].max(err);
                    assert!(
                        err < bound,
                        "{oblique_contacts:?}: D = {d}, B = {b}, y = {y:?}, component {i}: \
                         {fast:?} vs {direct:?}"
                    );
                }
            }
        }
    }
    println!(
        "worst relative difference tables vs direct over the δ panels: {:.1e}, with oblique \
         contacts {:.1e}",
        worst[0], worst[1]
    );
}

#[test]
fn interpolation_tables_hold_for_every_eta() {
    // docs/kinetic-rhs-tables.md: η = 0.8 has its own shared Q₂, Q₁ tables, other η in [0, 4]
    // slice the η-universal grids, larger η tabulate their own quadratures; all against the
    // direct RHS (series law: only Q₂, Q₁ differ between these instances).
    let n0 = KineticParams::default().initial_number_density();
    let mut worst = 0.0_f64;
    for eta in [0.0, 0.5, 0.8, 1.0, 1.7, 2.5, 3.99, 4.0, 5.0] {
        let p = KineticParams {
            charge_exchange_exponent: eta,
            charge_exchange: 0.05,
            restitution: Restitution::Series,
            ..Default::default()
        };
        let rhs = KineticRhs::new(&p).unwrap();
        for b in [0.0, 1e-9, 3e-7, 2e-6, 1e-3, 0.4, 6.0, 300.0, 5e5] {
            for (n, t) in [(n0, 0.3), (0.2 * n0, 0.01)] {
                let y = [n, t, b * t * rhs.diameter(n)];
                let fast = rhs.rhs(0.0, &y).unwrap();
                let direct = rhs.rhs_direct(&y).unwrap();
                for i in 0..3 {
                    let err = (fast[i] - direct[i]).abs() / direct[i].abs().max(1e-300);
                    worst = worst.max(err);
                    assert!(
                        err < 1e-12,
                        "η = {eta}, B = {b}, y = {y:?}, component {i}: {fast:?} vs {direct:?}"
                    );
                }
            }
        }
    }
    println!("worst relative difference tables vs direct over η: {worst:.1e}");
}
