//! Setting a scenario key by its dotted path in the scenario's TOML document, before the
//! scenario is parsed: every key of the format is settable and is validated exactly as in a
//! file. `sail.<path>` and `controller.law-config.<path>` reach into the sail file and the law
//! configuration file when the scenario names files; the overridden files are written beside
//! the point's scenario.

use super::SweepError;
use std::path::{Path, PathBuf};

/// One segment of a dotted key: `controller`, or `event[3]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Segment {
    /// The table key.
    pub name: String,
    /// The array index, for `name[i]`.
    pub index: Option<usize>,
}

/// Split `event[3].delay-ms` into segments.
pub fn parse_key(key: &str) -> Result<Vec<Segment>, SweepError> {
    let bad = || SweepError::BadKey {
        key: key.to_string(),
        why: "expected dotted names with optional [index], e.g. `event[3].at-s`".into(),
    };
    let mut out = Vec::new();
    for part in key.split('.') {
        let (name, index) = match part.split_once('[') {
            None => (part, None),
            Some((name, rest)) => {
                let digits = rest.strip_suffix(']').ok_or_else(bad)?;
                (name, Some(digits.parse::<usize>().map_err(|_| bad())?))
            }
        };
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(bad());
        }
        out.push(Segment {
            name: name.to_string(),
            index,
        });
    }
    Ok(out)
}

/// The keys a table holds, for messages.
fn listing(table: &toml::Table) -> String {
    if table.is_empty() {
        return "nothing (only defaults)".into();
    }
    table
        .keys()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Where a key first leaves what the document holds: the dotted path of the existing table
/// and the missing key, with what exists there.
#[derive(Debug, Clone, PartialEq)]
pub struct Missing {
    /// The segment that the document lacks (its name).
    pub name: String,
    /// The table it was looked up in, dotted (`""` for the top level).
    pub at: String,
    /// The keys present there.
    pub present: String,
    /// Every segment created below it, `(table, name)`, the first one's included.
    pub created: Vec<(String, String)>,
}

/// Set `value` at `path` below `table`; intermediate tables that are absent are created (the
/// format's parser decides whether they exist). `label` names `table` in messages. Returns
/// where the document first lacked the path, if it did.
pub fn set_in(
    table: &mut toml::Table,
    path: &[Segment],
    value: toml::Value,
    key: &str,
    label: &str,
) -> Result<Option<Missing>, SweepError> {
    let mut node = table;
    let mut missing = None;
    let mut at = label.to_string();
    for (i, seg) in path.iter().enumerate() {
        let last = i + 1 == path.len();
        if !node.contains_key(&seg.name) {
            missing
                .get_or_insert_with(|| Missing {
                    name: seg.name.clone(),
                    at: at.clone(),
                    present: listing(node),
                    created: Vec::new(),
                })
                .created
                .push((at.clone(), seg.name.clone()));
            if seg.index.is_some() {
                return Err(SweepError::BadKey {
                    key: key.into(),
                    why: format!(
                        "`{}` is not in the document (at {}: {}), so it has no entry {}",
                        seg.name,
                        if at.is_empty() { "the top level" } else { &at },
                        listing(node),
                        seg.index.unwrap_or(0)
                    ),
                });
            }
            if last {
                node.insert(seg.name.clone(), value);
                return Ok(missing);
            }
            node.insert(seg.name.clone(), toml::Value::Table(toml::Table::new()));
        }
        let here = if at.is_empty() {
            seg.name.clone()
        } else {
            format!("{at}.{}", seg.name)
        };
        let slot = node.get_mut(&seg.name).expect("present");
        let slot = match seg.index {
            None => slot,
            Some(idx) => {
                let toml::Value::Array(items) = slot else {
                    return Err(SweepError::BadKey {
                        key: key.into(),
                        why: format!("`{here}` is a {}, not a list", slot.type_str()),
                    });
                };
                let n = items.len();
                items.get_mut(idx).ok_or_else(|| SweepError::BadKey {
                    key: key.into(),
                    why: format!(
                        "`{here}` has {n} entries ({here}[0] .. {here}[{}])",
                        n.max(1) - 1
                    ),
                })?
            }
        };
        let here = match seg.index {
            Some(idx) => format!("{here}[{idx}]"),
            None => here,
        };
        if last {
            *slot = value;
            return Ok(missing);
        }
        let type_str = slot.type_str();
        let toml::Value::Table(next) = slot else {
            return Err(SweepError::BadKey {
                key: key.into(),
                why: format!("`{here}` is a {type_str}, not a table"),
            });
        };
        node = next;
        at = here;
    }
    Ok(missing)
}

/// The texts of one point: its scenario, and the sail and law configuration files when a
/// swept key reached into files the scenario names.
#[derive(Debug, Clone, PartialEq)]
pub struct PointFiles {
    /// `scenario.toml`.
    pub scenario: String,
    /// `sail.toml` (the scenario then says `sail = "sail.toml"`).
    pub sail: Option<String>,
    /// `law-config.toml` (the scenario then says `law-config = "law-config.toml"`).
    pub law: Option<String>,
    /// `mode` of the point is `realtime`.
    pub realtime: bool,
    /// For each setting, where the document first lacked its path.
    pub missing: Vec<Option<Missing>>,
}

/// The file names the overridden sail and law configuration get in a point's folder.
pub const SAIL_FILE: &str = "sail.toml";
/// See [`SAIL_FILE`].
pub const LAW_FILE: &str = "law-config.toml";

fn read_table(path: &Path) -> Result<toml::Table, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Read {
        file: path.to_path_buf(),
        source,
    })?;
    toml::from_str(&text).map_err(|source| SweepError::Toml {
        file: path.to_path_buf(),
        source: Box::new(source),
    })
}

