//! The design of the shipped Table 7-4 config, checked: re-integrated open loop with the
//! independent Dormand–Prince 8(5,3) from its CSV (final radius within 1e-4 au and velocity
//! within 1 m/s of Mars' circular orbit), twice the steps and a second path (continuation in
//! a_c from another sail) agree on the transfer time within 0.1 %, the Hamiltonian is constant,
//! the attitude respects its bound, and a design is deterministic.

use esail_trajectory::check::fly_open_loop;
use esail_trajectory::config::DesignConfig;
use esail_trajectory::design::{Design, design};
use esail_trajectory::guidance::Guidance;
use esail_trajectory::indirect::{self, Problem};

fn shipped(name: &str) -> DesignConfig {
    let path = format!(
        "{}/../configs/trajectories/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap();
    DesignConfig::parse(&path, &text).unwrap()
}

#[test]
fn table_7_4_design_passes_the_open_loop_check_and_agrees_with_refinement_and_continuation() {
    let config = shipped("earth-mars-table-7-4");
    let p = config.problem();
    let start = indirect::solve(
        &p,
        config.max_transfer_time(),
        &config.shooting,
        config.starts,
    )
    .expect("the Table 7-4 transfer converges");
    let d = Design::from_solution(&config, &p, &start);
    eprintln!(
        "a_c {:.4} mm/s², t_f {:.3} d, arcs {:?}, max |alpha| thrusting {:.2}°, H span {:.1e}",
        d.characteristic_acceleration_mm_s2,
        d.transfer_time_days,
        d.arcs,
        d.max_abs_alpha_thrust_deg,
        d.hamiltonian_span
    );
    // The physics of the answer, loosely (the exact figures are in docs/trajectory.md).
    assert!((400.0..700.0).contains(&d.transfer_time_days));
    assert_eq!(d.arcs.iter().map(|a| a.tau).collect::<Vec<_>>(), [1, 0, 1]);
    assert!(d.max_abs_alpha_deg <= 70.0 + 1e-9);
    assert!(
        d.hamiltonian_span < 1e-9,
        "H varies by {}",
        d.hamiltonian_span
    );
    assert!(d.solver_radius_miss_au.abs() < 1e-8 && d.solver_velocity_miss_m_s < 1e-3);

    // The independent check flies the file as written.
    let guidance = Guidance::from_csv(&d.to_csv()).unwrap();
    let check = fly_open_loop(&guidance, config.thrust, 1.0, 1.524).unwrap();
    eprintln!("open loop: {check:?}");
    assert!(check.radius_error_au.abs() < 1e-4, "{check:?}");
    assert!(check.velocity_error_m_s < 1.0, "{check:?}");
    assert!(check.passed);

    // Twice the steps: the same transfer time within 0.1 % (here far better).
    let p = config.problem();
    let mut fine = config.shooting;
    fine.steps *= 2;
    let start = indirect::solve(
        &p,
        config.max_transfer_time(),
        &config.shooting,
        config.starts,
    )
    .unwrap();
    let refined = indirect::shoot(&p, start.unknowns, &fine).unwrap();
    let t_ref = refined.transfer_time() * indirect::time_unit_s() / 86400.0;
    assert!(((t_ref - d.transfer_time_days) / d.transfer_time_days).abs() < 1e-3);
    assert!(((t_ref - d.transfer_time_days) / d.transfer_time_days).abs() < 1e-6);

    // A second path: solve a 1.5 mm/s² sail from its own scan, continue in a_c down to this
    // one; it must land on the same extremal.
    let strong = Problem {
        acceleration: p.acceleration * 1.4,
        ..p
    };
    let s = indirect::solve(
        &strong,
        config.max_transfer_time(),
        &config.shooting,
        config.starts,
    )
    .unwrap();
    let continued =
        indirect::continuation(|w| indirect::blend(&strong, &p, w), &s, 8, &config.shooting)
            .unwrap();
    let t_cont = continued.transfer_time() * indirect::time_unit_s() / 86400.0;
    eprintln!("refined {t_ref:.6} d, continued {t_cont:.6} d");
    assert!(((t_cont - d.transfer_time_days) / d.transfer_time_days).abs() < 1e-3);
}

#[test]
fn the_design_is_deterministic_and_its_outputs_agree() {
    let config = shipped("earth-mars-ac-1.5");
    let a = design(&config).unwrap();
    let b = design(&config).unwrap();
    assert_eq!(a.to_csv(), b.to_csv());
    assert_eq!(a.to_json(), b.to_json());
    let json: serde_json::Value = serde_json::from_str(&a.to_json()).unwrap();
    assert_eq!(json["samples"].as_array().unwrap().len(), a.samples.len());
    assert_eq!(
        json["transfer_time_days"].as_f64().unwrap(),
        a.transfer_time_days
    );
    // Both ends of the CSV: departure on Earth's circle, arrival on Mars'.
    let g = Guidance::from_csv(&a.to_csv()).unwrap();
    assert!((g.first().radius_au() - 1.0).abs() < 1e-12);
    let last = a.samples.last().unwrap();
    assert!((last.radius_au() - 1.524).abs() < 1e-8);
    assert!((g.end_s() / 86400.0 - a.transfer_time_days).abs() < 1e-9);
    // More thrust, a shorter transfer than the study's sail.
    assert!(a.transfer_time_days < 500.0);
}

#[test]
fn a_weaker_sail_takes_longer_and_the_open_loop_check_sees_a_wrong_sail() {
    let strong = shipped("earth-mars-ac-1.5");
    let d = design(&strong).unwrap();
    let weak = shipped("earth-mars-ac-1.0");
    let dw = design(&weak).unwrap();
    assert!(dw.transfer_time_days > d.transfer_time_days + 10.0);
    // The same guidance flown by a sail 1 % weaker misses Mars' orbit: the check can fail.
    let g = Guidance::from_csv(&d.to_csv()).unwrap();
    let mut thrust = strong.thrust;
    thrust.characteristic_acceleration_m_s2 *= 0.99;
    let c = fly_open_loop(&g, thrust, 1.0, 1.524).unwrap();
    assert!(!c.passed, "{c:?}");
    // ...by a plausible amount (a sail 1 % weaker ends short of the target, not lost).
    assert!(
        c.radius_error_au < -1e-4 && c.radius_error_au > -0.05,
        "{c:?}"
    );
}

#[test]
fn a_tighter_attitude_bound_binds_and_lengthens_the_transfer() {
    // With α_max = 70° the bound never binds: thrusting needs cos 2α > −1/3 (α < 54.74°,
    // where the cone of thrust directions is widest). At 50° it binds and costs time. (At
    // 40° the shooting does not converge yet: docs/trajectory.md, limits.)
    let free = shipped("earth-mars-ac-1.5");
    let d_free = design(&free).unwrap();
    assert!(d_free.max_abs_alpha_thrust_deg < 54.74 + 1e-6);
    assert_eq!(d_free.thrust_time_on_bound_fraction, 0.0);
    let path = "tight.toml";
    let text = std::fs::read_to_string(format!(
        "{}/../configs/trajectories/earth-mars-ac-1.5.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap()
    .replace("max-sail-angle-deg = 70.0", "max-sail-angle-deg = 50.0");
    let tight = DesignConfig::parse(path, &text).unwrap();
    let d = design(&tight).unwrap();
    eprintln!(
        "50°: {:.2} d, on the bound {:.1} % of the thrust time",
        d.transfer_time_days,
        100.0 * d.thrust_time_on_bound_fraction
    );
    assert!(d.max_abs_alpha_deg <= 50.0 + 1e-12);
    assert!(d.thrust_time_on_bound_fraction > 0.01);
    assert!(d.transfer_time_days > d_free.transfer_time_days + 1.0);
    let g = Guidance::from_csv(&d.to_csv()).unwrap();
    assert!(fly_open_loop(&g, tight.thrust, 1.0, 1.524).unwrap().passed);
}

#[test]
fn the_weakest_shipped_sail_is_the_same_extremal_by_scan_and_by_continuation() {
    // a_c = 0.5 mm/s²: the transfer time grows steeply below 0.6 mm/s² (609 d there); the
    // scan's answer is the end of the family continued down from 0.6 mm/s².
    let config = shipped("earth-mars-ac-0.5");
    let d = design(&config).unwrap();
    let p = config.problem();
    let from = Problem {
        acceleration: p.acceleration * 1.2,
        ..p
    };
    let s = indirect::solve(
        &from,
        config.max_transfer_time(),
        &config.shooting,
        config.starts,
    )
    .unwrap();
    let t_from = s.transfer_time() * indirect::time_unit_s() / 86400.0;
    let c = indirect::continuation(|w| indirect::blend(&from, &p, w), &s, 20, &config.shooting)
        .unwrap();
    let t_cont = c.transfer_time() * indirect::time_unit_s() / 86400.0;
    eprintln!(
        "0.6: {t_from:.2} d; 0.5: scan {:.2} d, continued {t_cont:.2} d",
        d.transfer_time_days
    );
    assert!(t_from < d.transfer_time_days - 50.0);
    assert!(((t_cont - d.transfer_time_days) / d.transfer_time_days).abs() < 1e-3);
}
