//! Step the default sail (for profilers and quick timing on a busy machine):
//! `cargo run --release -p esail-plant --example profile_step -- [steps] [batches] [N]
//! [elements per main tether] [npfem | rigid-hub]`.
//! Prints steps/s of the fastest and of the median batch (the fastest batch is the best
//! estimate of an idle core when other work shares the machine).
use esail_plant::{ActuatorInput, Plant, SailConfig};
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
    let mut plant = Plant::new(&cfg).expect("default sail");
    let input = ActuatorInput::safe(&cfg);
    let mut rates: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..steps {
                plant.step(&input).expect("finite");
            }
            steps as f64 / t.elapsed().as_secs_f64()
        })
        .collect();
    rates.sort_by(f64::total_cmp);
    println!(
        "N = {}, {} elements per main tether, {} nodes; {batches} batches of {steps} steps:",
        cfg.mesh.main_tethers,
        cfg.mesh.elements_per_main_tether,
        plant.n_nodes(),
    );
    println!(
        "  fastest {:.0} steps/s, median {:.0} steps/s",
        rates[rates.len() - 1],
        rates[rates.len() / 2]
    );
}
