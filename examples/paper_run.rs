//! A paper-scale MD run (issue 13, item 8): N = 50 016 monomers at φ = 0.076 (the paper's L = 70),
//! K = 1, C_Δq = 0.1, from t* = 0 to t* = 1000, with
//! - a progress line (t*, steps/s, ETA) every few seconds on stderr,
//! - a checkpoint of the serialized state (`Simulation::state()`, bincode) every few minutes and at
//!   the end, written atomically (temp file + rename),
//! - `--resume FILE`: continues bit for bit (same trajectory as an uninterrupted run) and appends to
//!   the CSV without duplicating rows,
//! - the MD FMU's outputs (computed by the same `analysis::Analyzer` with the FMU's default analysis
//!   parameters) as CSV every Δt* = 1, and beside them the same observables under other
//!   analysis choices (T without the local flow removed, finer flow cells, the distance rule,
//!   over finite aggregates, free monomers, single monomers: [`CSV_HEADER`]),
//! - `--clusters-at T1,T2,..`: the per-cluster mass, R_g and charge at those output times into a
//!   second CSV (the scatter m vs R_g of the paper's Fig. 5a–c).
//!
//! ```text
//! cargo run --release --example paper_run                        # the paper's scene
//! cargo run --release --example paper_run -- --n 2000 --t-end 5  # a small one
//! cargo run --release --example paper_run -- --resume paper_run.ckpt
//! cargo run --release --example paper_run -- --help
//! ```
//! See docs/md-paper-run.md.

use chargedgas::analysis::{AggregateRule, AnalysisParams, Analyzer, Request, Snapshot};
use chargedgas::md::{MdParams, MdState, Simulation};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

const USAGE: &str = "\
paper_run: a paper-scale MD run with progress, checkpoints and CSV outputs

  --n N                 monomers (default 50016)
  --phi PHI             filling fraction (default 0.076)
  --k K                 Coulomb strength (default 1)
  --c-dq C              charge-exchange coefficient C_dq (default 0.1)
  --seed S              seed of the start state (default 1)
  --coulomb-accuracy A  Coulomb solver accuracy parameter (default: the engine's)
  --dt DT               time step in t* (default: automatic)
  --threads T           thread pool size (default 2; results do not depend on it)
  --t-end T             end time t* (default 1000)
  --out-dt D            CSV output interval in t* (default 1)
  --csv FILE            output table (default paper_run.csv)
  --checkpoint FILE     checkpoint file (default paper_run.ckpt)
  --checkpoint-every S  wall seconds between checkpoints (default 300; one is also written at the end)
  --progress-every S    wall seconds between progress lines (default 5)
  --clusters-at T,..    output times t* (multiples of --out-dt) at which every cluster's mass,
                        R_g and charge go to --clusters-csv (default: none)
  --clusters-csv FILE   the per-cluster table (default: the CSV's name with _clusters)
  --clusters-min-mass M smallest cluster mass written there (default 2)
  --resume FILE         continue from a checkpoint (parameters come from it; --t-end, --out-dt
                        must match or extend it; --csv/--checkpoint default to the stored paths)
  --force               overwrite an existing CSV or checkpoint of a fresh run
  --quiet               no progress lines
  --help                this text
";

/// The first columns (reduced units, the MD FMU's outputs), in every layout.
macro_rules! fmu_columns {
    () => {
        "t_star,n,T,dq2,B,d,N_agg,largest_cluster,D_f,Ma,collisions,dt_used,"
    };
}

/// The analysis-variant columns, between `dt_used` and `wall_s` (the causes of the MD's B > 1,
/// docs/study-kinetic-vs-md.md), each the FMU's default analysis with one choice changed:
/// - `T_global, B_global`: T with only the system's mean velocity removed (the local flow counted
///   as heat); `T_cell5, B_cell5`: flow cells of 5 d0 instead of 10 (more flow removed);
///   `T_uncorr, B_uncorr`: the paper's normalisation 1/N_agg read literally
///   (docs/analysis-flow.md);
/// - `dq2_finite, B_finite`: over the aggregates that do not percolate (the FMU's `B_finite`);
/// - `N_agg_distance, dq2_distance, T_distance, B_distance`: aggregates by the paper's distance
///   rule (every pair in contact, docs/analysis-bound-aggregates.md);
/// - `dq2_free, B_free`: the free monomers (bound aggregates of mass 1) with the population's T,
///   d = 1; `dq2_monomers, T_monomers, B_monomers`: every monomer on its own (no aggregates),
///   d = 1.
///
/// B = K⟨δq²⟩/(T d) throughout, as `B`; 0 where undefined (as the FMU reports it).
macro_rules! variant_columns {
    () => {
        "T_global,B_global,T_cell5,B_cell5,T_uncorr,B_uncorr,dq2_finite,B_finite,\
         N_agg_distance,dq2_distance,T_distance,B_distance,dq2_free,B_free,dq2_monomers,\
         T_monomers,B_monomers,"
    };
}

/// CSV columns: the MD FMU's outputs, the analysis variants, the accumulated wall time.
pub const CSV_HEADER: &str = concat!(fmu_columns!(), variant_columns!(), "wall_s");

/// The layout of runs started before the variant columns: a CSV with this header is continued
/// in it (its rows would not fit the new header).
pub const CSV_HEADER_LEGACY: &str = concat!(fmu_columns!(), "wall_s");

/// Per-cluster CSV columns: output time, mass m (monomers), radius of gyration R_g (NaN for a
/// cluster spanning the periodic box) and net charge q (reduced units).
pub const CLUSTERS_HEADER: &str = "t_star,mass,R_g,q";

/// Everything a run needs, from the command line.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub params: MdParams,
    pub t_end: f64,
    pub out_dt: f64,
    pub csv: PathBuf,
    pub checkpoint: PathBuf,
    pub checkpoint_every: f64,
    pub progress_every: f64,
    pub resume: Option<PathBuf>,
    /// Output times at which the per-cluster table is written (empty: none).
    pub clusters_at: Vec<f64>,
    /// The per-cluster table; `None`: the CSV's path with `_clusters` before the extension.
    pub clusters_csv: Option<PathBuf>,
    pub clusters_min_mass: u32,
    pub force: bool,
    pub quiet: bool,
    /// Flags given explicitly (to refuse physics flags with --resume).
    given: Vec<String>,
}

/// Calls to the engine per output interval (the fixed grid the run is cut on).
const CALLS_PER_OUTPUT: f64 = 10.0;

/// The checkpoint file's content.
#[derive(Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    pub state: MdState,
    /// Index k of the next CSV row (at t* = k·out_dt); rows 0..k are in the CSV.
    pub next_output: u64,
    pub out_dt: f64,
    pub t_end: f64,
    /// Wall seconds spent in all sessions so far.
    pub wall_s: f64,
    pub csv: PathBuf,
}

