//! Bad sail configs are refused with an error naming the file, the key and what was expected
//! (one test per kind of mistake); the shipped configs load.

use esail_plant::SailConfig;
use esail_plant::config::{ConfigError, WindProfileKind};
use std::path::Path;

fn configs_dir() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/sails")
}

/// Parse `text` as `bad.toml` and return the error message (panics if it parses).
fn refused(text: &str) -> (ConfigError, String) {
    let err = SailConfig::from_toml_str(text, "bad.toml").expect_err("the config must be refused");
    let msg = err.to_string();
    assert!(
        msg.contains("bad.toml"),
        "message does not name the file: {msg}"
    );
    (err, msg)
}

fn assert_mentions(msg: &str, parts: &[&str]) {
    for p in parts {
        assert!(msg.contains(p), "message {msg:?} does not mention {p:?}");
    }
}

#[test]
fn default_toml_holds_exactly_the_built_in_defaults() {
    let cfg = SailConfig::from_toml_file(configs_dir().join("default.toml")).unwrap();
    assert_eq!(cfg, SailConfig::default());
    assert!((cfg.aux_length_m() - 5176.381).abs() < 1e-3);
}

#[test]
fn shipped_variants_load() {
    let no_aux = SailConfig::from_toml_file(configs_dir().join("no-aux.toml")).unwrap();
    assert!(!no_aux.mesh.aux_tethers);
    let small = SailConfig::from_toml_file(configs_dir().join("small.toml")).unwrap();
    assert_eq!(small.mesh.main_tethers, 4);
    assert_eq!(small.mesh.elements_per_main_tether, 2);
}

#[test]
fn unknown_top_level_table_is_refused() {
    let (err, msg) = refused("[meshh]\nmain-tethers = 12\n");
    assert!(
        matches!(err, ConfigError::Syntax { line: 1, .. }),
        "{err:?}"
    );
    assert_mentions(&msg, &["meshh", "line 1"]);
}

#[test]
fn unknown_key_is_refused_with_its_table() {
    let (_, msg) = refused("[mesh]\nmain-tethers = 12\nmain-tether-count = 3\n");
    assert_mentions(
        &msg,
        &[
            "line 3",
            "mesh.main-tether-count",
            "unknown field",
            "main-tethers",
        ],
    );
}

#[test]
fn wrong_type_is_refused() {
    let (_, msg) = refused("[main-tether]\nlength-m = \"ten km\"\n");
    assert_mentions(&msg, &["main-tether.length-m", "line 2", "expected"]);
}

#[test]
fn negative_length_is_refused() {
    let (err, msg) = refused("[main-tether]\nlength-m = -10000.0\n");
    assert!(matches!(
        err,
        ConfigError::Invalid {
            key: "main-tether.length-m",
            ..
        }
    ));
    assert_mentions(&msg, &["main-tether.length-m", "-10000", "> 0"]);
}

#[test]
fn fewer_than_three_tethers_is_refused() {
    let (_, msg) = refused("[mesh]\nmain-tethers = 2\n");
    assert_mentions(&msg, &["mesh.main-tethers", "= 2", "3..=48"]);
}

#[test]
fn more_tethers_than_a_payload_carries_is_refused() {
    let (_, msg) = refused("[mesh]\nmain-tethers = 49\n");
    assert_mentions(&msg, &["mesh.main-tethers", "3..=48"]);
}

#[test]
fn zero_elements_are_refused() {
    let (_, msg) = refused("[mesh]\nelements-per-aux-tether = 0\n");
    assert_mentions(&msg, &["mesh.elements-per-aux-tether", "1..=20"]);
}

#[test]
fn unknown_enum_value_is_refused() {
    let (_, msg) = refused("[initial]\nshape = \"relaxed\"\n");
    assert_mentions(&msg, &["initial.shape", "equilibrium", "nominal"]);
}

#[test]
fn unknown_pic_coefficient_is_refused() {
    let (_, msg) = refused("[propulsion]\npic-k = \"K4\"\n");
    assert_mentions(&msg, &["propulsion.pic-k", "K1", "positive number"]);
    let (_, msg) = refused("[propulsion]\npic-k = -2.0\n");
    assert_mentions(&msg, &["propulsion.pic-k", "> 0"]);
}

#[test]
fn any_pic_coefficient_is_accepted() {
    let cfg = SailConfig::from_toml_str("[propulsion]\npic-k = 7.5\n", "ok.toml").unwrap();
    assert_eq!(cfg.propulsion.pic_k.value(), 7.5);
    let cfg = SailConfig::from_toml_str("[propulsion]\npic-k = \"K3\"\n", "ok.toml").unwrap();
    assert_eq!(cfg.propulsion.pic_k.value(), 56.36);
}

