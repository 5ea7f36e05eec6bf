//! What the recorder writes: one compact record per sample, turned into a JSON message with a
//! JSON schema (the MCAP `jsonschema` encoding that Foxglove, the `mcap` CLI and the Python
//! `mcap` library decode).

use crate::metrics::truth::Truth;
use esail_bus::{Command, Estimate, MAX_MAIN_TETHERS, PlantState, Vec3};
use serde_json::{Value, json};

/// What the recorder keeps of a plant state (the first `n_main` entries are meaningful;
/// node positions are not recorded).
#[derive(Debug, Clone, Copy)]
pub struct StateRecord {
    /// `header.seq`.
    pub seq: u64,
    /// Simulated time, s.
    pub t_s: f64,
    /// Publish time, ns (CLOCK_MONOTONIC).
    pub publish_ns: u64,
    /// Number of main tethers.
    pub n_main: u32,
    /// True sail angle, degrees.
    pub sail_angle_deg: f64,
    /// True clock angle, degrees.
    pub clock_angle_deg: f64,
    /// True spin rate, rad/s.
    pub spin_rate_rad_s: f64,
    /// True spin axis, S axes.
    pub spin_axis: Vec3,
    /// Hub position, heliocentric, m.
    pub hub_pos_helio_m: Vec3,
    /// Largest adjacent-angle deviation, degrees.
    pub adjacent_dev_max_deg: f64,
    /// Largest distance from the mean plane, m.
    pub coplanarity_max_m: f64,
    /// Coning angle per tether, degrees.
    pub coning_deg: [f64; MAX_MAIN_TETHERS],
    /// Remote unit positions relative to the hub, m.
    pub ru_pos_rel_hub_m: [Vec3; MAX_MAIN_TETHERS],
    /// Root tension per main tether, N.
    pub tension_main_root_n: [f64; MAX_MAIN_TETHERS],
    /// Tension per auxiliary tether, N.
    pub tension_aux_n: [f64; MAX_MAIN_TETHERS],
    /// Applied voltage per tether, V.
    pub voltage_applied_v: [f64; MAX_MAIN_TETHERS],
    /// Applied remote-unit forces, N.
    pub ru_force_applied_n: [Vec3; MAX_MAIN_TETHERS],
    /// Total propulsive force, N.
    pub thrust_n: Vec3,
    /// Solar-wind speed, m/s.
    pub solar_wind_speed_m_s: f64,
    /// Internal energy, J.
    pub energy_internal_j: f64,
    /// Slack elements.
    pub slack_elements: u32,
    /// Watchdog active (0/1).
    pub watchdog_active: u32,
    /// Applied hub torque, N·m.
    pub hub_torque_applied_nm: Vec3,
    /// The rigid hub's attitude and rates (`None` without a rigid hub).
    pub hub: Option<HubRecord>,
}

/// What the recorder keeps of a rigid hub.
#[derive(Debug, Clone, Copy)]
pub struct HubRecord {
    /// Hub axis, S axes.
    pub axis: Vec3,
    /// Angular velocity in the hub frame, rad/s.
    pub angular_velocity_hub_rad_s: Vec3,
    /// Nutation, degrees.
    pub nutation_deg: f64,
    /// In-plane libration per main tether, degrees.
    pub libration_deg: [f64; MAX_MAIN_TETHERS],
    /// Centre of mass and centre of thrust relative to the hub, m.
    pub centre_of_mass_m: Vec3,
    /// Centre of thrust (3.81), m.
    pub centre_of_thrust_m: Vec3,
    /// Propulsive disturbance torque (3.83), N·m.
    pub disturbance_torque_nm: Vec3,
    /// Tether-tension torque on the hub (3.84), N·m.
    pub tether_torque_nm: Vec3,
}

