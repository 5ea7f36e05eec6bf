/* esail_bus.h: the esail-bench bus payloads, layout v3.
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
#define ESAIL_LAYOUT_VERSION 3u /* payload layout version; the suffix .vN of every type name */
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
#define ESAIL_CONTROL_KIND_INJECT_DELAY 7u
#define ESAIL_CONTROL_KIND_CLEAR_FAULTS 8u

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

/* Names of the five hops of esail_CommandTiming, in loop order:
   static const char *const hops[ESAIL_HOP_COUNT] = ESAIL_HOP_NAMES_INIT; */
#define ESAIL_HOP_COUNT 5
#define ESAIL_HOP_NAMES_INIT { "plant->estimator", "estimator", "estimator->controller", "controller", "controller->plant" }

/* Services: "esail/<prefix>/<stream>", prefix 1-64 of [A-Za-z0-9_-]; each has a
   publish-subscribe service and an event service of the same name. */
#define ESAIL_PLANT_STATE_STREAM "state"
#define ESAIL_PLANT_STATE_SERVICE_FORMAT "esail/%s/state" /* printf with the prefix */
#define ESAIL_PLANT_STATE_TYPE_NAME "esail.PlantState.v3"
#define ESAIL_PLANT_STATE_SUBSCRIBER_BUFFER 8u
#define ESAIL_PLANT_STATE_MAX_PUBLISHERS 1u
#define ESAIL_PLANT_STATE_MAX_SUBSCRIBERS 8u
#define ESAIL_PLANT_STATE_OVERWRITE_LOCKSTEP 0u
#define ESAIL_PLANT_STATE_OVERWRITE_REALTIME 1u
#define ESAIL_ESTIMATE_STREAM "estimate"
#define ESAIL_ESTIMATE_SERVICE_FORMAT "esail/%s/estimate" /* printf with the prefix */
#define ESAIL_ESTIMATE_TYPE_NAME "esail.Estimate.v3"
#define ESAIL_ESTIMATE_SUBSCRIBER_BUFFER 16u
#define ESAIL_ESTIMATE_MAX_PUBLISHERS 1u
#define ESAIL_ESTIMATE_MAX_SUBSCRIBERS 8u
#define ESAIL_ESTIMATE_OVERWRITE_LOCKSTEP 0u
#define ESAIL_ESTIMATE_OVERWRITE_REALTIME 1u
#define ESAIL_COMMAND_STREAM "command"
#define ESAIL_COMMAND_SERVICE_FORMAT "esail/%s/command" /* printf with the prefix */
#define ESAIL_COMMAND_TYPE_NAME "esail.Command.v3"
#define ESAIL_COMMAND_SUBSCRIBER_BUFFER 16u
#define ESAIL_COMMAND_MAX_PUBLISHERS 1u
#define ESAIL_COMMAND_MAX_SUBSCRIBERS 8u
#define ESAIL_COMMAND_OVERWRITE_LOCKSTEP 0u
#define ESAIL_COMMAND_OVERWRITE_REALTIME 1u
#define ESAIL_BENCH_CONTROL_STREAM "control"
#define ESAIL_BENCH_CONTROL_SERVICE_FORMAT "esail/%s/control" /* printf with the prefix */
#define ESAIL_BENCH_CONTROL_TYPE_NAME "esail.BenchControl.v3"
#define ESAIL_BENCH_CONTROL_SUBSCRIBER_BUFFER 256u
#define ESAIL_BENCH_CONTROL_MAX_PUBLISHERS 2u
#define ESAIL_BENCH_CONTROL_MAX_SUBSCRIBERS 8u
#define ESAIL_BENCH_CONTROL_OVERWRITE_LOCKSTEP 0u
#define ESAIL_BENCH_CONTROL_OVERWRITE_REALTIME 0u
#define ESAIL_STATUS_STREAM "status"
#define ESAIL_STATUS_SERVICE_FORMAT "esail/%s/status" /* printf with the prefix */
#define ESAIL_STATUS_TYPE_NAME "esail.Status.v3"
#define ESAIL_STATUS_SUBSCRIBER_BUFFER 64u
#define ESAIL_STATUS_MAX_PUBLISHERS 8u
#define ESAIL_STATUS_MAX_SUBSCRIBERS 8u
#define ESAIL_STATUS_OVERWRITE_LOCKSTEP 1u
#define ESAIL_STATUS_OVERWRITE_REALTIME 1u

/* Types. */
typedef double esail_Vec3[3];

