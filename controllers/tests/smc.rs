//! The sliding-mode law on the reduced-order model: the study's scenarios 1 and 2
//! (physics.md §1, §7) and the law's algebra.

mod common;

use common::{Loop, estimate_at, run_attitude, setpoint_deg};
use esail_bus::Command;
use esail_controllers::config::GyroscopicTerm;
use esail_controllers::{Actuation, LawConfig, SlidingModeLaw, law_by_name};
use esail_geometry::{ReducedModel, SailModel, frames};
use esail_plant::reduced::ReducedPlantConfig;
use glam::DVec3;

const DAY_S: f64 = 86_400.0;

fn plant() -> ReducedPlantConfig {
    ReducedPlantConfig {
        dt_s: 0.5,
        ..Default::default()
    }
}

fn scenario(actuation: Actuation, sail: f64, clock: f64, days: f64) -> common::Outcome {
    let cfg = LawConfig {
        actuation,
        ..Default::default()
    };
    let mut lp = Loop::new(&plant(), law_by_name("smc", &cfg).unwrap(), 2);
    let out = run_attitude(&mut lp, &setpoint_deg(sail, clock), days * DAY_S, 0.5);
    println!("{actuation:?} → {sail}/{clock}: {out:?}");
    out
}

#[test]
fn scenario_1_thrust_reaches_55_degrees_within_half_a_day_without_overshoot() {
    let out = scenario(Actuation::Thrust, 55.0, 90.0, 0.5);
    let settle = out.settle_time_s.expect("settled within ±0.5°");
    assert!(settle < 0.5 * DAY_S, "{settle}");
    assert!(out.overshoot_deg < 0.5, "overshoot {}", out.overshoot_deg);
    assert!((out.final_sail_deg - 55.0).abs() < 0.5);
    assert!((out.final_clock_deg - 90.0).abs() < 0.5);
}

#[test]
fn scenario_2_thrust_reaches_45_45_within_half_a_day_without_overshoot() {
    let out = scenario(Actuation::Thrust, 45.0, 45.0, 0.5);
    let settle = out.settle_time_s.expect("settled within ±0.5°");
    assert!(settle < 0.5 * DAY_S, "{settle}");
    assert!(out.overshoot_deg < 0.5, "overshoot {}", out.overshoot_deg);
    assert!(
        (out.final_clock_deg - 45.0).abs() < 0.5,
        "clock {}",
        out.final_clock_deg
    );
}

#[test]
fn scenario_1_voltage_converges_within_two_days() {
    // Voltage modulation has ~1/5 of the thrusters' torque at these attitudes: slower.
    let out = scenario(Actuation::Voltage, 55.0, 90.0, 2.0);
    let settle = out.settle_time_s.expect("settled within ±0.5°");
    assert!(settle < 2.0 * DAY_S, "{settle}");
    assert!(out.overshoot_deg < 0.5, "overshoot {}", out.overshoot_deg);
    assert!(
        out.peak_voltage_v > 25e3 && out.peak_voltage_v <= 40e3,
        "{}",
        out.peak_voltage_v
    );
}

#[test]
fn without_the_rate_limit_the_study_law_saturates_and_says_so() {
    let mut cfg = LawConfig::default();
    cfg.smc.rate_limit_fraction = 0.0;
    let mut lp = Loop::new(&plant(), law_by_name("smc", &cfg).unwrap(), 2);
    let out = run_attitude(&mut lp, &setpoint_deg(55.0, 90.0), 0.5 * DAY_S, 0.5);
    assert!(out.saturated_ticks > 100, "{out:?}");
    assert!(
        out.settle_time_s.is_some(),
        "thrust still converges: {out:?}"
    );
}

#[test]
fn torque_is_g_inverse_of_the_reaching_law() {
    let mut cfg = LawConfig::default();
    cfg.smc.rate_limit_fraction = 0.0;
    let mut law = SlidingModeLaw::new(&cfg);
    let euler = DVec3::new(-0.5, 0.1, 1.4);
    let rate = DVec3::new(1e-5, -2e-6, 3e-6);
    let target = frames::euler_from_sail_clock(55f64.to_radians(), 90f64.to_radians());
    let tau = law.torque_demand(euler, rate, target, 1.495978707e11, f64::INFINITY);
    let model = ReducedModel::new(&SailModel::default(), 1.495978707e11);
    // The model under τ follows the reaching law: Ṡ = Φ̈ + Λė = −k₁ sgn S − k₂ S.
    let accel = model.euler_accel(euler, rate, tau);
    let s = law.last_surface();
    let s_dot = accel + rate * 3e-4;
    let expected = -(DVec3::new(s.x.signum(), s.y.signum(), s.z.signum()) * 1e-11) - s * 3e-4;
    assert!(
        (s_dot - expected).length() < 1e-12 * expected.length().max(1e-12),
        "{s_dot} vs {expected}"
    );
}

