//! Chaos soak (issue 15 point 6): the first 600 s of `configs/scenarios/soak-chaos-1h.toml`
//! (two minutes of wall time at rtf 5: seeded kills, pauses, restarts, slow compute, delays
//! and drops of the estimator and the controller), and a lockstep soak of the faults the
//! processes apply. Asserted beyond the scenario's own verdict, from the record (read with
//! the `mcap` crate): the plant never stopped (a state every tick) nor went non-finite;
//! every watchdog trip is followed by a command in force again; the report's counters equal
//! the record's; in lockstep no sample is lost; nothing of the run is left in /dev/shm,
//! /tmp/iceoryx2 or the process table. No wall-time bound: the run holds at load 10.
//!
//! The full hour: `esail-bench validate --only-long --filter soak-chaos` (docs/reliability.md).

mod support;
use serde_json::Value;
use std::path::Path;
use support::*;

fn soak_text() -> String {
    std::fs::read_to_string(repo().join("configs/scenarios/soak-chaos-1h.toml")).unwrap()
}

/// The scenario cut to `duration_s` (its quiet-end windows moved with it).
fn cut(text: &str, duration_s: u32) -> String {
    let cut = text
        .replace("duration-s = 18000", &format!("duration-s = {duration_s}"))
        .replace(
            "window-s = [17970, 18000]",
            &format!("window-s = [{}, {duration_s}]", duration_s - 30),
        );
    assert_ne!(cut, text);
    cut
}

struct Recorded {
    states: Vec<Value>,
    timing: Vec<Value>,
    counts: std::collections::BTreeMap<String, usize>,
}

fn read_record(path: &Path) -> Recorded {
    let bytes = std::fs::read(path).unwrap();
    let mut r = Recorded {
        states: Vec::new(),
        timing: Vec::new(),
        counts: Default::default(),
    };
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        *r.counts.entry(message.channel.topic.clone()).or_default() += 1;
        match message.channel.topic.as_str() {
            "/state" => r
                .states
                .push(serde_json::from_slice(&message.data).unwrap()),
            "/timing" => r
                .timing
                .push(serde_json::from_slice(&message.data).unwrap()),
            _ => {}
        }
    }
    r
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Every number of a recorded state is finite (serde_json writes a non-finite float as null:
/// a null in a state is a non-finite value).
fn assert_finite(v: &Value, at: &str) {
    match v {
        Value::Null => panic!("a non-finite value at {at}"),
        Value::Array(a) => a.iter().for_each(|x| assert_finite(x, at)),
        Value::Object(o) => o
            .iter()
            .for_each(|(k, x)| assert_finite(x, &format!("{at}.{k}"))),
        _ => {}
    }
}

/// What both soaks assert on a finished run; the record.
fn assert_soak(out: &Path, report: &Value, prefix: &str) -> Recorded {
    let r = read_record(&out.join("run.mcap"));
    let ticks = f(&report["run"]["control_ticks"]) as usize;
    assert_eq!(r.timing.len(), ticks, "a /timing record every control tick");
    for (i, t) in r.timing.iter().enumerate() {
        assert_eq!(
            t["seq"].as_u64(),
            Some(i as u64),
            "the plant stepped every tick"
        );
    }
    for s in &r.states {
        assert_finite(s, &format!("state {}", s["seq"]));
    }
    let last = r.timing.last().unwrap();
    for key in ["deadline_misses", "watchdog_trips"] {
        assert_eq!(
            f(&last[key]),
            f(&report["timing"][key]),
            "{key}: record vs report"
        );
    }
    // Every trip is followed by a command in force again (the safe input has no command age).
    let mut trips = 0;
    let mut recoveries = 0;
    let mut tripped = false;
    let mut previous_trips = 0.0;
    for t in &r.timing {
        if f(&t["watchdog_trips"]) > previous_trips {
            trips += 1;
            tripped = true;
        }
        previous_trips = f(&t["watchdog_trips"]);
        if tripped && !t["command_age_ticks"].is_null() {
            recoveries += 1;
            tripped = false;
        }
    }
    assert_eq!(trips as f64, f(&report["timing"]["watchdog_trips"]));
    assert!(!tripped, "the last trip was never followed by a recovery");
    assert_eq!(recoveries, trips);
    assert_nothing_left(prefix);
    r
}

#[test]
fn a_two_minute_realtime_chaos_soak_keeps_the_plant_running_and_recovers_from_every_trip() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), "soak-chaos-2min.toml", &cut(&soak_text(), 600));
    let out = dir.path().join("out");
    let p = prefix("soak");
    let run = run_scenario(&scenario, &out, &p);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let report = report(&out);
    let r = assert_soak(&out, &report, &p);
    let events = r.counts.get("/event").copied().unwrap_or(0);
    let trips = f(&report["timing"]["watchdog_trips"]);
    println!(
        "soak 600 s simulated, wall {} s: {} events recorded, {trips} trips and recoveries, \
         {} deadline misses, {} restarts",
        report["run"]["wall_time_s"],
        events,
        report["timing"]["deadline_misses"],
        report["run"]["restarts"],
    );
    assert!(trips >= 1.0, "the chaos tripped the watchdog");
    assert!(
        f(&report["run"]["restarts"]) >= 1.0,
        "the chaos restarted a process"
    );
}

#[test]
fn a_lockstep_soak_of_the_timing_faults_loses_no_sample() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let lockstep = cut(&soak_text(), 600)
        .replace("mode = \"realtime\"", "mode = \"lockstep\"")
        .replace(
            "faults = [\"kill\", \"pause\", \"restart\", \"slow-compute\", \"delay\", \"drop\"]",
            "faults = [\"slow-compute\", \"delay\", \"drop\"]",
        )
        .replace("slow-compute-us = 60000", "slow-compute-us = 1000");
    let scenario = write(dir.path(), "soak-chaos-lockstep.toml", &lockstep);
    let out = dir.path().join("out");
    let p = prefix("soakls");
    let run = run_scenario(&scenario, &out, &p);
    let report = report(&out);
    let r = assert_soak(&out, &report, &p);
    let ticks = f(&report["run"]["control_ticks"]) as usize;
    for topic in ["/estimate", "/command"] {
        assert_eq!(
            r.counts.get(topic).copied(),
            Some(ticks),
            "{topic}: one per tick"
        );
    }
    assert_eq!(
        f(&report["commands"]["received"]) as usize,
        ticks - 1,
        "every command but the last tick's reached the plant"
    );
    // The verdict may fail the quiet-end bounds in lockstep (a drop window holds the command
    // in force, the watchdog counts the silence); what must hold is above. Say why if not 0.
    assert!(
        matches!(run.status.code(), Some(0) | Some(1)),
        "{}",
        text(&run)
    );
}
