//! The payloads. Field order is part of the protocol (see the crate docs).

use crate::{MAX_MAIN_TETHERS, MAX_NODES};
use iceoryx2::prelude::ZeroCopySend;

/// Three components of a vector, in the frame and unit the field name says.
pub type Vec3 = [f64; 3];

/// Header carried by every payload; it is what makes per-hop latency measurable.
///
/// `#[repr(C)]`: shared memory layout, read by processes built separately.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct Header {
    /// Identifier of the run (chosen by whoever starts it; the bench uses a random u64).
    pub run_id: u64,
    /// Sequence number of this sample on its stream, from 0.
    pub seq: u64,
    /// Simulated time of the plant state this sample belongs to, s.
    pub sim_time_s: f64,
    /// Plant step index of that state (sim_time_s = step · dt).
    pub step: u64,
    /// CLOCK_MONOTONIC time at which the sample was published, ns.
    pub publish_time_ns: u64,
}

impl Header {
    /// A header with every field zero.
    pub const ZERO: Header = Header {
        run_id: 0,
        seq: 0,
        sim_time_s: 0.0,
        step: 0,
        publish_time_ns: 0,
    };
}

/// Which plant state a derived sample (estimate, command) was computed from.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct SourceRef {
    /// `header.seq` of the plant state.
    pub state_seq: u64,
    /// `header.publish_time_ns` of the plant state, ns.
    pub state_publish_time_ns: u64,
    /// CLOCK_MONOTONIC time the upstream sample (state for an estimate, estimate for a
    /// command) was received by the publisher of this sample, ns.
    pub received_time_ns: u64,
    /// Time spent computing this sample after it was received, ns.
    pub compute_ns: u64,
}

impl SourceRef {
    /// Every field zero.
    pub const ZERO: SourceRef = SourceRef {
        state_seq: 0,
        state_publish_time_ns: 0,
        received_time_ns: 0,
        compute_ns: 0,
    };
}

