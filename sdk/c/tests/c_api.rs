//! The C interface as a C program sees it: `tests/api_check.c`, compiled against
//! `include/esail_sdk.h` and linked with this library by `build.sh` (the system `cc`), calls
//! every function; this test checks what it prints and returns. A declaration of the header
//! that does not match the library (a name, a struct layout, a return value) fails here.
//! Serving a real run is tested end to end by the bench (bench/tests/byoc.rs, byoc_c.rs).

use esail_sdk::{EXIT_FAILED, EXIT_OK, EXIT_USAGE, Setpoint, Settings};
use std::mem::{align_of, offset_of, size_of};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

fn sdk() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The compiled api_check program (built once per test process).
fn api_check() -> &'static Path {
    static PROGRAM: OnceLock<(tempfile::TempDir, PathBuf)> = OnceLock::new();
    let (_, program) = PROGRAM.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let program = dir.path().join("api_check");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = Command::new("bash")
            .arg(sdk().join("build.sh"))
            .arg(sdk().join("tests/api_check.c"))
            .arg(&program)
            .env("CARGO", cargo)
            .env("CFLAGS", "-Werror -pedantic")
            .output()
            .expect("running build.sh");
        assert!(
            out.status.success(),
            "build.sh tests/api_check.c failed (this test needs a C compiler, `cc`):\n{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
        (dir, program)
    });
    program
}

/// Runs api_check `args` with only `env` of the ESAIL_ variables set.
fn run(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = Command::new(api_check());
    cmd.args(args);
    for (k, _) in std::env::vars().filter(|(k, _)| k.starts_with("ESAIL_")) {
        cmd.env_remove(k);
    }
    cmd.envs(env.iter().copied());
    cmd.output().expect("running api_check")
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The numbers of the line of `text` starting with `label`.
fn numbers(text: &str, label: &str) -> Vec<f64> {
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("{label} ")))
        .unwrap_or_else(|| panic!("no line {label:?} in {text}"));
    line.split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect()
}

