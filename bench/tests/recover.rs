//! Nothing lost when the bench dies: `esail-bench` SIGKILLed at a random (seeded) point of a
//! lockstep run leaves a record that `esail-bench recover` rewrites into a complete MCAP which
//! a seeking reader opens (the `mcap` crate's summary and chunk index, the Python reader),
//! holding every message up to the documented loss bound, and an interrupted report; and
//! it leaves no process running.
//!
//! The seed is printed; `ESAIL_TEST_SEED=<n>` repeats a kill point (as far as wall time does).

mod support;

use esail_bus::connect::{Mode, Stream, stream_settings};
use std::time::{Duration, Instant};
use support::*;

/// A 64-bit draw from `seed` (splitmix64).
fn draw(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The simulated time the plant reached (its last log line, `esail-plant: t = 434.60 s, ...`).
fn plant_end_s(out: &std::path::Path) -> f64 {
    let log = std::fs::read_to_string(out.join("plant.log")).unwrap();
    let line = log
        .lines()
        .rev()
        .find_map(|l| l.strip_prefix("esail-plant: t = "))
        .unwrap_or_else(|| panic!("plant.log has no end line:\n{log}"));
    line.split(' ').next().unwrap().parse().unwrap()
}

/// Every message of `topic` in a complete MCAP, read through its summary: each chunk found by
/// the chunk index and decompressed on its own (what a seeking reader does).
fn seeking_read(bytes: &[u8], topic: &str) -> Vec<serde_json::Value> {
    let summary = mcap::read::Summary::read(bytes)
        .expect("the summary reads")
        .expect("the file has a summary");
    let channel = summary
        .channels
        .values()
        .find(|c| c.topic == topic)
        .unwrap_or_else(|| panic!("no channel {topic}"))
        .id;
    let mut out = Vec::new();
    for index in &summary.chunk_indexes {
        for m in summary.stream_chunk(bytes, index).unwrap() {
            let m = m.unwrap();
            if m.channel.id == channel {
                out.push(serde_json::from_slice(&m.data).unwrap());
            }
        }
    }
    out
}

fn seqs(messages: &[serde_json::Value]) -> Vec<u64> {
    messages
        .iter()
        .map(|m| m["seq"].as_u64().unwrap())
        .collect()
}

#[test]
fn a_sigkilled_bench_leaves_a_record_that_recover_makes_whole() {
    ensure_process_binaries();
    let seed = std::env::var("ESAIL_TEST_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(esail_bus::runtime::monotonic_ns);
    // Kill 0.3 to 2.3 s of wall time after the first chunk is in the file.
    let delay = Duration::from_millis(300 + draw(seed) % 2000);
    eprintln!("ESAIL_TEST_SEED={seed}: SIGKILL {delay:?} after the first chunk");
    let dir = tempfile::tempdir().unwrap();
    let control_hz = 10.0;
    let scenario_text = format!(
        "name = \"killed\"\nsail = {{}}\nduration-s = 3600\nmode = \"lockstep\"\n\
         control-hz = {control_hz}\n[controller]\nlaw = \"spin-rate\"\n\
         [calibration]\nenabled = false\n[record]\nstate-every = 10\n\
         [[event]]\nat-s = 5\nkind = \"setpoint\"\nspin-rate-rad-s = 0.00405\n\
         [[assert]]\nmetric = \"timing.deadline_misses\"\nmax = 0\n\
         [[assert]]\nmetric = \"run.control_ticks\"\nmin = 10\nwindow-s = [0, 2]\n"
    );
    let scenario = write(dir.path(), "killed.toml", &scenario_text);
    let out = dir.path().join("out");
    let record = out.join("run.mcap");
    let p = prefix("kill");
    let mut bench = bench_cmd()
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--prefix", &p])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    loop {
        let timing = std::fs::read(&record)
            .map(|b| esail_bench::record::recover::salvage(&b))
            .map_or(0, |s| s.per_topic.get("/timing").copied().unwrap_or(0));
        if timing > 0 {
            break;
        }
        assert!(
            bench.try_wait().unwrap().is_none(),
            "the run ended before it was killed"
        );
        assert!(started.elapsed() < Duration::from_secs(120), "no chunk");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(delay);
    bench.kill().unwrap(); // SIGKILL
    bench.wait().unwrap();
    // The children follow (PR_SET_PDEATHSIG) and log where the plant stopped.
    let end = Instant::now() + Duration::from_secs(60);
    while !processes_with(&p).is_empty() && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    let plant_s = plant_end_s(&out);
    assert!(plant_s < 3600.0, "the run ended before it was killed");
    let bytes = std::fs::read(&record).unwrap();
    assert!(
        !matches!(mcap::read::Summary::read(&bytes), Ok(Some(_))),
        "a killed record has no summary"
    );
    assert!(!out.join("report.json").exists());

    let result = run_bench(&["recover", record.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(0), "{}", text(&result));
    assert!(
        String::from_utf8_lossy(&result.stdout).contains("INTERRUPTED  killed"),
        "{}",
        text(&result)
    );

    // A seeking reader opens it, and finds what a linear reader finds.
    let bytes = std::fs::read(&record).unwrap();
    let timing = seeking_read(&bytes, "/timing");
    assert_eq!(timing, topic_records(&record, "/timing"));
    let estimates = seeking_read(&bytes, "/estimate");
    let commands = seeking_read(&bytes, "/command");
    let states = seeking_read(&bytes, "/state");
    // Every message up to the cut, none missing: lockstep loses nothing before it.
    let n = timing.len() as u64;
    assert_eq!(seqs(&timing), (0..n).collect::<Vec<_>>());
    let ne = estimates.len() as u64;
    assert_eq!(seqs(&estimates), (0..ne).collect::<Vec<_>>());
    assert_eq!(
        seqs(&commands),
        (0..commands.len() as u64).collect::<Vec<_>>()
    );
    assert_eq!(
        seqs(&states),
        (0..states.len() as u64).map(|k| 10 * k).collect::<Vec<_>>()
    );
    // The bench drains the states before the estimates: a cut can fall between.
    let queue = stream_settings(Stream::State, Mode::Lockstep).recorder_buffer as u64;
    assert!(ne <= n && ne + queue >= n, "{ne} estimates for {n} states");
    // The loss bound: the open chunk (1 s), the states iceoryx2 queued for the bench (it holds
    // the lockstep plant when full) and the recorder's queue (4096 messages, at least three a
    // control tick).
    let last_s = timing.last().unwrap()["t_s"].as_f64().unwrap();
    let queued_ticks =
        stream_settings(Stream::State, Mode::Lockstep).recorder_buffer as f64 + 2.0 + 4096.0 / 3.0;
    let bound_s = 1.0 + queued_ticks / control_hz;
    assert!(
        last_s >= plant_s - bound_s && last_s <= plant_s,
        "recorded up to t = {last_s} s, the plant reached {plant_s} s (bound {bound_s} s)"
    );
    eprintln!("plant at t = {plant_s} s, recovered up to t = {last_s} s");

    // The independent reader: a summary with chunk indexes, the same counts.
    if let Some(d) = decode_with_python(&record) {
        assert!(d["chunks"].as_u64().unwrap() > 0, "{d}");
        assert_eq!(d["counts"]["/timing"], n);
        assert_eq!(d["counts"]["/estimate"], ne);
        assert_eq!(d["metadata"]["esail"]["scenario"], "killed");
    }

    // The report of the last checkpoint, interrupted.
    let report = report(&out);
    assert_eq!(report["run"]["verdict"], "interrupted");
    assert_eq!(report["run"]["exit_code"], 130);
    assert_eq!(report["run"]["prefix"], p);
    let sim_s = report["run"]["sim_time_s"].as_f64().unwrap();
    assert!(sim_s <= last_s && sim_s > 0.0, "checkpoint at {sim_s} s");
    assert_eq!(
        report["record"]["messages"].as_f64(),
        Some(bytes_messages(&bytes) as f64)
    );
    assert_eq!(report["timing"]["deadline_misses"], 0.0);
    let ticks = report["run"]["control_ticks"].as_f64().unwrap();
    assert!(
        ticks <= n as f64 && ticks >= 1.0,
        "{ticks} ticks, {n} recorded"
    );
    let assertions = report["assertions"].as_array().unwrap();
    assert_eq!(assertions.len(), 2);
    // The windowed assertion is judged on its window's checkpoint: 2 s at 10 Hz.
    assert_eq!(assertions[1]["value"], 21.0, "{}", report["assertions"]);
    let notes = report["run"]["notes"].to_string();
    assert!(
        notes.contains("recovered by esail-bench recover"),
        "{notes}"
    );

    // Recovering a complete record changes nothing.
    let again = run_bench(&["recover", record.to_str().unwrap()]);
    assert_eq!(again.status.code(), Some(0), "{}", text(&again));
    assert!(String::from_utf8_lossy(&again.stdout).contains("nothing to recover"));
    assert_eq!(std::fs::read(&record).unwrap(), bytes);
    assert_nothing_left(&p);
}

fn bytes_messages(bytes: &[u8]) -> u64 {
    mcap::read::Summary::read(bytes)
        .unwrap()
        .unwrap()
        .stats
        .unwrap()
        .message_count
}

#[test]
fn recover_refuses_what_is_not_a_record() {
    let dir = tempfile::tempdir().unwrap();
    let junk = write(dir.path(), "run.mcap", "not an MCAP file");
    let result = run_bench(&["recover", junk.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(2), "{}", text(&result));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("not an esail-bench record"), "{stderr}");
    let missing = dir.path().join("missing.mcap");
    let result = run_bench(&["recover", missing.to_str().unwrap()]);
    assert_eq!(result.status.code(), Some(2), "{}", text(&result));
    assert!(String::from_utf8_lossy(&result.stderr).contains("missing.mcap"));
}

/// The scheduler state of process `pid` (`R`, `S`, `T` stopped, `Z` ...), if it exists.
fn process_state(pid: u32) -> Option<char> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) may hold spaces: the state follows its closing parenthesis.
    stat.rsplit_once(')')?.1.trim_start().chars().next()
}

/// No orphans: the children of a SIGKILLed bench die with it (`PR_SET_PDEATHSIG`), a paused
/// (SIGSTOPped) one too, which a SIGTERM alone would leave stopped for ever: its process group
/// of its own is orphaned by the bench's death, and the kernel hangs it up and continues it.
/// What they leave in iceoryx2 is removed by the next start's dead-node cleanup.
#[test]
fn a_sigkilled_bench_leaves_no_process_running_not_even_a_paused_one() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(
        dir.path(),
        "paused.toml",
        &format!(
            "name = \"paused\"\nsail = {:?}\nduration-s = 3600\nmode = \"realtime\"\nrtf = 10\n\
             [controller]\nlaw = \"spin-rate\"\n[calibration]\nenabled = false\n\
             [[event]]\nat-s = 1\nkind = \"pause\"\nprocess = \"controller\"\n",
            small_sail()
        ),
    );
    let p = prefix("orphan");
    let mut bench = bench_cmd()
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(dir.path().join("out"))
        .args(["--prefix", &p])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Hang guards only (generous: a loaded machine), never a speed claim.
    let started = Instant::now();
    let paused = loop {
        let controller = process_of(&p, &["esail-controller"]);
        if let Some(&pid) = controller
            .iter()
            .find(|&&pid| process_state(pid) == Some('T'))
        {
            break pid;
        }
        assert!(
            bench.try_wait().unwrap().is_none(),
            "the run ended before the pause"
        );
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the controller was never paused"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let children = processes_with(&p);
    assert_eq!(
        children.len(),
        3,
        "plant, estimator, controller: {children:?}"
    );
    bench.kill().unwrap(); // SIGKILL: no chance to stop its children itself
    bench.wait().unwrap();
    let end = Instant::now() + Duration::from_secs(60);
    while !processes_with(&p).is_empty() && Instant::now() < end {
        std::thread::sleep(Duration::from_millis(20));
    }
    let left: Vec<_> = processes_with(&p)
        .into_iter()
        .map(|pid| (pid, process_state(pid)))
        .collect();
    assert!(
        left.is_empty(),
        "children of the killed bench still there (pid, state), paused controller {paused}: {left:?}"
    );
    // The dead nodes' files go at the next cleanup: this one, or any process's that starts
    // meanwhile (tests run in parallel), so only what is left is asserted.
    esail_bus::connect::cleanup_dead_nodes();
    assert_nothing_left(&p);
}
