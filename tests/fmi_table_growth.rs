//! The `table` variant's printed g1 < 0 below B ≈ 0.978 makes n rise above the monomer density
//! (docs/kinetic-g1-g3-sign.md): the kinetic FMU flags it as the Boolean output
//! `n_above_monomer_density` and logs one warning when it starts, so nobody reads it as
//! aggregation; `integrals` never raises it.

use chargedgas::fmi::c_types::fmi2Status;
use chargedgas::fmi::importer::Importer;
use chargedgas::fmus::{kinetic, FMU_TYPES};
use kinetic::Var;

const OK: fmi2Status = fmi2Status::OK;

/// A co-simulation instance of the default scene with `variant` (1 integrals, 2 table).
fn with_variant(variant: i32) -> Importer {
    let f = Importer::new(&FMU_TYPES, kinetic::DESCRIPTION.guid).expect("instantiate");
    assert_eq!(f.set_integer(&[Var::Variant as u32], &[variant]), OK);
    assert_eq!(f.initialize(None), OK, "{}", f.last_message());
    f
}

fn flag(f: &Importer) -> bool {
    let (s, v) = f.get_boolean(&[Var::NAboveMonomerDensity as u32]);
    assert_eq!(s, OK, "{}", f.last_message());
    v[0]
}

fn warnings(f: &Importer) -> Vec<String> {
    f.messages()
        .iter()
        .filter(|(s, c, _)| *s == fmi2Status::Warning && c == "logStatusWarning")
        .map(|(_, _, m)| m.clone())
        .collect()
}

/// m_star = monomer density / n_star.
fn m_star(f: &Importer) -> f64 {
    let (s, v) = f.get_real(&[Var::MStar as u32]);
    assert_eq!(s, OK);
    v[0]
}

#[test]
fn the_table_variant_flags_n_above_the_monomer_density_and_warns_once() {
    let f = with_variant(2);
    assert!(!flag(&f), "monomers at the start: n = n0");
    let h = 0.0478; // t* = 10 per step
    let mut t = 0.0;
    for _ in 0..20 {
        assert_eq!(f.do_step(t, h), OK, "{}", f.last_message());
        t += h;
    }
    assert!(
        m_star(&f) < 1.0,
        "the printed g1 < 0 splits aggregates: m* = {}",
        m_star(&f)
    );
    assert!(flag(&f));
    let w = warnings(&f);
    assert_eq!(w.len(), 1, "one warning, when it starts: {w:?}");
    assert!(
        w[0].contains("n_star") && w[0].contains("table") && w[0].contains("not aggregation"),
        "{}",
        w[0]
    );
}

#[test]
fn integrals_never_raises_the_flag() {
    let f = with_variant(1);
    let h = 0.478;
    let mut t = 0.0;
    for _ in 0..10 {
        assert_eq!(f.do_step(t, h), OK, "{}", f.last_message());
        t += h;
        assert!(!flag(&f));
        assert!(m_star(&f) >= 1.0);
    }
    assert!(warnings(&f).is_empty(), "{:?}", warnings(&f));
}

#[test]
fn the_flag_is_an_output_that_cannot_be_set() {
    let f = with_variant(2);
    assert_eq!(
        f.set_boolean(&[Var::NAboveMonomerDensity as u32], &[true]),
        fmi2Status::Error
    );
    assert!(
        f.last_message().contains("n_above_monomer_density"),
        "{}",
        f.last_message()
    );
}
