//! The recorder writes a valid, complete MCAP file (read back with the `mcap` crate's reader;
//! bench/tests/mcap_python.rs decodes one with an independent reader).

use super::*;
use crate::metrics::truth::{Truth, synthetic_state};
use esail_bus::{Command, Estimate};
use glam::DVec3;

fn sample_messages(n: u64) -> Vec<RecordMessage> {
    let mut out = Vec::new();
    for k in 0..n {
        let mut s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.1, DVec3::new(1.5e11, 0.0, 0.0));
        s.header.seq = k;
        s.header.sim_time_s = k as f64 * 0.1;
        s.active_command_state_seq = u64::MAX;
        s.last_command = esail_bus::CommandTiming::NONE;
        let t = Truth::of(&s);
        out.push(RecordMessage::State(Box::new(StateRecord::of(&s, &t))));
        out.push(RecordMessage::Timing(TimingRecord::of(&s)));
        let mut e = Estimate::zeroed();
        e.header.seq = k;
        e.header.sim_time_s = k as f64 * 0.1;
        e.n_main = 12;
        out.push(RecordMessage::Estimate(Box::new(e)));
        let mut c = Command::zeroed();
        c.header.seq = k;
        c.header.sim_time_s = k as f64 * 0.1;
        c.n_main = 12;
        out.push(RecordMessage::Command(Box::new(c)));
    }
    out.push(RecordMessage::Event(EventRecord {
        t_s: 0.5,
        wall_ns: 7,
        kind: "setpoint".into(),
        detail: "α = 10°".into(),
    }));
    out.push(RecordMessage::Metrics(
        serde_json::json!({"run.sim_time_s": 1.0}),
    ));
    out
}

fn read_back(path: &std::path::Path) -> BTreeMap<String, Vec<serde_json::Value>> {
    let bytes = std::fs::read(path).unwrap();
    let mut by_topic: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    for msg in mcap::MessageStream::new(&bytes).unwrap() {
        let msg = msg.unwrap();
        assert_eq!(msg.channel.message_encoding, "json");
        let schema = msg.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        let value: serde_json::Value = serde_json::from_slice(&msg.data).unwrap();
        by_topic
            .entry(msg.channel.topic.clone())
            .or_default()
            .push(value);
    }
    by_topic
}

#[test]
fn lossless_recorder_writes_every_message_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let file = std::fs::File::create(&path).unwrap();
    let mut options = RecorderOptions::lossless();
    options.capacity = 8;
    let mut rec = Recorder::spawn(std::io::BufWriter::new(file), options).unwrap();
    let msgs = sample_messages(300);
    let n = msgs.len() as u64;
    for m in msgs {
        rec.record(m);
    }
    let summary = rec.finish().unwrap();
    assert_eq!(
        summary,
        RecordSummary {
            messages: n,
            dropped: 0
        }
    );
    let topics = read_back(&path);
    for topic in ["/state", "/timing", "/estimate", "/command"] {
        let seqs: Vec<u64> = topics[topic]
            .iter()
            .map(|v| v["seq"].as_u64().unwrap())
            .collect();
        assert_eq!(seqs, (0..300).collect::<Vec<_>>(), "{topic}");
    }
    let state = &topics["/state"][3];
    assert_eq!(state["ru_pos_rel_hub_m"].as_array().unwrap().len(), 12);
    assert!((state["coning_deg"][0].as_f64().unwrap() - 0.1).abs() < 1e-9);
    assert_eq!(topics["/events"][0]["kind"], "setpoint");
    assert_eq!(topics["/metrics"][0]["run.sim_time_s"], 1.0);
}

#[test]
fn lossy_recorder_counts_what_it_drops() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let file = std::fs::File::create(&path).unwrap();
    let options = RecorderOptions {
        capacity: 1,
        lossless: false,
        ..RecorderOptions::lossless()
    };
    let mut rec = Recorder::spawn(file, options).unwrap();
    let msgs = sample_messages(2000);
    let n = msgs.len() as u64;
    for m in msgs {
        rec.record(m);
    }
    let summary = rec.finish().unwrap();
    assert_eq!(summary.messages + summary.dropped, n);
    let written: usize = read_back(&path).values().map(Vec::len).sum();
    assert_eq!(written as u64, summary.messages);
}

