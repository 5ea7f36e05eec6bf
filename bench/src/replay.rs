//! Reading a run's MCAP record back, with no IO: its metadata, attachments and messages
//! ([`RunRecord`]), what a replay needs from it ([`ReplayPlan`], or why the record cannot be
//! replayed), and the bit-for-bit comparison of two records' plant states, estimates and
//! commands ([`first_divergence`]). `esail-bench replay` and `esail-bench diff` are built on
//! it (docs/replay.md).
//!
//! Messages are compared as the JSON the recorder wrote: serde_json writes an `f64` in its
//! shortest form that reads back to the same bits, so equal text is equal bits.

use serde_json::Value;
use std::collections::BTreeMap;

/// The metadata `record_layout` of records a replay can use.
pub const RECORD_LAYOUT: &str = "esail-record-2";

/// The topics compared, in the order they are checked within a control tick.
pub const COMPARED_TOPICS: [&str; 3] = ["/state", "/estimate", "/command"];

/// A run's record, decoded.
#[derive(Debug, Clone, Default)]
pub struct RunRecord {
    /// The `esail` metadata record.
    pub metadata: BTreeMap<String, String>,
    /// Attachments by name.
    pub attachments: BTreeMap<String, Vec<u8>>,
    /// Messages per topic, in record order, as JSON.
    pub messages: BTreeMap<String, Vec<Value>>,
}

/// Why a record could not be read or replayed.
#[derive(Debug, thiserror::Error)]
pub enum RecordRefusal {
    /// Not a readable MCAP file.
    #[error("not a readable MCAP record: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A message is not JSON.
    #[error("a {topic} message is not JSON: {source}")]
    Json {
        /// Its topic.
        topic: String,
        /// The JSON error.
        #[source]
        source: serde_json::Error,
    },
    /// The record lacks what a replay needs.
    #[error("this record cannot be replayed: {0}")]
    NotEnough(String),
}

impl RunRecord {
    /// Decodes an MCAP file's bytes.
    pub fn parse(bytes: &[u8]) -> Result<RunRecord, RecordRefusal> {
        use mcap::records::Record;
        let mut record = RunRecord::default();
        let mut topics: BTreeMap<u16, String> = BTreeMap::new();
        for item in mcap::read::ChunkFlattener::new(bytes)? {
            match item? {
                Record::Channel(c) => {
                    topics.insert(c.id, c.topic.clone());
                }
                Record::Metadata(m) if m.name == "esail" => record.metadata = m.metadata,
                Record::Attachment { header, data, .. } => {
                    record.attachments.insert(header.name, data.into_owned());
                }
                Record::Message { header, data } => {
                    let topic = topics.get(&header.channel_id).cloned().unwrap_or_default();
                    let value =
                        serde_json::from_slice(&data).map_err(|source| RecordRefusal::Json {
                            topic: topic.clone(),
                            source,
                        })?;
                    record.messages.entry(topic).or_default().push(value);
                }
                _ => {}
            }
        }
        Ok(record)
    }

    /// The messages of `topic` (empty when none).
    pub fn topic(&self, topic: &str) -> &[Value] {
        self.messages.get(topic).map_or(&[], Vec::as_slice)
    }

    /// An attachment as text.
    pub fn text(&self, name: &str) -> Option<String> {
        self.attachments
            .get(name)
            .map(|b| String::from_utf8_lossy(b).into_owned())
    }

    /// The final metric `key` (the `/metrics` message).
    pub fn metric(&self, key: &str) -> Option<f64> {
        self.topic("/metrics").last()?.get(key)?.as_f64()
    }
}

/// What a replay hands the processes, taken from a record.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayPlan {
    /// The scenario text.
    pub scenario: String,
    /// The sail text.
    pub sail: String,
    /// The law config text, if the run had one.
    pub law: Option<String>,
    /// The applied-command schedule (`esail-plant run --forced-schedule`).
    pub schedule: String,
    /// State sequence numbers the estimator answered (`esail-estimator --answer-only`).
    pub estimator_answers: Vec<u64>,
    /// Estimate sequence numbers the controller answered (`esail-controller --answer-only`).
    pub controller_answers: Vec<u64>,
    /// How the recorded run realised the timing faults of the `state` and `estimate` streams
    /// (metadata `receiver_faults`), which decides how they are replayed.
    pub receiver_faults: ReceiverFaults,
}

