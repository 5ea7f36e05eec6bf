//! physics.md 3.3 items 1-2: with no propulsion the `equilibrium` start stays an equilibrium
//! for an hour (adjacent angles, coplanarity, tensions, spin rate, orbit radius), the sail
//! angle drifts at the orbital rate, and the internal energy and angular momentum about the
//! centre of mass are conserved. Bounds of issue 2, not loosened.

use esail_plant::validation::{self, bounds};
use esail_plant::{Plant, SailConfig};

#[test]
fn one_hour_without_propulsion_keeps_the_equilibrium_and_the_invariants() {
    let run = validation::equilibrium_run(&SailConfig::default(), 3600.0, 10.0, |_| {}).unwrap();
    println!("{run:#?}");
    assert!(run.adjacent_dev_deg <= bounds::ADJACENT_DEG, "{run:?}");
    assert!(run.coplanarity_m <= bounds::COPLANARITY_M, "{run:?}");
    assert!(run.tension_rel <= bounds::TENSION_REL, "{run:?}");
    assert!(run.spin_rate_rel <= bounds::SPIN_RATE_REL, "{run:?}");
    assert!(run.orbit_radius_m <= bounds::ORBIT_RADIUS_M, "{run:?}");
    assert!(
        run.sail_drift_rel.abs() <= bounds::SAIL_DRIFT_REL,
        "{run:?}"
    );
    assert!(run.energy_rel <= bounds::INVARIANT_REL, "{run:?}");
    assert!(run.angular_momentum_rel <= bounds::INVARIANT_REL, "{run:?}");
    assert_eq!(run.slack_elements, 0);
}

#[test]
fn equilibrium_matches_the_independent_figures_of_physics_md() {
    // physics.md section 2: root tension ≈ 0.366 N (0.249 N without auxiliary tethers),
    // auxiliary tension ≈ 0.22 N, auxiliary tether stretched ≈ 4.6 %.
    let mut plant = Plant::new(&SailConfig::default()).unwrap();
    let report = plant.equilibrium_report().unwrap();
    assert!(report.residual_n <= 1e-10, "{report:?}");
    let d = plant.diagnostics();
    for t in &d.tension_main_root_n {
        assert!((t - 0.366).abs() < 0.001, "root tension {t}");
    }
    for t in &d.tension_aux_n {
        assert!((t - 0.22).abs() < 0.005, "aux tension {t}");
    }
    let ea_aux = 2.5e9 * std::f64::consts::PI * 2.462e-5f64.powi(2);
    let aux_strain = d.tension_aux_n[0] / ea_aux;
    assert!(
        (aux_strain - 0.046).abs() < 0.002,
        "aux strain {aux_strain}"
    );
    assert!(d.adjacent_dev_max_deg < 1e-9 && d.coplanarity_max_m < 1e-9);

    let mut cfg = SailConfig::default();
    cfg.mesh.aux_tethers = false;
    let mut free = Plant::new(&cfg).unwrap();
    let root = free.diagnostics().tension_main_root_n[0];
    assert!(
        (root - 0.249).abs() < 0.001,
        "root tension without aux {root}"
    );
}

#[test]
fn equilibrium_converges_on_other_meshes() {
    for (n, per_main, per_aux, aux) in [
        (4, 2, 1, true),
        (24, 10, 5, true),
        (48, 5, 3, true),
        (12, 20, 1, false),
    ] {
        let mut cfg = SailConfig::default();
        cfg.mesh.main_tethers = n;
        cfg.mesh.elements_per_main_tether = per_main;
        cfg.mesh.elements_per_aux_tether = per_aux;
        cfg.mesh.aux_tethers = aux;
        let plant = Plant::new(&cfg).unwrap();
        let r = plant.equilibrium_report().unwrap();
        assert!(r.residual_n <= 1e-10, "N={n} n_m={per_main}: {r:?}");
    }
}

#[test]
fn nominal_start_is_unstretched_and_then_stretches() {
    let mut cfg = SailConfig::default();
    cfg.initial.shape = esail_plant::config::InitialShape::Nominal;
    cfg.propulsion.model = esail_plant::config::ForceModelKind::None;
    let mut plant = Plant::new(&cfg).unwrap();
    assert!(plant.equilibrium_report().is_none());
    let d0 = plant.diagnostics();
    // Unstretched up to the round-off of the node positions (1e-12 m on 2 km elements).
    assert!(
        d0.tension_main_root_n.iter().all(|&t| t < 1e-9),
        "{:?}",
        d0.tension_main_root_n
    );
    assert!(d0.strain_energy_j < 1e-12, "{}", d0.strain_energy_j);
    let input = esail_plant::ActuatorInput::safe(&cfg);
    for _ in 0..2000 {
        plant.step(&input).unwrap();
    }
    // The centrifugal load stretches the tethers: a transient with strain energy.
    let d = plant.diagnostics();
    assert!(d.strain_energy_j > 0.0);
    assert!(
        d.tension_aux_n.iter().all(|&t| t > 0.0),
        "{:?}",
        d.tension_aux_n
    );
}
