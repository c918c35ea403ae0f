//! FMI inputs and coupling outputs of the MD FMU through the C entry points (docs/coupling.md,
//! "MD FMU"): inputs set in step mode hold piecewise constant over the next step (the same
//! numbers as the engine driven by hand), a bad input is refused naming the input, its value
//! and the valid range (the engine's converted to SI) and the instance keeps its state, a
//! compression that would overfill the box is refused per step before any work, inputs and the
//! interval rates are part of the FMU state, dq2_0_star starts the gas charged, and the interval
//! rates are the differences of the engine's totals over ∫V dt.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::importer::Importer;
use chargedgas::fmus::{md, FMU_TYPES};
use chargedgas::md::{Drive, MdParams, Simulation};
use chargedgas::units::{ReferenceScales, DEFAULT_D0, DEFAULT_M0, DEFAULT_V_REF};

const OK: fmi2Status = fmi2Status::OK;
const ERROR: fmi2Status = fmi2Status::Error;
use md::Var;

/// Monomers of these tests: small, so each test takes well under a second.
const N: i32 = 200;

fn scales() -> ReferenceScales {
    ReferenceScales {
        d0: DEFAULT_D0,
        m0: DEFAULT_M0,
        v_ref: DEFAULT_V_REF,
        coulomb_strength: 1.0,
    }
}

/// One reduced time unit t_ref in seconds.
fn t_ref() -> f64 {
    scales().time()
}

/// An initialized MD FMU with N monomers and the given Real parameters.
fn md_fmu(reals: &[(Var, f64)]) -> Importer {
    let f = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).expect("instantiate");
    assert_eq!(f.set_integer(&[Var::N as u32], &[N]), OK);
    for &(var, x) in reals {
        assert_eq!(f.set_real(&[var as u32], &[x]), OK, "{}", f.last_message());
    }
    assert_eq!(f.initialize(None), OK, "{}", f.last_message());
    f
}

/// The engine parameters of [`md_fmu`] with the FMU's defaults.
fn engine_params(dq2_0: f64) -> MdParams {
    MdParams {
        n_particles: N as usize,
        adaptive_time_step: true,
        initial_charge_variance: dq2_0,
        ..MdParams::default()
    }
}

/// What the tests compare: reduced T, ⟨δq²⟩, n, the box edge (m), the monomer mass density and
/// the collisions.
fn observed(f: &Importer) -> Vec<f64> {
    let (s, mut v) = f.get_real(&[
        Var::TemperatureStar as u32,
        Var::Dq2Star as u32,
        Var::NStar as u32,
        Var::BoxLength as u32,
        Var::MonomerMassDensity as u32,
    ]);
    assert_eq!(s, OK, "{}", f.last_message());
    let (s, c) = f.get_integer(&[Var::Collisions as u32]);
    assert_eq!(s, OK, "{}", f.last_message());
    v.push(f64::from(c[0]));
    v
}

const INPUTS: [Var; 4] = [
    Var::Heating,
    Var::ChargeRelaxation,
    Var::Dilution,
    Var::MonomerSource,
];

/// Reduced drive of the first test: heating 0.01 v_ref³/d0, relaxation 0.2 and dilution 0.05
/// per t_ref, a source of 2e-3 monomers per d0³ and t_ref (≈ 2.8 per unit time in this box).
const REDUCED: [f64; 4] = [0.01, 0.2, 0.05, 2e-3];

fn si_inputs() -> [f64; 4] {
    let s = scales();
    [
        REDUCED[0] * DEFAULT_V_REF.powi(2) / s.time(),
        REDUCED[1] / s.time(),
        REDUCED[2] / s.time(),
        REDUCED[3] * s.number_density() / s.time(),
    ]
}

