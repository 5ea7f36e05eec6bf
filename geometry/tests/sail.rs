//! The rigid-disc sail parameters as a `[model]` TOML table (kebab-case keys, defaults for
//! what is absent, unknown keys rejected) and the forward `simplified` voltage force.

use esail_geometry::SailModel;
use esail_geometry::constants::{AU_M, MU_SUN_M3_S2};
use esail_geometry::voltage_force::{simplified_force_per_volt, torque_per_volt};
use glam::DVec3;

#[test]
fn model_table_reads_kebab_case_and_rejects_unknown_keys() {
    let m: SailModel = toml::from_str("n-main = 8\ntether-length-m = 5e3").unwrap();
    assert_eq!(m.n_main, 8);
    assert_eq!(m.tether_length_m, 5e3);
    assert_eq!(
        m.baseline_voltage_v,
        SailModel::default().baseline_voltage_v
    );
    assert_eq!(m.mu_sun_m3_s2, MU_SUN_M3_S2);
    let err = toml::from_str::<SailModel>("tether-length = 5e3").unwrap_err();
    assert!(err.to_string().contains("tether-length"), "{err}");
}

#[test]
fn voltage_force_scales_as_the_inverse_distance_and_is_normal_to_the_wind() {
    let m = SailModel::default();
    let k1 = simplified_force_per_volt(&m, AU_M);
    let k2 = simplified_force_per_volt(&m, 2.0 * AU_M);
    // n ∝ r⁻² and k ∝ √n: k ∝ 1/r.
    assert!((k1 / k2 - 2.0).abs() < 1e-12);
    let sun = DVec3::X;
    let lever = DVec3::new(0.0, 1e4, 0.0);
    let t = torque_per_volt(lever, sun, k1);
    assert!(t.dot(sun).abs() < 1e-12 * t.length());
    assert!((t.length() - 0.5 * 1e8 * k1).abs() < 1e-12 * t.length());
    assert_eq!(torque_per_volt(DVec3::ZERO, sun, k1), DVec3::ZERO);
}
