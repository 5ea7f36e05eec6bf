//! The reduced-order model as a plant: a rigid spinning disc on a circular orbit,
//! integrated by RK4, driven by the same [`Command`] as the NPFEM plant and writing the same
//! [`PlantState`], so that the estimator and the laws run on it unchanged.

use crate::config::Limits;
use crate::math::{DMat3, DVec3};
use esail_bus::{Command, MAX_MAIN_TETHERS, PlantState, actuators};
use esail_geometry::constants::AU_M;
use esail_geometry::voltage_force::{simplified_force_per_volt, torque_per_volt};
use esail_geometry::{ReducedModel, SailModel, frames};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Settings of a [`ReducedPlant`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields, rename_all = "kebab-case")]
pub struct ReducedPlantConfig {
    /// The sail (inertia, spin, the voltage force model).
    pub model: SailModel,
    /// Actuator limits the plant clamps commands to.
    pub limits: Limits,
    /// Initial sail angle, deg (negative: see physics.md §1). Default 30.
    pub initial_sail_angle_deg: f64,
    /// Initial clock angle, deg. Default 90.
    pub initial_clock_angle_deg: f64,
    /// Initial ψ, deg; absent = that of the (α, δ) convention R_z(δ) R_y(α) (90° for the
    /// default attitude). Default absent.
    pub initial_psi_deg: Option<f64>,
    /// Orbit radius, m. Default 1 au.
    pub orbit_radius_m: f64,
    /// Integration step, s. Default 0.1.
    pub dt_s: f64,
}

