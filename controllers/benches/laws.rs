//! Compute time per control tick of each law and of the estimator update, on the default
//! sail at the study's initial attitude (α = 30°, δ = 90°) with the scenario-1 target.
//! `cargo bench -p esail-controllers --bench laws` prints the medians.

use criterion::{Criterion, criterion_group, criterion_main};
use esail_bus::{Command, Estimate, PlantState};
use esail_controllers::config::OpenLoopSegment;
use esail_controllers::{Actuation, LawConfig, Setpoint, law_by_name};
use esail_estimator::{Estimator, EstimatorConfig, Method};
use esail_plant::reduced::{ReducedPlant, ReducedPlantConfig};
use std::hint::black_box;

fn inputs() -> (Box<PlantState>, Box<Estimate>) {
    let mut plant = ReducedPlant::new(&ReducedPlantConfig::default()).unwrap();
    let mut est = Estimator::new(EstimatorConfig::default()).unwrap();
    let mut state = Box::new(PlantState::zeroed());
    let mut estimate = Box::new(Estimate::zeroed());
    for _ in 0..2 {
        plant.write_state(&mut state);
        state.header.sim_time_s = plant.time_s();
        est.update(&state, &mut estimate);
        plant.step().unwrap();
    }
    (state, estimate)
}

fn laws(c: &mut Criterion) {
    let (state, estimate) = inputs();
    let setpoint = Setpoint::default();
    let open = LawConfig {
        open_loop: vec![OpenLoopSegment {
            torque_sp_nm: Some([50.0, -20.0, 10.0]),
            ..Default::default()
        }],
        ..Default::default()
    };
    let voltage = LawConfig {
        actuation: Actuation::Voltage,
        ..Default::default()
    };
    let cases = [
        ("spin-rate", "spin-rate", LawConfig::default()),
        ("pd", "pd", LawConfig::default()),
        ("smc thrust", "smc", LawConfig::default()),
        ("smc voltage", "smc", voltage),
        ("open-loop torque", "open-loop", open),
    ];
    let mut cmd = Box::new(Command::zeroed());
    for (label, name, cfg) in cases {
        let mut law = law_by_name(name, &cfg).unwrap();
        c.bench_function(&format!("law/{label}"), |b| {
            b.iter(|| law.compute(black_box(&estimate), black_box(&setpoint), &mut cmd))
        });
    }
    let mut out = Box::new(Estimate::zeroed());
    for method in [Method::ThreePoint, Method::PlaneFit] {
        let mut est = Estimator::new(EstimatorConfig {
            method,
            ..Default::default()
        })
        .unwrap();
        let mut t = 0.0;
        let mut s = state.clone();
        c.bench_function(&format!("estimator/{method:?}"), |b| {
            b.iter(|| {
                t += 0.1;
                s.header.sim_time_s = t;
                est.update(black_box(&s), &mut out)
            })
        });
    }
}

criterion_group!(benches, laws);
criterion_main!(benches);
