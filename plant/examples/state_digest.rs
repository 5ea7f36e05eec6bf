//! Step a sail and print a digest of its state bits (to check that an optimisation of the
//! step leaves the result bit-identical, or to see how far it moves it):
//! `cargo run --release -p esail-plant --example state_digest -- [steps] [N] [elements per
//! main tether]`.
use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;

fn main() {
    let mut args = std::env::args().skip(1);
    let steps: u64 = args.next().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let mut cfg = SailConfig::default();
    if let Some(n) = args.next().and_then(|s| s.parse().ok()) {
        cfg.mesh.main_tethers = n;
    }
    if let Some(n) = args.next().and_then(|s| s.parse().ok()) {
        cfg.mesh.elements_per_main_tether = n;
    }
    let mut plant = Plant::new(&cfg).expect("sail");
    let input = ActuatorInput::safe(&cfg);
    for _ in 0..steps {
        plant.step(&input).expect("finite");
    }
    let mut pos = vec![DVec3::ZERO; plant.n_nodes()];
    plant.positions_rel_hub_m(&mut pos);
    let mut vel = vec![DVec3::ZERO; plant.n_nodes()];
    plant.velocities_rel_hub_m_s(&mut vel);
    // FNV-1a over the bits of every coordinate.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for v in pos.iter().chain(&vel) {
        for c in v.to_array() {
            hash = (hash ^ c.to_bits()).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    println!("{steps} steps: state digest {hash:016x}");
    let ru = cfg.mesh.elements_per_main_tether;
    println!(
        "remote unit 1 at {:?} m, velocity {:?} m/s",
        pos[ru], vel[ru]
    );
    println!("hub at {:?} m from the Sun", plant.hub_position_helio_m());
}
