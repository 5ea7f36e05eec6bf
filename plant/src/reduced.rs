//! The reduced-order model of physics.md §5 as a plant: a rigid spinning disc on its
//! heliocentric orbit, stepped by the plant's RK4 integrator ([`crate::integrator`]; state:
//! two "nodes", the Euler angles Φ of the spin plane with their rates Φ̇, and the hub's
//! heliocentric position and velocity), driven by the same inputs as the NPFEM plant and
//! writing the same [`PlantState`], so that the estimator and the laws run on it unchanged.
//! The attitude dynamics are the sliding-mode law's own model ([`ReducedModel`]): one
//! definition.
//!
//! The orbit starts circular (radius `initial.orbit-radius-au`, on +X_s moving towards +Y_s,
//! as the trajectory designs of `esail-trajectory` depart) and moves under the Sun's point-mass
//! gravity and the sail's thrust of the `simplified` voltage force divided by the sail's total
//! mass (issue 14 part 2: the sail carries its orbit along a transfer). The orbital frame O
//! follows the hub, so its rate ω_orb = h_z / ρ² (ρ the distance in the ecliptic) and that
//! rate's change enter the attitude dynamics at each stage ([`orbit_rates`]). Out-of-ecliptic
//! motion (thrust off the ecliptic from an attitude error) is integrated, but its effect on the
//! frame's rate (the latitude rate, ~1e-6 of ω_orb along a transfer) is neglected. The orbit is
//! plain f64: the rounding of each position increment is ≤ 1.5e-5 m at 1 au, so ≤ 70 m over
//! 4.5e6 steps (517 days at 10 s), far below the km-scale distances the transfer reports.
//!
//! [`crate::Plant`] runs it for `model = "reduced"` ([`ReducedPlantConfig::from_sail`] is
//! the translation of the sail file); [`ReducedPlant`] is also usable alone, with
//! [`ReducedPlant::apply`] taking a bus [`Command`] (validation and clamping included) for
//! in-process closed loops.

use crate::config::{ActuatorLimits, ForceModelKind, SailConfig, WindProfileKind};
use crate::integrator::{Dynamics, NonFiniteNode, Rk4, Stage};
use crate::math::{AU_M, DMat3, DVec3, MU_SUN_M3_S2};
use crate::orbit::sun_gravity;
use esail_bus::{Command, MAX_MAIN_TETHERS, PlantState, actuators};
use esail_geometry::frames;
use esail_geometry::voltage_force::{simplified_force_per_volt, torque_per_volt};
use esail_geometry::{ReducedModel, SailModel};
use std::f64::consts::PI;

#[cfg(test)]
mod set_input_tests;

/// Settings of a [`ReducedPlant`].
#[derive(Debug, Clone, PartialEq)]
pub struct ReducedPlantConfig {
    /// The sail (inertia, spin, the voltage force model).
    pub model: SailModel,
    /// Actuator limits [`ReducedPlant::apply`] clamps commands to.
    pub limits: ActuatorLimits,
    /// Initial sail angle, deg (negative: see physics.md §1). Default 30.
    pub initial_sail_angle_deg: f64,
    /// Initial clock angle, deg. Default 90.
    pub initial_clock_angle_deg: f64,
    /// Initial ψ, deg; absent = that of the (α, δ) convention R_z(δ) R_y(α) (90° for the
    /// default attitude). Default absent.
    pub initial_psi_deg: Option<f64>,
    /// Radius of the initial circular orbit, m. Default 1 au.
    pub orbit_radius_m: f64,
    /// Total mass of the sail (hub, remote units, main and auxiliary tethers), kg: the thrust
    /// accelerates the orbit by F / m. Default 1036.19, the sail file's defaults (1000 kg hub,
    /// 12 × (1.5 kg + 10 km × 1.155e-5 kg/m + 1.4001 kg)).
    pub total_mass_kg: f64,
    /// Integration step, s. Default 0.1.
    pub dt_s: f64,
}

impl Default for ReducedPlantConfig {
    fn default() -> Self {
        ReducedPlantConfig {
            model: SailModel::default(),
            limits: ActuatorLimits::default(),
            initial_sail_angle_deg: 30.0,
            initial_clock_angle_deg: 90.0,
            initial_psi_deg: None,
            orbit_radius_m: AU_M,
            total_mass_kg: 1000.0 + 12.0 * (1.5 + 10e3 * 1.155e-5 + 5176.0 * 2.705e-4),
            dt_s: 0.1,
        }
    }
}

