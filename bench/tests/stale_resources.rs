//! Stale resources: at its start a run removes what dead iceoryx2 nodes left (of any run,
//! through iceoryx2's dead-node API), says so in its report's notes, and never touches the
//! resources of a run alive at the same time.
//!
//! Any process that creates a node, opens a service or ends removes dead nodes too (iceoryx2's
//! defaults), so the live run is a realtime one (it lasts a known wall time and neither ends
//! nor joins while the victim is dead) and is running before the victim is killed.
//!
//! The test runs in an iceoryx2 root of its own (`config/iceoryx2.toml` in its working
//! directory, which the bench and its children inherit): every process of the machine removes
//! dead nodes when it creates one, so in the shared root another test's process could remove
//! the dead node before the run under test does.

mod support;

use esail_bus::connect::run_resources;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
use support::*;

fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let end = Instant::now() + Duration::from_secs(120);
    while !done() {
        assert!(Instant::now() < end, "timed out waiting until {what}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// `esail-bench run` in `cwd` (the isolated iceoryx2 root), output in `out`.
fn bench_in(
    cwd: &std::path::Path,
    scenario: &std::path::Path,
    out: &std::path::Path,
    p: &str,
) -> Child {
    esail_bus::runtime::die_with_parent(&mut Command::new(bench_exe()))
        .current_dir(cwd)
        .env("ESAIL_BIN_DIR", bench_exe().parent().unwrap())
        .args(["run", scenario.to_str().unwrap(), "--out"])
        .arg(out)
        .args(["--prefix", p])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The names of the dead nodes in iceoryx2's node list (nothing else is read).
fn dead_nodes() -> Vec<String> {
    use iceoryx2::node::NodeView;
    use iceoryx2::prelude::*;
    let mut names = Vec::new();
    Node::<ipc::Service>::list(Config::global_config(), |state| {
        if let NodeState::Dead(view) = state {
            names.push(
                view.details()
                    .as_ref()
                    .map_or(String::new(), |d| d.name().as_str().to_string()),
            );
        }
        CallbackProgression::Continue
    })
    .unwrap();
    names
}

/// The shared-memory files of an isolated root (`/dev/shm/iox2s<pid>_*`), removed when the
/// test ends, even by a panic; a root whose test process was killed (and cannot clean up) is
/// removed by the next run of the test.
struct IsolatedRoot(u32);

impl IsolatedRoot {
    fn new() -> IsolatedRoot {
        for entry in std::fs::read_dir("/dev/shm")
            .into_iter()
            .flatten()
            .flatten()
        {
            let name = entry.file_name().to_string_lossy().into_owned();
            let pid = name
                .strip_prefix("iox2s")
                .and_then(|rest| rest.split('_').next())
                .and_then(|pid| pid.parse::<i32>().ok());
            // Signal 0 probes a pid: ESRCH means no such process.
            let dead = |pid: i32| {
                (unsafe { libc::kill(pid, 0) }) != 0
                    && std::io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
            };
            if pid.is_some_and(dead) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
        IsolatedRoot(std::process::id())
    }
}

impl Drop for IsolatedRoot {
    fn drop(&mut self) {
        let own = format!("iox2s{}_", self.0);
        for entry in std::fs::read_dir("/dev/shm")
            .into_iter()
            .flatten()
            .flatten()
        {
            if entry.file_name().to_string_lossy().starts_with(&own) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
}

#[test]
fn a_run_removes_what_dead_nodes_left_and_leaves_a_live_run_alone() {
    ensure_process_binaries();
    let _shm = IsolatedRoot::new();
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("iox2");
    std::fs::create_dir_all(dir.path().join("config")).unwrap();
    std::fs::write(
        dir.path().join("config/iceoryx2.toml"),
        format!(
            "[global]\nroot-path = \"{}/\"\nprefix = \"iox2s{}_\"\n",
            root.display(),
            std::process::id()
        ),
    )
    .unwrap();
    // This process reads the same config (before its first iceoryx2 call).
    std::env::set_current_dir(dir.path()).unwrap();
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);

    // A run alive during the whole test (started first: a process removes dead nodes when it
    // creates its own): realtime, so that it lasts a known wall time (15 s) at little CPU.
    let sail = small_sail();
    let long = write(
        dir.path(),
        "long.toml",
        &format!(
            "name = \"alive\"\nsail = {sail:?}\nduration-s = 150\nmode = \"realtime\"\nrtf = 10\n\
             [controller]\nlaw = \"spin-rate\"\n[calibration]\nenabled = false\n\
             [[assert]]\nmetric = \"commands.received\"\nmin = 1\n"
        ),
    );
    let short = write(
        dir.path(),
        "short.toml",
        &format!(
            "name = \"cleaner\"\nsail = {sail:?}\nduration-s = 20\n[controller]\nlaw = \"spin-rate\"\n\
             [calibration]\nenabled = false\n"
        ),
    );
    let (pa, pb) = (prefix("alive"), prefix("cleaner"));
    let mut alive = bench_in(dir.path(), &long, &dir.path().join("alive"), &pa);
    // Running, not only started: a process joining a run opens its services, and every open
    // removes dead nodes (iceoryx2's `cleanup_dead_nodes_on_open`), so a victim killed while
    // the live run's processes still join is gone before the run under test looks. The
    // record's first control tick comes after every process joined and the bench said Start.
    let record = dir.path().join("alive/run.mcap");
    wait_until("the live run runs (a control tick in its record)", || {
        std::fs::read(&record)
            .map(|b| esail_bench::record::recover::salvage(&b))
            .is_ok_and(|s| s.per_topic.get("/timing").is_some_and(|&n| n > 0))
    });
    let before = run_resources(&pa);
    assert_eq!(before.alive_nodes.len(), 4, "{before:?}");
    // A process holding a node, SIGKILLed: its resources stay.
    let victim = prefix("victim");
    let mut plant = Command::new(bench_exe().parent().unwrap().join("esail-plant"))
        .args([
            "run",
            "--prefix",
            &victim,
            "--sail",
            &small_sail(),
            "--duration-s",
            "60",
        ])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    wait_until("the victim's node is alive", || {
        !run_resources(&victim).alive_nodes.is_empty()
    });
    assert!(!run_resources(&victim).services.is_empty());
    plant.kill().unwrap();
    plant.wait().unwrap();
    // Only the node list here: listing the services (run_resources) removes dead nodes from
    // them, which would leave the run under test nothing to remove.
    assert_eq!(
        dead_nodes(),
        vec![format!("esail-plant.{victim}")],
        "the SIGKILLed plant's node is left"
    );

    let cleaner = bench_in(dir.path(), &short, &dir.path().join("cleaner"), &pb);
    let cleaner = cleaner.wait_with_output().unwrap();
    assert_eq!(cleaner.status.code(), Some(0), "{}", text(&cleaner));
    assert!(
        alive.try_wait().unwrap().is_none(),
        "the live run ended before the other one did: make it longer"
    );
    let during = run_resources(&pa);
    assert_eq!(
        during.alive_nodes, before.alive_nodes,
        "a live node was touched"
    );
    assert_eq!(
        during.services, before.services,
        "a live run's service was touched"
    );

    // The dead node's resources are gone, and the report says so.
    let left = run_resources(&victim);
    assert!(left.is_empty(), "{left:?}");
    let notes = report(&dir.path().join("cleaner"))["run"]["notes"].to_string();
    assert!(
        notes.contains("removed the iceoryx2 resources of 1 dead node(s)")
            && notes.contains(&format!("esail-plant.{victim} (pid {})", plant.id())),
        "{notes}\n{}",
        text(&cleaner)
    );

    // The live run passes.
    let alive = alive.wait_with_output().unwrap();
    assert_eq!(alive.status.code(), Some(0), "{}", text(&alive));
    let notes = report(&dir.path().join("alive"))["run"]["notes"].to_string();
    assert!(!notes.contains("dead node"), "{notes}");
    for p in [&pa, &pb, &victim] {
        let left = run_resources(p);
        assert!(left.is_empty(), "{p}: {left:?}");
    }
    let _ = std::env::set_current_dir(repo());
}