/// 2: the state records the Coulomb solver's tuned workload (format 1 lacks it).
/// 3: the state records the drive, the box edge and the Coulomb solver's box (issue 9).
const CHECKPOINT_FORMAT: u32 = 3;

/// Physics flags, fixed by the checkpoint on resume.
const PHYSICS_FLAGS: &[&str] = &[
    "--n",
    "--phi",
    "--k",
    "--c-dq",
    "--seed",
    "--coulomb-accuracy",
    "--dt",
    "--threads",
];

fn value<'a>(flag: &str, it: &mut impl Iterator<Item = &'a String>) -> Result<&'a str, String> {
    it.next()
        .map(String::as_str)
        .ok_or_else(|| format!("{flag} needs a value (see --help)"))
}

fn number<T: std::str::FromStr>(flag: &str, v: &str, what: &str) -> Result<T, String> {
    v.parse()
        .map_err(|_| format!("{flag}: expected {what}, got '{v}'"))
}

fn positive(flag: &str, v: &str) -> Result<f64, String> {
    let x: f64 = number(flag, v, "a positive number")?;
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(format!("{flag}: expected a positive number, got '{v}'"))
    }
}

fn non_negative(flag: &str, v: &str) -> Result<f64, String> {
    let x: f64 = number(flag, v, "a number >= 0")?;
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("{flag}: expected a number >= 0, got '{v}'"))
    }
}

/// Parses the command line (without the program name). `Ok(None)`: `--help` was asked for.
pub fn parse_args(args: &[String]) -> Result<Option<Config>, String> {
    let mut p = MdParams {
        n_particles: 50_016,
        phi: 0.076,
        coulomb_strength: 1.0,
        charge_exchange: 0.1,
        seed: 1,
        threads: 2,
        ..MdParams::default()
    };
    let mut c = Config {
        params: p,
        t_end: 1000.0,
        out_dt: 1.0,
        csv: "paper_run.csv".into(),
        checkpoint: "paper_run.ckpt".into(),
        checkpoint_every: 300.0,
        progress_every: 5.0,
        resume: None,
        clusters_at: Vec::new(),
        clusters_csv: None,
        clusters_min_mass: 2,
        force: false,
        quiet: false,
        given: Vec::new(),
    };
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let f = flag.as_str();
        match f {
            "--help" | "-h" => return Ok(None),
            "--force" => c.force = true,
            "--quiet" => c.quiet = true,
            "--n" => {
                p.n_particles = number(f, value(f, &mut it)?, "a whole number of monomers")?;
            }
            "--phi" => p.phi = positive(f, value(f, &mut it)?)?,
            "--k" => p.coulomb_strength = non_negative(f, value(f, &mut it)?)?,
            "--c-dq" => p.charge_exchange = non_negative(f, value(f, &mut it)?)?,
            "--seed" => p.seed = number(f, value(f, &mut it)?, "a whole number >= 0")?,
            "--coulomb-accuracy" => p.coulomb_accuracy = positive(f, value(f, &mut it)?)?,
            "--dt" => p.time_step = Some(positive(f, value(f, &mut it)?)?),
            "--threads" => p.threads = number(f, value(f, &mut it)?, "a whole number >= 1")?,
            "--t-end" => c.t_end = non_negative(f, value(f, &mut it)?)?,
            "--out-dt" => c.out_dt = positive(f, value(f, &mut it)?)?,
            "--csv" => c.csv = value(f, &mut it)?.into(),
            "--checkpoint" => c.checkpoint = value(f, &mut it)?.into(),
            "--checkpoint-every" => c.checkpoint_every = positive(f, value(f, &mut it)?)?,
            "--progress-every" => c.progress_every = positive(f, value(f, &mut it)?)?,
            "--resume" => c.resume = Some(value(f, &mut it)?.into()),
            "--clusters-at" => {
                c.clusters_at = value(f, &mut it)?
                    .split(',')
                    .map(|t| non_negative(f, t.trim()))
                    .collect::<Result<_, _>>()?;
            }
            "--clusters-csv" => c.clusters_csv = Some(value(f, &mut it)?.into()),
            "--clusters-min-mass" => {
                c.clusters_min_mass = number(f, value(f, &mut it)?, "a whole number >= 1")?;
                if c.clusters_min_mass == 0 {
                    return Err(format!("{f}: expected a whole number >= 1, got '0'"));
                }
            }
            other => return Err(format!("unknown argument '{other}' (see --help)")),
        }
        c.given.push(f.to_string());
    }
    if c.resume.is_some() {
        if let Some(f) = c.given.iter().find(|g| PHYSICS_FLAGS.contains(&g.as_str())) {
            return Err(format!(
                "{f} cannot be combined with --resume: the parameters come from the checkpoint"
            ));
        }
    } else {
        p.validate()
            .map_err(|e| format!("invalid parameters: {e}"))?;
    }
    c.params = p;
    Ok(Some(c))
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct Summary {
    pub t_star: f64,
    pub steps: u64,
    pub rows_written: u64,
    pub wall_s: f64,
}

