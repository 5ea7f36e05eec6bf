//! Spin-rate control of the rigid-hub sail (physics.md §7, study section 6.4.2): the hub
//! torque τ = k_c (Ω_des − Ω_hub) about the hub axis (saturated at 0.01 N·m) spins up a
//! sail with 10 m tethers, but not one with 10 km tethers within 10 h; the hub together
//! with tangential remote-unit thrust F_i = k_t (Ω_des − Ω) (n × b_i)/|n × b_i| (0.01 N)
//! does. The laws are computed here (the plant crate does not depend on the controllers).
//!
//! CI runs short variants that assert the rates of change. The full 10 h runs, with the
//! table of the four tether lengths, are ignored by default:
//! `cargo test --release -p esail-plant --test rigid_hub_spin -- --ignored --nocapture`.
//! Measured (10 h each, Ω 0.004 → 0.0045 rad/s, settled = stays within 2 % from then on):
//! 10 m hub only k_c 2: settled at 4200 s; k_c 20: still swinging (0.004493 at 10 h,
//! settled from 34200 s); 100 m k_c 2: 0.0041605; k_c 20: settled at 34800 s; 1 km k_c 2:
//! 0.0040018, k_c 20: 0.0040179; 10 km k_c 2: 0.0040000, k_c 20: 0.0040001; 10 km hub +
//! units (10/10): settled at 12600 s.

use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;

const DESIRED_RAD_S: f64 = 0.0045;
const START_RAD_S: f64 = 0.004;
const CONTROL_EVERY_STEPS: u64 = 10; // 10 Hz control, 100 Hz plant

/// A rigid-hub sail with main tethers of `length_m`, meshed so that RK4 at 0.01 s is stable
/// (element mass against stiffness), without propulsion.
fn sail(length_m: f64) -> SailConfig {
    let per_main = if length_m <= 100.0 {
        1
    } else if length_m <= 1000.0 {
        2
    } else {
        5
    };
    let per_aux = if length_m <= 1000.0 { 1 } else { 3 };
    let text = format!(
        "model = \"rigid-hub\"\n[mesh]\nelements-per-main-tether = {per_main}\n\
         elements-per-aux-tether = {per_aux}\n[main-tether]\nlength-m = {length_m}\n\
         [propulsion]\nmodel = \"none\"\n"
    );
    SailConfig::from_toml_str(&text, "spin-control.toml").unwrap()
}

/// Sail spin rate about `axis` from the remote units, rad/s (Σ n·(b × v) / Σ |b⊥|²).
fn sail_spin_rate(plant: &Plant, axis: DVec3, pos: &mut [DVec3], vel: &mut [DVec3]) -> f64 {
    plant.positions_rel_hub_m(pos);
    plant.velocities_rel_hub_m_s(vel);
    let (mut num, mut den) = (0.0, 0.0);
    for t in 0..plant.n_main() {
        let ru = plant.model().unwrap().mesh.remote_unit(t);
        let b = pos[ru] - axis * axis.dot(pos[ru]);
        num += axis.dot(b.cross(vel[ru]));
        den += b.length_squared();
    }
    num / den
}

/// Gains: hub k_c (N·m per rad/s) and, if `Some`, remote-unit k_t (N per rad/s).
#[derive(Clone, Copy)]
struct Gains {
    hub: f64,
    remote_units: Option<f64>,
}

/// Run closed-loop for `duration_s`; returns (sail spin rate, hub spin rate) samples
/// every `sample_s`, starting at t = 0.
fn run(cfg: &SailConfig, gains: Gains, duration_s: f64, sample_s: f64) -> Vec<(f64, f64, f64)> {
    let mut plant = Plant::new(cfg).unwrap();
    let mut input = ActuatorInput::safe(cfg);
    let n_nodes = plant.n_nodes();
    let (mut pos, mut vel) = (vec![DVec3::ZERO; n_nodes], vec![DVec3::ZERO; n_nodes]);
    let limit_n = cfg.actuators.max_thrust_n;
    let limit_nm = cfg.actuators.max_hub_torque_nm;
    let steps = (duration_s / plant.dt_s()).round() as u64;
    let sample_every = (sample_s / plant.dt_s()).round() as u64;
    let mut samples = Vec::new();
    for k in 0..=steps {
        if k % CONTROL_EVERY_STEPS == 0 || k % sample_every == 0 {
            let axis = plant.spin_axis();
            let sail_rate = sail_spin_rate(&plant, axis, &mut pos, &mut vel);
            let hub_rate = plant.hub_angular_velocity_rad_s().unwrap().z;
            if k % sample_every == 0 {
                samples.push((plant.time_s(), sail_rate, hub_rate));
            }
            if k == steps {
                break;
            }
            if k % CONTROL_EVERY_STEPS == 0 {
                let hub_axis = plant.hub_axis().unwrap();
                let torque = (gains.hub * (DESIRED_RAD_S - hub_rate)).clamp(-limit_nm, limit_nm);
                input.hub_torque_nm = hub_axis * torque;
                if let Some(k_t) = gains.remote_units {
                    let thrust = (k_t * (DESIRED_RAD_S - sail_rate)).clamp(-limit_n, limit_n);
                    for t in 0..plant.n_main() {
                        let b = pos[plant.model().unwrap().mesh.remote_unit(t)];
                        input.ru_force_n[t] = axis.cross(b).normalize_or_zero() * thrust;
                    }
                }
            }
        }
        plant.step(&input).unwrap();
    }
    samples
}

const HUB_ONLY: Gains = Gains {
    hub: 20.0,
    remote_units: None,
};
const HUB_AND_UNITS: Gains = Gains {
    hub: 10.0,
    remote_units: Some(10.0),
};

