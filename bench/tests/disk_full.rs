//! A run whose output folder fills up (a 256 KiB tmpfs, mounted by the test: it needs root,
//! which CI has): the verdict and summary still reach stdout, every output that could not be
//! written is named on stderr with the cause, the run exits 1, and no partial report.json or
//! temporary file is left looking complete. Off CI without root it says it skipped.

mod support;

use std::path::{Path, PathBuf};
use std::process::Command;
use support::*;

/// A tmpfs of `size` mounted at `dir/mnt`, unmounted on drop.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(dir: &Path, size: &str) -> SmallDisk {
        let mnt = dir.join("mnt");
        std::fs::create_dir(&mnt).unwrap();
        let status = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(&mnt)
            .status()
            .expect("running mount");
        assert!(status.success(), "mount -t tmpfs failed: {status}");
        SmallDisk(mnt)
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(&self.0).status();
    }
}

#[test]
fn a_full_disk_names_each_unwritten_file_keeps_the_verdict_on_stdout_and_leaves_no_partial_report()
{
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } != 0 {
        assert!(
            !in_ci(),
            "mounting a tmpfs needs root (CI=true: a skip fails)"
        );
        eprintln!("SKIPPED: mounting a tmpfs needs root");
        return;
    }
    ensure_process_binaries();
    let dir = tempfile::tempdir().unwrap();
    let disk = SmallDisk::mount(dir.path(), "256k");
    // The default sail for 60 s writes about 500 KiB of record: the disk fills during the run.
    let scenario = write(
        dir.path(),
        "disk-full.toml",
        "name = \"disk-full\"\nsail = {}\nduration-s = 60\n[controller]\nlaw = \"spin-rate\"\n\
         [calibration]\nenabled = false\n",
    );
    let out = disk.0.join("out");
    let p = prefix("full");
    let result = run_scenario(&scenario, &out, &p);
    let stdout = String::from_utf8_lossy(&result.stdout);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(1), "{stdout}\n{stderr}");
    assert!(
        stdout.starts_with("PASS  disk-full"),
        "verdict on stdout:\n{stdout}"
    );
    assert!(
        stdout.contains("  shape    "),
        "summary on stdout:\n{stdout}"
    );
    for file in [
        "run.mcap",
        "report.json",
        "summary.txt",
        "plots/spin_rate.svg",
    ] {
        let line = format!("writing {}: ", out.join(file).display());
        assert!(
            stderr
                .lines()
                .any(|l| l.contains(&line) && l.contains("No space left on device")),
            "stderr does not name {file} and the cause:\n{stderr}"
        );
    }
    // Nothing half-written looks complete: no report.json, no temporary file.
    assert!(!out.join("report.json").exists(), "a partial report.json");
    let temporary: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(temporary.is_empty(), "{temporary:?}");
    assert_nothing_left(&p);
}
