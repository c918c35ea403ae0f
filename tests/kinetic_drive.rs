//! The external drives of the kinetic model (two-way coupling, docs/coupling.md) against closed
//! forms: charge relaxation alone, dilution alone, the monomer source alone, heating against
//! restitutive cooling; the zero drive reproduces the undriven model bit for bit; a drive that
//! would leave the domain is refused before any work.

use chargedgas::kinetic::sim::{initial_mean_free_time, LogCoordinates, LogTime};
use chargedgas::kinetic::{
    ContactDuration, Drive, KineticError, KineticParams, KineticRhs, KineticSim, Restitution,
};
use chargedgas::ode::{Integrator, Settings, Tolerances};
use std::f64::consts::PI;

/// Restitution only, no Coulomb (B = 0): the drive's terms are the only change of n and
/// ⟨δq²⟩.
fn neutral_restitution_only() -> KineticParams {
    KineticParams {
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        aggregation: false,
        ..Default::default()
    }
}

fn driven(params: &KineticParams, dq2_0: f64, drive: Drive) -> KineticSim {
    let mut sim = KineticSim::with_initial_charge(params, 0.0, dq2_0).unwrap();
    sim.set_drive(drive).unwrap();
    sim
}

#[test]
fn charge_relaxation_alone_decays_as_exp_minus_2rt() {
    // K = 0 and C_dq = 0: no exchange and no aggregation (B = 0), so d<dq2>/dt = −2k<dq2>.
    let p = KineticParams {
        coulomb_strength: 0.0,
        charge_exchange: 0.0,
        ..Default::default()
    };
    let (dq2_0, k) = (0.7, 0.013);
    let mut sim = driven(
        &p,
        dq2_0,
        Drive {
            charge_relaxation: k,
            ..Default::default()
        },
    );
    let mut worst: f64 = 0.0;
    for t in [1.0, 10.0, 50.0, 200.0] {
        sim.advance_to(t).unwrap();
        let exact = dq2_0 * (-2.0 * k * t).exp();
        worst = worst.max((sim.state()[2] / exact - 1.0).abs());
    }
    assert!(worst < 1e-6, "relative error {worst:e}");
    // Without the relaxation the variance stays.
    let mut still = driven(&p, dq2_0, Drive::default());
    still.advance_to(200.0).unwrap();
    assert_eq!(still.state()[2], dq2_0);
}

#[test]
fn dilution_alone_thins_n_as_exp_minus_rt_and_cools_adiabatically() {
    let p = neutral_restitution_only();
    let r = 2e-3;
    let drive = Drive {
        dilution: r,
        ..Default::default()
    };
    let mut sim = driven(&p, 0.0, drive);
    let mut undiluted = driven(&p, 0.0, Drive::default());
    let n0 = p.initial_number_density();
    for t in [1.0, 30.0, 300.0, 1000.0] {
        sim.advance_to(t).unwrap();
        undiluted.advance_to(t).unwrap();
        let exact = n0 * (-r * t).exp();
        let n = sim.state()[0];
        assert!(
            (n / exact - 1.0).abs() < 1e-6,
            "t = {t}: n = {n}, exact {exact}"
        );
        let rho = sim.monomer_density();
        assert!((rho / exact - 1.0).abs() < 1e-13, "t = {t}: rho = {rho}");
        // Expansion adds the adiabatic cooling and slows the collisional one (n falls): the
        // temperature departs from the undiluted one (the elastic run below isolates the
        // adiabatic term).
        assert!(sim.state()[1] != undiluted.state()[1]);
    }
    // Without collisions (elastic, D = 0: no restitutive loss) T follows the adiabatic term
    // alone: T = T0 e^{−2rt/3}.
    let elastic = KineticParams {
        dissipative_strength: 0.0,
        ..p
    };
    let mut sim = driven(&elastic, 0.0, drive);
    sim.advance_to(500.0).unwrap();
    let exact = p.initial_temperature * (-2.0 / 3.0 * r * 500.0).exp();
    let t = sim.state()[1];
    assert!((t / exact - 1.0).abs() < 1e-6, "T = {t}, exact {exact}");
}

#[test]
fn monomer_source_alone_grows_the_monomer_density_as_s_t() {
    let p = neutral_restitution_only();
    let s = 1e-5;
    let t_s = 0.25;
    let mut sim = driven(
        &p,
        0.0,
        Drive {
            monomer_source: s,
            source_temperature: t_s,
            ..Default::default()
        },
    );
    let n0 = p.initial_number_density();
    for t in [10.0, 100.0, 1000.0] {
        sim.advance_to(t).unwrap();
        let exact = n0 + s * t;
        assert!((sim.monomer_density() / exact - 1.0).abs() < 1e-14);
        // Without aggregation every monomer is an aggregate: n grows the same.
        assert!(
            (sim.state()[0] / exact - 1.0).abs() < 1e-6,
            "n = {}",
            sim.state()[0]
        );
    }
    // Elastic gas: mixing alone, d(nT)/dt = S T_s gives nT = n0 T0 + S T_s t.
    let elastic = KineticParams {
        dissipative_strength: 0.0,
        ..p
    };
    let mut sim = driven(
        &elastic,
        0.0,
        Drive {
            monomer_source: s,
            source_temperature: t_s,
            ..Default::default()
        },
    );
    let t = 2000.0;
    sim.advance_to(t).unwrap();
    let n = n0 + s * t;
    let exact = (n0 * p.initial_temperature + s * t_s * t) / n;
    assert!((sim.state()[1] / exact - 1.0).abs() < 1e-6);
}

