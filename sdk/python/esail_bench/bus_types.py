"""The esail-bench bus payloads, layout v5, as ctypes structures.

GENERATED from the Rust definitions in esail-bus (bus/src) by
    cargo run -p esail-bindgen -- --write
Do not edit: CI fails when this file differs from what the generator writes.
What each field means, and the protocol: docs/contract.md.
"""

# fmt: off
# ruff: noqa

import ctypes
import enum

LAYOUT_VERSION = 5
"""payload layout version; the suffix .vN of every type name"""
MAX_MAIN_TETHERS = 48
"""capacity of every per-tether array (only the first n_main entries are meaningful)"""
MAX_NODES = 2048
"""capacity of the node arrays of PlantState (only the first n_nodes are meaningful)"""
HEARTBEAT_PERIOD_NS = 100000000
"""every process publishes a Status at least this often (wall time), ns"""


class Actuator(enum.IntFlag):
    """Bits of Command.actuators (a clear bit keeps that actuator safe)."""

    THRUST = 1
    VOLTAGE = 2
    HUB_TORQUE = 4


class ControlKind(enum.IntEnum):
    """Carried as uint32 in BenchControl.kind (reject unknown values)."""

    NOP = 0
    START = 1
    STOP = 2
    SETPOINT = 3
    SOLAR_WIND = 4
    VOLTAGE_STUCK = 5
    THRUSTER_FAILED = 6
    CLEAR_FAULTS = 8
    STREAM_FAULT = 9
    SLOW_COMPUTE = 10
    TETHER_CUT = 11
    POSITION_FAULT = 12


class ProcessKind(enum.IntEnum):
    """Carried as uint32 in Status.process (reject unknown values)."""

    PLANT = 1
    ESTIMATOR = 2
    CONTROLLER = 3
    BENCH = 4


class Phase(enum.IntEnum):
    """Carried as uint32 in Status.phase (reject unknown values)."""

    READY = 1
    RUNNING = 2
    FINISHED = 3
    FAILED = 4


class EstimateMethod(enum.IntEnum):
    """Carried as uint32 in Estimate.method (reject unknown values)."""

    NOT_ESTIMATED = 0
    THREE_POINT = 1
    PLANE_FIT = 2
    OTHER_TRIPLE = 3
    PLANE_FIT_WITHOUT_FLAGGED = 4
    HELD = 5


HOP_NAMES = ("plant->estimator", "estimator", "estimator->controller", "controller", "controller->plant",)
"""Names of the five hops of CommandTiming, in loop order."""


SERVICE_PATTERNS = {
    "state": "esail/{prefix}/state",
    "estimate": "esail/{prefix}/estimate",
    "command": "esail/{prefix}/command",
    "control": "esail/{prefix}/control",
    "status": "esail/{prefix}/status",
}
"""Service name of each stream; `{prefix}` is the run prefix (1-64 of A-Za-z0-9_-)."""


def service_name(prefix: str, stream: str) -> str:
    """Full service name of `stream` (state, estimate, ...) in the run `prefix`."""
    return SERVICE_PATTERNS[stream].format(prefix=prefix)


# Service settings: (subscriber buffer, max publishers, max subscribers,
# overwrite in lockstep, overwrite in realtime); history 0 everywhere.
SERVICE_SETTINGS = {
    "state": (8, 1, 2, False, True),
    "estimate": (16, 1, 2, False, True),
    "command": (16, 1, 2, False, True),
    "control": (256, 1, 3, False, False),
    "status": (64, 3, 1, True, True),
}

# Processes that open a run's services (plant, estimator, controller, bench); an
# event service has as many notifiers as its stream has publishers, as many listeners
# as it has subscribers.
RUN_NODES = 4

Vec3 = ctypes.c_double * 3
"""Three components, in the frame and unit the field name says."""


class Header(ctypes.Structure):
    """
    Header carried by every payload; it is what makes per-hop latency measurable.
    `#[repr(C)]`: shared memory layout, read by processes built separately.

    40 bytes, alignment 8.
    """

    _fields_ = [
        # Identifier of the run (chosen by whoever starts it; the bench uses a random u64).
        ("run_id", ctypes.c_uint64),
        # Sequence number of this sample on its stream, from 0.
        ("seq", ctypes.c_uint64),
        # Simulated time of the plant state this sample belongs to, s.
        ("sim_time_s", ctypes.c_double),
        # Plant step index of that state (sim_time_s = step · dt).
        ("step", ctypes.c_uint64),
        # CLOCK_MONOTONIC time at which the sample was published, ns.
        ("publish_time_ns", ctypes.c_uint64),
    ]
    SIZE = 40
    ALIGNMENT = 8


