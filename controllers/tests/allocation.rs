//! Every law's `compute` and the estimator's `update` are allocation-free: counted with a
//! global allocator wrapper around the system allocator.

mod common;

use common::Loop;
use esail_controllers::config::OpenLoopSegment;
use esail_controllers::reduced::ReducedPlantConfig;
use esail_controllers::{Actuation, LawConfig, Setpoint, law_by_name};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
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
fn estimator_update_and_law_compute_do_not_allocate() {
    COUNTING.with(|c| c.set(true));
    let open = LawConfig {
        open_loop: vec![OpenLoopSegment {
            torque_sp_nm: Some([50.0, 0.0, 10.0]),
            voltage_v: Some(2e4),
            ..Default::default()
        }],
        ..Default::default()
    };
    let voltage = LawConfig {
        actuation: Actuation::Voltage,
        ..Default::default()
    };
    let cases = [
        ("spin-rate", LawConfig::default()),
        ("pd", LawConfig::default()),
        ("smc", LawConfig::default()),
        ("smc", voltage),
        ("open-loop", open),
    ];
    let sp = Setpoint::default();
    for (name, cfg) in cases {
        let law = law_by_name(name, &cfg).unwrap();
        let plant = ReducedPlantConfig {
            dt_s: 0.5,
            ..Default::default()
        };
        let mut lp = Loop::new(&plant, law, 2);
        lp.tick(&sp); // warm-up outside the count
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..200 {
            lp.tick(&sp); // estimator update + law compute + reduced plant apply/step
        }
        let allocated = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(allocated, 0, "{name}: {allocated} allocations in 200 ticks");
    }
}
