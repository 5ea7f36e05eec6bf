//! `esail-plant simulate` with `model = "rigid-hub"`: the hub's columns in timeseries.csv.

use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_esail-plant");

#[test]
fn simulate_writes_the_hub_columns_for_the_rigid_hub_only() {
    let sails = format!("{}/../configs/sails", env!("CARGO_MANIFEST_DIR"));
    for (sail, hub_columns) in [("rigid-hub-tethers-10m.toml", true), ("small.toml", false)] {
        let out = tempfile::tempdir().unwrap();
        let run = Command::new(BIN)
            .args([
                "simulate",
                "--duration-s",
                "10",
                "--every-s",
                "5",
                "--config",
            ])
            .arg(format!("{sails}/{sail}"))
            .arg("--out")
            .arg(out.path())
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let csv = std::fs::read_to_string(out.path().join("timeseries.csv")).unwrap();
        let lines: Vec<&str> = csv.lines().collect();
        let header: Vec<&str> = lines[0].split(',').collect();
        for column in [
            "hub_rate_z_rad_s",
            "nutation_deg",
            "libration_deg_1",
            "tether_torque_nm",
            "centre_of_mass_z_m",
            "centre_of_thrust_x_m",
        ] {
            assert_eq!(header.contains(&column), hub_columns, "{sail}: {column}");
        }
        for line in &lines[1..] {
            assert_eq!(line.split(',').count(), header.len(), "{sail}: {line}");
        }
        if hub_columns {
            let z = header
                .iter()
                .position(|c| *c == "hub_rate_z_rad_s")
                .unwrap();
            let last: Vec<&str> = lines.last().unwrap().split(',').collect();
            let rate: f64 = last[z].parse().unwrap();
            assert!((rate - 0.004).abs() < 1e-9, "hub spin {rate} rad/s");
        }
    }
}