#[test]
fn boundary_layer_and_psi_options() {
    let est = estimate_at(30.0, 90.0);
    let euler = DVec3::from_array(est.euler_rad);
    let target = frames::euler_from_sail_clock(30f64.to_radians(), 90f64.to_radians());
    // At the target with tiny rates, sgn gives the full k₁, a wide boundary layer almost none.
    let rate = DVec3::new(1e-9, 0.0, 0.0);
    let mut sgn_law = SlidingModeLaw::new(&LawConfig::default());
    let mut cfg = LawConfig::default();
    cfg.smc.boundary_layer = 1e-3;
    let mut bl_law = SlidingModeLaw::new(&cfg);
    let t_sgn = sgn_law.torque_demand(euler, rate, target, 1.495978707e11, f64::INFINITY);
    let t_bl = bl_law.torque_demand(euler, rate, target, 1.495978707e11, f64::INFINITY);
    // The switching term is G⁻¹ k₁ sgn(S): of order k₁ J = 1e-11 · 1.76e9 ≈ 0.018 N·m.
    let k1_j = 1e-11 * SailModel::default().transverse_inertia_kg_m2();
    let d = (t_sgn - t_bl).length();
    assert!(d > 0.5 * k1_j && d < 3.0 * k1_j, "{d} vs k₁J = {k1_j}");
    // control-psi = false: no axial torque.
    let mut cfg = LawConfig::default();
    cfg.smc.control_psi = false;
    let mut law = SlidingModeLaw::new(&cfg);
    let far = DVec3::new(-0.9, 0.2, 2.0);
    let t = law.torque_demand(
        euler,
        DVec3::new(1e-5, 2e-6, 1e-4),
        far,
        1.495978707e11,
        f64::INFINITY,
    );
    assert_eq!(t.z, 0.0);
    assert!(t.length() > 0.0);
}

#[test]
fn invalid_estimate_and_counters() {
    let mut est = estimate_at(30.0, 90.0);
    let mut law = law_by_name("smc", &LawConfig::default()).unwrap();
    let mut cmd = Box::new(Command::zeroed());
    law.compute(&est, &setpoint_deg(55.0, 90.0), &mut cmd);
    assert_ne!(cmd.actuators, 0);
    est.valid = 0;
    law.compute(&est, &setpoint_deg(55.0, 90.0), &mut cmd);
    assert_eq!(cmd.actuators, 0);
    assert_eq!(cmd.saturated, 0);
    assert_eq!(law.name(), "smc");
}

#[test]
fn closed_loop_is_deterministic_and_tolerates_position_noise() {
    let run = |noise: f64, seed: u64, filter_s: f64| {
        let mut cfg = LawConfig::default();
        cfg.smc.rate_filter_s = filter_s;
        let law = law_by_name("smc", &cfg).unwrap();
        let mut lp = Loop::new(&plant(), law, 2);
        lp.estimator = esail_estimator::Estimator::new(esail_estimator::EstimatorConfig {
            noise_std_m: noise,
            seed,
            ..Default::default()
        })
        .unwrap();
        let out = run_attitude(&mut lp, &setpoint_deg(55.0, 90.0), 0.5 * DAY_S, 0.5);
        (out, lp.plant.euler(), lp.plant.euler_rate())
    };
    let (a, ea, ra) = run(1.0, 3, 30.0);
    let (_, eb, rb) = run(1.0, 3, 30.0);
    assert_eq!(
        (ea.to_array(), ra.to_array()),
        (eb.to_array(), rb.to_array()),
        "bit-identical"
    );
    // 1 m of noise on 10 km lever arms (1e-4 rad of axis noise, differentiated at 1 Hz):
    // with a 30 s rate filter the sail settles as without noise ...
    assert!(a.settle_time_s.is_some_and(|t| t < 0.5 * DAY_S), "{a:?}");
    assert!(a.overshoot_deg < 0.5, "{a:?}");
    // ... while the raw finite-difference rates (h × rate noise ≈ 2000 N·m) keep the
    // actuators at their limits and the sail does not get there.
    let (raw, _, _) = run(1.0, 3, 0.0);
    assert!(
        raw.saturated_ticks > 10_000 && raw.settle_time_s.is_none(),
        "{raw:?}"
    );
}

