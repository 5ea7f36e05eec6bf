//! Shared helpers of the end-to-end tests: the binaries, scenario files, and leftover checks.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::Once;

/// The `esail-bench` executable under test.
pub fn bench_exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_esail-bench"))
}

/// A command running `esail-bench` from the repository root, with the process executables
/// named explicitly (`ESAIL_BIN_DIR`), so it never builds them itself (the test did).
pub fn bench_cmd() -> Command {
    let mut cmd = Command::new(bench_exe());
    // A killed test leaves no bench (and so no process of its run) running.
    esail_bus::runtime::die_with_parent(&mut cmd);
    cmd.current_dir(repo())
        .env("ESAIL_BIN_DIR", bench_exe().parent().unwrap());
    cmd
}

/// Runs `esail-bench` with `args` to its end; its exit status, stdout and stderr.
pub fn run_bench(args: &[&str]) -> Output {
    bench_cmd()
        .args(args)
        .output()
        .expect("running esail-bench")
}

/// A finished command's exit status, stdout and stderr, for assertion messages.
pub fn text(out: &Output) -> String {
    format!(
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Runs `scenario` (an `on-crash = "restart"` run of a controller that crashes once, leaving
/// `crashed-once` in `dir`) under prefix `tag` and asserts that it passed, that its notes tell
/// of the crash and the restart, and that nothing of the run is left.
pub fn assert_restarted_after_one_crash(scenario: &Path, dir: &Path, tag: &str) {
    let out = dir.join("out");
    let p = prefix(tag);
    let run = run_scenario(scenario, &out, &p);
    let report = report(&out);
    let notes = report["run"]["notes"].to_string();
    assert_eq!(
        run.status.code(),
        Some(0),
        "{notes}\n{}\n{}",
        report["assertions"],
        text(&run)
    );
    assert!(
        notes.contains("crash") && notes.contains("restart"),
        "{notes}"
    );
    assert!(dir.join("crashed-once").exists());
    assert_nothing_left(&p);
}

/// The JSON messages of `topic` (e.g. `/state`) in the MCAP file, in order.
pub fn topic_records(mcap_file: &Path, topic: &str) -> Vec<serde_json::Value> {
    let bytes = std::fs::read(mcap_file).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == topic)
        .map(|m| serde_json::from_slice(&m.data).unwrap())
        .collect()
}

/// `esail-bench run SCENARIO --out OUT --prefix PREFIX` to its end.
pub fn run_scenario(scenario: &Path, out: &Path, prefix: &str) -> Output {
    run_bench(&[
        "run",
        scenario.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--prefix",
        prefix,
    ])
}

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

static BUILD: Once = Once::new();

/// Make sure the process executables beside `esail-bench` exist and are current: a
/// `cargo test -p esail-bench` from a clean checkout builds only this package's binary, so
/// build the three processes with the same cargo and profile (a no-op when they are current,
/// as under `cargo nextest run --release --workspace`).
pub fn ensure_process_binaries() {
    BUILD.call_once(|| {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = Command::new(cargo)
            .current_dir(repo())
            .args([
                "build",
                "--release",
                "--bins",
                "-p",
                "esail-plant",
                "-p",
                "esail-estimator",
                "-p",
                "esail-controllers",
            ])
            .status()
            .expect("running cargo build for the process binaries");
        if !status.success() {
            // Only while someone edits another crate of the workspace: use what is built.
            eprintln!("warning: building the process binaries failed; using the existing ones");
        }
    });
    let dir = bench_exe().parent().unwrap().to_path_buf();
    for bin in ["esail-plant", "esail-estimator", "esail-controller"] {
        assert!(
            dir.join(bin).is_file(),
            "{bin} missing in {}",
            dir.display()
        );
    }
}

/// A unique run prefix for a test.
pub fn prefix(tag: &str) -> String {
    format!("t{}{tag}", std::process::id())
}

/// Write `text` as `name` in `dir`; its path.
pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The small test sail of the repository (4 tethers), as an absolute path for scenario files.
pub fn small_sail() -> String {
    repo()
        .join("configs/sails/small.toml")
        .display()
        .to_string()
}

/// Processes whose command line names `prefix` (the children of a run).
pub fn processes_with(prefix: &str) -> Vec<u32> {
    process_of(
        prefix,
        &["esail-plant", "esail-estimator", "esail-controller"],
    )
}

/// Processes of the run `prefix` whose command line names one of `binaries`.
pub fn process_of(prefix: &str, binaries: &[&str]) -> Vec<u32> {
    let mut found = Vec::new();
    let Ok(entries) = std::fs::read_dir("/proc") else {
        return found;
    };
    for e in entries.flatten() {
        let Ok(pid) = e.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        if let Ok(cmd) = std::fs::read(e.path().join("cmdline")) {
            let cmd = String::from_utf8_lossy(&cmd).replace('\0', " ");
            let is_child = binaries.iter().any(|b| cmd.contains(b));
            if is_child && cmd.contains(&format!("--prefix {prefix} ")) {
                found.push(pid);
            }
        }
    }
    found
}

/// Assert that nothing of the run `prefix` (and its calibration run) is left: no process, no
/// iceoryx2 node or service.
pub fn assert_nothing_left(prefix: &str) {
    iceoryx2::prelude::set_log_level(iceoryx2::prelude::LogLevel::Error);
    assert!(
        processes_with(prefix).is_empty(),
        "processes of {prefix} still running"
    );
    for p in [prefix.to_string(), format!("{prefix}-cal")] {
        let left = esail_bus::connect::run_resources(&p);
        assert!(left.is_empty(), "iceoryx2 resources of {p} left: {left:?}");
    }
}

/// The parsed report.json of `out`.
pub fn report(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("report.json")).expect("report.json written");
    serde_json::from_str(&text).expect("report.json is JSON")
}

/// The decoded summary, or `None` (with the reason printed) when no reader is available.
/// Under `CI=true` (`.ci/run` sets it) a missing reader fails the test instead: CI must not
/// pass a check it skipped.
pub fn decode_with_python(path: &Path) -> Option<serde_json::Value> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/support/read_mcap.py");
    let out = match Command::new("python3").arg(&script).arg(path).output() {
        Ok(out) => out,
        Err(e) => {
            return skip_reader(&format!(
                "python3 is not available ({e}); install python3 and `pip install mcap zstandard lz4`"
            ));
        }
    };
    if out.status.code() == Some(3) {
        return skip_reader(
            "the Python `mcap` package is missing; run `python3 -m pip install mcap zstandard lz4`",
        );
    }
    assert!(
        out.status.success(),
        "the Python reader failed on {}:\n{}",
        path.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    Some(serde_json::from_slice(&out.stdout).expect("the reader prints JSON"))
}

/// The /command records of a recording, in order.
pub fn commands(mcap_file: &Path) -> Vec<serde_json::Value> {
    topic_records(mcap_file, "/command")
}

/// Every command of `other` equals the built-in law's (`rust`), field by field, bit for bit
/// (the JSON floats round-trip exactly): same count, same ticks, same outputs.
pub fn assert_same_commands(rust: &[serde_json::Value], other: &[serde_json::Value], who: &str) {
    assert_eq!(rust.len(), other.len(), "{who}: command count");
    for (r, o) in rust.iter().zip(other) {
        for key in [
            "seq",
            "t_s",
            "state_seq",
            "estimate_seq",
            "actuators",
            "ru_force_n",
            "voltage_v",
            "hub_torque_nm",
            "saturated",
        ] {
            assert_eq!(r[key], o[key], "{who}: {key} of command {}", r["seq"]);
        }
    }
}

/// Compiles the C controller `source` into `output` with `sdk/c/build.sh` (cargo builds
/// the C library with this test's cargo, in release; the system `cc` compiles and links).
/// Panics with the script's message when that fails (no C compiler: install gcc).
pub fn build_c_controller(source: &Path, output: &Path) {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new("bash")
        .arg(repo().join("sdk/c/build.sh"))
        .arg(source)
        .arg(output)
        .env("CARGO", cargo)
        .output()
        .expect("running sdk/c/build.sh");
    assert!(
        out.status.success(),
        "sdk/c/build.sh {} failed (the C controller tests need a C compiler, `cc`):\n{}",
        source.display(),
        text(&out)
    );
}

static C_EXAMPLE: Once = Once::new();

/// Builds the C template `sdk/c/examples/spin_rate.c` where `quickstart-c.toml` runs it,
/// `sdk/c/build/spin_rate` (once per test process; the file is replaced whole).
pub fn ensure_c_example() {
    C_EXAMPLE.call_once(|| {
        build_c_controller(
            &repo().join("sdk/c/examples/spin_rate.c"),
            &repo().join("sdk/c/build/spin_rate"),
        )
    });
}

/// True when the environment says this is a CI run (`CI=true` or `CI=1`).
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| v == "true" || v == "1")
}

