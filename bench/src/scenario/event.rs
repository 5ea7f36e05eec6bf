//! The timeline of a scenario: events at given simulated times.
//!
//! Two kinds of events: those the processes apply themselves at the first step with
//! `t >= at-s` (sent as timed [`BenchControl`] messages before `Start`, so lockstep runs stay
//! deterministic), and those the bench performs on a process (kill, pause, resume, restart,
//! cpu-hog) at the wall time the simulated time is reached. Timing faults (`delay`, `jitter`,
//! `drop`, `stale`, `slow-compute`, `cpu-hog`) and the sensor faults (`position-bias`,
//! `position-dropout`) last from `at-s` to `until-s` (or for `duration-s`, or to the end of the
//! run).

use super::faults::{DistributionKeys, DistributionName, KeyProblem, TimingStream};
use esail_bus::faults::{
    Distribution, FaultKind, FaultStream, FaultWindow, MAX_SLOW_COMPUTE_US, PositionFault,
    PositionFaultKind, encode_slow_compute, encode_stream_fault,
};
use esail_bus::{BenchControl, ControlKind, Header, ProcessKind};
use serde::{Deserialize, Serialize};

/// One entry of `[[event]]`: what happens and when.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimedEvent {
    /// Simulated time at which the event takes effect, s (key `at-s`).
    pub at_s: f64,
    /// End of a fault window, simulated s (key `until-s`, or `at-s` + `duration-s`); `None`:
    /// to the end of the run (and for events that are not windows).
    pub until_s: Option<f64>,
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
    /// A constant offset on remote unit `unit`'s (1-based) position as the estimator reads it.
    PositionBias {
        /// Remote unit number, 1..=N.
        unit: u32,
        /// The offset, m, S axes.
        bias_m: [f64; 3],
    },
    /// No reading of remote unit `unit` (1-based) at the estimator.
    PositionDropout {
        /// Remote unit number, 1..=N.
        unit: u32,
    },
    /// A fixed delay on each sample of `stream`.
    Delay {
        /// The stream.
        stream: TimingStream,
        /// The delay, ms: wall time in realtime; simulated time, rounded up to whole control
        /// ticks, in lockstep.
        delay_ms: f64,
    },
    /// A random extra delay per sample of `stream`, from a seeded distribution (ms).
    Jitter {
        /// The stream.
        stream: TimingStream,
        /// The distribution.
        distribution: DistributionName,
        /// Uniform: lower bound, ms.
        min_ms: Option<f64>,
        /// Uniform: upper bound, ms.
        max_ms: Option<f64>,
        /// Normal, exponential: mean, ms.
        mean_ms: Option<f64>,
        /// Normal: standard deviation, ms.
        std_ms: Option<f64>,
        /// Empirical: a report.json of an earlier run (relative to the scenario).
        from_report: Option<String>,
        /// Empirical: the latency histogram of that report to replay.
        hop: Option<String>,
        /// Empirical: its percentiles p50, p90, p99, p999 in ms (read when parsed).
        #[serde(skip)]
        profile_ms: Option<[f64; 4]>,
    },
    /// Samples of `stream` lost: each with `probability`, or `burst` in a row in every
    /// `every`.
    Drop {
        /// The stream.
        stream: TimingStream,
        /// Probability of losing each sample, [0, 1].
        probability: Option<f64>,
        /// Samples lost in a row.
        burst: Option<u32>,
        /// ...in every this many samples.
        every: Option<u32>,
    },
    /// The receiver of `stream` is handed the previous sample again.
    Stale {
        /// The stream.
        stream: TimingStream,
    },
    /// The process spends an extra time per answer (busy), `extra-us` or drawn from a
    /// distribution of the `-us` keys.
    SlowCompute {
        /// Which process (default controller).
        #[serde(default)]
        process: TargetProcess,
        /// A fixed extra time, µs.
        extra_us: Option<f64>,
        /// Or a distribution.
        distribution: Option<DistributionName>,
        /// Uniform: lower bound, µs.
        min_us: Option<f64>,
        /// Uniform: upper bound, µs.
        max_us: Option<f64>,
        /// Normal, exponential: mean, µs.
        mean_us: Option<f64>,
        /// Normal: standard deviation, µs.
        std_us: Option<f64>,
        /// Empirical: a report.json of an earlier run.
        from_report: Option<String>,
        /// Empirical: the histogram of that report to replay.
        hop: Option<String>,
        /// Empirical: its percentiles in µs (read when parsed).
        #[serde(skip)]
        profile_us: Option<[f64; 4]>,
    },
    /// A busy process on the target process's CPU for the window (realtime only).
    CpuHog {
        /// Which process (default controller).
        #[serde(default)]
        process: TargetProcess,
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

impl TargetProcess {
    /// The bus's process kind.
    pub fn kind(self) -> ProcessKind {
        match self {
            TargetProcess::Estimator => ProcessKind::Estimator,
            TargetProcess::Controller => ProcessKind::Controller,
        }
    }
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

    /// True for the kinds that last a window (`until-s`, `duration-s`).
    pub fn is_window(&self) -> bool {
        matches!(
            self,
            EventAction::Delay { .. }
                | EventAction::Jitter { .. }
                | EventAction::Drop { .. }
                | EventAction::Stale { .. }
                | EventAction::SlowCompute { .. }
                | EventAction::CpuHog { .. }
                | EventAction::PositionBias { .. }
                | EventAction::PositionDropout { .. }
        )
    }

    /// The stream of a timing fault and what it does to each sample, or the first key that
    /// is wrong. `None` for the other kinds.
    pub fn stream_fault(&self) -> Option<Result<(FaultStream, FaultKind), KeyProblem>> {
        let (stream, kind) = match *self {
            EventAction::Delay { stream, delay_ms } => (stream, Ok(FaultKind::Delay { delay_ms })),
            EventAction::Jitter {
                stream,
                distribution,
                min_ms,
                max_ms,
                mean_ms,
                std_ms,
                profile_ms,
                ..
            } => {
                let keys = DistributionKeys {
                    name: distribution,
                    min: min_ms,
                    max: max_ms,
                    mean: mean_ms,
                    std: std_ms,
                    profile: profile_ms,
                    unit: "ms",
                };
                (
                    stream,
                    keys.resolve()
                        .map(|distribution_ms| FaultKind::Jitter { distribution_ms }),
                )
            }
            EventAction::Drop {
                stream,
                probability,
                burst,
                every,
            } => (stream, drop_kind(probability, burst, every)),
            EventAction::Stale { stream } => (stream, Ok(FaultKind::Stale)),
            _ => return None,
        };
        Some(kind.map(|k| (stream.bus(), k)))
    }

    /// The process and extra-time distribution (µs) of a slow-compute event, or the first
    /// key that is wrong. `None` for the other kinds.
    pub fn slow_compute(&self) -> Option<Result<(TargetProcess, Distribution), KeyProblem>> {
        let EventAction::SlowCompute {
            process,
            extra_us,
            distribution,
            min_us,
            max_us,
            mean_us,
            std_us,
            profile_us,
            ..
        } = *self
        else {
            return None;
        };
        let resolved = match (extra_us, distribution) {
            (Some(x), None) if x.is_finite() && (0.0..=MAX_SLOW_COMPUTE_US).contains(&x) => {
                Ok(Distribution::Constant { value: x })
            }
            (Some(x), None) => Err((
                "extra-us".into(),
                format!("a time in [0, {MAX_SLOW_COMPUTE_US}] µs"),
                x.to_string(),
            )),
            (None, Some(name)) => DistributionKeys {
                name,
                min: min_us,
                max: max_us,
                mean: mean_us,
                std: std_us,
                profile: profile_us,
                unit: "us",
            }
            .resolve(),
            (Some(_), Some(_)) => Err((
                "extra-us".into(),
                "either extra-us or a distribution, not both".into(),
                "both".into(),
            )),
            (None, None) => Err((
                "extra-us".into(),
                "extra-us or a distribution (with its -us keys)".into(),
                "neither".into(),
            )),
        };
        Some(resolved.map(|d| (process, d)))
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
            EventAction::PositionBias { .. } => "position-bias",
            EventAction::PositionDropout { .. } => "position-dropout",
            EventAction::Delay { .. } => "delay",
            EventAction::Jitter { .. } => "jitter",
            EventAction::Drop { .. } => "drop",
            EventAction::Stale { .. } => "stale",
            EventAction::SlowCompute { .. } => "slow-compute",
            EventAction::CpuHog { .. } => "cpu-hog",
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

fn drop_kind(
    probability: Option<f64>,
    burst: Option<u32>,
    every: Option<u32>,
) -> Result<FaultKind, KeyProblem> {
    match (probability, burst, every) {
        (Some(p), None, None) if (0.0..=1.0).contains(&p) => Ok(FaultKind::Drop { probability: p }),
        (Some(p), None, None) => Err((
            "probability".into(),
            "a probability in [0, 1]".into(),
            p.to_string(),
        )),
        (None, Some(burst), Some(every)) if burst >= 1 && burst <= every => {
            Ok(FaultKind::DropBurst { burst, every })
        }
        (None, Some(burst), Some(every)) => Err((
            "burst".into(),
            format!("1 <= burst <= every = {every}"),
            burst.to_string(),
        )),
        _ => Err((
            "probability".into(),
            "either `probability`, or `burst` and `every`".into(),
            "another combination".into(),
        )),
    }
}

impl TimedEvent {
    /// The end of the event's window, s (infinite: to the end of the run).
    pub fn end_s(&self) -> f64 {
        self.until_s.unwrap_or(f64::INFINITY)
    }

    /// The stream and window of a timing fault (`None` for other kinds or wrong keys, which
    /// [`crate::scenario::Scenario::validate`] reports).
    pub fn fault_window(&self) -> Option<(FaultStream, FaultWindow)> {
        let (stream, kind) = self.action.stream_fault()?.ok()?;
        Some((
            stream,
            FaultWindow {
                from_s: self.at_s,
                until_s: self.end_s(),
                kind,
            },
        ))
    }

    /// The window of a `position-bias` or `position-dropout` event (`None` for other kinds).
    pub fn position_fault(&self) -> Option<PositionFault> {
        let (unit, kind) = match self.action {
            EventAction::PositionBias { unit, bias_m } => {
                (unit, PositionFaultKind::Bias { bias_m })
            }
            EventAction::PositionDropout { unit } => (unit, PositionFaultKind::Dropout),
            _ => return None,
        };
        Some(PositionFault {
            unit: unit.saturating_sub(1),
            from_s: self.at_s,
            until_s: self.end_s(),
            kind,
        })
    }

    /// The timed control message the processes apply, for the events they handle; `None` for
    /// the events the bench performs itself. `setpoint` is the full setpoint in force after this
    /// event (the bench resolves omitted keys, so a process always receives every value);
    /// `seed` is the scenario's, for the fault draws.
    pub fn to_control(
        &self,
        run_id: u64,
        setpoint: &SetpointDeg,
        seed: u64,
    ) -> Option<BenchControl> {
        if let Some((stream, window)) = self.fault_window() {
            let mut msg = encode_stream_fault(stream, &window, seed);
            msg.header.run_id = run_id;
            return Some(msg);
        }
        if let Some(Ok((process, distribution_us))) = self.action.slow_compute() {
            let mut msg = encode_slow_compute(
                process.kind(),
                self.at_s,
                self.end_s(),
                distribution_us,
                seed,
            );
            msg.header.run_id = run_id;
            return Some(msg);
        }
        if let Some(fault) = self.position_fault() {
            let mut msg = fault.encode();
            msg.header.run_id = run_id;
            return Some(msg);
        }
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
            EventAction::Delay { .. }
            | EventAction::Jitter { .. }
            | EventAction::Drop { .. }
            | EventAction::Stale { .. }
            | EventAction::SlowCompute { .. }
            | EventAction::CpuHog { .. }
            | EventAction::PositionBias { .. }
            | EventAction::PositionDropout { .. }
            | EventAction::Kill { .. }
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
            until_s: None,
            action: EventAction::VoltageStuck {
                tether: 3,
                voltage_kv: 40.0,
            },
        };
        let msg = ev.to_control(7, &sp, 0).unwrap();
        assert_eq!(msg.kind(), Ok(ControlKind::VoltageStuck));
        assert_eq!(msg.index, 2);
        assert_eq!(msg.values[0], 40e3);
        assert_eq!(msg.header.sim_time_s, 12.5);
        assert_eq!(msg.header.run_id, 7);
        let kill = TimedEvent {
            at_s: 1.0,
            until_s: None,
            action: EventAction::Kill {
                process: TargetProcess::Controller,
            },
        };
        assert!(kill.to_control(7, &sp, 0).is_none());
    }
}