impl StateRecord {
    /// The record of a state and its truth.
    pub fn of(s: &PlantState, t: &Truth) -> Self {
        StateRecord {
            seq: s.header.seq,
            t_s: s.header.sim_time_s,
            publish_ns: s.header.publish_time_ns,
            n_main: t.n_main as u32,
            sail_angle_deg: t.sail_angle_deg,
            clock_angle_deg: t.clock_angle_deg,
            spin_rate_rad_s: t.spin_rate_rad_s,
            spin_axis: t.spin_axis.to_array(),
            hub_pos_helio_m: s.hub_pos_helio_m,
            adjacent_dev_max_deg: t.adjacent_dev_max_deg,
            coplanarity_max_m: t.coplanarity_max_m,
            coning_deg: t.coning_deg,
            ru_pos_rel_hub_m: s.ru_pos_rel_hub_m,
            tension_main_root_n: s.tension_main_root_n,
            tension_aux_n: s.tension_aux_n,
            voltage_applied_v: s.voltage_applied_v,
            ru_force_applied_n: s.ru_force_applied_n,
            thrust_n: s.thrust_n,
            solar_wind_speed_m_s: s.solar_wind_speed_m_s,
            energy_internal_j: s.energy_internal_j,
            slack_elements: s.slack_elements,
            watchdog_active: s.watchdog_active,
            hub_torque_applied_nm: s.hub_torque_applied_nm,
            hub: (s.rigid_hub == 1).then(|| HubRecord {
                axis: s.hub_axis,
                angular_velocity_hub_rad_s: s.hub_angular_velocity_hub_rad_s,
                nutation_deg: s.nutation_rad.to_degrees(),
                libration_deg: s.libration_rad.map(f64::to_degrees),
                centre_of_mass_m: s.centre_of_mass_m,
                centre_of_thrust_m: s.centre_of_thrust_m,
                disturbance_torque_nm: s.disturbance_torque_nm,
                tether_torque_nm: s.tether_torque_nm,
            }),
        }
    }
}

/// Per-tick timing facts from a plant state.
#[derive(Debug, Clone, Copy)]
pub struct TimingRecord {
    /// `header.seq` of the state.
    pub seq: u64,
    /// Simulated time, s.
    pub t_s: f64,
    /// Publish time, ns.
    pub publish_ns: u64,
    /// Tick lateness, µs (`None` in lockstep).
    pub tick_lateness_us: Option<f64>,
    /// Loop latency of the last command received, µs.
    pub loop_latency_us: Option<f64>,
    /// The five hops of that command, µs.
    pub hops_us: Option<[f64; 5]>,
    /// `source.state_seq` of the last command received.
    pub command_state_seq: Option<u64>,
    /// Command age, control ticks (`None` on the safe input).
    pub command_age_ticks: Option<u64>,
    /// Whether that command was late.
    pub late: bool,
    /// Deadline misses so far.
    pub deadline_misses: u64,
    /// Watchdog trips so far.
    pub watchdog_trips: u64,
}

impl TimingRecord {
    /// The timing facts of a state.
    pub fn of(s: &PlantState) -> Self {
        let c = &s.last_command;
        let valid = c.valid != 0;
        TimingRecord {
            seq: s.header.seq,
            t_s: s.header.sim_time_s,
            publish_ns: s.header.publish_time_ns,
            tick_lateness_us: (s.tick_scheduled_time_ns > 0)
                .then(|| s.tick_wake_time_ns.saturating_sub(s.tick_scheduled_time_ns) as f64 / 1e3),
            loop_latency_us: valid.then(|| c.loop_latency_ns() as f64 / 1e3),
            hops_us: valid.then(|| c.hops_ns().map(|h| h as f64 / 1e3)),
            command_state_seq: valid.then_some(c.state_seq),
            command_age_ticks: (s.active_command_state_seq != u64::MAX)
                .then(|| s.header.seq.saturating_sub(s.active_command_state_seq)),
            late: c.late != 0,
            deadline_misses: s.counters.deadline_misses,
            watchdog_trips: s.counters.watchdog_trips,
        }
    }
}

/// Something that happened during the run (a scenario event, a process event, a crash).
#[derive(Debug, Clone)]
pub struct EventRecord {
    /// Simulated time, s.
    pub t_s: f64,
    /// Wall time (CLOCK_MONOTONIC), ns.
    pub wall_ns: u64,
    /// Kind, as in the scenario file (`setpoint`, `kill`, ...) or `crash`, `start`, `stop`.
    pub kind: String,
    /// Details in words.
    pub detail: String,
}

/// One message for the recorder.
#[derive(Debug, Clone)]
pub enum RecordMessage {
    /// A (decimated) plant state.
    State(Box<StateRecord>),
    /// An estimate.
    Estimate(Box<Estimate>),
    /// A command.
    Command(Box<Command>),
    /// Timing of a tick.
    Timing(TimingRecord),
    /// An event.
    Event(EventRecord),
    /// The final metrics (report keys to values).
    Metrics(Value),
}

/// The topics, in channel order.
pub const TOPICS: [&str; 6] = [
    "/state",
    "/estimate",
    "/command",
    "/timing",
    "/events",
    "/metrics",
];

impl RecordMessage {
    /// Index of the message's topic in [`TOPICS`].
    pub fn topic_index(&self) -> usize {
        match self {
            RecordMessage::State(_) => 0,
            RecordMessage::Estimate(_) => 1,
            RecordMessage::Command(_) => 2,
            RecordMessage::Timing(_) => 3,
            RecordMessage::Event(_) => 4,
            RecordMessage::Metrics(_) => 5,
        }
    }

