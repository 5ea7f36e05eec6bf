//! Every shipped scenario of class `fast` passes (`esail-bench validate`: the lockstep ones two
//! at a time, then the realtime ones alone), and every shipped scenario,
//! fast or long, passes `esail-bench check`.

mod support;

use support::*;

#[test]
fn every_shipped_scenario_is_valid() {
    ensure_c_example(); // quickstart-c.toml runs it: check wants the program there
    let dir = repo().join("configs/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 10, "{} scenarios", files.len());
    let out = bench_cmd().arg("check").args(&files).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn every_fast_scenario_passes() {
    ensure_process_binaries();
    ensure_c_example();
    let out_dir = tempfile::tempdir().unwrap();
    let result = bench_cmd()
        .args([
            "validate",
            "--jobs",
            "2",
            "--out",
            out_dir.path().to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&result.stdout);
    // The table of verdicts is the last part of the output.
    let table = &stdout[stdout.find("scenario ").unwrap_or(0)..];
    println!("{table}");
    assert_eq!(
        result.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(
        table.contains("quickstart") && table.contains("timing-controller-crash"),
        "{table}"
    );
    assert!(!table.contains("FAIL"), "{table}");
}
