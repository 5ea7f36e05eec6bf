//! Property tests of the user-facing parsers (issue 15 point 5): the scenario parser with its
//! full check (`esail-bench check`: the scenario's keys, the sail by the plant's parser, the
//! law) and the sail parser, fed any text and mutated versions of every shipped file. A
//! refusal must name the file (and, for a mutated value or key, that key); never a panic,
//! never a hang (each case runs on a thread with a deadline).
//!
//! Bounded: a fixed case count per property (the whole file takes seconds in release).
//! Inputs that once failed are kept by proptest in its corpus
//! (`bench/proptest-regressions/fuzz_inputs.txt`, replayed first on every run) and, when found by hand, as named tests at the end.

use esail_bench::scenario::Scenario;
use esail_plant::SailConfig;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

/// A parse slower than this is a hang (a parse takes microseconds; the bound is generous for
/// a loaded machine).
const HANG_GUARD: Duration = Duration::from_secs(20);

/// `cases` cases, failures kept in (and replayed from) the committed corpus.
fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "proptest-regressions/fuzz_inputs.txt",
        ))),
        ..ProptestConfig::default()
    }
}

fn configs() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs")
}

/// Every shipped file of a config folder: (path, text). Left out: a scenario whose
/// controller is a build product (quickstart-c runs `sdk/c/build/…`, which its own test
/// builds; unbuilt, every edit of it is refused for that).
fn shipped(folder: &str) -> Vec<(PathBuf, String)> {
    let mut files: Vec<_> = std::fs::read_dir(configs().join(folder))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .filter(|(_, text)| !text.contains("sdk/c/build/"))
        .collect();
    files.sort();
    assert!(files.len() > 3, "no shipped files in {folder}");
    files
}

/// `f(text)` on its own thread: its result, or a failure when it panics or hangs.
fn guarded<T: Send + 'static>(
    text: String,
    f: impl FnOnce(&str) -> T + Send + 'static,
) -> Result<T, TestCaseError> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f(&text));
    });
    match rx.recv_timeout(HANG_GUARD) {
        Ok(result) => Ok(result),
        Err(mpsc::RecvTimeoutError::Timeout) => Err(TestCaseError::fail(format!(
            "no answer within {HANG_GUARD:?}: a hang"
        ))),
        Err(mpsc::RecvTimeoutError::Disconnected) => Err(TestCaseError::fail("panicked")),
    }
}

/// The full check a run makes before it starts anything; the error text on refusal.
fn check_scenario(text: &str, path: &Path) -> Result<(), String> {
    Scenario::from_toml_str(text, path)
        .and_then(|s| s.check().map(|_| ()))
        .map_err(|e| e.to_string())
}

fn parse_sail(text: &str, path: &Path) -> Result<(), String> {
    SailConfig::from_toml_str(text, path)
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// Values a mutation writes in place of a key's value: every TOML type, the edges of the
/// number types, the non-finite floats, empty and odd strings.
const VALUES: &[&str] = &[
    "-1",
    "0",
    "1",
    "0.0",
    "-0.0",
    "1e-320",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "4294967296",
    "9223372036854775807",
    "-9223372036854775808",
    "\"\"",
    "\"x\"",
    "\"../../../../nonexistent\"",
    "[]",
    "[1, 2]",
    "[nan]",
    "{}",
    "{ a = 1 }",
    "true",
    "1979-05-27T07:32:00Z",
];

/// One edit of a file's text.
#[derive(Debug, Clone)]
enum Mutation {
    /// Line `line` (of the `key = value` lines) gets the value `VALUES[value]`.
    Value { line: usize, value: usize },
    /// That line's key gets a suffix (an unknown key).
    Key { line: usize },
    /// That line is removed (a missing key).
    Delete { line: usize },
    /// That line appears twice (a duplicate key).
    Duplicate { line: usize },
    /// Random text is inserted at byte `at` (kept on a char boundary).
    Insert { at: usize, text: String },
    /// The text is cut at byte `at`.
    Truncate { at: usize },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..VALUES.len()).prop_map(|(line, value)| Mutation::Value { line, value }),
        1 => any::<usize>().prop_map(|line| Mutation::Key { line }),
        1 => any::<usize>().prop_map(|line| Mutation::Delete { line }),
        1 => any::<usize>().prop_map(|line| Mutation::Duplicate { line }),
        1 => (any::<usize>(), "\\PC{0,12}").prop_map(|(at, text)| Mutation::Insert { at, text }),
        1 => any::<usize>().prop_map(|at| Mutation::Truncate { at }),
    ]
}

