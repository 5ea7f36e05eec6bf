//! The reduced-order plant carries its heliocentric orbit (issue 14 part 2): without thrust the
//! orbit is Keplerian (energy and angular momentum conserved), with the sail's thrust at a
//! fixed attitude it follows the trajectory crate's independent integration of the same
//! acceleration, and the torque-free spin axis stays fixed in inertial space while the
//! orbital frame's rate changes under the thrust.

use esail_geometry::constants::{AU_M, MU_SUN_M3_S2};
use esail_geometry::voltage_force::simplified_force_per_volt;
use esail_plant::reduced::{ReducedPlant, ReducedPlantConfig};
use esail_trajectory::check::fly_fixed_axis;
use esail_trajectory::thrust::ThrustModel;
use glam::DVec3;

const DAY_S: f64 = 86_400.0;

fn energy_and_momentum(plant: &ReducedPlant) -> (f64, DVec3) {
    let (r, v) = (plant.hub_position_helio_m(), plant.hub_velocity_helio_m_s());
    (
        0.5 * v.length_squared() - MU_SUN_M3_S2 / r.length(),
        r.cross(v),
    )
}

#[test]
fn without_thrust_the_orbit_is_keplerian() {
    let mut cfg = ReducedPlantConfig {
        dt_s: 120.0,
        ..Default::default()
    };
    cfg.model.electron_density_1au_m3 = 0.0; // uncharged tethers: no thrust
    let mut plant = ReducedPlant::new(&cfg).unwrap();
    // An eccentric, slightly inclined orbit (e ≈ 0.21): a circle would hide errors of the
    // radial motion.
    let v_circ = (MU_SUN_M3_S2 / AU_M).sqrt();
    plant.set_orbit(
        DVec3::new(AU_M, 0.0, 0.0),
        DVec3::new(0.0, 1.1 * v_circ, 0.01 * v_circ),
    );
    let (e0, h0) = energy_and_momentum(&plant);
    let (mut worst_e, mut worst_h) = (0.0f64, 0.0f64);
    let r0 = plant.hub_position_helio_m().length();
    let mut r_max = r0;
    for _ in 0..(60.0 * DAY_S / 120.0) as usize {
        plant.step().unwrap();
        let (e, h) = energy_and_momentum(&plant);
        worst_e = worst_e.max(((e - e0) / e0).abs());
        worst_h = worst_h.max((h - h0).length() / h0.length());
        r_max = r_max.max(plant.hub_position_helio_m().length());
    }
    println!("60 days at 120 s: relative drift of energy {worst_e:.2e}, of h {worst_h:.2e}");
    assert!(r_max > 1.05 * r0, "the orbit is eccentric: r_max {r_max}");
    assert!(worst_e < 1e-12, "energy drift {worst_e}");
    assert!(worst_h < 1e-12, "angular momentum drift {worst_h}");
    assert_eq!(plant.thrust_n(), DVec3::ZERO);
}

#[test]
fn under_thrust_at_a_fixed_attitude_it_follows_the_trajectory_crates_integration() {
    let mut cfg = ReducedPlantConfig {
        dt_s: 120.0,
        initial_sail_angle_deg: 35.0,
        ..Default::default()
    };
    // A light sail, so that 20 days move it far from its circle: a_c ≈ 0.5 mm/s².
    cfg.total_mass_kg = 100.0;
    let mut plant = ReducedPlant::new(&cfg).unwrap();
    let m = &cfg.model;
    let a_c = m.n_main as f64
        * m.tether_length_m
        * simplified_force_per_volt(m, AU_M)
        * (m.baseline_voltage_v - m.wind_potential_v)
        / cfg.total_mass_kg;
    let axis = plant.spin_axis_s();
    let (p0, v0) = (plant.hub_position_helio_m(), plant.hub_velocity_helio_m_s());
    let days = 20.0;
    for _ in 0..(days * DAY_S / 120.0) as usize {
        plant.step().unwrap();
    }
    let thrust = ThrustModel {
        characteristic_acceleration_m_s2: a_c,
    };
    let (p_ref, v_ref) = fly_fixed_axis(thrust, axis, p0, v0, days * DAY_S).unwrap();
    let (free, _) = fly_fixed_axis(
        ThrustModel {
            characteristic_acceleration_m_s2: 0.0,
        },
        axis,
        p0,
        v0,
        days * DAY_S,
    )
    .unwrap();
    let (dp, dv) = (
        (plant.hub_position_helio_m() - p_ref).length(),
        (plant.hub_velocity_helio_m_s() - v_ref).length(),
    );
    println!(
        "a_c {:.3} mm/s², thrust moved the sail {:.0} km; plant − reference: {dp:.3} m, {dv:.2e} m/s",
        a_c * 1e3,
        (p_ref - free).length() * 1e-3
    );
    assert!((p_ref - free).length() > 1e8, "the thrust acts");
    assert!(dp < 1.0, "position differs by {dp} m");
    assert!(dv < 1e-6, "velocity differs by {dv} m/s");
    // Equal voltages make no torque: the spin axis stays fixed in inertial space, while the
    // orbital frame's rate changes under the thrust (the frame term of the attitude dynamics).
    let drift = (plant.spin_axis_s() - axis).length();
    assert!(drift < 1e-9, "spin axis drift {drift}");
}
