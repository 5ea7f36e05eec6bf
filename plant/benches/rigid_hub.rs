//! RK4 steps per second of the rigid-hub model (physics.md §4) beside the lumped-hub NPFEM
//! model, default sail (12 main × 5 elements, 12 auxiliary × 3, `pic` K₂ at 20 kV), single
//! thread.
//!
//! `cargo bench -p esail-plant --bench rigid_hub`; criterion prints the time per step (the
//! median is the middle figure) and the throughput in steps/s.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use esail_plant::config::PlantModel;
use esail_plant::{ActuatorInput, Plant, SailConfig};
use std::hint::black_box;

fn models(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_step_hub_model");
    group.throughput(Throughput::Elements(1));
    for (name, model) in [
        ("lumped_hub", PlantModel::Npfem),
        ("rigid_hub", PlantModel::RigidHub),
    ] {
        let cfg = SailConfig {
            model,
            ..SailConfig::default()
        };
        let mut plant = Plant::new(&cfg).expect("valid sail");
        let input = ActuatorInput::safe(&cfg);
        group.bench_function(name, |b| {
            b.iter(|| plant.step(black_box(&input)).expect("finite"))
        });
    }
    group.finish();
}

criterion_group!(benches, models);
criterion_main!(benches);
