//! The bound aggregate rule (docs/analysis-bound-aggregates.md): pairs within the cutoff join
//! only when their two-body energy — relative kinetic, Hertz elastic and Coulomb — is negative.

use chargedgas::analysis::synthetic::OwnedSnapshot;
use chargedgas::analysis::{
    AggregateRule, AnalysisParams, Analyzer, Observables, Request, Snapshot,
};
use chargedgas::md::{MdParams, Simulation};

const E: f64 = 278.0;

fn analyse(s: &Snapshot<'_>, rule: AggregateRule, k: f64) -> (Observables, Vec<u32>) {
    let mut a = Analyzer::new(AnalysisParams {
        aggregate_rule: rule,
        elastic_strength: E,
        coulomb_strength: k,
        ..AnalysisParams::default()
    })
    .unwrap();
    let o = a.analyze(s, &Request::POPULATION).unwrap();
    (o, a.monomer_cluster().to_vec())
}

fn snapshot(sim: &Simulation) -> Snapshot<'_> {
    let [x, y, z] = sim.positions();
    let [vx, vy, vz] = sim.velocities();
    Snapshot {
        x,
        y,
        z,
        vx,
        vy,
        vz,
        q: sim.charges(),
        box_len: sim.box_length(),
    }
}

/// Variance of the monomer charges, (1/N) Σ (q_i − ⟨q⟩)².
fn monomer_charge_variance(q: &[f64]) -> f64 {
    let n = q.len() as f64;
    let mean = q.iter().sum::<f64>() / n;
    q.iter().map(|q| (q - mean) * (q - mean)).sum::<f64>() / n
}

fn gas(k: f64, c_dq: f64, seed: u64) -> Simulation {
    Simulation::new(&MdParams {
        n_particles: 2000,
        phi: 0.076,
        elastic_strength: E,
        dissipative_strength: E / 10.0,
        coulomb_strength: k,
        charge_exchange: c_dq,
        seed,
        threads: 2,
        ..Default::default()
    })
    .unwrap()
}

/// Two monomers `r` apart along x (centred in a box of edge 10, or across its boundary), with
/// charges `q` and relative velocity `dv` along y.
fn pair(r: f64, q: [f64; 2], dv: f64, across: bool) -> OwnedSnapshot {
    let l = 10.0;
    let x0 = if across { l - 0.5 * r } else { 5.0 - 0.5 * r };
    let mut s = OwnedSnapshot::at_rest(&[[x0, 5.0, 5.0], [(x0 + r) % l, 5.0, 5.0]], l);
    s.q = q.to_vec();
    s.vy = vec![-0.5 * dv, 0.5 * dv];
    s
}

fn aggregates(s: &OwnedSnapshot, rule: AggregateRule, k: f64) -> usize {
    analyse(&s.view(), rule, k).0.aggregates
}

#[test]
fn a_touching_pair_at_rest_with_opposite_charges_is_one_aggregate() {
    for across in [false, true] {
        let s = pair(1.0, [1.0, -1.0], 0.0, across);
        let (o, _) = analyse(&s.view(), AggregateRule::Bound, 1.0);
        assert_eq!((o.aggregates, o.largest_cluster), (1, 2), "across {across}");
        // The pair's charges are merged: one neutral aggregate.
        assert_eq!((o.mean_charge, o.charge_variance), (0.0, 0.0));
        // Same charges, or none: two aggregates (the distance rule: one).
        for q in [[1.0, 1.0], [0.0, 0.0], [0.0, -1.0]] {
            let s = pair(1.0, q, 0.0, across);
            assert_eq!(aggregates(&s, AggregateRule::Bound, 1.0), 2, "{q:?}");
            assert_eq!(aggregates(&s, AggregateRule::Distance, 1.0), 1, "{q:?}");
        }
        // Without Coulomb nothing is bound.
        assert_eq!(aggregates(&s, AggregateRule::Bound, 0.0), 2);
    }
}

