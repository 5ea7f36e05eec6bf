//! Step the default sail on every SIMD path this CPU supports (for profilers and quick timing
//! on a busy machine):
//! `cargo run --release -p esail-plant --example profile_step -- [steps] [batches] [N]
//! [elements per main tether] [npfem | rigid-hub]`.
//! The paths' batches alternate (portable, sse2, avx2, avx2-fma, portable, ...) so that load
//! changes on a shared machine hit all alike; with `ESAIL_PLANT_SIMD` set only that path runs.
//! Prints steps/s of the fastest and of the median batch of each path (the fastest batch is the
//! best estimate of an idle core when other work shares the machine) and the ratio of medians
//! to the portable path's.
use esail_plant::simd::SIMD_ENV;
use esail_plant::{ActuatorInput, Plant, SailConfig, SimdPath};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(200_000);
    let batches: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(1).max(1);
    let mut cfg = SailConfig::default();
    if let Some(n) = args.next().and_then(|s| s.parse().ok()) {
        cfg.mesh.main_tethers = n;
    }
    if let Some(n) = args.next().and_then(|s| s.parse().ok()) {
        cfg.mesh.elements_per_main_tether = n;
    }
    if args.next().as_deref() == Some("rigid-hub") {
        cfg.model = esail_plant::config::PlantModel::RigidHub;
    }
    let built = Plant::new(&cfg).expect("default sail");
    let input = ActuatorInput::safe(&cfg);
    let paths = match std::env::var(SIMD_ENV) {
        Ok(_) => vec![built.simd_path().expect("an NPFEM model")],
        Err(_) => SimdPath::supported(),
    };
    let mut plants: Vec<Plant> = paths
        .iter()
        .map(|&path| {
            let mut plant = built.clone();
            plant.set_simd_path(path).expect("a supported path");
            plant
        })
        .collect();
    let mut rates = vec![Vec::new(); paths.len()];
    for _ in 0..batches {
        for (plant, rates) in plants.iter_mut().zip(&mut rates) {
            let t = Instant::now();
            for _ in 0..steps {
                plant.step(&input).expect("finite");
            }
            rates.push(steps as f64 / t.elapsed().as_secs_f64());
        }
    }
    println!(
        "N = {}, {} elements per main tether, {} nodes; {batches} batches of {steps} steps \
         per path, alternating:",
        cfg.mesh.main_tethers,
        cfg.mesh.elements_per_main_tether,
        built.n_nodes(),
    );
    let median = |r: &mut Vec<f64>| {
        r.sort_by(f64::total_cmp);
        r[r.len() / 2]
    };
    let medians: Vec<f64> = rates.iter_mut().map(median).collect();
    for ((path, rates), median) in paths.iter().zip(&rates).zip(&medians) {
        let ratio = match paths.iter().position(|&p| p == SimdPath::Portable) {
            Some(i) => format!(", {:.2}× portable", median / medians[i]),
            None => String::new(),
        };
        println!(
            "  {:<9} fastest {:.0} steps/s, median {:.0} steps/s{ratio}",
            path.name(),
            rates[rates.len() - 1],
            median,
        );
    }
}