/// A sail-file setting the reduced model cannot honour (it runs without it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReducedWarning {
    /// `propulsion.model = "pic"`: the reduced model uses the `simplified` voltage force.
    PicReplacedBySimplified,
    /// A solar-wind profile other than `constant`: the reduced model uses the constant
    /// `solar-wind.speed-m-s`.
    WindProfileIgnored,
    /// `initial.spin-phase-deg` or `initial.coning-deg` set: the disc has neither.
    SpinPhaseAndConingIgnored,
}

impl std::fmt::Display for ReducedWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ReducedWarning::PicReplacedBySimplified => {
                "model = \"reduced\" uses the `simplified` force model in place of `pic`"
            }
            ReducedWarning::WindProfileIgnored => {
                "model = \"reduced\" ignores the solar-wind profile: constant solar-wind.speed-m-s"
            }
            ReducedWarning::SpinPhaseAndConingIgnored => {
                "model = \"reduced\" ignores initial.spin-phase-deg and initial.coning-deg"
            }
        })
    }
}

impl ReducedPlantConfig {
    /// What the reduced model takes from a sail file (documented on
    /// [`crate::config::PlantModel::Reduced`]), with the settings it cannot honour.
    pub fn from_sail(cfg: &SailConfig) -> (ReducedPlantConfig, Vec<ReducedWarning>) {
        let mut warnings = Vec::new();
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
        model.mu_sun_m3_s2 = MU_SUN_M3_S2;
        model.solar_wind_speed_m_s = cfg.solar_wind.speed_m_s;
        model.wind_potential_v = cfg.propulsion.wind_potential_v;
        model.baseline_voltage_v = cfg.propulsion.voltage_v;
        model.electron_density_1au_m3 = match cfg.propulsion.model {
            ForceModelKind::None => 0.0,
            ForceModelKind::Simplified => cfg.propulsion.electron_density_m3,
            ForceModelKind::Pic => {
                warnings.push(ReducedWarning::PicReplacedBySimplified);
                cfg.propulsion.electron_density_m3
            }
        };
        if cfg.solar_wind.profile != WindProfileKind::Constant {
            warnings.push(ReducedWarning::WindProfileIgnored);
        }
        if cfg.initial.spin_phase_deg != 0.0 || cfg.initial.coning_deg != 0.0 {
            warnings.push(ReducedWarning::SpinPhaseAndConingIgnored);
        }
        let total_mass_kg = cfg.masses.hub_kg
            + model.n_main as f64
                * (model.remote_unit_mass_kg
                    + model.tether_length_m * model.tether_density_kg_m
                    + model.aux_tether_mass_kg);
        let reduced = ReducedPlantConfig {
            model,
            limits: cfg.actuators.clone(),
            initial_sail_angle_deg: cfg.initial.sail_angle_deg,
            initial_clock_angle_deg: cfg.initial.clock_angle_deg,
            initial_psi_deg: None,
            orbit_radius_m: cfg.initial.orbit_radius_au * AU_M,
            total_mass_kg,
            dt_s: cfg.integrator.dt_s,
        };
        (reduced, warnings)
    }
}

/// A configuration the reduced plant refuses.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReducedPlantError {
    /// A value outside its range.
    #[error("reduced plant key {key}: expected {expected}, got {value}")]
    BadValue {
        /// The kebab-case key.
        key: &'static str,
        /// What is allowed.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
}

/// The rigid axisymmetric sail of physics.md §5 as a plant.
#[derive(Debug, Clone)]
pub struct ReducedPlant {
    disc: Disc,
    time_s: f64,
    steps: u64,
    /// The integrator's node positions: [`ATTITUDE`] the Euler angles Φ = (φ, θ, ψ) of sp in
    /// O, rad; [`ORBIT`] the hub's heliocentric position, m.
    pos: Vec<DVec3>,
    /// Their rates: Φ̇, rad/s; the hub's heliocentric velocity, m/s.
    vel: Vec<DVec3>,
    rk4: Rk4,
    commands_received: u64,
    commands_rejected: u64,
    values_clamped: u64,
}

/// The node of the integrator's state that holds the attitude (Φ, Φ̇).
const ATTITUDE: usize = 0;
/// The node that holds the orbit (heliocentric position and velocity of the hub).
const ORBIT: usize = 1;