/// The simulation's current particles as the analysis sees them.
pub fn snapshot(sim: &Simulation) -> Snapshot<'_> {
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

/// The analyses behind one CSV row: the FMU's default and the variants of [`variant_columns`].
pub struct RowAnalyzers {
    /// The MD FMU's default analysis (its last result feeds the per-cluster table).
    pub default: Analyzer,
    global_flow: Analyzer,
    fine_flow: Analyzer,
    distance: Analyzer,
    monomers: Analyzer,
    coulomb_strength: f64,
}

impl RowAnalyzers {
    pub fn new(elastic_strength: f64, coulomb_strength: f64) -> Result<Self, String> {
        // The FMU's defaults: bound aggregates (docs/analysis-bound-aggregates.md), ln R_g on ln m.
        let bound = AnalysisParams::bound(elastic_strength, coulomb_strength);
        let make =
            |p: AnalysisParams| Analyzer::new(p).map_err(|e| format!("analysis parameters: {e}"));
        Ok(Self {
            default: make(bound)?,
            global_flow: make(bound)?,
            fine_flow: make(AnalysisParams {
                flow_cell: 5.0,
                ..bound
            })?,
            distance: make(AnalysisParams {
                aggregate_rule: AggregateRule::Distance,
                ..bound
            })?,
            // Without Coulomb attraction no pair is bound: every monomer is its own aggregate.
            monomers: make(AnalysisParams::bound(elastic_strength, 0.0))?,
            coulomb_strength,
        })
    }
}

/// K⟨δq²⟩/(T d), 0 where T is undefined or not positive (the FMU's convention for B).
fn bjerrum(k: f64, dq2: f64, t: Option<f64>, d: f64) -> f64 {
    t.filter(|&t| t > 0.0).map_or(0.0, |t| k * dq2 / (t * d))
}

/// ⟨δq²⟩ about their own mean of the charges of the free monomers (aggregates of mass 1) of the
/// last analysis; 0 when there are none.
fn free_monomer_charge_variance(analyzer: &Analyzer) -> f64 {
    let agg = analyzer.aggregates();
    let free = || {
        (0..agg.len())
            .filter(|&k| agg.mass[k] == 1)
            .map(|k| agg.charge[k])
    };
    let count = free().count();
    if count == 0 {
        return 0.0;
    }
    let mean = free().sum::<f64>() / count as f64;
    free().map(|q| (q - mean) * (q - mean)).sum::<f64>() / count as f64
}

