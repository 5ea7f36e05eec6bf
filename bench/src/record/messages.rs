//! What the recorder writes: one compact record per sample, turned into a JSON message with a
//! JSON schema (the MCAP `jsonschema` encoding that Foxglove, the `mcap` CLI and the Python
//! `mcap` library decode).

use crate::metrics::truth::Truth;
use esail_bus::{Command, Estimate, EstimateMethod, MAX_MAIN_TETHERS, PlantState, Vec3};
use schemars::JsonSchema;
use serde::Serialize;
use serde_json::{Value, json};

/// What the recorder keeps of a plant state with the bench's truth (the per-tether lists hold
/// the first `n_main` entries; node positions are not recorded).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "Plant state (decimated) with the bench's truth")]
pub struct StateRecord {
    /// `header.seq`.
    pub seq: u64,
    /// Simulated time, s.
    pub t_s: f64,
    /// Publish time, ns (CLOCK_MONOTONIC): the MCAP publish time, not in the message.
    #[serde(skip)]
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
    pub coning_deg: Vec<f64>,
    /// Remote unit positions relative to the hub, m (S axes).
    pub ru_pos_rel_hub_m: Vec<Vec3>,
    /// Root tension per main tether, N.
    pub tension_main_root_n: Vec<f64>,
    /// Tension per auxiliary tether, N.
    pub tension_aux_n: Vec<f64>,
    /// Applied voltage per tether, V.
    pub voltage_applied_v: Vec<f64>,
    /// Applied remote-unit forces, N (S axes).
    pub ru_force_applied_n: Vec<Vec3>,
    /// Total propulsive force, N (S axes).
    pub thrust_n: Vec3,
    /// Solar-wind speed, m/s.
    pub solar_wind_speed_m_s: f64,
    /// Internal energy, J.
    pub energy_internal_j: f64,
    /// Slack elements.
    pub slack_elements: u32,
    /// Whether the watchdog had replaced the controller's command.
    pub watchdog_active: bool,
    /// Applied hub torque, N·m (S axes).
    pub hub_torque_applied_nm: Vec3,
    /// The rigid hub's attitude and rates (null without a rigid hub).
    pub hub: Option<HubRecord>,
    /// The tether deployment (null for fixed-length tethers).
    pub deployment: Option<DeploymentRecord>,
}

/// What the recorder keeps of a tether deployment (docs/deployment.md).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct DeploymentRecord {
    /// Deployed length per main tether, m.
    pub main_length_m: Vec<f64>,
    /// Unstretched length per auxiliary tether, m (empty without them).
    pub aux_length_m: Vec<f64>,
    /// Deployed elements per main tether.
    pub main_elements: Vec<u32>,
    /// Reel-out speed, m/s.
    pub reel_speed_m_s: f64,
    /// The sail's spin rate (remote units about the total angular momentum), rad/s.
    pub sail_spin_rate_rad_s: f64,
    /// The hub's spin rate (its gyro's z), rad/s.
    pub hub_spin_rate_rad_s: f64,
    /// Wrap angle (hub against the tethers' roots), degrees.
    pub wrap_angle_deg: f64,
    /// Root-element splits so far.
    pub splits: u64,
}

impl DeploymentRecord {
    /// The deployment fields of a state; `None` unless the plant deploys.
    pub fn of(s: &PlantState, n_main: usize) -> Option<Self> {
        (s.deploying == 1).then(|| DeploymentRecord {
            main_length_m: s.deploy_main_length_m[..n_main].to_vec(),
            aux_length_m: if s.deploy_aux_length_m[..n_main].iter().any(|&l| l != 0.0) {
                s.deploy_aux_length_m[..n_main].to_vec()
            } else {
                Vec::new()
            },
            main_elements: s.deploy_main_elements[..n_main].to_vec(),
            reel_speed_m_s: s.deploy_reel_speed_m_s,
            sail_spin_rate_rad_s: s.deploy_sail_spin_rate_rad_s,
            hub_spin_rate_rad_s: s.hub_angular_velocity_hub_rad_s[2],
            wrap_angle_deg: s.deploy_wrap_angle_rad.to_degrees(),
            splits: s.deploy_splits,
        })
    }
}

