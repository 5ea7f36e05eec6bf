//! Every law's `compute` and the estimator's `update` are allocation-free: counted with a
//! global allocator wrapper around the system allocator.

mod common;
// The counting allocator the plant's allocation tests use (one copy for the workspace).
#[path = "../../plant/tests/support/counting_alloc.rs"]
mod counting_alloc;

use common::Loop;
use esail_controllers::config::OpenLoopSegment;
use esail_controllers::{Actuation, LawConfig, Setpoint, law_by_name};
use esail_plant::reduced::ReducedPlantConfig;

#[test]
fn estimator_update_and_law_compute_do_not_allocate() {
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
        let allocated = counting_alloc::allocations_in(|| {
            for _ in 0..200 {
                lp.tick(&sp); // estimator update + law compute + reduced plant apply/step
            }
        });
        assert_eq!(allocated, 0, "{name}: {allocated} allocations in 200 ticks");
    }
}
