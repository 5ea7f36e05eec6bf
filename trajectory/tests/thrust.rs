//! Physics of the thrust law (7.29)–(7.30) and of a_c from the sail's parameters.

use esail_geometry::constants::AU_M;
use esail_trajectory::thrust::{
    SailParameters, ThrustModel, direction_components, in_plane_spin_axis, optimal_sail_angle,
};
use glam::DVec3;

const AC: f64 = 1.2e-3;

fn model() -> ThrustModel {
    ThrustModel {
        characteristic_acceleration_m_s2: AC,
    }
}

#[test]
fn facing_the_sun_the_thrust_is_a_c_times_r0_over_r_along_the_sun_line() {
    for r_au in [0.5, 1.0, 1.524, 3.0] {
        // Any direction in the ecliptic and out of it.
        for dir in [
            DVec3::X,
            DVec3::new(-0.6, 0.8, 0.0),
            DVec3::new(0.0, 0.6, 0.8),
        ] {
            let pos = dir * r_au * AU_M;
            let a = model().acceleration_m_s2(pos, dir, true);
            assert!((a.length() - AC / r_au).abs() < 1e-15, "{r_au} {dir}");
            assert!(a.normalize().dot(dir) > 1.0 - 1e-15);
            // The axis's sign does not matter: n and -n are the same spin plane.
            assert_eq!(a, model().acceleration_m_s2(pos, -dir, true));
        }
    }
}

#[test]
fn the_direction_follows_half_of_r_plus_its_projection_on_n() {
    let pos = DVec3::new(0.3, -0.9, 0.0).normalize() * 1.2 * AU_M;
    let r_hat = pos.normalize();
    for alpha_deg in [-70.0, -54.7356, -30.0, 0.0, 10.0, 45.0, 70.0, 89.0] {
        let alpha: f64 = f64::to_radians(alpha_deg);
        let n = in_plane_spin_axis(pos, alpha);
        assert!((n.dot(r_hat) - alpha.cos()).abs() < 1e-15);
        let a = model().acceleration_m_s2(pos, n, true) / (AC / 1.2);
        // ½[r̂ + cos α n̂]: radial ½(1 + cos²α), transverse ½ sin α cos α, towards the side
        // n leans to; never sunward, never out of the plane of r̂ and n̂.
        let (radial, transverse) = direction_components(alpha);
        let t_hat = DVec3::Z.cross(r_hat);
        assert!((a.dot(r_hat) - radial).abs() < 1e-15);
        assert!((a.dot(t_hat) - transverse).abs() < 1e-15);
        assert!(a.dot(r_hat) >= 0.5);
        assert!(a.z.abs() < 1e-18);
        assert!(transverse * alpha >= 0.0);
    }
    // The cone of attainable directions is widest at cos²α = 1/3 (α = 54.74°): tan = 1/(2√2).
    let widest = |alpha: f64| {
        let (r, t) = direction_components(alpha);
        t.atan2(r)
    };
    let a_star = (1.0f64 / 3.0).sqrt().acos();
    assert!((widest(a_star).tan() - 1.0 / 8f64.sqrt()).abs() < 1e-15);
    assert!(widest(a_star) > widest(a_star + 1e-3) && widest(a_star) > widest(a_star - 1e-3));
}

#[test]
fn propulsion_off_means_no_thrust() {
    let pos = DVec3::X * AU_M;
    assert_eq!(model().acceleration_m_s2(pos, DVec3::X, false), DVec3::ZERO);
    assert_eq!(
        model().acceleration_m_s2(DVec3::ZERO, DVec3::X, true),
        DVec3::ZERO
    );
}

#[test]
fn the_optimal_angle_maximises_the_projection_under_the_bound() {
    let bound = 70f64.to_radians();
    let project = |lu: f64, lv: f64, a: f64| {
        let (r, t) = direction_components(a);
        lu * r + lv * t
    };
    for k in 0..72 {
        let phi = (k as f64 * 5.0).to_radians();
        let (lu, lv) = (phi.cos(), phi.sin());
        let best = optimal_sail_angle(lu, lv, bound);
        assert!(best.abs() <= bound + 1e-15);
        // Brute force over the allowed angles.
        let brute = (0..=14000)
            .map(|i| -bound + 2.0 * bound * i as f64 / 14000.0)
            .map(|a| project(lu, lv, a))
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(project(lu, lv, best) >= brute - 1e-9, "phi {k}");
    }
}

#[test]
fn a_c_of_the_table_7_4_sail_from_the_simplified_model() {
    let sail = SailParameters {
        main_tethers: 40,
        tether_length_m: 1e4,
        voltage_v: 21e3,
        wind_potential_v: 1e3,
        hub_kg: 100.0,
        remote_unit_kg: 1.5,
        main_tether_density_kg_m: 1.155e-5,
        aux_tether_density_kg_m: Some(2.705e-4),
        solar_wind_speed_m_s: 400e3,
        electron_density_m3: 7.3e6,
    };
    // physics.md §3.1: 4.498e-7 N/m at 20 kV (19 kV over V_w); linear in V − V_w.
    assert!((sail.force_per_length_n_m() - 4.498e-7 * 20.0 / 19.0).abs() < 1e-10);
    let f = sail.force_per_length_n_m();
    assert!((sail.thrust_n() - 40.0 * 1e4 * f).abs() < 1e-15);
    // 100 + 40·1.5 + 40·10 km·1.155e-5 + 40 chords of 2L sin(π/40) at 2.705e-4 kg/m.
    let ring = 40.0 * 2.0 * 1e4 * (std::f64::consts::PI / 40.0).sin() * 2.705e-4;
    assert!((sail.total_mass_kg() - (100.0 + 60.0 + 4.62 + ring)).abs() < 1e-9);
    let ac = sail.characteristic_acceleration_m_s2();
    assert!((ac - 1.043e-3).abs() < 1e-6, "{ac}");
    let bare = SailParameters {
        aux_tether_density_kg_m: None,
        ..sail.clone()
    };
    assert!((bare.characteristic_acceleration_m_s2() - 1.1504e-3).abs() < 1e-6);
    // Doubling the excess voltage doubles a_c.
    let hot = SailParameters {
        voltage_v: 41e3,
        ..sail
    };
    assert!((hot.characteristic_acceleration_m_s2() / ac - 2.0).abs() < 1e-12);
}