/// The sliding-mode law with the model drift at the reference rates (Slotine–Li form,
/// `gyroscopic-term = "reference"`), ψ not controlled, 50 s rate filter and k₂ = 6e-4 (the
/// NPFEM voltage scenario's settings), on the reduced-order model.
fn reference_scenario(actuation: Actuation, days: f64) -> common::Outcome {
    let mut cfg = LawConfig {
        actuation,
        ..Default::default()
    };
    cfg.smc.gyroscopic_term = GyroscopicTerm::Reference;
    cfg.smc.control_psi = false;
    cfg.smc.rate_filter_s = 50.0;
    cfg.smc.k2 = [6e-4; 3];
    let mut lp = Loop::new(&plant(), law_by_name("smc", &cfg).unwrap(), 2);
    let out = run_attitude(&mut lp, &setpoint_deg(55.0, 90.0), days * DAY_S, 0.5);
    println!("reference {actuation:?}: {out:?}");
    out
}

#[test]
fn reference_gyroscopic_term_voltage_converges_as_the_study_law() {
    let out = reference_scenario(Actuation::Voltage, 2.0);
    let settle = out.settle_time_s.expect("settled within ±0.5°");
    assert!(settle < 2.0 * DAY_S, "{settle}");
    assert!(out.overshoot_deg < 0.5, "overshoot {}", out.overshoot_deg);
    assert!((out.final_clock_deg - 90.0).abs() < 0.5, "{out:?}");
}

#[test]
fn reference_gyroscopic_term_thrust_converges_as_the_study_law() {
    let out = reference_scenario(Actuation::Thrust, 0.5);
    let settle = out.settle_time_s.expect("settled within ±0.5°");
    assert!(settle < 0.5 * DAY_S, "{settle}");
    assert!(out.overshoot_deg < 0.5, "overshoot {}", out.overshoot_deg);
    assert!((out.final_clock_deg - 90.0).abs() < 0.5, "{out:?}");
}

#[test]
fn reference_gyroscopic_term_feeds_rates_only_through_the_j_scale_terms() {
    let target = frames::euler_from_sail_clock(55f64.to_radians(), 90f64.to_radians());
    let euler = DVec3::new(-0.55, 0.01, 1.2);
    let au = 1.495978707e11;
    let laws = |term| {
        let mut cfg = LawConfig::default();
        cfg.smc.rate_limit_fraction = 0.0;
        cfg.smc.gyroscopic_term = term;
        SlidingModeLaw::new(&cfg)
    };
    let (mut measured, mut reference) = (
        laws(GyroscopicTerm::Measured),
        laws(GyroscopicTerm::Reference),
    );
    // On the surface (Φ̇ = Φ̇_r = −Λ e) both forms ask for the same torque.
    let on_surface = -(euler - target) * 3e-4;
    let a = measured.torque_demand(euler, on_surface, target, au, f64::INFINITY);
    let b = reference.torque_demand(euler, on_surface, target, au, f64::INFINITY);
    assert!((a - b).length() < 1e-9 * a.length(), "{a} vs {b}");
    // Off it, a rate error δ moves the measured form's torque by about h δ, the reference
    // form's by about J (Λ + k₂) δ.
    let model = SailModel::default();
    let h = model.axial_inertia_kg_m2() * model.spin_rate_rad_s;
    let j_gain = model.transverse_inertia_kg_m2() * (3e-4 + 3e-4);
    let delta = DVec3::new(1e-6, 0.0, 0.0);
    let da = measured.torque_demand(euler, on_surface + delta, target, au, f64::INFINITY) - a;
    let db = reference.torque_demand(euler, on_surface + delta, target, au, f64::INFINITY) - b;
    let (da, db) = (da.truncate().length(), db.truncate().length());
    assert!(
        da > 0.8 * h * 1e-6,
        "measured: {da} N·m vs h δ = {}",
        h * 1e-6
    );
    assert!(
        db > 0.5 * j_gain * 1e-6 && db < 1.5 * j_gain * 1e-6,
        "reference: {db} N·m vs J(Λ + k₂) δ = {}",
        j_gain * 1e-6
    );
}
