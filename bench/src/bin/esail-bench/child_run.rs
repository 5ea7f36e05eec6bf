//! One `esail-bench run` as a child process: how `validate` and `sweep` run each scenario, so
//! a crash, a hang or leaked state of one run never reaches the others.

use std::path::Path;
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// How the child ended.
#[derive(Debug, Clone, Copy)]
pub struct Ended {
    /// Its exit status.
    pub status: ExitStatus,
    /// Wall time from the start to the exit, s.
    pub wall_s: f64,
}

/// Run `exe run SCENARIO --out OUT [--prefix P]` and wait for it; stdout and stderr go to `log`
/// (inherited without one). A SIGINT/SIGTERM to this process (see
/// `esail_bus::runtime::install_termination_handler`) is passed on to the child as SIGTERM, and
/// the child then ends with its interrupted verdict.
pub fn run(
    exe: &Path,
    scenario: &Path,
    out: &Path,
    prefix: Option<&str>,
    log: Option<std::fs::File>,
) -> std::io::Result<Ended> {
    let mut cmd = Command::new(exe);
    cmd.arg("run").arg(scenario).arg("--out").arg(out);
    if let Some(p) = prefix {
        cmd.arg("--prefix").arg(p);
    }
    if let Some(log) = log {
        cmd.stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log);
    }
    // A killed validate or sweep stops its run (which stops its processes).
    esail_bus::runtime::die_with_parent(&mut cmd);
    let started = Instant::now();
    let mut child = cmd.spawn()?;
    let mut forwarded = false;
    let status = loop {
        if let Some(status) = child.try_wait()? {
            break status;
        }
        if esail_bus::runtime::termination_requested() && !forwarded {
            // SAFETY: kill(2) on our own child's pid.
            unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
            forwarded = true;
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Ok(Ended {
        status,
        wall_s: started.elapsed().as_secs_f64(),
    })
}