class SourceRef(ctypes.Structure):
    """
    Which plant state a derived sample (estimate, command) was computed from.

    32 bytes, alignment 8.
    """

    _fields_ = [
        # `header.seq` of the plant state.
        ("state_seq", ctypes.c_uint64),
        # `header.publish_time_ns` of the plant state, ns.
        ("state_publish_time_ns", ctypes.c_uint64),
        # CLOCK_MONOTONIC time the upstream sample (state for an estimate, estimate for a
        # command) was received by the publisher of this sample, ns.
        ("received_time_ns", ctypes.c_uint64),
        # Time spent computing this sample after it was received, ns.
        ("compute_ns", ctypes.c_uint64),
    ]
    SIZE = 32
    ALIGNMENT = 8


class CommandTiming(ctypes.Structure):
    """
    The full timeline of one control loop, from the state a command answers to the command's
    arrival at the plant. Times are CLOCK_MONOTONIC, ns; the plant fills it from the
    `Command` it received (`CommandTiming::from_command`).

    88 bytes, alignment 8.
    """

    _fields_ = [
        # `header.seq` of the state the command answers.
        ("state_seq", ctypes.c_uint64),
        # `header.seq` of the command.
        ("command_seq", ctypes.c_uint64),
        # When the plant published that state, ns.
        ("state_publish_time_ns", ctypes.c_uint64),
        # When the estimator received it, ns.
        ("estimator_received_ns", ctypes.c_uint64),
        # Time the estimator spent computing, ns.
        ("estimator_compute_ns", ctypes.c_uint64),
        # When the estimator published its estimate, ns.
        ("estimate_publish_time_ns", ctypes.c_uint64),
        # When the controller received the estimate, ns.
        ("controller_received_ns", ctypes.c_uint64),
        # Time the controller spent computing, ns.
        ("controller_compute_ns", ctypes.c_uint64),
        # When the controller published the command, ns.
        ("command_publish_time_ns", ctypes.c_uint64),
        # When the plant received the command, ns.
        ("plant_received_ns", ctypes.c_uint64),
        # 1 once a command has been received (the other fields are meaningful).
        ("valid", ctypes.c_uint32),
        # 1 when the command arrived after the control tick at which it was due (realtime).
        ("late", ctypes.c_uint32),
    ]
    SIZE = 88
    ALIGNMENT = 8


class PlantCounters(ctypes.Structure):
    """
    Counters the plant keeps since the start of the run.

    64 bytes, alignment 8.
    """

    _fields_ = [
        # Integration steps taken.
        ("steps", ctypes.c_uint64),
        # Commands received.
        ("commands_received", ctypes.c_uint64),
        # Commands rejected as a whole (non-finite values, wrong run id, wrong tether
        # count).
        ("commands_rejected", ctypes.c_uint64),
        # Command values clamped to an actuator limit.
        ("values_clamped", ctypes.c_uint64),
        # Control ticks at which the command due had not arrived (realtime mode).
        ("deadline_misses", ctypes.c_uint64),
        # Commands that arrived after the tick at which they were due.
        ("late_commands", ctypes.c_uint64),
        # Times the watchdog switched to the safe command.
        ("watchdog_trips", ctypes.c_uint64),
        # Realtime ticks that started later than their deadline by more than one period.
        ("overruns", ctypes.c_uint64),
    ]
    SIZE = 64
    ALIGNMENT = 8


