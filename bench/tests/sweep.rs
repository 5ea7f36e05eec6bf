//! `esail-bench sweep` end to end: a 2×2 grid of short lockstep runs (folders, sweep.csv,
//! sweep.json, plots, exit code), resume, an invalid point beside valid ones, an unknown key,
//! `--point` + `--collect`, and reproducible Monte Carlo plans.

mod support;

use std::path::{Path, PathBuf};
use support::*;

/// A 20 s lockstep scenario of the default sail without calibration, whose assertions hold.
const SCENARIO: &str = r#"
name = "sweep-test"
sail = {}
duration-s = 20
control-hz = 10
[controller]
law = "spin-rate"
[calibration]
enabled = false
[record]
state-every = 10
[[event]]
at-s = 10
kind = "setpoint"
spin-rate-rad-s = 0.00405
[[assert]]
metric = "timing.deadline_misses"
max = 0
[[assert]]
metric = "commands.rejected"
max = 0
"#;

const GRID: [&str; 4] = [
    "--set",
    "controller.spin-rate-rad-s=0.004,0.0041",
    "--set",
    "actuation-delay-ticks=0,1",
];

fn scenario(dir: &Path) -> PathBuf {
    write(dir, "sweep-test.toml", SCENARIO)
}

fn sweep(args: &[&str]) -> std::process::Output {
    let out = bench_cmd().arg("sweep").args(args).output().unwrap();
    println!("{}", String::from_utf8_lossy(&out.stdout));
    eprintln!("{}", String::from_utf8_lossy(&out.stderr));
    out
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// sweep.csv without the wall-time column (the only one that differs between two sweeps of
/// the same lockstep points).
fn csv_without_wall(dir: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(dir.join("sweep.csv"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            f.remove(2);
            f
        })
        .collect()
}

#[test]
fn a_two_by_two_grid_runs_every_point_and_resumes() {
    ensure_process_binaries();
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario(tmp.path());
    let out = tmp.path().join("sw");
    let mut args = vec![s.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend(GRID);
    args.extend(["--metric", "stability.spin_rate_rad_s", "--jobs", "2"]);
    let first = sweep(&args);
    assert_eq!(first.status.code(), Some(0));
    for k in 0..4 {
        let dir = out.join(format!("point-{k:04}"));
        assert_eq!(report(&dir)["run"]["verdict"], "pass", "point {k}");
        assert!(dir.join("scenario.toml").is_file());
        assert!(dir.join("run.mcap").is_file());
    }
    // The point's scenario holds its values (the first key varies slowest).
    let p2 = std::fs::read_to_string(out.join("point-0002/scenario.toml")).unwrap();
    assert!(p2.contains("spin-rate-rad-s = 0.0041"), "{p2}");
    assert!(p2.contains("actuation-delay-ticks = 0"), "{p2}");
    assert_eq!(
        report(&out.join("point-0003"))["scenario"]["actuation_delay_ticks"],
        1
    );
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        "point,status,wall_s,controller.spin-rate-rad-s,actuation-delay-ticks,\
         assert[0].timing.deadline_misses,assert[1].commands.rejected,\
         stability.spin_rate_rad_s,error"
    );
    assert_eq!(lines.len(), 5);
    assert!(lines[4].starts_with("3,PASS,"), "{}", lines[4]);
    assert!(lines[4].contains(",0.0041,1,0,0,0.004"), "{}", lines[4]);
    let j = json(&out.join("sweep.json"));
    assert_eq!(j["summary"]["pass"], 4);
    assert_eq!(j["points"][1]["values"]["actuation-delay-ticks"], 1);
    assert_eq!(
        j["points"][1]["values"]["controller.spin-rate-rad-s"],
        0.004
    );
    assert_eq!(j["points"][1]["folder"], "point-0001");
    assert_eq!(j["points"][1]["assertions"][0]["passed"], true);
    let spin = j["points"][2]["metrics"]["stability.spin_rate_rad_s"]
        .as_f64()
        .unwrap();
    assert!(spin > 0.0039 && spin < 0.0042, "{spin}");
    assert!(
        out.join("plots/stability.spin_rate_rad_s-vs-actuation-delay-ticks.svg")
            .is_file()
    );
    assert!(
        out.join("plots/pass-fail-controller.spin-rate-rad-s-actuation-delay-ticks.svg")
            .is_file()
    );
    // Resume: the same arguments again run nothing and give the same table.
    let before = std::fs::metadata(out.join("point-0000/report.json"))
        .unwrap()
        .modified()
        .unwrap();
    let again = sweep(&args);
    assert_eq!(again.status.code(), Some(0));
    let stdout = String::from_utf8_lossy(&again.stdout);
    assert!(stdout.contains("(0 run now, 4 skipped)"), "{stdout}");
    let after = std::fs::metadata(out.join("point-0000/report.json"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after);
    assert_eq!(std::fs::read_to_string(out.join("sweep.csv")).unwrap(), csv);
    // --point K one at a time into another folder, then --collect: the same table.
    let out2 = tmp.path().join("sw2");
    for k in ["0", "1", "2", "3"] {
        let mut a = vec![s.to_str().unwrap(), "--out", out2.to_str().unwrap()];
        a.extend(GRID);
        a.extend(["--metric", "stability.spin_rate_rad_s", "--point", k]);
        assert_eq!(sweep(&a).status.code(), Some(0), "point {k}");
    }
    assert!(!out2.join("sweep.csv").exists());
    let collected = sweep(&["--collect", out2.to_str().unwrap()]);
    assert_eq!(collected.status.code(), Some(0));
    assert_eq!(csv_without_wall(&out2), csv_without_wall(&out));
}

#[test]
fn an_invalid_point_is_reported_and_the_others_run() {
    ensure_process_binaries();
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario(tmp.path());
    let out = tmp.path().join("sw");
    // 30 Hz does not divide the plant rate of 100 Hz.
    let r = sweep(&[
        s.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "control-hz=30,10",
    ]);
    assert_eq!(r.status.code(), Some(1));
    let j = json(&out.join("sweep.json"));
    assert_eq!(j["points"][0]["status"], "invalid");
    let err = j["points"][0]["error"].as_str().unwrap();
    assert!(err.contains("control-hz"), "{err}");
    assert_eq!(j["points"][1]["status"], "pass");
    assert!(!out.join("point-0000/report.json").exists());
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().starts_with("0,INVALID,"),
        "{csv}"
    );
    // --collect of a folder with a missing point says so and fails.
    std::fs::remove_dir_all(out.join("point-0001")).unwrap();
    let c = sweep(&["--collect", out.to_str().unwrap()]);
    assert_eq!(c.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&c.stdout).contains("MISSING"));
}

