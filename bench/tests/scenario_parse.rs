//! Scenario parsing and validation: one test per kind of mistake, each checking that the
//! message names the file, the key and what was expected.

use esail_bench::scenario::{
    DelayedStream, EventAction, SailFacts, SailSource, Scenario, ScenarioError, TimingMode,
};
use std::path::Path;

const FACTS: SailFacts = SailFacts {
    plant_rate_hz: 100.0,
    n_main: 12,
    voltage_limit_v: 40e3,
    has_aux: true,
    elements_per_main: 5,
    model: "npfem",
};

const GOOD: &str = r#"
sail = "../sails/default.toml"
duration-s = 120
mode = "realtime"
rtf = 20
control-hz = 10
[controller]
law = "sail-angle-pd"
sail-angle-deg = 30
clock-angle-deg = 90
[[event]]
at-s = 60
kind = "setpoint"
sail-angle-deg = 10
[[event]]
at-s = 30
kind = "inject-delay"
stream = "command"
delay-ms = 150
[[event]]
at-s = 90
kind = "restart"
[[assert]]
metric = "control.sail_angle_error_deg"
max = 1.0
window-s = [100, 120]
"#;

fn path() -> &'static Path {
    Path::new("/scen/dir/case.toml")
}

/// Parse and validate; the error's text.
fn error_of(text: &str) -> String {
    match Scenario::from_toml_str(text, path()).and_then(|s| s.validate(&FACTS)) {
        Ok(()) => panic!("accepted:\n{text}"),
        Err(e) => {
            let msg = e.to_string();
            assert!(msg.contains("/scen/dir/case.toml"), "no file in: {msg}");
            msg
        }
    }
}

fn with(extra_top: &str, replace: (&str, &str)) -> String {
    format!("{extra_top}\n{}", GOOD.replace(replace.0, replace.1))
}

#[test]
fn a_good_scenario_parses_with_its_timeline_sorted_and_setpoints_resolved() {
    let s = Scenario::from_toml_str(GOOD, path()).unwrap();
    s.validate(&FACTS).unwrap();
    assert_eq!(s.name, "case");
    assert_eq!(s.mode, TimingMode::Realtime);
    assert_eq!(
        s.sail,
        SailSource::File(Path::new("/scen/dir/../sails/default.toml").into())
    );
    let times: Vec<f64> = s.events.iter().map(|e| e.at_s).collect();
    assert_eq!(times, [30.0, 60.0, 90.0]);
    assert_eq!(
        s.events[0].action,
        EventAction::InjectDelay {
            stream: DelayedStream::Command,
            delay_ms: 150.0
        }
    );
    let sp = s.setpoints();
    assert_eq!(sp.len(), 2);
    assert_eq!(sp[1].0, 60.0);
    assert_eq!(sp[1].1.sail_angle_deg, 10.0);
    // Omitted keys keep their previous value.
    assert_eq!(sp[1].1.clock_angle_deg, 90.0);
    assert_eq!(sp[1].1.spin_rate_rad_s, 0.004);
    assert_eq!(s.steps_per_control_tick(100.0), Some(10));
}

#[test]
fn unknown_top_level_key_is_refused() {
    let msg = error_of(&with("durration-s = 5", ("", "")));
    assert!(msg.contains("durration-s"), "{msg}");
    assert!(msg.contains("expected"), "{msg}");
}

#[test]
fn unknown_key_in_a_table_is_refused() {
    let msg = error_of(&GOOD.replace("law = ", "gain = 3\nlaw = "));
    assert!(msg.contains("gain"), "{msg}");
}

#[test]
fn missing_required_key_is_named() {
    let msg = error_of(&GOOD.replace("duration-s = 120", ""));
    assert!(msg.contains("duration-s"), "{msg}");
}

#[test]
fn wrong_type_is_refused() {
    let msg = error_of(&GOOD.replace("rtf = 20", "rtf = \"fast\""));
    assert!(msg.contains("rtf") || msg.contains("line"), "{msg}");
    assert!(msg.contains("float") || msg.contains("f64"), "{msg}");
}

#[test]
fn bad_enum_value_lists_the_choices() {
    let msg = error_of(&GOOD.replace("\"realtime\"", "\"fast\""));
    assert!(
        msg.contains("lockstep") && msg.contains("realtime"),
        "{msg}"
    );
}

#[test]
fn control_rate_must_divide_the_plant_rate() {
    let msg = error_of(&GOOD.replace("control-hz = 10", "control-hz = 30"));
    assert!(msg.contains("control-hz"), "{msg}");
    assert!(msg.contains("divisor of the plant rate 100 Hz"), "{msg}");
}

#[test]
fn unknown_event_kind_is_refused_with_its_index() {
    let msg = error_of(&GOOD.replace("kind = \"restart\"", "kind = \"explode\""));
    assert!(msg.contains("event[2]"), "{msg}");
    assert!(msg.contains("explode"), "{msg}");
    assert!(msg.contains("setpoint"), "{msg}");
}