    /// `(simulated time ns, publish time ns)` for the MCAP log and publish times.
    pub fn times_ns(&self) -> (u64, u64) {
        let sim = |t: f64| (t.max(0.0) * 1e9) as u64;
        match self {
            RecordMessage::State(s) => (sim(s.t_s), s.publish_ns),
            RecordMessage::Estimate(e) => (sim(e.header.sim_time_s), e.header.publish_time_ns),
            RecordMessage::Command(c) => (sim(c.header.sim_time_s), c.header.publish_time_ns),
            RecordMessage::Timing(t) => (sim(t.t_s), t.publish_ns),
            RecordMessage::Event(e) => (sim(e.t_s), e.wall_ns),
            RecordMessage::Metrics(v) => {
                let t = v
                    .get("run.sim_time_s")
                    .and_then(Value::as_f64)
                    .unwrap_or(0.0);
                (sim(t), 0)
            }
        }
    }

    /// The message as JSON.
    pub fn to_json(&self) -> Value {
        match self {
            RecordMessage::State(s) => state_json(s),
            RecordMessage::Estimate(e) => estimate_json(e),
            RecordMessage::Command(c) => command_json(c),
            RecordMessage::Timing(t) => json!({
                "seq": t.seq, "t_s": t.t_s,
                "tick_lateness_us": t.tick_lateness_us,
                "loop_latency_us": t.loop_latency_us,
                "hops_us": t.hops_us,
                "command_state_seq": t.command_state_seq,
                "command_age_ticks": t.command_age_ticks,
                "late": t.late,
                "deadline_misses": t.deadline_misses,
                "watchdog_trips": t.watchdog_trips,
            }),
            RecordMessage::Event(e) => json!({
                "t_s": e.t_s, "wall_ns": e.wall_ns, "kind": e.kind, "detail": e.detail,
            }),
            RecordMessage::Metrics(v) => v.clone(),
        }
    }
}

fn vecs(v: &[Vec3]) -> Value {
    Value::Array(v.iter().map(|x| json!(x)).collect())
}

fn state_json(s: &StateRecord) -> Value {
    let n = s.n_main as usize;
    json!({
        "seq": s.seq, "t_s": s.t_s, "n_main": s.n_main,
        "sail_angle_deg": s.sail_angle_deg, "clock_angle_deg": s.clock_angle_deg,
        "spin_rate_rad_s": s.spin_rate_rad_s, "spin_axis": s.spin_axis,
        "hub_pos_helio_m": s.hub_pos_helio_m,
        "adjacent_dev_max_deg": s.adjacent_dev_max_deg,
        "coplanarity_max_m": s.coplanarity_max_m,
        "coning_deg": &s.coning_deg[..n],
        "ru_pos_rel_hub_m": vecs(&s.ru_pos_rel_hub_m[..n]),
        "tension_main_root_n": &s.tension_main_root_n[..n],
        "tension_aux_n": &s.tension_aux_n[..n],
        "voltage_applied_v": &s.voltage_applied_v[..n],
        "ru_force_applied_n": vecs(&s.ru_force_applied_n[..n]),
        "thrust_n": s.thrust_n,
        "solar_wind_speed_m_s": s.solar_wind_speed_m_s,
        "energy_internal_j": s.energy_internal_j,
        "slack_elements": s.slack_elements,
        "watchdog_active": s.watchdog_active != 0,
        "hub_torque_applied_nm": s.hub_torque_applied_nm,
        "hub": s.hub.map(|h| json!({
            "axis": h.axis,
            "angular_velocity_hub_rad_s": h.angular_velocity_hub_rad_s,
            "nutation_deg": h.nutation_deg,
            "libration_deg": &h.libration_deg[..n],
            "centre_of_mass_m": h.centre_of_mass_m,
            "centre_of_thrust_m": h.centre_of_thrust_m,
            "disturbance_torque_nm": h.disturbance_torque_nm,
            "tether_torque_nm": h.tether_torque_nm,
        })),
    })
}

fn estimate_json(e: &Estimate) -> Value {
    let n = (e.n_main as usize).min(MAX_MAIN_TETHERS);
    json!({
        "seq": e.header.seq, "t_s": e.header.sim_time_s, "state_seq": e.source.state_seq,
        "valid": e.valid != 0, "spin_axis": e.spin_axis,
        "sail_angle_deg": e.sail_angle_rad.to_degrees(),
        "clock_angle_deg": e.clock_angle_rad.to_degrees(),
        "spin_rate_rad_s": e.spin_rate_rad_s,
        "euler_deg": e.euler_rad.map(f64::to_degrees),
        "euler_rate_rad_s": e.euler_rate_rad_s,
        "coning_deg": e.coning_rad[..n].iter().map(|c| c.to_degrees()).collect::<Vec<_>>(),
        "coplanarity_m": &e.coplanarity_m[..n],
        "hub_spin_rate_rad_s": (e.hub_rate_valid == 1).then_some(e.hub_angular_velocity_hub_rad_s[2]),
        "nutation_deg": e.nutation_rad.to_degrees(),
    })
}

