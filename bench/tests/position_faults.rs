//! End to end: `position-bias` and `position-dropout` through the real processes in lockstep.
//! The estimator flags the unit, falls back to another triple and says so in each estimate
//! (the report's `estimator.flagged_ticks` and `estimator.fallback.*`, the record's
//! `flagged_units` and `method`); the closed loop still passes, as without the faults to
//! 0.05°; and two runs with the faults are bit-identical.

mod support;

use support::*;

/// The sail-angle PD law on the default NPFEM sail for 400 s at 10 Hz.
const BASE: &str = r#"
name = "position-faults"
sail = { initial = { sail-angle-deg = 30.0, clock-angle-deg = 90.0 }, propulsion = { model = "none" } }
duration-s = 400
control-hz = 10
[controller]
law = "pd"
sail-angle-deg = 10
clock-angle-deg = 90
[calibration]
enabled = false
[record]
state-every = 100
[[assert]]
metric = "estimator.axis_error_max_deg"
max = 0.25
why = "the plane of the units against the axis of the angular momentum (0.236° without faults)"
[[assert]]
metric = "control.clock_angle_error_max_deg"
max = 1.0
[[assert]]
metric = "commands.rejected"
max = 0
"#;

/// Unit 5 (of the triple 1, 5, 9) biased 400 m from 100 s to 300 s, units 1 and 9 without a
/// reading from 200 s to 250 s (then every unit of the triple is flagged).
const FAULTS: &str = r#"
[[event]]
at-s = 100
until-s = 300
kind = "position-bias"
unit = 5
bias-m = [0.0, 300.0, 264.6]
[[event]]
at-s = 200
duration-s = 50
kind = "position-dropout"
unit = 1
[[event]]
at-s = 200
duration-s = 50
kind = "position-dropout"
unit = 9
[[assert]]
metric = "estimator.flagged_ticks"
min = 2000
max = 2000
why = "the biased unit is flagged from 100 s to 300 s, and no unit before or after"
"#;

fn run(
    dir: &std::path::Path,
    tag: &str,
    scenario: &str,
) -> (serde_json::Value, std::path::PathBuf) {
    let scenario = write(dir, &format!("{tag}.toml"), scenario);
    let out = dir.join(tag);
    let p = prefix(tag);
    let result = run_scenario(&scenario, &out, &p);
    assert_eq!(result.status.code(), Some(0), "{}", text(&result));
    assert_nothing_left(&p);
    (report(&out), out.join("run.mcap"))
}

#[test]
fn a_flagged_unit_falls_back_to_another_triple_and_the_loop_passes_bit_identically() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let faulty = format!("{BASE}{FAULTS}");
    let (r, mcap) = run(dir.path(), "posfault-a", &faulty);
    let est = &r["estimator"];
    assert_eq!(est["flagged_ticks"], 2000.0);
    assert_eq!(est["fallback"]["other_triple"], 2000.0);
    assert_eq!(est["fallback"]["plane_fit"], 0.0);
    assert_eq!(est["fallback"]["hold"], 0.0);
    let estimates = topic_records(&mcap, "/estimate");
    let at = |t: f64| {
        estimates
            .iter()
            .find(|e| (e["t_s"].as_f64().unwrap() - t).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no estimate at {t} s"))
    };
    for (t, flagged, method) in [
        (50.0, vec![], "three-point"),
        (150.0, vec![5], "other-triple"),
        (220.0, vec![1, 5, 9], "other-triple"),
        (280.0, vec![5], "other-triple"),
        (350.0, vec![], "three-point"),
    ] {
        let e = at(t);
        assert_eq!(e["flagged_units"], serde_json::json!(flagged), "t = {t}");
        assert_eq!(e["method"], method, "t = {t}");
    }
    // The fallback sees what the configured triple sees without the faults: the same axis
    // error against the truth, to 0.01°, and the same closed loop, to 0.05° (another triple
    // of the flexible sail's units spans a plane a few hundredths of a degree off).
    let (clean, _) = run(dir.path(), "posfault-clean", BASE);
    assert_eq!(clean["estimator"]["flagged_ticks"], 0.0);
    let value = |r: &serde_json::Value, group: &str, key: &str| r[group][key].as_f64().unwrap();
    for (group, key, tolerance) in [
        ("estimator", "axis_error_max_deg", 0.01),
        ("control", "sail_angle_deg", 0.05),
        ("control", "clock_angle_error_max_deg", 0.05),
    ] {
        let (a, b) = (value(&r, group, key), value(&clean, group, key));
        assert!(
            (a - b).abs() <= tolerance,
            "{group}.{key}: {a} with faults, {b} without"
        );
    }
    // Lockstep with the faults: the second run's estimates and commands are the first's.
    let (_, again) = run(dir.path(), "posfault-b", &faulty);
    assert_eq!(estimates, topic_records(&again, "/estimate"));
    assert_eq!(commands(&mcap), commands(&again));
}