/// The MD FMU's outputs at the current step and (unless `legacy`) the analysis variants, as one
/// CSV row.
fn output_row(
    sim: &Simulation,
    analyzers: &mut RowAnalyzers,
    legacy: bool,
    wall_s: f64,
) -> Result<String, String> {
    let snapshot = snapshot(sim);
    let failed = |e: chargedgas::analysis::AnalysisError| {
        format!("analysis failed at t* = {}: {e}", sim.time())
    };
    // The FMU's deepest analysis (local flow for T, B, Ma; geometry and fit for D_f).
    let request = Request {
        size_distribution: false,
        ..Request::ALL
    };
    let o = analyzers
        .default
        .analyze(&snapshot, &request)
        .map_err(failed)?;
    let d_f = o
        .fractal_dimension
        .as_ref()
        .and_then(|f| f.fit())
        .map_or(0.0, |f| f.dimension);
    let mut row = format!(
        "{:.6},{:e},{:e},{:e},{:e},{:e},{},{},{:.6},{:e},{},{:e},",
        sim.time(),
        o.number_density,
        o.flow.temperature.unwrap_or(0.0),
        o.charge_variance,
        o.bjerrum.unwrap_or(0.0),
        o.size,
        o.aggregates,
        o.largest_cluster,
        d_f,
        o.flow.mach.unwrap_or(0.0),
        sim.collisions(),
        sim.time_step(),
    );
    if !legacy {
        let k = analyzers.coulomb_strength;
        let flow_only = Request {
            fractal_dimension: false,
            size_distribution: false,
            ..Request::ALL
        };
        let global = analyzers
            .global_flow
            .analyze(&snapshot, &Request::POPULATION)
            .map_err(failed)?;
        let fine = analyzers
            .fine_flow
            .analyze(&snapshot, &flow_only)
            .map_err(failed)?;
        let distance = analyzers
            .distance
            .analyze(&snapshot, &flow_only)
            .map_err(failed)?;
        let monomers = analyzers
            .monomers
            .analyze(&snapshot, &flow_only)
            .map_err(failed)?;
        let finite = o.finite.ok_or("the default analysis computes geometry")?;
        let t_uncorr = Some(o.flow.temperature_uncorrected);
        let dq2_free = free_monomer_charge_variance(&analyzers.default);
        let columns = [
            global.flow.temperature.unwrap_or(0.0),
            global.bjerrum.unwrap_or(0.0),
            fine.flow.temperature.unwrap_or(0.0),
            fine.bjerrum.unwrap_or(0.0),
            o.flow.temperature_uncorrected,
            bjerrum(k, o.charge_variance, t_uncorr, o.size),
            finite.charge_variance,
            finite.bjerrum.unwrap_or(0.0),
        ];
        for x in columns {
            let _ = write!(row, "{x:e},");
        }
        let _ = write!(row, "{},", distance.aggregates);
        let columns = [
            distance.charge_variance,
            distance.flow.temperature.unwrap_or(0.0),
            distance.bjerrum.unwrap_or(0.0),
            dq2_free,
            bjerrum(k, dq2_free, o.flow.temperature, 1.0),
            monomers.charge_variance,
            monomers.flow.temperature.unwrap_or(0.0),
            bjerrum(
                k,
                monomers.charge_variance,
                monomers.flow.temperature,
                monomers.size,
            ),
        ];
        for x in columns {
            let _ = write!(row, "{x:e},");
        }
    }
    let _ = write!(row, "{wall_s:.1}");
    Ok(row)
}

/// Writes `bytes` to `path` atomically: a temporary file beside it, synced, then renamed.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| format!("cannot write {}: {e}", path.display()))
}

fn save_checkpoint(path: &Path, ck: &Checkpoint) -> Result<(), String> {
    let bytes = bincode::serialize(ck).map_err(|e| format!("cannot serialize the state: {e}"))?;
    write_atomically(path, &bytes)
}

pub fn load_checkpoint(path: &Path) -> Result<Checkpoint, String> {
    let bytes = std::fs::read(path)
        .map_err(|e| format!("cannot read checkpoint {}: {e}", path.display()))?;
    // The format number comes first, so an older layout is named before it fails to parse.
    let format: Option<u32> = bytes
        .get(..4)
        .and_then(|head| bincode::deserialize(head).ok());
    if let Some(format) = format.filter(|&f| f != CHECKPOINT_FORMAT && f < 1000) {
        return Err(format!(
            "{}: checkpoint format {format} (this program reads {CHECKPOINT_FORMAT}; \
             format 1 is from before the Coulomb re-tuning, format 2 from before the drive of \
             issue 9; neither can be continued)",
            path.display()
        ));
    }
    bincode::deserialize(&bytes)
        .map_err(|e| format!("{} is not a paper_run checkpoint: {e}", path.display()))
}

/// The data rows of a CSV written by this program, after checking its header.
fn read_rows(path: &Path, header: &str) -> Result<Vec<String>, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {} to resume: {e}", path.display()))?;
    let mut lines = text.lines();
    if lines.next() != Some(header) {
        return Err(format!(
            "{} does not start with the header '{header}'",
            path.display()
        ));
    }
    Ok(lines.map(str::to_owned).collect())
}

/// Writes the header and `rows` to `path` atomically.
fn write_rows(path: &Path, header: &str, rows: &[String]) -> Result<(), String> {
    let mut out = String::from(header);
    out.push('\n');
    for l in rows {
        out.push_str(l);
        out.push('\n');
    }
    write_atomically(path, out.as_bytes())
}

/// Keeps the header and the first `rows` data rows of the CSV (rows written after the checkpoint
/// was taken are dropped: they are computed again), rewritten atomically. Returns whether the
/// CSV has the legacy layout ([`CSV_HEADER_LEGACY`]), in which the run then continues.
fn truncate_csv(path: &Path, rows: u64) -> Result<bool, String> {
    let legacy = std::fs::read_to_string(path)
        .is_ok_and(|text| text.lines().next() == Some(CSV_HEADER_LEGACY));
    let header = if legacy {
        CSV_HEADER_LEGACY
    } else {
        CSV_HEADER
    };
    let mut kept = read_rows(path, header)?;
    if (kept.len() as u64) < rows {
        return Err(format!(
            "{} has {} rows but the checkpoint says {rows} were written",
            path.display(),
            kept.len()
        ));
    }
    kept.truncate(rows as usize);
    write_rows(path, header, &kept)?;
    Ok(legacy)
}

