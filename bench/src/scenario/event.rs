//! The timeline of a scenario: events at given simulated times.
//!
//! Two kinds of events: those the processes apply themselves at the first step with
//! `t >= at-s` (sent as timed [`BenchControl`] messages before `Start`, so lockstep runs stay
//! deterministic), and those the bench performs on a process (kill, pause, resume, restart) at the
//! wall time the simulated time is reached.

use esail_bus::{BenchControl, ControlKind, Header};
use serde::{Deserialize, Serialize};

/// One entry of `[[event]]`: what happens and when.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimedEvent {
    /// Simulated time at which the event takes effect, s (key `at-s`).
    pub at_s: f64,
    /// What happens.
    pub action: EventAction,
}

/// What an event does (key `kind`, then the keys of that kind).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "kind",
    rename_all = "kebab-case",
    rename_all_fields = "kebab-case",
    deny_unknown_fields
)]
pub enum EventAction {
    /// New setpoint; an omitted key keeps its previous value.
    Setpoint {
        /// Sail angle α, degrees (negative: (|α|, δ + 180°)).
        sail_angle_deg: Option<f64>,
        /// Clock angle δ, degrees.
        clock_angle_deg: Option<f64>,
        /// Spin rate, rad/s.
        spin_rate_rad_s: Option<f64>,
    },
    /// New solar-wind speed, km/s (replaces the sail's profile from then on).
    SolarWind {
        /// Speed, km/s.
        speed_km_s: f64,
    },
    /// The voltage of main tether `tether` (1-based) is stuck at `voltage-kv`.
    VoltageStuck {
        /// Tether number, 1..=N.
        tether: u32,
        /// Stuck voltage, kV.
        voltage_kv: f64,
    },
    /// The thruster of remote unit `unit` (1-based) gives no force from then on.
    ThrusterFailed {
        /// Remote unit number, 1..=N.
        unit: u32,
    },
    /// Every fault is cleared (a severed tether stays severed).
    ClearFaults,
    /// Main tether `tether` (1-based) is severed for good at its element `element` (1 at the
    /// hub): the element carries no force, the tether's voltage is off (lumped NPFEM only).
    TetherCut {
        /// Tether number, 1..=N.
        tether: u32,
        /// Element number from the hub, 1..=elements-per-main-tether.
        element: u32,
    },
    /// Delay before each publication on `stream` (0 clears it).
    InjectDelay {
        /// The stream delayed.
        stream: DelayedStream,
        /// Added delay, ms of wall time.
        delay_ms: f64,
    },
    /// The process is killed (SIGKILL).
    Kill {
        /// Which process (default controller).
        #[serde(default)]
        process: TargetProcess,
    },
    /// The process is paused (SIGSTOP).
    Pause {
        /// Which process (default controller).
        #[serde(default)]
        process: TargetProcess,
    },
    /// The process is resumed (SIGCONT).
    Resume {
        /// Which process (default controller).
        #[serde(default)]
        process: TargetProcess,
    },
    /// The process is killed if alive and a new one started with the same settings.
    Restart {
        /// Which process (default controller).
        #[serde(default)]
        process: TargetProcess,
    },
}

/// A stream an [`EventAction::InjectDelay`] applies to; the wire index is that of
/// [`ControlKind::InjectDelay`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DelayedStream {
    /// Plant state (index 0).
    State,
    /// Estimate (index 1).
    Estimate,
    /// Command (index 2).
    Command,
}

/// A process the bench may act on during a run (the plant is the run: it is never a target).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TargetProcess {
    /// esail-estimator.
    Estimator,
    /// esail-controller (the default).
    #[default]
    Controller,
}

/// What the bench does to a process (see [`EventAction::process_action`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProcessAction {
    /// SIGKILL.
    Kill,
    /// SIGSTOP.
    Pause,
    /// SIGCONT.
    Resume,
    /// Kill (if alive) and start again.
    Restart,
}

impl EventAction {
    /// The action on a process, for the events the bench performs itself.
    pub fn process_action(&self) -> Option<(ProcessAction, TargetProcess)> {
        match *self {
            EventAction::Kill { process } => Some((ProcessAction::Kill, process)),
            EventAction::Pause { process } => Some((ProcessAction::Pause, process)),
            EventAction::Resume { process } => Some((ProcessAction::Resume, process)),
            EventAction::Restart { process } => Some((ProcessAction::Restart, process)),
            _ => None,
        }
    }

    /// Short name of the kind, as written in the file.
    pub fn kind_name(&self) -> &'static str {
        match self {
            EventAction::Setpoint { .. } => "setpoint",
            EventAction::SolarWind { .. } => "solar-wind",
            EventAction::VoltageStuck { .. } => "voltage-stuck",
            EventAction::ThrusterFailed { .. } => "thruster-failed",
            EventAction::ClearFaults => "clear-faults",
            EventAction::TetherCut { .. } => "tether-cut",
            EventAction::InjectDelay { .. } => "inject-delay",
            EventAction::Kill { .. } => "kill",
            EventAction::Pause { .. } => "pause",
            EventAction::Resume { .. } => "resume",
            EventAction::Restart { .. } => "restart",
        }
    }
}

