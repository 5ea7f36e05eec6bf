//! The hot paths allocate nothing: `Plant::step`, `Plant::write_state`, `validate_command`
//! (a counting global allocator watches them).

use esail_bus::{Command, PlantState, actuators};
use esail_plant::actuation::ActuationLimits;
use esail_plant::{ActuatorInput, Plant, SailConfig, validate_command};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator, only counting.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

thread_local! {
    /// Set by the test on its own thread: the harness's threads allocate at their own times
    /// (seen under load), which a process-wide count would blame on the code under test.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn step_write_state_and_command_validation_do_not_allocate() {
    COUNTING.with(|c| c.set(true));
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
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    for _ in 0..200 {
        let verdict = validate_command(&cmd, &limits, &mut input);
        assert_eq!(verdict.clamped_values, 1);
        plant.step(&input).unwrap();
        plant.write_state(&mut state);
    }
    let after = ALLOCATIONS.load(Ordering::Relaxed);
    assert_eq!(after - before, 0, "allocations in the hot path");
}
