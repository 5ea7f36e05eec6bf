//! `esail-bench diff` and `esail-bench replay --law-config` end to end (issue 12 parts 3 and
//! 4): real processes, real records. A run diffed with itself is identical (exit 0), two runs
//! with different gains differ (exit 1) and the diff names the changed metrics, bad input exits
//! 2 naming the file. A replay against the original law config is bit-identical (the recorded
//! lateness of every command is applied to the new controller's answer to the same state),
//! one against changed gains keeps the timing schedule while the commands change; in lockstep
//! it is exactly the run with those gains.

mod support;

use serde_json::Value;
use std::path::{Path, PathBuf};
use support::*;

/// A spin-rate scenario on the small sail whose law config is the file `gains`, beside it.
fn scenario(dir: &Path, name: &str, body: &str, gains: &str) -> PathBuf {
    let text = format!(
        "sail = {:?}\n{body}\n[controller]\nlaw = \"spin-rate\"\nspin-rate-rad-s = 0.0041\n\
         law-config = {gains:?}\n[calibration]\nenabled = false\n",
        small_sail()
    );
    write(dir, name, &text)
}

fn gains(dir: &Path) {
    write(dir, "gains-a.toml", "[spin-rate]\nk-t = 10.0\n");
    write(dir, "gains-b.toml", "[spin-rate]\nk-t = 25.0\n");
}

fn bench(args: &[&Path]) -> std::process::Output {
    let args: Vec<&str> = args.iter().map(|p| p.to_str().unwrap()).collect();
    run_bench(&args)
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn diff_json(dir: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("diff.json")).unwrap()).unwrap()
}

#[test]
fn diff_names_what_changed_and_a_lockstep_replay_with_other_gains_is_that_run() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    gains(d);
    let body = "duration-s = 20\nmode = \"lockstep\"\nactuation-delay-ticks = 1";
    let (a, b) = (d.join("a"), d.join("b"));
    for (out, g, tag) in [(&a, "gains-a.toml", "dfa"), (&b, "gains-b.toml", "dfb")] {
        let s = scenario(d, &format!("{tag}.toml"), body, g);
        let run = run_scenario(&s, out, &prefix(tag));
        assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    }
    let diff = |x: &Path, y: &Path, out: &str| {
        bench(&[Path::new("diff"), x, y, Path::new("--out"), &d.join(out)])
    };

    let same = diff(&a, &a.join("run.mcap"), "a-a");
    assert_eq!(same.status.code(), Some(0), "{}", text(&same));
    assert!(
        stdout(&same).contains("physics identical"),
        "{}",
        text(&same)
    );
    assert!(
        stdout(&same).contains("metrics: 0 changed"),
        "{}",
        text(&same)
    );

    let other = diff(&a, &b, "a-b");
    assert_eq!(other.status.code(), Some(1), "{}", text(&other));
    let said = stdout(&other);
    assert!(
        said.contains("physics differs from control tick 0 (t = 0 s): /command field ru_force_n"),
        "{said}"
    );
    let json = diff_json(&d.join("a-b"));
    let changed: Vec<&str> = json["metrics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["changed"] == true && m["physics"] == true)
        .map(|m| m["key"].as_str().unwrap())
        .collect();
    for key in ["control.spin_rate_error_rad_s", "control.effort_thrust_ns"] {
        assert!(changed.contains(&key), "{key} not among {changed:?}");
        assert!(said.contains(key), "{key} not printed:\n{said}");
    }
    assert_eq!(
        json["schedule"]["identical"], true,
        "lockstep: the same timing"
    );
    assert_eq!(
        json["divergences"]["/state"]["tick"], 1,
        "the first changed state"
    );
    let spin = &json["signals"][2];
    assert_eq!(spin["signal"], "spin rate");
    assert!(spin["max_abs_difference"].as_f64().unwrap() > 0.0, "{spin}");
    for plot in ["sail_angle", "spin_rate", "tensions", "voltages"] {
        let svg = std::fs::read_to_string(d.join(format!("a-b/diff-plots/{plot}.svg"))).unwrap();
        assert_eq!(svg.matches("<polyline").count(), 2, "{plot}: A and B drawn");
    }

    // Bad input: each exits 2 and names the file.
    let missing = d.join("no-such-run");
    let empty = d.join("empty");
    std::fs::create_dir(&empty).unwrap();
    let garbage = write(d, "garbage.mcap", "not an mcap file");
    for (bad, says) in [
        (&missing, "no such file or folder"),
        (&empty, "not a run folder"),
        (&garbage, "not a readable MCAP record"),
    ] {
        let out = diff(&a, bad, "bad");
        assert_eq!(out.status.code(), Some(2), "{}", text(&out));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(bad.to_str().unwrap()) && err.contains(says),
            "{err}"
        );
    }

    // Replaying A with B's gains: lockstep timing does not depend on the law, so the replay
    // is run B, bit for bit.
    let replay = d.join("a-with-b");
    let out = bench(&[
        Path::new("replay"),
        &a.join("run.mcap"),
        Path::new("--law-config"),
        &d.join("gains-b.toml"),
        Path::new("--out"),
        &replay,
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        stdout(&out).contains("/command field ru_force_n"),
        "{}",
        text(&out)
    );
    let same = diff(&b, &replay, "b-replay");
    assert_eq!(same.status.code(), Some(0), "{}", text(&same));
}

