//! Only the run's own processes join its bus: two runs of one scenario on one machine, each
//! under a fresh prefix with a random part, both pass and neither sees the other's samples; a
//! process beyond the run's four (a second controller) is refused with an error naming the
//! service, and so is a process of another user; the run goes on unaffected.

mod support;

use esail_bench::replay::{RunRecord, first_divergence};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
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

/// Runs `command` to its end (60 s hang guard: a process that joined would wait for ever).
fn refused(mut command: Command, who: &str) -> String {
    let mut child = esail_bus::runtime::die_with_parent(&mut command)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let end = Instant::now() + Duration::from_secs(60);
    while child.try_wait().unwrap().is_none() {
        if Instant::now() > end {
            let _ = child.kill();
            panic!("{who} joined the run (still running after 60 s)");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{who} was not refused: {stderr}");
    assert!(
        stderr.contains("esail-controller: error"),
        "{who}: {stderr}"
    );
    stderr
}

/// `setpriv` to run as `nobody`, if this test can (root, the tool installed); else why not.
fn as_nobody(program: &std::path::Path) -> Result<Command, String> {
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        return Err("not root: cannot start a process of another user".into());
    }
    if Command::new("setpriv").arg("--version").output().is_err() {
        return Err("setpriv (util-linux) not installed".into());
    }
    let mut c = Command::new("setpriv");
    c.args(["--reuid=65534", "--regid=65534", "--clear-groups"])
        .arg(program);
    Ok(c)
}

#[test]
fn a_second_controller_and_another_users_process_are_refused_and_the_run_goes_on() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    // Realtime: a known wall time (10 s) to intrude in; control must go on to its end.
    let scenario = write(
        dir.path(),
        "intruded.toml",
        &format!(
            "name = \"intruded\"\nsail = {:?}\nduration-s = 100\nmode = \"realtime\"\nrtf = 10\n\
             [controller]\nlaw = \"spin-rate\"\n[calibration]\nenabled = false\n\
             [[assert]]\nmetric = \"commands.received\"\nmin = 1\nwindow-s = [80, 100]\n\
             [[assert]]\nmetric = \"run.restarts\"\nmax = 0\n",
            small_sail()
        ),
    );
    let out = dir.path().join("out");
    let p = prefix("intruded");
    let bench = bench_cmd()
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(&out)
        .args(["--prefix", &p])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Running: every process joined and the bench said Start (a control tick recorded).
    let record = out.join("run.mcap");
    let started = Instant::now();
    while !std::fs::read(&record)
        .map(|b| esail_bench::record::recover::salvage(&b))
        .is_ok_and(|s| s.per_topic.get("/timing").is_some_and(|&n| n > 0))
    {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "the run never ran"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let controller = bench_exe().parent().unwrap().join("esail-controller");

    let mut second = Command::new(&controller);
    second.args(["--prefix", &p]);
    let stderr = refused(second, "a second controller");
    assert!(
        stderr.contains(&format!("service \"esail/{p}/"))
            && stderr.contains("admits the 4 processes of one run"),
        "{stderr}"
    );

    // iceoryx2 makes a run's files its user's alone: the root directory (/tmp/iceoryx2) is
    // rwxr-x---, the shared-memory segments rw------- (only the 16-byte node-id counter,
    // `*.global_mgmt`, is shared by every user).
    for entry in std::fs::read_dir("/dev/shm").unwrap().flatten() {
        use std::os::unix::fs::MetadataExt;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("iox2") && !name.ends_with(".global_mgmt") {
            let Ok(meta) = entry.metadata() else { continue };
            assert_eq!(meta.mode() & 0o077, 0, "/dev/shm/{name} is open to others");
        }
    }
    match as_nobody(&controller) {
        Ok(mut other_user) => {
            other_user.args(["--prefix", &p]);
            let stderr = refused(other_user, "a process of user nobody");
            println!("a process of user nobody: {stderr}");
        }
        Err(why) => {
            assert!(!in_ci(), "{why} (CI=true: a skipped check fails the run)");
            eprintln!("SKIPPED the other-user check: {why}");
        }
    }

    let run = bench.wait_with_output().unwrap();
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let notes = report(&out)["run"]["notes"].to_string();
    assert!(!notes.contains("crash"), "{notes}");
    assert_nothing_left(&p);
}
