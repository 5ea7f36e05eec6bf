//! `esail-plant simulate`: the files it writes and its refusal of bad input.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_esail-plant");

fn sail(name: &str) -> String {
    format!("{}/../configs/sails/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// Runs `simulate` on a shipped sail for 20 s with a row every 5 s; the output folder and its
/// `timeseries.csv`.
fn simulate_20_s(sail_file: &str) -> (tempfile::TempDir, String) {
    let out = tempfile::tempdir().unwrap();
    let status = Command::new(BIN)
        .args([
            "simulate",
            "--config",
            &sail(sail_file),
            "--duration-s",
            "20",
            "--every-s",
            "5",
        ])
        .arg("--out")
        .arg(out.path())
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let csv = std::fs::read_to_string(out.path().join("timeseries.csv")).unwrap();
    (out, csv)
}

#[test]
fn simulate_writes_the_timeseries_and_the_summary() {
    let (out, csv) = simulate_20_s("small.toml");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 5, "header and rows at 0, 5, 10, 15, 20 s");
    let header: Vec<&str> = lines[0].split(',').collect();
    for column in [
        "t_s",
        "orbit_radius_m",
        "sail_angle_deg",
        "clock_angle_deg",
        "spin_rate_rad_s",
        "coning_deg_1",
        "coning_deg_4",
        "adjacent_dev_max_deg",
        "coplanarity_max_m",
        "tension_main_root_n_4",
        "tension_aux_n_4",
        "slack_elements",
        "energy_internal_j",
        "angular_momentum_internal_nms",
        "thrust_n",
        "thrust_angle_deg",
    ] {
        assert!(header.contains(&column), "missing column {column}");
    }
    for line in &lines[1..] {
        assert_eq!(line.split(',').count(), header.len());
    }
    assert!(lines[5].starts_with("20,"), "{}", lines[5]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["steps"], 2000);
    assert_eq!(summary["config"]["mesh"]["main-tethers"], 4);
    assert!(summary["steps_per_s"].as_f64().unwrap() > 0.0);
    let tension = summary["final"]["tension_main_root_n"][0].as_f64().unwrap();
    assert!(tension > 0.0);
    assert!(
        summary["extremes"]["tension_main_root_n"][1]
            .as_f64()
            .unwrap()
            >= tension
    );
}

#[test]
fn simulate_refuses_a_bad_config_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[main-tether]\nlength-m = -5.0\n").unwrap();
    let out = Command::new(BIN)
        .args(["simulate", "--duration-s", "1", "--config"])
        .arg(&bad)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    // Bad input: exit 2 (the exit-code contract, esail_bus::exit).
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("main-tether.length-m") && err.contains("> 0"),
        "{err}"
    );
}

#[test]
fn a_bad_or_unsupported_simd_path_is_refused_naming_the_variable() {
    let dir = tempfile::tempdir().unwrap();
    let mut values = vec!["avx512"];
    if !esail_plant::SimdPath::Avx2Fma.is_supported() {
        values.push("avx2-fma");
    }
    for value in values {
        let out = Command::new(BIN)
            .args([
                "simulate",
                "--duration-s",
                "1",
                "--config",
                &sail("small.toml"),
            ])
            .arg("--out")
            .arg(dir.path().join("out"))
            .env("ESAIL_PLANT_SIMD", value)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(&format!("ESAIL_PLANT_SIMD={value}"))
                || err.contains(&format!("ESAIL_PLANT_SIMD=\"{value}\"")),
            "{err}"
        );
        assert!(!dir.path().join("out").exists(), "{value}: nothing written");
    }
    let out = Command::new(BIN).arg("--help").output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("ESAIL_PLANT_SIMD=auto|portable"));
}

#[test]
fn simulate_refuses_a_bad_duration() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(BIN)
        .args([
            "simulate",
            "--config",
            &sail("small.toml"),
            "--duration-s",
            "-3",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--duration-s"));
}

#[test]
fn simulate_runs_the_reduced_model_with_the_same_columns() {
    let (out, csv) = simulate_20_s("reduced.toml");
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 5, "header and rows at 0, 5, 10, 15, 20 s");
    let npfem = std::fs::read_to_string(sail("default.toml")).unwrap();
    let n_main = esail_plant::SailConfig::from_toml_str(&npfem, "default.toml")
        .unwrap()
        .mesh
        .main_tethers;
    let header: Vec<&str> = lines[0].split(',').collect();
    for column in [
        "t_s".to_string(),
        "sail_angle_deg".into(),
        "clock_angle_deg".into(),
        "spin_rate_rad_s".into(),
        format!("coning_deg_{n_main}"),
        format!("tension_main_root_n_{n_main}"),
        "energy_internal_j".into(),
        "thrust_n".into(),
    ] {
        assert!(header.contains(&column.as_str()), "missing column {column}");
    }
    // The rigid disc has no rigid hub of its own: no hub columns.
    assert!(!header.iter().any(|c| c.starts_with("hub_")), "{header:?}");
    let column = |name: &str| header.iter().position(|c| *c == name).unwrap();
    for line in &lines[1..] {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), header.len());
        // The disc keeps its spin axis (no input): α = 30° and δ = 90° but for the orbital
        // frame's turn (2e-7 rad/s, 2e-4° in 20 s), Ω = 0.004 rad/s.
        let value = |name: &str| fields[column(name)].parse::<f64>().unwrap();
        assert!((value("sail_angle_deg") - 30.0).abs() < 1e-3, "{line}");
        assert!((value("clock_angle_deg") - 90.0).abs() < 1e-3, "{line}");
        assert!((value("spin_rate_rad_s") - 0.004).abs() < 1e-9, "{line}");
        assert_eq!(value(&format!("tension_main_root_n_{n_main}")), 0.0);
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["steps"], 200);
    assert_eq!(summary["nodes"], n_main + 1);
    assert!(summary["equilibrium"].is_null());
    assert_eq!(summary["recenterings"], 0);
}
