/* esail_bus.h: the esail-bench bus payloads, layout v5.
 *
 * GENERATED from the Rust definitions in esail-bus (bus/src) by
 *     cargo run -p esail-bindgen -- --write
 * Do not edit: CI fails when this file differs from what the generator writes.
 * What each field means, and the protocol: docs/contract.md.
 *
 * Every payload is written in place in iceoryx2 shared memory; the user header is
 * Rust's () (type name "()", size 0, alignment 1). Vectors are esail_Vec3 =
 * double[3], SI units as each field's name says. C11 (also valid C++11). */
#ifndef ESAIL_BUS_H
#define ESAIL_BUS_H

#include <stdint.h>

#ifdef __cplusplus
#define ESAIL_STATIC_ASSERT(c, m) static_assert(c, m)
#define ESAIL_ALIGNOF(t) alignof(t)
#else
#define ESAIL_STATIC_ASSERT(c, m) _Static_assert(c, m)
#define ESAIL_ALIGNOF(t) _Alignof(t)
#endif

/* Constants. */
#define ESAIL_LAYOUT_VERSION 5u /* payload layout version; the suffix .vN of every type name */
#define ESAIL_MAX_MAIN_TETHERS 48u /* capacity of every per-tether array (only the first n_main entries are meaningful) */
#define ESAIL_MAX_NODES 2048u /* capacity of the node arrays of PlantState (only the first n_nodes are meaningful) */
#define ESAIL_HEARTBEAT_PERIOD_NS 100000000ull /* every process publishes a Status at least this often (wall time), ns */

/* Bits of esail_Command.actuators (a clear bit keeps that actuator safe). */
#define ESAIL_ACTUATOR_THRUST 1u
#define ESAIL_ACTUATOR_VOLTAGE 2u
#define ESAIL_ACTUATOR_HUB_TORQUE 4u

/* ControlKind: carried as uint32_t in BenchControl.kind (reject unknown values). */
#define ESAIL_CONTROL_KIND_NOP 0u
#define ESAIL_CONTROL_KIND_START 1u
#define ESAIL_CONTROL_KIND_STOP 2u
#define ESAIL_CONTROL_KIND_SETPOINT 3u
#define ESAIL_CONTROL_KIND_SOLAR_WIND 4u
#define ESAIL_CONTROL_KIND_VOLTAGE_STUCK 5u
#define ESAIL_CONTROL_KIND_THRUSTER_FAILED 6u
#define ESAIL_CONTROL_KIND_CLEAR_FAULTS 8u
#define ESAIL_CONTROL_KIND_STREAM_FAULT 9u
#define ESAIL_CONTROL_KIND_SLOW_COMPUTE 10u
#define ESAIL_CONTROL_KIND_TETHER_CUT 11u
#define ESAIL_CONTROL_KIND_POSITION_FAULT 12u

/* ProcessKind: carried as uint32_t in Status.process (reject unknown values). */
#define ESAIL_PROCESS_KIND_PLANT 1u
#define ESAIL_PROCESS_KIND_ESTIMATOR 2u
#define ESAIL_PROCESS_KIND_CONTROLLER 3u
#define ESAIL_PROCESS_KIND_BENCH 4u

/* Phase: carried as uint32_t in Status.phase (reject unknown values). */
#define ESAIL_PHASE_READY 1u
#define ESAIL_PHASE_RUNNING 2u
#define ESAIL_PHASE_FINISHED 3u
#define ESAIL_PHASE_FAILED 4u

/* EstimateMethod: carried as uint32_t in Estimate.method (reject unknown values). */
#define ESAIL_ESTIMATE_METHOD_NOT_ESTIMATED 0u
#define ESAIL_ESTIMATE_METHOD_THREE_POINT 1u
#define ESAIL_ESTIMATE_METHOD_PLANE_FIT 2u
#define ESAIL_ESTIMATE_METHOD_OTHER_TRIPLE 3u
#define ESAIL_ESTIMATE_METHOD_PLANE_FIT_WITHOUT_FLAGGED 4u
#define ESAIL_ESTIMATE_METHOD_HELD 5u

/* Names of the five hops of esail_CommandTiming, in loop order:
   static const char *const hops[ESAIL_HOP_COUNT] = ESAIL_HOP_NAMES_INIT; */
