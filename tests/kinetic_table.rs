//! The `table` variant's rate functions against the mpmath reference of
//! `tests/reference/table_i.py` (100 digits) on the B grid of the test plan.

use chargedgas::kinetic::table::{TableFn, TableShapes};

/// Where g5 switches from its ln-w panels to the series of h (src/kinetic/table.rs, 1 − 0.76/16).
const G5_SWITCH: f64 = 1.0 - 0.76 / 16.0;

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

/// Reference values at 200 digits, rounded to the nearest double (tests/reference/table_i.py's
/// `value`, run with mp.dps = 200 on these B): the table's panels, its switch points, the removable points and the g5 pole.
/// (function, B, value)
const MPMATH: &[(usize, f64, f64)] = &[
    (1, 0.25, -0.023445594827256794),
    (1, 0.3, -0.029029430791124248),
    (1, 0.5, -0.04227508371108319),
    (1, 0.7, -0.03695248439190124),
    (1, 0.9, -0.013441657638040623),
    (1, 0.95, -0.005046360922792367),
    (1, 0.978, 5.30671935674256e-05),
    (1, 0.99, 0.0023229931613979312),
    (1, 0.999, 0.004058045430433604),
    (1, 0.99999999, 0.004252537024754428),
    (1, 1.0, 0.004252538971392832),
    (1, 1.00000001, 0.004252540918031247),
    (1, 1.001, 0.0044473729735390035),
    (1, 1.05, 0.014402659772478149),
    (1, 1.2, 0.049450992206728335),
    (1, 1.5, 0.13606467664772193),
    (1, 1.8, 0.23776142294363756),
    (1, 1.99, 0.3070536961215991),
    (1, 1.99999999, 0.31077462692467),
    (1, 2.0, 0.31077463064877675),
    (1, 2.00000001, 0.3107746343728835),
    (1, 2.01, 0.31450186048068435),
    (1, 2.3, 0.4247264425908207),
    (1, 3.0, 0.6963930700197565),
    (1, 4.0, 1.068035303303243),
    (1, 7.0, 1.9619595715468674),
    (1, 12.0, 2.899919470139585),
    (1, 15.9, 3.3689909418997908),
    (2, 0.25, 1.569843939043507),
    (2, 0.3, 1.5692440842207216),
    (2, 0.5, 1.5650419070336659),
    (2, 0.7, 1.5579405958949313),
    (2, 0.9, 1.5482312388093915),
    (2, 0.95, 1.5454464566673425),
    (2, 0.978, 1.5438302803196415),
    (2, 0.99, 1.5431255803955994),
    (2, 0.999, 1.5425923965792516),
    (2, 0.99999999, 1.542532910084593),
    (2, 1.0, 1.5425329094894786),
    (2, 1.00000001, 1.5425329088943642),
    (2, 1.001, 1.54247337371637),
    (2, 1.05, 1.5394976435406693),
    (2, 1.2, 1.529729927243616),
    (2, 1.5, 1.5077823514262845),
    (2, 1.8, 1.4835866862339646),
    (2, 1.99, 1.4675233294987036),
    (2, 1.99999999, 1.4666666675238096),
    (2, 2.0, 1.4666666666666666),
    (2, 2.00000001, 1.4666666658095238),
    (2, 2.01, 1.4658090514323654),
    (2, 2.3, 1.440618897728316),
    (2, 3.0, 1.3791288818333347),
    (2, 4.0, 1.2948326506374341),
    (2, 7.0, 1.087718033742738),
    (2, 12.0, 0.8629973834703688),
    (2, 15.9, 0.7479784045787553),
    (3, 0.25, 0.019465223547414846),
    (3, 0.3, 0.0318601280013293),
    (3, 0.5, 0.12009698875466718),
    (3, 0.7, 0.2726961517696181),
    (3, 0.9, 0.4862882434405914),
    (3, 0.95, 0.548434632133701),
    (3, 0.978, 0.5846685230113852),
    (3, 0.99, 0.6005049823179123),
    (3, 0.999, 0.6125019476271787),
    (3, 0.99999999, 0.6138412235026479),
    (3, 1.0, 0.6138412369018175),
    (3, 1.00000001, 0.6138412503009869),
    (3, 1.001, 0.6151817812013275),
    (3, 1.05, 0.6823854277653317),
    (3, 1.2, 0.9056261578479063),
    (3, 1.5, 1.4209143526873986),
    (3, 1.8, 2.009354535642707),
    (3, 1.99, 2.411347840809898),
    (3, 1.99999999, 2.433037259311554),
    (3, 2.0, 2.4330372810258396),
    (3, 2.00000001, 2.433037302740125),
    (3, 2.01, 2.4547762454269293),
    (3, 2.3, 3.104644831694265),
    (3, 3.0, 4.784740310331542),
    (3, 4.0, 7.320328154839511),
    (3, 7.0, 15.0090264056157),
    (3, 12.0, 27.146641268172644),
    (3, 15.9, 36.11295773154207),
    (4, 0.25, -0.39473344287133855),
    (4, 0.3, -0.3954049627953257),
    (4, 0.5, -0.3982072543420957),
    (4, 0.7, -0.40067021451884177),
    (4, 0.9, -0.4024588697292536),
    (4, 0.95, -0.40278687881581393),
    (4, 0.978, -0.40294942623380303),
    (4, 0.99, -0.40301445450080514),
    (4, 0.999, -0.4030614048937392),
    (4, 0.99999999, -0.403066525334273),
    (4, 1.0, -0.40306652538538174),
    (4, 1.00000001, -0.4030665254364905),
    (4, 1.001, -0.4030716266462365),
    (4, 1.05, -0.4032981170213725),
    (4, 1.2, -0.40371132053565),
    (4, 1.5, -0.4033677097418616),
    (4, 1.8, -0.401701779361645),
    (4, 1.99, -0.4000947603871695),
    (4, 1.99999999, -0.4000000000952381),
    (4, 2.0, -0.4),
    (4, 2.00000001, -0.3999999999047619),
    (4, 2.01, -0.39990428722699417),
    (4, 2.3, -0.39675320757681665),
    (4, 3.0, -0.38699192356706164),
    (4, 4.0, -0.3705478274764984),
    (4, 7.0, -0.32194464316309945),
    (4, 12.0, -0.261944302558831),
    (4, 15.9, -0.22941060513524547),
    (5, 0.25, 0.08667140060572197),
    (5, 0.3, 0.11646471778138642),
    (5, 0.5, 0.38729763307052073),
    (5, 0.7, 1.8788389148944167),
    (5, 0.8, 5.966880735375384),
    (5, 0.85, 13.115631784854328),
    (5, 0.9, 38.63026158656993),
    (5, 0.95, 233.15502800630622),
    (5, 0.953, 273.2061293719171),
    (5, 0.96, 412.53522545597286),
    (5, 0.97, 857.6731420009505),
    (5, 0.977, 1681.3163225148176),
    (5, 0.98, 2393.5232812364834),
    (5, 0.985, 4944.460355696258),
    (5, 0.988, 8670.250677408003),
    (5, 0.99, 13711.197799628277),
    (5, 0.995, 78049.99960519248),
    (5, 0.999, 4385023.468844743),
    (5, 0.999999, 138839918257429.7),
    (5, 0.9999999999, 1.3884006308089634e+24),
    (5, 0.99999999999999, 1.39117909854734e+34),
    (5, 0.9999999999999999, 1.0690285840649666e+39),
];

