//! `esail-bench budget` end to end on a tiny scenario: the command-delay search and the
//! realtime latency run, whose loop latency p99.9 gives the headroom column. The latency run
//! is shorter than the scenario and drops its assertions (an assertion window ending after
//! the shortened run would make it invalid).

mod support;

use support::*;

#[test]
fn a_budget_has_the_margin_the_latency_and_the_headroom() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(
        dir.path(),
        "tiny.toml",
        &format!(
            r#"name = "tiny"
sail = {:?}
duration-s = 20
control-hz = 1
[controller]
law = "spin-rate"
[calibration]
enabled = false
[[assert]]
metric = "commands.rejected"
window-s = [15.0, 20.0]
max = 0
"#,
            small_sail()
        ),
    );
    let out = dir.path().join("budget");
    let result = run_bench(&[
        "budget",
        scenario.to_str().unwrap(),
        "--fault",
        "command-delay",
        "--latency-s",
        "10",
        "--rtf",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(result.status.code(), Some(0), "{}", text(&result));
    let budget: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("budget.json")).unwrap()).unwrap();
    let row = &budget["rows"][0];
    assert_eq!(
        row["margins"]["command-delay"]["end"]["end"],
        "holds-up-to-max"
    );
    let latency_us = row["loop_latency_p999_us"].as_f64().expect("a latency");
    assert!(latency_us > 0.0, "{latency_us}");
    let table = std::fs::read_to_string(out.join("budget.md")).unwrap();
    let headroom = format!("{:.0}×", 10_000.0 * 1e3 / latency_us);
    assert!(table.contains(&headroom), "{table}");
}
