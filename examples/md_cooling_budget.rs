//! Where the neutral-cooling gap between the MD and the kinetic `integrals` model comes from
//! (issue 11 item 2, docs/study-kinetic-vs-md.md "Neutral cooling"): the MD's cooling is split
//! into its collision rate and its energy loss per collision, each compared with the kinetic
//! model's at the MD's own temperature (not at equal time, so the comparison does not inherit
//! the temperature difference the gap has built up). Measurements of
//! docs/kinetic-contact-duration.md.
//!
//! Per window of Δt* the MD (K = 0, φ, E, D of the paper, N monomers, one seed) gives the
//! collision onsets per time ν_MD, the damping power P_MD (energy dissipated per time) and the
//! mean kinetic temperature T; the kinetic model gives, at (n0, T, ⟨δq²⟩ = 0), its collision
//! rate and dissipation per volume times the box volume (`KineticRhs::volume_rates`, Eqs. 5–6
//! with the exact head-on ε(g) of docs/kinetic-restitution-law.md), with the Enskog factor on
//! and the contact-duration factor and the oblique-contact restitution off
//! (docs/kinetic-contact-duration.md, docs/kinetic-oblique-contacts.md), so that both can be
//! judged here. Every pair contact is followed step by step (a pair is in contact while its
//! centres are closer than one diameter): its relative normal speed g at onset (from the
//! velocities of the step before, when the pair was still free), at separation (the step
//! after) and its duration.
//!
//! Printed per window (all MD over kinetic unless said):
//! - `T_flow/T`: the temperature with the local flow removed (flow cells of 10 d0,
//!   docs/analysis-flow.md) over the plain kinetic temperature;
//! - `nu`, `P`, `loss`: collision rate, dissipation, loss per collision P/ν;
//! - `f_mod`, `f_md`: the contact-duration factor 1/(1 + ν_E τ̄_c/2) of the model
//!   (`KineticRhs::contact_duration_factor`: τ̄_c the elastic Hertz duration averaged over
//!   Maxwellian impacts), and with τ̄_c the mean duration of the window's MD contacts;
//! - `nu/fmod`, `P/fmod`: rate and dissipation over the kinetic ones times `f_mod` (what is left
//!   once `integrals` carries the factor);
//! - `P/ship`: dissipation over the model as shipped (the factor and the oblique-contact
//!   restitution of docs/kinetic-oblique-contacts.md);
//! - `<g>`, `<g2>`: ⟨g⟩ and ⟨g²⟩ at onset over the Maxwellian flux-weighted values √(πT), 4T
//!   (density ∝ g e^{−g²/4T}: the impact speeds of uncorrelated Maxwellian partners);
//! - `lossG`: the loss per collision (1 − ε(g)²) g²/4 of the model's ε(g), averaged over the
//!   measured impact speeds, over the kinetic model's (its Maxwellian average P/ν);
//! - `lossE`: the measured loss per collision (g_in² − g_out²)/4 over that of the model's ε(g)
//!   at the measured g_in (1 if the MD's contacts follow the model's restitution law);
//! - `crowd`: the share of contacts during which either partner touched a third particle;
//!   `lossEiso`, `lossEhead`: `lossE` over the other contacts, and over the near head-on ones
//!   (tangential relative speed below g_in/2);
//! - `a2` = (3/5)⟨v⁴⟩/⟨v²⟩² − 1 of the particle speeds (0 for a Maxwellian) and `contE`, the
//!   elastic energy held in contacts over the kinetic energy.
//!
//! The last line (`mean`) averages the windows that start at t* ≥ `FROM` (default 1: the first
//! window starts with no contact open, so its damping lags its onsets by ≈ τ_c/2).
//!
//! `cargo run --release --example md_cooling_budget -- N SEED T_END DT [E] [D] [FROM] [STEP]`

use chargedgas::analysis::{AnalysisParams, Analyzer, Request, Snapshot};
use chargedgas::geometry::min_image;
use chargedgas::kinetic::restitution::{delta_per_g15, RestitutionTable};
use chargedgas::kinetic::{ContactDuration, KineticParams, KineticRhs, ObliqueContacts};
use chargedgas::md::neighbours::VerletList;
use chargedgas::md::{default_time_step, MdParams, Simulation};
use std::collections::HashMap;
use std::f64::consts::PI;