/// The orbital frame's rate ω_orb about the ecliptic's north (ω_o/s = ω_orb k, k = −X_o) and
/// its time derivative, rad/s and rad/s², for the hub at `pos_m` moving at `vel_m_s` under the
/// non-gravitational acceleration `accel_m_s2` (gravity is radial and does not change h_z):
/// ω_orb = h_z / ρ², dω_orb/dt = (r × a)_z / ρ² − 2 h_z (ρ · ρ̇) / ρ⁴, ρ the ecliptic projection.
pub fn orbit_rates(pos_m: DVec3, vel_m_s: DVec3, accel_m_s2: DVec3) -> (f64, f64) {
    let rho2 = pos_m.x * pos_m.x + pos_m.y * pos_m.y;
    let h_z = pos_m.x * vel_m_s.y - pos_m.y * vel_m_s.x;
    let torque_z = pos_m.x * accel_m_s2.y - pos_m.y * accel_m_s2.x;
    let rho_rate = pos_m.x * vel_m_s.x + pos_m.y * vel_m_s.y;
    (
        h_z / rho2,
        torque_z / rho2 - 2.0 * h_z * rho_rate / (rho2 * rho2),
    )
}

/// The disc's constants and active inputs: what its dynamics read.
#[derive(Debug, Clone)]
struct Disc {
    cfg: ReducedPlantConfig,
    model: ReducedModel,
    /// Active inputs (validated): forces (S), voltages, hub torque (S), extra torque (sp).
    force_n: [DVec3; MAX_MAIN_TETHERS],
    voltage_v: [f64; MAX_MAIN_TETHERS],
    hub_torque_nm: DVec3,
    external_torque_sp_nm: DVec3,
    /// `model.solar-wind-speed-m-s` as configured (the override replaces it in `cfg`).
    configured_wind_m_s: f64,
}

impl ReducedPlant {
    /// The plant at its initial attitude, spinning at the model's Ω about a spin axis fixed
    /// in inertial space (the sp frame does not turn with the orbit: physics.md §3), with no
    /// input.
    pub fn new(cfg: &ReducedPlantConfig) -> Result<Self, ReducedPlantError> {
        let n = cfg.model.n_main;
        let bad = |key, expected, value| {
            Err(ReducedPlantError::BadValue {
                key,
                expected,
                value,
            })
        };
        if !(3..=MAX_MAIN_TETHERS).contains(&n) {
            return bad("model.n-main", "3 to 48", n as f64);
        }
        if !(cfg.dt_s.is_finite() && cfg.dt_s > 0.0) {
            return bad("dt-s", "a finite step > 0 s", cfg.dt_s);
        }
        if !(cfg.orbit_radius_m.is_finite() && cfg.orbit_radius_m > 0.0) {
            return bad(
                "orbit-radius-m",
                "a finite radius > 0 m",
                cfg.orbit_radius_m,
            );
        }
        let (a, d) = (
            cfg.initial_sail_angle_deg.to_radians(),
            cfg.initial_clock_angle_deg.to_radians(),
        );
        let mut euler = frames::euler_from_sail_clock(a, d);
        if a < 0.0 {
            // A negative α means (|α|, δ + 180°).
            let (a2, d2) = frames::normalize_sail_clock(a, d);
            euler = frames::euler_from_sail_clock(a2, d2);
        }
        if let Some(psi) = cfg.initial_psi_deg {
            euler.z = frames::wrap_angle(psi.to_radians());
        }
        if euler.y.abs() > 89.0f64.to_radians() {
            return bad(
                "initial attitude",
                "|θ| < 89° (Euler rates are singular at ±90°)",
                euler.y.to_degrees(),
            );
        }
        if !(cfg.total_mass_kg.is_finite() && cfg.total_mass_kg > 0.0) {
            return bad("total-mass-kg", "a finite mass > 0 kg", cfg.total_mass_kg);
        }
        let model = ReducedModel::new(&cfg.model, cfg.orbit_radius_m);
        let (r, w) = (cfg.orbit_radius_m, model.orbital_rate_rad_s);
        Ok(ReducedPlant {
            vel: vec![
                model.inertially_fixed_rate(euler),
                DVec3::new(0.0, r * w, 0.0),
            ],
            disc: Disc {
                model,
                cfg: cfg.clone(),
                force_n: [DVec3::ZERO; MAX_MAIN_TETHERS],
                voltage_v: [cfg.model.baseline_voltage_v; MAX_MAIN_TETHERS],
                hub_torque_nm: DVec3::ZERO,
                external_torque_sp_nm: DVec3::ZERO,
                configured_wind_m_s: cfg.model.solar_wind_speed_m_s,
            },
            time_s: 0.0,
            steps: 0,
            pos: vec![euler, DVec3::new(r, 0.0, 0.0)],
            rk4: Rk4::new(2, 2),
            commands_received: 0,
            commands_rejected: 0,
            values_clamped: 0,
        })
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }
    /// Integration step, s.
    pub fn dt_s(&self) -> f64 {
        self.disc.cfg.dt_s
    }
    /// Euler angles (φ, θ, ψ) of sp in O, rad.
    pub fn euler(&self) -> DVec3 {
        self.pos[ATTITUDE]
    }
    /// Their rates, rad/s.
    pub fn euler_rate(&self) -> DVec3 {
        self.vel[ATTITUDE]
    }
    /// The model.
    pub fn model(&self) -> &ReducedModel {
        &self.disc.model
    }
    /// Sail and clock angles, rad.
    pub fn sail_clock(&self) -> (f64, f64) {
        frames::sail_clock_from_euler(self.pos[ATTITUDE])
    }