/* Header: 40 bytes, alignment 8. */
typedef struct esail_Header {
    uint64_t run_id; /* offset 0 */
    uint64_t seq; /* offset 8 */
    double sim_time_s; /* offset 16 */
    uint64_t step; /* offset 24 */
    uint64_t publish_time_ns; /* offset 32 */
} esail_Header;
ESAIL_STATIC_ASSERT(sizeof(esail_Header) == 40, "esail_Header: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Header) == 8, "esail_Header: alignment differs from the Rust type");

/* SourceRef: 32 bytes, alignment 8. */
typedef struct esail_SourceRef {
    uint64_t state_seq; /* offset 0 */
    uint64_t state_publish_time_ns; /* offset 8 */
    uint64_t received_time_ns; /* offset 16 */
    uint64_t compute_ns; /* offset 24 */
} esail_SourceRef;
ESAIL_STATIC_ASSERT(sizeof(esail_SourceRef) == 32, "esail_SourceRef: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_SourceRef) == 8, "esail_SourceRef: alignment differs from the Rust type");

/* CommandTiming: 88 bytes, alignment 8. */
typedef struct esail_CommandTiming {
    uint64_t state_seq; /* offset 0 */
    uint64_t command_seq; /* offset 8 */
    uint64_t state_publish_time_ns; /* offset 16 */
    uint64_t estimator_received_ns; /* offset 24 */
    uint64_t estimator_compute_ns; /* offset 32 */
    uint64_t estimate_publish_time_ns; /* offset 40 */
    uint64_t controller_received_ns; /* offset 48 */
    uint64_t controller_compute_ns; /* offset 56 */
    uint64_t command_publish_time_ns; /* offset 64 */
    uint64_t plant_received_ns; /* offset 72 */
    uint32_t valid; /* offset 80 */
    uint32_t late; /* offset 84 */
} esail_CommandTiming;
ESAIL_STATIC_ASSERT(sizeof(esail_CommandTiming) == 88, "esail_CommandTiming: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_CommandTiming) == 8, "esail_CommandTiming: alignment differs from the Rust type");

/* PlantCounters: 64 bytes, alignment 8. */
typedef struct esail_PlantCounters {
    uint64_t steps; /* offset 0 */
    uint64_t commands_received; /* offset 8 */
    uint64_t commands_rejected; /* offset 16 */
    uint64_t values_clamped; /* offset 24 */
    uint64_t deadline_misses; /* offset 32 */
    uint64_t late_commands; /* offset 40 */
    uint64_t watchdog_trips; /* offset 48 */
    uint64_t overruns; /* offset 56 */
} esail_PlantCounters;
ESAIL_STATIC_ASSERT(sizeof(esail_PlantCounters) == 64, "esail_PlantCounters: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_PlantCounters) == 8, "esail_PlantCounters: alignment differs from the Rust type");

/* PlantState: iceoryx2 type name "esail.PlantState.v3", service "esail/{prefix}/state".
   103880 bytes, alignment 8. */
typedef struct esail_PlantState {
    esail_Header header; /* offset 0 */
    uint32_t n_main; /* offset 40 */
    uint32_t n_nodes; /* offset 44 */
    double dt_s; /* offset 48 */
    esail_Vec3 hub_pos_helio_m; /* offset 56 */
    esail_Vec3 hub_vel_helio_m_s; /* offset 80 */
    esail_Vec3 ru_pos_rel_hub_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 104 */
    esail_Vec3 ru_vel_rel_hub_m_s[ESAIL_MAX_MAIN_TETHERS]; /* offset 1256 */
    esail_Vec3 node_pos_rel_hub_m[ESAIL_MAX_NODES]; /* offset 2408 */
    esail_Vec3 node_vel_rel_hub_m_s[ESAIL_MAX_NODES]; /* offset 51560 */
    double tension_main_root_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 100712 */
    double tension_aux_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 101096 */
    double voltage_applied_v[ESAIL_MAX_MAIN_TETHERS]; /* offset 101480 */
    esail_Vec3 ru_force_applied_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 101864 */
    esail_Vec3 hub_torque_applied_nm; /* offset 103016 */
    uint32_t rigid_hub; /* offset 103040 */
    uint32_t reserved_hub; /* offset 103044 */
    esail_Vec3 hub_axis; /* offset 103048 */
    esail_Vec3 hub_angular_velocity_hub_rad_s; /* offset 103072 */
    double nutation_rad; /* offset 103096 */
    double libration_rad[ESAIL_MAX_MAIN_TETHERS]; /* offset 103104 */
    esail_Vec3 centre_of_mass_m; /* offset 103488 */
    esail_Vec3 centre_of_thrust_m; /* offset 103512 */
    esail_Vec3 disturbance_torque_nm; /* offset 103536 */
    esail_Vec3 tether_torque_nm; /* offset 103560 */
    esail_Vec3 gravity_gradient_torque_nm; /* offset 103584 */
    esail_Vec3 thrust_n; /* offset 103608 */
    double solar_wind_speed_m_s; /* offset 103632 */
    esail_Vec3 spin_axis_true; /* offset 103640 */
    double energy_internal_j; /* offset 103664 */
    esail_Vec3 angular_momentum_internal_nms; /* offset 103672 */
    uint32_t slack_elements; /* offset 103696 */
    uint32_t watchdog_active; /* offset 103700 */
    esail_PlantCounters counters; /* offset 103704 */
    uint64_t tick_scheduled_time_ns; /* offset 103768 */
    uint64_t tick_wake_time_ns; /* offset 103776 */
    uint64_t active_command_state_seq; /* offset 103784 */
    esail_CommandTiming last_command; /* offset 103792 */
} esail_PlantState;
ESAIL_STATIC_ASSERT(sizeof(esail_PlantState) == 103880, "esail_PlantState: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_PlantState) == 8, "esail_PlantState: alignment differs from the Rust type");

/* Estimate: iceoryx2 type name "esail.Estimate.v3", service "esail/{prefix}/estimate".
   2616 bytes, alignment 8. */
typedef struct esail_Estimate {
    esail_Header header; /* offset 0 */
    esail_SourceRef source; /* offset 40 */
    uint32_t n_main; /* offset 72 */
    uint32_t valid; /* offset 76 */
    esail_Vec3 spin_axis; /* offset 80 */
    esail_Vec3 spin_axis_orbital; /* offset 104 */
    double spin_rate_rad_s; /* offset 128 */
    double sail_angle_rad; /* offset 136 */
    double clock_angle_rad; /* offset 144 */
    esail_Vec3 euler_rad; /* offset 152 */
    esail_Vec3 euler_rate_rad_s; /* offset 176 */
    double coning_rad[ESAIL_MAX_MAIN_TETHERS]; /* offset 200 */
    double adjacent_angle_rad[ESAIL_MAX_MAIN_TETHERS]; /* offset 584 */
    double coplanarity_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 968 */
    esail_Vec3 ru_pos_rel_hub_m[ESAIL_MAX_MAIN_TETHERS]; /* offset 1352 */
    esail_Vec3 hub_pos_helio_m; /* offset 2504 */
    esail_Vec3 hub_vel_helio_m_s; /* offset 2528 */
    uint32_t hub_rate_valid; /* offset 2552 */
    uint32_t reserved_hub; /* offset 2556 */
    esail_Vec3 hub_axis; /* offset 2560 */
    esail_Vec3 hub_angular_velocity_hub_rad_s; /* offset 2584 */
    double nutation_rad; /* offset 2608 */
} esail_Estimate;
ESAIL_STATIC_ASSERT(sizeof(esail_Estimate) == 2616, "esail_Estimate: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Estimate) == 8, "esail_Estimate: alignment differs from the Rust type");

/* Command: iceoryx2 type name "esail.Command.v3", service "esail/{prefix}/command".
   1696 bytes, alignment 8. */
typedef struct esail_Command {
    esail_Header header; /* offset 0 */
    esail_SourceRef source; /* offset 40 */
    uint64_t estimate_seq; /* offset 72 */
    uint64_t estimate_publish_time_ns; /* offset 80 */
    esail_SourceRef estimator_source; /* offset 88 */
    uint32_t n_main; /* offset 120 */
    uint32_t actuators; /* offset 124 */
    esail_Vec3 ru_force_n[ESAIL_MAX_MAIN_TETHERS]; /* offset 128 */
    double voltage_v[ESAIL_MAX_MAIN_TETHERS]; /* offset 1280 */
    esail_Vec3 hub_torque_nm; /* offset 1664 */
    uint32_t saturated; /* offset 1688 */
    uint32_t reserved; /* offset 1692 */
} esail_Command;
ESAIL_STATIC_ASSERT(sizeof(esail_Command) == 1696, "esail_Command: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Command) == 8, "esail_Command: alignment differs from the Rust type");

/* BenchControl: iceoryx2 type name "esail.BenchControl.v3", service "esail/{prefix}/control".
   80 bytes, alignment 8. */
typedef struct esail_BenchControl {
    esail_Header header; /* offset 0 */
    uint32_t kind; /* offset 40 */
    uint32_t index; /* offset 44 */
    double values[4]; /* offset 48 */
} esail_BenchControl;
ESAIL_STATIC_ASSERT(sizeof(esail_BenchControl) == 80, "esail_BenchControl: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_BenchControl) == 8, "esail_BenchControl: alignment differs from the Rust type");

/* Status: iceoryx2 type name "esail.Status.v3", service "esail/{prefix}/status".
   136 bytes, alignment 8. */
typedef struct esail_Status {
    esail_Header header; /* offset 0 */
    uint32_t process; /* offset 40 */
    uint32_t phase; /* offset 44 */
    uint32_t pid; /* offset 48 */
    uint32_t error_code; /* offset 52 */
    uint64_t handled; /* offset 56 */
    uint64_t dropped; /* offset 64 */
    esail_PlantCounters plant; /* offset 72 */
} esail_Status;
ESAIL_STATIC_ASSERT(sizeof(esail_Status) == 136, "esail_Status: size differs from the Rust type");
ESAIL_STATIC_ASSERT(ESAIL_ALIGNOF(esail_Status) == 8, "esail_Status: alignment differs from the Rust type");

#endif /* ESAIL_BUS_H */