/// Keeps the per-cluster rows of output times before `t_resume` (the later ones are computed
/// again); creates the table when it does not exist yet.
fn truncate_clusters_csv(path: &Path, t_resume: f64) -> Result<(), String> {
    if !path.exists() {
        return write_rows(path, CLUSTERS_HEADER, &[]);
    }
    let mut kept = read_rows(path, CLUSTERS_HEADER)?;
    kept.retain(|row| {
        row.split(',')
            .next()
            .and_then(|t| t.parse::<f64>().ok())
            .is_some_and(|t| t < t_resume)
    });
    write_rows(path, CLUSTERS_HEADER, &kept)
}

/// The output indices k (t* = k·out_dt) of the requested cluster times.
fn cluster_output_indices(times: &[f64], out_dt: f64, t_end: f64) -> Result<Vec<u64>, String> {
    times
        .iter()
        .map(|&t| {
            let k = (t / out_dt).round();
            if (k * out_dt - t).abs() > 1e-9 * out_dt.max(t) || t > t_end {
                Err(format!(
                    "--clusters-at: {t} is not an output time (a multiple of --out-dt {out_dt} \
                     in [0, {t_end}])"
                ))
            } else {
                Ok(k as u64)
            }
        })
        .collect()
}

/// The per-cluster rows (mass ≥ `min_mass`) of the analysis just done, at time `t_star`.
fn cluster_rows(t_star: f64, analyzer: &Analyzer, min_mass: u32) -> String {
    let agg = analyzer.aggregates();
    let mut out = String::new();
    for k in (0..agg.len()).filter(|&k| agg.mass[k] >= min_mass) {
        let r_g = agg.radius_of_gyration(k).unwrap_or(f64::NAN);
        let _ = writeln!(
            out,
            "{t_star:.6},{},{r_g:.5},{:e}",
            agg.mass[k], agg.charge[k]
        );
    }
    out
}

fn hms(s: f64) -> String {
    if !s.is_finite() {
        return "?".into();
    }
    let s = s.max(0.0) as u64;
    format!("{}h{:02}m{:02}s", s / 3600, s / 60 % 60, s % 60)
}

/// The per-cluster table's path: `--clusters-csv`, else `csv` with `_clusters` before `.csv`.
fn clusters_path(cfg: &Config, csv: &Path) -> PathBuf {
    cfg.clusters_csv.clone().unwrap_or_else(|| {
        let stem = csv.file_stem().unwrap_or_default().to_string_lossy();
        csv.with_file_name(format!("{stem}_clusters.csv"))
    })
}

