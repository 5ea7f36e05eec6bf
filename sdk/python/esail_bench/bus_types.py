"""The esail-bench bus payloads, layout v3, as ctypes structures.

GENERATED from the Rust definitions in esail-bus (bus/src) by
    cargo run -p esail-bindgen -- --write
Do not edit: CI fails when this file differs from what the generator writes.
What each field means, and the protocol: docs/contract.md.
"""

# fmt: off
# ruff: noqa

import ctypes
import enum

LAYOUT_VERSION = 3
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
    INJECT_DELAY = 7
    CLEAR_FAULTS = 8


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
    "state": (8, 1, 8, False, True),
    "estimate": (16, 1, 8, False, True),
    "command": (16, 1, 8, False, True),
    "control": (256, 2, 8, False, False),
    "status": (64, 8, 8, True, True),
}

Vec3 = ctypes.c_double * 3
"""Three components, in the frame and unit the field name says."""


class Header(ctypes.Structure):
    """Header: 40 bytes, alignment 8."""

    _fields_ = [
        ("run_id", ctypes.c_uint64),
        ("seq", ctypes.c_uint64),
        ("sim_time_s", ctypes.c_double),
        ("step", ctypes.c_uint64),
        ("publish_time_ns", ctypes.c_uint64),
    ]
    SIZE = 40
    ALIGNMENT = 8


class SourceRef(ctypes.Structure):
    """SourceRef: 32 bytes, alignment 8."""

    _fields_ = [
        ("state_seq", ctypes.c_uint64),
        ("state_publish_time_ns", ctypes.c_uint64),
        ("received_time_ns", ctypes.c_uint64),
        ("compute_ns", ctypes.c_uint64),
    ]
    SIZE = 32
    ALIGNMENT = 8


class CommandTiming(ctypes.Structure):
    """CommandTiming: 88 bytes, alignment 8."""

    _fields_ = [
        ("state_seq", ctypes.c_uint64),
        ("command_seq", ctypes.c_uint64),
        ("state_publish_time_ns", ctypes.c_uint64),
        ("estimator_received_ns", ctypes.c_uint64),
        ("estimator_compute_ns", ctypes.c_uint64),
        ("estimate_publish_time_ns", ctypes.c_uint64),
        ("controller_received_ns", ctypes.c_uint64),
        ("controller_compute_ns", ctypes.c_uint64),
        ("command_publish_time_ns", ctypes.c_uint64),
        ("plant_received_ns", ctypes.c_uint64),
        ("valid", ctypes.c_uint32),
        ("late", ctypes.c_uint32),
    ]
    SIZE = 88
    ALIGNMENT = 8


class PlantCounters(ctypes.Structure):
    """PlantCounters: 64 bytes, alignment 8."""

    _fields_ = [
        ("steps", ctypes.c_uint64),
        ("commands_received", ctypes.c_uint64),
        ("commands_rejected", ctypes.c_uint64),
        ("values_clamped", ctypes.c_uint64),
        ("deadline_misses", ctypes.c_uint64),
        ("late_commands", ctypes.c_uint64),
        ("watchdog_trips", ctypes.c_uint64),
        ("overruns", ctypes.c_uint64),
    ]
    SIZE = 64
    ALIGNMENT = 8


