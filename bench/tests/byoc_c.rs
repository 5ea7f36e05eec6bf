//! A controller of your own in C (issue 18 part 3): the C library (sdk/c, `esail_serve`)
//! under the bench's faults. A C law that exits or aborts is a crash the bench reports (or
//! restarts, with `on-crash = "restart"`); a command with a NaN is rejected and counted by
//! the plant like any bad command; `check` refuses a scenario whose C program is not built.
//! The quickstart with the C template, bit for bit against the Rust law, is in byoc.rs.
//!
//! These tests compile C with the system compiler (`cc`, or `$CC`); without one they fail
//! and say so.

mod support;

use std::path::{Path, PathBuf};
use support::*;

/// Builds, in `dir`, the C template's law wrapped so that after its `calls`-th answer it
/// runs `fault` (C statements; `calls` counts answers, `c` is the command just written). The
/// wrapper takes the law and its settings from the template's own `main` by renaming its
/// `esail_serve` call. Returns the program's path.
fn faulty_c_law(dir: &Path, name: &str, fault: &str) -> PathBuf {
    let template = repo().join("sdk/c/examples/spin_rate.c");
    let source = format!(
        "#include <math.h>\n#include <stdio.h>\n#include <stdlib.h>\n#include \"esail_sdk.h\"\n\
         static esail_law_fn template_law;\n\
         static void *template_user;\n\
         static unsigned long calls;\n\
         static void faulty(const esail_Estimate *e, esail_Command *c, void *user) {{\n\
         \x20   (void)user;\n\
         \x20   template_law(e, c, template_user);\n\
         \x20   calls++;\n\
         \x20   {fault}\n\
         }}\n\
         static int serve_faulty(esail_law_fn law, void *user) {{\n\
         \x20   template_law = law;\n\
         \x20   template_user = user;\n\
         \x20   return esail_serve(faulty, NULL);\n\
         }}\n\
         #define esail_serve serve_faulty\n\
         #include {:?}\n",
        template.display().to_string()
    );
    let c_file = write(dir, &format!("{name}.c"), &source);
    let program = dir.join(name);
    build_c_controller(&c_file, &program);
    program
}

/// A lockstep scenario of the small sail for `duration_s` with `program` as the controller,
/// and `extra` TOML lines.
fn scenario_with(dir: &Path, program: &Path, duration_s: u32, extra: &str) -> PathBuf {
    write(
        dir,
        "scenario.toml",
        &format!(
            "sail = {:?}\nduration-s = {duration_s}\n{extra}\n\
             [controller]\nlaw = \"spin-rate\"\ncommand = [{:?}]\n\
             [calibration]\nenabled = false\n",
            small_sail(),
            program.display().to_string()
        ),
    )
}

#[test]
fn a_c_law_that_exits_or_aborts_is_a_crash_the_bench_reports() {
    ensure_process_binaries();
    for (tag, fault, note) in [
        (
            "cxe",
            "if (calls == 100) { fprintf(stderr, \"the law exits on purpose\\n\"); exit(3); }",
            "(controller of your own) exited with status 3",
        ),
        (
            "cxa",
            "if (calls == 100) { fprintf(stderr, \"the law aborts on purpose\\n\"); abort(); }",
            "(controller of your own) was killed by signal 6",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let program = faulty_c_law(dir.path(), "crashing_law", fault);
        let scenario = scenario_with(dir.path(), &program, 60, "");
        let out = dir.path().join("out");
        let p = prefix(tag);
        let run = run_scenario(&scenario, &out, &p);
        assert_eq!(run.status.code(), Some(1), "{tag}: {}", text(&run));
        let report = report(&out);
        assert_eq!(report["run"]["verdict"], "fail", "{tag}");
        let notes = report["run"]["notes"].to_string();
        assert!(notes.contains(note), "{tag}: {notes}");
        let log = std::fs::read_to_string(out.join("controller.log")).unwrap();
        assert!(
            log.contains("law C callback (esail_sdk)") && log.contains("on purpose"),
            "{tag}: {log}"
        );
        assert_nothing_left(&p);
    }
}

#[test]
fn on_crash_restart_restarts_the_c_controller_and_control_resumes() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    // Aborts once, at its 200th answer: the marker file says it already did.
    let program = faulty_c_law(
        dir.path(),
        "aborting_once",
        "if (calls == 200) { FILE *m = fopen(\"crashed-once\", \"r\");\n\
         \x20   if (m) { fclose(m); } else { fclose(fopen(\"crashed-once\", \"w\")); abort(); } }",
    );
    let scenario = scenario_with(
        dir.path(),
        &program,
        100,
        "mode = \"realtime\"\nrtf = 10\nactuation-delay-ticks = 1\non-crash = \"restart\"\n\
         [[assert]]\nmetric = \"run.restarts\"\nmin = 1\nmax = 1\n\
         [[assert]]\nmetric = \"commands.received\"\nmin = 400\nwindow-s = [50, 100]\n\
         [[assert]]\nmetric = \"timing.watchdog_active_s\"\nmax = 5\nwindow-s = [50, 100]\n",
    );
    assert_restarted_after_one_crash(&scenario, dir.path(), "cxr");
}