impl Default for ReducedPlantConfig {
    fn default() -> Self {
        ReducedPlantConfig {
            model: SailModel::default(),
            limits: Limits::default(),
            initial_sail_angle_deg: 30.0,
            initial_clock_angle_deg: 90.0,
            initial_psi_deg: None,
            orbit_radius_m: AU_M,
            dt_s: 0.1,
        }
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
pub struct ReducedPlant {
    cfg: ReducedPlantConfig,
    model: ReducedModel,
    time_s: f64,
    steps: u64,
    euler: DVec3,
    rate: DVec3,
    /// Active inputs (validated): forces (S), voltages, hub torque (S), extra torque (sp).
    force_n: [DVec3; MAX_MAIN_TETHERS],
    voltage_v: [f64; MAX_MAIN_TETHERS],
    hub_torque_nm: DVec3,
    external_torque_sp_nm: DVec3,
    /// `model.solar-wind-speed-m-s` as configured (the override replaces it in `cfg`).
    configured_wind_m_s: f64,
    commands_received: u64,
    commands_rejected: u64,
    values_clamped: u64,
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
        let model = ReducedModel::new(&cfg.model, cfg.orbit_radius_m);
        Ok(ReducedPlant {
            rate: model.inertially_fixed_rate(euler),
            model,
            cfg: cfg.clone(),
            time_s: 0.0,
            steps: 0,
            euler,
            force_n: [DVec3::ZERO; MAX_MAIN_TETHERS],
            voltage_v: [cfg.model.baseline_voltage_v; MAX_MAIN_TETHERS],
            hub_torque_nm: DVec3::ZERO,
            external_torque_sp_nm: DVec3::ZERO,
            configured_wind_m_s: cfg.model.solar_wind_speed_m_s,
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
        self.cfg.dt_s
    }
    /// Euler angles (φ, θ, ψ) of sp in O, rad.
    pub fn euler(&self) -> DVec3 {
        self.euler
    }
    /// Their rates, rad/s.
    pub fn euler_rate(&self) -> DVec3 {
        self.rate
    }
    /// The model.
    pub fn model(&self) -> &ReducedModel {
        &self.model
    }
    /// Sail and clock angles, rad.
    pub fn sail_clock(&self) -> (f64, f64) {
        frames::sail_clock_from_euler(self.euler)
    }

    /// Sets a torque applied in addition to the command's, sp axes, N·m (for tests and
    /// open-loop studies).
    pub fn set_external_torque_sp(&mut self, torque_sp_nm: DVec3) {
        self.external_torque_sp_nm = torque_sp_nm;
    }

    /// Applies a command from now on: rejected as a whole (and counted) if any value in use
    /// is not finite; forces, voltages and hub torque clamped to the limits (counted).
    /// Actuators whose bit is clear take their safe value. Returns false when rejected.
    pub fn apply(&mut self, command: &Command) -> bool {
        self.commands_received += 1;
        let n = self.cfg.model.n_main;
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
        let limits = &self.cfg.limits;
        for i in 0..n {
            let mut f = if thrust {
                DVec3::from_array(command.ru_force_n[i])
            } else {
                DVec3::ZERO
            };
            if f.length() > limits.ru_force_n {
                f *= limits.ru_force_n / f.length();
                self.values_clamped += 1;
            }
            self.force_n[i] = f;
            let v = if voltage {
                command.voltage_v[i]
            } else {
                self.cfg.model.baseline_voltage_v
            };
            let clamped = v.clamp(limits.voltage_min_v, limits.voltage_max_v);
            self.values_clamped += (clamped != v) as u64;
            self.voltage_v[i] = clamped;
        }
        let mut t = if hub {
            DVec3::from_array(command.hub_torque_nm)
        } else {
            DVec3::ZERO
        };
        if t.length() > limits.hub_torque_nm {
            t *= limits.hub_torque_nm / t.length();
            self.values_clamped += 1;
        }
        self.hub_torque_nm = t;
        true
    }

    /// Sets the inputs in force from now on, already validated and clamped by the caller (the
    /// plant process's `validate_command`): remote-unit forces, S axes, N; tether voltages,
    /// V; hub torque, S axes, N·m. They act through the same torque as [`Self::apply`]'s:
    /// τ = Σ b_i × F_i + the `simplified` voltage torque + the hub torque. Tethers beyond the
    /// sail's N are ignored; missing ones get no force and the baseline voltage.
    pub fn set_input(&mut self, ru_force_s_n: &[DVec3], voltage_v: &[f64], hub_torque_s_nm: DVec3) {
        for i in 0..self.cfg.model.n_main {
            self.force_n[i] = ru_force_s_n.get(i).copied().unwrap_or(DVec3::ZERO);
            self.voltage_v[i] = voltage_v
                .get(i)
                .copied()
                .unwrap_or(self.cfg.model.baseline_voltage_v);
        }
        self.hub_torque_nm = hub_torque_s_nm;
    }

    /// Solar wind speed of the voltage force from now on, m/s (`None`: the configured
    /// `model.solar-wind-speed-m-s`).
    pub fn set_solar_wind_speed(&mut self, speed_m_s: Option<f64>) {
        self.cfg.model.solar_wind_speed_m_s = speed_m_s.unwrap_or(self.configured_wind_m_s);
    }

    /// Hub position (heliocentric, m) and velocity (m/s) at time `t`: circular orbit in the
    /// ecliptic, starting on +X_s.
    fn hub_at(&self, t: f64) -> (DVec3, DVec3) {
        let r = self.cfg.orbit_radius_m;
        let w = self.model.orbital_rate_rad_s;
        let (s, c) = (w * t).sin_cos();
        (DVec3::new(c, s, 0.0) * r, DVec3::new(-s, c, 0.0) * (r * w))
    }

    /// C_s←sp at time `t` and attitude `euler`.
    fn c_s_sp(&self, t: f64, euler: DVec3) -> DMat3 {
        let c_s_o = frames::orbital_frame(self.hub_at(t).0).expect("ecliptic orbit");
        c_s_o * frames::dcm_from_euler(euler)
    }

    /// Hub → remote unit i at time `t`, S axes, m.
    fn lever(&self, c_s_sp: &DMat3, t: f64, i: usize) -> DVec3 {
        let n = self.cfg.model.n_main as f64;
        let a = self.model.spin_rate_rad_s * t + 2.0 * PI * i as f64 / n;
        *c_s_sp * DVec3::new(a.cos(), a.sin(), 0.0) * self.cfg.model.tether_length_m
    }

    /// Total torque in sp axes at time `t` and attitude `euler`.
    fn torque_sp(&self, t: f64, euler: DVec3) -> DVec3 {
        let c = self.c_s_sp(t, euler);
        let sun = self.hub_at(t).0;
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

    /// One RK4 step of dt with the active inputs.
    pub fn step(&mut self) {
        let dt = self.cfg.dt_s;
        let t = self.time_s;
        let f = |s: &Self, t: f64, e: DVec3, r: DVec3| {
            (r, s.model.euler_accel(e, r, s.torque_sp(t, e)))
        };
        let (k1e, k1r) = f(self, t, self.euler, self.rate);
        let (k2e, k2r) = f(
            self,
            t + dt / 2.0,
            self.euler + k1e * (dt / 2.0),
            self.rate + k1r * (dt / 2.0),
        );
        let (k3e, k3r) = f(
            self,
            t + dt / 2.0,
            self.euler + k2e * (dt / 2.0),
            self.rate + k2r * (dt / 2.0),
        );
        let (k4e, k4r) = f(self, t + dt, self.euler + k3e * dt, self.rate + k3r * dt);
        self.euler += (k1e + 2.0 * k2e + 2.0 * k3e + k4e) * (dt / 6.0);
        self.rate += (k1r + 2.0 * k2r + 2.0 * k3r + k4r) * (dt / 6.0);
        self.steps += 1;
        self.time_s = self.steps as f64 * dt;
    }

    /// The spin axis n (S axes).
    pub fn spin_axis_s(&self) -> DVec3 {
        self.c_s_sp(self.time_s, self.euler).col(2)
    }

    /// Angular momentum about the centre of mass, S axes, N·m·s.
    pub fn angular_momentum_s(&self) -> DVec3 {
        let w = self.model.body_rate(self.euler, self.rate);
        self.c_s_sp(self.time_s, self.euler) * (self.model.inertia() * w)
    }

    /// Fills `state` (not its header): hub, remote units (nodes 1..=N; node 0 the hub),
    /// applied inputs, thrust of the `simplified` model, true spin axis, rotational energy
    /// and angular momentum, counters. Tensions are zero (the model is rigid).
    pub fn write_state(&self, state: &mut PlantState) {
        let n = self.cfg.model.n_main;
        let t = self.time_s;
        let (hub, hub_v) = self.hub_at(t);
        let c = self.c_s_sp(t, self.euler);
        let w_s = c * self.model.body_rate(self.euler, self.rate);
        let sun = hub / hub.length();
        let k = simplified_force_per_volt(&self.cfg.model, hub.length());
        state.n_main = n as u32;
        state.n_nodes = n as u32 + 1;
        state.dt_s = self.cfg.dt_s;
        state.hub_pos_helio_m = hub.to_array();
        state.hub_vel_helio_m_s = hub_v.to_array();
        state.node_pos_rel_hub_m[0] = [0.0; 3];
        state.node_vel_rel_hub_m_s[0] = [0.0; 3];
        let mut thrust = DVec3::ZERO;
        for i in 0..MAX_MAIN_TETHERS {
            let (b, v) = if i < n {
                let b = self.lever(&c, t, i);
                (b, w_s.cross(b))
            } else {
                (DVec3::ZERO, DVec3::ZERO)
            };
            state.ru_pos_rel_hub_m[i] = b.to_array();
            state.ru_vel_rel_hub_m_s[i] = v.to_array();
            if i < n {
                state.node_pos_rel_hub_m[i + 1] = b.to_array();
                state.node_vel_rel_hub_m_s[i + 1] = v.to_array();
                let l = b.length();
                let e = b / l;
                let drive = (self.voltage_v[i] - self.cfg.model.wind_potential_v).max(0.0);
                thrust += (sun - e * sun.dot(e)) * (k * drive * l);
            }
            state.tension_main_root_n[i] = 0.0;
            state.tension_aux_n[i] = 0.0;
            state.voltage_applied_v[i] = if i < n { self.voltage_v[i] } else { 0.0 };
            state.ru_force_applied_n[i] = if i < n {
                self.force_n[i].to_array()
            } else {
                [0.0; 3]
            };
        }
        state.hub_torque_applied_nm = self.hub_torque_nm.to_array();
        // A rigid disc: no hub attitude of its own (the hub torque acts on the whole disc).
        state.rigid_hub = 0;
        state.reserved_hub = 0;
        state.hub_axis = [0.0; 3];
        state.hub_angular_velocity_hub_rad_s = [0.0; 3];
        state.nutation_rad = 0.0;
        state.libration_rad = [0.0; MAX_MAIN_TETHERS];
        state.centre_of_mass_m = [0.0; 3];
        state.centre_of_thrust_m = [0.0; 3];
        state.disturbance_torque_nm = [0.0; 3];
        state.tether_torque_nm = [0.0; 3];
        state.gravity_gradient_torque_nm = [0.0; 3];
        state.thrust_n = thrust.to_array();
        state.solar_wind_speed_m_s = self.cfg.model.solar_wind_speed_m_s;
        let w = self.model.body_rate(self.euler, self.rate);
        let h = self.angular_momentum_s();
        state.spin_axis_true = h.normalize().to_array();
        state.energy_internal_j = 0.5 * w.dot(self.model.inertia() * w);
        state.angular_momentum_internal_nms = h.to_array();
        state.slack_elements = 0;
        state.counters.steps = self.steps;
        state.counters.commands_received = self.commands_received;
        state.counters.commands_rejected = self.commands_rejected;
        state.counters.values_clamped = self.values_clamped;
    }
}
