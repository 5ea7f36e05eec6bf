//! Scenario parsing and validation: one test per kind of mistake, each checking that the
//! message names the file, the key and what was expected.

use esail_bench::scenario::{
    EventAction, SailFacts, SailSource, Scenario, ScenarioError, TimingMode, TimingStream,
};
use esail_bus::faults::{Distribution, FaultKind, FaultStream};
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
duration-s = 10
kind = "delay"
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
        EventAction::Delay {
            stream: TimingStream::Command,
            delay_ms: 150.0
        }
    );
    assert_eq!(s.events[0].until_s, Some(40.0));
    assert_eq!(s.seed, 0);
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

/// GOOD with its delay event replaced by `event` (keys after `at-s = 30`).
fn with_fault(event: &str) -> String {
    GOOD.replace(
        "duration-s = 10\nkind = \"delay\"\nstream = \"command\"\ndelay-ms = 150",
        event,
    )
}

#[test]
fn inject_delay_is_refused_with_a_pointer_to_delay() {
    let msg = error_of(&with_fault(
        "kind = \"inject-delay\"\nstream = \"command\"\ndelay-ms = 5",
    ));
    assert!(
        msg.contains("event[1].kind") && msg.contains("`delay`"),
        "{msg}"
    );
}

#[test]
fn fault_events_give_their_window_and_kind() {
    let text = format!(
        "seed = 7\n{}",
        with_fault(
            "until-s = 50\nkind = \"jitter\"\nstream = \"estimate\"\ndistribution = \"normal\"\n\
             mean-ms = 5\nstd-ms = 2"
        )
    );
    let s = Scenario::from_toml_str(&text, path()).unwrap();
    s.validate(&FACTS).unwrap();
    assert_eq!(s.seed, 7);
    let (stream, window) = s.events[0].fault_window().unwrap();
    assert_eq!(stream, FaultStream::Estimate);
    assert_eq!((window.from_s, window.until_s), (30.0, 50.0));
    assert_eq!(
        window.kind,
        FaultKind::Jitter {
            distribution_ms: Distribution::Normal {
                mean: 5.0,
                std: 2.0
            }
        }
    );
    let drop = with_fault("kind = \"drop\"\nstream = \"state\"\nburst = 3\nevery = 10");
    let s = Scenario::from_toml_str(&drop, path()).unwrap();
    s.validate(&FACTS).unwrap();
    let (_, window) = s.events[0].fault_window().unwrap();
    assert_eq!(
        window.until_s,
        f64::INFINITY,
        "no end: to the end of the run"
    );
    assert_eq!(
        window.kind,
        FaultKind::DropBurst {
            burst: 3,
            every: 10
        }
    );
}

#[test]
fn fault_values_are_checked() {
    for (event, key, expected) in [
        (
            "kind = \"delay\"\nstream = \"radio\"\ndelay-ms = 5",
            "event[1]",
            "command",
        ),
        (
            "kind = \"delay\"\nstream = \"state\"\ndelay-ms = -5",
            "delay-ms",
            "[0, 60000]",
        ),
        (
            "kind = \"delay\"\nstream = \"state\"\ndelay-ms = nan",
            "delay-ms",
            "[0, 60000]",
        ),
        (
            "until-s = 20\nkind = \"stale\"\nstream = \"state\"",
            "until-s",
            "after at-s",
        ),
        (
            "until-s = 40\nduration-s = 1\nkind = \"stale\"\nstream = \"state\"",
            "duration-s",
            "not both",
        ),
        (
            "kind = \"drop\"\nstream = \"command\"\nprobability = 1.5",
            "probability",
            "[0, 1]",
        ),
        (
            "kind = \"drop\"\nstream = \"command\"\nburst = 5\nevery = 3",
            "burst",
            "every = 3",
        ),
        (
            "kind = \"drop\"\nstream = \"command\"",
            "probability",
            "either",
        ),
        (
            "kind = \"jitter\"\nstream = \"command\"\ndistribution = \"uniform\"\nmin-ms = 3",
            "max-ms",
            "needs it",
        ),
        (
            "kind = \"jitter\"\nstream = \"command\"\ndistribution = \"exponential\"\nmean-ms = 3\nstd-ms = 1",
            "std-ms",
            "no such key",
        ),
        (
            "kind = \"jitter\"\nstream = \"command\"\ndistribution = \"uniform\"\nmin-ms = 3\nmax-ms = 1",
            "max-ms",
            "min-ms",
        ),
        (
            "kind = \"slow-compute\"\nextra-us = -1",
            "extra-us",
            "[0, 1000000]",
        ),
        (
            "kind = \"slow-compute\"\nextra-us = 2e6",
            "extra-us",
            "[0, 1000000]",
        ),
        ("kind = \"slow-compute\"", "extra-us", "neither"),
        (
            "duration-s = 5\nkind = \"restart\"",
            "until-s",
            "only delay",
        ),
    ] {
        let msg = error_of(&with_fault(event));
        assert!(
            msg.contains("event[") && msg.contains(key) && msg.contains(expected),
            "{event}: {msg}"
        );
    }
}

