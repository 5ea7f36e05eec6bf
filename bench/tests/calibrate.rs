//! `esail-bench calibrate`: the timer floor, the echo floor and the raw iceoryx2 floor, measured
//! side by side, and nothing of the raw chain left behind.

mod support;

use serde_json::Value;
use support::{ensure_process_binaries, run_bench};

#[test]
fn calibrate_reports_the_raw_floor_beside_the_echo_floor_and_cleans_up() {
    ensure_process_binaries();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("floor.json");
    let run = run_bench(&[
        "calibrate",
        "--duration-s",
        "1",
        "--tick-hz",
        "100",
        "--out",
        out.to_str().unwrap(),
    ]);
    let text = format!(
        "{}\n{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(run.status.code(), Some(0), "{text}");
    assert!(!text.contains("floor failed"), "{text}");
    let json: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let raw = &json["floor"]["timing"]["floor"]["raw"];
    // 1 s at 100 Hz: 100 round trips, each leg measured once per round trip.
    let count = raw["loop_latency_us"]["count"].as_f64().unwrap();
    assert_eq!(count, 100.0, "{raw:#}");
    for leg in [
        "plant_to_estimator_us",
        "estimator_to_controller_us",
        "controller_to_plant_us",
    ] {
        assert_eq!(raw["hop"][leg]["count"].as_f64(), Some(count), "{leg}");
    }
    let p50 = |v: &Value| v["p50"].as_f64().unwrap();
    // Each round trip is its three legs and the relays' turnarounds (1 % for the histograms'
    // bucket resolution).
    let legs: f64 = [
        "plant_to_estimator_us",
        "estimator_to_controller_us",
        "controller_to_plant_us",
    ]
    .iter()
    .map(|l| raw["hop"][*l]["mean"].as_f64().unwrap())
    .sum();
    let mean = raw["loop_latency_us"]["mean"].as_f64().unwrap();
    assert!(
        mean >= 0.99 * legs,
        "mean loop {mean} µs < the legs' {legs} µs\n{raw:#}"
    );
    assert!(p50(&raw["loop_latency_us"]) > 0.0);
    assert!(
        json["floor"]["timing"]["floor"]["loop_latency_us"]["count"]
            .as_f64()
            .unwrap()
            > 0.0,
        "the echo floor ran too"
    );
    // The relays exited and the raw services are gone.
    let leftovers: Vec<String> = std::fs::read_dir("/tmp/iceoryx2/services")
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.contains("esail-raw"))
                .collect()
        })
        .unwrap_or_default();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}
