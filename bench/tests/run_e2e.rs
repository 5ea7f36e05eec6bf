//! End to end: `esail-bench` starts the real processes. The quickstart passes; a failing
//! assertion exits 1; a malformed scenario exits 2; Ctrl-C leaves a readable MCAP file and
//! nothing running or in shared memory; the report holds a value for every documented key the
//! run produces, and agrees with the recording; a crashed controller or plant fails the run, a
//! killed estimator restarted by the scenario brings control back.

mod support;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use support::*;

#[test]
fn quickstart_passes_end_to_end_with_every_documented_key_and_a_decodable_record() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let p = prefix("qs");
    let result = run_bench(&[
        "run",
        "configs/scenarios/quickstart.toml",
        "--out",
        out.to_str().unwrap(),
        "--prefix",
        &p,
    ]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert_eq!(
        result.status.code(),
        Some(0),
        "stdout:\n{stdout}\nstderr:\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    assert!(stdout.starts_with("PASS  quickstart"), "{stdout}");
    let report = report(&out);
    // Every documented key is there, and holds a value unless the quickstart cannot produce
    // one (the report writes null for a missing value, so presence alone proves nothing).
    let null_allowed = |key: &str| {
        // No rigid hub in the default sail.
        key.starts_with("hub.")
            // Fixed-length tethers, and no designed transfer to track.
            || key.starts_with("deployment.")
            || key.starts_with("trajectory.")
            // Lockstep has no tick deadlines.
            || key.starts_with("timing.tick_lateness_us.")
            || key.starts_with("timing.period_jitter_us.")
            || key == "timing.ratio.tick_lateness_p99"
            // The spin-rate law holds no clock angle; the sail angle stays below 0.5°.
            || key.starts_with("control.clock_angle_error")
            // The spin rate approaches its new setpoint at the law's rate, slower than 500 s.
            || key == "control.spin_rate_settling_time_s"
            // Not readable in a VM without cpufreq.
            || key == "environment.governor"
    };
    for key in esail_bench::report::keys::all_keys() {
        let node = key.split('.').try_fold(&report, |n, part| n.get(part));
        let node = node.unwrap_or_else(|| panic!("report.json lacks {key}"));
        assert!(
            !node.is_null() || null_allowed(&key),
            "report.json has null for {key}, which the quickstart produces"
        );
    }
    mcap_agrees_with_report(&out.join("run.mcap"), &report);
    assert_eq!(report["run"]["verdict"], "pass");
    assert_eq!(report["run"]["control_ticks"], 6001.0);
    assert!(
        report["assertions"]
            .as_array()
            .unwrap()
            .iter()
            .all(|a| a["passed"] == true)
    );
    // Lockstep: every hop measured once per command, and the floor was measured.
    assert_eq!(report["timing"]["loop_latency_us"]["count"], 6000.0);
    assert!(
        report["timing"]["floor"]["loop_latency_us"]["count"]
            .as_f64()
            .unwrap()
            > 100.0
    );
    assert!(report["environment"]["cpu_count"].as_u64().unwrap() >= 1);
    for plot in [
        "lateness_histogram",
        "latency_distribution",
        "sail_angle",
        "spin_rate",
        "coning",
        "tensions",
    ] {
        let svg = std::fs::read_to_string(out.join("plots").join(format!("{plot}.svg"))).unwrap();
        assert!(
            svg.contains("<polyline") || plot.starts_with("lat"),
            "{plot} has no line"
        );
    }
    if let Some(d) = decode_with_python(&out.join("run.mcap")) {
        // Lockstep loses nothing: every state's timing, every estimate and command.
        assert_eq!(d["counts"]["/timing"], 6001);
        assert_eq!(d["counts"]["/estimate"], 6001);
        assert_eq!(d["counts"]["/command"], 6001);
        assert_eq!(d["counts"]["/state"], 601);
        assert_eq!(d["counts"]["/metrics"], 1);
    }
    assert_nothing_left(&p);
}

/// The values the recording holds agree with the report computed from the same run: the last
/// state and its time, the timing counters, and maxima over the recorded states that cannot
/// exceed the report's maxima over every state.
fn mcap_agrees_with_report(path: &std::path::Path, report: &serde_json::Value) {
    let bytes = std::fs::read(path).unwrap();
    let mut states = Vec::new();
    let mut timing = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let value: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        match message.channel.topic.as_str() {
            "/state" => states.push(value),
            "/timing" => timing.push(value),
            _ => {}
        }
    }
    let last = states.last().expect("states recorded");
    let f = |v: &serde_json::Value| v.as_f64().unwrap();
    assert_eq!(f(&last["t_s"]), f(&report["run"]["sim_time_s"]));
    assert_eq!(
        f(&last["spin_rate_rad_s"]),
        f(&report["stability"]["spin_rate_rad_s"]),
        "final spin rate"
    );
    let latencies = timing
        .iter()
        .filter(|t| !t["loop_latency_us"].is_null())
        .count();
    assert_eq!(
        latencies as f64,
        f(&report["timing"]["loop_latency_us"]["count"])
    );
    assert_eq!(timing.len() as f64, f(&report["run"]["control_ticks"]));
    let last_timing = timing.last().unwrap();
    for (record, key) in [
        ("deadline_misses", "deadline_misses"),
        ("watchdog_trips", "watchdog_trips"),
    ] {
        assert_eq!(f(&last_timing[record]), f(&report["timing"][key]), "{key}");
    }
    let recorded_max = |field: &str| {
        states
            .iter()
            .map(|s| f(&s[field]))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let adjacent = recorded_max("adjacent_dev_max_deg");
    let report_adjacent = f(&report["stability"]["adjacent_dev_max_deg"]);
    assert!(
        adjacent > 0.0 && adjacent <= report_adjacent,
        "recorded adjacent deviation {adjacent}°, report {report_adjacent}°"
    );
    let coning = states
        .iter()
        .flat_map(|s| s["coning_deg"].as_array().unwrap().iter().map(f))
        .fold(f64::NEG_INFINITY, f64::max);
    let report_coning = f(&report["stability"]["coning_max_deg"]);
    assert!(
        coning > 0.0 && coning <= report_coning * (1.0 + 1e-12),
        "recorded coning {coning}°, report {report_coning}°"
    );
}

const SHORT: &str = r#"
duration-s = 30
mode = "lockstep"
[controller]
law = "spin-rate"
[calibration]
enabled = false
"#;

#[test]
fn a_failing_assertion_exits_1_and_says_which() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "sail = {:?}\n{SHORT}\n[[assert]]\nmetric = \"stability.spin_rate_rad_s\"\nmax = 0.001\n",
        small_sail()
    );
    let scenario = write(dir.path(), "fails.toml", &text);
    let out = dir.path().join("out");
    let p = prefix("fail");
    let result = run_scenario(&scenario, &out, &p);
    let stdout = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("FAIL  stability.spin_rate_rad_s <= 0.001"),
        "{stdout}"
    );
    let report = report(&out);
    assert_eq!(report["run"]["verdict"], "fail");
    let a = &report["assertions"][0];
    assert_eq!(a["passed"], false);
    assert!((a["value"].as_f64().unwrap() - 0.004).abs() < 1e-4);
    assert_nothing_left(&p);
}