#[test]
fn heating_against_restitutive_cooling_reaches_the_closed_form_steady_temperature() {
    // Series restitution, B = 0, no aggregation: (2/3) h = −(2/3) ė_res/n with
    // ė_res = −2χπ n² T^{3/2} (10/21) C_ε (2√T)^{1/5} S_T(0), S_T(0) = (2/√π) Γ(3.1):
    // T_ss^{1.6} = h / (2χπ n (10/21) C_ε 2^{0.2} S_T(0)).
    // The closed form is that of instantaneous collisions (no contact-duration factor).
    let p = KineticParams {
        restitution: Restitution::Series,
        contact_duration: ContactDuration::Off,
        ..neutral_restitution_only()
    };
    let h = 1e-3;
    let mut sim = driven(
        &p,
        0.0,
        Drive {
            heating: h,
            ..Default::default()
        },
    );
    let c_eps = sim.series_coefficient();
    let n = p.initial_number_density();
    let s_t0 = 2.0 / PI.sqrt() * libm::tgamma(3.1);
    let chi = p.enskog_factor();
    let t_ss =
        (h / (2.0 * chi * PI * n * (10.0 / 21.0) * c_eps * 0.2f64.exp2() * s_t0)).powf(1.0 / 1.6);
    sim.advance_to(1e5).unwrap();
    let t = sim.state()[1];
    assert!((t / t_ss - 1.0).abs() < 1e-6, "T = {t}, closed form {t_ss}");
    // Cooling alone goes far below it.
    let mut cooling = driven(&p, 0.0, Drive::default());
    cooling.advance_to(1e5).unwrap();
    assert!(cooling.state()[1] < 0.1 * t_ss);
}

#[test]
fn the_zero_drive_integrates_exactly_the_undriven_system() {
    // KineticSim (with its drive-aware system) against the plain LogTime of LogCoordinates
    // that the work-precision benches integrate: bit for bit at the default parameters.
    let p = KineticParams::default();
    let mut sim = KineticSim::new(&p, 0.0).unwrap();
    sim.set_drive(Drive::default()).unwrap();
    let rhs = KineticRhs::new(&p).unwrap();
    let system = LogTime {
        system: LogCoordinates(&rhs),
        time_scale: initial_mean_free_time(&p),
    };
    let rtol = p.rtol;
    let tolerances = Tolerances::new(
        rtol,
        [
            rtol,
            rtol,
            rtol * chargedgas::kinetic::sim::DQ2_ATOL_PER_RTOL,
        ],
    )
    .unwrap();
    let settings = Settings {
        method: p.integrator.method(),
        max_steps_per_call: chargedgas::kinetic::sim::MAX_STEPS_PER_CALL,
        ..Settings::default()
    };
    let mut plain = Integrator::with_settings(
        0.0,
        LogCoordinates::to_z(&rhs.initial_state()),
        tolerances,
        settings,
    )
    .unwrap();
    for t in [1.0, 100.0, 1e4] {
        sim.advance_to(t).unwrap();
        plain.advance_to(&system, system.s_of(0.0, t)).unwrap();
        assert_eq!(sim.state(), LogCoordinates::from_z(&plain.y()), "t = {t}");
        assert_eq!(sim.monomer_density(), p.initial_number_density());
    }
}

#[test]
fn a_compression_past_phi_half_is_refused_before_any_work() {
    let p = neutral_restitution_only();
    let mut sim = driven(
        &p,
        0.0,
        Drive {
            dilution: -0.01,
            ..Default::default()
        },
    );
    sim.advance_to(10.0).unwrap();
    let before = (sim.time(), sim.state(), sim.monomer_density());
    // phi = 0.076 e^{0.01 t}: 0.5 at t = 188.
    let e = sim
        .advance_to(400.0)
        .expect_err("compression past phi = 0.5");
    assert!(matches!(e, KineticError::Drive(_)), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("dilution") && msg.contains("0.5"), "{msg}");
    assert_eq!((sim.time(), sim.state(), sim.monomer_density()), before);
    sim.advance_to(150.0).unwrap();
    let phi = PI * sim.monomer_density() / 6.0;
    assert!((phi / (0.076 * (0.01f64 * 150.0).exp()) - 1.0).abs() < 1e-12);
}

#[test]
fn bad_drives_and_initial_charges_are_refused_by_name() {
    let mut sim = KineticSim::new(&KineticParams::default(), 0.0).unwrap();
    for (drive, name) in [
        (
            Drive {
                heating: -1.0,
                ..Default::default()
            },
            "heating",
        ),
        (
            Drive {
                charge_relaxation: f64::NAN,
                ..Default::default()
            },
            "charge_relaxation",
        ),
        (
            Drive {
                dilution: f64::INFINITY,
                ..Default::default()
            },
            "dilution",
        ),
        (
            Drive {
                monomer_source: -1e-9,
                ..Default::default()
            },
            "monomer_source",
        ),
    ] {
        let e = sim.set_drive(drive).expect_err(name).to_string();
        assert!(e.contains(name) && e.contains("valid"), "{e}");
    }
    assert_eq!(*sim.rhs().drive(), Drive::default());
    for bad in [-1e-3, f64::NAN] {
        let e = KineticSim::with_initial_charge(&KineticParams::default(), 0.0, bad)
            .expect_err("bad dq2_0")
            .to_string();
        assert!(e.contains("dq2_0_star"), "{e}");
    }
}