/// The hub gain that damps the 10 m sail best. The hub holds its own rate; the sail hangs on
/// it through the tethers' soft torsional coupling (N T R_s (1 + R_s/L) ≈ 3.4e-3 N·m/rad
/// at 10 m, a ~2 h period against the sail's ~2200 kg·m²), and that mode is damped only
/// through the hub's compliance: best when k_c ≈ k_φ/ω ≈ 2.7. With k_c = 20 the sail still
/// swings by ±0.0002 rad/s after 4 h (see the ignored study below).
const HUB_GAIN_SHORT_TETHERS: f64 = 2.0;

#[test]
fn hub_torque_alone_spins_up_a_sail_with_10_m_tethers() {
    let gains = Gains {
        hub: HUB_GAIN_SHORT_TETHERS,
        remote_units: None,
    };
    let samples = run(&sail(10.0), gains, 7200.0, 600.0);
    let tolerance = 0.02 * (DESIRED_RAD_S - START_RAD_S);
    for &(t, sail_rate, hub_rate) in samples.iter().filter(|s| s.0 >= 5400.0) {
        assert!(
            (DESIRED_RAD_S - sail_rate).abs() < tolerance,
            "sail at {sail_rate} rad/s at {t} s: {samples:?}"
        );
        assert!(
            (DESIRED_RAD_S - hub_rate).abs() < tolerance,
            "hub at {hub_rate} at {t} s"
        );
    }
}

/// Rate of change of the sail's spin rate over the last half of `samples`, rad/s².
fn late_slope(samples: &[(f64, f64, f64)]) -> f64 {
    let (a, b) = (samples[samples.len() / 2], samples[samples.len() - 1]);
    (b.1 - a.1) / (b.0 - a.0)
}

#[test]
fn hub_torque_alone_cannot_spin_up_10_km_tethers_in_10_h_but_hub_and_units_can() {
    let cfg = sail(10_000.0);
    let hub_only = run(&cfg, HUB_ONLY, 300.0, 30.0);
    let with_units = run(&cfg, HUB_AND_UNITS, 300.0, 30.0);
    let needed = DESIRED_RAD_S - START_RAD_S;
    let ten_hours_s = 36_000.0;
    // Hub only: the saturated 0.01 N·m against the ~3.5e9 kg·m² of the sail gives
    // ~3e-12 rad/s²; the hub stays locked to the tethers (it cannot run ahead).
    let slope_hub = late_slope(&hub_only);
    let gain_in_10_h = slope_hub * ten_hours_s;
    assert!(
        slope_hub > 0.0,
        "hub torque does not spin the sail up: {hub_only:?}"
    );
    assert!(
        gain_in_10_h < 0.01 * needed,
        "hub only gains {gain_in_10_h:e} rad/s in 10 h"
    );
    // Nor can the hub itself run ahead: the tethers' torsional stiffness at the rim
    // (N T R_s ≈ 4.4 N·m/rad) holds it within a few % of the way.
    for &(_, _, hub_rate) in &hub_only {
        assert!(
            hub_rate - START_RAD_S < 0.2 * needed,
            "hub at {hub_rate} rad/s"
        );
    }
    // Hub and remote units: ~600 N·m, the remaining error closes within hours.
    let slope_units = late_slope(&with_units);
    let time_to_close_s = needed / slope_units;
    assert!(
        time_to_close_s < 0.25 * ten_hours_s,
        "hub and units would need {time_to_close_s} s: {with_units:?}"
    );
    assert!(slope_units > 1e3 * slope_hub);
}

/// The study's experiment in full (10 h simulated per case): prints the spin rates reached.
#[test]
#[ignore = "10 h simulated per case (several minutes); run with --ignored --nocapture"]
fn spin_control_study_four_tether_lengths_for_10_h() {
    let hours = 10.0;
    let mut reached = Vec::new();
    let hub = |k: f64| Gains {
        hub: k,
        remote_units: None,
    };
    let mut cases = Vec::new();
    for length_m in [10.0, 100.0, 1000.0, 10_000.0] {
        cases.push((length_m, hub(HUB_GAIN_SHORT_TETHERS), "hub only, k_c 2"));
        cases.push((length_m, hub(20.0), "hub only, k_c 20"));
    }
    cases.push((10_000.0, HUB_AND_UNITS, "hub + units, 10/10"));
    for (length_m, gains, label) in cases {
        let samples = run(&sail(length_m), gains, hours * 3600.0, 600.0);
        // Settled: from the first sample after which every sample stays within 2 %.
        let tolerance = 0.02 * (DESIRED_RAD_S - START_RAD_S);
        let outside = samples
            .iter()
            .rposition(|s| (DESIRED_RAD_S - s.1).abs() >= tolerance);
        let within = match outside {
            None => Some(0.0),
            Some(i) if i + 1 < samples.len() => Some(samples[i + 1].0),
            Some(_) => None,
        };
        let &(_, sail_rate, hub_rate) = samples.last().unwrap();
        println!(
            "L = {length_m:>6} m, {label:<18}: sail {sail_rate:.7} rad/s, hub {hub_rate:.7} rad/s \
             after {hours} h; settled within 2 % of 0.0045 from t = {within:?} s"
        );
        reached.push((length_m, label, within));
    }
    assert!(reached[0].2.is_some(), "10 m, hub only, k_c 2");
    assert!(
        reached[6].2.is_none() && reached[7].2.is_none(),
        "10 km, hub only"
    );
    assert!(reached[8].2.is_some(), "10 km, hub + units");
}