#[test]
fn a_recorder_dropped_without_finish_still_leaves_a_readable_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    {
        let file = std::fs::File::create(&path).unwrap();
        let mut rec = Recorder::spawn(file, RecorderOptions::lossless()).unwrap();
        for m in sample_messages(10) {
            rec.record(m);
        }
    }
    let topics = read_back(&path);
    assert_eq!(topics["/state"].len(), 10);
}

/// The property names a schema object lists, following a `$ref` into `$defs` and the
/// nullable forms (`anyOf` / a `type` list) schemars writes for an `Option`.
fn schema_properties<'a>(
    root: &'a serde_json::Value,
    node: &'a serde_json::Value,
) -> Vec<(&'a str, &'a serde_json::Value)> {
    if let Some(r) = node.get("$ref").and_then(|r| r.as_str()) {
        let name = r.rsplit('/').next().unwrap();
        return schema_properties(root, &root["$defs"][name]);
    }
    if let Some(any) = node.get("anyOf").and_then(|a| a.as_array()) {
        return any
            .iter()
            .flat_map(|n| schema_properties(root, n))
            .collect();
    }
    node.get("properties")
        .and_then(|p| p.as_object())
        .map(|p| p.iter().map(|(k, v)| (k.as_str(), v)).collect())
        .unwrap_or_default()
}

/// Every key a message carries is in its schema and every schema property is in the message,
/// recursively through objects (the derived schema and the encoder come from one struct; this
/// catches a `serde(skip)` or rename on one side only).
fn assert_message_matches_schema(
    topic: &str,
    root: &serde_json::Value,
    node: &serde_json::Value,
    message: &serde_json::Value,
) {
    let object = message
        .as_object()
        .unwrap_or_else(|| panic!("{topic}: not an object"));
    let props = schema_properties(root, node);
    let mut listed: Vec<&str> = props.iter().map(|(k, _)| *k).collect();
    let mut carried: Vec<&str> = object.keys().map(String::as_str).collect();
    listed.sort_unstable();
    carried.sort_unstable();
    assert_eq!(
        listed, carried,
        "{topic}: schema properties vs message keys"
    );
    for (key, sub) in props {
        if object[key].is_object() {
            assert_message_matches_schema(&format!("{topic}.{key}"), root, sub, &object[key]);
        }
    }
}

#[test]
fn every_message_carries_exactly_the_fields_its_schema_lists() {
    let mut s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.1, DVec3::new(1.5e11, 0.0, 0.0));
    s.rigid_hub = 1;
    s.last_command = esail_bus::CommandTiming::NONE;
    let mut e = Estimate::zeroed();
    e.n_main = 12;
    e.hub_rate_valid = 1;
    let mut c = Command::zeroed();
    c.n_main = 12;
    let messages = [
        RecordMessage::State(Box::new(StateRecord::of(&s, &Truth::of(&s)))),
        RecordMessage::Estimate(Box::new(e)),
        RecordMessage::Command(Box::new(c)),
        RecordMessage::Timing(TimingRecord::of(&s)),
        RecordMessage::Event(EventRecord {
            t_s: 0.5,
            wall_ns: 7,
            kind: "setpoint".into(),
            detail: String::new(),
        }),
    ];
    let schemas = schemas();
    for message in &messages {
        let (name, schema) = &schemas[message.topic_index()];
        let json = message.to_json();
        assert!(json["hub"].is_object() || *name != "esail.State", "{json}");
        assert_message_matches_schema(name, schema, schema, &json);
        assert_eq!(
            schema["$schema"], "https://json-schema.org/draft/2020-12/schema",
            "{name}"
        );
    }
}