/// How a run realised the timing faults on the streams the estimator and the controller
/// receive (`state`, `estimate`): metadata `receiver_faults` of its record.
///
/// In whole control ticks (lockstep) every decision is a function of the seed, the sample's
/// seq and its simulated time, so a replay realises the windows again, and the answer lists
/// name the inputs each process *received* (a hold or a stale hand answers an input with
/// other data, or with the last answer again). In wall time (realtime) they cannot be
/// realised again; there the record's answers say which input each answer was computed from
/// (a stale hand: the previous one again), so a replay hands exactly those, in that order
/// and multiplicity, and realises no window ([`ReceiverFaults::AnswerLists`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReceiverFaults {
    /// In simulated ticks (a lockstep run): `ticks`.
    Ticks,
    /// In wall time (a realtime run): `wall-time`.
    WallTime,
    /// Not realised: a replay of a realtime record, their effect taken from its answers:
    /// `answer-lists`.
    AnswerLists,
}

impl ReceiverFaults {
    /// The metadata value.
    pub fn as_str(self) -> &'static str {
        match self {
            ReceiverFaults::Ticks => "ticks",
            ReceiverFaults::WallTime => "wall-time",
            ReceiverFaults::AnswerLists => "answer-lists",
        }
    }

    /// What a record's metadata says: `receiver_faults`, or for records written before it
    /// the timing mode (`mode`).
    pub fn of_record(metadata: &BTreeMap<String, String>) -> Option<ReceiverFaults> {
        match metadata
            .get("receiver_faults")
            .or_else(|| metadata.get("mode"))?
            .as_str()
        {
            "ticks" | "lockstep" => Some(ReceiverFaults::Ticks),
            "wall-time" | "realtime" => Some(ReceiverFaults::WallTime),
            "answer-lists" => Some(ReceiverFaults::AnswerLists),
            _ => None,
        }
    }

    /// True when a replay realises the windows again (their decisions are reproducible).
    pub fn realised_again(self) -> bool {
        self == ReceiverFaults::Ticks
    }
}

fn u64_field(v: &Value, key: &str) -> Option<u64> {
    v.get(key)?.as_u64()
}

/// The `seq` fields of `messages` run 0, 1, 2, ... (nothing was lost between the process
/// and the recorder); the first gap otherwise.
fn first_gap(messages: &[Value]) -> Option<(u64, u64)> {
    messages.iter().enumerate().find_map(|(i, m)| {
        let seq = u64_field(m, "seq").unwrap_or(u64::MAX);
        (seq != i as u64).then_some((i as u64, seq))
    })
}

