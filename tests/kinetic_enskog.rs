//! The Enskog contact value χ(φ_agg) on the collision rates of `integrals`
//! (docs/kinetic-enskog.md): Carnahan–Starling values, every rate of Eqs. 5–7 scaled by exactly
//! χ, the switch and its refusal with `table`, φ_agg = φ along a trajectory (Eq. 8), and the
//! neutral cooling sped up by χ.

use chargedgas::kinetic::{
    carnahan_starling_contact, ContactDuration, Enskog, KineticParams, KineticRhs, KineticSim,
    Restitution, Variant,
};
use chargedgas::ode::OdeSystem;

/// χ alone: without the contact-duration factor, which depends on χ through ν_E
/// (docs/kinetic-contact-duration.md; tests/kinetic_contact_duration.rs).
fn with(enskog: Enskog, p: KineticParams) -> KineticParams {
    KineticParams {
        enskog,
        contact_duration: ContactDuration::Off,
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

#[test]
fn carnahan_starling_values() {
    // (1 − φ/2)/(1 − φ)³ evaluated by hand (python3 fractions): exact rationals at 0 and 1/2.
    assert_eq!(carnahan_starling_contact(0.0), 1.0);
    assert_eq!(carnahan_starling_contact(0.5), 6.0);
    for (phi, chi) in [
        (0.013, 1.033_276_169_708_327_7),
        (0.030, 1.079_247_441_307_018),
        (0.076, 1.219_436_410_868_355_3),
        (0.137, 1.449_273_903_427_983),
    ] {
        assert!(rel(carnahan_starling_contact(phi), chi) < 1e-15, "{phi}");
    }
    // The figure: 1.219 at the default φ.
    assert!((carnahan_starling_contact(0.076) - 1.219).abs() < 5e-4);
    // Dilute limit: χ = 1 + (5/2)φ + O(φ²) (the second virial coefficient of hard spheres).
    let phi = 1e-6;
    assert!(((carnahan_starling_contact(phi) - 1.0) / phi - 2.5).abs() < 1e-4);
}

#[test]
fn auto_is_on_for_integrals_and_off_for_table_and_on_is_refused_with_table() {
    let p = KineticParams::default();
    assert_eq!(p.enskog, Enskog::Auto);
    assert!(p.effective_enskog());
    assert_eq!(p.enskog_factor(), carnahan_starling_contact(0.076));
    assert_eq!(with(Enskog::Off, p).enskog_factor(), 1.0);
    let t = KineticParams {
        variant: Variant::Table,
        ..p
    };
    assert!(!t.effective_enskog());
    assert_eq!(t.enskog_factor(), 1.0);
    assert_eq!(with(Enskog::Off, t).enskog_factor(), 1.0);
    let e = with(Enskog::On, t).validate().unwrap_err();
    assert_eq!(e.name, "enskog");
    let msg = e.to_string();
    assert!(msg.contains("table") && msg.contains("valid"), "{msg}");
    assert!(KineticRhs::new(&with(Enskog::On, t)).is_err());
    assert!(KineticSim::new(&with(Enskog::On, t), 0.0).is_err());
}

/// States of the default gas: the neutral start, and charged states at B ≈ 0.3, 1, 3, both
/// before and after aggregation (n < n0).
fn states(rhs: &KineticRhs) -> Vec<[f64; 3]> {
    let n0 = rhs.initial_number_density();
    let k = rhs.params().coulomb_strength;
    let mut out = vec![rhs.initial_state()];
    for (n, t) in [(n0, 0.3), (0.2 * n0, 0.05)] {
        for b in [0.3, 1.0, 3.0] {
            let d = (n0 / n).cbrt();
            out.push([n, t, b * t * d / k]);
        }
    }
    out
}

#[test]
fn every_rate_is_chi_times_the_dilute_rate() {
    // All terms of Eqs. 5–7 in `integrals` are collision rates (docs/kinetic-enskog.md), so the
    // whole right-hand side scales by χ: at t = 0 (neutral monomers) and at charged,
    // aggregating states; exact law and series law; tables and direct quadratures.
    for restitution in [Restitution::Auto, Restitution::Series] {
        for aggregation in [true, false] {
            let p = KineticParams {
                restitution,
                aggregation,
                charge_exchange: 0.1,
                ..Default::default()
            };
            let on = KineticRhs::new(&with(Enskog::On, p)).unwrap();
            let auto = KineticRhs::new(&with(Enskog::Auto, p)).unwrap();
            let off = KineticRhs::new(&with(Enskog::Off, p)).unwrap();
            let chi = carnahan_starling_contact(p.phi);
            assert_eq!(on.enskog_factor(), chi);
            assert_eq!(off.enskog_factor(), 1.0);
            for y in states(&off) {
                let (a, b, c) = (
                    on.rhs(0.0, &y).unwrap(),
                    off.rhs(0.0, &y).unwrap(),
                    auto.rhs(0.0, &y).unwrap(),
                );
                assert_eq!(a, c, "auto = on for integrals");
                // χ multiplies each term before they are summed: equal up to the rounding
                // of the sums (a few ulps of the largest term).
                for i in 0..3 {
                    assert!(
                        rel(a[i], chi * b[i]) <= 1e-13,
                        "{restitution:?} agg {aggregation} y {y:?} [{i}]: {} vs χ·{}",
                        a[i],
                        b[i]
                    );
                }
                // At t = 0 the neutral gas cools and charges but does not aggregate.
                if y == off.initial_state() {
                    assert!(b[1] < 0.0 && b[2] > 0.0 && b[0] == 0.0, "{b:?}");
                } else if aggregation {
                    assert!(b[0] < 0.0, "{b:?}");
                }
            }
            // The direct quadratures scale the same way (the tables are not a separate path).
            let y = states(&off)[2];
            let (a, b) = (on.rhs_direct(&y).unwrap(), off.rhs_direct(&y).unwrap());
            for i in 0..3 {
                assert!(rel(a[i], chi * b[i]) <= 1e-13, "direct [{i}]");
            }
        }
    }
}

#[test]
fn table_is_unaffected() {
    let p = KineticParams {
        variant: Variant::Table,
        ..Default::default()
    };
    let auto = KineticRhs::new(&p).unwrap();
    let off = KineticRhs::new(&with(Enskog::Off, p)).unwrap();
    assert_eq!(auto.enskog_factor(), 1.0);
    let n0 = auto.initial_number_density();
    for y in [auto.initial_state(), [n0, 0.3, 0.05], [0.5 * n0, 0.1, 0.02]] {
        assert_eq!(auto.rhs(0.0, &y).unwrap(), off.rhs(0.0, &y).unwrap());
    }
    // Haff's closed form of Table I (n0², no contact value) still is the table's solution.
    let k0 = KineticRhs::new(&KineticParams {
        coulomb_strength: 0.0,
        ..p
    })
    .unwrap();
    let h = 1e-6;
    let dtdt = (k0.haff_temperature(h).unwrap() - k0.haff_temperature(0.0).unwrap()) / h;
    let f = k0.rhs(0.0, &k0.initial_state()).unwrap();
    assert!(rel(f[1], dtdt) < 1e-5, "{} vs {dtdt}", f[1]);
}

#[test]
fn aggregate_filling_fraction_stays_phi_as_aggregates_grow() {
    // φ_agg = nπd³/6 with d from Eq. 8: n d³ = n0, so φ_agg = φ while n falls 1000×.
    let p = KineticParams {
        charge_exchange: 0.1,
        ..Default::default()
    };
    let mut sim = KineticSim::new(&p, 0.0).unwrap();
    let n0 = sim.rhs().initial_number_density();
    let mut fell = false;
    for t in [0.0, 10.0, 100.0, 1e3, 1e4, 1e5] {
        sim.advance_to(t).unwrap();
        let n = sim.state()[0];
        fell |= n < 0.5 * n0;
        let phi_agg = sim.rhs().aggregate_filling_fraction(n);
        assert!(rel(phi_agg, p.phi) < 1e-14, "t = {t}: n/n0 = {}", n / n0);
    }
    assert!(fell, "the test must reach aggregation (n < n0/2)");
}

#[test]
fn neutral_cooling_is_faster_by_chi() {
    // K = 0, restitution only: B = 0, n fixed; T(t) with Enskog = T(χt) without (χ constant).
    let p = KineticParams {
        coulomb_strength: 0.0,
        aggregation: false,
        rtol: 1e-11,
        ..Default::default()
    };
    let chi = carnahan_starling_contact(p.phi);
    let on = with(Enskog::On, p);
    let off = with(Enskog::Off, p);
    // Cooling rate at t = 0: ratio χ.
    let (rhs_on, rhs_off) = (
        KineticRhs::new(&on).unwrap(),
        KineticRhs::new(&off).unwrap(),
    );
    let y0 = rhs_off.initial_state();
    let (f_on, f_off) = (
        rhs_on.rhs(0.0, &y0).unwrap(),
        rhs_off.rhs(0.0, &y0).unwrap(),
    );
    assert!(f_on[1] < 0.0);
    assert!(rel(f_on[1] / f_off[1], chi) < 1e-15);
    // Early times: T_on(t) = T_off(χt), and T_on(t) < T_off(t).
    let t_of = |params: &KineticParams, t: f64| {
        let mut s = KineticSim::new(params, 0.0).unwrap();
        s.advance_to(t).unwrap();
        s.state()[1]
    };
    for t in [0.1, 1.0, 5.0] {
        let (a, b, c) = (t_of(&on, t), t_of(&off, chi * t), t_of(&off, t));
        assert!(rel(a, b) < 1e-8, "t = {t}: {a} vs {b}");
        assert!(a < c, "t = {t}: Enskog must cool faster ({a} vs {c})");
        // Early-time cooling rate ratio ≈ χ: (T0 − T_on)/(T0 − T_off) → χ as t → 0.
        if t == 0.1 {
            let ratio = (p.initial_temperature - a) / (p.initial_temperature - c);
            assert!((ratio / chi - 1.0).abs() < 0.01, "{ratio} vs {chi}");
        }
    }
    // Time to T0/2 is shorter by χ (bisection on each run).
    let half = |params: &KineticParams| {
        let (mut lo, mut hi) = (0.0, 1e3);
        for _ in 0..45 {
            let mid = 0.5 * (lo + hi);
            if t_of(params, mid) > 0.5 * p.initial_temperature {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let (h_on, h_off) = (half(&on), half(&off));
    assert!(rel(h_off / h_on, chi) < 1e-7, "{h_off} / {h_on} vs {chi}");
}
