//! The generalized rigid-flexible model (physics.md section 4): steady spin, conservation,
//! agreement with the lumped hub, attachment types under propulsion, config errors.

use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;

/// A rigid-hub config from TOML lines added to `model = "rigid-hub"`.
fn rigid(extra: &str) -> SailConfig {
    let text = format!("model = \"rigid-hub\"\n{extra}");
    SailConfig::from_toml_str(&text, "rigid-hub-test.toml").unwrap()
}

fn transverse(w: DVec3) -> f64 {
    w.truncate().length()
}

#[test]
fn type_ii_without_propulsion_stays_in_steady_spin() {
    let cfg = rigid("[propulsion]\nmodel = \"none\"\n");
    let mut plant = Plant::new(&cfg).unwrap();
    let report = plant.equilibrium_report().unwrap();
    assert!(report.residual_n < 1e-10, "{report:?}");
    let input = ActuatorInput::safe(&cfg);
    let start = plant.diagnostics();
    let (mut max_transverse, mut max_nutation, mut max_libration) = (0.0f64, 0.0f64, 0.0f64);
    let mut max_spin_error = 0.0f64;
    for _ in 0..6 {
        for _ in 0..5000 {
            plant.step(&input).unwrap();
        }
        let hub = plant.hub_diagnostics().unwrap();
        max_transverse = max_transverse.max(transverse(hub.angular_velocity_hub_rad_s));
        max_spin_error = max_spin_error.max((hub.angular_velocity_hub_rad_s.z - 0.004).abs());
        max_nutation = max_nutation.max(hub.nutation_deg);
        let lib = hub
            .libration_deg
            .iter()
            .map(|a| a.abs())
            .fold(0.0, f64::max);
        max_libration = max_libration.max(lib);
    }
    // Round-off level: the relative equilibrium is exact for the discrete model.
    assert!(
        max_transverse < 1e-9,
        "transverse hub rate {max_transverse:e} rad/s"
    );
    assert!(
        max_spin_error < 1e-8,
        "hub spin error {max_spin_error:e} rad/s"
    );
    assert!(max_nutation < 1e-6, "nutation {max_nutation:e} deg");
    assert!(max_libration < 1e-5, "libration {max_libration:e} deg");
    let end = plant.diagnostics();
    for (a, b) in start
        .tension_main_root_n
        .iter()
        .zip(&end.tension_main_root_n)
    {
        // The Sun's tidal field (~ω_orb² L m_re ≈ 6e-10 N) is the only disturbance.
        assert!((a - b).abs() < 1e-8 * a, "root tension {a} → {b} N");
    }
    // Roots at R_s = 1 m: tensions of the lumped equilibrium (physics.md §2: 0.366 N) are
    // raised only by the 1e-4 longer radius.
    assert!((start.tension_main_root_n[0] - 0.366).abs() < 0.002);
}

#[test]
fn total_angular_momentum_and_energy_are_conserved_without_external_torque() {
    // A short sail started off equilibrium (unstretched, coned, roots on an end face), so
    // the hub wobbles and exchanges angular momentum with the tethers.
    let cfg = rigid(
        "[hub]\nattachment = \"I\"\n[mesh]\nmain-tethers = 6\nelements-per-main-tether = 1\n\
         elements-per-aux-tether = 1\n[main-tether]\nlength-m = 100\n[propulsion]\n\
         model = \"none\"\n[initial]\nshape = \"nominal\"\nconing-deg = 3\n",
    );
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let start = plant.hub_diagnostics().unwrap();
    let hub_start = plant.hub_body().unwrap().inertia_kg_m2 * start.angular_velocity_hub_rad_s;
    let (mut max_h_drift, mut max_e_drift, mut max_hub_change) = (0.0f64, 0.0f64, 0.0f64);
    for _ in 0..30 {
        for _ in 0..1000 {
            plant.step(&input).unwrap();
        }
        let d = plant.hub_diagnostics().unwrap();
        let h0 = start.angular_momentum_total_nms;
        max_h_drift = max_h_drift.max((d.angular_momentum_total_nms - h0).length() / h0.length());
        max_e_drift = max_e_drift
            .max((d.energy_internal_j - start.energy_internal_j).abs() / start.energy_internal_j);
        let hub_h = plant.hub_body().unwrap().inertia_kg_m2 * d.angular_velocity_hub_rad_s;
        max_hub_change = max_hub_change.max((hub_h - hub_start).length() / h0.length());
    }
    // The hub's own share changes by far more than the tolerance: leaving it out fails.
    assert!(
        max_hub_change > 1e-6,
        "hub share changed by {max_hub_change:e}"
    );
    assert!(max_h_drift < 1e-9, "angular momentum drift {max_h_drift:e}");
    assert!(max_e_drift < 1e-8, "energy drift {max_e_drift:e}");
}

