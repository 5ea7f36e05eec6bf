//! A controller (and an estimator) of your own (issue 18, parts 2 to 4): the bench starts
//! `command = [...]` with the run in the environment, watches, records and judges it; the
//! Python serve loop (sdk/python/esail_bench/serve.py) and the spin-rate template
//! (sdk/python/examples/spin_rate.py) take the built-in controller's place. The quickstart
//! test also runs the C template (sdk/c); the C library's own faults are in byoc_c.rs.
//!
//! These tests need iceoryx2's Python binding (`python3 -m pip install iceoryx2==0.10.0`, as
//! `.ci/run` does); without it they fail and say so.

mod support;

use std::path::Path;
use support::*;

/// Fails with the install line when python3 cannot import iceoryx2.
fn require_python_iceoryx2() {
    let out = std::process::Command::new("python3")
        .args(["-c", "import iceoryx2"])
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "these tests need iceoryx2's Python binding: python3 -m pip install iceoryx2==0.10.0\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The controller compute hop of `report`, p50 and p99, µs.
fn compute_hop_us(report: &serde_json::Value) -> (f64, f64) {
    let hop = &report["timing"]["hop"]["controller_compute_us"];
    let at = |q: &str| {
        hop[q]
            .as_f64()
            .unwrap_or_else(|| panic!("timing.hop.controller_compute_us.{q} in {hop}"))
    };
    assert_eq!(hop["count"], 6000.0, "one compute time per answered state");
    (at("p50"), at("p99"))
}

/// The quickstart three times, one after the other: the built-in Rust law, the Python
/// template and the C template (sdk/c, issue 18 part 3). Both templates pass and command as
/// the Rust law bit for bit; the test prints the three compute hops of this one test run
/// (the figures of docs/your-controller.md).
#[test]
fn quickstart_python_and_c_pass_and_command_as_the_rust_law_bit_for_bit() {
    ensure_process_binaries();
    require_python_iceoryx2();
    ensure_c_example();
    let dir = tempfile::tempdir().unwrap();
    let mut reports = Vec::new();
    let mut records = Vec::new();
    for (tag, file) in [
        ("qsr", "quickstart"),
        ("qsp", "quickstart-python"),
        ("qsc", "quickstart-c"),
    ] {
        let out = dir.path().join(tag);
        let p = prefix(tag);
        let scenario = format!("configs/scenarios/{file}.toml");
        let run = run_bench(&[
            "run",
            &scenario,
            "--out",
            out.to_str().unwrap(),
            "--prefix",
            &p,
            "--no-calibration",
        ]);
        assert_eq!(run.status.code(), Some(0), "{file}: {}", text(&run));
        assert_nothing_left(&p);
        let report = report(&out);
        assert_eq!(report["run"]["verdict"], "pass", "{file}");
        assert_eq!(report["scenario"]["law"], "spin-rate", "{file}");
        records.push(commands(&out.join("run.mcap")));
        reports.push(report);
    }
    for (tag, line) in [
        ("qsp", "esail-controller (python): joined run"),
        ("qsc", "law C callback (esail_sdk)"),
    ] {
        let log = std::fs::read_to_string(dir.path().join(tag).join("controller.log")).unwrap();
        assert!(log.contains(line), "{tag}: {log}");
    }
    let rust = &records[0];
    assert_eq!(rust.len(), 6001, "one command per control tick");
    assert!(rust.iter().any(|c| c["actuators"] == 1), "the law thrusts");
    assert_same_commands(rust, &records[1], "python");
    assert_same_commands(rust, &records[2], "c");
    eprintln!("controller compute hop of the quickstart (lockstep, no calibration), µs:");
    for (name, report) in ["rust", "python", "c"].iter().zip(&reports) {
        let (p50, p99) = compute_hop_us(report);
        eprintln!("  {name:>6}: p50 {p50:>8.3}  p99 {p99:>8.3}");
    }
}

/// A law of the template that raises at its `at`-th estimate unless `marker` exists (then it
/// creates the marker first): it crashes once.
fn failing_law(dir: &Path, at: u32) -> String {
    let sdk = repo().join("sdk/python");
    let script = format!(
        "import os, sys\n\
         sys.path[:0] = [{sdk:?}, {examples:?}]\n\
         from esail_bench.serve import serve\n\
         from spin_rate import make_law, config_from\n\
         law = make_law(config_from(os.environ.get('ESAIL_LAW_CONFIG')))\n\
         count = [0]\n\
         marker = 'crashed-once'\n\
         def failing(e, sp):\n\
         \x20   count[0] += 1\n\
         \x20   if count[0] == {at} and not os.path.exists(marker):\n\
         \x20       open(marker, 'w').close()\n\
         \x20       raise RuntimeError('the law fails on purpose')\n\
         \x20   return law(e, sp)\n\
         serve(failing)\n",
        sdk = sdk.display().to_string(),
        examples = sdk.join("examples").display().to_string(),
    );
    write(dir, "failing_law.py", &script);
    "failing_law.py".into()
}

#[test]
fn a_python_exception_is_a_crash_the_bench_reports() {
    ensure_process_binaries();
    require_python_iceoryx2();
    let dir = tempfile::tempdir().unwrap();
    let script = failing_law(dir.path(), 100);
    let scenario = write(
        dir.path(),
        "crash.toml",
        &format!(
            "sail = {:?}\nduration-s = 60\n[controller]\ncommand = [\"python3\", {script:?}]\n\
             [calibration]\nenabled = false\n",
            small_sail()
        ),
    );
    let out = dir.path().join("out");
    let p = prefix("pyx");
    let run = run_scenario(&scenario, &out, &p);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run));
    let report = report(&out);
    assert_eq!(report["run"]["verdict"], "fail");
    let notes = report["run"]["notes"].to_string();
    assert!(
        notes.contains("python3 (controller of your own) exited with status 1"),
        "{notes}"
    );
    let log = std::fs::read_to_string(out.join("controller.log")).unwrap();
    assert!(
        log.contains("Traceback") && log.contains("RuntimeError: the law fails on purpose"),
        "{log}"
    );
    // The serve loop removed its ports on the way out (Status Failed, then cleanup).
    assert_nothing_left(&p);
}

