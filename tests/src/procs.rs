//! Starting the real processes from tests and benchmarks: locating (and building) the
//! binaries, a child guard that kills on drop, unique run prefixes.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

/// Paths of the three process binaries.
#[derive(Debug, Clone)]
pub struct Binaries {
    /// esail-plant.
    pub plant: PathBuf,
    /// esail-estimator.
    pub estimator: PathBuf,
    /// esail-controller.
    pub controller: PathBuf,
}

/// The workspace root (this crate's parent directory).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// The release binaries next to the running test executable (`target/release/deps/..` →
/// `target/release/`), built first with `cargo build --release` so they are never stale,
/// once per test process. Panics with the build output if the build fails.
pub fn binaries() -> &'static Binaries {
    static BINARIES: OnceLock<Binaries> = OnceLock::new();
    BINARIES.get_or_init(|| {
        let exe = std::env::current_exe().expect("current exe");
        // target/<profile>/deps/<test> or target/<profile>/<bin>
        let mut dir = exe.parent().expect("exe dir").to_path_buf();
        if dir.file_name().is_some_and(|n| n == "deps") {
            dir.pop();
        }
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
        let output = Command::new(cargo)
            .current_dir(workspace_root())
            .args([
                "build",
                "--release",
                "-p",
                "esail-plant",
                "-p",
                "esail-estimator",
                "-p",
                "esail-controllers",
                "--bins",
            ])
            .output()
            .expect("running cargo build");
        assert!(
            output.status.success(),
            "building the process binaries failed:\n{}",
            String::from_utf8_lossy(&output.stderr)
        );
        let bin = |name: &str| {
            let path = dir.join(name);
            assert!(
                path.exists(),
                "{} not found after the build",
                path.display()
            );
            path
        };
        Binaries {
            plant: bin("esail-plant"),
            estimator: bin("esail-estimator"),
            controller: bin("esail-controller"),
        }
    })
}

/// A run prefix no other test or process uses: `<tag>-<pid>-<n>`.
pub fn unique_prefix(tag: &str) -> String {
    static COUNTER: AtomicU32 = AtomicU32::new(0);
    format!(
        "{tag}-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )
}

/// A child process that is killed (SIGKILL) and reaped when dropped, so a failing test
/// leaves no process behind. Its stderr goes to a file kept for the failure message.
#[derive(Debug)]
pub struct Proc {
    /// What it is (for messages).
    pub name: String,
    child: Option<Child>,
    log: PathBuf,
}

impl Proc {
    /// Starts `program args` with stdout and stderr in `<log_dir>/<name>.log`.
    pub fn spawn(name: &str, program: &Path, args: &[String], log_dir: &Path) -> Proc {
        let log = log_dir.join(format!("{name}.log"));
        let file = std::fs::File::create(&log).expect("log file");
        // A killed test leaves no process running.
        let child = esail_bus::runtime::die_with_parent(&mut Command::new(program))
            .args(args)
            .stdin(Stdio::null())
            .stdout(file.try_clone().expect("log clone"))
            .stderr(file)
            .spawn()
            .unwrap_or_else(|e| panic!("starting {}: {e}", program.display()));
        Proc {
            name: name.to_string(),
            child: Some(child),
            log,
        }
    }

    /// Operating-system process id.
    pub fn pid(&self) -> u32 {
        self.child.as_ref().map_or(0, |c| c.id())
    }

    /// Sends `signal` (libc::SIGTERM, SIGKILL, ..).
    pub fn signal(&self, signal: i32) {
        if let Some(child) = &self.child {
            // SAFETY: kill on our own child's pid.
            unsafe { libc::kill(child.id() as i32, signal) };
        }
    }

    /// Waits up to `timeout` for the process to exit; None if it is still running.
    pub fn wait_timeout(&mut self, timeout: Duration) -> Option<ExitStatus> {
        let start = Instant::now();
        let child = self.child.as_mut()?;
        loop {
            if let Some(status) = child.try_wait().expect("try_wait") {
                self.child = None;
                return Some(status);
            }
            if start.elapsed() >= timeout {
                return None;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// Waits up to `timeout` and asserts a zero exit status, with the log on failure.
    pub fn expect_success(&mut self, timeout: Duration) {
        self.expect_exit_code(0, timeout);
    }

    /// Waits up to `timeout` and asserts the exit code `code` (`esail_bus::exit`), with the
    /// log on failure.
    pub fn expect_exit_code(&mut self, code: u8, timeout: Duration) {
        match self.wait_timeout(timeout) {
            Some(status) if status.code() == Some(i32::from(code)) => {}
            Some(status) => panic!("{} exited with {status}:\n{}", self.name, self.log_text()),
            None => panic!(
                "{} did not exit within {timeout:?}:\n{}",
                self.name,
                self.log_text()
            ),
        }
    }

    /// What the process wrote so far.
    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}