class PlantState(ctypes.Structure):
    """PlantState: iceoryx2 type name "esail.PlantState.v3", service "esail/{prefix}/state"; 103880 bytes, alignment 8."""

    _fields_ = [
        ("header", Header),
        ("n_main", ctypes.c_uint32),
        ("n_nodes", ctypes.c_uint32),
        ("dt_s", ctypes.c_double),
        ("hub_pos_helio_m", Vec3),
        ("hub_vel_helio_m_s", Vec3),
        ("ru_pos_rel_hub_m", (Vec3 * MAX_MAIN_TETHERS)),
        ("ru_vel_rel_hub_m_s", (Vec3 * MAX_MAIN_TETHERS)),
        ("node_pos_rel_hub_m", (Vec3 * MAX_NODES)),
        ("node_vel_rel_hub_m_s", (Vec3 * MAX_NODES)),
        ("tension_main_root_n", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("tension_aux_n", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("voltage_applied_v", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("ru_force_applied_n", (Vec3 * MAX_MAIN_TETHERS)),
        ("hub_torque_applied_nm", Vec3),
        ("rigid_hub", ctypes.c_uint32),
        ("reserved_hub", ctypes.c_uint32),
        ("hub_axis", Vec3),
        ("hub_angular_velocity_hub_rad_s", Vec3),
        ("nutation_rad", ctypes.c_double),
        ("libration_rad", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("centre_of_mass_m", Vec3),
        ("centre_of_thrust_m", Vec3),
        ("disturbance_torque_nm", Vec3),
        ("tether_torque_nm", Vec3),
        ("gravity_gradient_torque_nm", Vec3),
        ("thrust_n", Vec3),
        ("solar_wind_speed_m_s", ctypes.c_double),
        ("spin_axis_true", Vec3),
        ("energy_internal_j", ctypes.c_double),
        ("angular_momentum_internal_nms", Vec3),
        ("slack_elements", ctypes.c_uint32),
        ("watchdog_active", ctypes.c_uint32),
        ("counters", PlantCounters),
        ("tick_scheduled_time_ns", ctypes.c_uint64),
        ("tick_wake_time_ns", ctypes.c_uint64),
        ("active_command_state_seq", ctypes.c_uint64),
        ("last_command", CommandTiming),
    ]
    SIZE = 103880
    ALIGNMENT = 8
    TYPE_NAME = "esail.PlantState.v3"
    STREAM = "state"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.PlantState.v3"


class Estimate(ctypes.Structure):
    """Estimate: iceoryx2 type name "esail.Estimate.v3", service "esail/{prefix}/estimate"; 2616 bytes, alignment 8."""

    _fields_ = [
        ("header", Header),
        ("source", SourceRef),
        ("n_main", ctypes.c_uint32),
        ("valid", ctypes.c_uint32),
        ("spin_axis", Vec3),
        ("spin_axis_orbital", Vec3),
        ("spin_rate_rad_s", ctypes.c_double),
        ("sail_angle_rad", ctypes.c_double),
        ("clock_angle_rad", ctypes.c_double),
        ("euler_rad", Vec3),
        ("euler_rate_rad_s", Vec3),
        ("coning_rad", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("adjacent_angle_rad", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("coplanarity_m", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("ru_pos_rel_hub_m", (Vec3 * MAX_MAIN_TETHERS)),
        ("hub_pos_helio_m", Vec3),
        ("hub_vel_helio_m_s", Vec3),
        ("hub_rate_valid", ctypes.c_uint32),
        ("reserved_hub", ctypes.c_uint32),
        ("hub_axis", Vec3),
        ("hub_angular_velocity_hub_rad_s", Vec3),
        ("nutation_rad", ctypes.c_double),
    ]
    SIZE = 2616
    ALIGNMENT = 8
    TYPE_NAME = "esail.Estimate.v3"
    STREAM = "estimate"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.Estimate.v3"


class Command(ctypes.Structure):
    """Command: iceoryx2 type name "esail.Command.v3", service "esail/{prefix}/command"; 1696 bytes, alignment 8."""

    _fields_ = [
        ("header", Header),
        ("source", SourceRef),
        ("estimate_seq", ctypes.c_uint64),
        ("estimate_publish_time_ns", ctypes.c_uint64),
        ("estimator_source", SourceRef),
        ("n_main", ctypes.c_uint32),
        ("actuators", ctypes.c_uint32),
        ("ru_force_n", (Vec3 * MAX_MAIN_TETHERS)),
        ("voltage_v", (ctypes.c_double * MAX_MAIN_TETHERS)),
        ("hub_torque_nm", Vec3),
        ("saturated", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
    ]
    SIZE = 1696
    ALIGNMENT = 8
    TYPE_NAME = "esail.Command.v3"
    STREAM = "command"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.Command.v3"


class BenchControl(ctypes.Structure):
    """BenchControl: iceoryx2 type name "esail.BenchControl.v3", service "esail/{prefix}/control"; 80 bytes, alignment 8."""

    _fields_ = [
        ("header", Header),
        ("kind", ctypes.c_uint32),
        ("index", ctypes.c_uint32),
        ("values", (ctypes.c_double * 4)),
    ]
    SIZE = 80
    ALIGNMENT = 8
    TYPE_NAME = "esail.BenchControl.v3"
    STREAM = "control"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.BenchControl.v3"


class Status(ctypes.Structure):
    """Status: iceoryx2 type name "esail.Status.v3", service "esail/{prefix}/status"; 136 bytes, alignment 8."""

    _fields_ = [
        ("header", Header),
        ("process", ctypes.c_uint32),
        ("phase", ctypes.c_uint32),
        ("pid", ctypes.c_uint32),
        ("error_code", ctypes.c_uint32),
        ("handled", ctypes.c_uint64),
        ("dropped", ctypes.c_uint64),
        ("plant", PlantCounters),
    ]
    SIZE = 136
    ALIGNMENT = 8
    TYPE_NAME = "esail.Status.v3"
    STREAM = "status"

    @staticmethod
    def type_name() -> str:
        """The iceoryx2 type name (what the iceoryx2 Python binding matches)."""
        return "esail.Status.v3"


PAYLOADS = (PlantState, Estimate, Command, BenchControl, Status,)
"""The five stream payloads."""