class PlantState(ctypes.Structure):
    """
    The plant's state at a control tick: what the estimator reads (remote units), what the
    recorder keeps (all nodes) and the plant's own diagnostics and counters. `#[repr(C)]`
    with fixed arrays: ~100 KiB written in place in shared memory; only the first `n_main` /
    `n_nodes` entries are meaningful.

    iceoryx2 type name "esail.PlantState.v5", service "esail/{prefix}/state"; 104880 bytes, alignment 8.
    """

    _fields_ = [
        # Header; `seq` counts published states.
        ("header", Header),
        # Number of main tethers (= remote units) in use.
        ("n_main", ctypes.c_uint32),
        # Number of nodes in use in `node_pos_rel_hub_m` / `node_vel_rel_hub_m_s`.
        ("n_nodes", ctypes.c_uint32),
        # Plant integration step, s.
        ("dt_s", ctypes.c_double),
        # Hub centre position, heliocentric, m.
        ("hub_pos_helio_m", Vec3),
        # Hub centre velocity, heliocentric, m/s.
        ("hub_vel_helio_m_s", Vec3),
        # Remote unit i position relative to the hub, m (S axes).
        ("ru_pos_rel_hub_m", (Vec3 * MAX_MAIN_TETHERS)),
        # Remote unit i velocity relative to the hub, m/s (S axes).
        ("ru_vel_rel_hub_m_s", (Vec3 * MAX_MAIN_TETHERS)),
        # Every node's position relative to the hub, m (node 0 is the hub itself).
        ("node_pos_rel_hub_m", (Vec3 * MAX_NODES)),
        # Every node's velocity relative to the hub, m/s.
        ("node_vel_rel_hub_m_s", (Vec3 * MAX_NODES)),
        # Tension in the root element of each main tether, N.
        ("tension_main_root_n", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Tension in each auxiliary tether (its most loaded element), N; 0 without auxiliary
        # tethers.
        ("tension_aux_n", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Voltage applied to each main tether in the step that produced this state, V.
        ("voltage_applied_v", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Force applied at each remote unit in that step, N (S axes).
        ("ru_force_applied_n", (Vec3 * MAX_MAIN_TETHERS)),
        # Hub torque applied in that step, N·m (S axes; ignored by the lumped-mass hub).
        ("hub_torque_applied_nm", Vec3),
        # 1 when the plant has a rigid hub with attitude (`model = "rigid-hub"`, physics.md
        # §4) and the `hub_*`, `nutation_rad` and `libration_rad` fields are meaningful; 0
        # for the lumped-mass hub and the reduced model (the fields are then 0).
        ("rigid_hub", ctypes.c_uint32),
        # Padding, always 0.
        ("reserved_hub", ctypes.c_uint32),
        # Hub axis (unit, the cylinder's symmetry axis), S axes.
        ("hub_axis", Vec3),
        # Hub angular velocity in the hub's own frame (z along the hub axis), rad/s: what a
        # gyro on the hub reads. Its z component is the hub's spin rate.
        ("hub_angular_velocity_hub_rad_s", Vec3),
        # Nutation: angle between the hub axis and the true spin axis `spin_axis_true`, rad.
        ("nutation_rad", ctypes.c_double),
        # In-plane libration of each main tether, rad: the signed angle about the hub axis
        # from the hub-fixed radial direction of its attachment point to the chord
        # attachment point → remote unit (positive with the spin).
        ("libration_rad", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Centre of mass of the whole sail relative to the hub centre, m (S axes).
        ("centre_of_mass_m", Vec3),
        # Centre of thrust (study 3.81) relative to the hub centre, m: the propulsive nodal
        # forces' centroid weighted by their magnitudes (the centre of mass without thrust).
        ("centre_of_thrust_m", Vec3),
        # Propulsive disturbance torque (3.83), (centre of thrust − centre of mass) ×
        # thrust, N·m.
        ("disturbance_torque_nm", Vec3),
        # Tether-tension torque on the hub about its centre (3.84), N·m.
        ("tether_torque_nm", Vec3),
        # Gravity-gradient torque on the hub (3.67), N·m.
        ("gravity_gradient_torque_nm", Vec3),
        # Total propulsive (solar-wind) force on the sail, N.
        ("thrust_n", Vec3),
        # Solar-wind speed at this time, m/s.
        ("solar_wind_speed_m_s", ctypes.c_double),
        # True spin axis (unit vector along the sail's internal angular momentum), S axes.
        ("spin_axis_true", Vec3),
        # Internal energy (kinetic about the centre of mass + strain), J.
        ("energy_internal_j", ctypes.c_double),
        # Internal angular momentum about the centre of mass, N·m·s (S axes).
        ("angular_momentum_internal_nms", Vec3),
        # Number of slack (zero-tension) elements.
        ("slack_elements", ctypes.c_uint32),
        # 1 while the watchdog has replaced the controller's command by the safe command.
        ("watchdog_active", ctypes.c_uint32),
        # Plant counters since the start of the run.
        ("counters", PlantCounters),
        # CLOCK_MONOTONIC deadline of this control tick, ns (realtime; 0 in lockstep).
        ("tick_scheduled_time_ns", ctypes.c_uint64),
        # When the plant woke for this tick (lockstep: when it started it), ns. Tick
        # lateness = wake − scheduled.
        ("tick_wake_time_ns", ctypes.c_uint64),
        # `source.state_seq` of the command applied in the steps that follow this state;
        # `u64::MAX` while the safe input is applied. Command age = `header.seq` − this.
        ("active_command_state_seq", ctypes.c_uint64),
        # Timeline of the most recent command the plant received before publishing this
        # state (`CommandTiming::NONE` before the first one): what the latency measurement
        # reads.
        ("last_command", CommandTiming),
        # 1 when the plant reels its main tethers out of the rigid hub (a sail with a
        # `[deployment]` profile, docs/deployment.md) and the `deploy_*` fields are
        # meaningful; 0 otherwise (they are then 0). The hub's own spin rate is
        # `hub_angular_velocity_hub_rad_s[2]`.
        ("deploying", ctypes.c_uint32),
        # Padding, always 0.
        ("reserved_deploy", ctypes.c_uint32),
        # Deployed (unstretched) length of each main tether, exit point to remote unit, m.
        ("deploy_main_length_m", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Unstretched length of each auxiliary tether (tether i joins units i and i+1), m; 0
        # without auxiliary tethers.
        ("deploy_aux_length_m", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Reel-out speed of the last step, m/s.
        ("deploy_reel_speed_m_s", ctypes.c_double),
        # Spin rate of the sail: the remote units' mean angular rate about the total angular
        # momentum, relative to the hub centre, rad/s.
        ("deploy_sail_spin_rate_rad_s", ctypes.c_double),
        # Wrap angle: the hub's rotation against its tethers' roots (the mean over the main
        # tethers of the in-plane angle from each exit point's radial direction to its root
        # element), unwrapped, rad, positive when the hub leads (docs/deployment.md).
        ("deploy_wrap_angle_rad", ctypes.c_double),
        # Root-element splits since the start of the run.
        ("deploy_splits", ctypes.c_uint64),
        # Deployed (active) elements of each main tether, the root element included.
        ("deploy_main_elements", (ctypes.c_uint32 * MAX_MAIN_TETHERS)),
    ]
    SIZE = 104880
    ALIGNMENT = 8
    TYPE_NAME = "esail.PlantState.v5"
    STREAM = "state"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.PlantState.v5"


class Estimate(ctypes.Structure):
    """
    The geometric spin-vector estimate computed from one plant state.

    iceoryx2 type name "esail.Estimate.v5", service "esail/{prefix}/estimate"; 2632 bytes, alignment 8.
    """

    _fields_ = [
        # Header; `sim_time_s` and `step` are those of the source state.
        ("header", Header),
        # The state this estimate was computed from.
        ("source", SourceRef),
        # Number of main tethers.
        ("n_main", ctypes.c_uint32),
        # 1 when the estimate is valid (enough non-degenerate remote units).
        ("valid", ctypes.c_uint32),
        # Estimated spin axis n, unit vector, S axes.
        ("spin_axis", Vec3),
        # Estimated spin axis in the orbital frame O.
        ("spin_axis_orbital", Vec3),
        # Spin rate about n, rad/s.
        ("spin_rate_rad_s", ctypes.c_double),
        # Sail angle α, rad, in [0, π].
        ("sail_angle_rad", ctypes.c_double),
        # Clock angle δ, rad, in (−π, π].
        ("clock_angle_rad", ctypes.c_double),
        # Euler angles (φ, θ, ψ) of the spin-plane frame in the orbital frame, 1-2-3, rad.
        ("euler_rad", Vec3),
        # Their rates, rad/s (finite differences between successive estimates; 0 on the
        # first).
        ("euler_rate_rad_s", Vec3),
        # Coning angle of each main tether, rad (positive towards +n).
        ("coning_rad", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Angle between main tether i and i+1 in the spin plane, rad.
        ("adjacent_angle_rad", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Distance of each remote unit to the fitted plane, m.
        ("coplanarity_m", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Remote unit positions relative to the hub as the estimator saw them (with noise if
        # configured), m, S axes. Controllers use them for the lever arms.
        ("ru_pos_rel_hub_m", (Vec3 * MAX_MAIN_TETHERS)),
        # Hub position, heliocentric, m (for the orbital frame).
        ("hub_pos_helio_m", Vec3),
        # Hub velocity, heliocentric, m/s.
        ("hub_vel_helio_m_s", Vec3),
        # 1 when the plant has a rigid hub and the hub fields below are meaningful (the
        # hub's gyro and attitude, passed through from `PlantState`); 0 otherwise (fields
        # 0).
        ("hub_rate_valid", ctypes.c_uint32),
        # Padding, always 0.
        ("reserved_hub", ctypes.c_uint32),
        # Hub axis (unit), S axes.
        ("hub_axis", Vec3),
        # Hub angular velocity in the hub frame (z along the hub axis), rad/s.
        ("hub_angular_velocity_hub_rad_s", Vec3),
        # Nutation: angle between the hub axis and the estimated spin axis `spin_axis`, rad
        # (0 when `valid` or `hub_rate_valid` is 0).
        ("nutation_rad", ctypes.c_double),
        # Remote units the estimator flagged in this estimate and left out of it: bit i for
        # unit i + 1 (no reading, or a reading inconsistent with the others' geometry).
        ("flagged_units", ctypes.c_uint64),
        # How the spin axis of this estimate was found: an `EstimateMethod` as u32.
        ("method", ctypes.c_uint32),
        # Padding, always 0.
        ("reserved_method", ctypes.c_uint32),
    ]
    SIZE = 2632
    ALIGNMENT = 8
    TYPE_NAME = "esail.Estimate.v5"
    STREAM = "estimate"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.Estimate.v5"


class Command(ctypes.Structure):
    """
    The controller's command, computed from one estimate.

    iceoryx2 type name "esail.Command.v5", service "esail/{prefix}/command"; 1696 bytes, alignment 8.
    """

    _fields_ = [
        # Header; `sim_time_s` and `step` are those of the source state.
        ("header", Header),
        # The plant state the command answers (through the estimate).
        ("source", SourceRef),
        # `header.seq` of the estimate it was computed from.
        ("estimate_seq", ctypes.c_uint64),
        # `header.publish_time_ns` of that estimate, ns.
        ("estimate_publish_time_ns", ctypes.c_uint64),
        # The estimate's own `source` (when the estimator received the state, how long it
        # computed), copied so the plant sees every hop of the loop in one sample.
        ("estimator_source", SourceRef),
        # Number of main tethers the command was computed for.
        ("n_main", ctypes.c_uint32),
        # Bit set of `actuators`.
        ("actuators", ctypes.c_uint32),
        # Force at each remote unit (thruster), N, S axes.
        ("ru_force_n", (Vec3 * MAX_MAIN_TETHERS)),
        # Voltage of each main tether, V.
        ("voltage_v", (ctypes.c_double * MAX_MAIN_TETHERS)),
        # Torque on the hub, N·m, S axes.
        ("hub_torque_nm", Vec3),
        # Time the law spent at an actuator limit in this tick: 1 if any output was
        # saturated.
        ("saturated", ctypes.c_uint32),
        # Padding, always 0.
        ("reserved", ctypes.c_uint32),
    ]
    SIZE = 1696
    ALIGNMENT = 8
    TYPE_NAME = "esail.Command.v5"
    STREAM = "command"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.Command.v5"


class BenchControl(ctypes.Structure):
    """
    A message from the bench to the processes: start, stop, scenario events, setpoints.

    iceoryx2 type name "esail.BenchControl.v5", service "esail/{prefix}/control"; 80 bytes, alignment 8.
    """

    _fields_ = [
        # Header; `sim_time_s` is when the event takes effect.
        ("header", Header),
        # What is asked: a `ControlKind` as u32.
        ("kind", ctypes.c_uint32),
        # Tether, remote unit or stream index the event applies to.
        ("index", ctypes.c_uint32),
        # Arguments, see `ControlKind`.
        ("values", (ctypes.c_double * 4)),
    ]
    SIZE = 80
    ALIGNMENT = 8
    TYPE_NAME = "esail.BenchControl.v5"
    STREAM = "control"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.BenchControl.v5"


class Status(ctypes.Structure):
    """
    Heartbeat and status of one process.

    iceoryx2 type name "esail.Status.v5", service "esail/{prefix}/status"; 136 bytes, alignment 8.
    """

    _fields_ = [
        # Header; `sim_time_s` is the last simulated time the process handled.
        ("header", Header),
        # Who sends it: a `ProcessKind` as u32.
        ("process", ctypes.c_uint32),
        # Life-cycle phase: a `Phase` as u32.
        ("phase", ctypes.c_uint32),
        # Operating-system process id.
        ("pid", ctypes.c_uint32),
        # Non-zero when `phase` is Failed.
        ("error_code", ctypes.c_uint32),
        # Samples handled since start.
        ("handled", ctypes.c_uint64),
        # Samples lost or dropped since start.
        ("dropped", ctypes.c_uint64),
        # Plant counters (zero for other processes).
        ("plant", PlantCounters),
    ]
    SIZE = 136
    ALIGNMENT = 8
    TYPE_NAME = "esail.Status.v5"
    STREAM = "status"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.Status.v5"


PAYLOADS = (PlantState, Estimate, Command, BenchControl, Status,)
"""The five stream payloads."""
