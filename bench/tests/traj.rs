//! `esail-bench traj design` end to end: the shipped a_c = 1.5 mm/s² config designs, passes
//! its open-loop check and writes the CSV, JSON and plots; a bad config exits 2 naming the
//! file and the key; `--help` says what it writes.

mod support;

use support::*;

#[test]
fn traj_design_writes_the_trajectory_json_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("em");
    let o = run_bench(&[
        "traj",
        "design",
        "configs/trajectories/earth-mars-ac-1.5.toml",
        "--out",
        out.to_str().unwrap(),
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("open-loop check (DOP853)") && stdout.contains("pass"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let guidance = esail_trajectory::guidance::Guidance::from_csv(&csv).unwrap();
    assert_eq!(guidance.arcs().len(), 3);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("trajectory.json")).unwrap())
            .unwrap();
    let days = json["transfer_time_days"].as_f64().unwrap();
    assert!((guidance.end_s() / 86400.0 - days).abs() < 1e-9);
    assert_eq!(json["open_loop_check"]["passed"], true);
    assert!(
        json["open_loop_check"]["velocity_error_m_s"]
            .as_f64()
            .unwrap()
            < 1.0
    );
    assert_eq!(
        json["samples"].as_array().unwrap().len(),
        csv.lines().count() - 1
    );
    let sample = &json["samples"][1];
    for key in [
        "t_s",
        "position_m",
        "velocity_m_s",
        "alpha_deg",
        "delta_deg",
        "tau",
    ] {
        assert!(!sample[key].is_null(), "{key}");
    }
    for plot in ["transfer", "sail_angle", "propulsion", "radius"] {
        let svg = std::fs::read_to_string(out.join("plots").join(format!("{plot}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<polyline"),
            "{plot}"
        );
    }
}

#[test]
fn traj_design_refuses_a_bad_config_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(repo().join("configs/trajectories/earth-mars-ac-1.0.toml"))
        .unwrap()
        .replace("max-sail-angle-deg = 70.0", "max-sail-angle-deg = 95.0");
    let bad = write(dir.path(), "bad.toml", &text);
    let o = run_bench(&[
        "traj",
        "design",
        bad.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.toml") && stderr.contains("transfer.max-sail-angle-deg"),
        "{stderr}"
    );
    let o = run_bench(&["traj", "design", "no/such.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no/such.toml"));
    assert!(!dir.path().join("trajectory.csv").exists());
}

#[test]
fn traj_design_help_says_what_it_writes() {
    let o = run_bench(&["traj", "design", "--help"]);
    let help = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    for word in [
        "trajectory.csv",
        "trajectory.json",
        "docs/trajectory.md",
        "Exit status",
        "--out",
    ] {
        assert!(help.contains(word), "{word}: {help}");
    }
}