/// The plant's state at a control tick: what the estimator reads (remote units), what the
/// recorder keeps (all nodes) and the plant's own diagnostics and counters.
///
/// `#[repr(C)]` with fixed arrays: ~100 KiB written in place in shared memory; only the first
/// `n_main` / `n_nodes` entries are meaningful.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("esail.PlantState.v5")]
#[repr(C)]
pub struct PlantState {
    /// Header; `seq` counts published states.
    pub header: Header,
    /// Number of main tethers (= remote units) in use.
    pub n_main: u32,
    /// Number of nodes in use in `node_pos_rel_hub_m` / `node_vel_rel_hub_m_s`.
    pub n_nodes: u32,
    /// Plant integration step, s.
    pub dt_s: f64,
    /// Hub centre position, heliocentric, m.
    pub hub_pos_helio_m: Vec3,
    /// Hub centre velocity, heliocentric, m/s.
    pub hub_vel_helio_m_s: Vec3,
    /// Remote unit i position relative to the hub, m (S axes).
    pub ru_pos_rel_hub_m: [Vec3; MAX_MAIN_TETHERS],
    /// Remote unit i velocity relative to the hub, m/s (S axes).
    pub ru_vel_rel_hub_m_s: [Vec3; MAX_MAIN_TETHERS],
    /// Every node's position relative to the hub, m (node 0 is the hub itself).
    pub node_pos_rel_hub_m: [Vec3; MAX_NODES],
    /// Every node's velocity relative to the hub, m/s.
    pub node_vel_rel_hub_m_s: [Vec3; MAX_NODES],
    /// Tension in the root element of each main tether, N.
    pub tension_main_root_n: [f64; MAX_MAIN_TETHERS],
    /// Tension in each auxiliary tether (its most loaded element), N; 0 without auxiliary tethers.
    pub tension_aux_n: [f64; MAX_MAIN_TETHERS],
    /// Voltage applied to each main tether in the step that produced this state, V.
    pub voltage_applied_v: [f64; MAX_MAIN_TETHERS],
    /// Force applied at each remote unit in that step, N (S axes).
    pub ru_force_applied_n: [Vec3; MAX_MAIN_TETHERS],
    /// Hub torque applied in that step, N·m (S axes; ignored by the lumped-mass hub).
    pub hub_torque_applied_nm: Vec3,
    /// 1 when the plant has a rigid hub with attitude (`model = "rigid-hub"`, physics.md §4)
    /// and the `hub_*`, `nutation_rad` and `libration_rad` fields are meaningful; 0 for the
    /// lumped-mass hub and the reduced model (the fields are then 0).
    pub rigid_hub: u32,
    /// Padding, always 0.
    pub reserved_hub: u32,
    /// Hub axis (unit, the cylinder's symmetry axis), S axes.
    pub hub_axis: Vec3,
    /// Hub angular velocity in the hub's own frame (z along the hub axis), rad/s: what a
    /// gyro on the hub reads. Its z component is the hub's spin rate.
    pub hub_angular_velocity_hub_rad_s: Vec3,
    /// Nutation: angle between the hub axis and the true spin axis `spin_axis_true`, rad.
    pub nutation_rad: f64,
    /// In-plane libration of each main tether, rad: the signed angle about the hub axis from
    /// the hub-fixed radial direction of its attachment point to the chord attachment point →
    /// remote unit (positive with the spin).
    pub libration_rad: [f64; MAX_MAIN_TETHERS],
    /// Centre of mass of the whole sail relative to the hub centre, m (S axes).
    pub centre_of_mass_m: Vec3,
    /// Centre of thrust (study 3.81) relative to the hub centre, m: the propulsive nodal
    /// forces' centroid weighted by their magnitudes (the centre of mass without thrust).
    pub centre_of_thrust_m: Vec3,
    /// Propulsive disturbance torque (3.83), (centre of thrust − centre of mass) × thrust, N·m.
    pub disturbance_torque_nm: Vec3,
    /// Tether-tension torque on the hub about its centre (3.84), N·m.
    pub tether_torque_nm: Vec3,
    /// Gravity-gradient torque on the hub (3.67), N·m.
    pub gravity_gradient_torque_nm: Vec3,
    /// Total propulsive (solar-wind) force on the sail, N.
    pub thrust_n: Vec3,
    /// Solar-wind speed at this time, m/s.
    pub solar_wind_speed_m_s: f64,
    /// True spin axis (unit vector along the sail's internal angular momentum), S axes.
    pub spin_axis_true: Vec3,
    /// Internal energy (kinetic about the centre of mass + strain), J.
    pub energy_internal_j: f64,
    /// Internal angular momentum about the centre of mass, N·m·s (S axes).
    pub angular_momentum_internal_nms: Vec3,
    /// Number of slack (zero-tension) elements.
    pub slack_elements: u32,
    /// 1 while the watchdog has replaced the controller's command by the safe command.
    pub watchdog_active: u32,
    /// Plant counters since the start of the run.
    pub counters: PlantCounters,
    /// CLOCK_MONOTONIC deadline of this control tick, ns (realtime; 0 in lockstep).
    pub tick_scheduled_time_ns: u64,
    /// When the plant woke for this tick (lockstep: when it started it), ns.
    /// Tick lateness = wake − scheduled.
    pub tick_wake_time_ns: u64,
    /// `source.state_seq` of the command applied in the steps that follow this state;
    /// `u64::MAX` while the safe input is applied. Command age = `header.seq` − this.
    pub active_command_state_seq: u64,
    /// Timeline of the most recent command the plant received before publishing this state
    /// ([`CommandTiming::NONE`] before the first one): what the latency measurement reads.
    pub last_command: CommandTiming,
    /// 1 when the plant reels its main tethers out of the rigid hub (a sail with a
    /// `[deployment]` profile, docs/deployment.md) and the `deploy_*` fields are meaningful;
    /// 0 otherwise (they are then 0). The hub's own spin rate is
    /// `hub_angular_velocity_hub_rad_s[2]`.
    pub deploying: u32,
    /// Padding, always 0.
    pub reserved_deploy: u32,
    /// Deployed (unstretched) length of each main tether, exit point to remote unit, m.
    pub deploy_main_length_m: [f64; MAX_MAIN_TETHERS],
    /// Unstretched length of each auxiliary tether (tether i joins units i and i+1), m; 0
    /// without auxiliary tethers.
    pub deploy_aux_length_m: [f64; MAX_MAIN_TETHERS],
    /// Reel-out speed of the last step, m/s.
    pub deploy_reel_speed_m_s: f64,
    /// Spin rate of the sail: the remote units' mean angular rate about the total angular
    /// momentum, relative to the hub centre, rad/s.
    pub deploy_sail_spin_rate_rad_s: f64,
    /// Wrap angle: the hub's rotation against its tethers' roots (the mean over the main
    /// tethers of the in-plane angle from each exit point's radial direction to its root
    /// element), unwrapped, rad, positive when the hub leads (docs/deployment.md).
    pub deploy_wrap_angle_rad: f64,
    /// Root-element splits since the start of the run.
    pub deploy_splits: u64,
    /// Deployed (active) elements of each main tether, the root element included.
    pub deploy_main_elements: [u32; MAX_MAIN_TETHERS],
}

