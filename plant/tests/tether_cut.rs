//! A severed main tether (`Plant::cut_tether`, the `tether-cut` event): the element carries no
//! force for good, the tether's voltage is off, the system's internal energy and angular
//! momentum stay conserved after the cut (internal forces only, no damping), and what lies
//! outward of the cut flies free without auxiliary tethers but stays held by the ring with them.

use esail_plant::{ActuatorInput, Plant, SailConfig};
use glam::DVec3;

/// The default sail (12 tethers of 10 km, 5 elements each), uncharged, with or without the
/// auxiliary ring.
fn sail(aux: bool) -> SailConfig {
    let text = format!("[mesh]\naux-tethers = {aux}\n[propulsion]\nmodel = \"none\"\n");
    SailConfig::from_toml_str(&text, std::path::Path::new("tether-cut-test.toml")).unwrap()
}

fn internal(plant: &Plant) -> (f64, DVec3) {
    let n = plant.n_nodes();
    let (mut pos, mut vel) = (vec![DVec3::ZERO; n], vec![DVec3::ZERO; n]);
    plant.positions_rel_hub_m(&mut pos);
    plant.velocities_rel_hub_m_s(&mut vel);
    let inv = plant.model().unwrap().invariants(&pos, &vel);
    (inv.energy_j(), inv.angular_momentum_nms)
}

/// Run `seconds` after cutting tether 0 at its root element; the cut element's largest
/// tension, the relative drifts of energy and angular momentum after the cut, and the remote
/// unit's distance from the hub (over the tether length) at the end and at its largest.
fn cut_and_run(aux: bool, seconds: f64) -> (f64, f64, f64, f64, f64) {
    let cfg = sail(aux);
    let mut plant = Plant::new(&cfg).unwrap();
    let input = ActuatorInput::safe(&cfg);
    plant.step(&input).unwrap();
    plant.cut_tether(0, 0).unwrap();
    plant.step(&input).unwrap();
    let (e0, h0) = internal(&plant);
    let steps = (seconds / cfg.integrator.dt_s) as usize;
    let mut cut_tension: f64 = 0.0;
    let mut ru = vec![DVec3::ZERO; plant.n_main()];
    let mut widest: f64 = 0.0;
    let l = cfg.main_tether.length_m;
    for k in 0..steps {
        plant.step(&input).unwrap();
        if k % 100 == 0 {
            // The root tension of tether 0 is that of the cut element.
            let d = plant.diagnostics();
            cut_tension = cut_tension.max(d.tension_main_root_n[0].abs());
            plant.remote_units_rel_hub_m(&mut ru);
            widest = widest.max(ru[0].length() / l);
        }
    }
    let (e1, h1) = internal(&plant);
    plant.remote_units_rel_hub_m(&mut ru);
    (
        cut_tension,
        (e1 - e0).abs() / e0.abs(),
        (h1 - h0).length() / h0.length(),
        ru[0].length() / l,
        widest,
    )
}

#[test]
fn without_the_ring_the_outer_part_flies_free() {
    let (tension, de, dh, reach, _) = cut_and_run(false, 1500.0);
    assert_eq!(tension, 0.0, "the cut element carries no force");
    assert!(de < 1e-6, "energy drift {de:e} after the cut");
    assert!(dh < 1e-6, "angular momentum drift {dh:e} after the cut");
    // Released at Ω L = 40 m/s tangentially, the remote unit is ~60 km out after 1500 s.
    assert!(reach > 5.0, "remote unit at {reach} L after 1500 s");
}

#[test]
fn with_the_ring_the_outer_part_stays_held() {
    let (tension, de, dh, reach, widest) = cut_and_run(true, 1500.0);
    assert_eq!(tension, 0.0);
    assert!(de < 1e-6, "energy drift {de:e} after the cut");
    assert!(dh < 1e-6, "angular momentum drift {dh:e} after the cut");
    // The compliant ring (E A = 4.76 N) stretches: the unit swings out to about 1.46 L and
    // back (measured: 1.2 to 1.46 L over an hour), but stays held.
    assert!(widest < 1.6, "remote unit out to {widest} L");
    assert!(
        reach > 1.0,
        "remote unit at {reach} L: still pulled outward, not inward"
    );
}

#[test]
fn a_cut_tether_has_no_voltage_and_clear_faults_does_not_mend_it() {
    let mut cfg = sail(true);
    cfg.propulsion.model = esail_plant::config::ForceModelKind::Simplified;
    let mut plant = Plant::new(&cfg).unwrap();
    plant.cut_tether(3, 2).unwrap();
    plant.faults_mut().clear();
    let input = ActuatorInput::safe(&cfg);
    plant.step(&input).unwrap();
    let applied = plant.applied_input();
    assert_eq!(applied.voltage_v[3], 0.0);
    assert_eq!(applied.voltage_v[2], input.voltage_v[2]);
    assert_eq!(plant.faults().tether_cut[3], Some(2));
}

#[test]
fn cuts_the_model_cannot_make_are_refused() {
    let cfg = sail(true);
    let mut plant = Plant::new(&cfg).unwrap();
    for (tether, element) in [(12, 0), (0, 5)] {
        let e = plant.cut_tether(tether, element).unwrap_err().to_string();
        assert!(e.contains("12 main tethers of 5 elements"), "{e}");
    }
    let mut hub = cfg.clone();
    hub.model = esail_plant::config::PlantModel::RigidHub;
    let e = Plant::new(&hub)
        .unwrap()
        .cut_tether(0, 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("npfem"), "{e}");
}
