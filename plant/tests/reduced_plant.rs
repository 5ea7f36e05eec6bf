//! The reduced-order plant (physics.md §5, `esail_plant::reduced::ReducedPlant`): invariants,
//! the precession rate and the refused settings. The model's own algebra is tested in
//! esail-geometry (geometry/tests/reduced.rs). (Moved from controllers/tests/reduced.rs with
//! the plant.)

use esail_geometry::{ReducedModel, frames};
use esail_plant::reduced::{ReducedPlant, ReducedPlantConfig};
use glam::DVec3;

#[test]
fn torque_free_angular_momentum_is_fixed_in_inertial_space() {
    let mut plant = ReducedPlant::new(&ReducedPlantConfig {
        dt_s: 0.5,
        ..Default::default()
    })
    .unwrap();
    let h0 = plant.angular_momentum_s();
    let n0 = plant.spin_axis_s();
    // Advance one day with no input, sampling h.
    let mut worst: f64 = 0.0;
    for _ in 0..(86_400 * 2) {
        plant.step().unwrap();
        if (plant.time_s() as u64).is_multiple_of(600) {
            worst = worst.max((plant.angular_momentum_s() - h0).length() / h0.length());
        }
    }
    assert!(worst < 1e-9, "relative drift of h: {worst}");
    // The spin axis stays fixed in S while the Sun line turns: α falls by 0.9856°/day at δ = 90°.
    assert!((plant.spin_axis_s() - n0).length() < 1e-8);
    let (alpha, _) = plant.sail_clock();
    assert!(
        (alpha.to_degrees() - (30.0 - 0.9856)).abs() < 0.001,
        "{}",
        alpha.to_degrees()
    );
}

#[test]
fn a_small_nutation_keeps_h_fixed() {
    let cfg = ReducedPlantConfig {
        dt_s: 0.25,
        ..Default::default()
    };
    let mut plant = ReducedPlant::new(&cfg).unwrap();
    // Kick: a transverse torque for 10 s, then free.
    plant.set_external_torque_sp(DVec3::new(200.0, 0.0, 0.0));
    for _ in 0..40 {
        plant.step().unwrap();
    }
    plant.set_external_torque_sp(DVec3::ZERO);
    let h0 = plant.angular_momentum_s();
    for _ in 0..(4 * 3600 * 4) {
        plant.step().unwrap();
    }
    let drift = (plant.angular_momentum_s() - h0).length() / h0.length();
    assert!(drift < 1e-9, "{drift}");
}

#[test]
fn constant_transverse_torque_precesses_at_tau_over_iz_omega() {
    let cfg = ReducedPlantConfig {
        dt_s: 0.5,
        ..Default::default()
    };
    let mut plant = ReducedPlant::new(&cfg).unwrap();
    let tau = 100.0; // N·m, along X_sp
    plant.set_external_torque_sp(DVec3::new(tau, 0.0, 0.0));
    let model: ReducedModel = *plant.model();
    let expected = tau / (model.axial_inertia_kg_m2 * model.spin_rate_rad_s);
    let n0 = plant.spin_axis_s();
    let duration = 4.0 * 3600.0; // many nutation periods (2π/(2Ω) ≈ 785 s)
    while plant.time_s() < duration {
        plant.step().unwrap();
    }
    let angle = n0.angle_between(plant.spin_axis_s());
    let rate = angle / plant.time_s();
    assert!(
        (rate / expected - 1.0).abs() < 0.01,
        "rate {rate} vs {expected}"
    );
    // The axis moves along the torque (dh/dt = τ), towards the initial X_sp on a great
    // circle: the chord makes half the angle with X_sp0.
    let x_sp0 = (frames::orbital_frame(DVec3::new(cfg.orbit_radius_m, 0.0, 0.0)).unwrap()
        * frames::dcm_from_euler(DVec3::new(-30f64.to_radians(), 0.0, 90f64.to_radians())))
    .col(0);
    let moved = (plant.spin_axis_s() - n0).normalize();
    assert!(
        (moved.dot(x_sp0) - (angle / 2.0).cos()).abs() < 1e-3,
        "{}",
        moved.dot(x_sp0)
    );
}

#[test]
fn bad_plant_configs_are_refused() {
    let bad = |cfg: ReducedPlantConfig| ReducedPlant::new(&cfg).is_err();
    assert!(bad(ReducedPlantConfig {
        dt_s: 0.0,
        ..Default::default()
    }));
    assert!(bad(ReducedPlantConfig {
        dt_s: f64::NAN,
        ..Default::default()
    }));
    assert!(bad(ReducedPlantConfig {
        initial_sail_angle_deg: 90.0,
        initial_clock_angle_deg: 0.0,
        ..Default::default()
    }));
    let mut cfg = ReducedPlantConfig::default();
    cfg.model.n_main = 2;
    assert!(bad(cfg));
}