#[test]
fn a_malformed_scenario_exits_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(
        dir.path(),
        "bad.toml",
        &format!("sail = {{}}\n{SHORT}\ncontrol-rate = 5\n"),
    );
    for cmd in ["check", "run"] {
        let result = run_bench(&[cmd, scenario.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "{cmd}: {stderr}");
        assert!(
            stderr.contains("bad.toml") && stderr.contains("control-rate"),
            "{stderr}"
        );
        assert!(stderr.contains("expected one of"), "{stderr}");
    }
    let bad_sail = write(
        dir.path(),
        "bad-sail.toml",
        &format!("sail = {{ mesh = {{ main-tethers = 1 }} }}\n{SHORT}"),
    );
    let result = run_bench(&["check", bad_sail.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("main-tethers"), "{stderr}");
    let bad_law = write(
        dir.path(),
        "bad-law.toml",
        &format!("sail = {{}}\n{}", SHORT.replace("spin-rate", "pid")),
    );
    let result = run_bench(&["check", bad_law.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("pid") && stderr.contains("spin-rate"),
        "{stderr}"
    );
}

#[test]
fn ctrl_c_finalizes_the_record_and_leaves_nothing_behind() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    // Realtime at rtf 10: 3600 s would take 6 minutes; we interrupt it after a few seconds.
    let text = format!(
        "sail = {:?}\nduration-s = 3600\nmode = \"realtime\"\nrtf = 10\n[controller]\nlaw = \"spin-rate\"\n[calibration]\nenabled = false\n",
        small_sail()
    );
    let scenario = write(dir.path(), "long.toml", &text);
    let out = dir.path().join("out");
    let p = prefix("int");
    let mut child = bench_cmd()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--prefix",
            &p,
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way (the record is being written), then interrupt.
    let start = Instant::now();
    while !out.join("run.mcap").exists() || start.elapsed() < Duration::from_secs(3) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    std::thread::sleep(Duration::from_secs(2));
    // SAFETY: a pid we spawned and have not reaped.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130));
    let report = report(&out);
    assert_eq!(report["run"]["verdict"], "interrupted");
    let sim = report["run"]["sim_time_s"].as_f64().unwrap();
    assert!(sim > 1.0 && sim < 3600.0, "simulated {sim} s");
    // The MCAP file is complete (summary and footer): the crate's reader and Python's read it.
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let timing_messages: u64 = summary.stats.as_ref().map(|s| s.message_count).unwrap_or(0);
    assert!(timing_messages > 10, "{timing_messages} messages");
    if let Some(d) = decode_with_python(&out.join("run.mcap")) {
        assert!(d["counts"]["/timing"].as_u64().unwrap() > 10);
        assert_eq!(d["counts"]["/metrics"], 1);
    }
    assert_nothing_left(&p);
}

/// Start a realtime run of `extra` scenario keys, SIGKILL its controller from outside once it
/// runs, and return the bench's exit code, the report and the prefix.
fn run_and_kill_the_controller(tag: &str, extra: &str) -> (Option<i32>, serde_json::Value, String) {
    run_and_kill(tag, extra, "esail-controller")
}

/// Start a realtime run of `extra` scenario keys, SIGKILL its process `binary` from outside
/// once it runs, and return the bench's exit code, the report and the prefix.
fn run_and_kill(tag: &str, extra: &str, binary: &str) -> (Option<i32>, serde_json::Value, String) {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "sail = {:?}\nmode = \"realtime\"\nrtf = 10\nactuation-delay-ticks = 1\n{extra}\n[controller]\nlaw = \"spin-rate\"\n[calibration]\nenabled = false\n",
        small_sail()
    );
    let scenario = write(dir.path(), "crash.toml", &text);
    let out = dir.path().join("out");
    let p = prefix(tag);
    let mut bench = bench_cmd()
        .args([
            "run",
            scenario.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--prefix",
            &p,
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    let victim = loop {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        if let Some(status) = bench.try_wait().unwrap() {
            panic!("esail-bench ended early with {status}");
        }
        let pids = process_of(&p, &[binary]);
        if out.join("run.mcap").exists()
            && pids.len() == 1
            && start.elapsed() > Duration::from_secs(3)
        {
            break pids[0];
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    // SAFETY: kill(2) of a process of this test's run.
    unsafe { libc::kill(victim as i32, libc::SIGKILL) };
    let status = bench.wait().unwrap();
    let report = report(&out);
    assert_nothing_left(&p);
    (status.code(), report, p)
}

#[test]
fn a_crashed_controller_fails_the_run_with_its_exit_status() {
    let (code, report, _) = run_and_kill_the_controller("crf", "duration-s = 600");
    assert_eq!(code, Some(1));
    assert_eq!(report["run"]["verdict"], "fail");
    let notes = report["run"]["notes"].to_string();
    assert!(
        notes.contains("esail-controller was killed by signal 9"),
        "{notes}"
    );
    // Detected at once: the run stopped at the crash, long before its 600 s of simulated time
    // (simulated time, not wall time: a loaded machine slows both the run and the detection).
    let crash_t_s: f64 = notes
        .split("t = ")
        .find(|n| n.contains("crash"))
        .and_then(|n| n.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no crash time in the notes: {notes}"));
    let stopped_s = report["run"]["sim_time_s"].as_f64().unwrap();
    assert!(
        stopped_s >= crash_t_s && stopped_s < crash_t_s + 60.0 && stopped_s < 590.0,
        "crash seen at {crash_t_s} s, run stopped at {stopped_s} s"
    );
}

#[test]
fn a_crashed_plant_fails_the_run_even_under_on_crash_restart() {
    // The plant is the run: it is never restarted, whatever `on-crash` says.
    let (code, report, _) = run_and_kill(
        "cpl",
        "duration-s = 600\non-crash = \"restart\"",
        "esail-plant",
    );
    let notes = report["run"]["notes"].to_string();
    assert_eq!(code, Some(1), "{notes}");
    assert_eq!(report["run"]["verdict"], "fail");
    assert_eq!(report["run"]["restarts"], 0.0, "{notes}");
    assert!(
        notes.contains("esail-plant was killed by signal 9"),
        "{notes}"
    );
    assert!(report["run"]["sim_time_s"].as_f64().unwrap() < 590.0);
}

/// The estimator killed by the scenario and started again: the controller has no estimates,
/// so no commands come and the watchdog trips; once the new estimator answers, control is
/// back. Bounds hold on a loaded machine (watchdog 3 s = 300 ms of wall time at rtf 10).
#[test]
fn a_killed_estimator_trips_the_watchdog_and_a_restarted_one_brings_control_back() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "sail = {:?}\nmode = \"realtime\"\nrtf = 10\nactuation-delay-ticks = 1\nduration-s = 200\n\
         [plant]\nwatchdog-s = 3.0\n[controller]\nlaw = \"spin-rate\"\n[calibration]\nenabled = false\n\
         [[event]]\nat-s = 50\nkind = \"kill\"\nprocess = \"estimator\"\n\
         [[event]]\nat-s = 90\nkind = \"restart\"\nprocess = \"estimator\"\n\
         [[assert]]\nmetric = \"timing.watchdog_trips\"\nmin = 1\nwindow-s = [45, 90]\n\
         [[assert]]\nmetric = \"timing.watchdog_active_s\"\nmin = 30\nwindow-s = [45, 90]\n\
         [[assert]]\nmetric = \"commands.received\"\nmax = 0\nwindow-s = [60, 85]\n\
         [[assert]]\nmetric = \"commands.received\"\nmin = 300\nwindow-s = [140, 200]\n\
         [[assert]]\nmetric = \"timing.watchdog_active_s\"\nmax = 30\nwindow-s = [140, 200]\n\
         [[assert]]\nmetric = \"run.restarts\"\nmin = 1\nmax = 1\n",
        small_sail()
    );
    let scenario = write(dir.path(), "estimator.toml", &text);
    let out = dir.path().join("out");
    let p = prefix("est");
    let result = run_scenario(&scenario, &out, &p);
    let report = report(&out);
    assert_eq!(
        result.status.code(),
        Some(0),
        "{}\n{}\n{}",
        report["run"]["notes"],
        report["assertions"],
        String::from_utf8_lossy(&result.stderr)
    );
    assert_nothing_left(&p);
}

#[test]
fn on_crash_restart_brings_a_new_controller_and_control_resumes() {
    // Half the 600 ticks of the window answered and the watchdog off most of it: control is
    // back, with room for a loaded machine's stalls (no wall-clock bound).
    let extra = "duration-s = 200\non-crash = \"restart\"\n\
        [[assert]]\nmetric = \"run.restarts\"\nmin = 1\nmax = 1\n\
        [[assert]]\nmetric = \"commands.received\"\nmin = 300\nwindow-s = [140, 200]\n\
        [[assert]]\nmetric = \"timing.watchdog_active_s\"\nmax = 30\nwindow-s = [140, 200]\n";
    let (code, report, _) = run_and_kill_the_controller("crr", extra);
    let notes = report["run"]["notes"].to_string();
    assert_eq!(code, Some(0), "{notes}\n{}", report["assertions"]);
    assert!(
        notes.contains("crash") && notes.contains("restart"),
        "{notes}"
    );
}

#[test]
fn attach_drives_processes_started_by_hand() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let p = prefix("att");
    let bin = bench_exe().parent().unwrap().to_path_buf();
    let sail = small_sail();
    let log = |name: &str| std::fs::File::create(dir.path().join(name)).unwrap();
    let mut hand_started = vec![
        Command::new(bin.join("esail-plant"))
            .args([
                "run",
                "--prefix",
                &p,
                "--sail",
                &sail,
                "--duration-s",
                "60",
                "--wait-for-start",
            ])
            .stderr(log("plant.log"))
            .spawn()
            .unwrap(),
        Command::new(bin.join("esail-estimator"))
            .args(["--prefix", &p, "--units", "1,2,3"])
            .stderr(log("estimator.log"))
            .spawn()
            .unwrap(),
        Command::new(bin.join("esail-controller"))
            .args(["--prefix", &p, "--law", "spin-rate"])
            .stderr(log("controller.log"))
            .spawn()
            .unwrap(),
    ];
    let text = format!(
        "sail = {sail:?}\nduration-s = 60\n[controller]\nlaw = \"spin-rate\"\n[calibration]\nenabled = false\n\
         [[assert]]\nmetric = \"run.control_ticks\"\nmin = 601\nmax = 601\n"
    );
    let scenario = write(dir.path(), "attach.toml", &text);
    let out = dir.path().join("out");
    let result = run_bench(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--prefix",
        &p,
        "--attach",
    ]);
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert_eq!(
        result.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&result.stderr)
    );
    // Stop ends the processes started by hand too.
    for child in &mut hand_started {
        let status = child.wait().unwrap();
        assert!(status.success(), "{status}");
    }
    assert_nothing_left(&p);
}