#[test]
fn an_unknown_key_is_a_bad_argument_naming_the_key() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario(tmp.path());
    let out = tmp.path().join("sw");
    for (key, says) in [
        ("controller.spin-rat=1", "`law`, `law-config`"),
        ("plant.cpuu=1", "`fifo-priority`, `cpu`"),
        ("sail.mesh.main-tetherz=4", "`main-tethers`"),
        ("event[3].at-s=1", "`event` has 1 entries"),
    ] {
        let r = sweep(&[
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--set",
            key,
        ]);
        assert_eq!(r.status.code(), Some(2), "{key}");
        let err = String::from_utf8_lossy(&r.stderr);
        let name = key.split('=').next().unwrap();
        assert!(err.contains(name), "{key}: {err}");
        assert!(err.contains(says), "{key}: {err}");
    }
    assert!(!out.join("point-0000").exists());
}

#[test]
fn a_monte_carlo_plan_is_reproducible_from_its_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario(tmp.path());
    let plan = |dir: &str, seed: &str| {
        let out = tmp.path().join(dir);
        let r = sweep(&[
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--samples",
            "6",
            "--seed",
            seed,
            "--set",
            "controller.spin-rate-rad-s=uniform:0.0039:0.0041",
            "--set",
            "estimator.noise-std-m=normal:0.01:0.002",
            "--set",
            "estimator.method=choice:three-point,plane-fit",
            "--plan-only",
        ]);
        assert_eq!(r.status.code(), Some(0));
        json(&out.join("sweep-plan.json"))
    };
    let a = plan("a", "7");
    assert_eq!(a["points"].as_array().unwrap().len(), 6);
    assert_eq!(a["points"], plan("b", "7")["points"]);
    assert_ne!(a["points"], plan("c", "8")["points"]);
    for p in a["points"].as_array().unwrap() {
        let w = p["values"][0].as_f64().unwrap();
        assert!((0.0039..0.0041).contains(&w), "{w}");
    }
}

#[test]
fn an_array_job_runs_points_from_the_plan_directory_by_its_task_index() {
    ensure_process_binaries();
    let tmp = tempfile::tempdir().unwrap();
    let s = scenario(tmp.path());
    let out = tmp.path().join("sw");
    let o = out.to_str().unwrap();
    let mut plan = vec![s.to_str().unwrap(), "--out", o, "--plan-only"];
    plan.extend(GRID);
    assert_eq!(sweep(&plan).status.code(), Some(0));
    // Task 2 of a Slurm array, then index 0 of a Kubernetes Indexed Job: no --set needed.
    for (var, k) in [("SLURM_ARRAY_TASK_ID", "2"), ("JOB_COMPLETION_INDEX", "0")] {
        let run = bench_cmd()
            .args(["sweep", o, "--point"])
            .env_remove("SLURM_ARRAY_TASK_ID")
            .env_remove("JOB_COMPLETION_INDEX")
            .env(var, k)
            .output()
            .unwrap();
        assert_eq!(run.status.code(), Some(0), "{var}={k}\n{}", text(&run));
        assert!(String::from_utf8_lossy(&run.stdout).contains(&format!("point {k}: PASS")));
    }
    let collected = sweep(&["--collect", o]);
    assert_eq!(
        collected.status.code(),
        Some(1),
        "two points missing\n{}",
        text(&collected)
    );
    assert!(
        String::from_utf8_lossy(&collected.stdout).contains("missing points: 1, 3"),
        "{}",
        text(&collected)
    );
    // No index to be found, and a plan directory with --set: bad arguments.
    let no_index = bench_cmd()
        .args(["sweep", o, "--point"])
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("JOB_COMPLETION_INDEX")
        .output()
        .unwrap();
    assert_eq!(no_index.status.code(), Some(2), "{}", text(&no_index));
    assert!(String::from_utf8_lossy(&no_index.stderr).contains("SLURM_ARRAY_TASK_ID"));
    let with_set = sweep(&[o, "--set", "duration-s=5", "--point", "1"]);
    assert_eq!(with_set.status.code(), Some(2), "{}", text(&with_set));
    assert!(String::from_utf8_lossy(&with_set.stderr).contains("is a plan directory"));
}
