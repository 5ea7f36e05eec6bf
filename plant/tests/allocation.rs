//! The hot paths allocate nothing: `Plant::step`, `Plant::write_state`, `validate_command`
//! (a counting global allocator watches them).

use esail_bus::{Command, PlantState, actuators};
use esail_plant::actuation::ActuationLimits;
use esail_plant::{ActuatorInput, Plant, SailConfig, validate_command};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;

#[test]
fn step_write_state_and_command_validation_do_not_allocate() {
    let cfg = SailConfig::default();
    let mut plant = Plant::new(&cfg).unwrap();
    let limits = ActuationLimits::from_config(&cfg);
    let mut input = ActuatorInput::safe(&cfg);
    let mut cmd = Command::zeroed();
    cmd.n_main = 12;
    cmd.actuators = actuators::THRUST | actuators::VOLTAGE;
    cmd.voltage_v[..12].copy_from_slice(&[25e3; 12]);
    cmd.ru_force_n[0] = [0.02, 0.0, 0.0];
    let mut state = Box::new(PlantState::zeroed());
    plant.step(&input).unwrap(); // first call outside the window
    let allocated = counting_alloc::allocations_in(|| {
        for _ in 0..200 {
            let verdict = validate_command(&cmd, &limits, &mut input);
            assert_eq!(verdict.clamped_values, 1);
            plant.step(&input).unwrap();
            plant.write_state(&mut state);
        }
    });
    assert_eq!(allocated, 0, "allocations in the hot path");
}