/// A setpoint in the units of the scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct SetpointDeg {
    /// Sail angle α, degrees.
    pub sail_angle_deg: f64,
    /// Clock angle δ, degrees.
    pub clock_angle_deg: f64,
    /// Spin rate Ω, rad/s.
    pub spin_rate_rad_s: f64,
}

impl SetpointDeg {
    /// The same attitude with α in [0°, 180°] and δ in (−180°, 180°] (physics.md section 1: a
    /// negative α means (|α|, δ + 180°)).
    pub fn normalized(&self) -> SetpointDeg {
        let (mut alpha, mut delta) = (self.sail_angle_deg, self.clock_angle_deg);
        if alpha < 0.0 {
            alpha = -alpha;
            delta += 180.0;
        }
        delta = wrap_deg(delta);
        SetpointDeg {
            sail_angle_deg: alpha,
            clock_angle_deg: delta,
            spin_rate_rad_s: self.spin_rate_rad_s,
        }
    }

    /// This setpoint changed by the keys an [`EventAction::Setpoint`] gives.
    pub fn updated(&self, sail: Option<f64>, clock: Option<f64>, spin: Option<f64>) -> Self {
        SetpointDeg {
            sail_angle_deg: sail.unwrap_or(self.sail_angle_deg),
            clock_angle_deg: clock.unwrap_or(self.clock_angle_deg),
            spin_rate_rad_s: spin.unwrap_or(self.spin_rate_rad_s),
        }
    }
}

/// An angle in degrees wrapped to (−180°, 180°].
pub fn wrap_deg(angle_deg: f64) -> f64 {
    let wrapped = (angle_deg + 180.0).rem_euclid(360.0) - 180.0;
    if wrapped == -180.0 { 180.0 } else { wrapped }
}

impl TimedEvent {
    /// The timed control message the processes apply, for the events they handle; `None` for
    /// the events the bench performs itself. `setpoint` is the full setpoint in force after this
    /// event (the bench resolves omitted keys, so a process always receives every value).
    pub fn to_control(&self, run_id: u64, setpoint: &SetpointDeg) -> Option<BenchControl> {
        let (kind, index, values) = match self.action {
            EventAction::Setpoint { .. } => {
                let sp = setpoint.normalized();
                (
                    ControlKind::Setpoint,
                    0,
                    [
                        sp.sail_angle_deg.to_radians(),
                        sp.clock_angle_deg.to_radians(),
                        sp.spin_rate_rad_s,
                        0.0,
                    ],
                )
            }
            EventAction::SolarWind { speed_km_s } => {
                (ControlKind::SolarWind, 0, [speed_km_s * 1e3, 0.0, 0.0, 0.0])
            }
            EventAction::VoltageStuck { tether, voltage_kv } => (
                ControlKind::VoltageStuck,
                tether - 1,
                [voltage_kv * 1e3, 0.0, 0.0, 0.0],
            ),
            EventAction::ThrusterFailed { unit } => {
                (ControlKind::ThrusterFailed, unit - 1, [0.0; 4])
            }
            EventAction::ClearFaults => (ControlKind::ClearFaults, 0, [0.0; 4]),
            EventAction::TetherCut { tether, element } => (
                ControlKind::TetherCut,
                tether - 1,
                [f64::from(element - 1), 0.0, 0.0, 0.0],
            ),
            EventAction::InjectDelay { stream, delay_ms } => (
                ControlKind::InjectDelay,
                stream as u32,
                [delay_ms * 1e-3, 0.0, 0.0, 0.0],
            ),
            EventAction::Kill { .. }
            | EventAction::Pause { .. }
            | EventAction::Resume { .. }
            | EventAction::Restart { .. } => return None,
        };
        let mut msg = BenchControl::new(kind);
        msg.header = Header {
            run_id,
            sim_time_s: self.at_s,
            ..Header::ZERO
        };
        msg.index = index;
        msg.values = values;
        Some(msg)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_sail_angle_flips_the_clock_angle() {
        let sp = SetpointDeg {
            sail_angle_deg: -30.0,
            clock_angle_deg: 90.0,
            spin_rate_rad_s: 0.004,
        };
        let n = sp.normalized();
        assert_eq!(n.sail_angle_deg, 30.0);
        assert_eq!(n.clock_angle_deg, -90.0);
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert_eq!(wrap_deg(540.0), 180.0);
        assert_eq!(wrap_deg(-190.0), 170.0);
    }

    #[test]
    fn control_messages_carry_si_units_and_zero_based_indices() {
        let sp = SetpointDeg {
            sail_angle_deg: 55.0,
            clock_angle_deg: 90.0,
            spin_rate_rad_s: 0.004,
        };
        let ev = TimedEvent {
            at_s: 12.5,
            action: EventAction::VoltageStuck {
                tether: 3,
                voltage_kv: 40.0,
            },
        };
        let msg = ev.to_control(7, &sp).unwrap();
        assert_eq!(msg.kind(), Ok(ControlKind::VoltageStuck));
        assert_eq!(msg.index, 2);
        assert_eq!(msg.values[0], 40e3);
        assert_eq!(msg.header.sim_time_s, 12.5);
        assert_eq!(msg.header.run_id, 7);
        let kill = TimedEvent {
            at_s: 1.0,
            action: EventAction::Kill {
                process: TargetProcess::Controller,
            },
        };
        assert!(kill.to_control(7, &sp).is_none());
    }
}