/// The full timeline of one control loop, from the state a command answers to the command's
/// arrival at the plant. Times are CLOCK_MONOTONIC, ns; the plant fills it from the
/// [`Command`] it received ([`CommandTiming::from_command`]).
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct CommandTiming {
    /// `header.seq` of the state the command answers.
    pub state_seq: u64,
    /// `header.seq` of the command.
    pub command_seq: u64,
    /// When the plant published that state, ns.
    pub state_publish_time_ns: u64,
    /// When the estimator received it, ns.
    pub estimator_received_ns: u64,
    /// Time the estimator spent computing, ns.
    pub estimator_compute_ns: u64,
    /// When the estimator published its estimate, ns.
    pub estimate_publish_time_ns: u64,
    /// When the controller received the estimate, ns.
    pub controller_received_ns: u64,
    /// Time the controller spent computing, ns.
    pub controller_compute_ns: u64,
    /// When the controller published the command, ns.
    pub command_publish_time_ns: u64,
    /// When the plant received the command, ns.
    pub plant_received_ns: u64,
    /// 1 once a command has been received (the other fields are meaningful).
    pub valid: u32,
    /// 1 when the command arrived after the control tick at which it was due (realtime).
    pub late: u32,
}

/// Counters the plant keeps since the start of the run.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct PlantCounters {
    /// Integration steps taken.
    pub steps: u64,
    /// Commands received.
    pub commands_received: u64,
    /// Commands rejected as a whole (non-finite values, wrong run id, wrong tether count).
    pub commands_rejected: u64,
    /// Command values clamped to an actuator limit.
    pub values_clamped: u64,
    /// Control ticks at which the command due had not arrived (realtime mode).
    pub deadline_misses: u64,
    /// Commands that arrived after the tick at which they were due.
    pub late_commands: u64,
    /// Times the watchdog switched to the safe command.
    pub watchdog_trips: u64,
    /// Realtime ticks that started later than their deadline by more than one period.
    pub overruns: u64,
}

