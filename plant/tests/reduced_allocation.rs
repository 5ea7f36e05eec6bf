//! The reduced model's hot paths allocate nothing: `Plant::step` and `Plant::write_state` with
//! `model = "reduced"` (a counting global allocator watches them).

use esail_bus::PlantState;
use esail_plant::config::PlantModel;
use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

#[test]
fn reduced_step_and_write_state_do_not_allocate() {
    let cfg = SailConfig {
        model: PlantModel::Reduced,
        ..SailConfig::default()
    };
    let mut plant = Plant::new(&cfg).unwrap();
    let mut input = ActuatorInput::safe(&cfg);
    input.hub_torque_nm = DVec3::new(0.0, 0.003, 0.0);
    input.ru_force_n[0] = DVec3::new(0.0, 0.0, 0.002);
    let mut state = Box::new(PlantState::zeroed());
    plant.step(&input).unwrap(); // first call outside the window
    let allocated = counting_alloc::allocations_in(|| {
        for _ in 0..200 {
            plant.step(&input).unwrap();
            plant.write_state(&mut state);
        }
    });
    assert_eq!(allocated, 0, "allocations in the reduced hot path");
    assert_eq!(state.hub_torque_applied_nm, input.hub_torque_nm.to_array());
    assert_eq!(plant.step_index(), 201);
}