fn absolute(dir: &Path, rel: &str) -> PathBuf {
    let p = dir.join(rel);
    std::path::absolute(&p).unwrap_or(p)
}

/// A `command` of the scenario run from the point's folder: its program, when a relative path,
/// and the script of a Python interpreter (the first argument, unless an option), as
/// `esail-bench check` resolves them, made absolute. Other arguments are the program's own.
fn absolute_command(dir: &Path, command: &mut [toml::Value]) {
    let is_relative_path =
        |s: &str| s.contains('/') && Path::new(s).is_relative() && !s.starts_with('-');
    let Some(toml::Value::String(program)) = command.first().cloned() else {
        return;
    };
    let is_python = Path::new(&program)
        .file_name()
        .and_then(|n| n.to_str())
        .is_some_and(|n| n.starts_with("python"));
    if is_relative_path(&program) {
        command[0] = toml::Value::String(absolute(dir, &program).display().to_string());
    }
    if is_python
        && let Some(toml::Value::String(script)) = command.get(1).cloned()
        && !script.starts_with('-')
        && Path::new(&script).is_relative()
    {
        command[1] = toml::Value::String(absolute(dir, &script).display().to_string());
    }
}

/// Build the point's files: the scenario `base` (text of the file `base_file`) with each
/// `(key, value)` set. Relative paths of the scenario (`sail`, `controller.law-config`, the
/// program of a `command`) are made absolute, so the scenario can live in the point's folder.
pub fn point_files(
    base: &toml::Table,
    base_file: &Path,
    settings: &[(&str, &toml::Value)],
) -> Result<PointFiles, SweepError> {
    let dir = base_file.parent().unwrap_or(Path::new("."));
    let mut doc = base.clone();
    // A relative path in the scenario is relative to the scenario file.
    if let Some(toml::Value::String(rel)) = doc.get("sail").cloned() {
        doc.insert(
            "sail".into(),
            toml::Value::String(absolute(dir, &rel).display().to_string()),
        );
    }
    if let Some(toml::Value::Table(c)) = doc.get_mut("controller")
        && let Some(toml::Value::String(rel)) = c.get("law-config").cloned()
    {
        c.insert(
            "law-config".into(),
            toml::Value::String(absolute(dir, &rel).display().to_string()),
        );
    }
    for role in ["controller", "estimator"] {
        if let Some(toml::Value::Table(t)) = doc.get_mut(role)
            && let Some(toml::Value::Array(command)) = t.get_mut("command")
        {
            absolute_command(dir, command);
        }
    }
    let mut sail: Option<toml::Table> = None;
    let mut law: Option<toml::Table> = None;
    let mut missing = Vec::new();
    for (key, value) in settings {
        let path = parse_key(key)?;
        let into_sail = path.len() > 1
            && path[0].name == "sail"
            && path[0].index.is_none()
            && matches!(doc.get("sail"), Some(toml::Value::String(_)));
        let into_law = path.len() > 2
            && path[0].name == "controller"
            && path[1].name == "law-config"
            && path[..2].iter().all(|s| s.index.is_none())
            && matches!(
                doc.get("controller").and_then(|c| c.get("law-config")),
                Some(toml::Value::String(_))
            );
        let m = if into_sail {
            if sail.is_none() {
                let Some(toml::Value::String(p)) = doc.get("sail") else {
                    unreachable!("checked above")
                };
                let p = PathBuf::from(p);
                let mut t = read_table(&p)?;
                absolute_csv(&mut t, p.parent().unwrap_or(Path::new(".")));
                sail = Some(t);
            }
            let t = sail.as_mut().expect("loaded");
            set_in(t, &path[1..], (*value).clone(), key, "sail")?
        } else if into_law {
            if law.is_none() {
                let p = doc["controller"]["law-config"]
                    .as_str()
                    .expect("checked above")
                    .to_string();
                law = Some(read_table(Path::new(&p))?);
            }
            let t = law.as_mut().expect("loaded");
            set_in(
                t,
                &path[2..],
                (*value).clone(),
                key,
                "controller.law-config",
            )?
        } else {
            set_in(&mut doc, &path, (*value).clone(), key, "")?
        };
        missing.push(m);
    }
    if sail.is_some() {
        doc.insert("sail".into(), toml::Value::String(SAIL_FILE.into()));
    }
    if law.is_some()
        && let Some(toml::Value::Table(c)) = doc.get_mut("controller")
    {
        c.insert("law-config".into(), toml::Value::String(LAW_FILE.into()));
    }
    let realtime = doc.get("mode").and_then(toml::Value::as_str) == Some("realtime");
    let ser = |t: &toml::Table| toml::to_string(t).expect("a TOML table serializes");
    Ok(PointFiles {
        scenario: ser(&doc),
        sail: sail.as_ref().map(ser),
        law: law.as_ref().map(ser),
        realtime,
        missing,
    })
}

