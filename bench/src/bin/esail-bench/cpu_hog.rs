//! `cpu-hog` events: a busy child process on the CPU a target process runs on, for a window
//! of the run. The child is this binary's hidden `cpu-hog` subcommand: it pins itself and
//! spins; it dies with the bench (`esail_bus::runtime::die_with_parent`). The bench kills
//! it at the window's end and on every exit path (the [`CpuHog`] handle kills on drop).

use anyhow::Context;
use std::process::{Child, Command, Stdio};
use std::time::Instant;

/// A running hog; killed and reaped when dropped.
pub struct CpuHog {
    child: Child,
    started: Instant,
    /// The CPU it is pinned to.
    pub cpu: usize,
}

impl CpuHog {
    /// Starts a hog on the CPU process `target_pid` runs on: its only CPU when it is pinned,
    /// else the one it last ran on.
    pub fn start(target_pid: u32) -> anyhow::Result<CpuHog> {
        let cpu =
            cpu_of(target_pid).with_context(|| format!("finding the CPU of pid {target_pid}"))?;
        let exe = std::env::current_exe().context("finding esail-bench's own binary")?;
        let child = esail_bus::runtime::die_with_parent(&mut Command::new(exe))
            .args(["cpu-hog", "--cpu", &cpu.to_string()])
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .context("starting the cpu-hog child")?;
        Ok(CpuHog {
            child,
            started: Instant::now(),
            cpu,
        })
    }

    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Kills and reaps it; returns how long it ran, s.
    pub fn stop(mut self) -> f64 {
        self.kill();
        self.started.elapsed().as_secs_f64()
    }

    fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for CpuHog {
    fn drop(&mut self) {
        self.kill();
    }
}

/// The CPU `pid` runs on: the only one of its affinity mask, else the one it last ran on
/// (field 39 of /proc/PID/stat).
fn cpu_of(pid: u32) -> anyhow::Result<usize> {
    // SAFETY: cpu_set_t is plain data; sched_getaffinity writes at most its size.
    let mut set: libc::cpu_set_t = unsafe { std::mem::zeroed() };
    let rc = unsafe {
        libc::sched_getaffinity(
            pid as libc::pid_t,
            std::mem::size_of::<libc::cpu_set_t>(),
            &mut set,
        )
    };
    anyhow::ensure!(
        rc == 0,
        "sched_getaffinity: {}",
        std::io::Error::last_os_error()
    );
    let allowed: Vec<usize> = (0..libc::CPU_SETSIZE as usize)
        .filter(|cpu| unsafe { libc::CPU_ISSET(*cpu, &set) })
        .collect();
    if let [only] = allowed[..] {
        return Ok(only);
    }
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat"))?;
    // The command name (field 2) may hold spaces: count fields after its closing parenthesis.
    let after_name = stat.rsplit_once(')').map(|(_, rest)| rest).unwrap_or("");
    let processor = after_name
        .split_whitespace()
        .nth(39 - 3)
        .context("no processor field in /proc/PID/stat")?;
    Ok(processor.parse()?)
}

/// The hidden `cpu-hog --cpu N` subcommand: pin to `cpu`, spin.
pub fn run_hog(cpu: usize) -> ! {
    // SAFETY: plain system calls on this process.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        libc::CPU_SET(cpu, &mut set);
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) != 0 {
            eprintln!(
                "esail-bench cpu-hog: cannot pin to CPU {cpu}: {}",
                std::io::Error::last_os_error()
            );
        }
    }
    let mut x = 0u64;
    loop {
        x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
    }
}
