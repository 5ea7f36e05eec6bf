//! The rigid-hub hot paths allocate nothing either: `Plant::step` and `Plant::write_state`
//! with `model = "rigid-hub"` (a counting global allocator watches them), and the state
//! they write carries the hub's share of the invariants.

use esail_bus::PlantState;
use esail_plant::config::PlantModel;
use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

#[test]
fn rigid_hub_step_and_write_state_do_not_allocate_and_report_the_hub() {
    let cfg = SailConfig {
        model: PlantModel::RigidHub,
        ..SailConfig::default()
    };
    let mut plant = Plant::new(&cfg).unwrap();
    let mut input = ActuatorInput::safe(&cfg);
    input.hub_torque_nm = DVec3::new(0.0, 0.003, 0.02); // clamped to 0.01 N·m
    let mut state = Box::new(PlantState::zeroed());
    plant.step(&input).unwrap(); // first call outside the window
    let allocated = counting_alloc::allocations_in(|| {
        for _ in 0..200 {
            plant.step(&input).unwrap();
            plant.write_state(&mut state);
        }
    });
    assert_eq!(allocated, 0, "allocations in the rigid-hub hot path");
    let hub = plant.hub_diagnostics().unwrap();
    let h = DVec3::from_array(state.angular_momentum_internal_nms);
    assert!((h - hub.angular_momentum_total_nms).length() < 1e-9 * h.length());
    assert!((state.energy_internal_j - hub.energy_internal_j).abs() < 1e-9 * hub.energy_internal_j);
    assert_eq!(state.hub_torque_applied_nm, input.hub_torque_nm.to_array());
    // The bus fields of the hub are those of the diagnostics.
    assert_eq!(state.rigid_hub, 1);
    assert_eq!(state.hub_axis, hub.hub_axis.to_array());
    assert_eq!(
        state.hub_angular_velocity_hub_rad_s,
        hub.angular_velocity_hub_rad_s.to_array()
    );
    assert!(hub.nutation_deg > 0.0, "the tilting torque nutates the hub");
    assert!((state.nutation_rad.to_degrees() - hub.nutation_deg).abs() < 1e-9 * hub.nutation_deg);
    for (t, libration_deg) in hub.libration_deg.iter().enumerate() {
        assert!((state.libration_rad[t].to_degrees() - libration_deg).abs() < 1e-12);
    }
    assert!(
        state.libration_rad[hub.libration_deg.len()..]
            .iter()
            .all(|&l| l == 0.0)
    );
    assert_eq!(
        state.centre_of_mass_m,
        hub.loads.centre_of_mass_m.to_array()
    );
    assert_eq!(
        state.centre_of_thrust_m,
        hub.loads.centre_of_thrust_m.to_array()
    );
    assert_eq!(
        state.disturbance_torque_nm,
        hub.loads.disturbance_torque_nm.to_array()
    );
    assert_eq!(
        state.tether_torque_nm,
        hub.loads.tether_torque_nm.to_array()
    );
    assert!(hub.loads.thrust_n.length() > 0.0 && hub.loads.tether_torque_nm.length() > 0.0);
    // A lumped hub reports none, even in a sample that held a rigid hub's state.
    let mut lumped = Plant::new(&SailConfig::default()).unwrap();
    lumped.write_state(&mut state);
    assert_eq!(state.rigid_hub, 0);
    assert_eq!(state.hub_angular_velocity_hub_rad_s, [0.0; 3]);
    assert_eq!(state.nutation_rad, 0.0);
    assert!(state.libration_rad.iter().all(|&l| l == 0.0));
    assert_eq!(state.centre_of_thrust_m, [0.0; 3]);
    assert_eq!(state.tether_torque_nm, [0.0; 3]);
}
