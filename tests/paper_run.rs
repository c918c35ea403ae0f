//! The paper-scale run command (examples/paper_run.rs, issue 13 item 8) on a small scene: a run
//! cut by a checkpoint and resumed gives the same trajectory bit for bit as a straight run, and
//! the resumed CSV has the same rows, none twice, even when rows were written after the
//! checkpoint was taken (an interrupted run).

#[allow(dead_code)]
#[path = "../examples/paper_run.rs"]
mod paper_run;

use paper_run::{load_checkpoint, parse_args, run, Config, CSV_HEADER};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "chargedgas-paper-run-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn config(args: &[&str]) -> Config {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    parse_args(&args).unwrap().unwrap()
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The CSV rows without the wall-clock column (the only one that may differ).
fn rows(csv: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(CSV_HEADER));
    lines
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

const SCENE: &[&str] = &[
    "--n",
    "300",
    "--k",
    "1",
    "--c-dq",
    "0.1",
    "--threads",
    "2",
    "--out-dt",
    "0.5",
    "--quiet",
];

#[test]
fn checkpoint_and_resume_continue_bit_for_bit_without_duplicate_rows() {
    let d = dir("resume");
    let (straight_csv, straight_ck) = (d.join("straight.csv"), d.join("straight.ckpt"));
    let (cut_csv, cut_ck) = (d.join("cut.csv"), d.join("cut.ckpt"));
    let mut args = SCENE.to_vec();
    args.extend([
        "--t-end",
        "2.5",
        "--csv",
        path(&straight_csv),
        "--checkpoint",
    ]);
    args.push(path(&straight_ck));
    let straight = run(&config(&args)).unwrap();
    assert_eq!(straight.rows_written, 6, "rows at t* = 0, 0.5, ..., 2.5");

    // First part to t* = 1.3 (between two output points), then an interrupted tail: a row
    // written after the checkpoint, which the resume must drop and compute again.
    let mut args = SCENE.to_vec();
    args.extend(["--t-end", "1.3", "--csv", path(&cut_csv), "--checkpoint"]);
    args.push(path(&cut_ck));
    let first = run(&config(&args)).unwrap();
    assert_eq!(first.rows_written, 3);
    let mid = load_checkpoint(&cut_ck).unwrap();
    assert_eq!(mid.next_output, 3);
    let mut text = std::fs::read_to_string(&cut_csv).unwrap();
    text.push_str("1.500000,garbage from an interrupted run\n");
    std::fs::write(&cut_csv, text).unwrap();

    let resumed = run(&config(&[
        "--resume",
        path(&cut_ck),
        "--t-end",
        "2.5",
        "--quiet",
    ]))
    .unwrap();
    assert_eq!(resumed.rows_written, 3);
    assert_eq!(resumed.steps, straight.steps);

    let a = load_checkpoint(&straight_ck).unwrap();
    let b = load_checkpoint(&cut_ck).unwrap();
    assert!(a.state.params().charge_exchange > 0.0);
    assert_eq!(
        a.state, b.state,
        "the resumed trajectory differs from the straight one"
    );
    assert_eq!(rows(&straight_csv), rows(&cut_csv));
    // The scene did something: collisions happened and charges grew (dq2 > 0 at the end).
    let last = rows(&straight_csv).pop().unwrap();
    let fields: Vec<&str> = last.split(',').collect();
    assert!(fields[3].parse::<f64>().unwrap() > 0.0, "dq2 in {last}");
    assert!(
        fields[10].parse::<u64>().unwrap() > 0,
        "collisions in {last}"
    );
    // The cut really was in the middle.
    assert_ne!(mid.state, a.state);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_command_lines_are_clear_errors() {
    let parse = |a: &[&str]| parse_args(&a.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    let err = |a: &[&str]| parse(a).unwrap_err();
    assert!(err(&["--n", "abc"]).contains("--n: expected a whole number"));
    assert!(err(&["--n"]).contains("--n needs a value"));
    assert!(err(&["--t-end", "-1"]).contains("--t-end"));
    assert!(err(&["--phi", "0.9"]).contains("phi"));
    assert!(err(&["--bogus"]).contains("unknown argument '--bogus'"));
    assert!(err(&["--resume", "x.ckpt", "--n", "10"]).contains("cannot be combined with --resume"));
    assert!(parse(&["--help"]).unwrap().is_none());
    let c = parse(&[]).unwrap().unwrap();
    assert_eq!(
        (
            c.params.n_particles,
            c.params.phi,
            c.params.coulomb_strength,
            c.params.charge_exchange
        ),
        (50_016, 0.076, 1.0, 0.1)
    );
    assert_eq!((c.t_end, c.out_dt, c.params.threads), (1000.0, 1.0, 2));

    let d = dir("errors");
    let missing = d.join("missing.ckpt");
    let e = run(&config(&["--resume", path(&missing), "--quiet"])).unwrap_err();
    assert!(e.contains("cannot read checkpoint"), "{e}");
    let junk = d.join("junk.ckpt");
    std::fs::write(&junk, b"not a checkpoint").unwrap();
    let e = run(&config(&["--resume", path(&junk), "--quiet"])).unwrap_err();
    assert!(e.contains("is not a paper_run checkpoint"), "{e}");
    // A fresh run does not overwrite an existing table.
    let csv = d.join("t.csv");
    std::fs::write(&csv, "keep me").unwrap();
    let ck = d.join("t.ckpt");
    let e = run(&config(&[
        "--n",
        "300",
        "--t-end",
        "0.1",
        "--quiet",
        "--csv",
        path(&csv),
        "--checkpoint",
        path(&ck),
    ]))
    .unwrap_err();
    assert!(e.contains("exists"), "{e}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "keep me");
    let _ = std::fs::remove_dir_all(&d);
}