#[test]
fn lockstep_refuses_cpu_hog_and_delays_beyond_the_held_pool() {
    let lockstep = |event: &str| {
        with_fault(event)
            .replace("mode = \"realtime\"", "mode = \"lockstep\"")
            .replace("kind = \"restart\"", "kind = \"clear-faults\"")
    };
    let msg = error_of(&lockstep("kind = \"cpu-hog\"\nprocess = \"estimator\""));
    assert!(msg.contains("cpu-hog") && msg.contains("realtime"), "{msg}");
    let msg = error_of(&lockstep(
        "kind = \"delay\"\nstream = \"state\"\ndelay-ms = 12900",
    ));
    assert!(
        msg.contains("delay-ms") && msg.contains("128 control ticks"),
        "{msg}"
    );
    let ok = lockstep("kind = \"delay\"\nstream = \"state\"\ndelay-ms = 12800");
    Scenario::from_toml_str(&ok, path())
        .unwrap()
        .validate(&FACTS)
        .unwrap();
}

#[test]
fn faults_a_process_of_your_own_cannot_realise_are_refused() {
    let own = |event: &str| {
        format!(
            "{}\n[estimator]\ncommand = [\"my-estimator\"]\n",
            with_fault(event)
        )
    };
    let msg = error_of(&own("kind = \"stale\"\nstream = \"state\""));
    assert!(
        msg.contains("esail-estimator") && msg.contains("your own"),
        "{msg}"
    );
    let msg = error_of(&own(
        "kind = \"slow-compute\"\nprocess = \"estimator\"\nextra-us = 5",
    ));
    assert!(msg.contains("esail-estimator"), "{msg}");
    // The command stream is realised by the plant: any controller will do.
    let ok = own("kind = \"stale\"\nstream = \"command\"");
    Scenario::from_toml_str(&ok, path())
        .unwrap()
        .validate(&FACTS)
        .unwrap();
}

#[test]
fn an_empirical_jitter_replays_the_percentiles_of_an_earlier_report() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("case.toml");
    std::fs::write(
        dir.path().join("earlier.json"),
        r#"{"timing": {"hop": {"controller_to_plant_us": {"p50": 100.0, "p90": 400.0, "p99": 2000.0, "p999": 9000.0}}}}"#,
    )
    .unwrap();
    let text = |report: &str, hop: &str| {
        with_fault(&format!(
            "kind = \"jitter\"\nstream = \"command\"\ndistribution = \"empirical\"\n\
             from-report = \"{report}\"\nhop = \"{hop}\""
        ))
    };
    let s = Scenario::from_toml_str(
        &text("earlier.json", "timing.hop.controller_to_plant_us"),
        &scenario,
    )
    .unwrap();
    s.validate(&FACTS).unwrap();
    let (_, window) = s.events[0].fault_window().unwrap();
    assert_eq!(
        window.kind,
        FaultKind::Jitter {
            distribution_ms: Distribution::Empirical {
                percentiles: [0.1, 0.4, 2.0, 9.0]
            }
        }
    );
    let err = Scenario::from_toml_str(&text("missing.json", "timing.loop_latency_us"), &scenario)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("event[1].from-report") && err.contains("missing.json"),
        "{err}"
    );
    let err = Scenario::from_toml_str(&text("earlier.json", "timing.loop_latency_us"), &scenario)
        .unwrap_err()
        .to_string();
    assert!(err.contains("event[1].hop") && err.contains("p50"), "{err}");
}

#[test]
fn position_faults_give_their_window_and_their_keys_are_checked() {
    let bias = with_fault("until-s = 40\nkind = \"position-bias\"\nunit = 5\nbias-m = [1, -2, 30]");
    let s = Scenario::from_toml_str(&bias, path()).unwrap();
    s.validate(&FACTS).unwrap();
    let fault = s.events[0].position_fault().unwrap();
    assert_eq!((fault.unit, fault.from_s, fault.until_s), (4, 30.0, 40.0));
    assert_eq!(
        fault.kind,
        esail_bus::faults::PositionFaultKind::Bias {
            bias_m: [1.0, -2.0, 30.0]
        }
    );
    let dropout = with_fault("kind = \"position-dropout\"\nunit = 12");
    let s = Scenario::from_toml_str(&dropout, path()).unwrap();
    s.validate(&FACTS).unwrap();
    assert_eq!(s.events[0].position_fault().unwrap().until_s, f64::INFINITY);
    for (event, key, expected) in [
        (
            "kind = \"position-dropout\"\nunit = 13",
            "event[0] (position-dropout).unit",
            "1..=12",
        ),
        (
            "kind = \"position-dropout\"\nunit = 0",
            "event[0] (position-dropout).unit",
            "1..=12",
        ),
        (
            "kind = \"position-bias\"\nunit = 2\nbias-m = [1, 2]",
            "event[1]",
            "3",
        ),
        (
            "kind = \"position-bias\"\nunit = 2\nbias-m = [nan, 0, 0]",
            "bias-m",
            "finite",
        ),
        (
            "kind = \"position-bias\"\nbias-m = [1, 2, 3]",
            "event[1]",
            "unit",
        ),
    ] {
        let msg = error_of(&with_fault(event));
        assert!(
            msg.contains(key) && msg.contains(expected),
            "{event}: {msg}"
        );
    }
    let own = format!("{dropout}\n[estimator]\ncommand = [\"my-estimator\"]\n");
    assert!(error_of(&own).contains("esail-estimator"));
    let threshold = error_of(&format!("{GOOD}\n[estimator]\nflag-threshold-m = -1\n"));
    assert!(
        threshold.contains("estimator.flag-threshold-m"),
        "{threshold}"
    );
}