#[test]
fn inputs_set_in_step_mode_hold_over_the_next_step_as_the_engine_driven_by_hand() {
    let s = scales();
    let h = 2.0 * t_ref();
    let values = si_inputs();
    let f = md_fmu(&[(Var::Dq20Star, 0.05)]);
    assert_eq!(f.do_step(0.0, h), OK, "{}", f.last_message());
    let vrs: Vec<u32> = INPUTS.iter().map(|&v| v as u32).collect();
    assert_eq!(f.set_real(&vrs, &values), OK, "{}", f.last_message());
    assert_eq!(f.get_real(&vrs).1, values.to_vec());
    assert_eq!(f.do_step(h, h), OK, "{}", f.last_message());
    assert_eq!(f.set_real(&vrs, &[0.0; 4]), OK);
    assert_eq!(f.do_step(2.0 * h, h), OK, "{}", f.last_message());
    // By hand: the engine with the reduced drive switched on for the middle step only.
    let mut sim = Simulation::new(&engine_params(0.05)).unwrap();
    sim.advance_to(s.time_from_si(h)).unwrap();
    let drive = Drive {
        heating: s.specific_power_from_si(values[0]),
        charge_relaxation: s.rate_from_si(values[1]),
        dilution: s.rate_from_si(values[2]),
        monomer_source: s.volume_rate_from_si(values[3]),
        source_temperature: 1.0 / 3.0,
    };
    for (x, r) in [
        drive.heating,
        drive.charge_relaxation,
        drive.dilution,
        drive.monomer_source,
    ]
    .iter()
    .zip(REDUCED)
    {
        assert!((x / r - 1.0).abs() < 1e-12, "{x} vs {r}");
    }
    sim.set_drive(drive).unwrap();
    sim.advance_to(s.time_from_si(2.0 * h)).unwrap();
    sim.set_drive(Drive::default()).unwrap();
    sim.advance_to(s.time_from_si(3.0 * h)).unwrap();
    let got = observed(&f);
    let l = sim.box_length();
    let n = sim.n_particles() as f64;
    assert_eq!(got[3], s.length_to_si(l), "box edge");
    assert_eq!(
        got[4],
        s.mass_density_to_si(n / l.powi(3)),
        "monomer mass density"
    );
    assert_eq!(got[5], sim.collisions() as f64, "collisions");
    // The drive did something: against an undriven run, and in the expected directions.
    let g = md_fmu(&[(Var::Dq20Star, 0.05)]);
    assert_eq!(g.do_step(0.0, 3.0 * h), OK);
    let undriven = observed(&g);
    assert!(sim.drive_totals().inserted >= 3, "{:?}", sim.drive_totals());
    assert!(
        got[3] > undriven[3],
        "the box expanded: {got:?} vs {undriven:?}"
    );
    assert!(
        got[1] < undriven[1],
        "the charges relaxed: {got:?} vs {undriven:?}"
    );
}

#[test]
fn a_bad_input_is_refused_naming_it_and_the_instance_keeps_its_state() {
    let f = md_fmu(&[]);
    let twin = md_fmu(&[]);
    let h = t_ref();
    for g in [&f, &twin] {
        assert_eq!(g.do_step(0.0, h), OK);
        assert_eq!(g.set_real(&[Var::Heating as u32], &[1.0]), OK);
    }
    let before = observed(&f);
    // The engine's ranges at the default scales (t_ref = 4.78 ms, v_ref = 1 m/s): dilution
    // |r*| <= 10 is |dilution| <= 10/t_ref = 2092 1/s; heating <= 1e6 v_ref^3/d0 = 2.09e8 W/kg.
    for (var, bad, expect) in [
        (Var::Heating, f64::NAN, "heating"),
        (Var::Heating, -1.0, "0 <= heating <= 1e12"),
        (Var::ChargeRelaxation, f64::INFINITY, "charge_relaxation"),
        (Var::Dilution, -2e12, "-1e12 <= dilution"),
        (Var::Dilution, 1e4, "-2092.05 <= dilution <= 2092.05 1/s"),
        (Var::Heating, 3e8, "0 <= heating <= 2.09205e8 W/kg"),
        (Var::MonomerSource, -1.0, "monomer_source"),
        (Var::MonomerSource, 1e39, "ChargedGasMD at these scales"),
    ] {
        assert_eq!(f.set_real(&[var as u32], &[bad]), ERROR, "{var:?} = {bad}");
        let m = f.last_message();
        assert!(
            m.contains("input") && m.contains(expect) && m.contains("valid"),
            "{var:?} = {bad}: {m}"
        );
        assert_eq!(f.get_real(&[Var::Heating as u32]).1, vec![1.0]);
        assert_eq!(observed(&f), before);
    }
    // A set of several with one bad value changes none of them.
    assert_eq!(
        f.set_real(
            &[Var::ChargeRelaxation as u32, Var::Dilution as u32],
            &[2.0, 1e5]
        ),
        ERROR
    );
    assert_eq!(f.get_real(&[Var::ChargeRelaxation as u32]).1, vec![0.0]);
    // The instance steps on exactly as the twin that never saw the bad values.
    for g in [&f, &twin] {
        assert_eq!(g.do_step(h, h), OK, "{}", g.last_message());
    }
    assert_eq!(observed(&f), observed(&twin));
    // Parameters stay fixed in step mode, including the coupling parameters.
    for var in [Var::Phi, Var::TSourceStar, Var::Dq20Star] {
        assert_eq!(f.set_real(&[var as u32], &[0.1]), ERROR);
        let m = f.last_message();
        assert!(m.contains("is fixed") && m.contains("only inputs"), "{m}");
    }
}