#[test]
fn a_realtime_run_replayed_with_changed_gains_keeps_its_timing() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    gains(d);
    // Jitter on the command stream (misses and late commands) and a paused controller (a
    // watchdog trip, the safe input, a stale backlog answered after the resume).
    // rtf 4: a realtime run at rtf 10 on a loaded 2-core machine loses states at the bench,
    // and such a record is (rightly) refused for replay.
    let body = "duration-s = 40\nmode = \"realtime\"\nrtf = 4\nactuation-delay-ticks = 1\n\
        seed = 5\n[plant]\nwatchdog-s = 1.0\n\
        [[event]]\nat-s = 2\nuntil-s = 30\nkind = \"jitter\"\nstream = \"command\"\n\
        distribution = \"uniform\"\nmin-ms = 0\nmax-ms = 15\n\
        [[event]]\nat-s = 10\nkind = \"pause\"\n[[event]]\nat-s = 20\nkind = \"resume\"\n\
        [[assert]]\nmetric = \"control.spin_rate_error_max_rad_s\"\nmax = 1.0\n";
    let s = scenario(d, "rt.toml", body, "gains-a.toml");
    let run_out = d.join("run");
    let run = run_scenario(&s, &run_out, &prefix("dfr"));
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let record = run_out.join("run.mcap");
    let replay = |gains: &str, out: &str| {
        bench(&[
            Path::new("replay"),
            &record,
            Path::new("--law-config"),
            &d.join(gains),
            Path::new("--out"),
            &d.join(out),
        ])
    };

    // The original law config through the changed-controller path: bit-identical, so the
    // recorded lateness of each command went to the new controller's answer to its state.
    let same = replay("gains-a.toml", "same");
    assert_eq!(same.status.code(), Some(0), "{}", text(&same));
    assert!(
        stdout(&same).contains("physics identical"),
        "{}",
        text(&same)
    );
    let json = diff_json(&d.join("same"));
    assert_eq!(json["physics_identical"], true);
    let safe = json["schedule"]["a_safe_ticks"].as_u64().unwrap();
    assert!(safe > 20, "the pause ran the safe input: {safe} ticks");

    let changed = replay("gains-b.toml", "changed");
    let verdict = report(&d.join("changed"))["run"]["exit_code"].clone();
    assert_eq!(
        Some(verdict.as_i64().unwrap() as i32),
        changed.status.code(),
        "{}",
        text(&changed)
    );
    let json = diff_json(&d.join("changed"));
    assert_eq!(json["physics_identical"], false);
    let command = &json["divergences"]["/command"];
    assert!(
        command["field"].as_str().unwrap().starts_with("ru_force_n"),
        "the commands changed: {command}"
    );
    // The timing is the record's: the same command seq (or safe) at every tick.
    assert_eq!(json["schedule"]["identical"], true, "{}", json["schedule"]);
    assert_eq!(json["schedule"]["b_safe_ticks"].as_u64(), Some(safe));
    let said = stdout(&changed);
    assert!(said.contains("identical (the same timing)"), "{said}");
    assert!(said.contains("/command"), "{said}");
}