#[test]
fn the_energy_threshold_is_exact() {
    // E = ¼|Δv|² − K/r at r = 1 (no overlap): |Δv| = 2 is exactly unbound (E = 0).
    let unbound = pair(1.0, [1.0, -1.0], 2.0, false);
    assert_eq!(aggregates(&unbound, AggregateRule::Bound, 1.0), 2);
    let bound = pair(1.0, [1.0, -1.0], 2.0 * (1.0 - 1e-9), false);
    assert_eq!(aggregates(&bound, AggregateRule::Bound, 1.0), 1);
    // A pair just beyond the cutoff is never joined, bound or not.
    let apart = pair(1.0 + 1e-9, [1.0, -1.0], 0.0, false);
    assert_eq!(aggregates(&apart, AggregateRule::Bound, 1.0), 2);
}

#[test]
fn the_compressed_contact_counts_against_binding() {
    // Overlap ξ = 0.01: elastic energy (2/5) E ξ^{5/2} = 1.112e-3 at E = 278.
    let elastic = 0.4 * E * 0.01f64.powf(2.5);
    let s = pair(0.99, [1.0, -1.0], 0.0, false);
    // Coulomb −K/0.99 just weaker than the spring: not bound; just stronger: bound.
    let k_balance = elastic * 0.99;
    assert_eq!(aggregates(&s, AggregateRule::Bound, 0.99 * k_balance), 2);
    assert_eq!(aggregates(&s, AggregateRule::Bound, 1.01 * k_balance), 1);
}

/// A hot gas before any aggregation, with many transient collisions: the distance rule counts
/// the colliding pairs as aggregates (n* ≈ 8 % low, the figure); the bound rule gives
/// n* = n0 and the monomers' ⟨δq²⟩. Neutral (K = 0): nothing can be bound. Charged (K = 1, the
/// default C_Δq = 0.01, t* = 2): K|q_i q_j| ~ 2e-4 against a relative kinetic energy ~ T ≈ 0.2,
/// so a bound pair is a ~1e-3 event among the ~100 pairs in contact.
#[test]
fn before_aggregation_the_bound_rule_counts_monomers() {
    for (k, c_dq) in [(0.0, 0.1), (1.0, 0.01)] {
        let mut sim = gas(k, c_dq, 1);
        sim.advance_to(2.0).unwrap();
        let s = snapshot(&sim);
        let n = sim.n_particles();
        let (b, _) = analyse(&s, AggregateRule::Bound, k);
        let (d, _) = analyse(&s, AggregateRule::Distance, k);
        println!(
            "K = {k}, C_dq = {c_dq}, t* = 2: N_agg bound {} distance {} of N = {n}; \
             dq2 bound {:e} distance {:e} monomers {:e}",
            b.aggregates,
            d.aggregates,
            b.charge_variance,
            d.charge_variance,
            monomer_charge_variance(sim.charges())
        );
        // The distance rule's deficit is the artefact the bound rule removes.
        assert!(d.aggregates as f64 <= 0.95 * n as f64, "{}", d.aggregates);
        if k == 0.0 {
            assert_eq!(b.aggregates, n);
        } else {
            assert!(n - b.aggregates <= 2, "{}", b.aggregates);
        }
        let mono = monomer_charge_variance(sim.charges());
        assert!(mono > 0.0);
        let tolerance = if b.aggregates == n { 1e-12 } else { 0.01 };
        assert!(
            (b.charge_variance - mono).abs() <= tolerance * mono,
            "{} vs {mono}",
            b.charge_variance
        );
        assert!((d.charge_variance - mono).abs() > 0.05 * mono);
    }
}

/// Monomer pairs that form an aggregate of two.
fn pairs_of(labels: &[u32]) -> Vec<(usize, usize)> {
    let mut members: Vec<Vec<usize>> = Vec::new();
    for (i, &c) in labels.iter().enumerate() {
        let c = c as usize;
        if members.len() <= c {
            members.resize(c + 1, Vec::new());
        }
        members[c].push(i);
    }
    members
        .into_iter()
        .filter(|m| m.len() == 2)
        .map(|m| (m[0], m[1]))
        .collect()
}

