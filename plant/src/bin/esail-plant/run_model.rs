//! The plant process's model: the NPFEM library plant (`npfem`, `rigid-hub`) or the
//! reduced-order rigid disc of physics.md §5 (`model = "reduced"`,
//! `esail_controllers::reduced::ReducedPlant`), behind the few calls the ledger makes. Both
//! take the same validated [`ActuatorInput`] and write the same [`PlantState`], so the
//! estimator and the laws run on either unchanged (the study's Figures 7-17/7-18 compare
//! them).

use esail_bus::PlantState;
use esail_controllers::config::Limits;
use esail_controllers::reduced::{ReducedPlant, ReducedPlantConfig};
use esail_geometry::SailModel;
use esail_plant::config::{ForceModelKind, PlantModel, WindProfileKind};
use esail_plant::math::AU_M;
use esail_plant::{ActuatorInput, Faults, Plant, SailConfig};

/// One of the two kinds of plant model.
pub enum PlantKind {
    /// The library plant (NPFEM, with a lumped or a rigid hub).
    Npfem(Box<Plant>),
    /// The reduced-order rigid disc, with the faults the process applies on its input.
    Reduced(Box<ReducedRun>),
}

/// The reduced plant with what the NPFEM plant keeps itself: faults and the faulted input.
pub struct ReducedRun {
    plant: ReducedPlant,
    faults: Faults,
    applied: ActuatorInput,
}

impl PlantKind {
    /// The model `cfg.model` names, in its initial state.
    pub fn new(cfg: &SailConfig) -> anyhow::Result<PlantKind> {
        if cfg.model != PlantModel::Reduced {
            return Ok(PlantKind::Npfem(Box::new(Plant::new(cfg)?)));
        }
        let plant = ReducedPlant::new(&reduced_config(cfg))
            .map_err(|e| anyhow::anyhow!("model = \"reduced\": {e}"))?;
        Ok(PlantKind::Reduced(Box::new(ReducedRun {
            plant,
            faults: Faults::none(cfg.mesh.main_tethers),
            applied: ActuatorInput::safe(cfg),
        })))
    }

    /// Integration step, s.
    pub fn dt_s(&self) -> f64 {
        match self {
            PlantKind::Npfem(p) => p.dt_s(),
            PlantKind::Reduced(r) => r.plant.dt_s(),
        }
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        match self {
            PlantKind::Npfem(p) => p.time_s(),
            PlantKind::Reduced(r) => r.plant.time_s(),
        }
    }

    /// One step of dt with `input` (validated, clamped), faults applied on top.
    pub fn step(&mut self, input: &ActuatorInput) -> anyhow::Result<()> {
        match self {
            PlantKind::Npfem(p) => p.step(input)?,
            PlantKind::Reduced(r) => {
                r.faults.apply(input, &mut r.applied);
                let a = &r.applied;
                r.plant
                    .set_input(&a.ru_force_n, &a.voltage_v, a.hub_torque_nm);
                r.plant.step();
            }
        }
        Ok(())
    }

    /// Fills `out` (not its header).
    pub fn write_state(&mut self, out: &mut PlantState) {
        match self {
            PlantKind::Npfem(p) => p.write_state(out),
            PlantKind::Reduced(r) => r.plant.write_state(out),
        }
    }

    /// Solar wind speed override, m/s (`None`: the configured profile / speed).
    pub fn set_solar_wind_override(&mut self, speed_m_s: Option<f64>) {
        match self {
            PlantKind::Npfem(p) => p.set_solar_wind_override(speed_m_s),
            PlantKind::Reduced(r) => r.plant.set_solar_wind_speed(speed_m_s),
        }
    }

    /// The actuator faults in force (voltage stuck, thruster failed).
    pub fn faults_mut(&mut self) -> &mut Faults {
        match self {
            PlantKind::Npfem(p) => p.faults_mut(),
            PlantKind::Reduced(r) => &mut r.faults,
        }
    }
}