    /// Places the hub at `pos_m` moving at `vel_m_s` (heliocentric, S axes), keeping the Euler
    /// angles and rates (the attitude relative to the new orbital frame): for a start off the
    /// initial circle and for tests of the orbit.
    pub fn set_orbit(&mut self, pos_m: DVec3, vel_m_s: DVec3) {
        self.pos[ORBIT] = pos_m;
        self.vel[ORBIT] = vel_m_s;
        self.disc.model.orbital_rate_rad_s = orbit_rates(pos_m, vel_m_s, DVec3::ZERO).0;
    }

    /// Sets a torque applied in addition to the command's, sp axes, N·m (for tests and
    /// open-loop studies).
    pub fn set_external_torque_sp(&mut self, torque_sp_nm: DVec3) {
        self.disc.external_torque_sp_nm = torque_sp_nm;
    }

    /// Applies a command from now on: rejected as a whole (and counted) if any value in use
    /// is not finite; forces, voltages and hub torque clamped to the limits (counted).
    /// Actuators whose bit is clear take their safe value. Returns false when rejected.
    pub fn apply(&mut self, command: &Command) -> bool {
        self.commands_received += 1;
        let n = self.disc.cfg.model.n_main;
        let thrust = command.actuators & actuators::THRUST != 0;
        let voltage = command.actuators & actuators::VOLTAGE != 0;
        let hub = command.actuators & actuators::HUB_TORQUE != 0;
        let finite = (!thrust
            || command.ru_force_n[..n]
                .iter()
                .flatten()
                .all(|v| v.is_finite()))
            && (!voltage || command.voltage_v[..n].iter().all(|v| v.is_finite()))
            && (!hub || command.hub_torque_nm.iter().all(|v| v.is_finite()));
        if !finite {
            self.commands_rejected += 1;
            return false;
        }
        let limits = &self.disc.cfg.limits;
        for i in 0..n {
            let mut f = if thrust {
                DVec3::from_array(command.ru_force_n[i])
            } else {
                DVec3::ZERO
            };
            if f.length() > limits.max_thrust_n {
                f *= limits.max_thrust_n / f.length();
                self.values_clamped += 1;
            }
            self.disc.force_n[i] = f;
            let v = if voltage {
                command.voltage_v[i]
            } else {
                self.disc.cfg.model.baseline_voltage_v
            };
            let clamped = v.clamp(limits.min_voltage_v, limits.max_voltage_v);
            self.values_clamped += (clamped != v) as u64;
            self.disc.voltage_v[i] = clamped;
        }
        let mut t = if hub {
            DVec3::from_array(command.hub_torque_nm)
        } else {
            DVec3::ZERO
        };
        if t.length() > limits.max_hub_torque_nm {
            t *= limits.max_hub_torque_nm / t.length();
            self.values_clamped += 1;
        }
        self.disc.hub_torque_nm = t;
        true
    }

