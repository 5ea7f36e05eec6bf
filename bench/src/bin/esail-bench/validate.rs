//! `esail-bench validate`: run the shipped scenarios one after the other (each in its own
//! `esail-bench run` process) and print a table of verdicts.

use crate::Failure;
use esail_bench::scenario::{Scenario, ScenarioClass};
use std::path::PathBuf;

/// Arguments of `esail-bench validate`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
    esail-bench validate                       # the fast (CI) scenarios\n  \
    esail-bench validate --long                # the long (study validation) ones too\n  \
    esail-bench validate --long --filter coning --out out/validation\n\n\
    Exit status 0 when every scenario run passes, 1 otherwise.")]
pub struct ValidateArgs {
    /// Directory of scenarios.
    #[arg(long, default_value = "configs/scenarios")]
    dir: PathBuf,
    /// Only scenarios whose file name contains this.
    #[arg(long)]
    filter: Option<String>,
    /// Also run the scenarios of class `long`.
    #[arg(long)]
    long: bool,
    /// Only the scenarios of class `long`.
    #[arg(long, conflicts_with = "long")]
    only_long: bool,
    /// Output directory (one subdirectory per scenario).
    #[arg(long, default_value = "out/validate")]
    out: PathBuf,
}

/// Run them; exit 0 when all pass.
pub fn validate(a: ValidateArgs) -> Result<i32, Failure> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(&a.dir)
        .map_err(|e| Failure::Config(anyhow::anyhow!("{}: {e}", a.dir.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .filter(|p| {
            a.filter.as_ref().is_none_or(|f| {
                p.file_name()
                    .is_some_and(|n| n.to_string_lossy().contains(f.as_str()))
            })
        })
        .collect();
    files.sort();
    let exe = std::env::current_exe().map_err(|e| Failure::Config(e.into()))?;
    let mut rows = Vec::new();
    let mut all_pass = true;
    for file in files {
        let scenario = match Scenario::load(&file) {
            Ok(s) => s,
            Err(e) => {
                rows.push((
                    file.display().to_string(),
                    "INVALID".to_string(),
                    0.0,
                    e.to_string(),
                ));
                all_pass = false;
                continue;
            }
        };
        let wanted = match scenario.class {
            ScenarioClass::Fast => !a.only_long,
            ScenarioClass::Long => a.long || a.only_long,
        };
        if !wanted {
            continue;
        }
        let out = a.out.join(&scenario.name);
        eprintln!(
            "esail-bench validate: {} ({:?})",
            scenario.name, scenario.class
        );
        let ended = crate::child_run::run(&exe, &file, &out, None, None)
            .map_err(|e| Failure::Run(e.into()))?;
        let (status, wall) = (ended.status, ended.wall_s);
        let verdict = match status.code() {
            Some(0) => "PASS",
            Some(1) => "FAIL",
            Some(2) => "CONFIG",
            Some(130) => "INTERRUPTED",
            _ => "CRASH",
        };
        all_pass &= verdict == "PASS";
        let failed: Vec<String> = std::fs::read_to_string(out.join("report.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|r| r["assertions"].as_array().cloned())
            .unwrap_or_default()
            .iter()
            .filter(|a| a["passed"] == false)
            .map(|a| format!("{}={}", a["metric"].as_str().unwrap_or("?"), a["value"]))
            .collect();
        rows.push((
            scenario.name.clone(),
            verdict.to_string(),
            wall,
            failed.join(", "),
        ));
        if status.code() == Some(130) {
            break;
        }
    }
    println!(
        "{:<36} {:<8} {:>9}  failed assertions",
        "scenario", "verdict", "wall s"
    );
    for (name, verdict, wall, failed) in &rows {
        println!("{name:<36} {verdict:<8} {wall:>9.1}  {failed}");
    }
    Ok(if all_pass { 0 } else { 1 })
}