#[test]
fn two_lockstep_runs_report_identical_physics() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "sail = {:?}\nduration-s = 120\n[controller]\nlaw = \"spin-rate\"\nspin-rate-rad-s = 0.0045\n\
         [calibration]\nenabled = false\n[[event]]\nat-s = 60\nkind = \"solar-wind\"\nspeed-km-s = 800\n",
        small_sail()
    );
    let scenario = write(dir.path(), "twice.toml", &text);
    // Both runs use the same copies of the executables (the shared target directory may be
    // rebuilt between them while other crates are edited).
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    for exe in ["esail-plant", "esail-estimator", "esail-controller"] {
        std::fs::copy(bench_exe().parent().unwrap().join(exe), bin.join(exe)).unwrap();
    }
    let mut reports = Vec::new();
    for run in ["a", "b"] {
        let out = dir.path().join(run);
        let p = prefix(&format!("det{run}"));
        let result = bench_cmd()
            .env("ESAIL_BIN_DIR", &bin)
            .args([
                "run",
                scenario.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--prefix",
                &p,
            ])
            .output()
            .unwrap();
        assert_eq!(
            result.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&result.stderr)
        );
        reports.push(report(&out));
        assert_nothing_left(&p);
    }
    // Everything computed from the payloads' physics is bit-identical; only timing differs.
    for section in ["stability", "control", "estimator", "commands"] {
        assert_eq!(
            reports[0][section], reports[1][section],
            "{section} differs between runs"
        );
    }
    assert_eq!(reports[0]["run"]["control_ticks"], 1201.0);
}