#[test]
fn dq2_0_star_starts_the_gas_charged_within_the_engines_range() {
    let f = md_fmu(&[(Var::Dq20Star, 0.3), (Var::K, 0.0)]);
    let (_, v) = f.get_real(&[Var::Dq2Star as u32]);
    assert!((v[0] / 0.3 - 1.0).abs() < 1e-6, "{}", v[0]);
    // The contract allows 1e12, the engine 1e4 (charge-grid sums): refused naming dq2_0_star.
    let g = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).unwrap();
    assert_eq!(g.set_real(&[Var::Dq20Star as u32], &[1e5]), ERROR);
    let m = g.last_message();
    assert!(
        m.contains("dq2_0_star = 100000") && m.contains("<= 10000"),
        "{m}"
    );
}

#[test]
fn a_compression_that_would_overfill_the_box_is_refused_per_step_and_changes_nothing() {
    // phi = 0.2 e^{t*} under r* = -1: 0.3 after ln 1.5 = 0.405 time units.
    let f = md_fmu(&[(Var::Phi, 0.2), (Var::K, 0.0)]);
    let rate = -1.0 / t_ref();
    assert_eq!(f.set_real(&[Var::Dilution as u32], &[rate]), OK);
    let before = observed(&f);
    assert_eq!(f.do_step(0.0, t_ref()), ERROR);
    let m = f.last_message();
    assert!(
        m.contains("input dilution = -209.2") && m.contains("phi") && m.contains("0.3"),
        "{m}"
    );
    assert_eq!(observed(&f), before);
    assert_eq!(f.do_step(0.0, 0.2 * t_ref()), OK, "{}", f.last_message());
    // Already above 0.3: the input itself is refused, naming it.
    let g = md_fmu(&[(Var::Phi, 0.35), (Var::K, 0.0)]);
    for var in [Var::Dilution, Var::MonomerSource] {
        let x = if var == Var::Dilution { rate } else { 1.0 };
        assert_eq!(g.set_real(&[var as u32], &[x]), ERROR);
        let m = g.last_message();
        assert!(m.contains("exceeds 0.3") && m.contains("input"), "{m}");
    }
    assert_eq!(g.do_step(0.0, t_ref()), OK, "{}", g.last_message());
}

fn rates(f: &Importer) -> Vec<f64> {
    let (s, v) = f.get_real(&[
        Var::AggregationRate as u32,
        Var::CollisionRate as u32,
        Var::DissipationRate as u32,
    ]);
    assert_eq!(s, OK, "{}", f.last_message());
    v
}

#[test]
fn inputs_and_interval_rates_are_part_of_the_fmu_state() {
    let h = t_ref();
    let f = md_fmu(&[(Var::Dq20Star, 0.05)]);
    let values = si_inputs();
    let vrs: Vec<u32> = INPUTS.iter().map(|&v| v as u32).collect();
    assert_eq!(f.set_real(&vrs, &values), OK);
    assert_eq!(f.do_step(0.0, h), OK);
    let saved_rates = rates(&f);
    let (_, state) = f.get_state();
    let (_, bytes) = f.serialize(&state);
    assert_eq!(f.set_real(&vrs, &[0.0; 4]), OK);
    assert_eq!(f.do_step(h, h), OK);
    let without = observed(&f);
    // Back to the state: the inputs and the last interval's rates are back, and the next step
    // repeats the driven one.
    assert_eq!(f.set_state(&state), OK, "{}", f.last_message());
    assert_eq!(f.get_real(&vrs).1, values.to_vec());
    assert_eq!(rates(&f), saved_rates);
    assert_eq!(f.do_step(h, h), OK);
    let with = observed(&f);
    assert_ne!(with, without);
    // Serialized into a fresh instance: the same, bit for bit.
    let g = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).unwrap();
    let (s, restored) = g.deserialize(&bytes);
    assert_eq!(s, OK, "{}", g.last_message());
    assert_eq!(g.set_state(&restored), OK, "{}", g.last_message());
    assert_eq!(g.get_real(&vrs).1, values.to_vec());
    assert_eq!(rates(&g), saved_rates);
    assert_eq!(g.do_step(h, h), OK);
    assert_eq!(observed(&g), with);
    f.free_state(state);
    g.free_state(restored);
}

