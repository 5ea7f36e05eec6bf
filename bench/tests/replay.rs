//! `esail-bench replay` end to end (issue 12 part 2): real processes, real records. A lockstep
//! run and a realtime run with a paused controller (deadline misses, a watchdog trip, a
//! stateful PD law fed a stale backlog) replay bit-identical; a record edited in one command
//! value makes replay name that tick and field; records that cannot be replayed are refused.

mod support;

use std::borrow::Cow;
use std::path::{Path, PathBuf};
use support::*;

fn scenario(dir: &Path, name: &str, body: &str) -> PathBuf {
    let text = format!(
        "sail = {:?}\n{body}\n[controller]\nlaw = \"pd\"\n[calibration]\nenabled = false\n",
        small_sail()
    );
    write(dir, name, &text)
}

fn replay(record: &Path, out: &Path) -> std::process::Output {
    run_bench(&[
        "replay",
        record.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ])
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn a_lockstep_run_replays_bit_identical_and_an_edited_command_is_named() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(
        dir.path(),
        "ls.toml",
        "duration-s = 20\nmode = \"lockstep\"",
    );
    let run_out = dir.path().join("run");
    let run = run_scenario(&s, &run_out, &prefix("rpl"));
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let record = run_out.join("run.mcap");

    // The record stays readable by the Python reader, attachments and all.
    if let Some(summary) = decode_with_python(&record) {
        assert!(summary.to_string().contains("/command"), "{summary}");
    }

    let out = replay(&record, &dir.path().join("replay"));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        stdout(&out).contains("replay identical: 201 /state, 201 /estimate, 201 /command"),
        "{}",
        text(&out)
    );
    assert!(dir.path().join("replay/report.json").is_file());
    assert!(dir.path().join("replay/run.mcap").is_file());

    let edited = dir.path().join("edited.mcap");
    edit_command(&record, &edited, 57, 2, 0.5);
    let out = replay(&edited, &dir.path().join("replay-edited"));
    assert_eq!(out.status.code(), Some(1), "{}", text(&out));
    let said = stdout(&out);
    assert!(
        said.contains(
            "replay diverges at control tick 57 (t = 5.7 s), /command field voltage_v[2]"
        ),
        "{}",
        text(&out)
    );
    assert_nothing_left(&prefix("rpl"));
}

#[test]
fn a_realtime_run_with_a_controller_pause_replays_bit_identical() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let body = "duration-s = 40\nmode = \"realtime\"\nrtf = 10\nactuation-delay-ticks = 1\n\
        [plant]\nwatchdog-s = 1.0\n\
        [[event]]\nat-s = 10\nkind = \"pause\"\n[[event]]\nat-s = 20\nkind = \"resume\"\n\
        [[assert]]\nmetric = \"timing.watchdog_trips\"\nmin = 1\n";
    let s = scenario(dir.path(), "rt.toml", body);
    let run_out = dir.path().join("run");
    let run = run_scenario(&s, &run_out, &prefix("rpr"));
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let report = report(&run_out);
    let misses = report["timing"]["deadline_misses"].as_f64().unwrap_or(0.0);
    assert!(misses > 50.0, "the pause makes misses: {misses}");
    let out = replay(&run_out.join("run.mcap"), &dir.path().join("replay"));
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    assert!(
        stdout(&out).contains("replay identical: 401 /state"),
        "{}",
        text(&out)
    );
}