/// The geometric spin-vector estimate computed from one plant state.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("esail.Estimate.v5")]
#[repr(C)]
pub struct Estimate {
    /// Header; `sim_time_s` and `step` are those of the source state.
    pub header: Header,
    /// The state this estimate was computed from.
    pub source: SourceRef,
    /// Number of main tethers.
    pub n_main: u32,
    /// 1 when the estimate is valid (enough non-degenerate remote units).
    pub valid: u32,
    /// Estimated spin axis n, unit vector, S axes.
    pub spin_axis: Vec3,
    /// Estimated spin axis in the orbital frame O.
    pub spin_axis_orbital: Vec3,
    /// Spin rate about n, rad/s.
    pub spin_rate_rad_s: f64,
    /// Sail angle α, rad, in [0, π].
    pub sail_angle_rad: f64,
    /// Clock angle δ, rad, in (−π, π].
    pub clock_angle_rad: f64,
    /// Euler angles (φ, θ, ψ) of the spin-plane frame in the orbital frame, 1-2-3, rad.
    pub euler_rad: Vec3,
    /// Their rates, rad/s (finite differences between successive estimates; 0 on the first).
    pub euler_rate_rad_s: Vec3,
    /// Coning angle of each main tether, rad (positive towards +n).
    pub coning_rad: [f64; MAX_MAIN_TETHERS],
    /// Angle between main tether i and i+1 in the spin plane, rad.
    pub adjacent_angle_rad: [f64; MAX_MAIN_TETHERS],
    /// Distance of each remote unit to the fitted plane, m.
    pub coplanarity_m: [f64; MAX_MAIN_TETHERS],
    /// Remote unit positions relative to the hub as the estimator saw them (with noise if
    /// configured), m, S axes. Controllers use them for the lever arms.
    pub ru_pos_rel_hub_m: [Vec3; MAX_MAIN_TETHERS],
    /// Hub position, heliocentric, m (for the orbital frame).
    pub hub_pos_helio_m: Vec3,
    /// Hub velocity, heliocentric, m/s.
    pub hub_vel_helio_m_s: Vec3,
    /// 1 when the plant has a rigid hub and the hub fields below are meaningful (the hub's
    /// gyro and attitude, passed through from [`PlantState`]); 0 otherwise (fields 0).
    pub hub_rate_valid: u32,
    /// Padding, always 0.
    pub reserved_hub: u32,
    /// Hub axis (unit), S axes.
    pub hub_axis: Vec3,
    /// Hub angular velocity in the hub frame (z along the hub axis), rad/s.
    pub hub_angular_velocity_hub_rad_s: Vec3,
    /// Nutation: angle between the hub axis and the estimated spin axis `spin_axis`, rad
    /// (0 when `valid` or `hub_rate_valid` is 0).
    pub nutation_rad: f64,
    /// Remote units the estimator flagged in this estimate and left out of it: bit i for unit
    /// i + 1 (no reading, or a reading inconsistent with the others' geometry).
    pub flagged_units: u64,
    /// How the spin axis of this estimate was found: an [`EstimateMethod`] as u32.
    pub method: u32,
    /// Padding, always 0.
    pub reserved_method: u32,
}

/// How an [`Estimate`] was found (its `method`): the configured method, or the fallback the
/// estimator took because of flagged remote units.
///
/// Carried on the wire as a `u32`; convert with `TryFrom<u32>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum EstimateMethod {
    /// No estimate computed (an echo answer, or before the first).
    NotEstimated = 0,
    /// Three-point on the configured units.
    ThreePoint = 1,
    /// Plane fit through every unit.
    PlaneFit = 2,
    /// Fallback: three-point on another triple of units, none of them flagged.
    OtherTriple = 3,
    /// Fallback: plane fit through the units not flagged.
    PlaneFitWithoutFlagged = 4,
    /// Fallback: the last valid estimate held (`valid` = 0): too few usable units.
    Held = 5,
}

impl EstimateMethod {
    /// The name in reports and records.
    pub fn name(self) -> &'static str {
        match self {
            EstimateMethod::NotEstimated => "not-estimated",
            EstimateMethod::ThreePoint => "three-point",
            EstimateMethod::PlaneFit => "plane-fit",
            EstimateMethod::OtherTriple => "other-triple",
            EstimateMethod::PlaneFitWithoutFlagged => "plane-fit-without-flagged",
            EstimateMethod::Held => "held",
        }
    }
}

