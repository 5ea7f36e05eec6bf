//! RK4 steps per second of the rigid-hub model (physics.md §4) beside the lumped-hub NPFEM
//! model, default sail (12 main × 5 elements, 12 auxiliary × 3, `pic` K₂ at 20 kV), single
//! thread; then a sail whose tethers are being deployed (docs/deployment.md) at the start
//! (1 km, one element per tether) and near the end (9.9 km, five elements): every step then
//! also re-assembles and refactors the mass matrix and remaps the velocities.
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

fn deployment(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_step_deploying");
    group.throughput(Throughput::Elements(1));
    let schedules = [
        ("start_1km", vec![[0.0, 1000.0], [1e6, 10_000.0]]),
        // Out to 9.9 km in 10 s (splits on the way), then on, slowly.
        (
            "end_9900m",
            vec![[0.0, 2990.0], [10.0, 9900.0], [1e6, 10_000.0]],
        ),
    ];
    for (name, schedule) in schedules {
        let mut cfg = SailConfig {
            model: PlantModel::RigidHub,
            ..SailConfig::default()
        };
        cfg.deployment.profile = esail_plant::config::DeploymentProfile::Schedule;
        cfg.deployment.schedule = schedule;
        let mut plant = Plant::new(&cfg).expect("valid sail");
        let input = ActuatorInput::safe(&cfg);
        while plant.time_s() < 11.0 {
            plant.step(&input).expect("finite");
        }
        group.bench_function(name, |b| {
            b.iter(|| plant.step(black_box(&input)).expect("finite"))
        });
    }
    group.finish();
}

criterion_group!(benches, models, deployment);
criterion_main!(benches);
