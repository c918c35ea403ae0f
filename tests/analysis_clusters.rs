//! Cluster identification, unwrapping across the periodic boundary, percolation, and input
//! validation (src/analysis/clusters.rs, src/analysis/mod.rs).

use chargedgas::analysis::synthetic::{lattice_ball, straight_chain, OwnedSnapshot, SplitMix64};
use chargedgas::analysis::{AnalysisError, AnalysisParams, Analyzer, FractalDimension, Request};

fn analyzer() -> Analyzer {
    Analyzer::new(AnalysisParams::default()).unwrap()
}

/// O(N²) reference: label of every monomer, clusters numbered by smallest member.
fn brute_force_labels(s: &OwnedSnapshot, cutoff: f64) -> Vec<u32> {
    let n = s.len();
    let l = s.box_len;
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            i = p[i];
        }
        i
    }
    let w = |v: f64| v.rem_euclid(l) % l;
    for i in 0..n {
        for j in i + 1..n {
            let mut d2 = 0.0;
            for (a, b) in [(s.x[i], s.x[j]), (s.y[i], s.y[j]), (s.z[i], s.z[j])] {
                let mut d = (w(a) - w(b)).abs();
                d = d.min(l - d);
                d2 += d * d;
            }
            if d2 <= cutoff * cutoff {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut id = vec![u32::MAX; n];
    let mut next = 0;
    let mut labels = Vec::with_capacity(n);
    for i in 0..n {
        let r = root(&mut parent, i);
        if id[r] == u32::MAX {
            id[r] = next;
            next += 1;
        }
        labels.push(id[r]);
    }
    labels
}

fn random_positions(n: usize, l: f64, seed: u64) -> OwnedSnapshot {
    let mut rng = SplitMix64::new(seed);
    let p: Vec<[f64; 3]> = (0..n)
        .map(|_| [rng.uniform() * l, rng.uniform() * l, rng.uniform() * l])
        .collect();
    OwnedSnapshot::at_rest(&p, l)
}

#[test]
fn labels_match_brute_force() {
    // Dense enough for clusters of every size, in boxes using the cell list (L = 14) and the
    // all-pairs fallback (L = 2.5 < 3 cutoffs), with cutoffs on either side of 1.
    for (n, l, cutoff, seed) in [
        (1500, 14.0, 1.0, 1),
        (1500, 14.0, 0.7, 2),
        (1500, 14.0, 1.3, 3),
        (3000, 20.0, 1.0, 5),
    ] {
        let s = random_positions(n, l, seed);
        let mut a = Analyzer::new(AnalysisParams {
            cutoff,
            ..AnalysisParams::default()
        })
        .unwrap();
        let obs = a.analyze(&s.view(), &Request::ALL).unwrap();
        let expected = brute_force_labels(&s, cutoff);
        assert_eq!(
            a.monomer_cluster(),
            &expected[..],
            "n={n} L={l} cutoff={cutoff}"
        );
        assert_eq!(obs.aggregates, *expected.iter().max().unwrap() as usize + 1);
        // Non-trivial partitions: several clusters, some of them joined.
        assert!(obs.largest_cluster > 1 && obs.aggregates > 1, "n={n} L={l}");
    }
    // A box under three cutoffs wide takes the all-pairs path; tiny systems, many seeds.
    let mut nontrivial = 0;
    for seed in 0..40 {
        let s = random_positions(6, 2.5, 100 + seed);
        let mut a = Analyzer::new(AnalysisParams {
            cutoff: 0.9,
            ..AnalysisParams::default()
        })
        .unwrap();
        let obs = a.analyze(&s.view(), &Request::ALL).unwrap();
        assert_eq!(a.monomer_cluster(), &brute_force_labels(&s, 0.9)[..]);
        nontrivial += usize::from(obs.aggregates > 1 && obs.largest_cluster > 1);
    }
    assert!(nontrivial > 5, "{nontrivial}");
}

/// Independent reference for the unwrapping: breadth-first search over the O(N²) contact graph,
/// accumulating minimum-image bond vectors; a visited neighbour reached with a different image
/// means a winding loop. Returns, per cluster (same numbering), whether it percolates, its R_g and
/// its unwrapped centre of mass.
fn brute_force_geometry(s: &OwnedSnapshot, labels: &[u32]) -> Vec<(bool, f64, [f64; 3])> {
    let n = s.len();
    let l = s.box_len;
    let pos: Vec<[f64; 3]> = (0..n)
        .map(|i| [s.x[i], s.y[i], s.z[i]].map(|v| v.rem_euclid(l) % l))
        .collect();
    let image = |d: f64| d - l * (d / l).round();
    let mut neighbours = vec![Vec::new(); n];
    for i in 0..n {
        for j in i + 1..n {
            let d = [0, 1, 2].map(|a| image(pos[j][a] - pos[i][a]));
            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= 1.0 {
                neighbours[i].push((j, d));
                neighbours[j].push((i, d.map(|v| -v)));
            }
        }
    }
    let clusters = *labels.iter().max().unwrap() as usize + 1;
    let mut out = vec![(false, 0.0, [0.0; 3]); clusters];
    let mut unwrapped: Vec<Option<[f64; 3]>> = vec![None; n];
    for start in 0..n {
        if unwrapped[start].is_some() {
            continue;
        }
        let k = labels[start] as usize;
        unwrapped[start] = Some(pos[start]);
        let mut queue = std::collections::VecDeque::from([start]);
        let mut members = vec![start];
        let mut winds = false;
        while let Some(i) = queue.pop_front() {
            let ui = unwrapped[i].unwrap();
            for &(j, d) in &neighbours[i] {
                let expected = [0, 1, 2].map(|a| ui[a] + d[a]);
                match unwrapped[j] {
                    None => {
                        unwrapped[j] = Some(expected);
                        members.push(j);
                        queue.push_back(j);
                    }
                    Some(uj) => winds |= (0..3).any(|a| (uj[a] - expected[a]).abs() > 0.5 * l),
                }
            }
        }
        let m = members.len() as f64;
        let mean = [0, 1, 2].map(|a| {
            members
                .iter()
                .map(|&i| unwrapped[i].unwrap()[a])
                .sum::<f64>()
                / m
        });
        let rg2 = members
            .iter()
            .map(|&i| {
                let u = unwrapped[i].unwrap();
                (0..3).map(|a| (u[a] - mean[a]).powi(2)).sum::<f64>()
            })
            .sum::<f64>()
            / m;
        out[k] = (winds, rg2.sqrt(), mean);
    }
    out
}

#[test]
fn unwrapping_and_percolation_match_a_breadth_first_search() {
    // Below, near and above the continuum percolation density of unit-distance contacts (≈ 0.65).
    let mut percolating = 0;
    for (n, seed) in [(1000, 31), (1500, 32), (2000, 33), (2400, 34)] {
        let s = random_positions(n, 14.0, seed);
        let mut a = analyzer();
        let obs = a.analyze(&s.view(), &Request::ALL).unwrap();
        let reference = brute_force_geometry(&s, a.monomer_cluster());
        let g = a.aggregates();
        for (k, &(winds, rg, mean)) in reference.iter().enumerate() {
            assert_eq!(g.percolates[k], winds, "n={n} cluster {k}");
            if winds {
                assert_eq!(g.radius_of_gyration(k), None);
                continue;
            }
            assert!(
                (g.radius_of_gyration[k] - rg).abs() < 1e-9,
                "n={n} cluster {k}"
            );
            for (c, m) in [(g.x[k], mean[0]), (g.y[k], mean[1]), (g.z[k], mean[2])] {
                let d = (c - m.rem_euclid(14.0)).abs();
                assert!(d.min(14.0 - d) < 1e-9, "n={n} cluster {k}: {c} vs {m}");
            }
        }
        percolating += obs.percolating_clusters.unwrap();
    }
    assert!(percolating >= 1, "the densest boxes percolate");
}

#[test]
fn unwrapped_input_gives_the_same_clusters() {
    let s = random_positions(1500, 14.0, 9);
    let mut shifted = s.clone();
    let mut rng = SplitMix64::new(10);
    for c in [&mut shifted.x, &mut shifted.y, &mut shifted.z] {
        for v in c.iter_mut() {
            *v += 14.0 * ((rng.uniform() * 20.0).floor() - 10.0);
        }
    }
    let mut a = analyzer();
    let mut b = analyzer();
    let oa = a.analyze(&s.view(), &Request::ALL).unwrap();
    let ob = b.analyze(&shifted.view(), &Request::ALL).unwrap();
    assert_eq!(a.monomer_cluster(), b.monomer_cluster());
    assert_eq!(oa.aggregates, ob.aggregates);
    let (ga, gb) = (a.aggregates(), b.aggregates());
    for k in 0..ga.len() {
        let (ra, rb) = (ga.radius_of_gyration[k], gb.radius_of_gyration[k]);
        assert!((ra - rb).abs() < 1e-9 || (ra.is_nan() && rb.is_nan()));
    }
}

#[test]
fn cutoff_is_honoured_exactly() {
    let l = 10.0;
    let eps = 1e-12;
    // Along an axis, along a diagonal, and across the periodic boundary.
    let dir = [1.0 / 3f64.sqrt(); 3];
    for (join, r) in [(true, 1.0 - eps), (false, 1.0 + eps)] {
        let cases: [([f64; 3], [f64; 3]); 3] = [
            ([4.0, 5.0, 5.0], [4.0 + r, 5.0, 5.0]),
            (
                [3.0; 3],
                [3.0 + r * dir[0], 3.0 + r * dir[1], 3.0 + r * dir[2]],
            ),
            ([0.25, 5.0, 5.0], [0.25 - r + l, 5.0, 5.0]),
        ];
        for (p, q) in cases {
            let s = OwnedSnapshot::at_rest(&[p, q], l);
            let obs = analyzer().analyze(&s.view(), &Request::ALL).unwrap();
            assert_eq!(
                obs.aggregates,
                if join { 1 } else { 2 },
                "r = {r} {p:?} {q:?}"
            );
        }
    }
}

/// A ball centred on the box corner is cut into eight pieces by the boundary: it must come out as
/// one cluster with the R_g of the intact ball and its centre of mass at the corner.
#[test]
fn cluster_split_across_the_boundary_is_whole() {
    let l = 20.0;
    let ball = lattice_ball(4.0, 0.99);
    let intact = |c: f64| -> Vec<[f64; 3]> {
        ball.iter()
            .map(|p| [p[0] + c, p[1] + c, p[2] + c])
            .collect()
    };
    let mut rg_mid = 0.0;
    for (centre, at_corner) in [(10.0, false), (0.0, true), (-0.3, true)] {
        let mut s = OwnedSnapshot::at_rest(&intact(centre), l);
        for v in s.vx.iter_mut() {
            *v = 0.5;
        }
        let mut a = analyzer();
        let obs = a.analyze(&s.view(), &Request::ALL).unwrap();
        assert_eq!(obs.aggregates, 1);
        assert_eq!(obs.percolating_clusters, Some(0));
        let g = a.aggregates();
        let rg = g.radius_of_gyration(0).unwrap();
        if !at_corner {
            rg_mid = rg;
        } else {
            assert!((rg - rg_mid).abs() < 1e-12, "{rg} vs {rg_mid}");
        }
        let wrapped = centre.rem_euclid(l);
        for c in [g.x[0], g.y[0], g.z[0]] {
            let d = (c - wrapped).abs();
            assert!(d.min(l - d) < 1e-12, "centre {c} expected {wrapped}");
            assert!((0.0..l).contains(&c));
        }
        assert!((g.vx[0] - 0.5).abs() < 1e-15 && g.vy[0] == 0.0);
        // Unwrapped monomer positions differ exactly by the original lattice vectors.
        let p0 = a.unwrapped_position(0).unwrap();
        for (i, p) in ball.iter().enumerate() {
            let u = a.unwrapped_position(i).unwrap();
            for d in 0..3 {
                assert!((u[d] - p0[d] - (p[d] - ball[0][d])).abs() < 1e-9);
            }
        }
    }
    let expected = {
        let m = ball.len() as f64;
        (ball
            .iter()
            .map(|p| p[0] * p[0] + p[1] * p[1] + p[2] * p[2])
            .sum::<f64>()
            / m)
            .sqrt()
    };
    assert!((rg_mid - expected).abs() < 1e-12);
}

/// A ring of touching monomers around the box closes a loop with winding number 1: it
/// percolates, has no R_g and is left out of the D_f fit. A straight chain longer than the box,
/// tilted so that it never touches its own images, does not percolate and keeps its R_g.
#[test]
fn percolation_is_flagged() {
    let l = 12.0;
    let ring: Vec<[f64; 3]> = (0..13).map(|i| [i as f64 * l / 13.0, 6.0, 6.0]).collect();
    let theta = 30f64.to_radians();
    let m = 15; // 15 × 0.99 = 14.85 > L
    let tilted: Vec<[f64; 3]> = (0..m)
        .map(|i| {
            let t = i as f64 * 0.99;
            [0.5 + t * theta.cos(), 1.0 + t * theta.sin(), 2.0]
        })
        .collect();
    let mut all = ring.clone();
    all.extend(&tilted);
    let s = OwnedSnapshot::at_rest(&all, l);
    let mut a = Analyzer::new(AnalysisParams {
        min_fit_mass: 2,
        ..AnalysisParams::default()
    })
    .unwrap();
    let obs = a.analyze(&s.view(), &Request::ALL).unwrap();
    assert_eq!(obs.aggregates, 2);
    assert_eq!(obs.percolating_clusters, Some(1));
    let g = a.aggregates();
    assert_eq!(g.mass, &[13, m as u32]);
    assert_eq!(g.percolates, &[true, false]);
    assert_eq!(g.radius_of_gyration(0), None);
    let chain_rg = 0.99 * (((m * m - 1) as f64) / 12.0).sqrt();
    assert!((g.radius_of_gyration(1).unwrap() - chain_rg).abs() < 1e-9);
    // Only one finite cluster remains for the fit.
    assert_eq!(
        obs.fractal_dimension,
        Some(FractalDimension::NotEnoughClusters {
            eligible: 1,
            required: 3
        })
    );
}

/// Every monomer in one cluster (a simple cubic crystal filling the box, percolating in all three
/// directions): a well-defined result, with T, B and D_f reported as undefined.
#[test]
fn one_cluster_holding_everything_is_well_defined() {
    let k = 8;
    let l = k as f64 * 0.99;
    let mut p = Vec::new();
    for a in 0..k {
        for b in 0..k {
            for c in 0..k {
                p.push([a as f64 * 0.99, b as f64 * 0.99, c as f64 * 0.99]);
            }
        }
    }
    let mut s = OwnedSnapshot::at_rest(&p, l);
    let mut rng = SplitMix64::new(3);
    for i in 0..s.len() {
        s.vx[i] = rng.normal();
        s.q[i] = rng.normal();
    }
    let mut a = analyzer();
    let obs = a.analyze(&s.view(), &Request::ALL).unwrap();
    assert_eq!(obs.aggregates, 1);
    assert_eq!(obs.largest_cluster, k * k * k);
    assert_eq!(obs.percolating_clusters, Some(1));
    assert_eq!(obs.charge_variance, 0.0);
    assert_eq!(obs.size, (k as f64 * k as f64 * k as f64).cbrt());
    assert_eq!(obs.flow.temperature, None);
    assert_eq!(obs.flow.mach, None);
    assert_eq!(obs.bjerrum, None);
    assert!(matches!(
        obs.fractal_dimension,
        Some(FractalDimension::NotEnoughClusters { eligible: 0, .. })
    ));
    assert_eq!(a.size_distribution()[k * k * k], 1);
}

#[test]
fn size_distribution_counts_masses() {
    let mut shapes = Vec::new();
    let mut expected = [0usize; 8];
    for (m, count) in [(1, 5), (2, 3), (5, 2), (7, 1)] {
        for _ in 0..count {
            shapes.push(straight_chain(m, 0.99));
        }
        expected[m] = count;
    }
    let (s, _) = chargedgas::analysis::synthetic::pack(&shapes, 2.5);
    let mut a = analyzer();
    let obs = a
        .analyze(
            &s.view(),
            &Request {
                local_flow: false,
                ..Request::ALL
            },
        )
        .unwrap();
    assert_eq!(a.size_distribution(), &expected[..]);
    assert_eq!(obs.largest_cluster, 7);
    assert_eq!(obs.aggregates, 11);
}

#[test]
fn repeated_analysis_is_reproducible_and_resizes() {
    let big = random_positions(3000, 20.0, 21);
    let small = random_positions(200, 8.0, 22);
    let mut a = analyzer();
    let first = a.analyze(&big.view(), &Request::ALL).unwrap();
    let labels = a.monomer_cluster().to_vec();
    let _ = a.analyze(&small.view(), &Request::ALL).unwrap();
    assert_eq!(a.monomer_cluster().len(), 200);
    let again = a.analyze(&big.view(), &Request::ALL).unwrap();
    assert_eq!(first, again);
    assert_eq!(a.monomer_cluster(), &labels[..]);
}

#[test]
fn bad_input_gives_typed_errors() {
    let good = random_positions(10, 10.0, 1);
    let mut a = analyzer();

    let empty = OwnedSnapshot::at_rest(&[], 10.0);
    assert_eq!(
        a.analyze(&empty.view(), &Request::ALL),
        Err(AnalysisError::NoMonomers)
    );

    let mut s = good.clone();
    s.vy.pop();
    assert_eq!(
        a.analyze(&s.view(), &Request::ALL),
        Err(AnalysisError::LengthMismatch {
            field: "vy",
            len: 9,
            expected: 10
        })
    );

    for (field, value) in [
        ("x", f64::NAN),
        ("z", f64::INFINITY),
        ("vz", f64::NAN),
        ("q", f64::NEG_INFINITY),
    ] {
        let mut s = good.clone();
        match field {
            "x" => s.x[3] = value,
            "z" => s.z[3] = value,
            "vz" => s.vz[3] = value,
            _ => s.q[3] = value,
        }
        match a.analyze(&s.view(), &Request::ALL) {
            Err(AnalysisError::NonFinite {
                field: f, index: 3, ..
            }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
        assert!(a.aggregates().is_empty(), "no stale results after an error");
    }

    for box_len in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let mut s = good.clone();
        s.box_len = box_len;
        match a.analyze(&s.view(), &Request::ALL) {
            Err(AnalysisError::Parameter(e)) => assert_eq!(e.name, "box_len"),
            other => panic!("box_len {box_len}: {other:?}"),
        }
    }

    // Cutoff: non-positive at construction, ≥ L/2 per snapshot (message names value and range).
    for cutoff in [0.0, -1.0, f64::NAN] {
        assert!(Analyzer::new(AnalysisParams {
            cutoff,
            ..AnalysisParams::default()
        })
        .is_err());
    }
    let mut wide = Analyzer::new(AnalysisParams {
        cutoff: 5.0,
        ..AnalysisParams::default()
    })
    .unwrap();
    let err = wide.analyze(&good.view(), &Request::ALL).unwrap_err();
    let text = err.to_string();
    assert!(
        text.contains("cutoff") && text.contains('5') && text.contains("< 5"),
        "{text}"
    );

    // Flow cell: below L/64 with the local flow requested; fine without it.
    let mut fine = Analyzer::new(AnalysisParams {
        flow_cell: 0.1,
        ..AnalysisParams::default()
    })
    .unwrap();
    match fine.analyze(&good.view(), &Request::ALL) {
        Err(AnalysisError::Parameter(e)) => assert_eq!(e.name, "flow_cell"),
        other => panic!("{other:?}"),
    }
    assert!(fine
        .analyze(
            &good.view(),
            &Request {
                local_flow: false,
                ..Request::ALL
            }
        )
        .is_ok());
    for flow_cell in [0.0, f64::INFINITY] {
        assert!(Analyzer::new(AnalysisParams {
            flow_cell,
            ..AnalysisParams::default()
        })
        .is_err());
    }
    assert!(Analyzer::new(AnalysisParams {
        min_fit_mass: 1,
        ..AnalysisParams::default()
    })
    .is_err());
    assert!(Analyzer::new(AnalysisParams {
        coulomb_strength: -0.1,
        ..AnalysisParams::default()
    })
    .is_err());
}

#[test]
fn population_request_skips_geometry() {
    let s = random_positions(1500, 14.0, 5);
    let mut a = analyzer();
    let full = a.analyze(&s.view(), &Request::ALL).unwrap();
    let obs = a.analyze(&s.view(), &Request::POPULATION).unwrap();
    assert_eq!(obs.aggregates, full.aggregates);
    assert_eq!(obs.largest_cluster, full.largest_cluster);
    assert_eq!(obs.percolating_clusters, None);
    assert_eq!(obs.fractal_dimension, None);
    assert_eq!(obs.flow.cells_per_edge, 1);
    assert!(a.aggregates().x.is_empty() && a.aggregates().radius_of_gyration.is_empty());
    assert!(a.size_distribution().is_empty());
    assert_eq!(a.unwrapped_position(0), None);
}

/// docs/analysis-percolation.md: ⟨δq²⟩, d and B over the finite aggregates leave the percolating
/// one out; without percolation they are the full population's, bit for bit.
#[test]
fn finite_aggregates_leave_the_percolating_cluster_out() {
    let l = 12.0;
    // A ring of 13 touching monomers around the box (percolates) carrying +13, and six lone
    // monomers well apart from it and from each other.
    let mut positions: Vec<[f64; 3]> = (0..13).map(|i| [i as f64 * l / 13.0, 6.0, 6.0]).collect();
    positions.extend([
        [2.0, 2.0, 2.0],
        [2.0, 2.0, 9.0],
        [2.0, 9.0, 2.0],
        [9.0, 2.0, 2.0],
        [9.0, 9.0, 2.0],
        [2.0, 9.0, 9.0],
    ]);
    let mut s = OwnedSnapshot::at_rest(&positions, l);
    s.q[..13].fill(1.0);
    s.q[13..].copy_from_slice(&[1.0, -1.0, 3.0, 5.0, 1.0, 2.0]);
    let mut rng = SplitMix64::new(5);
    for i in 13..19 {
        (s.vx[i], s.vy[i], s.vz[i]) = (rng.normal(), rng.normal(), rng.normal());
    }
    let params = AnalysisParams {
        coulomb_strength: 2.5,
        ..AnalysisParams::default()
    };
    let global = Request {
        local_flow: false,
        ..Request::ALL
    };
    let obs = Analyzer::new(params)
        .unwrap()
        .analyze(&s.view(), &global)
        .unwrap();
    assert_eq!((obs.aggregates, obs.percolating_clusters), (7, Some(1)));
    let finite = obs.finite.expect("geometry was computed");
    assert_eq!((finite.aggregates, finite.monomers), (6, 6));
    // Charges 1, −1, 3, 5, 1, 2: ⟨q⟩ = 11/6, ⟨δq²⟩ = 41/6 − 121/36 = 125/36; d = 1.
    assert!((finite.charge_variance - 125.0 / 36.0).abs() < 1e-14);
    assert_eq!(finite.size, 1.0);
    let t = obs.flow.temperature.expect("moving aggregates");
    let b = finite.bjerrum.expect("T > 0");
    assert!((b - 2.5 * (125.0 / 36.0) / t).abs() < 1e-12 * b);
    // The full population's variance is dominated by the ring's +13.
    assert!(obs.charge_variance > 5.0 * finite.charge_variance);

    // Without the ring nothing percolates: the finite observables are the full ones.
    let lone = OwnedSnapshot {
        x: s.x[13..].to_vec(),
        y: s.y[13..].to_vec(),
        z: s.z[13..].to_vec(),
        vx: s.vx[13..].to_vec(),
        vy: s.vy[13..].to_vec(),
        vz: s.vz[13..].to_vec(),
        q: s.q[13..].to_vec(),
        box_len: l,
    };
    let obs = Analyzer::new(params)
        .unwrap()
        .analyze(&lone.view(), &global)
        .unwrap();
    let finite = obs.finite.unwrap();
    assert_eq!(obs.percolating_clusters, Some(0));
    assert_eq!(finite.charge_variance, obs.charge_variance);
    assert_eq!(finite.size, obs.size);
    assert_eq!(finite.bjerrum, obs.bjerrum);
}
