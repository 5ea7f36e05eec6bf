//! `esail-bench diff A B`: compare two runs (run folders or MCAP records) — their metrics,
//! assertions, records bit for bit, schedules and key signals — print the table and write
//! `diff.json`, `diff.txt` and overlay plots (docs/replay.md, "How to compare a change").

use crate::Failure;
use crate::replay::read_record;
use anyhow::Context;
use clap::Args;
use esail_bench::diff::{RunDiff, RunInput};
use std::path::{Path, PathBuf};

/// Arguments of `esail-bench diff`.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    esail-bench diff out/night out/night-replay\n  \
    esail-bench diff out/a/run.mcap out/b/run.mcap --out out/a-vs-b\n  \
    esail-bench diff out/a out/b --tolerance 1e-9 --all\n\n\
    A and B are run folders (holding run.mcap, and report.json for the assertions) or MCAP\n\
    records. Exit status: 0 the two runs' physics is identical (every state, estimate and\n\
    command bit for bit; with --tolerance: every physics and control metric within it), 1 it\n\
    differs, 2 bad input (a missing file, a folder that is not a run, an unreadable record).\n\
    Writes diff.json, diff.txt and diff-plots/*.svg into the output directory.")]
pub struct DiffArgs {
    /// Run A (a run folder or its run.mcap).
    pub a: PathBuf,
    /// Run B.
    pub b: PathBuf,
    /// Output directory (default: out/diff-<unix time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Relative tolerance of a loose comparison: a metric whose |B − A| is at most this times
    /// max(|A|, |B|) is unchanged, and the runs count as identical (exit 0) when every
    /// physics and control metric is (default: exact, and the records decide).
    #[arg(long, value_parser = parse_tolerance)]
    pub tolerance: Option<f64>,
    /// Print every metric, not only the changed ones.
    #[arg(long)]
    pub all: bool,
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        _ => Err(format!(
            "expected a relative tolerance, a number >= 0 (1e-9), found {s:?}"
        )),
    }
}

/// Reads one side: a run folder (its `run.mcap` and `report.json`) or a record (and the
/// `report.json` beside it when the record is a run folder's `run.mcap`). Bad input is
/// [`Failure::Config`] naming the file.
pub fn read_run(path: &Path) -> Result<RunInput, Failure> {
    let bad = |m: String| Failure::Config(anyhow::anyhow!(m));
    let (mcap, report) = if path.is_dir() {
        let mcap = path.join("run.mcap");
        if !mcap.is_file() {
            return Err(bad(format!(
                "{}: not a run folder (it has no run.mcap; a run with [record] enabled = \
                 false cannot be compared)",
                path.display()
            )));
        }
        (mcap, Some(path.join("report.json")))
    } else if path.is_file() {
        let beside = (path.file_name() == Some("run.mcap".as_ref()))
            .then(|| path.with_file_name("report.json"));
        (path.to_path_buf(), beside)
    } else {
        return Err(bad(format!("{}: no such file or folder", path.display())));
    };
    let record = read_record(&mcap)?;
    if !record.metadata.contains_key("run_id") || record.topic("/state").is_empty() {
        return Err(bad(format!(
            "{}: not the record of a run (no esail run metadata or no /state messages)",
            mcap.display()
        )));
    }
    let report = match report.filter(|p| p.is_file()) {
        None => None,
        Some(p) => {
            let text = std::fs::read_to_string(&p)
                .with_context(|| format!("reading {}", p.display()))
                .map_err(Failure::Config)?;
            Some(
                serde_json::from_str(&text)
                    .with_context(|| format!("{}: not a report", p.display()))
                    .map_err(Failure::Config)?,
            )
        }
    };
    Ok(RunInput {
        label: path.display().to_string(),
        record,
        report,
    })
}

/// Compares `b` with `a` and writes `diff.json`, `diff.txt` and `diff-plots/*.svg` into `out`;
/// the diff (with its plots listed).
pub fn write_diff(
    a: &RunInput,
    b: &RunInput,
    tolerance: Option<f64>,
    all_metrics: bool,
    out: &Path,
) -> anyhow::Result<(RunDiff, String)> {
    let mut diff = RunDiff::compare(a, b, tolerance);
    let plots = esail_bench::plots::diff::overlay_plots(&a.record, &b.record, &a.label, &b.label)?;
    let plot_dir = out.join("diff-plots");
    std::fs::create_dir_all(&plot_dir)
        .with_context(|| format!("creating {}", plot_dir.display()))?;
    for (name, svg) in &plots {
        esail_bench::files::write_atomic(&plot_dir.join(name), svg)?;
        diff.plots.push(format!("diff-plots/{name}"));
    }
    let table = diff.table_with(all_metrics);
    esail_bench::files::write_atomic(&out.join("diff.txt"), &table)?;
    esail_bench::files::write_atomic(&out.join("diff.json"), serde_json::to_string_pretty(&diff)?)?;
    Ok((diff, table))
}

/// `esail-bench diff`; the exit code.
pub fn diff(args: DiffArgs) -> Result<i32, Failure> {
    let a = read_run(&args.a)?;
    let b = read_run(&args.b)?;
    let out = args.out.unwrap_or_else(|| {
        let secs = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        PathBuf::from("out").join(format!("diff-{secs}"))
    });
    let (diff, table) = write_diff(&a, &b, args.tolerance, args.all, &out).map_err(Failure::Run)?;
    print!("{table}");
    println!("written: {}", out.join("diff.json").display());
    Ok(diff.exit_code())
}