/// Bits of [`Command::actuators`]: which actuators the command drives. An actuator whose bit
/// is clear keeps its safe value (no thrust, baseline voltage, no hub torque).
pub mod actuators {
    /// `ru_force_n` is meaningful.
    pub const THRUST: u32 = 1;
    /// `voltage_v` is meaningful.
    pub const VOLTAGE: u32 = 2;
    /// `hub_torque_nm` is meaningful.
    pub const HUB_TORQUE: u32 = 4;
}

/// The controller's command, computed from one estimate.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("esail.Command.v5")]
#[repr(C)]
pub struct Command {
    /// Header; `sim_time_s` and `step` are those of the source state.
    pub header: Header,
    /// The plant state the command answers (through the estimate).
    pub source: SourceRef,
    /// `header.seq` of the estimate it was computed from.
    pub estimate_seq: u64,
    /// `header.publish_time_ns` of that estimate, ns.
    pub estimate_publish_time_ns: u64,
    /// The estimate's own `source` (when the estimator received the state, how long it
    /// computed), copied so the plant sees every hop of the loop in one sample.
    pub estimator_source: SourceRef,
    /// Number of main tethers the command was computed for.
    pub n_main: u32,
    /// Bit set of [`actuators`].
    pub actuators: u32,
    /// Force at each remote unit (thruster), N, S axes.
    pub ru_force_n: [Vec3; MAX_MAIN_TETHERS],
    /// Voltage of each main tether, V.
    pub voltage_v: [f64; MAX_MAIN_TETHERS],
    /// Torque on the hub, N·m, S axes.
    pub hub_torque_nm: Vec3,
    /// Time the law spent at an actuator limit in this tick: 1 if any output was saturated.
    pub saturated: u32,
    /// Padding, always 0.
    pub reserved: u32,
}

/// What a [`BenchControl`] message asks for.
///
/// Carried on the wire as a `u32` (an enum read from shared memory written by another
/// process could hold an invalid discriminant); convert with `TryFrom<u32>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ControlKind {
    /// Nothing (a keep-alive).
    Nop = 0,
    /// Start stepping (processes wait for it after connecting).
    Start = 1,
    /// Stop and exit cleanly.
    Stop = 2,
    /// New setpoint: `values` = [sail angle rad, clock angle rad, spin rate rad/s].
    Setpoint = 3,
    /// New solar-wind speed, `values[0]` m/s.
    SolarWind = 4,
    /// Tether `index` voltage stuck at `values[0]` V.
    VoltageStuck = 5,
    /// Thruster of remote unit `index` failed (gives no force).
    ThrusterFailed = 6,
    /// Clear every fault.
    ClearFaults = 8,
    /// A timing fault window on a stream, applied by the stream's receiver
    /// ([`crate::faults`]): `header.sim_time_s` its start, `header.step` its end in simulated
    /// ns (`u64::MAX`: to the end of the run), `header.seq` the scenario seed; `index` =
    /// stream (0 state, 1 estimate, 2 command) | fault << 8 (1 delay, 2 jitter, 3 drop,
    /// 4 drop burst, 5 stale) | distribution << 16 (0 constant, 1 uniform, 2 normal,
    /// 3 exponential, 4 empirical); `values`: delay ms, the distribution's parameters in ms,
    /// the drop probability, or [burst, every].
    StreamFault = 9,
    /// Extra compute time per answer of a process: `index` = process kind (2 estimator,
    /// 3 controller) | distribution << 16, `values` its parameters in µs; header as
    /// [`ControlKind::StreamFault`].
    SlowCompute = 10,
    /// Main tether `index` severed for good: its element `values[0]` (0 at the hub) removed,
    /// its voltage switched off (the NPFEM models only).
    TetherCut = 11,
    /// A sensor fault on one remote unit's position as the estimator reads it, for a window
    /// ([`crate::faults::PositionFault`]): header as [`ControlKind::StreamFault`]; `index` =
    /// unit (0-based) | fault << 8 (1 bias, 2 dropout); `values[0..3]` the bias, m, S axes.
    PositionFault = 12,
}

