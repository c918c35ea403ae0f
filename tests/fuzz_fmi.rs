//! The call-sequence fuzzer of both FMUs' C entry points (src/bin/fuzz_fmi.rs), run briefly in
//! CI: a few seconds of random sequences in child processes, with the FMI 2.0 state machine as
//! oracle. The longer run and its totals are in docs/reliability.md.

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
