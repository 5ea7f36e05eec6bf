//! End to end: timing faults in scenarios run by `esail-bench` with the real processes. The
//! report counts what each window did (`timing.faults.*`) and names the seed; slow-compute
//! shows in the compute hop; a cpu-hog child runs for its window and nothing of it is left.

mod support;

use support::*;

fn run(tag: &str, text: &str) -> (serde_json::Value, String) {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(dir.path(), &format!("{tag}.toml"), text);
    let out = dir.path().join("out");
    let p = prefix(tag);
    let result = run_scenario(&scenario, &out, &p);
    let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
    assert_eq!(result.status.code(), Some(0), "{stderr}");
    let report = report(&out);
    assert_nothing_left(&p);
    (report, stderr)
}

#[test]
fn a_lockstep_run_counts_what_each_fault_window_did() {
    // 10 Hz, window edges between ticks: state delay on states 11..=20, estimate burst drop
    // on estimates 21..=30 (seq % 5 < 2: 21, 25, 26, 30), stale commands 31..=35, slow
    // estimator answers to states 41..=45.
    let text = format!(
        r#"sail = {:?}
duration-s = 5
seed = 1234
[controller]
law = "spin-rate"
[calibration]
enabled = false
[[event]]
at-s = 1.05
until-s = 2.05
kind = "delay"
stream = "state"
delay-ms = 200
[[event]]
at-s = 2.05
duration-s = 1.0
kind = "drop"
stream = "estimate"
burst = 2
every = 5
[[event]]
at-s = 3.05
until-s = 3.55
kind = "stale"
stream = "command"
[[event]]
at-s = 4.05
until-s = 4.55
kind = "slow-compute"
process = "estimator"
extra-us = 100
[[assert]]
metric = "timing.faults.command.repeated"
min = 5
max = 5
"#,
        small_sail()
    );
    let (r, _) = run("faults-lockstep", &text);
    let faults = &r["timing"]["faults"];
    assert_eq!(r["run"]["seed"], 1234);
    assert_eq!(faults["state"]["delayed"], 10.0);
    // The last two held states are overtaken when the window ends.
    assert_eq!(faults["state"]["reordered"], 2.0);
    assert_eq!(faults["estimate"]["dropped"], 4.0);
    assert_eq!(faults["command"]["repeated"], 5.0);
    assert_eq!(faults["command"]["delayed"], 0.0);
    assert_eq!(faults["slow_compute"]["estimator"], 5.0);
    assert_eq!(faults["slow_compute"]["controller"], 0.0);
    assert_eq!(faults["cpu_hog_s"], 0.0);
    assert_eq!(r["assertions"][0]["passed"], true);
}

/// Process ids whose command line is `esail-bench cpu-hog` of this build.
fn hogs_of_this_build() -> Vec<u32> {
    let exe = bench_exe().display().to_string();
    let mut found = Vec::new();
    for e in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            if cmd.starts_with(&exe) && cmd.contains(" cpu-hog ") {
                found.push(pid);
            }
        }
    }
    found
}

#[test]
fn realtime_slow_compute_shows_in_the_compute_hop_and_a_cpu_hog_runs_its_window_only() {
    let text = format!(
        r#"sail = {:?}
duration-s = 3
mode = "realtime"
actuation-delay-ticks = 1
[controller]
law = "spin-rate"
[calibration]
enabled = false
[[event]]
at-s = 0
kind = "slow-compute"
extra-us = 3000
[[event]]
at-s = 1.0
until-s = 2.0
kind = "cpu-hog"
process = "controller"
"#,
        small_sail()
    );
    let (r, stderr) = run("faults-realtime", &text);
    let compute_p50 = r["timing"]["hop"]["controller_compute_us"]["p50"]
        .as_f64()
        .unwrap();
    assert!(
        compute_p50 >= 3000.0,
        "controller compute p50 {compute_p50} µs"
    );
    let estimator_p50 = r["timing"]["hop"]["estimator_compute_us"]["p50"]
        .as_f64()
        .unwrap();
    assert!(
        estimator_p50 < 3000.0,
        "only the controller is slowed: {estimator_p50} µs"
    );
    assert!(
        r["timing"]["faults"]["slow_compute"]["controller"]
            .as_f64()
            .unwrap()
            >= 20.0
    );
    let hog_s = r["timing"]["faults"]["cpu_hog_s"].as_f64().unwrap();
    assert!(
        (0.5..2.0).contains(&hog_s),
        "the hog ran {hog_s} s for a 1 s window"
    );
    let notes = r["run"]["notes"].to_string();
    assert!(
        notes.contains("cpu-hog: pid") && notes.contains("on CPU"),
        "{notes}\n{stderr}"
    );
    // The hog's pid is gone (killed and reaped), and no hog of this build runs.
    let pid: u32 = notes
        .split("cpu-hog: pid ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|p| p.parse().ok())
        .expect("the hog's pid in the notes");
    assert!(
        !std::path::Path::new(&format!("/proc/{pid}")).exists(),
        "hog {pid} left"
    );
    assert!(
        hogs_of_this_build().is_empty(),
        "{:?}",
        hogs_of_this_build()
    );
}