/// The text after `m`, and the keys the edit touched when it names some (a refusal must name
/// one of them: a renamed key is unknown under its new name, or missing under its old one).
fn mutate(text: &str, m: &Mutation) -> (String, Vec<String>) {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let assignments: Vec<usize> = lines
        .iter()
        .enumerate()
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.starts_with('#') && !t.starts_with('[') && t.contains(" = ")
        })
        .map(|(i, _)| i)
        .collect();
    let pick = |line: usize| assignments[line % assignments.len()];
    let key_of = |l: &str| l.split(" = ").next().unwrap().trim().to_owned();
    let boundary = |at: usize| {
        let mut at = at % (text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        at
    };
    match m {
        Mutation::Value { line, value } => {
            let i = pick(*line);
            let key = key_of(&lines[i]);
            lines[i] = format!("{key} = {}", VALUES[*value]);
            (lines.join("\n"), vec![key])
        }
        Mutation::Key { line } => {
            let i = pick(*line);
            let key = key_of(&lines[i]);
            lines[i] = lines[i].replacen(&key, &format!("{key}-x"), 1);
            (lines.join("\n"), vec![format!("{key}-x"), key])
        }
        Mutation::Delete { line } => {
            lines.remove(pick(*line));
            (lines.join("\n"), vec![])
        }
        Mutation::Duplicate { line } => {
            let i = pick(*line);
            let key = key_of(&lines[i]);
            lines.insert(i, lines[i].clone());
            (lines.join("\n"), vec![key])
        }
        Mutation::Insert { at, text: extra } => {
            let at = boundary(*at);
            (format!("{}{extra}{}", &text[..at], &text[at..]), vec![])
        }
        Mutation::Truncate { at } => (text[..boundary(*at)].to_owned(), vec![]),
    }
}

/// The refusal names the file and, when the edit touched keys, one of them (its last part:
/// the messages write table paths as `event[2].at-s` and the TOML errors quote the line).
fn names_file_and_key(
    message: &str,
    file: &Path,
    keys: &[String],
    what: &str,
) -> Result<(), TestCaseError> {
    let file_name = file.file_name().unwrap().to_string_lossy();
    prop_assert!(
        message.contains(&*file_name),
        "{what}: the error does not name the file {file_name}: {message}"
    );
    prop_assert!(
        keys.is_empty() || keys.iter().any(|k| message.contains(k.as_str())),
        "{what}: the error names none of the keys {keys:?}: {message}"
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(256))]

    /// Any text: refused naming the file, or (rarely) accepted; never a panic or a hang.
    #[test]
    fn any_text_as_a_scenario_is_refused_naming_the_file(text in "\\PC{0,200}") {
        let path = configs().join("scenarios/fuzzed.toml");
        let p = path.clone();
        if let Err(message) = guarded(text, move |t| check_scenario(t, &p))? {
            names_file_and_key(&message, &path, &[], "any text")?;
        }
    }

    /// Any text as a sail.
    #[test]
    fn any_text_as_a_sail_is_refused_naming_the_file(text in "\\PC{0,200}") {
        let path = configs().join("sails/fuzzed.toml");
        let p = path.clone();
        if let Err(message) = guarded(text, move |t| parse_sail(t, &p))? {
            names_file_and_key(&message, &path, &[], "any text")?;
        }
    }

    /// TOML-shaped text (keys of the scenario with any value) reaches the checks past the
    /// syntax.
    #[test]
    fn scenario_shaped_text_is_refused_naming_the_file(
        duration in prop::sample::select(VALUES),
        rtf in prop::sample::select(VALUES),
        at in prop::sample::select(VALUES),
        kind in prop::sample::select(&["kill", "pause", "restart", "delay", "drop", "slow-compute", "cpu-hog", "setpoint", "x"][..]),
    ) {
        let text = format!(
            "sail = \"../sails/small.toml\"\nduration-s = {duration}\nmode = \"realtime\"\nrtf = {rtf}\n\
             [controller]\nlaw = \"spin-rate\"\n[[event]]\nat-s = {at}\nkind = \"{kind}\"\n"
        );
        let path = configs().join("scenarios/fuzzed.toml");
        let p = path.clone();
        if let Err(message) = guarded(text, move |t| check_scenario(t, &p))? {
            names_file_and_key(&message, &path, &[], "scenario-shaped")?;
        }
    }
}