/// A relative `solar-wind.csv-file` of a sail file is relative to that file: make it absolute
/// before the sail is written elsewhere.
fn absolute_csv(sail: &mut toml::Table, dir: &Path) {
    if let Some(toml::Value::Table(w)) = sail.get_mut("solar-wind")
        && let Some(toml::Value::String(rel)) = w.get("csv-file").cloned()
    {
        w.insert(
            "csv-file".into(),
            toml::Value::String(absolute(dir, &rel).display().to_string()),
        );
    }
}

impl PointFiles {
    /// Write the files into `dir` (created); the scenario's path.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, SweepError> {
        let io = |file: PathBuf| move |source| SweepError::Write { file, source };
        std::fs::create_dir_all(dir).map_err(io(dir.to_path_buf()))?;
        for (name, text) in [
            (SAIL_FILE, self.sail.as_ref()),
            (LAW_FILE, self.law.as_ref()),
            ("scenario.toml", Some(&self.scenario)),
        ] {
            if let Some(text) = text {
                let p = dir.join(name);
                std::fs::write(&p, text).map_err(io(p.clone()))?;
            }
        }
        Ok(dir.join("scenario.toml"))
    }
}

/// Parse one value as TOML (`1e3`, `true`, `"a"`, `[1, 2]`); anything that is not a TOML
/// value is taken as a bare string (`realtime`).
pub fn parse_value(text: &str) -> toml::Value {
    let text = text.trim();
    toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(text.to_string()))
}

