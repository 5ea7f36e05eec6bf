//! Golden digests of the plant state: each model (lumped NPFEM, rigid hub, reduced) is stepped
//! a fixed number of steps with a fixed, non-trivial input, and a digest of every physical field
//! of the [`PlantState`] it writes is compared with the one stored in `tests/golden/digests.txt`.
//! A change in the physics, the stepper or the evaluation order cannot pass unnoticed.
//!
//! Every SIMD path without fused multiply-adds (`esail_plant::simd`) must write the same
//! digests; the opt-in `avx2-fma` path must stay within a documented round-off of that state.
//!
//! When a change of the state is intended, write the new digests and commit them with it:
//!
//! ```sh
//! ESAIL_BLESS_GOLDEN=1 cargo test --release -p esail-plant --test golden
//! ```

use esail_bus::PlantState;
use esail_plant::{ActuatorInput, Plant, SailConfig, SimdPath};
use glam::DVec3;

const DIGESTS_FILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/digests.txt");

/// The models, their sail files and the steps at which a digest is taken.
const CASES: [(&str, &str, &[u64]); 3] = [
    ("npfem", "default.toml", &[0, 1, 100, 2000]),
    ("rigid-hub", "rigid-hub.toml", &[0, 1, 100, 2000]),
    ("reduced", "reduced.toml", &[0, 1, 100, 2000]),
];

/// FNV-1a over the bits of the values fed to it.
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f64s(&mut self, vs: &[f64]) {
        vs.iter().for_each(|v| self.u64(v.to_bits()));
    }
    fn vecs(&mut self, vs: &[[f64; 3]]) {
        vs.iter().for_each(|v| self.f64s(v));
    }
}

/// Digest of every physical field the plant writes (not the header, counters or timing, which
/// the process fills).
fn digest(s: &PlantState) -> u64 {
    let (m, n) = (s.n_main as usize, s.n_nodes as usize);
    let mut h = Fnv::new();
    h.u64(u64::from(s.n_main) << 32 | u64::from(s.n_nodes));
    h.f64s(&[s.dt_s]);
    h.vecs(&[s.hub_pos_helio_m, s.hub_vel_helio_m_s]);
    h.vecs(&s.ru_pos_rel_hub_m[..m]);
    h.vecs(&s.ru_vel_rel_hub_m_s[..m]);
    h.vecs(&s.node_pos_rel_hub_m[..n]);
    h.vecs(&s.node_vel_rel_hub_m_s[..n]);
    h.f64s(&s.tension_main_root_n[..m]);
    h.f64s(&s.tension_aux_n[..m]);
    h.f64s(&s.voltage_applied_v[..m]);
    h.vecs(&s.ru_force_applied_n[..m]);
    h.vecs(&[s.hub_torque_applied_nm]);
    h.u64(u64::from(s.rigid_hub));
    h.vecs(&[s.hub_axis, s.hub_angular_velocity_hub_rad_s]);
    h.f64s(&[s.nutation_rad]);
    h.f64s(&s.libration_rad[..m]);
    h.vecs(&[
        s.centre_of_mass_m,
        s.centre_of_thrust_m,
        s.disturbance_torque_nm,
        s.tether_torque_nm,
        s.gravity_gradient_torque_nm,
        s.thrust_n,
        s.spin_axis_true,
        s.angular_momentum_internal_nms,
    ]);
    h.f64s(&[s.solar_wind_speed_m_s, s.energy_internal_j]);
    h.u64(u64::from(s.slack_elements));
    h.0
}

/// A fixed input that exercises every actuator: voltages differing by tether, a thrust at each
/// remote unit along a different direction, a hub torque (felt by the rigid hub only).
fn exercising_input(cfg: &SailConfig) -> ActuatorInput {
    let mut input = ActuatorInput::safe(cfg);
    let n = input.n_main();
    for (i, v) in input.voltage_v.iter_mut().enumerate() {
        *v = cfg.propulsion.voltage_v * (0.6 + 0.05 * i as f64);
    }
    for (i, f) in input.ru_force_n.iter_mut().enumerate() {
        let phase = std::f64::consts::TAU * i as f64 / n as f64;
        *f = DVec3::new(phase.cos(), phase.sin(), 0.5) * 0.004;
    }
    input.hub_torque_nm = DVec3::new(0.2, -0.1, 0.3);
    input
}

/// The plant of a sail file of `configs/sails`, on `simd` (or the default path).
fn plant_of(sail_file: &str, simd: Option<SimdPath>) -> (Plant, SailConfig) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/sails/");
    let cfg = SailConfig::from_toml_file(format!("{path}{sail_file}")).unwrap();
    let mut plant = Plant::new(&cfg).unwrap();
    if let Some(simd) = simd {
        plant.set_simd_path(simd).unwrap();
    }
    (plant, cfg)
}