#[test]
fn on_crash_restart_restarts_the_python_controller_and_control_resumes() {
    ensure_process_binaries();
    require_python_iceoryx2();
    let dir = tempfile::tempdir().unwrap();
    let script = failing_law(dir.path(), 200);
    let scenario = write(
        dir.path(),
        "restart.toml",
        &format!(
            "sail = {:?}\nmode = \"realtime\"\nrtf = 10\nactuation-delay-ticks = 1\n\
             duration-s = 100\non-crash = \"restart\"\n\
             [controller]\nlaw = \"spin-rate\"\ncommand = [\"python3\", {script:?}]\n\
             [calibration]\nenabled = false\n\
             [[assert]]\nmetric = \"run.restarts\"\nmin = 1\nmax = 1\n\
             [[assert]]\nmetric = \"commands.received\"\nmin = 250\nwindow-s = [50, 100]\n\
             [[assert]]\nmetric = \"timing.watchdog_active_s\"\nmax = 25\nwindow-s = [50, 100]\n",
            small_sail()
        ),
    );
    assert_restarted_after_one_crash(&scenario, dir.path(), "pyr");
}

#[test]
fn an_estimator_of_your_own_is_started_with_the_run_in_its_environment() {
    ensure_process_binaries();
    require_python_iceoryx2();
    let dir = tempfile::tempdir().unwrap();
    // An echo estimator (no valid estimate: the law commands nothing) that records its
    // environment.
    write(
        dir.path(),
        "echo_estimator.py",
        &format!(
            "import json, os, sys\nsys.path.insert(0, {:?})\n\
             from esail_bench.serve import serve_estimator\n\
             json.dump({{k: v for k, v in os.environ.items() if k.startswith('ESAIL_')}}, open('env.json', 'w'))\n\
             serve_estimator(lambda state: None)\n",
            repo().join("sdk/python").display().to_string()
        ),
    );
    let scenario = write(
        dir.path(),
        "estimator.toml",
        &format!(
            "sail = {:?}\nduration-s = 20\n[estimator]\ncommand = [\"python3\", \"echo_estimator.py\"]\n\
             [controller]\nlaw = \"spin-rate\"\nspin-rate-rad-s = 0.005\n[calibration]\nenabled = false\n\
             [[assert]]\nmetric = \"commands.rejected\"\nmax = 0\n",
            small_sail()
        ),
    );
    let out = dir.path().join("out");
    let p = prefix("pye");
    let run = run_scenario(&scenario, &out, &p);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let env: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("env.json")).unwrap())
            .unwrap();
    assert_eq!(env["ESAIL_PREFIX"], p.as_str());
    assert_eq!(env["ESAIL_ROLE"], "estimator");
    assert_eq!(env["ESAIL_MODE"], "lockstep");
    assert_eq!(env["ESAIL_SPIN_RATE_RAD_S"], "0.005");
    assert_eq!(env["ESAIL_N_MAIN"], "4");
    assert_eq!(
        env["ESAIL_RUN_ID"],
        report(&out)["run"]["run_id"].to_string().trim_matches('"')
    );
    // Every estimate answered: one command per control tick.
    assert_eq!(commands(&out.join("run.mcap")).len(), 201);
    assert_nothing_left(&p);
}