impl ReplayPlan {
    /// What a replay of `record` needs, or why it cannot be replayed: an older layout, states
    /// decimated, messages lost by the recorder or between a process and the recorder, a
    /// restarted process, an incomplete run.
    pub fn from_record(record: &RunRecord) -> Result<ReplayPlan, RecordRefusal> {
        let refuse = |m: String| Err(RecordRefusal::NotEnough(m));
        match record.metadata.get("record_layout") {
            Some(layout) if layout == RECORD_LAYOUT => {}
            Some(other) => {
                return refuse(format!(
                    "record layout {other:?}, this esail-bench replays {RECORD_LAYOUT:?}"
                ));
            }
            None => {
                return refuse(format!(
                    "it has no record_layout metadata (recorded before {RECORD_LAYOUT}: no \
                     schedule, scenario or sail attached)"
                ));
            }
        }
        if let Some(every) = record.metadata.get("state_every")
            && every != "1"
        {
            return refuse(format!(
                "its states are decimated (record.state-every = {every}); a replay compares \
                 every state: record with state-every = 1"
            ));
        }
        let attached = |name: &str| {
            record
                .text(name)
                .ok_or_else(|| RecordRefusal::NotEnough(format!("no {name} attachment")))
        };
        let schedule = attached("schedule.txt")?;
        let parsed = esail_plant::applied::AppliedSchedule::parse(&schedule, "schedule.txt")
            .map_err(|e| RecordRefusal::NotEnough(format!("a bad schedule: {e}")))?;
        if !parsed.complete() {
            return refuse("the run did not reach its end (the schedule has no `end`)".into());
        }
        if let Some(dropped) = record.metric("record.dropped")
            && dropped > 0.0
        {
            return refuse(format!(
                "the recorder dropped {dropped} messages (record.dropped): it could not keep up"
            ));
        }
        if let Some(restart) = record.topic("/events").iter().find(|e| {
            matches!(
                e.get("kind").and_then(Value::as_str),
                Some("restart" | "timeline-resent")
            )
        }) {
            return refuse(format!(
                "a process was restarted ({}): a replay does not restart processes yet",
                restart.get("detail").and_then(Value::as_str).unwrap_or("")
            ));
        }
        let states = record.topic("/state");
        if states.len() != parsed.entries.len() {
            return refuse(format!(
                "{} states recorded for {} control ticks",
                states.len(),
                parsed.entries.len()
            ));
        }
        for topic in COMPARED_TOPICS {
            if let Some((i, seq)) = first_gap(record.topic(topic)) {
                return refuse(format!(
                    "{topic} message {i} has seq {seq}: samples were lost before the recorder"
                ));
            }
        }
        let Some(receiver_faults) = ReceiverFaults::of_record(&record.metadata) else {
            return refuse(format!(
                "metadata receiver_faults / mode is {:?}: not a mode this esail-bench knows",
                record
                    .metadata
                    .get("receiver_faults")
                    .or_else(|| record.metadata.get("mode"))
            ));
        };
        let answers = |topic: &str, key: &str| -> Vec<u64> {
            record
                .topic(topic)
                .iter()
                .filter_map(|m| u64_field(m, key))
                .collect()
        };
        // An estimate's `state_seq` is the state it answers: in lockstep the one received (a
        // stale or held input answered with older data keeps its own tick), otherwise the
        // one it was computed from. A command's `estimate_seq` is always the estimate it was
        // computed from; in lockstep the estimate received is the one of its tick.
        let controller_answers = if receiver_faults.realised_again() {
            let estimate_of_tick: BTreeMap<u64, u64> = record
                .topic("/estimate")
                .iter()
                .filter_map(|e| Some((u64_field(e, "state_seq")?, u64_field(e, "seq")?)))
                .collect();
            let mut received = Vec::new();
            for c in record.topic("/command") {
                let tick = u64_field(c, "state_seq").unwrap_or(u64::MAX);
                match estimate_of_tick.get(&tick) {
                    Some(seq) => received.push(*seq),
                    None => {
                        return refuse(format!(
                            "the command answering state {tick} has no estimate of that tick"
                        ));
                    }
                }
            }
            received
        } else {
            answers("/command", "estimate_seq")
        };
        Ok(ReplayPlan {
            scenario: attached("scenario.toml")?,
            sail: attached("sail.toml")?,
            law: record.text("law.toml"),
            schedule,
            estimator_answers: answers("/estimate", "state_seq"),
            controller_answers,
            receiver_faults,
        })
    }
}

/// The first place two records differ.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Divergence {
    /// Control tick (the state sequence number the message belongs to).
    pub tick: u64,
    /// Simulated time of that tick, s.
    pub t_s: f64,
    /// Topic.
    pub topic: &'static str,
    /// Field path (`voltage_v[3]`), or `(message)` when one side has none.
    pub field: String,
    /// The value in the first record (JSON; `missing` when absent).
    pub first: String,
    /// The value in the second.
    pub second: String,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "control tick {} (t = {} s), {} field {}: recorded {}, replayed {}",
            self.tick, self.t_s, self.topic, self.field, self.first, self.second
        )
    }
}