/// What the recorder keeps of a rigid hub.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct HubRecord {
    /// Hub axis, S axes.
    pub axis: Vec3,
    /// Angular velocity in the hub frame, rad/s.
    pub angular_velocity_hub_rad_s: Vec3,
    /// Nutation, degrees.
    pub nutation_deg: f64,
    /// In-plane libration per main tether, degrees.
    pub libration_deg: Vec<f64>,
    /// Centre of mass relative to the hub, m (S axes).
    pub centre_of_mass_m: Vec3,
    /// Centre of thrust (3.81) relative to the hub, m (S axes).
    pub centre_of_thrust_m: Vec3,
    /// Propulsive disturbance torque (3.83), N·m.
    pub disturbance_torque_nm: Vec3,
    /// Tether-tension torque on the hub (3.84), N·m.
    pub tether_torque_nm: Vec3,
}

impl StateRecord {
    /// The record of a state and its truth.
    pub fn of(s: &PlantState, t: &Truth) -> Self {
        let n = t.n_main.min(MAX_MAIN_TETHERS);
        StateRecord {
            seq: s.header.seq,
            t_s: s.header.sim_time_s,
            publish_ns: s.header.publish_time_ns,
            n_main: n as u32,
            sail_angle_deg: t.sail_angle_deg,
            clock_angle_deg: t.clock_angle_deg,
            spin_rate_rad_s: t.spin_rate_rad_s,
            spin_axis: t.spin_axis.to_array(),
            hub_pos_helio_m: s.hub_pos_helio_m,
            adjacent_dev_max_deg: t.adjacent_dev_max_deg,
            coplanarity_max_m: t.coplanarity_max_m,
            coning_deg: t.coning_deg[..n].to_vec(),
            ru_pos_rel_hub_m: s.ru_pos_rel_hub_m[..n].to_vec(),
            tension_main_root_n: s.tension_main_root_n[..n].to_vec(),
            tension_aux_n: s.tension_aux_n[..n].to_vec(),
            voltage_applied_v: s.voltage_applied_v[..n].to_vec(),
            ru_force_applied_n: s.ru_force_applied_n[..n].to_vec(),
            thrust_n: s.thrust_n,
            solar_wind_speed_m_s: s.solar_wind_speed_m_s,
            energy_internal_j: s.energy_internal_j,
            slack_elements: s.slack_elements,
            watchdog_active: s.watchdog_active != 0,
            hub_torque_applied_nm: s.hub_torque_applied_nm,
            hub: (s.rigid_hub == 1).then(|| HubRecord {
                axis: s.hub_axis,
                angular_velocity_hub_rad_s: s.hub_angular_velocity_hub_rad_s,
                nutation_deg: s.nutation_rad.to_degrees(),
                libration_deg: s.libration_rad[..n]
                    .iter()
                    .map(|l| l.to_degrees())
                    .collect(),
                centre_of_mass_m: s.centre_of_mass_m,
                centre_of_thrust_m: s.centre_of_thrust_m,
                disturbance_torque_nm: s.disturbance_torque_nm,
                tether_torque_nm: s.tether_torque_nm,
            }),
            deployment: DeploymentRecord::of(s, n),
        }
    }
}

