//! `model = "reduced"` behind [`esail_plant::Plant`]: the sail file's translation, the faults
//! and the applied input kept by the plant, the wind override, the refusal of a bad setting,
//! and what the NPFEM-only methods give for the rigid disc.

use esail_bus::PlantState;
use esail_plant::math::AU_M;
use esail_plant::reduced::{ReducedPlant, ReducedPlantConfig, ReducedWarning};
use esail_plant::{ActuatorInput, Plant, PlantError, SailConfig};
use glam::DVec3;

fn reduced_sail(extra: &str) -> SailConfig {
    let text = format!(
        "model = \"reduced\"\n[initial]\nsail-angle-deg = 30.0\nclock-angle-deg = 90.0\n\
         [propulsion]\nmodel = \"none\"\n[integrator]\ndt-s = 0.1\n{extra}"
    );
    SailConfig::from_toml_str(&text, "reduced.rs").unwrap()
}

fn input_with_force(cfg: &SailConfig, force_n: DVec3) -> ActuatorInput {
    let mut input = ActuatorInput::safe(cfg);
    input.ru_force_n.iter_mut().for_each(|f| *f = force_n);
    input
}

#[test]
fn reduced_model_takes_the_sail_file_geometry_and_initial_attitude() {
    let cfg = reduced_sail("[mesh]\nmain-tethers = 8\n");
    let mut plant = Plant::new(&cfg).unwrap();
    assert!(plant.reduced().is_some() && plant.model().is_none());
    assert_eq!(plant.dt_s(), 0.1);
    assert!(plant.warnings().is_empty(), "{:?}", plant.warnings());
    let mut state = Box::new(PlantState::zeroed());
    plant.write_state(&mut state);
    assert_eq!((state.n_main, state.n_nodes), (8, 9));
    assert_eq!(plant.n_nodes(), 9);
    for b in &state.ru_pos_rel_hub_m[..8] {
        let l = DVec3::from_array(*b).length();
        assert!((l - cfg.main_tether.length_m).abs() < 1e-6, "lever {l} m");
    }
    let c_s_o =
        esail_geometry::frames::orbital_frame(DVec3::from_array(state.hub_pos_helio_m)).unwrap();
    let axis = c_s_o.transpose() * DVec3::from_array(state.spin_axis_true);
    let (a, d) = esail_geometry::frames::sail_clock_from_axis(axis);
    assert!((a.to_degrees() - 30.0).abs() < 1e-9, "sail angle {a}");
    assert!((d.to_degrees() - 90.0).abs() < 1e-9, "clock angle {d}");
    // The orbit radius of the file (1 au by default).
    let r = DVec3::from_array(state.hub_pos_helio_m).length();
    assert!((r / AU_M - 1.0).abs() < 1e-12, "orbit {r} m");
}

#[test]
fn the_plant_is_the_reduced_plant_of_the_translated_config() {
    let cfg = reduced_sail("");
    let mut plant = Plant::new(&cfg).unwrap();
    let mut alone = ReducedPlant::new(&ReducedPlantConfig::from_sail(&cfg).0).unwrap();
    let input = input_with_force(&cfg, DVec3::new(0.0, 0.0, 0.004));
    let a = &input;
    alone.set_input(&a.ru_force_n, &a.voltage_v, a.hub_torque_nm);
    for _ in 0..50 {
        plant.step(&input).unwrap();
        alone.step().unwrap();
    }
    let (mut by_plant, mut by_alone) = (
        Box::new(PlantState::zeroed()),
        Box::new(PlantState::zeroed()),
    );
    plant.write_state(&mut by_plant);
    alone.write_physical_state(&mut by_alone);
    assert_eq!(by_plant.node_pos_rel_hub_m, by_alone.node_pos_rel_hub_m);
    assert_eq!(by_plant.spin_axis_true, by_alone.spin_axis_true);
    assert_eq!(plant.reduced().unwrap().euler(), alone.euler());
}

#[test]
fn failed_thrusters_give_no_force_and_stuck_voltages_hold() {
    let cfg = reduced_sail("");
    let mut plant = Plant::new(&cfg).unwrap();
    plant.faults_mut().thruster_failed[3] = true;
    plant.faults_mut().voltage_stuck_v[5] = Some(7_000.0);
    let input = input_with_force(&cfg, DVec3::new(0.0, 0.0, 0.005));
    plant.step(&input).unwrap();
    assert_eq!(plant.applied_input().ru_force_n[3], DVec3::ZERO);
    let mut state = Box::new(PlantState::zeroed());
    plant.write_state(&mut state);
    assert_eq!(state.ru_force_applied_n[3], [0.0; 3]);
    assert_eq!(state.ru_force_applied_n[4], [0.0, 0.0, 0.005]);
    assert_eq!(state.voltage_applied_v[5], 7_000.0);
    assert_eq!(state.voltage_applied_v[4], cfg.propulsion.voltage_v);
    plant.faults_mut().clear();
    plant.step(&input).unwrap();
    plant.write_state(&mut state);
    assert_eq!(state.ru_force_applied_n[3], [0.0, 0.0, 0.005]);
}