#define ESAIL_HOP_COUNT 5
#define ESAIL_HOP_NAMES_INIT { "plant->estimator", "estimator", "estimator->controller", "controller", "controller->plant" }

/* Services: "esail/<prefix>/<stream>", prefix 1-64 of [A-Za-z0-9_-]; each has a
   publish-subscribe service and an event service of the same name. */
#define ESAIL_PLANT_STATE_STREAM "state"
#define ESAIL_PLANT_STATE_SERVICE_FORMAT "esail/%s/state" /* printf with the prefix */
#define ESAIL_PLANT_STATE_TYPE_NAME "esail.PlantState.v5"
#define ESAIL_PLANT_STATE_SUBSCRIBER_BUFFER 8u
#define ESAIL_PLANT_STATE_MAX_PUBLISHERS 1u
#define ESAIL_PLANT_STATE_MAX_SUBSCRIBERS 2u
#define ESAIL_PLANT_STATE_OVERWRITE_LOCKSTEP 0u
#define ESAIL_PLANT_STATE_OVERWRITE_REALTIME 1u
#define ESAIL_ESTIMATE_STREAM "estimate"
#define ESAIL_ESTIMATE_SERVICE_FORMAT "esail/%s/estimate" /* printf with the prefix */
#define ESAIL_ESTIMATE_TYPE_NAME "esail.Estimate.v5"
#define ESAIL_ESTIMATE_SUBSCRIBER_BUFFER 16u
#define ESAIL_ESTIMATE_MAX_PUBLISHERS 1u
#define ESAIL_ESTIMATE_MAX_SUBSCRIBERS 2u
#define ESAIL_ESTIMATE_OVERWRITE_LOCKSTEP 0u
#define ESAIL_ESTIMATE_OVERWRITE_REALTIME 1u
#define ESAIL_COMMAND_STREAM "command"
#define ESAIL_COMMAND_SERVICE_FORMAT "esail/%s/command" /* printf with the prefix */
#define ESAIL_COMMAND_TYPE_NAME "esail.Command.v5"
#define ESAIL_COMMAND_SUBSCRIBER_BUFFER 16u
#define ESAIL_COMMAND_MAX_PUBLISHERS 1u
#define ESAIL_COMMAND_MAX_SUBSCRIBERS 2u
#define ESAIL_COMMAND_OVERWRITE_LOCKSTEP 0u
#define ESAIL_COMMAND_OVERWRITE_REALTIME 1u
#define ESAIL_BENCH_CONTROL_STREAM "control"
#define ESAIL_BENCH_CONTROL_SERVICE_FORMAT "esail/%s/control" /* printf with the prefix */
#define ESAIL_BENCH_CONTROL_TYPE_NAME "esail.BenchControl.v5"
#define ESAIL_BENCH_CONTROL_SUBSCRIBER_BUFFER 256u
#define ESAIL_BENCH_CONTROL_MAX_PUBLISHERS 1u
#define ESAIL_BENCH_CONTROL_MAX_SUBSCRIBERS 3u
#define ESAIL_BENCH_CONTROL_OVERWRITE_LOCKSTEP 0u
#define ESAIL_BENCH_CONTROL_OVERWRITE_REALTIME 0u
#define ESAIL_STATUS_STREAM "status"
#define ESAIL_STATUS_SERVICE_FORMAT "esail/%s/status" /* printf with the prefix */
#define ESAIL_STATUS_TYPE_NAME "esail.Status.v5"
#define ESAIL_STATUS_SUBSCRIBER_BUFFER 64u
#define ESAIL_STATUS_MAX_PUBLISHERS 3u
#define ESAIL_STATUS_MAX_SUBSCRIBERS 1u
#define ESAIL_STATUS_OVERWRITE_LOCKSTEP 1u
#define ESAIL_STATUS_OVERWRITE_REALTIME 1u

/* Types. */
typedef double esail_Vec3[3];

/* Header carried by every payload; it is what makes per-hop latency measurable. `#[repr(C)]`:
   shared memory layout, read by processes built separately. */
