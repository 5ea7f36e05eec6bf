//! Writing the bench's output files so that none is ever left looking complete when it is
//! not: each is written beside its final name and renamed into place (a rename within one
//! folder is atomic), and every error names the file. A full disk leaves no report.json, not
//! a truncated one.

use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `contents` to `path` through a temporary file in the same folder
/// (`.<name>.tmp-<pid>`), flushed to disk, then renamed. On any error the temporary file is
/// removed, `path` is left as it was, and the error reads `writing <path>: <cause>`.
pub fn write_atomic(path: &Path, contents: impl AsRef<[u8]>) -> anyhow::Result<()> {
    let tmp = temporary_name(path);
    let written = (|| {
        let mut file = std::fs::File::create(&tmp)?;
        file.write_all(contents.as_ref())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written.with_context(|| format!("writing {}", path.display()))
}

/// `.<name>.tmp-<pid>` beside `path`.
fn temporary_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_replace_the_file_whole_and_a_failure_names_it_and_leaves_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("report.json");
        write_atomic(&path, "{\"a\": 1}").unwrap();
        write_atomic(&path, "{\"a\": 2}").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "{\"a\": 2}");
        // A folder in the way of the rename: the write fails, names the file, keeps nothing.
        let blocked = dir.path().join("plots");
        std::fs::create_dir(&blocked).unwrap();
        std::fs::write(blocked.join("x"), "").unwrap();
        let e = write_atomic(&blocked, "svg").unwrap_err();
        assert!(format!("{e:#}").starts_with(&format!("writing {}: ", blocked.display())));
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        assert_eq!(names.len(), 2, "no temporary file left: {names:?}");
    }
}