/// Bound pairs stay together; colliding ones part. In the aggregating gas (K = 1, C_Δq = 0.1,
/// t* = 20) the pairs that form an aggregate of two under each rule are followed for Δt* = 1,
/// about four Hertz contact durations: most bound pairs are still in contact, almost none of the
/// pairs the distance rule alone joins are.
#[test]
fn bound_pairs_stay_in_contact_and_colliding_pairs_part() {
    let mut sim = gas(1.0, 0.1, 1);
    sim.advance_to(20.0).unwrap();
    let s = snapshot(&sim);
    let (b, bound_labels) = analyse(&s, AggregateRule::Bound, 1.0);
    let (d, distance_labels) = analyse(&s, AggregateRule::Distance, 1.0);
    let bound = pairs_of(&bound_labels);
    let colliding: Vec<_> = pairs_of(&distance_labels)
        .into_iter()
        .filter(|&(i, j)| bound_labels[i] != bound_labels[j])
        .collect();
    sim.advance_to(21.0).unwrap();
    let [x, y, z] = sim.positions();
    let l = sim.box_length();
    let image = |d: f64| d - l * (d / l).round();
    let in_contact = |p: &[(usize, usize)]| {
        p.iter()
            .filter(|&&(i, j)| {
                let d = [x[i] - x[j], y[i] - y[j], z[i] - z[j]].map(image);
                d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= 1.0
            })
            .count() as f64
            / p.len() as f64
    };
    let (kept, parted) = (in_contact(&bound), in_contact(&colliding));
    println!(
        "t* = 20: N_agg bound {} distance {}; after Δt* = 1 in contact: {kept:.2} of {} bound \
         pairs, {parted:.2} of {} colliding pairs",
        b.aggregates,
        d.aggregates,
        bound.len(),
        colliding.len()
    );
    assert!(bound.len() >= 50 && colliding.len() >= 5);
    assert!(kept > 0.6 && parted < 0.3, "{kept} {parted}");
}

/// The cell-list search with the bound rule labels exactly as an O(N²) loop over all pairs with
/// the energy written out (random walks of 40 monomers with step 1, cutoff 1.001 so that no
/// pair sits at the cutoff to rounding, Maxwellian velocities at T = 0.05 and standard-normal
/// charges, so that many but not all contacts bind).
#[test]
fn bound_labels_match_an_all_pairs_reference() {
    use chargedgas::analysis::synthetic::{random_walk_gas, SplitMix64};
    let mut rng = SplitMix64::new(9);
    let s = random_walk_gas(3000, 40, 0.076, 0.05, &mut rng);
    const CUTOFF: f64 = 1.001;
    let mut a = Analyzer::new(AnalysisParams {
        cutoff: CUTOFF,
        ..AnalysisParams::bound(E, 1.0)
    })
    .unwrap();
    let o = a.analyze(&s.view(), &Request::POPULATION).unwrap();
    let labels = a.monomer_cluster().to_vec();
    // The unwrapping search (geometry requested) joins the same pairs.
    let geometry = Request {
        geometry: true,
        ..Request::POPULATION
    };
    assert_eq!(
        a.analyze(&s.view(), &geometry).unwrap().aggregates,
        o.aggregates
    );
    assert_eq!(a.monomer_cluster(), &labels[..]);
    let n = s.len();
    let l = s.box_len;
    let image = |d: f64| {
        let d = d.rem_euclid(l);
        if d > 0.5 * l {
            d - l
        } else {
            d
        }
    };
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut bonds = 0;
    for i in 0..n {
        for j in i + 1..n {
            let d = [s.x[j] - s.x[i], s.y[j] - s.y[i], s.z[j] - s.z[i]].map(image);
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if r > CUTOFF {
                continue;
            }
            let dv = [s.vx[j] - s.vx[i], s.vy[j] - s.vy[i], s.vz[j] - s.vz[i]];
            let kinetic = 0.25 * (dv[0] * dv[0] + dv[1] * dv[1] + dv[2] * dv[2]);
            let xi = (1.0 - r).max(0.0);
            let energy = kinetic + 0.4 * E * xi.powf(2.5) + s.q[i] * s.q[j] / r;
            if energy < 0.0 {
                bonds += 1;
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    assert!(bonds > 100 && o.aggregates > 100 && o.aggregates < n - 100);
    for i in 0..n {
        for j in [i + 1, (i * 7919) % n] {
            if j < n {
                let same = root(&mut parent, i) == root(&mut parent, j);
                assert_eq!(same, labels[i] == labels[j], "{i} {j}");
            }
        }
    }
    let roots: std::collections::BTreeSet<_> = (0..n).map(|i| root(&mut parent, i)).collect();
    assert_eq!(roots.len(), o.aggregates);
}