    /// Sets the inputs in force from now on, already validated and clamped by the caller (the
    /// plant process's `validate_command`): remote-unit forces, S axes, N; tether voltages,
    /// V; hub torque, S axes, N·m. They act through the same torque as [`Self::apply`]'s:
    /// τ = Σ b_i × F_i + the `simplified` voltage torque + the hub torque. Tethers beyond the
    /// sail's N are ignored; missing ones get no force and the baseline voltage.
    pub fn set_input(&mut self, ru_force_s_n: &[DVec3], voltage_v: &[f64], hub_torque_s_nm: DVec3) {
        for i in 0..self.disc.cfg.model.n_main {
            self.disc.force_n[i] = ru_force_s_n.get(i).copied().unwrap_or(DVec3::ZERO);
            self.disc.voltage_v[i] = voltage_v
                .get(i)
                .copied()
                .unwrap_or(self.disc.cfg.model.baseline_voltage_v);
        }
        self.disc.hub_torque_nm = hub_torque_s_nm;
    }

    /// Solar wind speed of the voltage force from now on, m/s (`None`: the configured
    /// `model.solar-wind-speed-m-s`).
    pub fn set_solar_wind_speed(&mut self, speed_m_s: Option<f64>) {
        self.disc.cfg.model.solar_wind_speed_m_s =
            speed_m_s.unwrap_or(self.disc.configured_wind_m_s);
    }

