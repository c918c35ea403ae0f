//! FMI inputs of the kinetic FMU through the C entry points (docs/coupling.md): inputs are set
//! in step mode and hold piecewise constant over the next step (the same numbers as the
//! library driven by hand), a bad input is refused naming the input, its value and the valid
//! range and the instance keeps its state, a parameter stays fixed in step mode, inputs are
//! part of the FMU state, a compression that would overfill the gas is refused per step, and
//! the rate outputs are the library's.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::importer::Importer;
use chargedgas::fmus::{kinetic, FMU_TYPES};
use chargedgas::kinetic::{Drive, KineticParams, KineticSim};
use chargedgas::units::{ReferenceScales, DEFAULT_D0, DEFAULT_M0, DEFAULT_V_REF};

const OK: fmi2Status = fmi2Status::OK;
const ERROR: fmi2Status = fmi2Status::Error;
use kinetic::Var;

fn scales() -> ReferenceScales {
    ReferenceScales {
        d0: DEFAULT_D0,
        m0: DEFAULT_M0,
        v_ref: DEFAULT_V_REF,
        coulomb_strength: 1.0,
    }
}

fn cs() -> Importer {
    let f = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).expect("instantiate");
    assert_eq!(f.initialize(None), OK, "{}", f.last_message());
    f
}

fn gas(f: &Importer) -> Vec<f64> {
    let (s, v) = f.get_real(&[
        Var::NStar as u32,
        Var::TemperatureStar as u32,
        Var::Dq2Star as u32,
        Var::MonomerDensityStar as u32,
    ]);
    assert_eq!(s, OK, "{}", f.last_message());
    v
}

const INPUTS: [Var; 4] = [
    Var::Heating,
    Var::ChargeRelaxation,
    Var::Dilution,
    Var::MonomerSource,
];

#[test]
fn inputs_set_in_step_mode_hold_over_the_next_step_as_the_library_driven_by_hand() {
    let s = scales();
    let h = 0.05; // s, about 10 t_ref
    let values = [2e-4, 3.0, 0.5, 1e8];
    let f = cs();
    assert_eq!(f.do_step(0.0, h), OK);
    let vrs: Vec<u32> = INPUTS.iter().map(|&v| v as u32).collect();
    assert_eq!(f.set_real(&vrs, &values), OK, "{}", f.last_message());
    assert_eq!(f.get_real(&vrs).1, values.to_vec());
    assert_eq!(f.do_step(h, h), OK, "{}", f.last_message());
    assert_eq!(f.set_real(&vrs, &[0.0; 4]), OK);
    assert_eq!(f.do_step(2.0 * h, h), OK, "{}", f.last_message());
    // By hand: the library with the reduced drive switched on for the middle step only.
    let p = KineticParams::default();
    let mut sim = KineticSim::new(&p, 0.0).unwrap();
    sim.advance_to(s.time_from_si(h)).unwrap();
    sim.set_drive(Drive {
        heating: s.specific_power_from_si(values[0]),
        charge_relaxation: s.rate_from_si(values[1]),
        dilution: s.rate_from_si(values[2]),
        monomer_source: s.volume_rate_from_si(values[3]),
        source_temperature: 1.0 / 3.0,
    })
    .unwrap();
    sim.advance_to(s.time_from_si(2.0 * h)).unwrap();
    sim.set_drive(Drive {
        source_temperature: 1.0 / 3.0,
        ..Drive::default()
    })
    .unwrap();
    sim.advance_to(s.time_from_si(3.0 * h)).unwrap();
    let st = sim.state();
    assert_eq!(
        gas(&f),
        vec![st[0], st[1], st[2], sim.monomer_density()],
        "the FMU and the library driven by hand"
    );
    // The drive did something: against an undriven run.
    let g = cs();
    assert_eq!(g.do_step(0.0, 3.0 * h), OK);
    let (a, b) = (gas(&f), gas(&g));
    assert!(a.iter().zip(&b).all(|(x, y)| x != y), "{a:?} vs {b:?}");
    // Dilution e^{-0.5·0.05} and source S·h: the monomer density, exactly.
    let rho0 = p.initial_number_density();
    let r = s.rate_from_si(0.5) * s.time_from_si(h);
    let src = s.volume_rate_from_si(1e8) * s.time_from_si(h);
    let exact = rho0 * (-r).exp() + src * (-(-r).exp_m1()) / r;
    assert!((a[3] / exact - 1.0).abs() < 1e-12, "{} vs {exact}", a[3]);
}

#[test]
fn a_bad_input_is_refused_naming_it_and_the_instance_keeps_its_state() {
    let f = cs();
    assert_eq!(f.do_step(0.0, 0.05), OK);
    assert_eq!(f.set_real(&[Var::Heating as u32], &[1.0]), OK);
    let before = gas(&f);
    for (var, bad, range) in [
        (Var::Heating, f64::NAN, "heating"),
        (Var::Heating, -1.0, "0 <= heating <= 1e12"),
        (Var::ChargeRelaxation, f64::INFINITY, "charge_relaxation"),
        (Var::Dilution, -2e12, "-1e12 <= dilution"),
        (Var::MonomerSource, -1.0, "monomer_source"),
    ] {
        assert_eq!(f.set_real(&[var as u32], &[bad]), ERROR, "{var:?} = {bad}");
        let m = f.last_message();
        assert!(
            m.contains("input") && m.contains(range) && m.contains("valid"),
            "{m}"
        );
        // The values and the state are as before; the instance steps on.
        assert_eq!(f.get_real(&[Var::Heating as u32]).1, vec![1.0]);
        assert_eq!(gas(&f), before);
    }
    // A set of several with one bad value changes none of them.
    assert_eq!(
        f.set_real(
            &[Var::ChargeRelaxation as u32, Var::Dilution as u32],
            &[2.0, f64::NAN]
        ),
        ERROR
    );
    assert_eq!(f.get_real(&[Var::ChargeRelaxation as u32]).1, vec![0.0]);
    assert_eq!(f.do_step(0.05, 0.05), OK, "{}", f.last_message());
    // Parameters stay fixed in step mode, including the coupling parameters.
    for var in [Var::Phi, Var::TSourceStar, Var::Dq20Star] {
        assert_eq!(f.set_real(&[var as u32], &[0.1]), ERROR);
        let m = f.last_message();
        assert!(m.contains("is fixed") && m.contains("only inputs"), "{m}");
    }
}