proptest! {
    #![proptest_config(config(384))]

    /// Every shipped scenario, edited once: accepted, or refused naming the file and the key
    /// the edit touched.
    #[test]
    fn a_mutated_shipped_scenario_is_refused_naming_the_file_and_key(
        file in any::<prop::sample::Index>(),
        m in mutation(),
    ) {
        let files = shipped("scenarios");
        let (path, text) = file.get(&files).clone();
        let (mutated, keys) = mutate(&text, &m);
        let p = path.clone();
        if let Err(message) = guarded(mutated, move |t| check_scenario(t, &p))? {
            names_file_and_key(&message, &path, &keys, &format!("{m:?}"))?;
        }
    }

    /// Every shipped sail, edited once.
    #[test]
    fn a_mutated_shipped_sail_is_refused_naming_the_file_and_key(
        file in any::<prop::sample::Index>(),
        m in mutation(),
    ) {
        let files = shipped("sails");
        let (path, text) = file.get(&files).clone();
        let (mutated, keys) = mutate(&text, &m);
        let p = path.clone();
        if let Err(message) = guarded(mutated, move |t| parse_sail(t, &p))? {
            names_file_and_key(&message, &path, &keys, &format!("{m:?}"))?;
        }
    }
}

#[test]
fn every_shipped_file_is_accepted_unmutated() {
    for (path, text) in shipped("scenarios") {
        check_scenario(&text, &path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
    for (path, text) in shipped("sails") {
        parse_sail(&text, &path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

// Inputs the properties above once broke, kept as named cases.

/// `sail = ""` named the scenarios folder ("configs/scenarios/: cannot read: Is a directory"),
/// neither the scenario nor the key.
#[test]
fn an_empty_sail_path_names_the_scenario_and_the_key() {
    let path = configs().join("scenarios/margin-pd-reduced.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text.replace("sail = \"../sails/reduced.toml\"", "sail = \"\"");
    assert_ne!(edited, text);
    let message = check_scenario(&edited, &path).unwrap_err();
    assert!(
        message.contains("margin-pd-reduced.toml: key `sail`: cannot read"),
        "{message}"
    );
}

/// `actuators.max-voltage-v = 0` was reported as "key `propulsion.voltage-v` = 20000:
/// expected a number in [0, 0]", without the key that set the bound; a NaN
/// `controller.spin-rate-rad-s` as key `controller`.
#[test]
fn a_bound_set_by_another_key_names_that_key() {
    let path = configs().join("sails/default.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = format!("{text}\n");
    let edited = if text.contains("max-voltage-v") {
        text.lines()
            .map(|l| {
                if l.trim_start().starts_with("max-voltage-v") {
                    "max-voltage-v = 0".to_owned()
                } else {
                    l.to_owned()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    } else {
        format!("{text}[actuators]\nmax-voltage-v = 0\n")
    };
    let message = parse_sail(&edited, &path).unwrap_err();
    assert!(
        message.contains("propulsion.voltage-v") && message.contains("actuators.max-voltage-v = 0"),
        "{message}"
    );
}

#[test]
fn a_non_finite_setpoint_names_its_key() {
    let path = configs().join("scenarios/quickstart.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text.replacen("spin-rate-rad-s = 0.004\n", "spin-rate-rad-s = nan\n", 1);
    assert_ne!(edited, text);
    let message = check_scenario(&edited, &path).unwrap_err();
    assert!(
        message.contains("key `controller.spin-rate-rad-s`"),
        "{message}"
    );
}

/// `spin-rate-rad-s = ""` in a setpoint event was "key `event[0]`: invalid type: string "",
/// expected f64", without the field.
#[test]
fn a_bad_event_field_names_the_field() {
    let path = configs().join("scenarios/quickstart.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text.replacen("spin-rate-rad-s = 0.00405", "spin-rate-rad-s = \"\"", 1);
    assert_ne!(edited, text);
    let message = check_scenario(&edited, &path).unwrap_err();
    assert!(
        message.contains("key `event[0].spin-rate-rad-s`"),
        "{message}"
    );
}

/// `law-config = { a = 1 }` was refused as key `controller` with a TOML error at "line 1" of
/// the re-serialised table.
#[test]
fn a_bad_law_config_names_the_law_config_key() {
    let path = configs().join("scenarios/study-6.4.2-hub-and-units-10km.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let edited = text
        .lines()
        .map(|l| {
            if l.starts_with("law-config = ") {
                "law-config = { a = 1 }"
            } else {
                l
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_ne!(edited, text);
    let message = check_scenario(&edited, &path).unwrap_err();
    assert!(message.contains("key `controller.law-config`"), "{message}");
}