/* Header: 40 bytes, alignment 8. */
typedef struct esail_Header {
    /* Identifier of the run (chosen by whoever starts it; the bench uses a random u64). */
    uint64_t run_id; /* offset 0 */
    /* Sequence number of this sample on its stream, from 0. */
    uint64_t seq; /* offset 8 */
    /* Simulated time of the plant state this sample belongs to, s. */
    double sim_time_s; /* offset 16 */
    /* Plant step index of that state (sim_time_s = step · dt). */
    uint64_t step; /* offset 24 */
    /* CLOCK_MONOTONIC time at which the sample was published, ns. */
    uint64_t publish_time_ns; /* offset 32 */
} esail_Header;
ESAIL_STATIC_ASSERT(sizeof(esail_Header) == 40, "esail_Header: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Header) == 8, "esail_Header: alignment differs from the Rust type");

/* Which plant state a derived sample (estimate, command) was computed from. */
/* SourceRef: 32 bytes, alignment 8. */
typedef struct esail_SourceRef {
    /* `header.seq` of the plant state. */
    uint64_t state_seq; /* offset 0 */
    /* `header.publish_time_ns` of the plant state, ns. */
    uint64_t state_publish_time_ns; /* offset 8 */
    /* CLOCK_MONOTONIC time the upstream sample (state for an estimate, estimate for a command)
       was received by the publisher of this sample, ns. */
    uint64_t received_time_ns; /* offset 16 */
    /* Time spent computing this sample after it was received, ns. */
    uint64_t compute_ns; /* offset 24 */
} esail_SourceRef;
ESAIL_STATIC_ASSERT(sizeof(esail_SourceRef) == 32, "esail_SourceRef: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_SourceRef) == 8, "esail_SourceRef: alignment differs from the Rust type");

/* The full timeline of one control loop, from the state a command answers to the command's
   arrival at the plant. Times are CLOCK_MONOTONIC, ns; the plant fills it from the `Command` it
   received (`CommandTiming::from_command`). */
/* CommandTiming: 88 bytes, alignment 8. */
typedef struct esail_CommandTiming {
    /* `header.seq` of the state the command answers. */
    uint64_t state_seq; /* offset 0 */
    /* `header.seq` of the command. */
    uint64_t command_seq; /* offset 8 */
    /* When the plant published that state, ns. */
    uint64_t state_publish_time_ns; /* offset 16 */
    /* When the estimator received it, ns. */
    uint64_t estimator_received_ns; /* offset 24 */
    /* Time the estimator spent computing, ns. */
    uint64_t estimator_compute_ns; /* offset 32 */
    /* When the estimator published its estimate, ns. */
    uint64_t estimate_publish_time_ns; /* offset 40 */
    /* When the controller received the estimate, ns. */
    uint64_t controller_received_ns; /* offset 48 */
    /* Time the controller spent computing, ns. */
    uint64_t controller_compute_ns; /* offset 56 */
    /* When the controller published the command, ns. */
    uint64_t command_publish_time_ns; /* offset 64 */
    /* When the plant received the command, ns. */
    uint64_t plant_received_ns; /* offset 72 */
    /* 1 once a command has been received (the other fields are meaningful). */
    uint32_t valid; /* offset 80 */
    /* 1 when the command arrived after the control tick at which it was due (realtime). */
    uint32_t late; /* offset 84 */
} esail_CommandTiming;
ESAIL_STATIC_ASSERT(sizeof(esail_CommandTiming) == 88, "esail_CommandTiming: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_CommandTiming) == 8, "esail_CommandTiming: alignment differs from the Rust type");

/* Counters the plant keeps since the start of the run. */
/* PlantCounters: 64 bytes, alignment 8. */
typedef struct esail_PlantCounters {
    /* Integration steps taken. */
    uint64_t steps; /* offset 0 */
    /* Commands received. */
    uint64_t commands_received; /* offset 8 */
    /* Commands rejected as a whole (non-finite values, wrong run id, wrong tether count). */
    uint64_t commands_rejected; /* offset 16 */
    /* Command values clamped to an actuator limit. */
    uint64_t values_clamped; /* offset 24 */
    /* Control ticks at which the command due had not arrived (realtime mode). */
    uint64_t deadline_misses; /* offset 32 */
    /* Commands that arrived after the tick at which they were due. */
    uint64_t late_commands; /* offset 40 */
    /* Times the watchdog switched to the safe command. */
    uint64_t watchdog_trips; /* offset 48 */
    /* Realtime ticks that started later than their deadline by more than one period. */
    uint64_t overruns; /* offset 56 */
} esail_PlantCounters;
ESAIL_STATIC_ASSERT(sizeof(esail_PlantCounters) == 64, "esail_PlantCounters: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_PlantCounters) == 8, "esail_PlantCounters: alignment differs from the Rust type");

/* The plant's state at a control tick: what the estimator reads (remote units), what the
   recorder keeps (all nodes) and the plant's own diagnostics and counters. `#[repr(C)]` with
   fixed arrays: ~100 KiB written in place in shared memory; only the first `n_main` / `n_nodes`
   entries are meaningful. */
/* PlantState: iceoryx2 type name "esail.PlantState.v5", service "esail/{prefix}/state".
   104880 bytes, alignment 8. */
typedef struct esail_PlantState {
    /* Header; `seq` counts published states. */
    esail_Header header; /* offset 0 */
    /* Number of main tethers (= remote units) in use. */
    uint32_t n_main; /* offset 40 */
    /* Number of nodes in use in `node_pos_rel_hub_m` / `node_vel_rel_hub_m_s`. */
    uint32_t n_nodes; /* offset 44 */
    /* Plant integration step, s. */
    double dt_s; /* offset 48 */
    /* Hub centre position, heliocentric, m. */
    esail_Vec3 hub_pos_helio_m; /* offset 56 */
    /* Hub centre velocity, heliocentric, m/s. */
    esail_Vec3 hub_vel_helio_m_s; /* offset 80 */
    /* Remote unit i position relative to the hub, m (S axes). */
    esail_Vec3 ru_pos_rel_hub_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 104 */
    /* Remote unit i velocity relative to the hub, m/s (S axes). */
    esail_Vec3 ru_vel_rel_hub_m_s[ESAIL_MAX_MAIN_TETHERS]; /* offset 1256 */
    /* Every node's position relative to the hub, m (node 0 is the hub itself). */
    esail_Vec3 node_pos_rel_hub_m[ESAIL_MAX_NODES]; /* offset 2408 */
    /* Every node's velocity relative to the hub, m/s. */
    esail_Vec3 node_vel_rel_hub_m_s[ESAIL_MAX_NODES]; /* offset 51560 */
    /* Tension in the root element of each main tether, N. */
    double tension_main_root_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 100712 */
    /* Tension in each auxiliary tether (its most loaded element), N; 0 without auxiliary
       tethers. */
    double tension_aux_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 101096 */
    /* Voltage applied to each main tether in the step that produced this state, V. */
    double voltage_applied_v[ESAIL_MAX_MAIN_TETHERS]; /* offset 101480 */
    /* Force applied at each remote unit in that step, N (S axes). */
    esail_Vec3 ru_force_applied_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 101864 */
    /* Hub torque applied in that step, N·m (S axes; ignored by the lumped-mass hub). */
    esail_Vec3 hub_torque_applied_nm; /* offset 103016 */
    /* 1 when the plant has a rigid hub with attitude (`model = "rigid-hub"`, physics.md §4) and
       the `hub_*`, `nutation_rad` and `libration_rad` fields are meaningful; 0 for the
       lumped-mass hub and the reduced model (the fields are then 0). */
    uint32_t rigid_hub; /* offset 103040 */
    /* Padding, always 0. */
    uint32_t reserved_hub; /* offset 103044 */
    /* Hub axis (unit, the cylinder's symmetry axis), S axes. */
    esail_Vec3 hub_axis; /* offset 103048 */
    /* Hub angular velocity in the hub's own frame (z along the hub axis), rad/s: what a gyro on
       the hub reads. Its z component is the hub's spin rate. */
    esail_Vec3 hub_angular_velocity_hub_rad_s; /* offset 103072 */
    /* Nutation: angle between the hub axis and the true spin axis `spin_axis_true`, rad. */
    double nutation_rad; /* offset 103096 */
    /* In-plane libration of each main tether, rad: the signed angle about the hub axis from the
       hub-fixed radial direction of its attachment point to the chord attachment point → remote
       unit (positive with the spin). */
    double libration_rad[ESAIL_MAX_MAIN_TETHERS]; /* offset 103104 */
    /* Centre of mass of the whole sail relative to the hub centre, m (S axes). */
    esail_Vec3 centre_of_mass_m; /* offset 103488 */
    /* Centre of thrust (study 3.81) relative to the hub centre, m: the propulsive nodal forces'
       centroid weighted by their magnitudes (the centre of mass without thrust). */
    esail_Vec3 centre_of_thrust_m; /* offset 103512 */
    /* Propulsive disturbance torque (3.83), (centre of thrust − centre of mass) × thrust, N·m. */
    esail_Vec3 disturbance_torque_nm; /* offset 103536 */
    /* Tether-tension torque on the hub about its centre (3.84), N·m. */
    esail_Vec3 tether_torque_nm; /* offset 103560 */
    /* Gravity-gradient torque on the hub (3.67), N·m. */
    esail_Vec3 gravity_gradient_torque_nm; /* offset 103584 */
    /* Total propulsive (solar-wind) force on the sail, N. */
    esail_Vec3 thrust_n; /* offset 103608 */
    /* Solar-wind speed at this time, m/s. */
    double solar_wind_speed_m_s; /* offset 103632 */
    /* True spin axis (unit vector along the sail's internal angular momentum), S axes. */
    esail_Vec3 spin_axis_true; /* offset 103640 */
    /* Internal energy (kinetic about the centre of mass + strain), J. */
    double energy_internal_j; /* offset 103664 */
    /* Internal angular momentum about the centre of mass, N·m·s (S axes). */
    esail_Vec3 angular_momentum_internal_nms; /* offset 103672 */
    /* Number of slack (zero-tension) elements. */
    uint32_t slack_elements; /* offset 103696 */
    /* 1 while the watchdog has replaced the controller's command by the safe command. */
    uint32_t watchdog_active; /* offset 103700 */
    /* Plant counters since the start of the run. */
    esail_PlantCounters counters; /* offset 103704 */
    /* CLOCK_MONOTONIC deadline of this control tick, ns (realtime; 0 in lockstep). */
    uint64_t tick_scheduled_time_ns; /* offset 103768 */
    /* When the plant woke for this tick (lockstep: when it started it), ns. Tick lateness = wake
       − scheduled. */
    uint64_t tick_wake_time_ns; /* offset 103776 */
    /* `source.state_seq` of the command applied in the steps that follow this state; `u64::MAX`
       while the safe input is applied. Command age = `header.seq` − this. */
    uint64_t active_command_state_seq; /* offset 103784 */
    /* Timeline of the most recent command the plant received before publishing this state
       (`CommandTiming::NONE` before the first one): what the latency measurement reads. */
    esail_CommandTiming last_command; /* offset 103792 */
    /* 1 when the plant reels its main tethers out of the rigid hub (a sail with a `[deployment]`
       profile, docs/deployment.md) and the `deploy_*` fields are meaningful; 0 otherwise (they
       are then 0). The hub's own spin rate is `hub_angular_velocity_hub_rad_s[2]`. */
    uint32_t deploying; /* offset 103880 */
    /* Padding, always 0. */
    uint32_t reserved_deploy; /* offset 103884 */
    /* Deployed (unstretched) length of each main tether, exit point to remote unit, m. */
    double deploy_main_length_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 103888 */
    /* Unstretched length of each auxiliary tether (tether i joins units i and i+1), m; 0 without
       auxiliary tethers. */
    double deploy_aux_length_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 104272 */
    /* Reel-out speed of the last step, m/s. */
    double deploy_reel_speed_m_s; /* offset 104656 */
    /* Spin rate of the sail: the remote units' mean angular rate about the total angular
       momentum, relative to the hub centre, rad/s. */
    double deploy_sail_spin_rate_rad_s; /* offset 104664 */
    /* Wrap angle: the hub's rotation against its tethers' roots (the mean over the main tethers
       of the in-plane angle from each exit point's radial direction to its root element),
       unwrapped, rad, positive when the hub leads (docs/deployment.md). */
    double deploy_wrap_angle_rad; /* offset 104672 */
    /* Root-element splits since the start of the run. */
    uint64_t deploy_splits; /* offset 104680 */
    /* Deployed (active) elements of each main tether, the root element included. */
    uint32_t deploy_main_elements[ESAIL_MAX_MAIN_TETHERS]; /* offset 104688 */
} esail_PlantState;
ESAIL_STATIC_ASSERT(sizeof(esail_PlantState) == 104880, "esail_PlantState: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_PlantState) == 8, "esail_PlantState: alignment differs from the Rust type");

/* The geometric spin-vector estimate computed from one plant state. */
/* Estimate: iceoryx2 type name "esail.Estimate.v5", service "esail/{prefix}/estimate".
   2632 bytes, alignment 8. */
typedef struct esail_Estimate {
    /* Header; `sim_time_s` and `step` are those of the source state. */
    esail_Header header; /* offset 0 */
    /* The state this estimate was computed from. */
    esail_SourceRef source; /* offset 40 */
    /* Number of main tethers. */
    uint32_t n_main; /* offset 72 */
    /* 1 when the estimate is valid (enough non-degenerate remote units). */
    uint32_t valid; /* offset 76 */
    /* Estimated spin axis n, unit vector, S axes. */
    esail_Vec3 spin_axis; /* offset 80 */
    /* Estimated spin axis in the orbital frame O. */
    esail_Vec3 spin_axis_orbital; /* offset 104 */
    /* Spin rate about n, rad/s. */
    double spin_rate_rad_s; /* offset 128 */
    /* Sail angle α, rad, in [0, π]. */
    double sail_angle_rad; /* offset 136 */
    /* Clock angle δ, rad, in (−π, π]. */
    double clock_angle_rad; /* offset 144 */
    /* Euler angles (φ, θ, ψ) of the spin-plane frame in the orbital frame, 1-2-3, rad. */
    esail_Vec3 euler_rad; /* offset 152 */
    /* Their rates, rad/s (finite differences between successive estimates; 0 on the first). */
    esail_Vec3 euler_rate_rad_s; /* offset 176 */
    /* Coning angle of each main tether, rad (positive towards +n). */
    double coning_rad[ESAIL_MAX_MAIN_TETHERS]; /* offset 200 */
    /* Angle between main tether i and i+1 in the spin plane, rad. */
    double adjacent_angle_rad[ESAIL_MAX_MAIN_TETHERS]; /* offset 584 */
    /* Distance of each remote unit to the fitted plane, m. */
    double coplanarity_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 968 */
    /* Remote unit positions relative to the hub as the estimator saw them (with noise if
       configured), m, S axes. Controllers use them for the lever arms. */
    esail_Vec3 ru_pos_rel_hub_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 1352 */
    /* Hub position, heliocentric, m (for the orbital frame). */
    esail_Vec3 hub_pos_helio_m; /* offset 2504 */
    /* Hub velocity, heliocentric, m/s. */
    esail_Vec3 hub_vel_helio_m_s; /* offset 2528 */
    /* 1 when the plant has a rigid hub and the hub fields below are meaningful (the hub's gyro
       and attitude, passed through from `PlantState`); 0 otherwise (fields 0). */
    uint32_t hub_rate_valid; /* offset 2552 */
    /* Padding, always 0. */
    uint32_t reserved_hub; /* offset 2556 */
    /* Hub axis (unit), S axes. */
    esail_Vec3 hub_axis; /* offset 2560 */
    /* Hub angular velocity in the hub frame (z along the hub axis), rad/s. */
    esail_Vec3 hub_angular_velocity_hub_rad_s; /* offset 2584 */
    /* Nutation: angle between the hub axis and the estimated spin axis `spin_axis`, rad (0 when
       `valid` or `hub_rate_valid` is 0). */
    double nutation_rad; /* offset 2608 */
    /* Remote units the estimator flagged in this estimate and left out of it: bit i for unit i +
       1 (no reading, or a reading inconsistent with the others' geometry). */
    uint64_t flagged_units; /* offset 2616 */
    /* How the spin axis of this estimate was found: an `EstimateMethod` as u32. */
    uint32_t method; /* offset 2624 */
    /* Padding, always 0. */
    uint32_t reserved_method; /* offset 2628 */
} esail_Estimate;
ESAIL_STATIC_ASSERT(sizeof(esail_Estimate) == 2632, "esail_Estimate: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Estimate) == 8, "esail_Estimate: alignment differs from the Rust type");

/* The controller's command, computed from one estimate. */
/* Command: iceoryx2 type name "esail.Command.v5", service "esail/{prefix}/command".
   1696 bytes, alignment 8. */
typedef struct esail_Command {
    /* Header; `sim_time_s` and `step` are those of the source state. */
    esail_Header header; /* offset 0 */
    /* The plant state the command answers (through the estimate). */
    esail_SourceRef source; /* offset 40 */
    /* `header.seq` of the estimate it was computed from. */
    uint64_t estimate_seq; /* offset 72 */
    /* `header.publish_time_ns` of that estimate, ns. */
    uint64_t estimate_publish_time_ns; /* offset 80 */
    /* The estimate's own `source` (when the estimator received the state, how long it computed),
       copied so the plant sees every hop of the loop in one sample. */
    esail_SourceRef estimator_source; /* offset 88 */
    /* Number of main tethers the command was computed for. */
    uint32_t n_main; /* offset 120 */
    /* Bit set of `actuators`. */
    uint32_t actuators; /* offset 124 */
    /* Force at each remote unit (thruster), N, S axes. */
    esail_Vec3 ru_force_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 128 */
    /* Voltage of each main tether, V. */
    double voltage_v[ESAIL_MAX_MAIN_TETHERS]; /* offset 1280 */
    /* Torque on the hub, N·m, S axes. */
    esail_Vec3 hub_torque_nm; /* offset 1664 */
    /* Time the law spent at an actuator limit in this tick: 1 if any output was saturated. */
    uint32_t saturated; /* offset 1688 */
    /* Padding, always 0. */
    uint32_t reserved; /* offset 1692 */
} esail_Command;
ESAIL_STATIC_ASSERT(sizeof(esail_Command) == 1696, "esail_Command: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Command) == 8, "esail_Command: alignment differs from the Rust type");

/* A message from the bench to the processes: start, stop, scenario events, setpoints. */
/* BenchControl: iceoryx2 type name "esail.BenchControl.v5", service "esail/{prefix}/control".
   80 bytes, alignment 8. */
typedef struct esail_BenchControl {
    /* Header; `sim_time_s` is when the event takes effect. */
    esail_Header header; /* offset 0 */
    /* What is asked: a `ControlKind` as u32. */
    uint32_t kind; /* offset 40 */
    /* Tether, remote unit or stream index the event applies to. */
    uint32_t index; /* offset 44 */
    /* Arguments, see `ControlKind`. */
    double values[4]; /* offset 48 */
} esail_BenchControl;
ESAIL_STATIC_ASSERT(sizeof(esail_BenchControl) == 80, "esail_BenchControl: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_BenchControl) == 8, "esail_BenchControl: alignment differs from the Rust type");

/* Heartbeat and status of one process. */
/* Status: iceoryx2 type name "esail.Status.v5", service "esail/{prefix}/status".
   136 bytes, alignment 8. */
typedef struct esail_Status {
    /* Header; `sim_time_s` is the last simulated time the process handled. */
    esail_Header header; /* offset 0 */
    /* Who sends it: a `ProcessKind` as u32. */
    uint32_t process; /* offset 40 */
    /* Life-cycle phase: a `Phase` as u32. */
    uint32_t phase; /* offset 44 */
    /* Operating-system process id. */
    uint32_t pid; /* offset 48 */
    /* Non-zero when `phase` is Failed. */
    uint32_t error_code; /* offset 52 */
    /* Samples handled since start. */
    uint64_t handled; /* offset 56 */
    /* Samples lost or dropped since start. */
    uint64_t dropped; /* offset 64 */
    /* Plant counters (zero for other processes). */
    esail_PlantCounters plant; /* offset 72 */
} esail_Status;
ESAIL_STATIC_ASSERT(sizeof(esail_Status) == 136, "esail_Status: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Status) == 8, "esail_Status: alignment differs from the Rust type");

#endif /* ESAIL_BUS_H */