/// Largest distance between the remote units of two plants, m.
fn remote_unit_gap_m(a: &Plant, b: &Plant) -> f64 {
    let (mut ra, mut rb) = (vec![DVec3::ZERO; a.n_main()], vec![DVec3::ZERO; b.n_main()]);
    a.remote_units_rel_hub_m(&mut ra);
    b.remote_units_rel_hub_m(&mut rb);
    ra.iter()
        .zip(&rb)
        .map(|(x, y)| (*x - *y).length())
        .fold(0.0, f64::max)
}

#[test]
fn a_very_short_attachment_agrees_with_the_lumped_hub() {
    let sail = "[initial]\nsail-angle-deg = 30\nclock-angle-deg = 90\n";
    let lumped_cfg = SailConfig::from_toml_str(sail, "lumped.toml").unwrap();
    let mut lumped = Plant::new(&lumped_cfg).unwrap();
    let mut short = Plant::new(&rigid(&format!(
        "{sail}[hub]\nattachment-radius-m = 1e-3\n"
    )))
    .unwrap();
    let mut rim = Plant::new(&rigid(sail)).unwrap();
    let input = ActuatorInput::safe(&lumped_cfg);
    let (mut short_gap, mut rim_gap) = (0.0f64, 0.0f64);
    for _ in 0..4 {
        for _ in 0..5000 {
            lumped.step(&input).unwrap();
            short.step(&input).unwrap();
            rim.step(&input).unwrap();
        }
        short_gap = short_gap.max(remote_unit_gap_m(&lumped, &short));
        rim_gap = rim_gap.max(remote_unit_gap_m(&lumped, &rim));
    }
    println!(
        "remote units vs the lumped hub: R_s = 1 mm {short_gap:.3e} m, R_s = 1 m {rim_gap:.3e} m"
    );
    let (a, b) = (lumped.diagnostics(), short.diagnostics());
    // R_s = 1 mm moves the remote units by about 1 mm; the rim (1 m) by about 1 m.
    assert!(
        short_gap < 5e-3,
        "R_s = 1 mm: remote units {short_gap} m apart"
    );
    assert!(
        rim_gap > 0.5,
        "R_s = 1 m: remote units only {rim_gap} m apart"
    );
    assert!((a.spin_rate_rad_s - b.spin_rate_rad_s).abs() < 1e-9);
    assert!(a.spin_axis.angle_between(b.spin_axis) < 1e-9);
    for (ta, tb) in a.tension_main_root_n.iter().zip(&b.tension_main_root_n) {
        assert!((ta - tb).abs() < 1e-4 * ta, "root tension {ta} vs {tb} N");
    }
}

/// Largest transverse hub rate (rad/s) and nutation (deg) over 600 s at α = 30°, δ = 90°.
fn wobble(attachment: &str) -> (f64, f64) {
    let cfg = rigid(&format!(
        "[hub]\nattachment = \"{attachment}\"\n[initial]\nsail-angle-deg = 30\nclock-angle-deg = 90\n"
    ));
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let (mut rate, mut nutation) = (0.0f64, 0.0f64);
    for _ in 0..120 {
        for _ in 0..500 {
            plant.step(&input).unwrap();
        }
        let d = plant.hub_diagnostics().unwrap();
        rate = rate.max(transverse(d.angular_velocity_hub_rad_s));
        nutation = nutation.max(d.nutation_deg);
    }
    (rate, nutation)
}

#[test]
fn end_face_attachments_wobble_more_than_the_centre_plane_under_propulsion() {
    let (rate_ii, nut_ii) = wobble("II");
    println!("Type II: transverse hub rate {rate_ii:.3e} rad/s, nutation {nut_ii:.3e} deg");
    for t in ["I", "III"] {
        let (rate, nut) = wobble(t);
        println!("Type {t}: transverse hub rate {rate:.3e} rad/s, nutation {nut:.3e} deg");
        assert!(
            rate > 1.5 * rate_ii,
            "Type {t}: {rate:e} vs Type II {rate_ii:e} rad/s"
        );
        assert!(
            nut > 1.5 * nut_ii,
            "Type {t}: {nut:e} vs Type II {nut_ii:e} deg"
        );
    }
}

