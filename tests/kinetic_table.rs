//! The `table` variant's rate functions against the mpmath reference of
//! `tests/reference/table_i.py` (100 digits) on the B grid of the test plan.

use chargedgas::kinetic::table::{TableFn, TableShapes};

fn reference() -> Vec<(String, f64, f64)> {
    let text = include_str!("data/table_i.csv");
    text.lines()
        .skip(1)
        .map(|line| {
            let mut it = line.split(',');
            let f = it.next().unwrap().to_string();
            let b: f64 = it.next().unwrap().parse().unwrap();
            let v: f64 = it.next().unwrap().parse().unwrap();
            (f, b, v)
        })
        .collect()
}

fn which(name: &str) -> TableFn {
    match name {
        "g1" => TableFn::G1,
        "g2" => TableFn::G2,
        "g3" => TableFn::G3,
        "g4" => TableFn::G4,
        _ => TableFn::G5,
    }
}

#[test]
fn printed_table_matches_mpmath_on_the_grid() {
    let t = TableShapes::new();
    let rows = reference();
    assert!(
        rows.len() == 4 * 12 + 5,
        "reference table incomplete: {}",
        rows.len()
    );
    let mut worst = 0.0_f64;
    for (name, b, v) in rows {
        let got = t
            .printed(which(&name), b)
            .unwrap_or_else(|| panic!("{name}({b}) undefined"));
        // Relative error; where the value vanishes (B = 0 for g1, g3, g5) an absolute bound.
        let err = if v == 0.0 {
            got.abs()
        } else {
            ((got - v) / v).abs()
        };
        println!("{name}({b:e}) = {got:.17e} ref {v:.17e} err {err:.2e}");
        worst = worst.max(err);
        assert!(
            err <= 1e-12,
            "{name}({b}) = {got:e}, reference {v:e}, error {err:e}"
        );
    }
    println!("worst relative error {worst:.2e}");
}

#[test]
fn g5_is_undefined_from_its_pole_on_and_nothing_is_nan() {
    let t = TableShapes::new();
    for b in [1.0, 1.0 + 1e-12, 1.5, 3.0] {
        assert_eq!(t.printed(TableFn::G5, b), None);
    }
    // A dense sweep: every function finite wherever it is defined.
    let mut b = 0.0;
    while b < 60.0 {
        for f in TableFn::ALL {
            if let Some(v) = t.printed(f, b) {
                assert!(v.is_finite(), "{f:?}({b})");
            } else {
                assert!(f == TableFn::G5 && b >= 1.0, "{f:?}({b}) undefined");
            }
        }
        b += if b < 3.0 { 1e-3 } else { 0.05 };
    }
    assert_eq!(t.printed(TableFn::G2, -1e-3), None);
    assert_eq!(t.printed(TableFn::G2, f64::NAN), None);
}

#[test]
fn printed_g4_is_negative_everywhere_on_the_grid() {
    // The defect of the paper's Table I (docs/kinetic-g4-sign.md): g4 < 0, so Eq. 7 as printed
    // drives <dq^2> negative from a neutral start.
    let t = TableShapes::new();
    for b in [0.0, 1e-8, 0.5, 1.0, 1.5, 2.0, 5.0, 50.0] {
        assert!(t.printed(TableFn::G4, b).unwrap() < 0.0, "g4({b})");
    }
}

#[test]
fn printed_all_agrees_with_one_by_one() {
    let t = TableShapes::new();
    let mut b = 0.0;
    while b < 8.0 {
        let all = t.printed_all(b);
        for f in TableFn::ALL {
            assert_eq!(all[f as usize], t.printed(f, b), "{f:?}({b})");
        }
        b += 0.0137;
    }
}
