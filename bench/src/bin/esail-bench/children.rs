//! The child processes of a run: found beside the `esail-bench` executable, started with their
//! output in log files, watched for exits, signalled, restarted, and always reaped.

use anyhow::{Context, bail};
use std::fs::OpenOptions;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Which process.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// esail-plant.
    Plant,
    /// esail-estimator.
    Estimator,
    /// esail-controller.
    Controller,
}

impl Role {
    /// "plant", "estimator", "controller".
    pub fn as_str(self) -> &'static str {
        match self {
            Role::Plant => "plant",
            Role::Estimator => "estimator",
            Role::Controller => "controller",
        }
    }

    /// The executable's name.
    pub fn binary(self) -> &'static str {
        match self {
            Role::Plant => "esail-plant",
            Role::Estimator => "esail-estimator",
            Role::Controller => "esail-controller",
        }
    }
}

/// Under `cargo run` (which sets `CARGO` and `CARGO_MANIFEST_DIR` for the program), build the
/// three process executables with the same cargo and profile first, so that
/// `cargo run --release -p esail-bench -- run ...` works from a clean checkout and never starts
/// stale processes. A no-op when they are current.
fn build_processes_under_cargo_run(dir: &Path) -> anyhow::Result<()> {
    let (Some(cargo), Some(manifest)) = (
        std::env::var_os("CARGO"),
        std::env::var_os("CARGO_MANIFEST_DIR"),
    ) else {
        return Ok(());
    };
    let profile = dir
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("release");
    let mut cmd = Command::new(cargo);
    cmd.current_dir(manifest).args([
        "build",
        "--bins",
        "-p",
        "esail-plant",
        "-p",
        "esail-estimator",
        "-p",
        "esail-controllers",
    ]);
    match profile {
        "debug" => {}
        "release" => {
            cmd.arg("--release");
        }
        other => {
            cmd.args(["--profile", other]);
        }
    }
    eprintln!("esail-bench: building the processes ({profile}) beside esail-bench");
    let status = cmd
        .status()
        .context("running cargo build for the processes")?;
    if !status.success() {
        bail!("building the processes failed ({status})");
    }
    Ok(())
}

/// Directory holding the process executables: `$ESAIL_BIN_DIR`, else the directory of the
/// running `esail-bench` (built there first under `cargo run`).
pub fn binary_dir() -> anyhow::Result<PathBuf> {
    let dir = match std::env::var_os("ESAIL_BIN_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => std::env::current_exe()
            .context("locating the esail-bench executable")?
            .parent()
            .map(Path::to_path_buf)
            .context("esail-bench has no parent directory")?,
    };
    if std::env::var_os("ESAIL_BIN_DIR").is_none()
        && let Err(e) = build_processes_under_cargo_run(&dir)
    {
        let all_there = [Role::Plant, Role::Estimator, Role::Controller]
            .iter()
            .all(|r| dir.join(r.binary()).is_file());
        if !all_there {
            return Err(e);
        }
        eprintln!("esail-bench: warning: {e:#}; using the process executables already built");
    }
    for role in [Role::Plant, Role::Estimator, Role::Controller] {
        let path = dir.join(role.binary());
        if !path.is_file() {
            bail!(
                "{} not found in {} (build the processes first: cargo build --release \
                 --workspace, or set ESAIL_BIN_DIR)",
                role.binary(),
                dir.display()
            );
        }
    }
    Ok(dir)
}

/// A process of the user's own (`command = [...]` in the scenario) in place of a built-in one.
#[derive(Debug, Clone)]
pub struct External {
    /// The program, resolved (absolute).
    pub program: PathBuf,
    /// Its arguments, as the scenario gives them.
    pub args: Vec<String>,
    /// Environment variables added to the bench's (the run's settings).
    pub env: Vec<(String, String)>,
    /// Working directory (the scenario's).
    pub dir: PathBuf,
}

/// One child and how to start it again.
struct Managed {
    role: Role,
    /// Its name in messages: the built-in executable's, or the user's program's.
    name: String,
    program: PathBuf,
    args: Vec<String>,
    env: Vec<(String, String)>,
    dir: Option<PathBuf>,
    log: PathBuf,
    child: Option<Child>,
    /// The bench killed it on purpose (kill or restart event, or the final stop).
    expected_exit: bool,
}

/// An exit the bench did not ask for.
#[derive(Debug, Clone)]
pub struct Crash {
    /// Who.
    pub role: Role,
    /// Its name (the executable, or the user's program).
    pub name: String,
    /// Its exit status.
    pub status: ExitStatus,
    /// Its log file.
    pub log: PathBuf,
}

impl Crash {
    /// "esail-controller exited with status 3" / "... killed by signal 11".
    pub fn describe(&self) -> String {
        let how = match (self.status.code(), self.status.signal()) {
            (Some(code), _) => format!("exited with status {code}"),
            (None, Some(sig)) => format!("was killed by signal {sig}"),
            _ => "ended".to_string(),
        };
        format!("{} {how} (log: {})", self.name, self.log.display())
    }
}

/// The children of one run.
#[derive(Default)]
pub struct Children {
    list: Vec<Managed>,
    /// Restarts performed (events and crash policy).
    pub restarts: u64,
}

