//! From a controller's [`Command`] to the plant's [`ActuatorInput`]: non-finite commands are
//! rejected whole, values are clamped to the actuator limits (and counted), actuators whose
//! bit is clear keep their safe value. Faults (a stuck tether voltage, a failed thruster)
//! are applied by the plant on top of the input.

use crate::config::{ActuatorLimits, SailConfig};
use crate::math::DVec3;
use esail_bus::{Command, actuators};

/// The inputs the plant applies during a step: thrust at each remote unit, voltage of each
/// main tether, torque on the hub. Allocated once and reused.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuatorInput {
    /// Force on each remote unit, N, S axes.
    pub ru_force_n: Vec<DVec3>,
    /// Voltage of each main tether, V.
    pub voltage_v: Vec<f64>,
    /// Torque on the hub, N·m, S axes (ignored by the lumped-mass hub of the NPFEM model).
    pub hub_torque_nm: DVec3,
}

impl ActuatorInput {
    /// The safe input: no thrust, every tether at the baseline voltage, no hub torque.
    pub fn safe(cfg: &SailConfig) -> ActuatorInput {
        let n = cfg.mesh.main_tethers;
        ActuatorInput {
            ru_force_n: vec![DVec3::ZERO; n],
            voltage_v: vec![cfg.propulsion.voltage_v; n],
            hub_torque_nm: DVec3::ZERO,
        }
    }

    /// Number of main tethers it drives.
    pub fn n_main(&self) -> usize {
        self.voltage_v.len()
    }
}

/// The limits and safe values [`validate_command`] applies.
#[derive(Debug, Clone, PartialEq)]
pub struct ActuationLimits {
    /// Clamping limits.
    pub limits: ActuatorLimits,
    /// Voltage of a tether whose actuator bit is clear, V.
    pub baseline_voltage_v: f64,
    /// Number of main tethers.
    pub n_main: usize,
}

impl ActuationLimits {
    /// The limits of a sail config.
    pub fn from_config(cfg: &SailConfig) -> ActuationLimits {
        ActuationLimits {
            limits: cfg.actuators.clone(),
            baseline_voltage_v: cfg.propulsion.voltage_v,
            n_main: cfg.mesh.main_tethers,
        }
    }
}

/// What [`validate_command`] did with a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct CommandVerdict {
    /// The command was refused as a whole (`input` untouched).
    pub rejected: Option<Rejection>,
    /// Number of values clamped to a limit (a force or torque vector counts once).
    pub clamped_values: u32,
}

/// Why a command was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum Rejection {
    /// It was computed for another number of main tethers.
    #[error("command for {got} main tethers, the sail has {expected}")]
    WrongTetherCount {
        /// Tethers in the command.
        got: u32,
        /// Tethers of the sail.
        expected: u32,
    },
    /// A value of an actuator it drives is NaN or infinite.
    #[error("non-finite {field} value at index {index}")]
    NonFinite {
        /// Which field.
        field: &'static str,
        /// Index in it (tether or remote unit; 0 for the hub torque).
        index: usize,
    },
}

/// Turn `cmd` into `input`. A rejected command leaves `input` as it was (the caller keeps
/// the previous active input). Allocation-free.
pub fn validate_command(
    cmd: &Command,
    limits: &ActuationLimits,
    input: &mut ActuatorInput,
) -> CommandVerdict {
    let n = limits.n_main;
    if cmd.n_main as usize != n || input.n_main() != n {
        return CommandVerdict {
            rejected: Some(Rejection::WrongTetherCount {
                got: cmd.n_main,
                expected: n as u32,
            }),
            clamped_values: 0,
        };
    }
    if let Some(rejection) = first_non_finite(cmd, n) {
        return CommandVerdict {
            rejected: Some(rejection),
            clamped_values: 0,
        };
    }
    let lim = &limits.limits;
    let mut clamped = 0;
    let thrust = cmd.actuators & actuators::THRUST != 0;
    for (i, f) in input.ru_force_n.iter_mut().enumerate() {
        *f = if thrust {
            clamp_norm(
                DVec3::from_array(cmd.ru_force_n[i]),
                lim.max_thrust_n,
                &mut clamped,
            )
        } else {
            DVec3::ZERO
        };
    }
    let voltage = cmd.actuators & actuators::VOLTAGE != 0;
    for (i, v) in input.voltage_v.iter_mut().enumerate() {
        *v = if voltage {
            let raw = cmd.voltage_v[i];
            let c = raw.clamp(lim.min_voltage_v, lim.max_voltage_v);
            clamped += u32::from(c != raw);
            c
        } else {
            limits.baseline_voltage_v
        };
    }
    input.hub_torque_nm = if cmd.actuators & actuators::HUB_TORQUE != 0 {
        clamp_norm(
            DVec3::from_array(cmd.hub_torque_nm),
            lim.max_hub_torque_nm,
            &mut clamped,
        )
    } else {
        DVec3::ZERO
    };
    CommandVerdict {
        rejected: None,
        clamped_values: clamped,
    }
}