fn arg(i: usize, name: &str, default: Option<f64>) -> Result<f64, String> {
    match std::env::args().nth(i) {
        Some(s) => s
            .parse()
            .map_err(|_| format!("{name}: not a number: {s:?}")),
        None => default.ok_or(format!(
            "usage: md_cooling_budget N SEED T_END DT [E] [D] [FROM] [STEP] (missing {name})"
        )),
    }
}

/// An open contact: relative normal speed at onset and the onset time.
struct Open {
    g_in: f64,
    /// Tangential relative speed at onset over g_in.
    tangential: f64,
    since: f64,
    window: usize,
    /// Whether either partner touched a third particle during the contact.
    crowded: bool,
}

/// Sums over the contacts that began in one window (the completed ones for the speeds).
#[derive(Default, Clone)]
struct Impacts {
    onsets: u64,
    completed: f64,
    g: f64,
    g2: f64,
    duration: f64,
    loss_measured: f64,
    loss_model: f64,
    /// The same two sums over the contacts no third particle touched.
    isolated: f64,
    isolated_measured: f64,
    isolated_model: f64,
    /// The same two sums over the near head-on contacts (tangential speed < g_in/2).
    head_on_measured: f64,
    head_on_model: f64,
}

/// Relative position (j − i, minimum image) and velocity of a pair.
fn pair(pos: [&[f64]; 3], vel: [&[f64]; 3], i: usize, j: usize, l: f64) -> ([f64; 3], [f64; 3]) {
    let inv_l = 1.0 / l;
    let r = [0, 1, 2].map(|k| min_image(pos[k][j] - pos[k][i], l, inv_l));
    let v = [0, 1, 2].map(|k| vel[k][j] - vel[k][i]);
    (r, v)
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn run() -> Result<(), String> {
    let n = arg(1, "N", None)? as usize;
    let seed = arg(2, "SEED", None)? as u64;
    let (t_end, dt) = (arg(3, "T_END", None)?, arg(4, "DT", None)?);
    let (e, d) = (arg(5, "E", Some(278.0))?, arg(6, "D", Some(27.8))?);
    let from = arg(7, "FROM", Some(1.0))?;
    // MD time step as a fraction of the default (1: the default, 1/50 of a contact).
    let step_fraction = arg(8, "STEP", Some(1.0))?;
    let phi = 0.076;
    let kinetic = KineticParams {
        phi,
        coulomb_strength: 0.0,
        elastic_strength: e,
        dissipative_strength: d,
        contact_duration: ContactDuration::Off,
        oblique_contacts: ObliqueContacts::Off,
        ..Default::default()
    };
    let rhs = KineticRhs::new(&kinetic).map_err(|e| e.to_string())?;
    // The model as shipped: the factor and the oblique-contact restitution.
    let shipped = KineticRhs::new(&KineticParams {
        contact_duration: ContactDuration::On,
        oblique_contacts: ObliqueContacts::On,
        ..kinetic
    })
    .map_err(|e| e.to_string())?;
    // The model's factor, as `integrals` applies it by default.
    let with_duration = KineticRhs::new(&KineticParams {
        contact_duration: ContactDuration::On,
        ..kinetic
    })
    .map_err(|e| e.to_string())?;
    let law = RestitutionTable::new(0.0);
    let delta_per_g = delta_per_g15(e, d);
    let md_params = MdParams {
        n_particles: n,
        phi,
        elastic_strength: e,
        dissipative_strength: d,
        coulomb_strength: 0.0,
        initial_temperature: kinetic.initial_temperature,
        threads: 1,
        seed,
        ..Default::default()
    };
    let md_params = MdParams {
        time_step: Some(default_time_step(&md_params) * step_fraction),
        ..md_params
    };
    let md_err = |e: chargedgas::md::MdError| e.to_string();
    let mut sim = Simulation::new(&md_params).map_err(md_err)?;
    let l = sim.box_length();
    let volume = l.powi(3);
    let n0 = rhs.initial_number_density();
    let chi = rhs.enskog_factor();
    let mut analyzer = Analyzer::new(AnalysisParams::bound(e, 0.0)).map_err(|e| e.to_string())?;
    let request = Request {
        local_flow: true,
        ..Request::POPULATION
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .map_err(|e| e.to_string())?;
    let mut list = VerletList::new(l, 0.2);
    println!(
        "N {n} seed {seed} phi {phi} E {e} D {d} chi {chi:.4} dt {:.5} load {:?}",
        sim.time_step(),
        load_average()
    );
    let header = [
        "t*",
        "T",
        "T_flow/T",
        "nu",
        "P",
        "loss",
        "f_mod",
        "f_md",
        "nu/fmod",
        "P/fmod",
        "P/ship",
        "<g>",
        "<g2>",
        "lossG",
        "lossE",
        "crowd",
        "lossEiso",
        "lossEhead",
        "a2",
        "contE",
    ];
    println!("{}", header.map(|h| format!("{h:>9}")).join(""));
    let windows = (t_end / dt).ceil().max(1.0) as usize;
    let mut impacts = vec![Impacts::default(); windows];
    let mut open: HashMap<(u32, u32), Open> = HashMap::new();
    let mut v_prev: [Vec<f64>; 3] = Default::default();
    let mut partners_now = vec![0u8; n];
    let mut rows: Vec<[f64; 20]> = Vec::new();
    let samples = 10;
    for w in 0..windows {
        let (t, t_next) = (sim.time(), (dt * (w + 1) as f64).min(t_end));
        let (c0, q0) = (sim.collisions(), sim.drive_totals().dissipated_energy);
        let (mut t_sum, mut t_flow_sum, mut contact_sum, mut a2_sum) = (0.0, 0.0, 0.0, 0.0);
        for k in 1..=samples {
            let target = t + (t_next - t) * k as f64 / samples as f64;
            while sim.time() < target - 0.5 * sim.time_step() {
                for (prev, now) in v_prev.iter_mut().zip(sim.velocities()) {
                    prev.clear();
                    prev.extend_from_slice(now);
                }
                sim.step();
                let now = sim.time();
                let (pos, vel) = (sim.positions(), sim.velocities());
                let prev = [&v_prev[0][..], &v_prev[1][..], &v_prev[2][..]];
                list.build(pos, l, &pool);
                let mut touching = Vec::new();
                for i in 0..n {
                    for &j in list.partners(i) {
                        let (r, _) = pair(pos, vel, i, j as usize, l);
                        let r2 = dot(r, r);
                        if r2 < 1.0 {
                            touching.push((i as u32, j));
                            if let std::collections::hash_map::Entry::Vacant(slot) =
                                open.entry((i as u32, j))
                            {
                                let (_, v) = pair(pos, prev, i, j as usize, l);
                                let g_in = -dot(r, v) / r2.sqrt();
                                slot.insert(Open {
                                    g_in,
                                    tangential: (dot(v, v) - g_in * g_in).max(0.0).sqrt() / g_in,
                                    since: now,
                                    window: w,
                                    crowded: false,
                                });
                                impacts[w].onsets += 1;
                            }
                        }
                    }
                }
                partners_now.iter_mut().for_each(|c| *c = 0);
                for &(i, j) in &touching {
                    partners_now[i as usize] += 1;
                    partners_now[j as usize] += 1;
                }
                if touching.len() != open.len() || partners_now.iter().any(|&c| c > 1) {
                    touching.sort_unstable();
                    open.retain(|&(i, j), c| {
                        if touching.binary_search(&(i, j)).is_ok() {
                            c.crowded |=
                                partners_now[i as usize] > 1 || partners_now[j as usize] > 1;
                            return true;
                        }
                        let (r, v) = pair(pos, vel, i as usize, j as usize, l);
                        let g_out = dot(r, v) / dot(r, r).sqrt();
                        let eps = law.epsilon(delta_per_g * c.g_in.max(0.0).powf(0.2));
                        let s = &mut impacts[c.window];
                        s.completed += 1.0;
                        s.g += c.g_in;
                        s.g2 += c.g_in * c.g_in;
                        s.duration += now - c.since;
                        s.loss_measured += 0.25 * (c.g_in * c.g_in - g_out * g_out);
                        let model = 0.25 * (1.0 - eps * eps) * c.g_in * c.g_in;
                        s.loss_model += model;
                        if !c.crowded {
                            s.isolated += 1.0;
                            s.isolated_measured += 0.25 * (c.g_in * c.g_in - g_out * g_out);
                            s.isolated_model += model;
                        }
                        if c.tangential < 0.5 {
                            s.head_on_measured += 0.25 * (c.g_in * c.g_in - g_out * g_out);
                            s.head_on_model += model;
                        }
                        false
                    });
                }
            }
            t_sum += sim.temperature();
            contact_sum += sim.contact_energy();
            let ([x, y, z], [vx, vy, vz]) = (sim.positions(), sim.velocities());
            a2_sum += kurtosis([vx, vy, vz]);
            let q = vec![0.0; n];
            let snap = Snapshot {
                x,
                y,
                z,
                vx,
                vy,
                vz,
                q: &q,
                box_len: l,
            };
            let obs = analyzer
                .analyze(&snap, &request)
                .map_err(|e| e.to_string())?;
            t_flow_sum += obs.flow.temperature.unwrap_or(f64::NAN) / sim.temperature();
        }
        let temp = t_sum / samples as f64;
        let elapsed = sim.time() - t;
        let nu_md = (sim.collisions() - c0) as f64 / elapsed;
        let p_md = (sim.drive_totals().dissipated_energy - q0) / elapsed;
        let rates = rhs
            .volume_rates(&[n0, temp, 0.0], n0)
            .map_err(|e| e.reason)?;
        let (nu_kin, p_kin) = (rates.collisions * volume, rates.dissipation * volume);
        let shipped_rates = shipped
            .volume_rates(&[n0, temp, 0.0], n0)
            .map_err(|e| e.reason)?;
        let loss_kin = p_kin / nu_kin;
        let g = (PI * temp).sqrt();
        let nu_e = 4.0 * n0 * chi * g;
        // Impacts of contacts that began in this window and have ended (all but the last few).
        let s = &impacts[w];
        let c = s.completed.max(1.0);
        let f_mod = with_duration.contact_duration_factor(n0, temp, 1.0, chi);
        let f_md = 1.0 / (1.0 + 0.5 * nu_e * s.duration / c);
        let kinetic_energy = 1.5 * n as f64 * temp;
        let row = [
            0.5 * (t + t_next),
            temp,
            t_flow_sum / samples as f64,
            nu_md / nu_kin,
            p_md / p_kin,
            (p_md / nu_md) / loss_kin,
            f_mod,
            f_md,
            nu_md / (nu_kin * f_mod),
            p_md / (p_kin * f_mod),
            p_md / (shipped_rates.dissipation * volume),
            s.g / c / g,
            s.g2 / c / (4.0 * temp),
            s.loss_model / c / loss_kin,
            s.loss_measured / s.loss_model,
            1.0 - s.isolated / c,
            s.isolated_measured / s.isolated_model,
            s.head_on_measured / s.head_on_model,
            a2_sum / samples as f64,
            contact_sum / samples as f64 / kinetic_energy,
        ];
        print_row(&row);
        if t >= from - 1e-9 {
            rows.push(row);
        }
        if s.onsets != sim.collisions() - c0 {
            eprintln!(
                "window {w}: {} onsets tracked, {} counted by the MD",
                s.onsets,
                sim.collisions() - c0
            );
        }
    }
    if !rows.is_empty() {
        let mut mean = [0.0; 20];
        for r in &rows {
            for (m, x) in mean.iter_mut().zip(r) {
                *m += x / rows.len() as f64;
            }
        }
        print!("mean ");
        print_row(&mean);
    }
    Ok(())
}

fn print_row(row: &[f64; 20]) {
    let cells: Vec<String> = row
        .iter()
        .enumerate()
        .map(|(k, x)| match k {
            0 => format!("{x:9.2}"),
            1 => format!("{x:9.5}"),
            17 => format!("{x:+9.4}"),
            _ => format!("{x:9.4}"),
        })
        .collect();
    println!("{}", cells.join(""));
}

/// a₂ = (3/5)⟨v⁴⟩/⟨v²⟩² − 1 of the particle speeds (the first Sonine coefficient).
fn kurtosis([vx, vy, vz]: [&[f64]; 3]) -> f64 {
    let (mut m2, mut m4) = (0.0, 0.0);
    for i in 0..vx.len() {
        let v2 = vx[i] * vx[i] + vy[i] * vy[i] + vz[i] * vz[i];
        m2 += v2;
        m4 += v2 * v2;
    }
    let n = vx.len() as f64;
    0.6 * (m4 / n) / (m2 / n).powi(2) - 1.0
}

fn load_average() -> Option<String> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
}

fn main() {
    if let Err(e) = run() {
        eprintln!("md_cooling_budget: {e}");
        std::process::exit(1);
    }
}
