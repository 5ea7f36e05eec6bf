//! Bad configs and bad guidance files: every error names the file (or line) and the key.

use esail_trajectory::config::{DesignConfig, SailSource};
use esail_trajectory::guidance::{Guidance, GuidanceError};

const GOOD: &str = r#"
[transfer]
departure-radius-au = 1.0
arrival-radius-au = 1.524
max-sail-angle-deg = 70.0
[sail]
characteristic-acceleration-mm-s2 = 1.0
"#;

fn error(text: &str) -> String {
    DesignConfig::parse("cfg/bad.toml", text)
        .unwrap_err()
        .to_string()
}

#[test]
fn a_good_config_gets_the_defaults() {
    let c = DesignConfig::parse("cfg/em.toml", GOOD).unwrap();
    assert_eq!(c.name, "em");
    assert_eq!(c.sail, SailSource::Given);
    assert_eq!(c.thrust.characteristic_acceleration_m_s2, 1e-3);
    assert_eq!(c.shooting.steps, 2000);
    assert_eq!(c.shooting.tolerance, 1e-10);
    assert_eq!(c.starts, 8);
    let p = c.problem();
    assert!((p.acceleration - 1e-3 / 5.930e-3).abs() < 1e-3);
}

#[test]
fn bad_values_name_file_and_key() {
    let cases = [
        (
            "arrival-radius-au = 1.524",
            "arrival-radius-au = 0.9",
            "transfer.arrival-radius-au",
        ),
        (
            "arrival-radius-au = 1.524",
            "arrival-radius-au = -1.0",
            "transfer.arrival-radius-au",
        ),
        (
            "departure-radius-au = 1.0",
            "departure-radius-au = nan",
            "transfer.departure-radius-au",
        ),
        (
            "max-sail-angle-deg = 70.0",
            "max-sail-angle-deg = 90.0",
            "transfer.max-sail-angle-deg",
        ),
        (
            "max-sail-angle-deg = 70.0",
            "max-sail-angle-deg = 0.0",
            "transfer.max-sail-angle-deg",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "characteristic-acceleration-mm-s2 = 0.0",
            "sail.characteristic-acceleration-mm-s2",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "characteristic-acceleration-mm-s2 = 1.0\nhub-kg = 5.0",
            "sail.hub-kg",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "main-tethers = 2",
            "sail.main-tethers",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "voltage-v = 500.0",
            "sail.voltage-v",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "tether-length-m = -3.0",
            "sail.tether-length-m",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "aux-tethers = false\naux-tether-density-kg-m = 1e-4",
            "sail.aux-tether-density-kg-m",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "characteristic-acceleration-mm-s2 = 1.0\n[solver]\nsteps = 10",
            "solver.steps",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "characteristic-acceleration-mm-s2 = 1.0\n[solver]\ntolerance = 0.5",
            "solver.tolerance",
        ),
        (
            "characteristic-acceleration-mm-s2 = 1.0",
            "characteristic-acceleration-mm-s2 = 1.0\n[solver]\nmax-transfer-days = 0",
            "solver.max-transfer-days",
        ),
    ];
    for (from, to, key) in cases {
        let e = error(&GOOD.replace(from, to));
        assert!(e.starts_with("cfg/bad.toml: "), "{e}");
        assert!(e.contains(key), "{key}: {e}");
    }
}

#[test]
fn unknown_and_missing_keys_and_bad_toml_are_refused() {
    let e = error(&GOOD.replace("max-sail-angle-deg", "max-sail-angle"));
    assert!(
        e.contains("max-sail-angle") && e.starts_with("cfg/bad.toml"),
        "{e}"
    );
    let e = error(&GOOD.replace("characteristic-acceleration-mm-s2 = 1.0", "volts = 3"));
    assert!(e.contains("volts"), "{e}");
    let e = error(&GOOD.replace("[sail]", "[sails]"));
    assert!(e.contains("sail"), "{e}");
    let e = error("[transfer");
    assert!(e.starts_with("cfg/bad.toml: "), "{e}");
    let e = error(&GOOD.replace("1.524", "\"far\""));
    assert!(e.contains("arrival-radius-au"), "{e}");
}

#[test]
fn the_sail_parameters_default_to_table_4_1() {
    let text = GOOD.replace(
        "characteristic-acceleration-mm-s2 = 1.0",
        "main-tethers = 40\nhub-kg = 100.0\nvoltage-v = 21000.0",
    );
    let c = DesignConfig::parse("x.toml", &text).unwrap();
    let SailSource::Parameters(p) = &c.sail else {
        panic!("expected parameters")
    };
    assert_eq!(p.tether_length_m, 1e4);
    assert_eq!(p.aux_tether_density_kg_m, Some(2.705e-4));
    assert!((c.thrust.characteristic_acceleration_m_s2 - 1.043e-3).abs() < 1e-6);
}