fn first_non_finite(cmd: &Command, n: usize) -> Option<Rejection> {
    let bad = |field, index| Some(Rejection::NonFinite { field, index });
    let thrust = cmd.actuators & actuators::THRUST != 0;
    if let Some(i) = (0..n).find(|&i| thrust && cmd.ru_force_n[i].iter().any(|c| !c.is_finite())) {
        return bad("ru_force_n", i);
    }
    let voltage = cmd.actuators & actuators::VOLTAGE != 0;
    if let Some(i) = (0..n).find(|&i| voltage && !cmd.voltage_v[i].is_finite()) {
        return bad("voltage_v", i);
    }
    if cmd.actuators & actuators::HUB_TORQUE != 0
        && cmd.hub_torque_nm.iter().any(|c| !c.is_finite())
    {
        return bad("hub_torque_nm", 0);
    }
    None
}

/// `v` scaled down to magnitude `max` if longer (direction kept), counting a clamp.
fn clamp_norm(v: DVec3, max: f64, clamped: &mut u32) -> DVec3 {
    let len = v.length();
    if len > max {
        *clamped += 1;
        if len > 0.0 {
            v * (max / len)
        } else {
            DVec3::ZERO
        }
    } else {
        v
    }
}

/// Actuator faults, applied by the plant on top of every input (scenario events).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Faults {
    /// Tether i's voltage is stuck at this value, V (`None`: healthy).
    pub voltage_stuck_v: Vec<Option<f64>>,
    /// Remote unit i's thruster gives no force.
    pub thruster_failed: Vec<bool>,
    /// Main tether i was severed at this element (0 at the hub): for good, and with its
    /// voltage off (set by [`crate::Plant::cut_tether`], which also removes the element).
    pub tether_cut: Vec<Option<usize>>,
}

impl Faults {
    /// No fault on a sail of `n_main` tethers.
    pub fn none(n_main: usize) -> Faults {
        Faults {
            voltage_stuck_v: vec![None; n_main],
            thruster_failed: vec![false; n_main],
            tether_cut: vec![None; n_main],
        }
    }

    /// Clear every fault that can heal: stuck voltages and failed thrusters (a severed
    /// tether stays severed).
    pub fn clear(&mut self) {
        self.voltage_stuck_v.iter_mut().for_each(|v| *v = None);
        self.thruster_failed.iter_mut().for_each(|f| *f = false);
    }

    /// Whether any fault is active.
    pub fn any(&self) -> bool {
        self.voltage_stuck_v.iter().any(Option::is_some)
            || self.thruster_failed.iter().any(|&f| f)
            || self.tether_cut.iter().any(Option::is_some)
    }

    /// Write into `applied` what the actuators really do given `commanded` (no allocation).
    pub fn apply(&self, commanded: &ActuatorInput, applied: &mut ActuatorInput) {
        for (i, f) in applied.ru_force_n.iter_mut().enumerate() {
            let failed = self.thruster_failed.get(i).copied().unwrap_or(false);
            *f = if failed {
                DVec3::ZERO
            } else {
                commanded.ru_force_n[i]
            };
        }
        for (i, v) in applied.voltage_v.iter_mut().enumerate() {
            let cut = self.tether_cut.get(i).is_some_and(Option::is_some);
            *v = if cut {
                // A severed tether's high-voltage circuit is switched off.
                0.0
            } else {
                self.voltage_stuck_v
                    .get(i)
                    .copied()
                    .flatten()
                    .unwrap_or(commanded.voltage_v[i])
            };
        }
        applied.hub_torque_nm = commanded.hub_torque_nm;
    }
}
