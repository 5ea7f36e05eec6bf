//! The exit-code contract (`esail_bus::exit`, README "Exit codes") for every binary: 0
//! success (`--help` included), 1 a failed run or check, 2 bad input or usage (naming the file
//! and the key), 130 interrupted. The interrupted case of the bus processes is in
//! `bus_lockstep.rs` (SIGINT/SIGTERM mid-run), of `esail-bench run` in
//! `bench/tests/run_e2e.rs` (Ctrl-C); the failed runs of `esail-bench` there too.

use esail_bus::exit::{BAD_INPUT, FAILED, SUCCESS};
use esail_tests::procs::{binaries, workspace_root};
use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The path of the release binary `name`, every binary of the workspace built once.
fn exe(name: &str) -> PathBuf {
    static BUILT: OnceLock<()> = OnceLock::new();
    BUILT.get_or_init(|| {
        binaries();
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
        let status = Command::new(cargo)
            .current_dir(workspace_root())
            .args([
                "build",
                "--release",
                "-p",
                "esail-bench",
                "-p",
                "esail-bindgen",
            ])
            .args(["-p", "esail-tests", "--bins"])
            .status()
            .expect("running cargo build");
        assert!(status.success(), "building the binaries failed");
    });
    binaries().plant.parent().unwrap().join(name)
}

fn run(name: &str, args: &[&str]) -> Output {
    Command::new(exe(name))
        .args(args)
        .current_dir(workspace_root())
        .output()
        .unwrap_or_else(|e| panic!("running {name}: {e}"))
}

/// Asserts the exit code of `name args` and that its stderr holds each of `says`.
fn expect(name: &str, args: &[&str], code: u8, says: &[&str]) {
    let out = run(name, args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(i32::from(code)),
        "{name} {args:?}: stdout\n{}\nstderr\n{stderr}",
        String::from_utf8_lossy(&out.stdout)
    );
    for s in says {
        assert!(
            stderr.contains(s),
            "{name} {args:?}: stderr lacks {s:?}:\n{stderr}"
        );
    }
}

const ALL: [&str; 6] = [
    "esail-bench",
    "esail-plant",
    "esail-estimator",
    "esail-controller",
    "esail-bindgen",
    "esail-loop-bench",
];

#[test]
fn help_exits_0_and_an_unknown_option_exits_2_for_every_binary() {
    for name in ALL {
        expect(name, &["--help"], SUCCESS, &[]);
        expect(name, &["--no-such-option"], BAD_INPUT, &[]);
    }
    for sub in ["run", "check", "validate", "sweep", "calibrate"] {
        expect("esail-bench", &[sub, "--help"], SUCCESS, &[]);
    }
    for sub in ["run", "simulate", "validate"] {
        expect("esail-plant", &[sub, "--help"], SUCCESS, &[]);
        expect("esail-plant", &[sub, "--no-such-option"], BAD_INPUT, &[]);
    }
    // A missing subcommand is usage too.
    expect("esail-bench", &[], BAD_INPUT, &[]);
    expect("esail-plant", &[], BAD_INPUT, &[]);
}

#[test]
fn a_bad_sail_file_exits_2_naming_the_file_and_the_key_in_every_plant_command() {
    let dir = tempfile::tempdir().unwrap();
    let sail = dir.path().join("bad-sail.toml");
    std::fs::write(&sail, "[mesh]\nmain-tethers = 1\n").unwrap();
    let sail = sail.to_str().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let says = ["bad-sail.toml", "main-tethers"];
    expect(
        "esail-plant",
        &[
            "simulate",
            "--config",
            sail,
            "--duration-s",
            "1",
            "--out",
            out,
        ],
        BAD_INPUT,
        &says,
    );
    expect(
        "esail-plant",
        &["run", "--prefix", "exit-codes-bad-sail", "--sail", sail],
        BAD_INPUT,
        &says,
    );
    expect(
        "esail-plant",
        &["validate", "--config", sail],
        BAD_INPUT,
        &says,
    );
    // Bad values of arguments.
    let small = "configs/sails/small.toml";
    expect(
        "esail-plant",
        &[
            "simulate",
            "--config",
            small,
            "--duration-s",
            "-1",
            "--out",
            out,
        ],
        BAD_INPUT,
        &["--duration-s"],
    );
    expect(
        "esail-plant",
        &[
            "run",
            "--prefix",
            "exit-codes-rtf",
            "--sail",
            small,
            "--rtf",
            "0",
        ],
        BAD_INPUT,
        &["--rtf"],
    );
    expect(
        "esail-plant",
        &[
            "run",
            "--prefix",
            "exit-codes-hz",
            "--sail",
            small,
            "--control-hz",
            "7",
        ],
        BAD_INPUT,
        &["7"],
    );
}

#[test]
fn a_simulation_that_cannot_write_its_output_exits_1_naming_the_folder() {
    // A regular file where the output folder should be: not the user's input, a failed run.
    let dir = tempfile::tempdir().unwrap();
    let blocker = dir.path().join("not-a-folder");
    std::fs::write(&blocker, "").unwrap();
    let out = blocker.join("out");
    expect(
        "esail-plant",
        &[
            "simulate",
            "--config",
            "configs/sails/small.toml",
            "--duration-s",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        FAILED,
        &["not-a-folder"],
    );
}

#[test]
fn bad_estimator_and_controller_settings_exit_2_saying_which() {
    expect(
        "esail-estimator",
        &["--prefix", "exit-codes-est", "--units", "0,1,2"],
        BAD_INPUT,
        &["--units"],
    );
    expect(
        "esail-estimator",
        &["--prefix", "exit-codes-est", "--units", "1,2"],
        BAD_INPUT,
        &["--units"],
    );
    expect(
        "esail-controller",
        &["--prefix", "exit-codes-ctl", "--law", "pid"],
        BAD_INPUT,
        &["pid", "spin-rate"],
    );
    expect(
        "esail-controller",
        &[
            "--prefix",
            "exit-codes-ctl",
            "--law",
            "pd",
            "--law-config",
            "/nonexistent/law.toml",
        ],
        BAD_INPUT,
        &["/nonexistent/law.toml"],
    );
    let dir = tempfile::tempdir().unwrap();
    let law = dir.path().join("bad-law.toml");
    std::fs::write(&law, "no-such-gain = 1\n").unwrap();
    expect(
        "esail-controller",
        &[
            "--prefix",
            "exit-codes-ctl",
            "--law",
            "pd",
            "--law-config",
            law.to_str().unwrap(),
        ],
        BAD_INPUT,
        &["bad-law.toml", "no-such-gain"],
    );
}

#[test]
fn bindgen_check_exits_0_when_fresh() {
    expect("esail-bindgen", &["--check"], SUCCESS, &[]);
}