#[test]
fn settings_are_laid_out_as_in_rust() {
    let out = run(&["layout"], &[]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert_eq!(
        numbers(&text, "size"),
        [size_of::<Settings>() as f64, align_of::<Settings>() as f64]
    );
    let offsets = [
        offset_of!(Settings, setpoint),
        offset_of!(Settings, join_timeout_s),
        offset_of!(Settings, log),
        offset_of!(Settings, reserved),
        offset_of!(Settings, prefix),
        offset_of!(Settings, law_config),
    ];
    assert_eq!(
        numbers(&text, "setpoint"),
        offsets.map(|o| o as f64).to_vec()
    );
    assert_eq!(
        numbers(&text, "setpoint_size"),
        [size_of::<Setpoint>() as f64]
    );
}

#[test]
fn settings_from_env_reads_the_bench_variables() {
    let env = [
        ("ESAIL_PREFIX", "demo-1"),
        ("ESAIL_SAIL_ANGLE_DEG", "35"),
        ("ESAIL_CLOCK_ANGLE_DEG", "-90"),
        ("ESAIL_SPIN_RATE_RAD_S", "0.00405"),
        ("ESAIL_LAW_CONFIG", "/tmp/law config.toml"),
    ];
    let out = run(&["settings"], &env);
    let text = stdout(&out);
    assert_eq!(numbers(&text, "rc"), [EXIT_OK as f64], "{}", stderr(&out));
    // Bit for bit what esail-controller makes of the same setpoint.
    assert_eq!(
        numbers(&text, "setpoint"),
        [35f64.to_radians(), (-90f64).to_radians(), 0.00405]
    );
    assert_eq!(numbers(&text, "join_timeout_s"), [0.0, 1.0]);
    assert!(text.contains("prefix [demo-1]\n"), "{text}");
    assert!(
        text.contains("law_config [/tmp/law config.toml]\n"),
        "{text}"
    );
    assert_eq!(numbers(&text, "null"), [EXIT_USAGE as f64]);
    assert!(stderr(&out).contains("settings is NULL"));

    // A bad value: refused, named, the struct untouched.
    let out = run(&["settings"], &[("ESAIL_SPIN_RATE_RAD_S", "fast")]);
    assert_eq!(numbers(&stdout(&out), "rc"), [EXIT_USAGE as f64]);
    assert!(!stdout(&out).contains("setpoint"));
    assert!(
        stderr(&out).contains("ESAIL_SPIN_RATE_RAD_S=\"fast\": expected a finite number"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn the_setpoint_outside_a_serve_loop_is_the_built_in_default() {
    let out = run(&["setpoint"], &[]);
    let d = esail_controllers::Setpoint::default();
    assert_eq!(
        numbers(&stdout(&out), "setpoint"),
        [d.sail_angle_rad, d.clock_angle_rad, d.spin_rate_rad_s]
    );
}

#[test]
fn law_config_numbers_are_found_absent_or_refused_by_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("law.toml");
    std::fs::write(&path, "[spin-rate]\nk-t = 20\n[model]\nname = \"x\"\n").unwrap();
    let p = path.to_str().unwrap();
    let value = |args: &[&str], env: &[(&str, &str)]| {
        let out = run(args, env);
        (numbers(&stdout(&out), "rc"), stderr(&out))
    };
    assert_eq!(value(&["config", p, "spin-rate.k-t"], &[]).0, [1.0, 20.0]);
    // NULL path: ESAIL_LAW_CONFIG.
    let env = [("ESAIL_LAW_CONFIG", p)];
    assert_eq!(
        value(&["config", "-", "spin-rate.k-t"], &env).0,
        [1.0, 20.0]
    );
    assert_eq!(
        value(&["config", "-", "spin-rate.k-c"], &env).0,
        [0.0, -1.0]
    );
    assert_eq!(value(&["config", "-", "spin-rate.k-t"], &[]).0, [0.0, -1.0]);
    let (rc, err) = value(&["config", p, "model.name"], &[]);
    assert_eq!(rc, [-1.0, -1.0]);
    assert!(
        err.contains(&format!("{p}: key `model.name`: expected a number")),
        "{err}"
    );
    let (rc, err) = value(&["config", "/no/such.toml", "a.b"], &[]);
    assert_eq!(rc, [-1.0, -1.0]);
    assert!(err.contains("reading /no/such.toml"), "{err}");
}

#[test]
fn serve_refuses_bad_arguments_and_a_run_that_never_appears_with_a_message() {
    let out = run(&["serve-null-law"], &[("ESAIL_PREFIX", "x")]);
    assert_eq!(out.status.code(), Some(EXIT_USAGE));
    assert!(stderr(&out).contains("the law is NULL"), "{}", stderr(&out));

    let out = run(&["serve-null-settings"], &[]);
    assert_eq!(out.status.code(), Some(EXIT_USAGE));
    assert!(stderr(&out).contains("settings is NULL"));

    let out = run(&["serve"], &[]);
    assert_eq!(out.status.code(), Some(EXIT_USAGE));
    assert!(
        stderr(&out).contains("no run prefix: set ESAIL_PREFIX"),
        "{}",
        stderr(&out)
    );

    let out = run(&["serve"], &[("ESAIL_PREFIX", "not a prefix!")]);
    assert_eq!(out.status.code(), Some(EXIT_USAGE));
    assert!(stderr(&out).contains("is invalid"), "{}", stderr(&out));

    let prefix = format!("capi{}", std::process::id());
    let out = run(&["serve-with-timeout"], &[("ESAIL_PREFIX", &prefix)]);
    assert_eq!(out.status.code(), Some(EXIT_FAILED), "{}", stderr(&out));
    assert!(
        stderr(&out).contains(&format!("joining run {prefix:?}")),
        "{}",
        stderr(&out)
    );
}