fn spawn_one(m: &Managed) -> anyhow::Result<Child> {
    let log = OpenOptions::new()
        .create(true)
        .append(true)
        .open(&m.log)
        .with_context(|| format!("opening {}", m.log.display()))?;
    let mut cmd = Command::new(&m.program);
    cmd.args(&m.args)
        .envs(m.env.iter().map(|(k, v)| (k, v)))
        .stdin(Stdio::null())
        .stdout(log.try_clone()?)
        .stderr(log);
    if let Some(dir) = &m.dir {
        cmd.current_dir(dir);
    }
    // No process outlives a killed bench (a paused one included).
    esail_bus::runtime::die_with_parent(&mut cmd);
    cmd.spawn()
        .with_context(|| format!("starting {}", m.program.display()))
}

impl Children {
    /// Start `role` with `args`, its output appended to `log`.
    pub fn spawn(
        &mut self,
        dir: &Path,
        role: Role,
        args: Vec<String>,
        log: PathBuf,
    ) -> anyhow::Result<()> {
        self.start(Managed {
            role,
            name: role.binary().to_string(),
            program: dir.join(role.binary()),
            args,
            env: Vec::new(),
            dir: None,
            log,
            child: None,
            expected_exit: false,
        })
    }

    /// Start the user's process `external` as `role` (watched, signalled and restarted as
    /// the built-in one would be), its output appended to `log`.
    pub fn spawn_external(
        &mut self,
        role: Role,
        external: External,
        log: PathBuf,
    ) -> anyhow::Result<()> {
        let name = external.program.file_name().map_or_else(
            || role.binary().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        self.start(Managed {
            role,
            name: format!("{name} ({} of your own)", role.as_str()),
            program: external.program,
            args: external.args,
            env: external.env,
            dir: Some(external.dir),
            log,
            child: None,
            expected_exit: false,
        })
    }

    fn start(&mut self, mut m: Managed) -> anyhow::Result<()> {
        m.child = Some(spawn_one(&m)?);
        self.list.push(m);
        Ok(())
    }

    /// The name of `role` in messages (the user's program for a process of their own).
    pub fn name(&self, role: Role) -> String {
        self.list
            .iter()
            .find(|m| m.role == role)
            .map_or_else(|| role.binary().to_string(), |m| m.name.clone())
    }

    fn find(&mut self, role: Role) -> Option<&mut Managed> {
        self.list.iter_mut().find(|m| m.role == role)
    }

    /// Exits since the last poll that the bench did not cause.
    pub fn poll_crashes(&mut self) -> Vec<Crash> {
        let mut crashes = Vec::new();
        for m in &mut self.list {
            let Some(child) = &mut m.child else { continue };
            if let Ok(Some(status)) = child.try_wait() {
                m.child = None;
                if !m.expected_exit {
                    crashes.push(Crash {
                        role: m.role,
                        name: m.name.clone(),
                        status,
                        log: m.log.clone(),
                    });
                }
            }
        }
        crashes
    }

    /// Process id of `role`, if it runs.
    pub fn pid(&mut self, role: Role) -> Option<u32> {
        self.find(role)
            .and_then(|m| m.child.as_ref().map(Child::id))
    }

    /// Send `signal` to `role` (SIGKILL marks the exit as expected).
    pub fn signal(&mut self, role: Role, signal: i32) -> anyhow::Result<()> {
        let m = self.find(role).context("no such child")?;
        let Some(child) = &m.child else {
            bail!("{} is not running", m.name);
        };
        if signal == libc::SIGKILL || signal == libc::SIGTERM {
            m.expected_exit = true;
        }
        // SAFETY: kill with a pid we spawned and have not reaped.
        if unsafe { libc::kill(child.id() as i32, signal) } != 0 {
            bail!(
                "signal {signal} to {}: {}",
                m.name,
                std::io::Error::last_os_error()
            );
        }
        Ok(())
    }

    /// Kill `role` if it runs, reap it, and start it again with the same arguments.
    pub fn restart(&mut self, role: Role) -> anyhow::Result<()> {
        let m = self.find(role).context("no such child")?;
        if let Some(mut child) = m.child.take() {
            m.expected_exit = true;
            let _ = child.kill();
            let _ = child.wait();
        }
        m.expected_exit = false;
        m.child = Some(spawn_one(m)?);
        self.restarts += 1;
        Ok(())
    }

    /// SIGCONT any paused child, SIGTERM every child, wait up to `grace`, SIGKILL the rest;
    /// every child is reaped on return.
    pub fn stop_all(&mut self, grace: Duration) {
        for m in &mut self.list {
            if let Some(child) = &m.child {
                m.expected_exit = true;
                // SAFETY: pids we spawned and have not reaped.
                unsafe {
                    libc::kill(child.id() as i32, libc::SIGCONT);
                    libc::kill(child.id() as i32, libc::SIGTERM);
                }
            }
        }
        self.wait_all(grace);
    }

    /// Wait up to `grace` for every child to exit by itself, then SIGKILL and reap the rest.
    pub fn wait_all(&mut self, grace: Duration) {
        let end = Instant::now() + grace;
        for m in &mut self.list {
            m.expected_exit = true;
            let Some(child) = &mut m.child else { continue };
            loop {
                match child.try_wait() {
                    Ok(Some(_)) => break,
                    Ok(None) if Instant::now() < end => {
                        std::thread::sleep(Duration::from_millis(5))
                    }
                    _ => {
                        let _ = child.kill();
                        let _ = child.wait();
                        break;
                    }
                }
            }
            m.child = None;
        }
    }
}

impl Drop for Children {
    fn drop(&mut self) {
        self.stop_all(Duration::from_secs(2));
    }
}