#[test]
fn voltage_outside_the_actuator_limits_is_refused() {
    let (_, msg) = refused("[propulsion]\nvoltage-v = 50000.0\n");
    assert_mentions(
        &msg,
        &[
            "propulsion.voltage-v",
            "50000",
            "actuators.max-voltage-v = 40000",
        ],
    );
}

#[test]
fn non_finite_value_is_refused() {
    let (_, msg) = refused("[integrator]\ndt-s = nan\n");
    assert_mentions(&msg, &["integrator.dt-s", "NaN"]);
    let (_, msg) = refused("[masses]\nhub-kg = inf\n");
    assert_mentions(&msg, &["masses.hub-kg", "finite"]);
}

#[test]
fn out_of_range_angle_is_refused() {
    let (_, msg) = refused("[initial]\nconing-deg = 45.0\n");
    assert_mentions(&msg, &["initial.coning-deg", "[-10, 10]"]);
}

#[test]
fn malformed_toml_is_refused_with_its_line() {
    let (err, msg) = refused("[mesh]\nmain-tethers = = 3\n");
    assert!(
        matches!(err, ConfigError::Syntax { line: 2, .. }),
        "{err:?}"
    );
    assert_mentions(&msg, &["line 2", "mesh.main-tethers"]);
}

#[test]
fn steps_profile_without_steps_is_refused() {
    let (_, msg) = refused("[solar-wind]\nprofile = \"steps\"\n");
    assert_mentions(&msg, &["solar-wind.steps", "at least one step"]);
}

#[test]
fn steps_out_of_order_are_refused() {
    let text = "[solar-wind]\nprofile = \"steps\"\nsteps = [ { from-s = 10.0, speed-m-s = 4e5 }, { from-s = 5.0, speed-m-s = 8e5 } ]\n";
    let (_, msg) = refused(text);
    assert_mentions(&msg, &["solar-wind.steps", "increasing"]);
}

#[test]
fn key_of_another_profile_is_refused() {
    let (_, msg) = refused("[solar-wind]\nprofile = \"constant\"\ncsv-file = \"wind.csv\"\n");
    assert_mentions(&msg, &["solar-wind.csv-file", "only with profile"]);
}

#[test]
fn missing_file_is_refused() {
    let err = SailConfig::from_toml_file("/nonexistent/sail.toml").unwrap_err();
    assert!(matches!(err, ConfigError::Read { .. }));
    assert_mentions(&err.to_string(), &["/nonexistent/sail.toml", "cannot read"]);
}

#[test]
fn csv_wind_is_read_relative_to_the_config_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("wind.csv"),
        "t_s,speed_m_s\n0,400000\n100,800000\n",
    )
    .unwrap();
    let sail = dir.path().join("sail.toml");
    std::fs::write(
        &sail,
        "[solar-wind]\nprofile = \"csv\"\ncsv-file = \"wind.csv\"\n",
    )
    .unwrap();
    let cfg = SailConfig::from_toml_file(&sail).unwrap();
    assert_eq!(cfg.solar_wind.profile, WindProfileKind::Csv);
    assert_eq!(cfg.solar_wind.csv_samples.len(), 2);
    let wind = esail_plant::wind::SolarWind::from_config(&cfg.solar_wind);
    assert!((wind.speed_m_s(50.0) - 600e3).abs() < 1e-6);
}

#[test]
fn malformed_csv_wind_is_refused_with_its_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("wind.csv"),
        "t_s,speed_m_s\n0,400000\n10,fast\n",
    )
    .unwrap();
    let sail = dir.path().join("sail.toml");
    std::fs::write(
        &sail,
        "[solar-wind]\nprofile = \"csv\"\ncsv-file = \"wind.csv\"\n",
    )
    .unwrap();
    let msg = SailConfig::from_toml_file(&sail).unwrap_err().to_string();
    assert_mentions(
        &msg,
        &["sail.toml", "solar-wind.csv-file", "line 3", "two numbers"],
    );
    std::fs::write(
        dir.path().join("wind.csv"),
        "t_s,speed_m_s\n10,400000\n5,400000\n",
    )
    .unwrap();
    let msg = SailConfig::from_toml_file(&sail).unwrap_err().to_string();
    assert_mentions(&msg, &["line 3", "increasing times"]);
}

#[test]
fn plant_refuses_an_invalid_config_built_in_code() {
    let mut cfg = SailConfig::default();
    cfg.mesh.main_tethers = 1;
    let err = esail_plant::Plant::new(&cfg).unwrap_err();
    assert!(err.to_string().contains("mesh.main-tethers"), "{err}");
}