/// What the reduced model takes from a sail file (documented on `PlantModel::Reduced`);
/// warns once on stderr about each setting it cannot honour.
pub fn reduced_config(cfg: &SailConfig) -> ReducedPlantConfig {
    let warn = |what: &str| eprintln!("esail-plant: warning: model = \"reduced\" {what}");
    let mut model = SailModel::default();
    model.n_main = cfg.mesh.main_tethers;
    model.tether_length_m = cfg.main_tether.length_m;
    model.tether_density_kg_m = cfg.main_tether.linear_density_kg_m;
    model.remote_unit_mass_kg = cfg.masses.remote_unit_kg;
    model.aux_tether_mass_kg = if cfg.mesh.aux_tethers {
        cfg.aux_length_m() * cfg.aux_tether.linear_density_kg_m
    } else {
        0.0
    };
    model.spin_rate_rad_s = cfg.initial.spin_rate_rad_s;
    model.mu_sun_m3_s2 = esail_plant::math::MU_SUN_M3_S2;
    model.solar_wind_speed_m_s = cfg.solar_wind.speed_m_s;
    model.wind_potential_v = cfg.propulsion.wind_potential_v;
    model.baseline_voltage_v = cfg.propulsion.voltage_v;
    model.electron_density_1au_m3 = match cfg.propulsion.model {
        ForceModelKind::None => 0.0,
        ForceModelKind::Simplified => cfg.propulsion.electron_density_m3,
        ForceModelKind::Pic => {
            warn("uses the `simplified` force model in place of `pic`");
            cfg.propulsion.electron_density_m3
        }
    };
    if cfg.solar_wind.profile != WindProfileKind::Constant {
        warn("ignores the solar-wind profile: constant solar-wind.speed-m-s");
    }
    if cfg.initial.spin_phase_deg != 0.0 || cfg.initial.coning_deg != 0.0 {
        warn("ignores initial.spin-phase-deg and initial.coning-deg");
    }
    let a = &cfg.actuators;
    ReducedPlantConfig {
        model,
        limits: Limits {
            ru_force_n: a.max_thrust_n,
            hub_torque_nm: a.max_hub_torque_nm,
            voltage_min_v: a.min_voltage_v,
            voltage_max_v: a.max_voltage_v,
        },
        initial_sail_angle_deg: cfg.initial.sail_angle_deg,
        initial_clock_angle_deg: cfg.initial.clock_angle_deg,
        initial_psi_deg: None,
        orbit_radius_m: cfg.initial.orbit_radius_au * AU_M,
        dt_s: cfg.integrator.dt_s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn reduced_sail(extra: &str) -> SailConfig {
        let text = format!(
            "model = \"reduced\"\n[initial]\nsail-angle-deg = 30.0\nclock-angle-deg = 90.0\n\
             [propulsion]\nmodel = \"none\"\n[integrator]\ndt-s = 0.1\n{extra}"
        );
        SailConfig::from_toml_str(&text, "run_model.rs").unwrap()
    }

    fn input_with_force(cfg: &SailConfig, force_n: DVec3) -> ActuatorInput {
        let mut input = ActuatorInput::safe(cfg);
        input.ru_force_n.iter_mut().for_each(|f| *f = force_n);
        input
    }

    #[test]
    fn the_library_plant_refuses_the_reduced_model_with_a_clear_error() {
        let err = Plant::new(&reduced_sail("")).expect_err("refused");
        let text = err.to_string();
        assert!(
            text.contains("model") && text.contains("esail-plant run"),
            "{text}"
        );
    }

    #[test]
    fn reduced_model_takes_the_sail_file_geometry_and_initial_attitude() {
        let cfg = reduced_sail("[mesh]\nmain-tethers = 8\n");
        let mut plant = PlantKind::new(&cfg).unwrap();
        assert!(matches!(plant, PlantKind::Reduced(_)));
        assert_eq!(plant.dt_s(), 0.1);
        let mut state = Box::new(PlantState::zeroed());
        plant.write_state(&mut state);
        assert_eq!((state.n_main, state.n_nodes), (8, 9));
        for b in &state.ru_pos_rel_hub_m[..8] {
            let l = DVec3::from_array(*b).length();
            assert!((l - cfg.main_tether.length_m).abs() < 1e-6, "lever {l} m");
        }
        let c_s_o = esail_geometry::frames::orbital_frame(DVec3::from_array(state.hub_pos_helio_m))
            .unwrap();
        let axis = c_s_o.transpose() * DVec3::from_array(state.spin_axis_true);
        let (a, d) = esail_geometry::frames::sail_clock_from_axis(axis);
        assert!((a.to_degrees() - 30.0).abs() < 1e-9, "sail angle {a}");
        assert!((d.to_degrees() - 90.0).abs() < 1e-9, "clock angle {d}");
        // The orbit radius of the file (1 au by default).
        let r = DVec3::from_array(state.hub_pos_helio_m).length();
        assert!((r / AU_M - 1.0).abs() < 1e-12, "orbit {r} m");
    }

    #[test]
    fn failed_thrusters_give_no_force_and_stuck_voltages_hold() {
        let cfg = reduced_sail("");
        let mut plant = PlantKind::new(&cfg).unwrap();
        plant.faults_mut().thruster_failed[3] = true;
        plant.faults_mut().voltage_stuck_v[5] = Some(7_000.0);
        let input = input_with_force(&cfg, DVec3::new(0.0, 0.0, 0.005));
        plant.step(&input).unwrap();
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
        let mut plant = PlantKind::new(&cfg).unwrap();
        let mut state = Box::new(PlantState::zeroed());
        plant.set_solar_wind_override(Some(650e3));
        plant.write_state(&mut state);
        assert_eq!(state.solar_wind_speed_m_s, 650e3);
        plant.set_solar_wind_override(None);
        plant.write_state(&mut state);
        assert_eq!(state.solar_wind_speed_m_s, cfg.solar_wind.speed_m_s);
    }

    #[test]
    fn a_bad_reduced_setting_is_an_error_naming_the_model() {
        // Euler rates are singular at θ = ±90°: the reduced plant refuses that attitude.
        let cfg = SailConfig::from_toml_str(
            "model = \"reduced\"\n[initial]\nsail-angle-deg = 90.0\nclock-angle-deg = 0.0\n",
            "run_model.rs",
        )
        .unwrap();
        let Err(err) = PlantKind::new(&cfg) else {
            panic!("the reduced plant accepted sail angle 90°")
        };
        let err = err.to_string();
        assert!(err.contains("reduced"), "{err}");
    }
}
