//! An independent reader (the Python `mcap` package) decodes what the recorder writes.
//! Skipped, with a message saying why, when python3 or its `mcap` package is absent; under
//! `CI=true` that fails instead (`.ci/run` sets it and installs the package:
//! `python3 -m pip install mcap zstandard lz4`).

use esail_bench::metrics::truth::{Truth, synthetic_state};
use esail_bench::record::{EventRecord, RecordMessage, Recorder, RecorderOptions, StateRecord};
use glam::DVec3;

mod support;
use support::decode_with_python;

#[test]
fn python_mcap_decodes_every_channel_of_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut options = RecorderOptions::lossless();
    options
        .metadata
        .insert("scenario".into(), "synthetic".into());
    let mut rec = Recorder::spawn(std::fs::File::create(&path).unwrap(), options).unwrap();
    for k in 0..500u64 {
        let mut s = synthetic_state(12, 1e4, DVec3::X, 0.004, 0.2, DVec3::new(1.5e11, 0.0, 0.0));
        s.header.seq = k;
        s.header.sim_time_s = k as f64 * 0.1;
        s.last_command = esail_bus::CommandTiming::NONE;
        s.active_command_state_seq = u64::MAX;
        rec.record(RecordMessage::State(Box::new(StateRecord::of(
            &s,
            &Truth::of(&s),
        ))));
        let mut c = esail_bus::Command::zeroed();
        c.header.seq = k;
        c.header.sim_time_s = k as f64 * 0.1;
        c.n_main = 12;
        c.voltage_v[..12].fill(20e3);
        rec.record(RecordMessage::Command(Box::new(c)));
    }
    rec.record(RecordMessage::Event(EventRecord {
        t_s: 10.0,
        wall_ns: 1,
        kind: "kill".into(),
        detail: "controller".into(),
    }));
    rec.finish().unwrap();
    let Some(d) = decode_with_python(&path) else {
        return;
    };
    assert_eq!(d["counts"]["/state"], 500);
    assert_eq!(d["counts"]["/command"], 500);
    assert_eq!(d["counts"]["/events"], 1);
    assert_eq!(
        d["encodings"]["/state"],
        serde_json::json!(["jsonschema", "json"])
    );
    assert_eq!(d["log_time_ordered"]["/state"], true);
    assert_eq!(d["compression"], serde_json::json!(["zstd"]));
    assert_eq!(d["first"]["/command"]["voltage_v"][11], 20e3);
    assert!((d["first"]["/state"]["coning_deg"][5].as_f64().unwrap() - 0.2).abs() < 1e-9);
    assert_eq!(d["metadata"]["esail"]["scenario"], "synthetic");
}
