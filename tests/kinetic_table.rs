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

/// Reference values at 200 digits (tests/reference/table_i.py's `value`, run with mp.dps = 200
/// on these B): the table's panels, its switch points, the removable points and the g5 pole.
/// (function, B, value)
const MPMATH: &[(usize, f64, f64)] = &[
    (1, 0.25, -2.344559482725679392573e-2),
    (1, 0.3, -2.902943079112424836235e-2),
    (1, 0.5, -4.227508371108319302505e-2),
    (1, 0.7, -3.695248439190124471928e-2),
    (1, 0.9, -1.344165763804062353679e-2),
    (1, 0.95, -5.046360922792367182332e-3),
    (1, 0.978, 5.306719356742560161565e-5),
    (1, 0.99, 2.322993161397931451879e-3),
    (1, 0.999, 4.058045430433604118034e-3),
    (1, 0.99999999, 4.25253702475442878476e-3),
    (1, 1.0, 4.252538971392831952773e-3),
    (1, 1.00000001, 4.252540918031247554875e-3),
    (1, 1.001, 4.44737297353900377866e-3),
    (1, 1.05, 1.440265977247814862501e-2),
    (1, 1.2, 4.945099220672833578807e-2),
    (1, 1.5, 1.360646766477219254372e-1),
    (1, 1.8, 2.377614229436375615257e-1),
    (1, 1.99, 3.070536961215990947056e-1),
    (1, 1.99999999, 3.107746269246699974808e-1),
    (1, 2.0, 3.107746306487767370082e-1),
    (1, 2.00000001, 3.107746343728834828307e-1),
    (1, 2.01, 3.145018604806843318319e-1),
    (1, 2.3, 4.247264425908207166784e-1),
    (1, 3.0, 6.963930700197565009307e-1),
    (1, 4.0, 1.068035303303243040304),
    (1, 7.0, 1.961959571546867421667),
    (1, 12.0, 2.899919470139585070445),
    (1, 15.9, 3.36899094189979097945),
    (2, 0.25, 1.56984393904350701649),
    (2, 0.3, 1.569244084220721625082),
    (2, 0.5, 1.565041907033665966147),
    (2, 0.7, 1.557940595894931174072),
    (2, 0.9, 1.548231238809391406936),
    (2, 0.95, 1.54544645666734244819),
    (2, 0.978, 1.543830280319641435694),
    (2, 0.99, 1.543125580395599484876),
    (2, 0.999, 1.542592396579251655082),
    (2, 0.99999999, 1.542532910084592975293),
    (2, 1.0, 1.542532909489478567063),
    (2, 1.00000001, 1.542532908894364160571),
    (2, 1.001, 1.542473373716369974692),
    (2, 1.05, 1.539497643540669409505),
    (2, 1.2, 1.529729927243615906381),
    (2, 1.5, 1.507782351426284367606),
    (2, 1.8, 1.483586686233964707487),
    (2, 1.99, 1.467523329498703504205),
    (2, 1.99999999, 1.466666667523809518124),
    (2, 2.0, 1.466666666666666666667),
    (2, 2.00000001, 1.466666665809523814257),
    (2, 2.01, 1.465809051432365415228),
    (2, 2.3, 1.440618897728316132704),
    (2, 3.0, 1.379128881833334605785),
    (2, 4.0, 1.294832650637434172635),
    (2, 7.0, 1.087718033742737894773),
    (2, 12.0, 8.629973834703687917815e-1),
    (2, 15.9, 7.479784045787553536453e-1),
    (3, 0.25, 1.946522354741484574058e-2),
    (3, 0.3, 3.186012800132930058518e-2),
    (3, 0.5, 1.200969887546671808677e-1),
    (3, 0.7, 2.726961517696180649203e-1),
    (3, 0.9, 4.862882434405914318639e-1),
    (3, 0.95, 5.484346321337009978616e-1),
    (3, 0.978, 5.846685230113851928503e-1),
    (3, 0.99, 6.00504982317912230891e-1),
    (3, 0.999, 6.12501947627178660385e-1),
    (3, 0.99999999, 6.138412235026479270911e-1),
    (3, 1.0, 6.13841236901817439043e-1),
    (3, 1.00000001, 6.138412503009869277367e-1),
    (3, 1.001, 6.151817812013275148399e-1),
    (3, 1.05, 6.823854277653317164203e-1),
    (3, 1.2, 9.056261578479063509761e-1),
    (3, 1.5, 1.420914352687398694206),
    (3, 1.8, 2.009354535642707169637),
    (3, 1.99, 2.41134784080989776431),
    (3, 1.99999999, 2.433037259311554062961),
    (3, 2.0, 2.433037281025839620517),
    (3, 2.00000001, 2.433037302740125227597),
    (3, 2.01, 2.454776245426929181299),
    (3, 2.3, 3.104644831694264769401),
    (3, 3.0, 4.784740310331542043527),
    (3, 4.0, 7.320328154839510825443),
    (3, 7.0, 1.500902640561569984111e+1),
    (3, 12.0, 2.714664126817264392789e+1),
    (3, 15.9, 3.611295773154206661935e+1),
    (4, 0.25, -3.947334428713385294174e-1),
    (4, 0.3, -3.954049627953256977237e-1),
    (4, 0.5, -3.982072543420957080839e-1),
    (4, 0.7, -4.0067021451884174757e-1),
    (4, 0.9, -4.024588697292535954326e-1),
    (4, 0.95, -4.027868788158139260017e-1),
    (4, 0.978, -4.029494262338030394989e-1),
    (4, 0.99, -4.030144545008051370602e-1),
    (4, 0.999, -4.030614048937392110045e-1),
    (4, 0.99999999, -4.030665253342729869351e-1),
    (4, 1.0, -4.030665253853817445765e-1),
    (4, 1.00000001, -4.030665254364904997273e-1),
    (4, 1.001, -4.03071626646236524527e-1),
    (4, 1.05, -4.03298117021372527475e-1),
    (4, 1.2, -4.037113205356500292133e-1),
    (4, 1.5, -4.033677097418615743542e-1),
    (4, 1.8, -4.017017793616449872411e-1),
    (4, 1.99, -4.000947603871695258078e-1),
    (4, 1.99999999, -4.000000000952380941831e-1),
    (4, 2.0, -4.0e-1),
    (4, 2.00000001, -3.999999999047619048645e-1),
    (4, 2.01, -3.999042872269941472971e-1),
    (4, 2.3, -3.967532075768166721511e-1),
    (4, 3.0, -3.869919235670616484474e-1),
    (4, 4.0, -3.705478274764983835909e-1),
    (4, 7.0, -3.219446431630994684562e-1),
    (4, 12.0, -2.619443025588309839681e-1),
    (4, 15.9, -2.294106051352454680662e-1),
    (5, 0.25, 8.667140060572196495144e-2),
    (5, 0.3, 1.164647177813864285435e-1),
    (5, 0.5, 3.872976330705207327628e-1),
    (5, 0.7, 1.878838914894416700331),
    (5, 0.8, 5.966880735375384119989),
    (5, 0.85, 1.31156317848543277598e+1),
    (5, 0.9, 3.863026158656993216238e+1),
    (5, 0.95, 2.331550280063062355669e+2),
    (5, 0.953, 2.732061293719170725083e+2),
    (5, 0.96, 4.125352254559728388188e+2),
    (5, 0.97, 8.576731420009505571693e+2),
    (5, 0.977, 1.681316322514817639499e+3),
    (5, 0.98, 2.393523281236483502519e+3),
    (5, 0.985, 4.944460355696258343807e+3),
    (5, 0.988, 8.670250677408003795155e+3),
    (5, 0.99, 1.371119779962827622995e+4),
    (5, 0.995, 7.804999960519248470559e+4),
    (5, 0.999, 4.385023468844743284472e+6),
    (5, 0.999999, 1.388399182574297102622e+14),
    (5, 0.9999999999, 1.38840063080896328003e+24),
    (5, 0.99999999999999, 1.391179098547340095054e+34),
    (5, 0.9999999999999999, 1.069028584064966599502e+39),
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