/// Largest |g| over B in [0, 16] (g1 … g4) resp. the value itself: the scale of an absolute
/// error where g crosses zero (g1 at B = 0.978).
fn scale(f: TableFn, b: f64, v: f64) -> f64 {
    let t = TableShapes::new();
    let local = (0..=64)
        .map(|k| {
            t.reference(f, b * (0.5 + k as f64 / 64.0))
                .unwrap_or(0.0)
                .abs()
        })
        .fold(0.0, f64::max);
    if f == TableFn::G5 {
        v.abs()
    } else {
        local.max(v.abs())
    }
}

#[test]
fn tables_match_mpmath_near_the_pole_and_the_removable_points() {
    let t = TableShapes::new();
    let mut worst = [0.0_f64; 5];
    for &(k, b, v) in MPMATH {
        let f = TableFn::ALL[k - 1];
        let got = t
            .printed(f, b)
            .unwrap_or_else(|| panic!("{f:?}({b}) undefined"));
        let reference = t.reference(f, b).unwrap();
        let rel = ((got - v) / v).abs();
        let err = (got - v).abs() / scale(f, b, v);
        let err_ref = (reference - v).abs() / scale(f, b, v);
        println!("{f:?}({b:.17}) = {got:.17e} mpmath {v:.17e} rel {rel:.1e} scaled {err:.1e} (reference evaluation {err_ref:.1e})");
        worst[k - 1] = worst[k - 1].max(err);
        // g5: relative; g1 … g4: relative to their size around B (g1 crosses zero at 0.978).
        let bound = if f == TableFn::G5 { 1e-14 } else { 5e-14 };
        assert!(
            err <= bound,
            "{f:?}({b}) = {got:e}, mpmath {v:e}, error {err:e}"
        );
    }
    println!(
        "worst scaled errors g1..g5: {:?}",
        worst.map(|w| format!("{w:.1e}"))
    );
}