#[test]
fn check_refuses_a_command_that_is_missing_or_not_executable() {
    let dir = tempfile::tempdir().unwrap();
    let not_executable = write(dir.path(), "law.sh", "#!/bin/sh\n");
    let _ = not_executable;
    write(dir.path(), "law.py", "print('hello')\n");
    let cases = [
        (
            "[\"no-such-program-esail\"]",
            "\"no-such-program-esail\": not found on PATH",
        ),
        ("[\"./law.sh\"]", "\"./law.sh\": not an executable file"),
        ("[\"./nothing.sh\"]", "\"./nothing.sh\": no such file"),
        (
            "[\"python3\", \"missing.py\"]",
            "would run \"missing.py\": no such file",
        ),
        (
            "[]",
            "key `controller.command`: expected a program and its arguments",
        ),
    ];
    for (i, (command, message)) in cases.iter().enumerate() {
        let scenario = write(
            dir.path(),
            &format!("bad{i}.toml"),
            &format!(
                "sail = {:?}\nduration-s = 10\n[controller]\ncommand = {command}\n",
                small_sail()
            ),
        );
        let out = run_bench(&["check", scenario.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{command}: {}", text(&out));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(message), "{command}: {stderr}");
        if i < 4 {
            assert!(stderr.contains("key `controller.command`"), "{stderr}");
        }
    }
    // The same for the estimator; and a good command passes.
    let scenario = write(
        dir.path(),
        "bad-estimator.toml",
        &format!(
            "sail = {:?}\nduration-s = 10\n[estimator]\ncommand = [\"./law.sh\"]\n[controller]\nlaw = \"spin-rate\"\n",
            small_sail()
        ),
    );
    let out = run_bench(&["check", scenario.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("key `estimator.command`"));
    let scenario = write(
        dir.path(),
        "good.toml",
        &format!(
            "sail = {:?}\nduration-s = 10\n[controller]\ncommand = [\"python3\", \"law.py\", \"--gain\", \"2\"]\n",
            small_sail()
        ),
    );
    let out = run_bench(&["check", scenario.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    let out = run_bench(&["check", "configs/scenarios/quickstart-python.toml"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
}

/// The shipped realtime timing scenarios with the Python template as the controller: the
/// bench's pause/resume and the command-stream delay act on it as on the built-in one,
/// and the same assertions hold.
#[test]
fn timing_faults_act_on_the_python_controller_as_on_the_built_in_one() {
    ensure_process_binaries();
    require_python_iceoryx2();
    let dir = tempfile::tempdir().unwrap();
    let template = repo().join("sdk/python/examples/spin_rate.py");
    for (tag, name) in [
        ("tid", "timing-injected-delay"),
        ("tcp", "timing-controller-pause"),
    ] {
        let shipped =
            std::fs::read_to_string(repo().join(format!("configs/scenarios/{name}.toml"))).unwrap();
        let line = "law = \"spin-rate\"\n";
        assert!(shipped.contains(line), "{name}");
        let changed = shipped.replacen(
            line,
            &format!(
                "{line}command = [\"python3\", {:?}]\n",
                template.display().to_string()
            ),
            1,
        );
        let scenario = write(dir.path(), &format!("{name}.toml"), &changed);
        let out = dir.path().join(tag);
        let p = prefix(tag);
        let run = run_scenario(&scenario, &out, &p);
        let report = report(&out);
        assert_eq!(
            run.status.code(),
            Some(0),
            "{name}: {}\n{}",
            report["assertions"],
            text(&run)
        );
        assert!(
            std::fs::read_to_string(out.join("controller.log"))
                .unwrap()
                .contains("esail-controller (python)"),
            "{name}: the Python controller ran"
        );
        assert_nothing_left(&p);
    }
}