#[test]
fn a_nan_from_a_c_law_is_rejected_and_counted_like_any_bad_command() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    // Answers 51 to 60 carry a NaN force: ten commands the plant must reject whole.
    let program = faulty_c_law(
        dir.path(),
        "nan_law",
        "if (calls > 50 && calls <= 60) { c->ru_force_n[0][0] = NAN; }",
    );
    let scenario = scenario_with(
        dir.path(),
        &program,
        20,
        "[[assert]]\nmetric = \"commands.rejected\"\nmin = 10\nmax = 10\n\
         [[assert]]\nmetric = \"commands.received\"\nmin = 200\nmax = 200\n",
    );
    let out = dir.path().join("out");
    let p = prefix("cxn");
    let run = run_scenario(&scenario, &out, &p);
    let report = report(&out);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{}\n{}",
        report["assertions"],
        text(&run)
    );
    assert_eq!(report["run"]["verdict"], "pass");
    assert_nothing_left(&p);
}

#[test]
fn check_wants_the_c_program_built() {
    ensure_c_example();
    let out = run_bench(&["check", "configs/scenarios/quickstart-c.toml"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out));
    // The same scenario elsewhere: its relative program is not there.
    let dir = tempfile::tempdir().unwrap();
    let shipped =
        std::fs::read_to_string(repo().join("configs/scenarios/quickstart-c.toml")).unwrap();
    let moved = write(dir.path(), "quickstart-c.toml", &shipped);
    let out = run_bench(&["check", moved.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("key `controller.command`")
            && stderr.contains("\"../../sdk/c/build/spin_rate\": no such file"),
        "{stderr}"
    );
}

/// `replay --controller` end to end (issue 12 part 3): a lockstep run of the built-in
/// spin-rate law, replayed with the C template in its place, is bit-identical (the template
/// computes as the Rust law), and `diff` of the two runs agrees; the template with another
/// gain (`--k-t 25`) is a changed controller, whose replay and diff name the first divergent
/// tick: command 0 already differs.
#[test]
fn replay_against_the_c_template_is_identical_and_another_gain_diverges() {
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let program = d.join("spin_rate");
    build_c_controller(&repo().join("sdk/c/examples/spin_rate.c"), &program);
    let scenario = write(
        d,
        "rust.toml",
        &format!(
            "sail = {:?}\nduration-s = 10\nmode = \"lockstep\"\nactuation-delay-ticks = 1\n\
             [controller]\nlaw = \"spin-rate\"\nspin-rate-rad-s = 0.0041\n\
             [calibration]\nenabled = false\n",
            small_sail()
        ),
    );
    let run_out = d.join("run");
    let p = prefix("crp");
    let run = run_scenario(&scenario, &run_out, &p);
    assert_eq!(run.status.code(), Some(0), "{}", text(&run));
    let replay = |out: &str, args: &[&str]| {
        let mut a = vec![
            "replay",
            run_out.to_str().unwrap(),
            "--controller",
            program.to_str().unwrap(),
            "--out",
        ];
        let out = d.join(out);
        a.push(out.to_str().unwrap());
        a.extend(args);
        run_bench(&a)
    };
    let diff = |b: &str| {
        let (b, out) = (d.join(b), d.join(format!("diff-{b}")));
        run_bench(&[
            "diff",
            run_out.to_str().unwrap(),
            b.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
    };
    let said = |o: &std::process::Output| String::from_utf8_lossy(&o.stdout).into_owned();

    let same = replay("c", &[]);
    assert_eq!(same.status.code(), Some(0), "{}", text(&same));
    assert!(said(&same).contains("physics identical"), "{}", text(&same));
    let log = std::fs::read_to_string(d.join("c/controller.log")).unwrap();
    assert!(
        log.contains("law C callback (esail_sdk)"),
        "the C law ran: {log}"
    );
    let same = diff("c");
    assert_eq!(same.status.code(), Some(0), "{}", text(&same));
    assert!(said(&same).contains("physics identical"), "{}", text(&same));

    let other = replay("c-k25", &["--controller-arg=--k-t", "--controller-arg=25"]);
    assert!(
        said(&other)
            .contains("physics differs from control tick 0 (t = 0 s): /command field ru_force_n"),
        "{}",
        text(&other)
    );
    let other = diff("c-k25");
    assert_eq!(other.status.code(), Some(1), "{}", text(&other));
    assert!(
        said(&other)
            .contains("physics differs from control tick 0 (t = 0 s): /command field ru_force_n"),
        "{}",
        text(&other)
    );
    assert_nothing_left(&p);
}