#[test]
fn the_hub_torque_acts_only_on_the_rigid_hub_and_is_clamped() {
    let cfg = rigid(
        "[mesh]\nmain-tethers = 4\nelements-per-main-tether = 2\nelements-per-aux-tether = 1\n\
         [propulsion]\nmodel = \"none\"\n",
    );
    let mut plant = Plant::new(&cfg).unwrap();
    assert!(plant.hub_torque_supported());
    let mut input = ActuatorInput::safe(&cfg);
    let axis = plant.hub_axis().unwrap();
    input.hub_torque_nm = axis * 1.0; // 100 × the 0.01 N·m limit
    let h0 = plant.hub_diagnostics().unwrap().angular_momentum_total_nms;
    for _ in 0..1000 {
        plant.step(&input).unwrap();
    }
    let d = plant.hub_diagnostics().unwrap();
    assert!((d.loads.applied_torque_nm.length() - 0.01).abs() < 1e-15);
    // 10 s of the clamped torque about the axis adds 0.1 N·m·s (gravity gradient ~1e-11).
    let added = (d.angular_momentum_total_nms - h0).dot(axis);
    assert!((added - 0.1).abs() < 1e-6, "added {added} N·m·s");
    let lumped_cfg = SailConfig::default();
    let lumped = Plant::new(&lumped_cfg).unwrap();
    assert!(!lumped.hub_torque_supported());
    assert!(lumped.hub_axis().is_none());
}

#[test]
fn bad_hub_keys_are_refused_with_the_key_named() {
    for (text, key) in [
        ("model = \"rigid\"\n", "model"),
        ("[hub]\nattachment = \"IV\"\n", "hub.attachment"),
        ("[hub]\nradius-m = -1\n", "hub.radius-m"),
        (
            "[hub]\nattachment-radius-m = 1.5\n",
            "hub.attachment-radius-m",
        ),
        ("[hub]\nmass-kg = 1000\n", "mass-kg"),
    ] {
        let err = SailConfig::from_toml_str(text, "bad-hub.toml").unwrap_err();
        let msg = err.to_string();
        assert!(
            msg.contains("bad-hub.toml") && msg.contains(key),
            "{text}: {msg}"
        );
    }
}

#[test]
fn shipped_rigid_hub_configs_load() {
    use esail_plant::config::{AttachmentType, PlantModel};
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/sails");
    for (file, attachment) in [
        ("rigid-hub.toml", AttachmentType::TypeII),
        ("rigid-hub-type-i.toml", AttachmentType::TypeI),
        ("rigid-hub-type-iii.toml", AttachmentType::TypeIII),
    ] {
        let cfg = SailConfig::from_toml_file(dir.join(file)).unwrap();
        assert_eq!(cfg.model, PlantModel::RigidHub, "{file}");
        assert_eq!(cfg.hub.attachment, attachment, "{file}");
        let mut expected = SailConfig {
            model: PlantModel::RigidHub,
            ..SailConfig::default()
        };
        expected.hub.attachment = attachment;
        assert_eq!(cfg, expected, "{file} holds the defaults but for the model");
    }
}

#[test]
fn shipped_spin_study_sails_build() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/sails");
    for (file, length_m) in [
        ("rigid-hub-tethers-10m.toml", 10.0),
        ("rigid-hub-tethers-100m.toml", 100.0),
        ("rigid-hub-tethers-1km.toml", 1000.0),
    ] {
        let cfg = SailConfig::from_toml_file(dir.join(file)).unwrap();
        assert_eq!(cfg.main_tether.length_m, length_m, "{file}");
        let mut plant = Plant::new(&cfg).unwrap();
        let input = ActuatorInput::safe(&cfg);
        for _ in 0..1000 {
            plant.step(&input).unwrap();
        }
        let hub = plant.hub_diagnostics().unwrap();
        assert!(
            hub.nutation_deg < 1e-6 && transverse(hub.angular_velocity_hub_rad_s) < 1e-9,
            "{file}"
        );
    }
}
