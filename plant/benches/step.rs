//! RK4 steps per second of the NPFEM model, single thread: the default sail (12 main × 5
//! elements, 12 auxiliary × 3, `pic` K₂ at 20 kV) on every SIMD path this CPU supports
//! (`rk4_step/default_sail/portable`, `.../sse2`, `.../avx2`, `.../avx2-fma`), then, on the
//! default path, the cost per step against the number of main tethers N (12, 24, 48) and of
//! elements per main tether (5, 10, 20).
//!
//! `cargo bench -p esail-plant --bench step`; criterion prints the time per step (the
//! median is the middle figure) and the throughput in steps/s. `examples/profile_step`
//! alternates the paths' batches in one invocation, better on a loaded machine.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use esail_plant::{ActuatorInput, Plant, SailConfig, SimdPath};
use std::hint::black_box;

fn plant_of(cfg: &SailConfig) -> (Plant, ActuatorInput) {
    let plant = Plant::new(cfg).expect("valid sail");
    (plant, ActuatorInput::safe(cfg))
}

fn default_sail(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_step");
    group.throughput(Throughput::Elements(1));
    let (plant, input) = plant_of(&SailConfig::default());
    for path in SimdPath::supported() {
        let mut plant = plant.clone();
        plant.set_simd_path(path).expect("a supported path");
        group.bench_with_input(BenchmarkId::new("default_sail", path), &path, |b, _| {
            b.iter(|| plant.step(black_box(&input)).expect("finite"))
        });
    }
    group.finish();
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_step_main_tethers");
    group.throughput(Throughput::Elements(1));
    for n in [12, 24, 48] {
        let mut cfg = SailConfig::default();
        cfg.mesh.main_tethers = n;
        let (mut plant, input) = plant_of(&cfg);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| plant.step(black_box(&input)).expect("finite"))
        });
    }
    group.finish();
    let mut group = c.benchmark_group("rk4_step_elements_per_main_tether");
    group.throughput(Throughput::Elements(1));
    for per_main in [5, 10, 20] {
        let mut cfg = SailConfig::default();
        cfg.mesh.elements_per_main_tether = per_main;
        let (mut plant, input) = plant_of(&cfg);
        group.bench_with_input(BenchmarkId::from_parameter(per_main), &per_main, |b, _| {
            b.iter(|| plant.step(black_box(&input)).expect("finite"))
        });
    }
    group.finish();
}

criterion_group!(benches, default_sail, scaling);
criterion_main!(benches);