#[test]
fn unknown_key_in_an_event_is_refused() {
    let msg = error_of(&GOOD.replace("delay-ms = 150", "delay-ms = 150\njitter-ms = 3"));
    assert!(
        msg.contains("event[1]") && msg.contains("jitter-ms"),
        "{msg}"
    );
}

#[test]
fn event_without_time_is_refused() {
    let msg = error_of(&GOOD.replace("at-s = 90\n", ""));
    assert!(msg.contains("event[2].at-s"), "{msg}");
}

#[test]
fn event_after_the_end_is_refused() {
    let msg = error_of(&GOOD.replace("at-s = 90", "at-s = 900"));
    assert!(
        msg.contains("at-s") && msg.contains("duration-s = 120"),
        "{msg}"
    );
}

#[test]
fn tether_numbers_are_checked_against_the_sail() {
    let text = GOOD.replace(
        "kind = \"restart\"",
        "kind = \"voltage-stuck\"\ntether = 13\nvoltage-kv = 40",
    );
    let msg = error_of(&text);
    assert!(msg.contains("tether") && msg.contains("1..=12"), "{msg}");
}

#[test]
fn process_events_need_realtime_mode() {
    let msg = error_of(&GOOD.replace("mode = \"realtime\"", "mode = \"lockstep\""));
    assert!(msg.contains("kind") && msg.contains("realtime"), "{msg}");
}

#[test]
fn assertion_metric_must_be_documented() {
    let msg = error_of(&GOOD.replace("control.sail_angle_error_deg", "control.sail_error"));
    assert!(msg.contains("assert[0].metric"), "{msg}");
    assert!(msg.contains("docs/report.md"), "{msg}");
}

#[test]
fn assertion_needs_a_bound() {
    let msg = error_of(&GOOD.replace("max = 1.0\n", ""));
    assert!(
        msg.contains("assert[0]") && msg.contains("`max`, `min`"),
        "{msg}"
    );
}

#[test]
fn assertion_window_must_be_inside_the_run() {
    let msg = error_of(&GOOD.replace("[100, 120]", "[100, 200]"));
    assert!(msg.contains("assert[0].window-s"), "{msg}");
    let msg = error_of(&GOOD.replace("[100, 120]", "[110, 100]"));
    assert!(msg.contains("from < to"), "{msg}");
}

#[test]
fn sail_must_be_a_path_or_a_table() {
    let msg = error_of(&GOOD.replace("\"../sails/default.toml\"", "3"));
    assert!(
        msg.contains("`sail`") && msg.contains("inline table"),
        "{msg}"
    );
}

#[test]
fn three_point_estimator_needs_three_distinct_units() {
    let msg = error_of(&format!("{GOOD}\n[estimator]\nunits = [1, 1, 5]\n"));
    assert!(msg.contains("estimator.units"), "{msg}");
}

#[test]
fn an_unreadable_file_is_a_read_error() {
    let err = Scenario::load(Path::new("/nonexistent/x.toml")).unwrap_err();
    assert!(matches!(err, ScenarioError::Read { .. }));
    assert!(err.to_string().contains("/nonexistent/x.toml"));
}

#[test]
fn default_estimator_units_spread_over_the_sail() {
    let s = Scenario::from_toml_str(GOOD, path()).unwrap();
    assert_eq!(s.estimator.resolved_units(12), [1, 5, 9]);
    assert_eq!(s.estimator.resolved_units(4), [1, 2, 3]);
    let small = SailFacts { n_main: 4, ..FACTS };
    s.validate(&small).unwrap();
}

#[test]
fn docs_report_md_lists_every_key_and_no_unknown_one() {
    use esail_bench::report::keys::{FLOOR_HIST_GROUPS, HIST_STATS, RUN_HIST_GROUPS, SCALARS};
    let doc =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/report.md"))
            .unwrap();
    for key in RUN_HIST_GROUPS
        .iter()
        .chain(FLOOR_HIST_GROUPS)
        .chain(SCALARS)
    {
        assert!(
            doc.contains(&format!("`{key}`")),
            "docs/report.md does not list `{key}`"
        );
    }
    for stat in HIST_STATS {
        assert!(
            doc.contains(&format!("`G.{stat}`")),
            "docs/report.md does not list the statistic {stat}"
        );
    }
    // Every backquoted dotted name in the tables of metrics is a key the code knows.
    let known: Vec<&str> = RUN_HIST_GROUPS
        .iter()
        .chain(FLOOR_HIST_GROUPS)
        .chain(SCALARS)
        .copied()
        .collect();
    let start = doc.find("## Histograms").unwrap();
    let end = doc.find("## The MCAP record").unwrap();
    for line in doc[start..end].lines().filter(|l| {
        l.starts_with("| `timing.")
            || l.starts_with("| `stability.")
            || l.starts_with("| `control.")
            || l.starts_with("| `run.")
            || l.starts_with("| `commands.")
            || l.starts_with("| `record.")
            || l.starts_with("| `estimator.")
    }) {
        let key = line.split('`').nth(1).unwrap();
        assert!(
            known.contains(&key),
            "docs/report.md lists `{key}`, which the code does not know"
        );
    }
}
