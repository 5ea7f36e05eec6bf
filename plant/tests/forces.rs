//! The propulsive force (physics.md 3.1): the check values, the model's total thrust, the
//! per-tether voltage, and the solar-wind profile reaching the plant.

use esail_plant::config::{ForceModelKind, PropulsionConfig, WindProfileKind, WindStep};
use esail_plant::propulsion::ForceModel;
use esail_plant::validation::{self, bounds};
use esail_plant::{ActuatorInput, Plant, SailConfig};

/// Formula 3.13/3.19 and 3.16-3.17 written out independently with the constants of
/// physics.md section 2.
fn reference_force(model: ForceModelKind, u: f64, v: f64) -> f64 {
    let (mp, e, eps0, n, te, rw): (f64, f64, f64, f64, f64, f64) =
        (1.67262e-27, 1.60218e-19, 8.85419e-12, 7.3e6, 12.0, 3.69e-5);
    let r0 = 2.0 * (eps0 * te / (n * e)).sqrt();
    match model {
        ForceModelKind::Pic => {
            11.74 * mp * n * u * u * r0
                / ((mp * u * u / (e * v) * (r0 / rw).ln()).exp() - 1.0).sqrt()
        }
        ForceModelKind::Simplified => 0.18 * (v - 1000.0) * (eps0 * mp * n).sqrt() * u,
        ForceModelKind::None => 0.0,
    }
}

#[test]
fn force_per_unit_length_reproduces_the_check_values() {
    let f = validation::force_check_values();
    assert!(
        (f.debye_length_m / 9.531 - 1.0).abs() <= bounds::FORCE_REL,
        "{f:?}"
    );
    assert!(
        (f.simplified_n_m / 4.498e-7 - 1.0).abs() <= bounds::FORCE_REL,
        "{f:?}"
    );
    // pic K2: the printed check value 3.091e-7 is 3.09138e-7 rounded to four digits (1.2e-4
    // away), so the model must give exactly the formula and round to the printed digits.
    assert_eq!(format!("{:.3e}", f.pic_k2_n_m), "3.091e-7", "{f:?}");
    let reference = reference_force(ForceModelKind::Pic, 400e3, 20e3);
    assert!(
        (f.pic_k2_n_m / reference - 1.0).abs() < 1e-12,
        "{f:?} vs {reference}"
    );
    assert!(
        (f.simplified_n_m / reference_force(ForceModelKind::Simplified, 400e3, 20e3) - 1.0).abs()
            < 1e-12
    );
}

#[test]
fn force_law_matches_the_formulas_over_speeds_and_voltages() {
    let cfg = PropulsionConfig::default();
    let pic = ForceModel::new(&cfg, 3.69e-5);
    let simplified = ForceModel::new(
        &PropulsionConfig {
            model: ForceModelKind::Simplified,
            ..cfg
        },
        3.69e-5,
    );
    let au = esail_plant::math::AU_M;
    for u in [100e3, 400e3, 800e3] {
        for v in [2e3, 20e3, 40e3] {
            let p = pic.force_per_length_at(au, u, v);
            assert!((p / reference_force(ForceModelKind::Pic, u, v) - 1.0).abs() < 1e-12);
            let s = simplified.force_per_length_at(au, u, v);
            assert!((s / reference_force(ForceModelKind::Simplified, u, v) - 1.0).abs() < 1e-12);
        }
    }
    assert_eq!(pic.force_per_length_at(au, 400e3, 0.0), 0.0);
    assert_eq!(simplified.force_per_length_at(au, 400e3, 500.0), 0.0);
}

#[test]
fn total_thrust_at_zero_sail_angle_is_the_force_per_length_times_the_charged_length() {
    // physics.md 3.1: ≈ 12 × 10 km × 3.09e-7 ≈ 0.037 N, along the wind. The equilibrium
    // shape is planar and normal to the wind, so u⊥ = u on every element; the deformed
    // length counts (3.43).
    let cfg = SailConfig::default();
    let mut plant = Plant::new(&cfg).unwrap();
    let d = plant.diagnostics();
    let model = plant.model().expect("an NPFEM model");
    let mesh = &model.mesh;
    let mut pos = vec![glam::DVec3::ZERO; plant.n_nodes()];
    plant.positions_rel_hub_m(&mut pos);
    let charged_length: f64 = (0..mesh.n_main_elements())
        .map(|k| (pos[mesh.node_b[k] as usize] - pos[mesh.node_a[k] as usize]).length())
        .sum();
    let f = reference_force(ForceModelKind::Pic, 400e3, 20e3);
    let expected = f * charged_length;
    assert!(
        (d.thrust_n.length() / expected - 1.0).abs() < 1e-7,
        "{} vs {expected}",
        d.thrust_n.length()
    );
    assert!((d.thrust_n.length() - 0.0371).abs() < 2e-4);
    assert!(
        d.thrust_angle_deg < 1e-6,
        "thrust along the Sun line: {}",
        d.thrust_angle_deg
    );
}

#[test]
fn each_tether_has_its_own_voltage() {
    let cfg = SailConfig::default();
    let mut plant = Plant::new(&cfg).unwrap();
    let all = plant.diagnostics().thrust_n.length();
    let mut input = ActuatorInput::safe(&cfg);
    input.voltage_v[3] = 0.0;
    plant.step(&input).unwrap();
    let one_off = plant.diagnostics().thrust_n.length();
    let ratio = one_off / all;
    assert!(
        (ratio - 11.0 / 12.0).abs() < 1e-6,
        "thrust ratio with one tether off {ratio}"
    );
}

#[test]
fn solar_wind_steps_and_override_reach_the_force() {
    let mut cfg = SailConfig::default();
    cfg.solar_wind.profile = WindProfileKind::Steps;
    cfg.solar_wind.steps = vec![
        WindStep {
            from_s: 0.0,
            speed_m_s: 400e3,
        },
        WindStep {
            from_s: 0.5,
            speed_m_s: 800e3,
        },
    ];
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    let slow = plant.diagnostics();
    for _ in 0..50 {
        plant.step(&input).unwrap();
    }
    let fast = plant.diagnostics();
    assert_eq!(fast.solar_wind_speed_m_s, 800e3);
    let expected = reference_force(ForceModelKind::Pic, 800e3, 20e3)
        / reference_force(ForceModelKind::Pic, 400e3, 20e3);
    let ratio = fast.thrust_n.length() / slow.thrust_n.length();
    assert!(
        (ratio / expected - 1.0).abs() < 1e-5,
        "{ratio} vs {expected}"
    );
    plant.set_solar_wind_override(Some(0.0));
    assert_eq!(plant.diagnostics().thrust_n.length(), 0.0);
}