#[test]
fn interval_rates_are_the_engine_totals_over_the_volume_time() {
    let s = scales();
    let h = 5.0 * t_ref();
    // A source (new aggregates) and a dilution (∫V dt), paper contacts, Coulomb on.
    let f = md_fmu(&[]);
    // Before the first step there is no interval: every rate reads 0; the mass density is
    // phi times the grain density.
    assert_eq!(rates(&f), vec![0.0; 3]);
    let grain = DEFAULT_M0 / (std::f64::consts::PI * DEFAULT_D0.powi(3) / 6.0);
    let rho = observed(&f)[4];
    assert!((rho / (0.076 * grain) - 1.0).abs() < 1e-12, "{rho}");
    let source = 4e-3 * s.number_density() / s.time();
    let dilution = 0.02 / s.time();
    assert_eq!(
        f.set_real(
            &[Var::MonomerSource as u32, Var::Dilution as u32],
            &[source, dilution]
        ),
        OK
    );
    assert_eq!(f.do_step(0.0, h), OK, "{}", f.last_message());
    let count = |f: &Importer| -> (f64, f64, f64, f64) {
        let o = observed(f);
        let (_, a) = f.get_integer(&[Var::NAgg as u32]);
        let l = o[3];
        // collisions, aggregates, monomers, volume (m3)
        (
            o[5],
            f64::from(a[0]),
            o[4] * l.powi(3) / DEFAULT_M0,
            l.powi(3),
        )
    };
    let (c1, a1, n1, v1) = count(&f);
    assert_eq!(f.do_step(h, h), OK, "{}", f.last_message());
    let (c2, a2, n2, v2) = count(&f);
    let r = rates(&f);
    // ∫V dt over an exponentially growing box: h (V2 − V1)/ln(V2/V1).
    let vt = h * (v2 - v1) / (v2 / v1).ln();
    assert!(
        (v2 / v1).ln() / (dilution * h) - 1.0 < 1e-6,
        "the box follows e^(r t)"
    );
    let expect = [(a1 + (n2 - n1).round() - a2) / vt, (c2 - c1) / vt];
    assert!(n2 - n1 >= 3.0, "the source inserted {} monomers", n2 - n1);
    assert!(c2 > c1, "no collisions");
    for (got, want) in r.iter().zip(expect) {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs().max(1e-300),
            "{got} vs {want}"
        );
    }
    // Paper contacts dissipate.
    assert!(r[2] > 0.0 && r[2].is_finite(), "{r:?}");
}

#[test]
fn docs_list_the_md_engine_ranges_as_the_code_has_them() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/coupling.md"))
        .expect("docs/coupling.md");
    for r in chargedgas::params::ranges::MD_DRIVE {
        let cell = format!("| `{}` |", r.describe());
        assert!(
            docs.lines().any(|l| l.contains(&cell)),
            "docs/coupling.md lacks the MD engine range {cell}"
        );
    }
}

#[test]
fn a_state_whose_inputs_disagree_with_its_md_drive_is_refused() {
    // The inputs live in the FMI part of the state and, converted, in the MD blob's drive:
    // change only the former (resealed) and the restore refuses, naming both.
    let f = md_fmu(&[]);
    let dilution = 5.0 / t_ref() * 0.01; // r* = 0.05, a value no other field holds
    assert_eq!(f.set_real(&[Var::Dilution as u32], &[dilution]), OK);
    assert_eq!(f.do_step(0.0, t_ref()), OK);
    let (_, state) = f.get_state();
    let (_, mut bytes) = f.serialize(&state);
    let at = bytes
        .windows(8)
        .position(|w| w == dilution.to_le_bytes())
        .expect("the input in the parameter block");
    bytes[at..at + 8].copy_from_slice(&(2.0 * dilution).to_le_bytes());
    let n = bytes.len() - 8;
    let sum = chargedgas::fmi::instance::checksum(&bytes[..n]);
    bytes[n..].copy_from_slice(&sum.to_le_bytes());
    let g = Importer::new(&FMU_TYPES, md::DESCRIPTION.guid).unwrap();
    let (s, _) = g.deserialize(&bytes);
    assert_eq!(
        s, ERROR,
        "a state whose inputs disagree with its drive was accepted"
    );
    let m = g.last_message();
    assert!(m.contains("drive") && m.contains("inputs"), "{m}");
    f.free_state(state);
}
