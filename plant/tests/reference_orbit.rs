//! The precision scheme of physics.md "Numerical precision": node positions relative to a
//! reference orbit, re-centred on the hub now and then. Re-centring must not change the
//! dynamics beyond round-off, and the lumped mass matrix option must also start in its own
//! equilibrium.

use esail_plant::config::{ForceModelKind, MassMatrixKind};
use esail_plant::{ActuatorInput, Plant, SailConfig};

fn run(cfg: &SailConfig, steps: u32) -> Plant {
    let mut plant = Plant::new(cfg).unwrap();
    let mut input = ActuatorInput::safe(cfg);
    // Thrust on every remote unit along the spin axis pushes the sail off the reference orbit.
    let axis = plant.spin_axis();
    input.ru_force_n.iter_mut().for_each(|f| *f = axis * 0.01);
    for _ in 0..steps {
        plant.step(&input).unwrap();
    }
    plant
}

#[test]
fn recentring_the_reference_does_not_change_the_motion() {
    let mut often = SailConfig::default();
    often.integrator.recenter_distance_m = 0.01;
    let mut never = SailConfig::default();
    never.integrator.recenter_distance_m = 1e9;
    let steps = 30_000; // 300 s: the hub moves ~1 m under 0.12 N of thrust
    let (mut a, mut b) = (run(&often, steps), run(&never, steps));
    assert!(
        a.recenterings() >= 5,
        "re-centred {} times",
        a.recenterings()
    );
    assert_eq!(b.recenterings(), 0);
    let (da, db) = (a.diagnostics(), b.diagnostics());
    let moved =
        (a.hub_position_helio_m() - Plant::new(&often).unwrap().hub_position_helio_m()).length();
    assert!(moved > 1.0, "the hub left the reference orbit by {moved} m");
    assert!((a.hub_position_helio_m() - b.hub_position_helio_m()).length() < 1e-4);
    for (ta, tb) in da.tension_main_root_n.iter().zip(&db.tension_main_root_n) {
        assert!((ta / tb - 1.0).abs() < 1e-9, "{ta} vs {tb}");
    }
    assert!((da.energy_internal_j / db.energy_internal_j - 1.0).abs() < 1e-11);
    let mut pa = vec![glam::DVec3::ZERO; a.n_nodes()];
    let mut pb = pa.clone();
    a.positions_rel_hub_m(&mut pa);
    b.positions_rel_hub_m(&mut pb);
    for (x, y) in pa.iter().zip(&pb) {
        assert!((*x - *y).length() < 1e-7, "{x} vs {y}");
    }
}

#[test]
fn lumped_mass_matrix_starts_in_its_own_equilibrium() {
    let mut cfg = SailConfig::default();
    cfg.mesh.mass_matrix = MassMatrixKind::Lumped;
    cfg.propulsion.model = ForceModelKind::None;
    let mut plant = Plant::new(&cfg).unwrap();
    assert!(plant.equilibrium_report().unwrap().residual_n <= 1e-10);
    let t0 = plant.diagnostics().tension_main_root_n[0];
    let input = ActuatorInput::safe(&cfg);
    for _ in 0..20_000 {
        plant.step(&input).unwrap();
    }
    let d = plant.diagnostics();
    assert!(
        (d.tension_main_root_n[0] / t0 - 1.0).abs() < 1e-7,
        "{} vs {t0}",
        d.tension_main_root_n[0]
    );
    // The consistent and lumped equilibria differ (the ring's inertia is distributed
    // differently), which is why the equilibrium must use the dynamics' own matrix.
    let consistent = Plant::new(&SailConfig::default())
        .unwrap()
        .diagnostics()
        .tension_main_root_n[0];
    assert!((consistent - t0).abs() > 1e-6);
}
