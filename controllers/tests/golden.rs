//! Golden input/output tests of every law.
//!
//! `golden/laws.json` holds a recorded estimate sequence (scenario 1 on the reduced-order
//! model under the SMC: 12 consecutive 1 s ticks, then 12 ticks half an hour apart, so the
//! laws with memory see both short and long steps) and, for each law configuration, the
//! commands it produced. It was generated once by `regenerate_golden` after the laws were
//! checked physically (the closed-loop tests of this crate). The test guards the laws'
//! arithmetic against unintended change: any edit that changes a command by more than a
//! relative 1e-9 (beyond last-ulp differences of libm) fails it. Regenerate only for an
//! intended change of a law, and say so in the commit:
//! `cargo test --release -p esail-controllers --test golden -- --ignored regenerate_golden`.

mod common;

use common::{Loop, setpoint_deg};
use esail_bus::{Command, Estimate, MAX_MAIN_TETHERS};
use esail_controllers::config::OpenLoopSegment;
use esail_controllers::{Actuation, LawConfig, law_by_name};
use esail_plant::reduced::ReducedPlantConfig;
use serde::{Deserialize, Serialize};

const PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/golden/laws.json");

#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct GoldenEstimate {
    sim_time_s: f64,
    valid: u32,
    spin_axis: [f64; 3],
    spin_rate_rad_s: f64,
    sail_angle_rad: f64,
    clock_angle_rad: f64,
    euler_rad: [f64; 3],
    euler_rate_rad_s: [f64; 3],
    ru_pos_rel_hub_m: Vec<[f64; 3]>,
    hub_pos_helio_m: [f64; 3],
}

impl GoldenEstimate {
    fn record(e: &Estimate) -> Self {
        GoldenEstimate {
            sim_time_s: e.header.sim_time_s,
            valid: e.valid,
            spin_axis: e.spin_axis,
            spin_rate_rad_s: e.spin_rate_rad_s,
            sail_angle_rad: e.sail_angle_rad,
            clock_angle_rad: e.clock_angle_rad,
            euler_rad: e.euler_rad,
            euler_rate_rad_s: e.euler_rate_rad_s,
            ru_pos_rel_hub_m: e.ru_pos_rel_hub_m[..e.n_main as usize].to_vec(),
            hub_pos_helio_m: e.hub_pos_helio_m,
        }
    }

    fn to_estimate(&self) -> Box<Estimate> {
        let mut e = Box::new(Estimate::zeroed());
        e.header.sim_time_s = self.sim_time_s;
        e.n_main = self.ru_pos_rel_hub_m.len() as u32;
        e.valid = self.valid;
        e.spin_axis = self.spin_axis;
        e.spin_rate_rad_s = self.spin_rate_rad_s;
        e.sail_angle_rad = self.sail_angle_rad;
        e.clock_angle_rad = self.clock_angle_rad;
        e.euler_rad = self.euler_rad;
        e.euler_rate_rad_s = self.euler_rate_rad_s;
        e.ru_pos_rel_hub_m[..self.ru_pos_rel_hub_m.len()].copy_from_slice(&self.ru_pos_rel_hub_m);
        e.hub_pos_helio_m = self.hub_pos_helio_m;
        e
    }
}

#[derive(Debug, Serialize, Deserialize, PartialEq)]
struct GoldenCommand {
    actuators: u32,
    saturated: u32,
    ru_force_n: Vec<[f64; 3]>,
    voltage_v: Vec<f64>,
    hub_torque_nm: [f64; 3],
}

#[derive(Debug, Serialize, Deserialize)]
struct GoldenCase {
    /// Label: law name and variant.
    case: String,
    commands: Vec<GoldenCommand>,
}

#[derive(Debug, Serialize, Deserialize)]
struct Golden {
    setpoint_sail_deg: f64,
    setpoint_clock_deg: f64,
    setpoint_spin_rate_rad_s: f64,
    estimates: Vec<GoldenEstimate>,
    cases: Vec<GoldenCase>,
}

/// The law configurations under guard.
fn cases() -> Vec<(String, &'static str, LawConfig)> {
    let thrust = LawConfig::default();
    let voltage = LawConfig {
        actuation: Actuation::Voltage,
        ..Default::default()
    };
    let mut boundary = LawConfig::default();
    boundary.smc.boundary_layer = 1e-6;
    boundary.smc.control_psi = false;
    let open = LawConfig {
        open_loop: vec![
            OpenLoopSegment {
                start_s: 0.0,
                normal_force_n: 0.001,
                ..Default::default()
            },
            OpenLoopSegment {
                start_s: 5.0,
                torque_sp_nm: Some([50.0, -20.0, 10.0]),
                ..Default::default()
            },
            OpenLoopSegment {
                start_s: 3600.0,
                voltage_v: Some(30e3),
                tangential_force_n: 0.002,
                ..Default::default()
            },
        ],
        ..Default::default()
    };
    let mut open_voltage = open.clone();
    open_voltage.actuation = Actuation::Voltage;
    vec![
        ("spin-rate".into(), "spin-rate", thrust.clone()),
        ("pd".into(), "pd", thrust.clone()),
        ("smc thrust".into(), "smc", thrust),
        ("smc voltage".into(), "smc", voltage),
        ("smc boundary layer, no psi".into(), "smc", boundary),
        ("open-loop thrust".into(), "open-loop", open),
        ("open-loop voltage".into(), "open-loop", open_voltage),
    ]
}