fn command_json(c: &Command) -> Value {
    let n = (c.n_main as usize).min(MAX_MAIN_TETHERS);
    json!({
        "seq": c.header.seq, "t_s": c.header.sim_time_s, "state_seq": c.source.state_seq,
        "estimate_seq": c.estimate_seq, "actuators": c.actuators,
        "ru_force_n": vecs(&c.ru_force_n[..n]), "voltage_v": &c.voltage_v[..n],
        "hub_torque_nm": c.hub_torque_nm, "saturated": c.saturated != 0,
    })
}

fn num() -> Value {
    json!({"type": "number"})
}
fn nums() -> Value {
    json!({"type": "array", "items": {"type": "number"}})
}
fn vec3() -> Value {
    json!({"type": "array", "items": {"type": "number"}, "minItems": 3, "maxItems": 3})
}
fn vec3s() -> Value {
    json!({"type": "array", "items": vec3()})
}
fn opt(v: Value) -> Value {
    json!({"anyOf": [v, {"type": "null"}]})
}

/// `(schema name, JSON schema)` of each topic of [`TOPICS`].
pub fn schemas() -> [(&'static str, Value); 6] {
    let object = |title: &str, props: Value| {
        json!({"$schema": "https://json-schema.org/draft/2020-12/schema",
               "title": title, "type": "object", "properties": props})
    };
    [
        (
            "esail.State",
            object(
                "Plant state (decimated) with the bench's truth",
                json!({"seq": num(), "t_s": num(), "n_main": num(), "sail_angle_deg": num(),
                "clock_angle_deg": num(), "spin_rate_rad_s": num(), "spin_axis": vec3(),
                "hub_pos_helio_m": vec3(), "adjacent_dev_max_deg": num(),
                "coplanarity_max_m": num(), "coning_deg": nums(), "ru_pos_rel_hub_m": vec3s(),
                "tension_main_root_n": nums(), "tension_aux_n": nums(),
                "voltage_applied_v": nums(), "ru_force_applied_n": vec3s(), "thrust_n": vec3(),
                "solar_wind_speed_m_s": num(), "energy_internal_j": num(),
                "slack_elements": num(), "watchdog_active": {"type": "boolean"},
                "hub_torque_applied_nm": vec3(),
                "hub": opt(json!({"type": "object", "properties": {
                    "axis": vec3(), "angular_velocity_hub_rad_s": vec3(),
                    "nutation_deg": num(), "libration_deg": nums(),
                    "centre_of_mass_m": vec3(), "centre_of_thrust_m": vec3(),
                    "disturbance_torque_nm": vec3(), "tether_torque_nm": vec3()}}))}),
            ),
        ),
        (
            "esail.Estimate",
            object(
                "Spin-vector estimate",
                json!({"seq": num(), "t_s": num(), "state_seq": num(),
                "valid": {"type": "boolean"}, "spin_axis": vec3(), "sail_angle_deg": num(),
                "clock_angle_deg": num(), "spin_rate_rad_s": num(), "euler_deg": vec3(),
                "euler_rate_rad_s": vec3(), "coning_deg": nums(), "coplanarity_m": nums(),
                "hub_spin_rate_rad_s": opt(num()), "nutation_deg": num()}),
            ),
        ),
        (
            "esail.Command",
            object(
                "Controller command",
                json!({"seq": num(), "t_s": num(), "state_seq": num(), "estimate_seq": num(),
                "actuators": num(), "ru_force_n": vec3s(), "voltage_v": nums(),
                "hub_torque_nm": vec3(), "saturated": {"type": "boolean"}}),
            ),
        ),
        (
            "esail.Timing",
            object(
                "Per-tick timing",
                json!({"seq": num(), "t_s": num(), "tick_lateness_us": opt(num()),
                "loop_latency_us": opt(num()), "hops_us": opt(nums()),
                "command_state_seq": opt(num()), "command_age_ticks": opt(num()),
                "late": {"type": "boolean"}, "deadline_misses": num(),
                "watchdog_trips": num()}),
            ),
        ),
        (
            "esail.Event",
            object(
                "Scenario and process event",
                json!({"t_s": num(), "wall_ns": num(), "kind": {"type": "string"},
                "detail": {"type": "string"}}),
            ),
        ),
        (
            "esail.Metrics",
            json!({"$schema": "https://json-schema.org/draft/2020-12/schema",
                   "title": "Final metrics by report key (docs/report.md)", "type": "object",
                   "additionalProperties": opt(num())}),
        ),
    ]
}