/// What the recorder keeps of an estimate.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "Spin-vector estimate")]
pub struct EstimateRecord {
    /// `header.seq`.
    pub seq: u64,
    /// Simulated time of the state estimated, s.
    pub t_s: f64,
    /// `header.seq` of that state.
    pub state_seq: u64,
    /// Whether the estimate is valid.
    pub valid: bool,
    /// Estimated spin axis, S axes.
    pub spin_axis: Vec3,
    /// Sail angle, degrees.
    pub sail_angle_deg: f64,
    /// Clock angle, degrees.
    pub clock_angle_deg: f64,
    /// Spin rate, rad/s.
    pub spin_rate_rad_s: f64,
    /// Euler angles (φ, θ, ψ) of the spin plane in the orbital frame, degrees.
    pub euler_deg: Vec3,
    /// Their rates, rad/s.
    pub euler_rate_rad_s: Vec3,
    /// Coning angle per tether, degrees.
    pub coning_deg: Vec<f64>,
    /// Distance of each remote unit from the spin plane, m.
    pub coplanarity_m: Vec<f64>,
    /// The hub gyro's spin rate, rad/s (null without a rigid hub).
    pub hub_spin_rate_rad_s: Option<f64>,
    /// Nutation against the estimated axis, degrees.
    pub nutation_deg: f64,
    /// Remote units the estimator flagged and left out, 1-based.
    pub flagged_units: Vec<u32>,
    /// How the axis was found (`three-point`, `plane-fit`, `other-triple`,
    /// `plane-fit-without-flagged`, `held`, `not-estimated`).
    pub method: String,
}

impl EstimateRecord {
    /// The record of an estimate.
    pub fn of(e: &Estimate) -> Self {
        let n = (e.n_main as usize).min(MAX_MAIN_TETHERS);
        EstimateRecord {
            seq: e.header.seq,
            t_s: e.header.sim_time_s,
            state_seq: e.source.state_seq,
            valid: e.valid != 0,
            spin_axis: e.spin_axis,
            sail_angle_deg: e.sail_angle_rad.to_degrees(),
            clock_angle_deg: e.clock_angle_rad.to_degrees(),
            spin_rate_rad_s: e.spin_rate_rad_s,
            euler_deg: e.euler_rad.map(f64::to_degrees),
            euler_rate_rad_s: e.euler_rate_rad_s,
            coning_deg: e.coning_rad[..n].iter().map(|c| c.to_degrees()).collect(),
            coplanarity_m: e.coplanarity_m[..n].to_vec(),
            hub_spin_rate_rad_s: (e.hub_rate_valid == 1)
                .then_some(e.hub_angular_velocity_hub_rad_s[2]),
            nutation_deg: e.nutation_rad.to_degrees(),
            flagged_units: (0..n as u32)
                .filter(|i| e.flagged_units & (1u64 << i) != 0)
                .map(|i| i + 1)
                .collect(),
            method: EstimateMethod::try_from(e.method)
                .map_or_else(|bad| bad.to_string(), |m| m.name().to_string()),
        }
    }
}

/// What the recorder keeps of a command.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "Controller command")]
pub struct CommandRecord {
    /// `header.seq`.
    pub seq: u64,
    /// Simulated time of the state answered, s.
    pub t_s: f64,
    /// `header.seq` of that state.
    pub state_seq: u64,
    /// `header.seq` of the estimate the command was computed from.
    pub estimate_seq: u64,
    /// Actuator bits (`esail_bus::actuators`).
    pub actuators: u32,
    /// Remote-unit thrust per tether, N (S axes).
    pub ru_force_n: Vec<Vec3>,
    /// Voltage per tether, V.
    pub voltage_v: Vec<f64>,
    /// Hub torque, N·m (S axes).
    pub hub_torque_nm: Vec3,
    /// Whether the law was at an actuator limit.
    pub saturated: bool,
}

impl CommandRecord {
    /// The record of a command.
    pub fn of(c: &Command) -> Self {
        let n = (c.n_main as usize).min(MAX_MAIN_TETHERS);
        CommandRecord {
            seq: c.header.seq,
            t_s: c.header.sim_time_s,
            state_seq: c.source.state_seq,
            estimate_seq: c.estimate_seq,
            actuators: c.actuators,
            ru_force_n: c.ru_force_n[..n].to_vec(),
            voltage_v: c.voltage_v[..n].to_vec(),
            hub_torque_nm: c.hub_torque_nm,
            saturated: c.saturated != 0,
        }
    }
}