#[test]
fn solar_wind_override_sets_and_clears_the_speed() {
    let cfg = reduced_sail("");
    let mut plant = Plant::new(&cfg).unwrap();
    let mut state = Box::new(PlantState::zeroed());
    plant.set_solar_wind_override(Some(650e3));
    plant.write_state(&mut state);
    assert_eq!(state.solar_wind_speed_m_s, 650e3);
    assert_eq!(plant.solar_wind_speed_m_s(), 650e3);
    plant.set_solar_wind_override(None);
    plant.write_state(&mut state);
    assert_eq!(state.solar_wind_speed_m_s, cfg.solar_wind.speed_m_s);
}

#[test]
fn a_bad_reduced_setting_is_an_error_naming_the_model() {
    // Euler rates are singular at θ = ±90°: the reduced plant refuses that attitude.
    let cfg = SailConfig::from_toml_str(
        "model = \"reduced\"\n[initial]\nsail-angle-deg = 90.0\nclock-angle-deg = 0.0\n",
        "reduced.rs",
    )
    .unwrap();
    let err = Plant::new(&cfg).expect_err("refused");
    assert!(matches!(err, PlantError::Reduced(_)), "{err:?}");
    assert!(err.to_string().contains("reduced"), "{err}");
}

#[test]
fn unsupported_settings_are_returned_as_warnings() {
    let text = "model = \"reduced\"\n[initial]\nconing-deg = 1.0\n[propulsion]\nmodel = \"pic\"\n\
                [solar-wind]\nprofile = \"steps\"\nsteps = [{ from-s = 0.0, speed-m-s = 4e5 }]\n";
    let cfg = SailConfig::from_toml_str(text, "reduced.rs").unwrap();
    let plant = Plant::new(&cfg).unwrap();
    assert_eq!(
        plant.warnings(),
        [
            ReducedWarning::PicReplacedBySimplified,
            ReducedWarning::WindProfileIgnored,
            ReducedWarning::SpinPhaseAndConingIgnored,
        ]
    );
    assert!(plant.warnings()[0].to_string().contains("simplified"));
    // The NPFEM models have none.
    let npfem = Plant::new(&reduced_sail("").clone_with_model("npfem")).unwrap();
    assert!(npfem.warnings().is_empty());
}

trait WithModel {
    fn clone_with_model(&self, model: &str) -> SailConfig;
}

impl WithModel for SailConfig {
    fn clone_with_model(&self, model: &str) -> SailConfig {
        let mut cfg = self.clone();
        cfg.model = match model {
            "npfem" => esail_plant::config::PlantModel::Npfem,
            _ => esail_plant::config::PlantModel::RigidHub,
        };
        cfg.mesh.elements_per_main_tether = 2;
        cfg.mesh.elements_per_aux_tether = 1;
        cfg
    }
}

#[test]
fn npfem_only_methods_give_the_rigid_disc_equivalent_or_none() {
    let cfg = reduced_sail("[mesh]\nmain-tethers = 6\n");
    let mut plant = Plant::new(&cfg).unwrap();
    plant.step(&ActuatorInput::safe(&cfg)).unwrap();
    assert!(plant.equilibrium_report().is_none());
    assert_eq!(plant.recenterings(), 0);
    assert!(plant.hub_diagnostics().is_none() && plant.hub_loads().is_none());
    assert!(plant.hub_axis().is_none() && plant.hub_body().is_none());
    assert!(
        plant.hub_torque_supported(),
        "the hub torque turns the whole disc"
    );
    let mut pos = vec![DVec3::splat(1.0); plant.n_nodes()];
    let mut vel = pos.clone();
    plant.positions_rel_hub_m(&mut pos);
    plant.velocities_rel_hub_m_s(&mut vel);
    let mut state = Box::new(PlantState::zeroed());
    plant.write_state(&mut state);
    for i in 0..plant.n_nodes() {
        assert_eq!(pos[i].to_array(), state.node_pos_rel_hub_m[i], "node {i}");
        assert_eq!(vel[i].to_array(), state.node_vel_rel_hub_m_s[i], "node {i}");
    }
    let mut ru = vec![DVec3::ZERO; 6];
    plant.remote_units_rel_hub_m(&mut ru);
    assert_eq!(ru[..], pos[1..]);
    let d = plant.diagnostics();
    assert_eq!(d.coning_deg.len(), 6);
    assert!(
        (d.sail_angle_deg - 30.0).abs() < 1e-5, // sp is inertial, O turns with the orbit
        "{}",
        d.sail_angle_deg
    );
    assert!(
        d.coning_deg.iter().all(|c| c.abs() < 1e-9),
        "{:?}",
        d.coning_deg
    );
    assert_eq!(d.spin_axis.to_array(), state.spin_axis_true);
    assert_eq!(d.energy_internal_j, state.energy_internal_j);
    assert_eq!(plant.spin_axis().to_array(), state.spin_axis_true);
}