/// Runs (or continues) the simulation to `t_end`, writing CSV rows, progress and checkpoints.
pub fn run(cfg: &Config) -> Result<Summary, String> {
    let session = Instant::now();
    let given = |f: &str| cfg.given.iter().any(|g| g == f);
    let checkpoint_path = match &cfg.resume {
        Some(file) if !given("--checkpoint") => file.clone(),
        _ => cfg.checkpoint.clone(),
    };
    let (mut sim, mut next_output, wall0, csv_path, out_dt, t_end, legacy) = match &cfg.resume {
        Some(file) => {
            let ck = load_checkpoint(file)?;
            let csv = if given("--csv") {
                cfg.csv.clone()
            } else {
                ck.csv.clone()
            };
            let out_dt = if given("--out-dt") {
                cfg.out_dt
            } else {
                ck.out_dt
            };
            if out_dt != ck.out_dt {
                return Err(format!(
                    "--out-dt {out_dt} differs from the checkpoint's {}",
                    ck.out_dt
                ));
            }
            let t_end = if given("--t-end") {
                cfg.t_end
            } else {
                ck.t_end
            };
            let legacy = truncate_csv(&csv, ck.next_output)?;
            let sim = Simulation::from_state(ck.state)
                .map_err(|e| format!("cannot restore the checkpoint: {e}"))?;
            (sim, ck.next_output, ck.wall_s, csv, out_dt, t_end, legacy)
        }
        None => {
            cluster_output_indices(&cfg.clusters_at, cfg.out_dt, cfg.t_end)?;
            let clusters = (!cfg.clusters_at.is_empty()).then(|| clusters_path(cfg, &cfg.csv));
            for path in [Some(&cfg.csv), Some(&cfg.checkpoint), clusters.as_ref()]
                .into_iter()
                .flatten()
            {
                if path.exists() && !cfg.force {
                    return Err(format!(
                        "{} exists: continue it with --resume {} or overwrite with --force",
                        path.display(),
                        cfg.checkpoint.display()
                    ));
                }
            }
            let t = Instant::now();
            let sim = Simulation::new(&cfg.params)
                .map_err(|e| format!("cannot set up the simulation: {e}"))?;
            if !cfg.quiet {
                eprintln!(
                    "set up N = {} (L = {:.3}, dt = {}) in {:.1} s",
                    cfg.params.n_particles,
                    sim.box_length(),
                    sim.time_step(),
                    t.elapsed().as_secs_f64()
                );
            }
            let mut header = String::from(CSV_HEADER);
            header.push('\n');
            write_atomically(&cfg.csv, header.as_bytes())?;
            if let Some(path) = &clusters {
                write_rows(path, CLUSTERS_HEADER, &[])?;
            }
            (sim, 0, 0.0, cfg.csv.clone(), cfg.out_dt, cfg.t_end, false)
        }
    };
    let cluster_outputs = cluster_output_indices(&cfg.clusters_at, out_dt, t_end)?;
    let clusters_csv = clusters_path(cfg, &csv_path);
    if cfg.resume.is_some() && !cluster_outputs.is_empty() {
        truncate_clusters_csv(&clusters_csv, (next_output as f64 - 0.5) * out_dt)?;
    }
    let p = *sim.params();
    let mut analyzers = RowAnalyzers::new(p.elastic_strength, p.coulomb_strength)?;
    let mut csv = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .map_err(|e| format!("cannot open {}: {e}", csv_path.display()))?;
    let wall = |session: &Instant| wall0 + session.elapsed().as_secs_f64();
    let checkpoint = |sim: &Simulation, next_output: u64, wall_s: f64| {
        save_checkpoint(
            &checkpoint_path,
            &Checkpoint {
                format: CHECKPOINT_FORMAT,
                state: sim.state().clone(),
                next_output,
                out_dt,
                t_end,
                wall_s,
                csv: csv_path.clone(),
            },
        )
    };
    let (step0, time0) = (sim.steps_taken(), sim.time());
    let mut rows_written = 0;
    let mut last_progress = Instant::now();
    let mut last_checkpoint = Instant::now();
    // The run is cut into calls on a fixed time grid (CALLS_PER_OUTPUT per output interval),
    // never by the wall clock: with multiple time stepping each call ends on a whole outer step,
    // so the trajectory depends on where calls end (docs/md-mts.md), and a clock-driven cut
    // would make it depend on the machine. Progress and checkpoints are only looked at there.
    let grid = out_dt / CALLS_PER_OUTPUT;
    loop {
        // Re-read every chunk: an adaptive step may change it.
        let h = sim.time_step();
        let t_out = next_output as f64 * out_dt;
        // An output row when the clock is at its grid point (advance_to's rounding).
        if t_out <= t_end + 0.5 * h && sim.time() >= t_out - 0.5 * h {
            let mut row = output_row(&sim, &mut analyzers, legacy, wall(&session))?;
            row.push('\n');
            csv.write_all(row.as_bytes())
                .and_then(|_| csv.flush())
                .map_err(|e| format!("cannot write {}: {e}", csv_path.display()))?;
            if cluster_outputs.contains(&next_output) {
                let rows = cluster_rows(sim.time(), &analyzers.default, cfg.clusters_min_mass);
                std::fs::OpenOptions::new()
                    .append(true)
                    .open(&clusters_csv)
                    .and_then(|mut f| f.write_all(rows.as_bytes()))
                    .map_err(|e| format!("cannot write {}: {e}", clusters_csv.display()))?;
            }
            next_output += 1;
            rows_written += 1;
            continue;
        }
        if sim.time() >= t_end - 0.5 * h {
            break;
        }
        let next_grid = ((sim.time() / grid).round() + 1.0) * grid;
        // A grid finer than the time step (--out-dt below 10 dt) would not move the clock: at
        // least one step per call (only that case differs from the grid, which stays fixed).
        let target = t_out.min(t_end).min(next_grid).max(sim.time() + h);
        sim.advance_to(target)
            .map_err(|e| format!("cannot advance to t* = {target}: {e}"))?;
        if !cfg.quiet && last_progress.elapsed().as_secs_f64() >= cfg.progress_every {
            last_progress = Instant::now();
            let elapsed = session.elapsed().as_secs_f64();
            let steps_s = (sim.steps_taken() - step0) as f64 / elapsed;
            let rate_t = (sim.time() - time0) / elapsed;
            eprintln!(
                "t* = {:.3} / {t_end} ({:.1} %), {steps_s:.2} steps/s, {:.2} t*/h, ETA {}, \
                 collisions {}",
                sim.time(),
                100.0 * sim.time() / t_end.max(f64::MIN_POSITIVE),
                rate_t * 3600.0,
                hms((t_end - sim.time()) / rate_t),
                sim.collisions()
            );
        }
        if last_checkpoint.elapsed().as_secs_f64() >= cfg.checkpoint_every {
            checkpoint(&sim, next_output, wall(&session))?;
            last_checkpoint = Instant::now();
            if !cfg.quiet {
                eprintln!(
                    "checkpoint {} at t* = {:.3}",
                    checkpoint_path.display(),
                    sim.time()
                );
            }
        }
    }
    checkpoint(&sim, next_output, wall(&session))?;
    let summary = Summary {
        t_star: sim.time(),
        steps: sim.steps_taken(),
        rows_written,
        wall_s: wall(&session),
    };
    if !cfg.quiet {
        let mut s = String::new();
        let _ = write!(
            s,
            "done: t* = {:.3} after {} steps, {} rows to {}, wall {} (all sessions), checkpoint {}",
            summary.t_star,
            summary.steps,
            summary.rows_written,
            csv_path.display(),
            hms(summary.wall_s),
            checkpoint_path.display()
        );
        eprintln!("{s}");
    }
    Ok(summary)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let code = match parse_args(&args) {
        Ok(None) => {
            print!("{USAGE}");
            0
        }
        Ok(Some(cfg)) => match run(&cfg) {
            Ok(_) => 0,
            Err(e) => {
                eprintln!("paper_run: {e}");
                1
            }
        },
        Err(e) => {
            eprintln!("paper_run: {e}");
            2
        }
    };
    std::process::exit(code);
}

