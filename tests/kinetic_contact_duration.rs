//! The contact-duration factor 1/(1 + ν_E τ̄_c/2) on the collision rates of `integrals`
//! (docs/kinetic-contact-duration.md): its value against an independent quadrature of the MD's
//! Hertz contact duration, its T^{2/5} scaling, every rate of Eqs. 5–7 scaled by it, the switch
//! (off restores the numbers of the model without it bit for bit) and its refusal with `table`.

use chargedgas::kinetic::{
    carnahan_starling_contact, ContactDuration, Enskog, KineticIntegrator, KineticParams,
    KineticRhs, KineticSim, ObliqueContacts, Variant,
};
use chargedgas::md::hertz_contact_duration;
use chargedgas::ode::OdeSystem;
use std::f64::consts::PI;

fn with(contact_duration: ContactDuration, p: KineticParams) -> KineticParams {
    KineticParams {
        contact_duration,
        ..p
    }
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// ⟨τ_H⟩ over flux-weighted Maxwellian impacts, density g/(2T) e^{−g²/(4T)}, with the MD's own
/// duration and no Γ function: in u = g²/(4T) the density is e^{−u} and τ_H ∝ u^{−1/10}, so
/// u = w¹⁰ makes the integrand smooth for the midpoint rule in w.
fn mean_duration_by_quadrature(e: f64, t: f64) -> f64 {
    let (steps, w_max) = (200_000, 60f64.powf(0.1));
    let h = w_max / steps as f64;
    (0..steps)
        .map(|k| {
            let w = (k as f64 + 0.5) * h;
            let u = w.powi(10);
            hertz_contact_duration(e, (4.0 * t * u).sqrt()) * (-u).exp() * 10.0 * w.powi(9) * h
        })
        .sum()
}

#[test]
fn factor_at_the_default_start_matches_the_md_contact_duration() {
    let p = KineticParams::default();
    let rhs = KineticRhs::new(&p).unwrap();
    let (n0, t0) = (rhs.initial_number_density(), p.initial_temperature);
    let chi = carnahan_starling_contact(p.phi);
    let nu_e = 4.0 * n0 * chi * (PI * t0).sqrt();
    let tau = mean_duration_by_quadrature(p.elastic_strength, t0);
    let expected = 1.0 / (1.0 + 0.5 * nu_e * tau);
    let f = rhs.contact_duration_factor(n0, t0, 1.0, chi);
    println!("nu_E {nu_e:.5}, mean tau_c {tau:.5}, factor {f:.6} (quadrature {expected:.6})");
    assert!(rel(f, expected) < 1e-9, "{f} vs {expected}");
    // The figure of the decision file: 0.912 at the default start.
    assert!((f - 0.912).abs() < 5e-4, "{f}");
    // Dilute and stiff limits: the factor tends to 1.
    let stiff = KineticRhs::new(&KineticParams {
        elastic_strength: 1e6,
        ..p
    })
    .unwrap();
    assert!(stiff.contact_duration_factor(n0, t0, 1.0, chi) > 0.995);
    assert!(rhs.contact_duration_factor(1e-6 * n0, t0, 1.0, chi) > 1.0 - 1e-6);
}

#[test]
fn factor_fades_as_t_to_the_two_fifths() {
    // ν_E ∝ √T and τ̄_c ∝ T^{−1/10}: 1/f − 1 ∝ T^{2/5}.
    let p = KineticParams::default();
    let rhs = KineticRhs::new(&p).unwrap();
    let (n0, chi) = (rhs.initial_number_density(), rhs.enskog_factor());
    let excess = |t: f64| 1.0 / rhs.contact_duration_factor(n0, t, 1.0, chi) - 1.0;
    let t0 = p.initial_temperature;
    assert!(rel(excess(0.1 * t0) / excess(t0), 0.1f64.powf(0.4)) < 1e-12);
    // Aggregates of mass m at equal T: ν_E ∝ d²/√m = m^{1/6}, τ̄_c ∝ d m^{1/10} = m^{13/30}.
    let heavy = 1.0 / rhs.contact_duration_factor(n0 / 8.0, t0, 8.0, chi) - 1.0;
    assert!(rel(heavy / excess(t0), 8f64.powf(1.0 / 6.0 + 13.0 / 30.0) / 8.0) < 1e-12);
}

#[test]
fn every_rate_carries_the_factor() {
    // Charged, aggregating states of `integrals`: each term of Eqs. 5–7 is a collision rate,
    // so on = f × off for each component and for the rates per volume.
    for (k, s, n_frac) in [(1.0, 0.05, 1.0), (1.0, 0.3, 0.5), (5.0, 0.02, 0.2)] {
        let p = KineticParams {
            coulomb_strength: k,
            charge_exchange: 0.1,
            ..Default::default()
        };
        let on = KineticRhs::new(&with(ContactDuration::On, p)).unwrap();
        let off = KineticRhs::new(&with(ContactDuration::Off, p)).unwrap();
        let n0 = on.initial_number_density();
        let y = [n_frac * n0, 0.2, s];
        let m = 1.0 / n_frac;
        let f = on.contact_duration_factor(y[0], y[1], m, on.enskog_factor());
        assert!(f < 0.99 && f > 0.5, "{f}");
        assert_eq!(off.contact_duration_factor(y[0], y[1], m, 1.2), 1.0);
        let (a, b) = (on.rhs(0.0, &y).unwrap(), off.rhs(0.0, &y).unwrap());
        for i in 0..3 {
            assert!(
                rel(a[i], f * b[i]) < 1e-13,
                "K {k}, component {i}: {a:?} vs {b:?}"
            );
        }
        let (va, vb) = (
            on.volume_rates(&y, n0).unwrap(),
            off.volume_rates(&y, n0).unwrap(),
        );
        assert!(rel(va.collisions, f * vb.collisions) < 1e-13);
        assert!(rel(va.dissipation, f * vb.dissipation) < 1e-13);
        assert!(rel(va.aggregation, f * vb.aggregation) < 1e-13);
    }
}

#[test]
fn auto_resolves_per_variant_and_on_is_refused_with_table() {
    let p = KineticParams::default();
    assert_eq!(p.contact_duration, ContactDuration::Auto);
    assert!(p.effective_contact_duration());
    assert!(!with(ContactDuration::Off, p).effective_contact_duration());
    let t = KineticParams {
        variant: Variant::Table,
        ..p
    };
    assert!(!t.effective_contact_duration());
    let e = with(ContactDuration::On, t).validate().unwrap_err();
    assert_eq!(e.name, "contact_duration");
    let msg = e.to_string();
    assert!(
        msg.contains("contact_duration") && msg.contains("table"),
        "{msg}"
    );
    assert!(KineticRhs::new(&with(ContactDuration::On, t)).is_err());
    assert!(KineticSim::new(&with(ContactDuration::On, t), 0.0).is_err());
}

/// n, T, ⟨δq²⟩ at t* = 0.5, 2, 10 of `examples/kinetic_trajectory` built from commit 8fd2239
/// (branch kinspeed2: today's evaluation of the rates, before the factor was merged with it;
/// first taken at aa1c3f2, regenerated when kinspeed2's cheaper evaluations moved the last
/// digits), `--times` 0.5 2 10 with the options in the comments. Those builds integrated with
/// Rodas5P, so the comparison runs with `integrator: Rodas5P`.
const BEFORE: [(&str, [[f64; 3]; 3]); 4] = [
    (
        "defaults",
        [
            [
                0.14514930788553354,
                0.2981914943879446,
                5.839990525348317e-5,
            ],
            [
                0.145149282010963,
                0.2208600666406175,
                0.00026765714818311696,
            ],
            [
                0.1451377530039077,
                0.0735634120548282,
                0.0011653363699816593,
            ],
        ],
    ),
    (
        "--K 0",
        [
            [
                0.14514930809980853,
                0.2981914939434673,
                5.8399103828851645e-5,
            ],
            [
                0.14514930809980853,
                0.22086002569730803,
                0.0002676233076783134,
            ],
            [
                0.14514930809980853,
                0.07355708745107621,
                0.0011636800979535468,
            ],
        ],
    ),
    (
        "--enskog off --C_dq 0.1",
        [
            [
                0.14514821560833296,
                0.30408991441976635,
                0.0046904078206619244,
            ],
            [0.1450312970779234, 0.23656560807558405, 0.02177473228744645],
            [0.12870119941590497, 0.10022244939300042, 0.0741541345994072],
        ],
    ),
    (
        "--variant table",
        [
            [
                0.14514930809981086,
                0.3266539457414082,
                7.446941116610887e-7,
            ],
            [
                0.14514930809995763,
                0.3078494548333771,
                2.8662536589306667e-6,
            ],
            [
                0.1451493081192955,
                0.23153851656964416,
                1.1916989243287742e-5,
            ],
        ],
    ),
];

#[test]
fn off_restores_the_model_without_the_factor_bit_for_bit() {
    let base = KineticParams::default();
    for (scene, expected) in BEFORE {
        let p = match scene {
            "defaults" => with(ContactDuration::Off, base),
            "--K 0" => with(
                ContactDuration::Off,
                KineticParams {
                    coulomb_strength: 0.0,
                    ..base
                },
            ),
            "--enskog off --C_dq 0.1" => with(
                ContactDuration::Off,
                KineticParams {
                    enskog: Enskog::Off,
                    charge_exchange: 0.1,
                    ..base
                },
            ),
            // `table` with `auto`: off, as the paper's model.
            _ => KineticParams {
                variant: Variant::Table,
                ..base
            },
        };
        // Rodas5P and the head-on restitution law, as the model of that commit.
        let p = KineticParams {
            integrator: KineticIntegrator::Rodas5P,
            oblique_contacts: ObliqueContacts::Off,
            ..p
        };
        let mut sim = KineticSim::new(&p, 0.0).unwrap();
        for (t, want) in [0.5, 2.0, 10.0].into_iter().zip(expected) {
            sim.advance_to(t).unwrap();
            let o = sim.observables();
            assert_eq!([o.n, o.temperature, o.dq2], want, "{scene} at t* = {t}");
        }
        // And the factor on changes them (table: cannot be switched on).
        if p.variant == Variant::Integrals {
            let mut on = KineticSim::new(&with(ContactDuration::On, p), 0.0).unwrap();
            on.advance_to(10.0).unwrap();
            let o = on.observables();
            assert!(
                o.temperature > expected[2][1],
                "{scene}: slower cooling with the factor"
            );
        }
    }
}

#[test]
fn neutral_cooling_is_slowed_by_the_factor_at_its_start() {
    let p = KineticParams {
        coulomb_strength: 0.0,
        aggregation: false,
        ..Default::default()
    };
    let (on, off) = (
        KineticRhs::new(&p).unwrap(),
        KineticRhs::new(&with(ContactDuration::Off, p)).unwrap(),
    );
    let y0 = on.initial_state();
    let f = on.contact_duration_factor(y0[0], y0[1], 1.0, on.enskog_factor());
    let (a, b) = (on.rhs(0.0, &y0).unwrap(), off.rhs(0.0, &y0).unwrap());
    assert!(a[1] < 0.0 && rel(a[1], f * b[1]) < 1e-14, "{a:?} {b:?} {f}");
}