#[test]
fn a_compression_that_would_overfill_the_gas_is_refused_per_step_and_changes_nothing() {
    let f = cs();
    // phi = 0.076 e^{r t}: 0.5 after ln(6.58)/r = 1.88 s at r = 1/s.
    assert_eq!(f.set_real(&[Var::Dilution as u32], &[-1.0]), OK);
    assert_eq!(f.do_step(0.0, 1.0), OK, "{}", f.last_message());
    let before = gas(&f);
    assert_eq!(f.do_step(1.0, 1.0), ERROR);
    let m = f.last_message();
    assert!(
        m.contains("dilution = -1 1/s") && m.contains("filling fraction") && m.contains("0.5"),
        "{m}"
    );
    assert_eq!(gas(&f), before);
    assert_eq!(f.last_successful_time().1, 1.0);
    assert_eq!(f.do_step(1.0, 0.5), OK, "{}", f.last_message());
}

#[test]
fn inputs_are_part_of_the_fmu_state() {
    let f = cs();
    assert_eq!(f.set_real(&[Var::ChargeRelaxation as u32], &[4.0]), OK);
    assert_eq!(f.do_step(0.0, 0.05), OK);
    let (_, state) = f.get_state();
    let (_, bytes) = f.serialize(&state);
    assert_eq!(f.set_real(&[Var::ChargeRelaxation as u32], &[0.0]), OK);
    assert_eq!(f.do_step(0.05, 0.05), OK);
    let without = gas(&f);
    // Back to the state: the input is 4 again and the next step repeats the relaxed one.
    assert_eq!(f.set_state(&state), OK, "{}", f.last_message());
    assert_eq!(f.get_real(&[Var::ChargeRelaxation as u32]).1, vec![4.0]);
    assert_eq!(f.do_step(0.05, 0.05), OK);
    let with = gas(&f);
    assert!(with[2] < without[2], "{with:?} vs {without:?}");
    // Serialized into a fresh instance: the same.
    let g = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).unwrap();
    let (s, restored) = g.deserialize(&bytes);
    assert_eq!(s, OK, "{}", g.last_message());
    assert_eq!(g.set_state(&restored), OK, "{}", g.last_message());
    assert_eq!(g.get_real(&[Var::ChargeRelaxation as u32]).1, vec![4.0]);
    assert_eq!(g.do_step(0.05, 0.05), OK);
    assert_eq!(gas(&g), with);
    // A blob of the previous format (version 3, before inputs) is refused clearly.
    let mut old = bytes.clone();
    old[8..12].copy_from_slice(&3u32.to_le_bytes());
    let (s, _) = g.deserialize(&old);
    assert_eq!(s, ERROR);
    let m = g.last_message();
    assert!(m.contains("format version 3") && m.contains("input"), "{m}");
    f.free_state(state);
    g.free_state(restored);
}

#[test]
fn the_rate_outputs_are_the_library_rates_in_si() {
    let s = scales();
    let f = cs();
    assert_eq!(f.do_step(0.0, 2.0), OK, "{}", f.last_message());
    let (st, out) = f.get_real(&[
        Var::MonomerMassDensity as u32,
        Var::AggregationRate as u32,
        Var::CollisionRate as u32,
        Var::DissipationRate as u32,
    ]);
    assert_eq!(st, OK, "{}", f.last_message());
    let mut sim = KineticSim::new(&KineticParams::default(), 0.0).unwrap();
    sim.advance_to(s.time_from_si(2.0)).unwrap();
    let r = sim.volume_rates().unwrap();
    assert_eq!(
        out,
        vec![
            s.mass_density_to_si(sim.monomer_density()),
            s.volume_rate_to_si(r.aggregation),
            s.volume_rate_to_si(r.collisions),
            s.power_density_to_si(r.dissipation),
        ]
    );
    // Physical checks that could fail: the monomer mass density is phi·rho_grain
    // (m0/(pi d0^3/6)), charged aggregates are forming, every aggregation is a collision, and
    // the gas dissipates.
    let grain_density = DEFAULT_M0 / (std::f64::consts::PI * DEFAULT_D0.powi(3) / 6.0);
    assert!(
        (out[0] / (0.076 * grain_density) - 1.0).abs() < 1e-12,
        "{}",
        out[0]
    );
    assert!(out[1] > 0.0 && out[2] > out[1] && out[3] > 0.0, "{out:?}");
}

#[test]
fn docs_list_every_coupling_range_as_the_code_has_it() {
    let docs = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/coupling.md"))
        .expect("docs/coupling.md");
    for r in chargedgas::params::ranges::COUPLING {
        let cell = format!("| `{}` |", r.describe());
        assert!(
            docs.lines()
                .any(|l| l.starts_with(&format!("| {} |", r.name)) && l.ends_with(&cell)),
            "docs/coupling.md lacks the row of {} ending {cell}",
            r.name
        );
    }
}