/// The control tick a message belongs to: a state's `seq`, an estimate's or a command's
/// `state_seq`.
fn tick_of(topic: &str, m: &Value) -> Option<u64> {
    u64_field(
        m,
        if topic == "/state" {
            "seq"
        } else {
            "state_seq"
        },
    )
}

/// The first differing field of two JSON values, as (path, a, b).
fn first_difference(path: &str, a: &Value, b: &Value) -> Option<(String, String, String)> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| {
                let sub = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => first_difference(&sub, p, q),
                    (p, q) => Some((sub, show(p), show(q))),
                }
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (p, q))| first_difference(&format!("{path}[{i}]"), p, q)),
        _ if a == b => None,
        _ => Some((path.to_string(), a.to_string(), b.to_string())),
    }
}

fn show(v: Option<&Value>) -> String {
    v.map_or_else(|| "missing".into(), Value::to_string)
}

/// Per compared topic, its messages by control tick.
fn by_tick(record: &RunRecord, topic: &str) -> BTreeMap<u64, Vec<Value>> {
    let mut map: BTreeMap<u64, Vec<Value>> = BTreeMap::new();
    for m in record.topic(topic) {
        if let Some(tick) = tick_of(topic, m) {
            map.entry(tick).or_default().push(m.clone());
        }
    }
    map
}

/// The first divergence per compared topic (in [`COMPARED_TOPICS`] order), `None` where the
/// topic is identical in both records.
pub fn divergences(a: &RunRecord, b: &RunRecord) -> [Option<Divergence>; 3] {
    COMPARED_TOPICS.map(|topic| {
        let (x, y) = (by_tick(a, topic), by_tick(b, topic));
        let mut ticks: Vec<u64> = x.keys().chain(y.keys()).copied().collect();
        ticks.sort_unstable();
        ticks.dedup();
        ticks.into_iter().find_map(|tick| {
            let empty = Vec::new();
            let (p, q) = (
                x.get(&tick).unwrap_or(&empty),
                y.get(&tick).unwrap_or(&empty),
            );
            let t_s = p
                .iter()
                .chain(q)
                .find_map(|m| m.get("t_s")?.as_f64())
                .unwrap_or(f64::NAN);
            let found = if p.len() != q.len() {
                Some((
                    "(message)".to_string(),
                    format!("{} message(s)", p.len()),
                    format!("{} message(s)", q.len()),
                ))
            } else {
                p.iter()
                    .zip(q)
                    .find_map(|(m, n)| first_difference("", m, n))
            };
            found.map(|(field, first, second)| Divergence {
                tick,
                t_s,
                topic,
                field,
                first,
                second,
            })
        })
    })
}