    /// One RK4 step of dt with the active inputs. On a non-finite result the state stays
    /// that before the step.
    pub fn step(&mut self) -> Result<(), NonFiniteNode> {
        let dt = self.disc.cfg.dt_s;
        let mut dynamics = ReducedDynamics { disc: &self.disc };
        let (pos, vel) = (&mut self.pos, &mut self.vel);
        self.rk4
            .step(&mut dynamics, pos, vel, (), self.time_s, dt)?;
        self.steps += 1;
        self.time_s = self.steps as f64 * dt;
        // The model the accessors and the state use: the orbital rate of the new orbit.
        self.disc.model.orbital_rate_rad_s =
            orbit_rates(self.pos[ORBIT], self.vel[ORBIT], DVec3::ZERO).0;
        Ok(())
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Number of main tethers N.
    pub fn n_main(&self) -> usize {
        self.disc.cfg.model.n_main
    }

    /// Solar-wind speed of the voltage force, m/s (the override if set).
    pub fn solar_wind_speed_m_s(&self) -> f64 {
        self.disc.cfg.model.solar_wind_speed_m_s
    }

    /// Hub heliocentric position, m (the integrated orbit; it starts on +X_s).
    pub fn hub_position_helio_m(&self) -> DVec3 {
        self.pos[ORBIT]
    }

    /// Hub heliocentric velocity, m/s.
    pub fn hub_velocity_helio_m_s(&self) -> DVec3 {
        self.vel[ORBIT]
    }

    /// Total mass of the sail, kg (the thrust accelerates the orbit by F / m).
    pub fn total_mass_kg(&self) -> f64 {
        self.disc.cfg.total_mass_kg
    }

    /// Position and velocity of remote unit `i` (< N) relative to the hub: the rigid disc's
    /// lever b_i and ω × b_i, S axes, m and m/s.
    pub fn remote_unit_rel_hub(&self, i: usize) -> (DVec3, DVec3) {
        let t = self.time_s;
        let c = self.disc.c_s_sp(self.pos[ORBIT], self.pos[ATTITUDE]);
        let w_s = c * self
            .disc
            .model
            .body_rate(self.pos[ATTITUDE], self.vel[ATTITUDE]);
        let b = self.disc.lever(&c, t, i);
        (b, w_s.cross(b))
    }

    /// Propulsive force of the `simplified` voltage model on the disc, N, S axes.
    pub fn thrust_n(&self) -> DVec3 {
        let hub = self.pos[ORBIT];
        let c = self.disc.c_s_sp(hub, self.pos[ATTITUDE]);
        self.disc.thrust_s(&c, self.time_s, hub)
    }

    /// Rotational kinetic energy ½ ωᵀ I ω, J.
    pub fn rotational_energy_j(&self) -> f64 {
        let w = self
            .disc
            .model
            .body_rate(self.pos[ATTITUDE], self.vel[ATTITUDE]);
        0.5 * w.dot(self.disc.model.inertia() * w)
    }

    /// The spin axis n (S axes).
    pub fn spin_axis_s(&self) -> DVec3 {
        self.disc.c_s_sp(self.pos[ORBIT], self.pos[ATTITUDE]).col(2)
    }

    /// Angular momentum about the centre of mass, S axes, N·m·s.
    pub fn angular_momentum_s(&self) -> DVec3 {
        let w = self
            .disc
            .model
            .body_rate(self.pos[ATTITUDE], self.vel[ATTITUDE]);
        self.disc.c_s_sp(self.pos[ORBIT], self.pos[ATTITUDE]) * (self.disc.model.inertia() * w)
    }

    /// Fills `state` (not its header): as [`Self::write_physical_state`], and the counters of
    /// [`Self::apply`].
    pub fn write_state(&self, state: &mut PlantState) {
        self.write_physical_state(state);
        state.counters.steps = self.steps;
        state.counters.commands_received = self.commands_received;
        state.counters.commands_rejected = self.commands_rejected;
        state.counters.values_clamped = self.values_clamped;
    }

    /// Fills every field of `state` but the header, the counters, `watchdog_active` and the
    /// loop timing (as [`crate::Plant::write_state`]): hub, remote units (nodes 1..=N; node 0
    /// the hub), applied inputs, thrust of the `simplified` model, true spin axis, rotational
    /// energy and angular momentum. Tensions are zero (the model is rigid).
    pub fn write_physical_state(&self, state: &mut PlantState) {
        let n = self.disc.cfg.model.n_main;
        let t = self.time_s;
        let (hub, hub_v) = (self.pos[ORBIT], self.vel[ORBIT]);
        let c = self.disc.c_s_sp(hub, self.pos[ATTITUDE]);
        let w_s = c * self
            .disc
            .model
            .body_rate(self.pos[ATTITUDE], self.vel[ATTITUDE]);
        state.n_main = n as u32;
        state.n_nodes = n as u32 + 1;
        state.dt_s = self.disc.cfg.dt_s;
        state.hub_pos_helio_m = hub.to_array();
        state.hub_vel_helio_m_s = hub_v.to_array();
        state.node_pos_rel_hub_m[0] = [0.0; 3];
        state.node_vel_rel_hub_m_s[0] = [0.0; 3];
        for i in 0..MAX_MAIN_TETHERS {
            let (b, v) = if i < n {
                let b = self.disc.lever(&c, t, i);
                (b, w_s.cross(b))
            } else {
                (DVec3::ZERO, DVec3::ZERO)
            };
            state.ru_pos_rel_hub_m[i] = b.to_array();
            state.ru_vel_rel_hub_m_s[i] = v.to_array();
            if i < n {
                state.node_pos_rel_hub_m[i + 1] = b.to_array();
                state.node_vel_rel_hub_m_s[i + 1] = v.to_array();
            }
            state.tension_main_root_n[i] = 0.0;
            state.tension_aux_n[i] = 0.0;
            state.voltage_applied_v[i] = if i < n { self.disc.voltage_v[i] } else { 0.0 };
            state.ru_force_applied_n[i] = if i < n {
                self.disc.force_n[i].to_array()
            } else {
                [0.0; 3]
            };
        }
        state.hub_torque_applied_nm = self.disc.hub_torque_nm.to_array();
        // A rigid disc: no hub attitude of its own (the hub torque acts on the whole disc).
        state.rigid_hub = 0;
        state.reserved_hub = 0;
        state.hub_axis = [0.0; 3];
        state.hub_angular_velocity_hub_rad_s = [0.0; 3];
        state.nutation_rad = 0.0;
        state.libration_rad = [0.0; MAX_MAIN_TETHERS];
        crate::deploy::clear_state(state); // a rigid disc of fixed radius
        state.centre_of_mass_m = [0.0; 3];
        state.centre_of_thrust_m = [0.0; 3];
        state.disturbance_torque_nm = [0.0; 3];
        state.tether_torque_nm = [0.0; 3];
        state.gravity_gradient_torque_nm = [0.0; 3];
        state.thrust_n = self.disc.thrust_s(&c, t, hub).to_array();
        state.solar_wind_speed_m_s = self.disc.cfg.model.solar_wind_speed_m_s;
        let w = self
            .disc
            .model
            .body_rate(self.pos[ATTITUDE], self.vel[ATTITUDE]);
        let h = self.angular_momentum_s();
        state.spin_axis_true = h.normalize().to_array();
        state.energy_internal_j = 0.5 * w.dot(self.disc.model.inertia() * w);
        state.angular_momentum_internal_nms = h.to_array();
        state.slack_elements = 0;
    }
}

impl Disc {
    /// C_s←sp with the hub at `hub_m` (heliocentric) and attitude `euler`.
    fn c_s_sp(&self, hub_m: DVec3, euler: DVec3) -> DMat3 {
        let c_s_o = frames::orbital_frame(hub_m).expect("a hub off the ecliptic's pole axis");
        c_s_o * frames::dcm_from_euler(euler)
    }