#[test]
fn tables_agree_with_the_reference_evaluation() {
    let t = TableShapes::new();
    let mut worst = [(0.0_f64, 0.0); 5];
    let mut b = 0.0;
    while b < 40.0 {
        for f in TableFn::ALL {
            let (Some(x), Some(r)) = (t.printed(f, b), t.reference(f, b)) else {
                assert!(f == TableFn::G5 && b >= 1.0);
                continue;
            };
            if x == r {
                continue; // includes the exact zeros at B = 0
            }
            // g1 crosses zero at B = 0.978: relative to 0.01 there (|g1| ≤ 0.043 below B = 1).
            let err = ((x - r) / r.abs().max(if f == TableFn::G1 { 0.01 } else { 0.0 })).abs();
            // The reference itself loses up to ~1e-12 just outside its circle windows (the far
            // form at |B − 1| = 0.1: eps/0.1³); tests above measure the tables against mpmath.
            assert!(
                err <= 1e-12,
                "{f:?}({b}): table {x:e}, reference {r:e}, error {err:e}"
            );
            if err > worst[f as usize].0 {
                worst[f as usize] = (err, b);
            }
        }
        b += if b < 3.0 { 1.37e-4 } else { 0.0137 };
    }
    for w in 1..=60 {
        let b = 1.0 - 0.75f64.powi(w * 2);
        let (x, r) = (
            t.printed(TableFn::G5, b).unwrap(),
            t.reference(TableFn::G5, b).unwrap(),
        );
        let err = ((x - r) / r).abs();
        assert!(err <= 1e-14, "g5({b}): table {x:e}, reference {r:e}");
        if err > worst[4].0 {
            worst[4] = (err, b);
        }
    }
    println!(
        "worst relative differences (at B): {:?}",
        worst.map(|(e, b)| format!("{e:.1e} at {b}"))
    );
}

/// max over the scan of |Δ³g|/max(|g|, floor) (a smooth g sampled finely: ~1e-15, its
/// round-off).
fn third_difference_noise(v: &[f64], floor: f64) -> f64 {
    v.windows(4)
        .map(|w| ((w[3] - 3.0 * w[2] + 3.0 * w[1] - w[0]) / w[1].abs().max(floor)).abs())
        .fold(0.0, f64::max)
}

/// 401 points around `centre` with a step 2^−m ≈ `step`, all exactly representable: the
/// rounding of B itself would show as noise of 2.5·ulp(B)/(1 − B) in g5.
fn exact_scan(centre: f64, step: f64) -> impl Iterator<Item = f64> {
    let h = 2f64.powi(step.log2().round() as i32);
    let c = (centre / h).round();
    (0..401).map(move |k| (c + k as f64 - 200.0) * h)
}

#[test]
fn tables_are_smooth_near_the_pole_the_removable_points_and_the_switches() {
    // B-scans of 401 points with steps small enough that the true third difference is below
    // 1e-17 relative (g5: step 1e-6·(1 − B), its third derivative over itself being
    // ≈ 39/(1 − B)³): what remains is evaluation noise. The direct far form shows
    // ~5·eps/(1 − B) there.
    let t = TableShapes::new();
    let g5_centres = [
        0.2501,
        0.5,
        0.9,
        G5_SWITCH,
        0.977,
        0.985,
        0.99,
        0.999,
        1.0 - 1e-6,
    ];
    let mut worst = 0.0_f64;
    for c in g5_centres {
        let v: Vec<f64> = exact_scan(c, 1e-6 * (1.0 - c))
            .map(|b| t.printed(TableFn::G5, b).unwrap())
            .collect();
        let noise = third_difference_noise(&v, 0.0);
        println!("g5 around B = {c}: max |Δ³g|/|g| = {noise:.1e}");
        worst = worst.max(noise);
        assert!(noise <= 3e-14, "g5 around {c}: {noise:e}");
    }
    for f in [TableFn::G1, TableFn::G2, TableFn::G3, TableFn::G4] {
        for c in [0.2501, 0.977, 0.99, 1.0, 2.0, 4.0, 15.99] {
            let v: Vec<f64> = exact_scan(c, 1e-8)
                .map(|b| t.printed(f, b).unwrap())
                .collect();
            // g1 crosses zero at B = 0.978: noise relative to 0.01 (its size around there).
            let floor = if f == TableFn::G1 { 0.01 } else { 0.0 };
            let noise = third_difference_noise(&v, floor);
            println!("{f:?} around B = {c}: max |Δ³g|/max(|g|, {floor}) = {noise:.1e}");
            // g1 at B = 1 (a panel edge): the two panels meet with a jump of 3e-16 absolute
            // (eps·max|g1| of the panel), 1e-13 of the floor in Δ³.
            let bound = if f == TableFn::G1 { 1.5e-13 } else { 3e-14 };
            assert!(noise <= bound, "{f:?} around {c}: {noise:e}");
        }
    }
    println!("worst g5 noise {worst:.1e}");
}