#[cfg(test)]
mod clusters_tests {
    //! The per-cluster table (run from tests/paper_run.rs, which includes this file).
    use super::*;

    fn args(list: &[&str]) -> Config {
        let v: Vec<String> = list.iter().map(|s| s.to_string()).collect();
        parse_args(&v).unwrap().unwrap()
    }

    fn times(path: &Path) -> Vec<String> {
        read_rows(path, CLUSTERS_HEADER)
            .unwrap()
            .iter()
            .map(|r| r.split(',').next().unwrap().to_string())
            .collect()
    }

    #[test]
    fn cluster_table_is_written_at_the_chosen_times_and_resumed_without_duplicates() {
        let d = std::env::temp_dir().join(format!("chargedgas-clusters-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let (csv, ck) = (d.join("a.csv"), d.join("a.ckpt"));
        let (csv, ck) = (csv.to_str().unwrap(), ck.to_str().unwrap());
        let scene = ["--n", "300", "--out-dt", "0.5", "--quiet", "--csv", csv];
        let mut first = scene.to_vec();
        first.extend(["--checkpoint", ck, "--t-end", "2", "--clusters-at", "1,2"]);
        run(&args(&first)).unwrap();
        let table = d.join("a_clusters.csv");
        let before = times(&table);
        assert!(!before.is_empty(), "bound clusters by t* = 2");
        // An interrupted tail: rows of a later time written after the checkpoint.
        let mut f = std::fs::OpenOptions::new()
            .append(true)
            .open(&table)
            .unwrap();
        f.write_all(b"2.500000,7,1.0,0e0\n").unwrap();
        drop(f);
        run(&args(&[
            "--resume",
            ck,
            "--t-end",
            "3",
            "--clusters-at",
            "1,2,3",
            "--quiet",
        ]))
        .unwrap();
        let after = times(&table);
        assert_eq!(
            after[..before.len()],
            before[..],
            "rows before the resume kept"
        );
        assert!(after[before.len()..].iter().all(|t| t.starts_with("2.99")));
        assert!(after.len() > before.len(), "clusters at t* = 3 appended");
        // A time off the output grid is refused before anything is written.
        let (csv2, ck2) = (d.join("b.csv"), d.join("b.ckpt"));
        let err = run(&args(&[
            "--n",
            "300",
            "--t-end",
            "2",
            "--clusters-at",
            "1.25",
            "--csv",
            csv2.to_str().unwrap(),
            "--checkpoint",
            ck2.to_str().unwrap(),
            "--quiet",
        ]))
        .unwrap_err();
        assert!(
            err.contains("--clusters-at: 1.25 is not an output time"),
            "{err}"
        );
        assert!(!csv2.exists() && !ck2.exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn an_output_interval_below_ten_steps_still_advances() {
        let d = std::env::temp_dir().join(format!("chargedgas-fine-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let (csv, ck) = (d.join("f.csv"), d.join("f.ckpt"));
        let summary = run(&args(&[
            "--n",
            "300",
            "--t-end",
            "0.03",
            "--out-dt",
            "0.01",
            "--csv",
            csv.to_str().unwrap(),
            "--checkpoint",
            ck.to_str().unwrap(),
            "--quiet",
        ]))
        .unwrap();
        // dt = 0.005136: the clock ends on the step nearest to 0.03 (6 steps), a row per 0.01.
        assert_eq!(summary.steps, 6);
        assert_eq!(summary.rows_written, 4);
        let _ = std::fs::remove_dir_all(&d);
    }
}

#[cfg(test)]
mod variant_columns_tests {
    //! The analysis-variant columns and the legacy layout (run from tests/paper_run.rs).
    use super::*;

    fn args(list: &[&str]) -> Config {
        let v: Vec<String> = list.iter().map(|s| s.to_string()).collect();
        parse_args(&v).unwrap().unwrap()
    }

    fn temp_dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("chargedgas-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// The CSV's header and its rows as columns by name.
    fn table(path: &Path) -> (String, Vec<std::collections::HashMap<String, f64>>) {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().to_string();
        let names: Vec<&str> = header.split(',').collect();
        let rows = lines
            .map(|l| {
                let cells: Vec<&str> = l.split(',').collect();
                assert_eq!(cells.len(), names.len(), "row {l}");
                names
                    .iter()
                    .zip(cells)
                    .map(|(n, c)| (n.to_string(), c.parse::<f64>().unwrap()))
                    .collect()
            })
            .collect();
        (header, rows)
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 * a.abs().max(b.abs())
    }

    #[test]
    fn variant_columns_agree_with_the_default_analysis_where_they_must() {
        let d = temp_dir("variants");
        let (csv, ck) = (d.join("v.csv"), d.join("v.ckpt"));
        // φ = 0.01: L = 25.0, two flow cells of 10 per edge (four of 5), so the local flow and
        // the mean velocity differ.
        run(&args(&[
            "--n",
            "300",
            "--phi",
            "0.01",
            "--t-end",
            "3",
            "--out-dt",
            "0.5",
            "--threads",
            "1",
            "--csv",
            csv.to_str().unwrap(),
            "--checkpoint",
            ck.to_str().unwrap(),
            "--quiet",
        ]))
        .unwrap();
        let (header, rows) = table(&csv);
        assert_eq!(header, CSV_HEADER);
        assert_eq!(rows.len(), 7);
        let k = 1.0;
        for r in &rows {
            let (n_agg, t, dq2, d_agg) = (r["N_agg"], r["T"], r["dq2"], r["d"]);
            // The distance rule joins every bound pair and the colliding ones too.
            assert!(r["N_agg_distance"] <= n_agg, "{r:?}");
            // The cell means remove more kinetic energy than the system's mean velocity alone:
            // Σ m|v − V_c|² = 3 N_agg T_uncorr ≤ Σ m|v − V̄|² = 3 (N_agg − 1) T_global.
            assert!(n_agg * r["T_uncorr"] <= (n_agg - 1.0) * r["T_global"] * (1.0 + 1e-12));
            assert!(r["T_uncorr"] < t, "{r:?}");
            // No cluster spans the box of so small and young a gas.
            assert_eq!((r["dq2_finite"], r["B_finite"]), (dq2, r["B"]));
            if t > 0.0 && dq2 > 0.0 {
                assert!(close(r["B_global"], k * dq2 / (r["T_global"] * d_agg)));
                assert!(close(r["B_uncorr"], k * dq2 / (r["T_uncorr"] * d_agg)));
                assert!(close(r["B_free"], k * r["dq2_free"] / t));
                assert!(close(
                    r["B_monomers"],
                    k * r["dq2_monomers"] / r["T_monomers"]
                ));
            }
            if n_agg == 300.0 {
                // No aggregate yet: monomers, free monomers and aggregates are one population.
                assert!(close(r["dq2_free"], dq2) && close(r["dq2_monomers"], dq2));
                assert!(close(r["T_monomers"], t));
            }
        }
        assert!(
            rows.iter().any(|r| r["N_agg_distance"] < r["N_agg"]),
            "colliding pairs"
        );
        assert!(rows.iter().any(|r| r["T_global"] != r["T"]), "a local flow");
        // The monomers' column is the variance of the particles' charges.
        let sim = Simulation::from_state(load_checkpoint(&ck).unwrap().state).unwrap();
        let q = sim.charges();
        let mean = q.iter().sum::<f64>() / q.len() as f64;
        let var = q.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / q.len() as f64;
        assert!(close(rows[6]["dq2_monomers"], var), "{var}");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_legacy_csv_is_continued_in_its_own_layout() {
        let d = temp_dir("legacy");
        let scene = ["--n", "300", "--out-dt", "0.5", "--threads", "1", "--quiet"];
        let (straight, straight_ck) = (d.join("s.csv"), d.join("s.ckpt"));
        let (cut, cut_ck) = (d.join("c.csv"), d.join("c.ckpt"));
        let mut a = scene.to_vec();
        a.extend(["--t-end", "2.5", "--csv", straight.to_str().unwrap()]);
        a.extend(["--checkpoint", straight_ck.to_str().unwrap()]);
        run(&args(&a)).unwrap();
        let mut a = scene.to_vec();
        a.extend(["--t-end", "1.3", "--csv", cut.to_str().unwrap()]);
        a.extend(["--checkpoint", cut_ck.to_str().unwrap()]);
        run(&args(&a)).unwrap();
        // The cut run as a run started before the variant columns wrote it.
        let legacy_row = |l: &str| {
            let cells: Vec<&str> = l.split(',').collect();
            let mut kept = cells[..12].to_vec();
            kept.push(cells[cells.len() - 1]);
            kept.join(",")
        };
        let text = std::fs::read_to_string(&cut).unwrap();
        let rows: Vec<String> = text.lines().skip(1).map(legacy_row).collect();
        write_rows(&cut, CSV_HEADER_LEGACY, &rows).unwrap();
        run(&args(&[
            "--resume",
            cut_ck.to_str().unwrap(),
            "--t-end",
            "2.5",
            "--quiet",
        ]))
        .unwrap();
        let without_wall = |l: &str| l.rsplit_once(',').unwrap().0.to_string();
        let resumed = read_rows(&cut, CSV_HEADER_LEGACY).unwrap();
        let expected: Vec<String> = read_rows(&straight, CSV_HEADER)
            .unwrap()
            .iter()
            .map(|l| without_wall(&legacy_row(l)))
            .collect();
        assert_eq!(expected.len(), 6);
        assert_eq!(
            resumed.iter().map(|l| without_wall(l)).collect::<Vec<_>>(),
            expected
        );
        let _ = std::fs::remove_dir_all(&d);
    }
}