    /// Propulsive force of the `simplified` voltage model on the disc at time `t` (the spin
    /// phase), attitude `c_s_sp` and hub position `hub_m`, N, S axes.
    fn thrust_s(&self, c_s_sp: &DMat3, t: f64, hub_m: DVec3) -> DVec3 {
        let r = hub_m.length();
        let sun = hub_m / r;
        let k = simplified_force_per_volt(&self.cfg.model, r);
        let mut thrust = DVec3::ZERO;
        for i in 0..self.cfg.model.n_main {
            let b = self.lever(c_s_sp, t, i);
            let l = b.length();
            let e = b / l;
            let drive = (self.voltage_v[i] - self.cfg.model.wind_potential_v).max(0.0);
            thrust += (sun - e * sun.dot(e)) * (k * drive * l);
        }
        thrust
    }

    /// Hub → remote unit i at time `t`, S axes, m.
    fn lever(&self, c_s_sp: &DMat3, t: f64, i: usize) -> DVec3 {
        let n = self.cfg.model.n_main as f64;
        let a = self.model.spin_rate_rad_s * t + 2.0 * PI * i as f64 / n;
        *c_s_sp * DVec3::new(a.cos(), a.sin(), 0.0) * self.cfg.model.tether_length_m
    }

    /// Total torque in sp axes at time `t` (the spin phase), attitude `euler` and hub
    /// position `hub_m`.
    fn torque_sp(&self, t: f64, euler: DVec3, hub_m: DVec3) -> DVec3 {
        let c = self.c_s_sp(hub_m, euler);
        let sun = hub_m;
        let r = sun.length();
        let k = simplified_force_per_volt(&self.cfg.model, r);
        let mut torque_s = self.hub_torque_nm;
        for i in 0..self.cfg.model.n_main {
            let b = self.lever(&c, t, i);
            torque_s += b.cross(self.force_n[i]);
            let drive = (self.voltage_v[i] - self.cfg.model.wind_potential_v).max(0.0);
            torque_s += torque_per_volt(b, sun / r, k) * drive;
        }
        c.transpose() * torque_s + self.external_torque_sp_nm
    }
}

/// The reduced plant during one step, as the integrator sees it: the attitude node (Φ, Φ̇)
/// with Φ̈ = F(Φ, Φ̇) + G(Φ) τ at the stage's orbital rate, plus the frame's angular
/// acceleration term −E⁻¹ Cᵀ dω_o/s/dt (F assumes a constant ω_orb); the orbit node with
/// gravity plus thrust / mass.
struct ReducedDynamics<'a> {
    disc: &'a Disc,
}

impl Dynamics for ReducedDynamics<'_> {
    type Extra = ();

    fn derivative(
        &mut self,
        stage: Stage,
        pos: &mut [DVec3],
        vel: &mut [DVec3],
        _: (),
        acc: &mut [DVec3],
    ) {
        let disc = self.disc;
        let (e, r) = (pos[ATTITUDE], vel[ATTITUDE]);
        let (hub, hub_v) = (pos[ORBIT], vel[ORBIT]);
        let c = disc.c_s_sp(hub, e);
        let thrust_accel = disc.thrust_s(&c, stage.time_s, hub) / disc.cfg.total_mass_kg;
        acc[ORBIT] = sun_gravity(hub) + thrust_accel;
        let (rate, rate_dot) = orbit_rates(hub, hub_v, thrust_accel);
        let model = ReducedModel {
            orbital_rate_rad_s: rate,
            ..disc.model
        };
        let frame_term = ReducedModel::rate_matrix(e).inverse()
            * (frames::dcm_from_euler(e).transpose() * DVec3::new(rate_dot, 0.0, 0.0));
        acc[ATTITUDE] = model.euler_accel(e, r, disc.torque_sp(stage.time_s, e, hub)) + frame_term;
    }

    fn after_step(&mut self, _: &mut [DVec3], _: &mut [DVec3], _: ()) {}
}