/// The earliest divergence of two records over every compared topic (the lowest control
/// tick; within a tick, state before estimate before command), `None` when identical.
pub fn first_divergence(a: &RunRecord, b: &RunRecord) -> Option<Divergence> {
    divergences(a, b)
        .into_iter()
        .flatten()
        .min_by_key(|d| (d.tick, COMPARED_TOPICS.iter().position(|t| *t == d.topic)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn record(commands: Vec<Value>) -> RunRecord {
        let mut r = RunRecord::default();
        r.messages.insert("/command".into(), commands);
        r
    }

    #[test]
    fn the_first_changed_field_is_named_with_both_values() {
        let a = record(vec![
            json!({"seq": 0, "state_seq": 0, "t_s": 0.0, "voltage_v": [1.0, 2.0]}),
            json!({"seq": 1, "state_seq": 1, "t_s": 0.1, "voltage_v": [1.0, 2.0]}),
        ]);
        let mut b = a.clone();
        b.messages.get_mut("/command").unwrap()[1]["voltage_v"][1] = json!(2.0000000000000004);
        assert_eq!(first_divergence(&a, &a), None);
        let d = first_divergence(&a, &b).unwrap();
        assert_eq!(
            (d.tick, d.topic, d.field.as_str()),
            (1, "/command", "voltage_v[1]")
        );
        assert_eq!(
            (d.first.as_str(), d.second.as_str()),
            ("2.0", "2.0000000000000004")
        );
    }

    #[test]
    fn a_missing_message_is_a_divergence() {
        let a = record(vec![json!({"seq": 0, "state_seq": 0, "t_s": 0.0})]);
        let b = record(vec![]);
        let d = first_divergence(&a, &b).unwrap();
        assert_eq!((d.tick, d.field.as_str()), (0, "(message)"));
    }

    /// A replayable record of four ticks in `mode` whose controller answered tick 2 with
    /// estimate 1 again (a stale hand in lockstep, or in realtime the answer to estimate 1
    /// repeated; there the tick is the data's).
    fn stale_record(mode: &str) -> RunRecord {
        let mut r = RunRecord::default();
        for (k, v) in [
            ("record_layout", RECORD_LAYOUT),
            ("state_every", "1"),
            ("mode", mode),
        ] {
            r.metadata.insert(k.into(), v.into());
        }
        for (name, text) in [
            ("schedule.txt", "0 0 safe\n1 0 0\n2 0 1\n3 0 end\n"),
            ("scenario.toml", "name = \"x\""),
            ("sail.toml", ""),
        ] {
            r.attachments.insert(name.into(), text.as_bytes().to_vec());
        }
        let tick = |k: u64| if mode == "lockstep" { k } else { k.min(1) };
        r.messages.insert(
            "/state".into(),
            (0..4)
                .map(|k| json!({"seq": k, "t_s": 0.1 * k as f64}))
                .collect(),
        );
        r.messages.insert(
            "/estimate".into(),
            (0..4).map(|k| json!({"seq": k, "state_seq": k})).collect(),
        );
        r.messages.insert(
            "/command".into(),
            [(0, 0), (1, 1), (2, 1), (3, 3)]
                .map(|(k, e)| json!({"seq": k, "state_seq": tick(k), "estimate_seq": e}))
                .into(),
        );
        r
    }

    #[test]
    fn answer_lists_name_the_inputs_received_in_lockstep_and_computed_from_in_realtime() {
        let plan = ReplayPlan::from_record(&stale_record("lockstep")).unwrap();
        assert_eq!(plan.receiver_faults, ReceiverFaults::Ticks);
        assert_eq!(
            plan.controller_answers,
            [0, 1, 2, 3],
            "the estimates received"
        );
        let plan = ReplayPlan::from_record(&stale_record("realtime")).unwrap();
        assert_eq!(plan.receiver_faults, ReceiverFaults::WallTime);
        assert_eq!(
            plan.controller_answers,
            [0, 1, 1, 3],
            "estimate 1 answered twice"
        );
        let mut r = stale_record("lockstep");
        r.metadata
            .insert("receiver_faults".into(), "answer-lists".into());
        let plan = ReplayPlan::from_record(&r).unwrap();
        assert_eq!(
            plan.controller_answers,
            [0, 1, 1, 3],
            "a replay's own record"
        );
        r.metadata
            .insert("receiver_faults".into(), "sometimes".into());
        let e = ReplayPlan::from_record(&r).unwrap_err().to_string();
        assert!(e.contains("\"sometimes\""), "{e}");
    }

    #[test]
    fn a_record_without_layout_or_with_decimated_states_is_refused() {
        let r = RunRecord::default();
        let e = ReplayPlan::from_record(&r).unwrap_err().to_string();
        assert!(e.contains("no record_layout metadata"), "{e}");
        let mut r = RunRecord::default();
        r.metadata
            .insert("record_layout".into(), RECORD_LAYOUT.into());
        r.metadata.insert("state_every".into(), "10".into());
        let e = ReplayPlan::from_record(&r).unwrap_err().to_string();
        assert!(e.contains("decimated (record.state-every = 10)"), "{e}");
    }
}