/// `model step digest` lines of one model on `simd` (or the default path).
fn digests_of(
    model: &str,
    sail_file: &str,
    at_steps: &[u64],
    simd: Option<SimdPath>,
) -> Vec<String> {
    let (mut plant, cfg) = plant_of(sail_file, simd);
    let input = exercising_input(&cfg);
    let mut state = Box::new(PlantState::zeroed());
    let mut lines = Vec::new();
    let mut step = 0;
    for &at in at_steps {
        while step < at {
            plant.step(&input).unwrap();
            step += 1;
        }
        plant.write_state(&mut state);
        lines.push(format!("{model} {at} {:016x}", digest(&state)));
    }
    lines
}

#[test]
fn every_model_writes_the_golden_state() {
    let computed: Vec<String> = CASES
        .iter()
        .flat_map(|(model, file, at)| digests_of(model, file, at, None))
        .collect();
    if std::env::var_os("ESAIL_BLESS_GOLDEN").is_some() {
        let text = format!(
            "# model step digest: written by ESAIL_BLESS_GOLDEN=1 cargo test --release -p esail-plant --test golden\n{}\n",
            computed.join("\n")
        );
        std::fs::write(DIGESTS_FILE, text).unwrap();
        return;
    }
    let stored = std::fs::read_to_string(DIGESTS_FILE)
        .unwrap_or_else(|e| panic!("{DIGESTS_FILE}: {e} (write it with ESAIL_BLESS_GOLDEN=1)"));
    let stored: Vec<&str> = stored.lines().filter(|l| !l.starts_with('#')).collect();
    assert_eq!(stored.len(), computed.len(), "stored digests: {stored:?}");
    for (want, got) in stored.iter().zip(&computed) {
        assert_eq!(
            *want, got,
            "the plant state changed (first differing model and step); if intended, bless the \
             digests (see this file's docs)"
        );
    }
}

#[test]
fn the_digest_sees_a_one_bit_change() {
    let mut state = Box::new(PlantState::zeroed());
    state.n_main = 2;
    state.n_nodes = 3;
    let before = digest(&state);
    state.node_vel_rel_hub_m_s[2][1] = f64::from_bits(1);
    assert_ne!(before, digest(&state));
}

#[test]
fn every_bit_identical_simd_path_writes_the_same_state() {
    // The default path wrote the stored digests (above); the other paths must agree with it.
    let default: Vec<String> = CASES
        .iter()
        .flat_map(|(model, file, at)| digests_of(model, file, at, None))
        .collect();
    let paths: Vec<SimdPath> = SimdPath::supported()
        .into_iter()
        .filter(|p| p.is_bit_identical())
        .collect();
    assert!(paths.contains(&SimdPath::Portable), "{paths:?}");
    for path in paths {
        let computed: Vec<String> = CASES
            .iter()
            .flat_map(|(model, file, at)| digests_of(model, file, at, Some(path)))
            .collect();
        assert_eq!(computed, default, "SIMD path {path}");
    }
}

/// Largest difference of the `avx2-fma` state after 2000 steps (20 s) from the portable
/// path's, relative to the largest value of each field (positions, velocities, tensions).
/// Fused multiply-adds round once where the other paths round twice; the drift measured
/// (default sail and rigid hub, this file's input, Intel Xeon 2026-12-18): positions 1.9e-15,
/// velocities 3.0e-12, root tensions 3.9e-12 (the bound leaves a factor 25).
const FMA_STATE_BOUND: f64 = 1e-10;

#[test]
fn the_fma_path_stays_within_round_off_of_the_portable_state() {
    if !SimdPath::Avx2Fma.is_supported() {
        eprintln!("this CPU has no AVX2 and FMA: nothing to compare");
        return;
    }
    for (_, file, _) in &CASES[..2] {
        let mut states = [SimdPath::Portable, SimdPath::Avx2Fma].map(|path| {
            let (mut plant, cfg) = plant_of(file, Some(path));
            let input = exercising_input(&cfg);
            for _ in 0..2000 {
                plant.step(&input).unwrap();
            }
            let mut state = Box::new(PlantState::zeroed());
            plant.write_state(&mut state);
            state
        });
        let [portable, fma] = &mut states;
        let n = portable.n_nodes as usize;
        let fields: [(&str, Vec<f64>, Vec<f64>); 3] = [
            (
                "positions",
                portable.node_pos_rel_hub_m[..n].concat(),
                fma.node_pos_rel_hub_m[..n].concat(),
            ),
            (
                "velocities",
                portable.node_vel_rel_hub_m_s[..n].concat(),
                fma.node_vel_rel_hub_m_s[..n].concat(),
            ),
            (
                "root tensions",
                portable.tension_main_root_n.to_vec(),
                fma.tension_main_root_n.to_vec(),
            ),
        ];
        for (what, want, got) in fields {
            let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let worst = (want.iter().zip(&got))
                .map(|(a, b)| (a - b).abs() / scale)
                .fold(0.0, f64::max);
            println!("{file}: avx2-fma {what} within {worst:.1e} of the portable path's");
            assert!(worst <= FMA_STATE_BOUND, "{file}: {what} {worst:e} apart");
        }
    }
}