/// Per-tick timing facts from a plant state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "Per-tick timing")]
pub struct TimingRecord {
    /// `header.seq` of the state.
    pub seq: u64,
    /// Simulated time, s.
    pub t_s: f64,
    /// Publish time, ns (CLOCK_MONOTONIC): the MCAP publish time, not in the message.
    #[serde(skip)]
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
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "Scenario and process event")]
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

/// The metrics of one assertion window at a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
pub struct WindowValues {
    /// The window, simulated s.
    pub window_s: [f64; 2],
    /// Its metric values by report key (null where the run gives none yet).
    pub values: std::collections::BTreeMap<String, Option<f64>>,
}

/// The report's values so far, recorded every simulated second so that a killed run's record
/// still holds the report of what it recorded (`esail-bench recover`, docs/reliability.md).
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[schemars(title = "Metrics so far (a checkpoint of the report)")]
pub struct Checkpoint {
    /// Simulated time of the last state seen, s.
    pub t_s: f64,
    /// The whole run's metric values by report key, as `report.json` would hold them now
    /// (null where the run gives none yet).
    pub values: std::collections::BTreeMap<String, Option<f64>>,
    /// Each assertion window's values.
    pub windows: Vec<WindowValues>,
    /// The report's notes so far.
    pub notes: Vec<String>,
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
    /// The metrics so far.
    Checkpoint(Box<Checkpoint>),
}

/// The topics, in channel order.
pub const TOPICS: [&str; 7] = [
    "/state",
    "/estimate",
    "/command",
    "/timing",
    "/events",
    "/metrics",
    "/checkpoint",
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
            RecordMessage::Checkpoint(_) => 6,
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
            RecordMessage::Checkpoint(c) => (sim(c.t_s), 0),
        }
    }

    /// Writes the message as JSON (the form its topic's schema in [`schemas`] describes).
    pub fn write_json(&self, out: &mut Vec<u8>) -> serde_json::Result<()> {
        match self {
            RecordMessage::State(s) => serde_json::to_writer(out, s),
            RecordMessage::Estimate(e) => serde_json::to_writer(out, &EstimateRecord::of(e)),
            RecordMessage::Command(c) => serde_json::to_writer(out, &CommandRecord::of(c)),
            RecordMessage::Timing(t) => serde_json::to_writer(out, t),
            RecordMessage::Event(e) => serde_json::to_writer(out, e),
            RecordMessage::Metrics(v) => serde_json::to_writer(out, v),
            RecordMessage::Checkpoint(c) => serde_json::to_writer(out, c),
        }
    }

    /// The message as a JSON value.
    pub fn to_json(&self) -> Value {
        let mut buf = Vec::new();
        self.write_json(&mut buf).expect("records encode as JSON");
        serde_json::from_slice(&buf).expect("the encoder writes valid JSON")
    }
}

/// The JSON schema of a record type (draft 2020-12), derived from its definition: the field
/// names, types and doc comments (units) are those of the struct, so message and schema
/// cannot drift apart.
fn schema_of<T: JsonSchema>() -> Value {
    serde_json::to_value(schemars::schema_for!(T)).expect("schemas encode as JSON")
}

/// `(schema name, JSON schema)` of each topic of [`TOPICS`].
pub fn schemas() -> [(&'static str, Value); 7] {
    [
        ("esail.State", schema_of::<StateRecord>()),
        ("esail.Estimate", schema_of::<EstimateRecord>()),
        ("esail.Command", schema_of::<CommandRecord>()),
        ("esail.Timing", schema_of::<TimingRecord>()),
        ("esail.Event", schema_of::<EventRecord>()),
        (
            "esail.Metrics",
            json!({"$schema": "https://json-schema.org/draft/2020-12/schema",
                   "title": "Final metrics by report key (docs/report.md)", "type": "object",
                   "additionalProperties": {"anyOf": [{"type": "number"}, {"type": "null"}]}}),
        ),
        ("esail.Checkpoint", schema_of::<Checkpoint>()),
    ]
}
