//! Only the run's own processes join its bus: two runs of one scenario on one machine, each
//! under a fresh prefix with a random part, both pass and neither sees the other's samples.

mod support;

use esail_bench::replay::{RunRecord, first_divergence};
use std::process::Stdio;
use support::*;

#[test]
fn two_concurrent_runs_of_one_scenario_never_meet() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let scenario = write(
        dir.path(),
        "twins.toml",
        &format!(
            "name = \"twins\"\nsail = {:?}\nduration-s = 30\n[controller]\nlaw = \"spin-rate\"\n\
             [calibration]\nenabled = false\n",
            small_sail()
        ),
    );
    // No --prefix: each run makes its own.
    let runs: Vec<_> = ["a", "b"]
        .iter()
        .map(|name| {
            let out = dir.path().join(name);
            let child = bench_cmd()
                .args(["run", scenario.to_str().unwrap(), "--out"])
                .arg(&out)
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            (out, child)
        })
        .collect();
    let mut records = Vec::new();
    let mut prefixes = Vec::new();
    for (out, child) in runs {
        let result = child.wait_with_output().unwrap();
        assert_eq!(result.status.code(), Some(0), "{}", text(&result));
        let report = report(&out);
        let p = report["run"]["prefix"].as_str().unwrap().to_string();
        // The pid of the bench and 16 hex digits of randomness.
        let random = p.rsplit('-').next().unwrap();
        assert!(
            random.len() == 16 && random.chars().all(|c| c.is_ascii_hexdigit()),
            "{p}"
        );
        assert_nothing_left(&p);
        prefixes.push(p);
        let bytes = std::fs::read(out.join("run.mcap")).unwrap();
        records.push(RunRecord::parse(&bytes).unwrap());
    }
    assert_ne!(prefixes[0], prefixes[1]);
    // Each record holds exactly one plant's states, estimates and commands: every tick once,
    // in order (a sample of the other run would repeat or reorder a sequence number)...
    for (record, p) in records.iter().zip(&prefixes) {
        for topic in ["/timing", "/estimate", "/command"] {
            let seqs: Vec<u64> = record
                .topic(topic)
                .iter()
                .map(|m| m["seq"].as_u64().unwrap())
                .collect();
            assert_eq!(seqs, (0..301).collect::<Vec<_>>(), "{p} {topic}");
        }
    }
    // ...and, lockstep being deterministic, the same ones bit for bit as the other run's.
    assert!(first_divergence(&records[0], &records[1]).is_none());
}