/// Says why a check with an outside tool (the Python MCAP reader, Chromium) is skipped;
/// panics under CI.
fn skip_reader<T>(reason: &str) -> Option<T> {
    assert!(
        !in_ci(),
        "{reason} (CI=true: a skipped check fails the run)"
    );
    eprintln!("SKIPPED: {reason}");
    None
}

/// The checker [`images_in_browser`] appends to a page: on `load`, it marks
/// `<body data-images="ok">` when the page has images and each is decoded with a width
/// (`complete && naturalWidth > 0`), else `broken N of M`.
const IMAGE_CHECK: &str = "<script>window.addEventListener('load',()=>{\
    const imgs=[...document.images];\
    const bad=imgs.filter(i=>!(i.complete&&i.naturalWidth>0));\
    document.body.dataset.images=(bad.length===0&&imgs.length>0)\
        ?'ok':'broken '+bad.length+' of '+imgs.length;});</script>";

/// Opens `html` (a page's text) in headless Chromium from a `file://` URL with the
/// [`IMAGE_CHECK`] appended, and returns the `data-images` mark the page's DOM ends with
/// (`ok`, `broken N of M`, or `no mark` when the checker never ran), or `None` (with the
/// reason printed) when Chromium cannot run. Under `CI=true` that fails the test instead.
/// `CHROMIUM` names the browser (default `chromium`; Debian: `apt-get install chromium`).
pub fn images_in_browser(html: &str, dir: &Path) -> Option<String> {
    let browser = std::env::var("CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let page = dir.join("checked.html");
    let checked = match html.rfind("</body>") {
        Some(i) => format!("{}{IMAGE_CHECK}{}", &html[..i], &html[i..]),
        None => format!("{html}{IMAGE_CHECK}"),
    };
    std::fs::write(&page, checked).unwrap();
    let profile = dir.join("chromium-profile");
    // --no-sandbox: CI runs as root, where Chromium's sandbox refuses to start.
    let out = match Command::new("timeout")
        .arg("120")
        .arg(&browser)
        .args([
            "--headless",
            "--disable-gpu",
            "--no-sandbox",
            "--no-first-run",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output()
    {
        Ok(out) => out,
        Err(e) => return skip_reader(&format!("cannot start `timeout {browser}` ({e})")),
    };
    if out.status.code() == Some(127) {
        return skip_reader(&format!(
            "{browser} is not installed; `apt-get install -y chromium` (or set CHROMIUM)"
        ));
    }
    assert!(
        out.status.success(),
        "{browser} --dump-dom failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let dom = String::from_utf8_lossy(&out.stdout);
    let mark = dom
        .split_once("data-images=\"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map_or("no mark", |(mark, _)| mark);
    Some(mark.to_string())
}
