//! Step the default sail for a fixed number of steps (for profilers): `cargo run --release
//! -p esail-plant --example profile_step -- [steps]`.
use esail_plant::{ActuatorInput, Plant, SailConfig};

fn main() {
    let steps: u64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let cfg = SailConfig::default();
    let mut plant = Plant::new(&cfg).expect("default sail");
    let input = ActuatorInput::safe(&cfg);
    let t = std::time::Instant::now();
    for _ in 0..steps {
        plant.step(&input).expect("finite");
    }
    let s = t.elapsed().as_secs_f64();
    println!("{steps} steps in {s:.3} s: {:.0} steps/s", steps as f64 / s);
}
