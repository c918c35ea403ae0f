//! The overlap limit (docs/md-overlap-limit.md): an advance stops with `MdError::Overlap` as
//! soon as a contact goes deeper than `MAX_OVERLAP` diameters (spheres passing through each
//! other) or a pair of opposite charges falls past its barrier (Coulomb collapse), naming the
//! pair and the reason. Below the limit nothing changes.

use chargedgas::md::contact::{collapsing, COLLAPSE_ONSET, MAX_OVERLAP};
use chargedgas::md::{MdError, MdParams, Particles, Simulation};

const E: f64 = 278.0;

/// Two neutral spheres in a box of edge 6 approaching head-on at relative speed `g`, elastic.
fn head_on(g: f64) -> Simulation {
    let params = MdParams {
        n_particles: 2,
        phi: 2.0 * std::f64::consts::PI / (6.0 * 216.0),
        elastic_strength: E,
        dissipative_strength: 0.0,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        time_step: Some(1e-4),
        ..Default::default()
    };
    let particles = Particles {
        pos: [vec![2.4, 3.6], vec![3.0, 3.0], vec![3.0, 3.0]],
        vel: [vec![g / 2.0, -g / 2.0], vec![0.0, 0.0], vec![0.0, 0.0]],
        q: vec![0.0, 0.0],
    };
    Simulation::with_particles(&params, particles).unwrap()
}

/// Relative speed at which an elastic Hertz pair (m_eff = 1/2) reaches overlap ξ:
/// (2/5) E ξ^{5/2} = m_eff g²/2.
fn speed_for_overlap(xi: f64) -> f64 {
    (4.0 * 0.4 * E * xi.powf(2.5)).sqrt()
}

#[test]
fn a_collision_just_below_the_limit_runs_and_one_above_it_is_refused() {
    let below = speed_for_overlap(0.95 * MAX_OVERLAP);
    let mut sim = head_on(below);
    // The contact lasts ≈ 0.14 from t ≈ 0.01; the pair meets again through the box at ≈ 0.4.
    sim.advance_to(0.3)
        .expect("a contact below the limit is accepted");
    assert!(
        sim.collisions() == 1 && sim.contacts() == 0,
        "the pair bounced"
    );

    let above = speed_for_overlap(1.05 * MAX_OVERLAP);
    let err = head_on(above).advance_to(0.3).unwrap_err();
    match err {
        MdError::Overlap {
            xi, monomers, step, ..
        } => {
            assert!(xi > MAX_OVERLAP && xi < 1.05 * MAX_OVERLAP, "xi = {xi}");
            assert_eq!(monomers, (0, 1));
            assert!(step > 0);
        }
        other => panic!("expected an overlap error, got {other}"),
    }
    let message = err.to_string();
    assert!(
        message.contains("too energetic") && message.contains("raise E"),
        "{message}"
    );
}

#[test]
fn coulomb_collapse_of_opposite_charges_stops_the_advance_with_the_reason() {
    // Ten times the paper's C_dq: charges of several q_ref within t* ≈ 1, and opposite ones
    // that fall into each other (without the limit T jumps from 0.27 to 1e59 at t* ≈ 1.4).
    let params = MdParams {
        n_particles: 2000,
        charge_exchange: 1.0,
        threads: 1,
        seed: 1,
        ..Default::default()
    };
    let mut sim = Simulation::new(&params).unwrap();
    let err = sim.advance_to(3.0).unwrap_err();
    let MdError::Overlap {
        xi,
        charges: (q_i, q_j),
        coulomb_strength,
        elastic_strength,
        ..
    } = err
    else {
        panic!("expected an overlap error, got {err}");
    };
    assert!(xi > COLLAPSE_ONSET && xi < MAX_OVERLAP, "xi = {xi}");
    assert!(q_i * q_j < 0.0, "opposite charges: {q_i}, {q_j}");
    assert!(collapsing(elastic_strength, coulomb_strength, xi, q_i, q_j));
    // Stopped at once: the gas is still at its ordinary temperature.
    assert!(sim.temperature() < 1.0, "T = {}", sim.temperature());
    assert!(sim.time() < 3.0);
    let message = err.to_string();
    assert!(message.contains("lower C_dq or K"), "{message}");
}

#[test]
fn soft_neutral_contacts_may_overlap_deeply() {
    // E = 27.8, ten times softer than the paper's: the fast collisions at T0 = 1/3 reach
    // overlaps of 0.5 and more, which the model still describes without charges.
    let params = MdParams {
        n_particles: 2000,
        elastic_strength: 27.8,
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        threads: 1,
        seed: 3,
        ..Default::default()
    };
    let mut sim = Simulation::new(&params).unwrap();
    sim.advance_to(2.0).expect("no pair passes through another");
    assert!(sim.collisions() > 1000);
}
