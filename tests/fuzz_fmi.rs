//! The call-sequence fuzzer of both FMUs' C entry points (src/bin/fuzz_fmi.rs), run briefly in
//! CI: a few seconds of random sequences in child processes, every FMU with every API it offers
//! (FMI 2.0 and 3.0, co-simulation and Model Exchange), with the FMI state machines as oracle.
//! The longer run and its totals are in docs/reliability.md.

use std::process::Command;

#[test]
fn a_short_fuzz_run_of_both_fmus_finds_nothing() {
    let out = Command::new(env!("CARGO_BIN_EXE_fuzz_fmi"))
        .args(["--seconds", "6", "--seed", "8", "--batch", "10"])
        .output()
        .expect("run the fuzzer");
    let text = String::from_utf8_lossy(&out.stdout);
    let total = text
        .lines()
        .find(|l| l.starts_with("TOTAL"))
        .unwrap_or_else(|| panic!("no TOTAL line:\n{text}"));
    assert!(out.status.success(), "{text}");
    assert!(
        total.contains("findings=0") && total.contains("crashed_batches=0"),
        "{total}"
    );
    // It really ran: both FMUs, and corrupted states among the calls.
    let field = |name: &str| -> u64 {
        total
            .split_whitespace()
            .find_map(|kv| kv.strip_prefix(name))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0)
    };
    assert!(field("cases=") >= 20, "{total}");
    assert!(field("calls=") >= 200, "{total}");
    assert!(field("corrupted_states=") >= 10, "{total}");
}

/// The TOTAL line of a fuzzer run with `args`, and whether it exited with success.
fn total_of(args: &[&str]) -> (String, bool) {
    let out = Command::new(env!("CARGO_BIN_EXE_fuzz_fmi"))
        .args(args)
        .output()
        .expect("run the fuzzer");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    let total = text
        .lines()
        .find(|l| l.starts_with("TOTAL"))
        .unwrap_or_else(|| panic!("no TOTAL line:\n{text}"))
        .to_string();
    (total, out.status.success())
}

#[test]
fn each_api_alone_runs_and_finds_nothing() {
    for api in ["fmi2-me", "fmi3", "fmi3-me"] {
        let (total, ok) = total_of(&[
            "--seconds",
            "0",
            "--seed",
            "4",
            "--batch",
            "5",
            "--fmu",
            "kinetic",
            "--api",
            api,
        ]);
        assert!(ok, "{total}");
        assert!(
            total.contains("cases=5 ") && total.contains("findings=0"),
            "{total}"
        );
    }
    // The MD FMU has no Model Exchange: nothing to run.
    let out = Command::new(env!("CARGO_BIN_EXE_fuzz_fmi"))
        .args(["--seconds", "0", "--fmu", "md", "--api", "fmi3-me"])
        .output()
        .expect("run the fuzzer");
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn the_fuzzer_catches_and_minimises_a_planted_finding() {
    // The canary property ("no step advances the time") is false: the fuzzer must report it,
    // with a reproducer cut down to the few calls a step needs (setup, enter, exit, step).
    let out = Command::new(env!("CARGO_BIN_EXE_fuzz_fmi"))
        .args([
            "--seconds",
            "0",
            "--seed",
            "3",
            "--batch",
            "5",
            "--fmu",
            "kinetic",
            "--canary",
        ])
        .output()
        .expect("run the fuzzer");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "{text}");
    let finding = text
        .lines()
        .position(|l| l.starts_with("FINDING") && l.contains("canary"))
        .unwrap_or_else(|| panic!("no canary finding:\n{text}"));
    let reproducer = text.lines().nth(finding + 1).unwrap_or_default();
    let calls: usize = reproducer
        .split("reproducer (")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(usize::MAX);
    assert!(calls <= 5, "not minimised: {reproducer}");
}

#[test]
fn the_fuzzer_catches_a_planted_finding_in_fmi3_model_exchange() {
    // The canary also covers fmi3SetTime: the reproducer is enter, exit, set time.
    let out = Command::new(env!("CARGO_BIN_EXE_fuzz_fmi"))
        .args([
            "--seconds",
            "0",
            "--seed",
            "3",
            "--batch",
            "5",
            "--fmu",
            "kinetic",
            "--api",
            "fmi3-me",
            "--canary",
        ])
        .output()
        .expect("run the fuzzer");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "{text}");
    let reproducer = text
        .lines()
        .skip_while(|l| !(l.starts_with("FINDING") && l.contains("api=fmi3-me")))
        .nth(1)
        .unwrap_or_else(|| panic!("no fmi3-me canary finding:\n{text}"));
    assert!(
        reproducer.contains("reproducer (3 calls)") && reproducer.contains("SetTime"),
        "{reproducer}"
    );
}