/// What a SIGKILL would leave: the file as the running recorder has written it so far (the
/// page cache survives the process), read while the recorder still holds it open.
fn salvage_while_running(path: &std::path::Path, expect_at_least: u64) -> recover::Salvaged {
    let end = std::time::Instant::now() + std::time::Duration::from_secs(30);
    loop {
        let s = recover::salvage(&std::fs::read(path).unwrap());
        if s.messages >= expect_at_least || std::time::Instant::now() > end {
            return s;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

#[test]
fn a_running_recorder_has_every_message_but_the_open_chunk_in_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let file = std::fs::File::create(&path).unwrap();
    let rec = Recorder::spawn(std::io::BufWriter::new(file), RecorderOptions::lossless());
    let mut rec = rec.unwrap();
    // 10 s of simulated time at 10 ticks per s: four small messages a tick (~3 KiB a second,
    // so the time bound closes the chunks, not the size bound).
    let mut msgs = sample_messages(100);
    msgs.retain(|m| m.topic_index() < 4);
    let before_last_second = msgs
        .iter()
        .position(|m| m.times_ns().0 >= 9_000_000_000)
        .unwrap() as u64;
    for m in msgs {
        rec.record(m);
    }
    let s = salvage_while_running(&path, before_last_second);
    assert!(
        s.messages >= before_last_second,
        "{} of the {before_last_second} messages before the last simulated second are in the \
         file ({:?})",
        s.messages,
        s.cut
    );
    assert!(
        s.cut.is_some(),
        "the file of a running recorder has no footer yet"
    );
    let metadata = s.metadata();
    assert!(metadata.is_empty(), "no metadata was given: {metadata:?}");
    // The salvaged messages rewrite into a file a seeking reader opens, with every message.
    let mut out = std::io::Cursor::new(Vec::new());
    recover::write_salvaged(&s, &mut out).unwrap();
    let summary = mcap::read::Summary::read(out.get_ref()).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().message_count, s.messages);
    assert!(!summary.chunk_indexes.is_empty());
    rec.finish().unwrap();
}

#[test]
fn the_size_bound_closes_a_chunk_within_a_simulated_second() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let file = std::fs::File::create(&path).unwrap();
    let mut options = RecorderOptions::lossless();
    options.flush_bytes = 4 << 10;
    let mut rec = Recorder::spawn(file, options).unwrap();
    // Everything at one simulated time: only the size bound can close the chunks.
    let mut msgs = sample_messages(60);
    msgs.retain(|m| m.topic_index() == 0);
    let n = msgs.len() as u64;
    let one_state = msgs[0].to_json().to_string().len() as u64;
    for m in msgs {
        let RecordMessage::State(mut s) = m else {
            unreachable!()
        };
        s.t_s = 0.0;
        rec.record(RecordMessage::State(s));
    }
    // The bench's loop hands the last, partial batch over once it is BATCH_MAX_AGE old.
    std::thread::sleep(super::BATCH_MAX_AGE);
    rec.flush_stale();
    // At most the 4 KiB open chunk (and one message past it) is outside the file.
    let expect = n - (4 << 10) / one_state - 1;
    let s = salvage_while_running(&path, expect);
    assert!(s.messages >= expect, "{} of {n} in the file", s.messages);
    rec.finish().unwrap();
    let whole = recover::salvage(&std::fs::read(&path).unwrap());
    assert_eq!((whole.messages, whole.cut), (n, None));
}

/// The recorder's cost of the flush policy: messages per second of the recorder thread and
/// the file size, with the default bounds and with 1 MiB chunks closed by size only (the
/// policy before). A measurement, not a test:
/// `cargo test --release -p esail-bench --lib record::tests::flush_cost -- --ignored --nocapture`.
#[test]
#[ignore]
fn flush_cost() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes, sim_ns) in [
        ("64 KiB or 1 s", FLUSH_BYTES, FLUSH_SIM_NS),
        ("1 MiB only", 1 << 20, u64::MAX),
    ] {
        let path = dir.path().join("run.mcap");
        let file = std::fs::File::create(&path).unwrap();
        let mut options = RecorderOptions::lossless();
        options.flush_bytes = bytes;
        options.flush_sim_ns = sim_ns;
        // A quickstart's worth: 6000 ticks, a state every 10.
        let msgs: Vec<_> = sample_messages(6000)
            .into_iter()
            .enumerate()
            .filter(|(i, m)| m.topic_index() != 0 || (i / 4) % 10 == 0)
            .map(|(_, m)| m)
            .collect();
        let n = msgs.len();
        let started = std::time::Instant::now();
        let mut rec = Recorder::spawn(std::io::BufWriter::new(file), options).unwrap();
        for m in msgs {
            rec.record(m);
        }
        rec.finish().unwrap();
        let s = started.elapsed().as_secs_f64();
        let size = std::fs::metadata(&path).unwrap().len();
        let chunks = mcap::read::Summary::read(&std::fs::read(&path).unwrap())
            .unwrap()
            .unwrap()
            .chunk_indexes
            .len();
        println!(
            "{name:>14}: {n} messages in {:.1} ms ({:.2} µs a message), {chunks} chunks, {} KiB",
            s * 1e3,
            s * 1e6 / n as f64,
            size >> 10
        );
    }
}