#[test]
fn bad_guidance_files_name_the_line() {
    let header = esail_trajectory::design::CSV_HEADER;
    let row = |t: f64, alpha: f64, delta: f64, tau: &str| {
        format!("{t},0,1.5e11,0,0,0,29784,0,1,{alpha},{delta},{tau}")
    };
    assert_eq!(Guidance::from_csv("t,x\n1,2"), Err(GuidanceError::Header));
    assert_eq!(
        Guidance::from_csv(&format!("{header}\n{}", row(0.0, 10.0, 90.0, "1"))),
        Err(GuidanceError::TooShort)
    );
    let bad = [
        (row(-5.0, 10.0, 90.0, "1"), "goes back"),
        (row(10.0, 95.0, 90.0, "1"), "alpha_deg"),
        (row(10.0, 10.0, 45.0, "1"), "delta_deg"),
        (row(10.0, 10.0, 90.0, "0.5"), "tau"),
        (row(10.0, 10.0, 90.0, "x"), "field 12"),
        ("1,2,3".to_string(), "3 fields"),
    ];
    for (line, what) in bad {
        let text = format!("{header}\n{}\n{line}\n", row(0.0, 10.0, 90.0, "1"));
        let e = Guidance::from_csv(&text).unwrap_err().to_string();
        assert!(e.starts_with("line 3: ") && e.contains(what), "{e}");
    }
}

#[test]
fn guidance_interpolates_alpha_and_switches_tau() {
    let header = esail_trajectory::design::CSV_HEADER;
    let row = |t: f64, alpha: f64, delta: f64, tau: u8| {
        format!("{t},0,1.5e11,0,0,0,29784,0,1,{alpha},{delta},{tau}")
    };
    // α = t/10 deg (prograde) on a thrust arc to t = 50, then a coast arc.
    let mut text = String::from(header);
    for k in 0..=5 {
        text += &format!("\n{}", row(k as f64 * 10.0, k as f64, 90.0, 1));
    }
    text += &format!("\n{}", row(50.0, 5.0, 90.0, 0));
    text += &format!("\n{}", row(60.0, 2.0, -90.0, 0));
    let g = Guidance::from_csv(&text).unwrap();
    assert_eq!(g.arcs(), vec![(0.0, 50.0, true), (50.0, 60.0, false)]);
    let c = g.command(25.0);
    assert!(c.on && (c.signed_alpha_rad.to_degrees() - 2.5).abs() < 1e-12);
    let c = g.command(55.0);
    assert!(!c.on && (c.signed_alpha_rad.to_degrees() - 1.5).abs() < 1e-12);
    assert!(!g.command(50.0).on && g.command_on_arc(0, 50.0).on);
}

#[test]
fn the_designed_state_is_interpolated_to_below_a_metre() {
    use esail_geometry::constants::{AU_M, MU_SUN_M3_S2};
    // The circle of 1 au sampled as the shipped tables are (2000 rows over ~517 days:
    // 22 300 s apart), with a switch row repeated in the middle.
    let header = esail_trajectory::design::CSV_HEADER;
    let w = (MU_SUN_M3_S2 / AU_M.powi(3)).sqrt();
    let v = AU_M * w;
    let row = |t: f64, tau: u8| {
        let (s, c) = (w * t).sin_cos();
        format!(
            "{t},{},{},{},0,{},{},0,1,30,90,{tau}",
            t / 86400.0,
            AU_M * c,
            AU_M * s,
            -v * s,
            v * c
        )
    };
    let step = 22_300.0;
    let mut text = String::from(header);
    for k in 0..=200 {
        text += &format!("\n{}", row(k as f64 * step, 1));
        if k == 100 {
            text += &format!("\n{}", row(k as f64 * step, 0));
        }
    }
    let g = Guidance::from_csv(&text).unwrap();
    let mut worst: (f64, f64) = (0.0, 0.0);
    for j in 0..1990 {
        let t = j as f64 * 0.1 * step + 0.37 * step;
        let (p, vel) = g.state_at(t);
        let (s, c) = (w * t).sin_cos();
        let exact_p = glam::DVec3::new(c, s, 0.0) * AU_M;
        let exact_v = glam::DVec3::new(-s, c, 0.0) * v;
        assert!((p - exact_p).length() < 1.0, "t {t}: {p} against {exact_p}");
        worst.0 = worst.0.max((p - exact_p).length());
        worst.1 = worst.1.max((vel - exact_v).length());
    }
    assert!(worst.0 < 1.0, "position error {} m", worst.0);
    assert!(worst.1 < 1e-4, "velocity error {} m/s", worst.1);
    // At a sample: the sample itself; beyond the end: the last one.
    let (p, _) = g.state_at(50.0 * step);
    assert!((p.x - AU_M * (w * 50.0 * step).cos()).abs() < 1e-3);
    assert_eq!(g.state_at(1e12).0, g.state_at(200.0 * step).0);
}