fn record_estimates() -> Vec<GoldenEstimate> {
    let law = law_by_name("smc", &LawConfig::default()).unwrap();
    let plant = ReducedPlantConfig {
        dt_s: 0.5,
        ..Default::default()
    };
    let mut lp = Loop::new(&plant, law, 2);
    let sp = setpoint_deg(55.0, 90.0);
    let mut out = Vec::new();
    for k in 0..(12 + 12 * 1800) {
        lp.tick(&sp);
        if k < 12 || (k - 12) % 1800 == 1799 {
            out.push(GoldenEstimate::record(&lp.estimate));
        }
    }
    assert_eq!(out.len(), 24);
    out
}

fn run_cases(estimates: &[GoldenEstimate], sp: &esail_controllers::Setpoint) -> Vec<GoldenCase> {
    cases()
        .into_iter()
        .map(|(case, name, cfg)| {
            let mut law = law_by_name(name, &cfg).unwrap();
            let mut cmd = Box::new(Command::zeroed());
            let commands = estimates
                .iter()
                .map(|g| {
                    law.compute(&g.to_estimate(), sp, &mut cmd);
                    let n = cmd.n_main as usize;
                    GoldenCommand {
                        actuators: cmd.actuators,
                        saturated: cmd.saturated,
                        ru_force_n: cmd.ru_force_n[..n].to_vec(),
                        voltage_v: cmd.voltage_v[..n].to_vec(),
                        hub_torque_nm: cmd.hub_torque_nm,
                    }
                })
                .collect();
            GoldenCase { case, commands }
        })
        .collect()
}

#[test]
#[ignore = "writes tests/golden/laws.json; run only for an intended change of a law"]
fn regenerate_golden() {
    let sp = setpoint_deg(55.0, 90.0);
    let estimates = record_estimates();
    let cases = run_cases(&estimates, &sp);
    let golden = Golden {
        setpoint_sail_deg: 55.0,
        setpoint_clock_deg: 90.0,
        setpoint_spin_rate_rad_s: sp.spin_rate_rad_s,
        estimates,
        cases,
    };
    std::fs::write(PATH, serde_json::to_string(&golden).unwrap()).unwrap();
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs()) + 1e-18
}

#[test]
fn laws_reproduce_the_golden_commands() {
    let text = std::fs::read_to_string(PATH).expect("golden file present");
    let golden: Golden = serde_json::from_str(&text).unwrap();
    let sp = esail_controllers::Setpoint {
        sail_angle_rad: golden.setpoint_sail_deg.to_radians(),
        clock_angle_rad: golden.setpoint_clock_deg.to_radians(),
        spin_rate_rad_s: golden.setpoint_spin_rate_rad_s,
    };
    assert_eq!(golden.estimates.len(), 24);
    let now = run_cases(&golden.estimates, &sp);
    assert_eq!(now.len(), golden.cases.len());
    let mut active = 0;
    for (new, old) in now.iter().zip(&golden.cases) {
        assert_eq!(new.case, old.case);
        for (k, (a, b)) in new.commands.iter().zip(&old.commands).enumerate() {
            let what = format!("{} tick {k}", new.case);
            assert_eq!(
                (a.actuators, a.saturated),
                (b.actuators, b.saturated),
                "{what}"
            );
            assert_eq!(a.ru_force_n.len(), b.ru_force_n.len(), "{what}");
            for (f, g) in a.ru_force_n.iter().zip(&b.ru_force_n) {
                assert!(
                    f.iter().zip(g).all(|(x, y)| close(*x, *y)),
                    "{what}: force {f:?} vs {g:?}"
                );
            }
            for (v, w) in a.voltage_v.iter().zip(&b.voltage_v) {
                assert!(close(*v, *w), "{what}: voltage {v} vs {w}");
            }
            assert!(
                a.hub_torque_nm
                    .iter()
                    .zip(&b.hub_torque_nm)
                    .all(|(x, y)| close(*x, *y)),
                "{what}"
            );
            active += (a.actuators != 0) as usize;
        }
    }
    assert!(active > 100, "the golden commands actually drive actuators");
    let _ = MAX_MAIN_TETHERS;
}