/// A message from the bench to the processes: start, stop, scenario events, setpoints.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("esail.BenchControl.v5")]
#[repr(C)]
pub struct BenchControl {
    /// Header; `sim_time_s` is when the event takes effect.
    pub header: Header,
    /// What is asked: a [`ControlKind`] as u32.
    pub kind: u32,
    /// Tether, remote unit or stream index the event applies to.
    pub index: u32,
    /// Arguments, see [`ControlKind`].
    pub values: [f64; 4],
}

/// Which process a [`Status`] comes from.
///
/// Carried on the wire as a `u32` (an enum read from shared memory written by another
/// process could hold an invalid discriminant); convert with `TryFrom<u32>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ProcessKind {
    /// esail-plant.
    Plant = 1,
    /// esail-estimator.
    Estimator = 2,
    /// esail-controller.
    Controller = 3,
    /// esail-bench.
    Bench = 4,
}

/// Life-cycle phase of a process.
///
/// Carried on the wire as a `u32` (an enum read from shared memory written by another
/// process could hold an invalid discriminant); convert with `TryFrom<u32>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Phase {
    /// Connected, waiting for Start.
    Ready = 1,
    /// Stepping.
    Running = 2,
    /// Finished normally.
    Finished = 3,
    /// Stopped on an error; see `error_code`.
    Failed = 4,
}

/// Heartbeat and status of one process.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[type_name("esail.Status.v5")]
#[repr(C)]
pub struct Status {
    /// Header; `sim_time_s` is the last simulated time the process handled.
    pub header: Header,
    /// Who sends it: a [`ProcessKind`] as u32.
    pub process: u32,
    /// Life-cycle phase: a [`Phase`] as u32.
    pub phase: u32,
    /// Operating-system process id.
    pub pid: u32,
    /// Non-zero when `phase` is Failed.
    pub error_code: u32,
    /// Samples handled since start.
    pub handled: u64,
    /// Samples lost or dropped since start.
    pub dropped: u64,
    /// Plant counters (zero for other processes).
    pub plant: PlantCounters,
}

/// Payloads are plain old data: all-zero bytes, and any other bytes, are a valid value of each.
macro_rules! impl_zeroed {
    ($($t:ty),*) => {$(
        impl $t {
            /// A value with every byte zero.
            pub fn zeroed() -> Self {
                // SAFETY: the type is repr(C) of f64, u32, u64 and arrays of them (enums
                // travel as u32), for which all-zero bytes are a valid value.
                unsafe { core::mem::zeroed() }
            }

            /// A value from raw bytes, as another process may have written it in shared
            /// memory: the first `size_of::<Self>()` bytes of `bytes`, zero past their end.
            /// Any bit pattern is a value of the type (non-finite floats, out-of-range counts
            /// and enums included), so every reader must check what it reads; the property
            /// tests (tests/tests/fuzz_payloads.rs) build their inputs with this.
            pub fn from_bytes(bytes: &[u8]) -> Box<Self> {
                let mut out = Box::new(Self::zeroed());
                let n = bytes.len().min(core::mem::size_of::<Self>());
                // SAFETY: as for `zeroed`, every bit pattern is a valid value; `n` bytes fit
                // in both the source and the destination, which do not overlap.
                unsafe {
                    core::ptr::copy_nonoverlapping(
                        bytes.as_ptr(),
                        (&mut *out as *mut Self).cast::<u8>(),
                        n,
                    );
                }
                out
            }
        }
    )*};
}
impl_zeroed!(PlantState, Estimate, Command, BenchControl, Status);

impl CommandTiming {
    /// The timeline of `command`, received by the plant at `plant_received_ns`.
    pub fn from_command(command: &Command, plant_received_ns: u64, late: bool) -> Self {
        CommandTiming {
            state_seq: command.source.state_seq,
            command_seq: command.header.seq,
            state_publish_time_ns: command.source.state_publish_time_ns,
            estimator_received_ns: command.estimator_source.received_time_ns,
            estimator_compute_ns: command.estimator_source.compute_ns,
            estimate_publish_time_ns: command.estimate_publish_time_ns,
            controller_received_ns: command.source.received_time_ns,
            controller_compute_ns: command.source.compute_ns,
            command_publish_time_ns: command.header.publish_time_ns,
            plant_received_ns,
            valid: 1,
            late: late as u32,
        }
    }