/// Split a comma-separated list at the commas outside brackets and quotes.
pub fn split_list(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut quote: Option<char> = None;
    let mut cur = String::new();
    for c in text.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                out.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    out.push(cur);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        toml::from_str(text).unwrap()
    }

    #[test]
    fn keys_split_into_names_and_indices() {
        let p = parse_key("event[3].delay-ms").unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p[0].index, Some(3));
        assert_eq!(p[1].name, "delay-ms");
        assert!(parse_key("a..b").is_err());
        assert!(parse_key("event[x]").is_err());
    }

    #[test]
    fn setting_replaces_creates_and_reports_what_was_missing() {
        let mut t = table("a = 1\n[c]\nx = 2\n[[event]]\nat-s = 1\n");
        let v = toml::Value::Integer(5);
        let key = |k| parse_key(k).unwrap();
        assert_eq!(set_in(&mut t, &key("a"), v.clone(), "a", "").unwrap(), None);
        let m = set_in(&mut t, &key("plant.cpu"), v.clone(), "plant.cpu", "")
            .unwrap()
            .unwrap();
        assert_eq!((m.name.as_str(), m.at.as_str()), ("plant", ""));
        assert_eq!(t["plant"]["cpu"].as_integer(), Some(5));
        set_in(&mut t, &key("event[0].at-s"), v.clone(), "k", "").unwrap();
        assert_eq!(t["event"][0]["at-s"].as_integer(), Some(5));
        let e = set_in(
            &mut t,
            &key("event[4].at-s"),
            v.clone(),
            "event[4].at-s",
            "",
        );
        assert!(e.unwrap_err().to_string().contains("has 1 entries"));
        let e = set_in(&mut t, &key("a.b"), v, "a.b", "");
        assert!(e.unwrap_err().to_string().contains("not a table"));
    }

    #[test]
    fn keys_into_named_files_override_a_copy_and_point_the_scenario_at_it() {
        let repo = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
        let base = table(
            "sail = \"../sails/small.toml\"\nduration-s = 5\n[controller]\nlaw = \"spin-rate\"\n",
        );
        let file = repo.join("configs/scenarios/x.toml");
        let v = toml::Value::Integer(6);
        let f = point_files(&base, &file, &[("sail.mesh.main-tethers", &v)]).unwrap();
        let sail: toml::Table = toml::from_str(f.sail.as_deref().unwrap()).unwrap();
        assert_eq!(sail["mesh"]["main-tethers"].as_integer(), Some(6));
        assert!(
            f.scenario.contains("sail = \"sail.toml\""),
            "{}",
            f.scenario
        );
        // Without a key into the sail, the scenario names the original file, absolute.
        let d = toml::Value::Integer(9);
        let f = point_files(&base, &file, &[("duration-s", &d)]).unwrap();
        assert!(f.sail.is_none());
        let doc: toml::Table = toml::from_str(&f.scenario).unwrap();
        assert!(Path::new(doc["sail"].as_str().unwrap()).is_absolute());
    }

    #[test]
    fn a_command_of_your_own_is_found_from_the_point_folder() {
        let base = table(
            "sail = {}\n[controller]\ncommand = [\"../../sdk/c/build/spin_rate\", \"--k-t\", \"./20\"]\n\
             [estimator]\ncommand = [\"python3\", \"est.py\", \"data/x.csv\"]\n",
        );
        let file = Path::new("/repo/configs/scenarios/x.toml");
        let d = toml::Value::Integer(9);
        let f = point_files(&base, file, &[("duration-s", &d)]).unwrap();
        let doc: toml::Table = toml::from_str(&f.scenario).unwrap();
        let command = |role: &str| -> Vec<String> {
            doc[role]["command"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_str().unwrap().to_string())
                .collect()
        };
        // The program and a Python script, as check resolves them; other arguments unchanged.
        assert_eq!(
            command("controller"),
            [
                "/repo/configs/scenarios/../../sdk/c/build/spin_rate",
                "--k-t",
                "./20"
            ]
        );
        assert_eq!(
            command("estimator"),
            ["python3", "/repo/configs/scenarios/est.py", "data/x.csv"]
        );
    }

    #[test]
    fn values_parse_as_toml_or_bare_strings() {
        assert_eq!(parse_value("2"), toml::Value::Integer(2));
        assert_eq!(parse_value("2.5e3"), toml::Value::Float(2500.0));
        assert_eq!(parse_value("true"), toml::Value::Boolean(true));
        assert_eq!(
            parse_value("realtime"),
            toml::Value::String("realtime".into())
        );
        assert_eq!(parse_value("\"a,b\""), toml::Value::String("a,b".into()));
        assert_eq!(split_list("1,[2,3],\"a,b\""), vec!["1", "[2,3]", "\"a,b\""]);
    }
}
