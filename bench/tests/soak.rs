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

/// The scenario cut to `duration_s` (its quiet-end windows moved with it), to be written
/// elsewhere (its sail named by an absolute path).
fn cut(text: &str, duration_s: u32) -> String {
    let sail = repo().join("configs/sails/small.toml");
    let cut = text
        .replace(
            "sail = \"../sails/small.toml\"",
            &format!("sail = {:?}", sail.to_str().unwrap()),
        )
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

/// The physics of a recorded state, every one of which the plant always writes.
const STATE_PHYSICS: [&str; 10] = [
    "t_s",
    "spin_rate_rad_s",
    "spin_axis",
    "hub_pos_helio_m",
    "ru_pos_rel_hub_m",
    "tension_main_root_n",
    "voltage_applied_v",
    "ru_force_applied_n",
    "thrust_n",
    "energy_internal_j",
];

/// Every number in `v` is finite (serde_json writes a non-finite float as null).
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

/// What both soaks assert on a finished run: the record, and the states the bench did not
/// record (the plant's tick sequence numbers missing from `/timing`).
fn assert_soak(out: &Path, report: &Value, prefix: &str, duration_s: f64) -> (Recorded, u64) {
    let r = read_record(&out.join("run.mcap"));
    let ticks = f(&report["run"]["control_ticks"]) as usize;
    assert_eq!(
        r.timing.len(),
        ticks,
        "the report counts the ticks recorded"
    );
    let seqs: Vec<u64> = r
        .timing
        .iter()
        .map(|t| t["seq"].as_u64().unwrap())
        .collect();
    assert!(seqs.windows(2).all(|w| w[0] < w[1]), "ticks in order");
    // The plant never stopped: its last state is the one of the end of the run.
    assert_eq!(*seqs.last().unwrap(), (duration_s * 10.0).round() as u64);
    let lost = seqs.last().unwrap() + 1 - seqs.len() as u64;
    assert!(!r.states.is_empty());
    for s in &r.states {
        for field in STATE_PHYSICS {
            assert_finite(&s[field], &format!("state {} {field}", s["seq"]));
        }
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
    (r, lost)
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
    let (_, lost) = assert_soak(&out, &report, &p, 600.0);
    let events = esail_bench::scenario::Scenario::load(&scenario)
        .unwrap()
        .events
        .len();
    let trips = f(&report["timing"]["watchdog_trips"]);
    println!(
        "soak 600 s simulated, wall {} s: {} chaos events, {trips} trips and recoveries, \
         {} deadline misses, {} restarts, {lost} states not recorded by the bench",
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
        .replace("slow-compute-us = 60000", "slow-compute-us = 1000")
        // In lockstep the plant waits for every answer: no silence, no trip to ask for.
        .replace(
            "metric = \"timing.watchdog_trips\"\nmin = 1",
            "metric = \"timing.watchdog_trips\"\nmax = 0",
        );
    let scenario = write(dir.path(), "soak-chaos-lockstep.toml", &lockstep);
    let out = dir.path().join("out");
    let p = prefix("soakls");
    let run = run_scenario(&scenario, &out, &p);
    let report = report(&out);
    let (r, lost) = assert_soak(&out, &report, &p, 600.0);
    assert_eq!(lost, 0, "lockstep loses no state");
    let ticks = f(&report["run"]["control_ticks"]) as usize;
    for topic in ["/estimate", "/command"] {
        assert_eq!(
            r.counts.get(topic).copied(),
            Some(ticks),
            "{topic}: one per tick"
        );
    }
    // `commands.received` counts what passed the command faults at the plant's input: every
    // recorded command is taken there (delayed ones when their hold ends), dropped, or
    // discarded as overtaken (reordered), none is left held (the faults end 30 s before the
    // run), and the report's counters are those of the last state, which the answer to that
    // state follows (a run without faults: received = ticks - 1). The commands the plant did
    // not take are at least those dropped and at most those dropped or overtaken, as the
    // bench counts them: its replay of the faults counted 4 overtaken where the plant
    // discarded 2 (seed 15, docs/reliability.md "Not done"), so not an equality yet.
    let fault = |what: &str| f(&report["timing"]["faults"]["command"][what]) as usize;
    let received = f(&report["commands"]["received"]) as usize;
    let recorded = r.counts["/command"];
    let not_taken = recorded - 1 - received;
    assert!(
        fault("dropped") <= not_taken && not_taken <= fault("dropped") + fault("reordered"),
        "commands.received {received} against {recorded} /command records: {}",
        report["timing"]["faults"]["command"]
    );
    println!(
        "lockstep soak: {ticks} ticks, every state, estimate and command recorded, {received} \
         commands received at the plant, faults {}",
        report["timing"]["faults"]
    );
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
}