/// Timing faults on the streams the estimator and the controller receive (docs/findings/
/// replay-receiver-faults.md). Lockstep: a `stale` window and a `delay` on the estimate
/// stream answer a received estimate with older data (the command names that one), and the
/// replay realises both windows again. Realtime: `jitter` on the state stream delays and
/// discards states in wall time; the replay hands each process exactly the inputs its
/// answers were computed from. (A realtime `stale` window is not replayed exactly yet:
/// docs/findings/replay-receiver-faults.md.)
#[test]
fn receiver_side_faults_replay_bit_identical_in_lockstep_and_realtime() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let window = |at: f64, until: f64, stream: &str, kind: &str| {
        format!(
            "[[event]]\nat-s = {at}\nuntil-s = {until}\nstream = \"{stream}\"\nkind = \"{kind}\"\n"
        )
    };
    let lockstep = format!(
        "duration-s = 8\nmode = \"lockstep\"\nactuation-delay-ticks = 1\nseed = 7\n{}delay-ms = 300\n{}",
        window(1.0, 3.0, "estimate", "delay"),
        window(4.0, 6.0, "estimate", "stale"),
    );
    let realtime = format!(
        "duration-s = 5\nmode = \"realtime\"\nrtf = 4\nactuation-delay-ticks = 1\nseed = 7\n\
         {}distribution = \"uniform\"\nmin-ms = 0\nmax-ms = 40\n",
        window(0.5, 4.0, "state", "jitter"),
    );
    for (tag, body, states) in [("rfl", lockstep, 81), ("rfr", realtime, 51)] {
        let s = scenario(dir.path(), &format!("{tag}.toml"), &body);
        let run_out = dir.path().join(tag);
        let run = run_scenario(&s, &run_out, &prefix(tag));
        assert_eq!(run.status.code(), Some(0), "{tag}: {}", text(&run));
        let faults = report(&run_out)["timing"]["faults"].clone();
        let commands = topic_records(&run_out.join("run.mcap"), "/command");
        // The faults acted: in lockstep answers to a tick computed from an older estimate,
        // in realtime states the jitter held back (in wall time: how many of them another
        // overtook, never to be answered, depends on the machine).
        let acted = if tag == "rfl" {
            commands
                .iter()
                .filter(|c| c["estimate_seq"].as_u64() < c["state_seq"].as_u64())
                .count()
        } else {
            faults["state"]["delayed"].as_f64().unwrap_or(0.0) as usize
        };
        assert!(acted > 0, "{tag}: the faults did not act; {faults}");
        let out = replay(
            &run_out.join("run.mcap"),
            &dir.path().join(format!("{tag}-replay")),
        );
        assert_eq!(
            out.status.code(),
            Some(0),
            "{tag}: {faults}\n{}",
            text(&out)
        );
        assert!(
            stdout(&out).contains(&format!("replay identical: {states} /state")),
            "{tag}: {}",
            text(&out)
        );
    }
}

#[test]
fn a_record_with_decimated_states_or_no_record_is_refused() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let s = scenario(
        dir.path(),
        "dec.toml",
        "duration-s = 5\nmode = \"lockstep\"\n[record]\nstate-every = 10",
    );
    let run_out = dir.path().join("run");
    let run = run_scenario(&s, &run_out, &prefix("rpd"));
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let out = replay(&run_out.join("run.mcap"), &dir.path().join("replay"));
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(
        text(&out).contains("its states are decimated (record.state-every = 10)"),
        "{}",
        text(&out)
    );
    let out = replay(
        &dir.path().join("nothing.mcap"),
        &dir.path().join("replay2"),
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    assert!(text(&out).contains("nothing.mcap"), "{}", text(&out));
}

/// Copies the record `from` to `to` with `voltage_v[index]` of the command answering state
/// `tick` increased by `dv` V: messages, attachments and metadata as they were otherwise.
fn edit_command(from: &Path, to: &Path, tick: u64, index: usize, dv: f64) {
    let bytes = std::fs::read(from).unwrap();
    let file = std::io::BufWriter::new(std::fs::File::create(to).unwrap());
    let mut w = mcap::Writer::new(file).unwrap();
    let mut edited = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let mut m = m.unwrap();
        if m.channel.topic == "/command" {
            let mut v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            if v["state_seq"] == tick {
                let old = v["voltage_v"][index].as_f64().unwrap();
                v["voltage_v"][index] = (old + dv).into();
                m.data = Cow::Owned(serde_json::to_vec(&v).unwrap());
                edited += 1;
            }
        }
        w.write(&m).unwrap();
    }
    assert_eq!(edited, 1, "one command answers state {tick}");
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    for index in &summary.attachment_indexes {
        w.attach(&mcap::read::attachment(&bytes, index).unwrap())
            .unwrap();
    }
    for index in &summary.metadata_indexes {
        w.write_metadata(&mcap::read::metadata(&bytes, index).unwrap())
            .unwrap();
    }
    w.finish().unwrap();
}