    /// Control-loop latency: command received at the plant − state published, ns.
    pub fn loop_latency_ns(&self) -> u64 {
        self.plant_received_ns
            .saturating_sub(self.state_publish_time_ns)
    }

    /// The five hops in loop order, ns: plant → estimator, estimator compute (receipt to
    /// publish), estimator → controller, controller compute (receipt to publish),
    /// controller → plant. They add up to [`loop_latency_ns`](Self::loop_latency_ns).
    pub fn hops_ns(&self) -> [u64; 5] {
        [
            self.estimator_received_ns
                .saturating_sub(self.state_publish_time_ns),
            self.estimate_publish_time_ns
                .saturating_sub(self.estimator_received_ns),
            self.controller_received_ns
                .saturating_sub(self.estimate_publish_time_ns),
            self.command_publish_time_ns
                .saturating_sub(self.controller_received_ns),
            self.plant_received_ns
                .saturating_sub(self.command_publish_time_ns),
        ]
    }
}

impl CommandTiming {
    /// Before the first command: every time and sequence number `u64::MAX`, `valid` 0.
    pub const NONE: CommandTiming = CommandTiming {
        state_seq: u64::MAX,
        command_seq: u64::MAX,
        state_publish_time_ns: u64::MAX,
        estimator_received_ns: u64::MAX,
        estimator_compute_ns: u64::MAX,
        estimate_publish_time_ns: u64::MAX,
        controller_received_ns: u64::MAX,
        controller_compute_ns: u64::MAX,
        command_publish_time_ns: u64::MAX,
        plant_received_ns: u64::MAX,
        valid: 0,
        late: 0,
    };
}

/// Names of [`CommandTiming::hops_ns`], in order.
pub const HOP_NAMES: [&str; 5] = [
    "plant->estimator",
    "estimator",
    "estimator->controller",
    "controller",
    "controller->plant",
];

impl BenchControl {
    /// A control message of `kind` with no arguments.
    pub fn new(kind: ControlKind) -> Self {
        BenchControl {
            header: Header::ZERO,
            kind: kind as u32,
            index: 0,
            values: [0.0; 4],
        }
    }

    /// The kind, or the raw value when it is not a known [`ControlKind`].
    pub fn kind(&self) -> Result<ControlKind, UnknownDiscriminant> {
        ControlKind::try_from(self.kind)
    }
}

/// A `u32` on the wire that names no variant of the enum it should hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("{value} is not a valid {enum_name}")]
pub struct UnknownDiscriminant {
    /// The enum expected.
    pub enum_name: &'static str,
    /// The value read.
    pub value: u32,
}

macro_rules! wire_enum {
    ($name:ident { $($variant:ident),* $(,)? }) => {
        impl TryFrom<u32> for $name {
            type Error = UnknownDiscriminant;
            fn try_from(value: u32) -> Result<Self, Self::Error> {
                $(if value == $name::$variant as u32 { return Ok($name::$variant); })*
                Err(UnknownDiscriminant { enum_name: stringify!($name), value })
            }
        }
    };
}
wire_enum!(ControlKind {
    Nop,
    Start,
    Stop,
    Setpoint,
    SolarWind,
    VoltageStuck,
    ThrusterFailed,
    ClearFaults,
    StreamFault,
    SlowCompute,
    TetherCut,
    PositionFault
});
wire_enum!(EstimateMethod {
    NotEstimated,
    ThreePoint,
    PlaneFit,
    OtherTriple,
    PlaneFitWithoutFlagged,
    Held
});
wire_enum!(ProcessKind {
    Plant,
    Estimator,
    Controller,
    Bench
});
wire_enum!(Phase {
    Ready,
    Running,
    Finished,
    Failed
});
