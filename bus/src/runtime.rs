//! Process plumbing shared by the esail processes: the monotonic clock, the SIGINT/SIGTERM
//! flag, absolute-deadline sleeps and the real-time settings (SCHED_FIFO, CPU pinning,
//! mlockall, timer slack) with their fallbacks. This module does IO by nature; the
//! libraries never use it.

use core::sync::atomic::{AtomicBool, AtomicI32, Ordering};

static TERMINATION: AtomicBool = AtomicBool::new(false);
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// CLOCK_MONOTONIC now, ns (the clock of every `publish_time_ns`).
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: valid pointer to a timespec; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until CLOCK_MONOTONIC reaches `deadline_ns` (`clock_nanosleep(TIMER_ABSTIME)`).
/// Returns early (false) when a termination signal arrives.
pub fn sleep_until_ns(deadline_ns: u64) -> bool {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: valid timespec; a null remainder is allowed with TIMER_ABSTIME.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                core::ptr::null_mut(),
            )
        };
        if rc == 0 {
            return true;
        }
        if rc == libc::EINTR && termination_requested() {
            return false;
        }
        if rc != libc::EINTR {
            return true;
        }
    }
}

extern "C" fn on_termination(signal: libc::c_int) {
    SIGNAL.store(signal, Ordering::SeqCst);
    TERMINATION.store(true, Ordering::SeqCst);
}

/// Installs the SIGINT/SIGTERM handler that sets [`termination_requested`]. Without
/// `SA_RESTART`, so blocking waits return `EINTR` and the loops notice the request.
pub fn install_termination_handler() {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler only stores to atomics (async-signal-safe).
        unsafe {
            let mut action: libc::sigaction = core::mem::zeroed();
            action.sa_sigaction = on_termination as *const () as usize;
            libc::sigemptyset(&mut action.sa_mask);
            action.sa_flags = 0;
            libc::sigaction(signal, &action, core::ptr::null_mut());
        }
    }
}

/// True once SIGINT or SIGTERM arrived.
pub fn termination_requested() -> bool {
    TERMINATION.load(Ordering::SeqCst)
}

/// The signal that asked for termination (0 if none).
pub fn termination_signal() -> i32 {
    SIGNAL.load(Ordering::SeqCst)
}

/// What the system granted of the real-time settings asked for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RealtimeReport {
    /// Warnings for each setting that was refused (the process carries on without it).
    pub warnings: Vec<String>,
}

/// Applies the real-time settings asked for: timer slack 1 ns always, then SCHED_FIFO at
/// `fifo_priority`, pinning to `cpu`, `mlockall`. Each refusal becomes a warning; none is
/// fatal.
pub fn apply_realtime(
    fifo_priority: Option<i32>,
    cpu: Option<usize>,
    mlock: bool,
) -> RealtimeReport {
    let mut report = RealtimeReport::default();
    let errno = || std::io::Error::last_os_error();
    // SAFETY: prctl with PR_SET_TIMERSLACK takes a plain integer.
    if unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) } != 0 {
        report
            .warnings
            .push(format!("timer slack stays at its default: {}", errno()));
    }
    if let Some(cpu) = cpu {
        // SAFETY: the cpu_set_t is zeroed and filled with CPU_SET before use.
        let rc = unsafe {
            let mut set: libc::cpu_set_t = core::mem::zeroed();
            libc::CPU_SET(cpu, &mut set);
            libc::sched_setaffinity(0, core::mem::size_of::<libc::cpu_set_t>(), &set)
        };
        if rc != 0 {
            report
                .warnings
                .push(format!("not pinned to CPU {cpu}: {}", errno()));
        }
    }
    if mlock {
        // SAFETY: plain flags.
        if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } != 0 {
            report
                .warnings
                .push(format!("memory not locked (mlockall): {}", errno()));
        }
    }
    if let Some(priority) = fifo_priority {
        let param = libc::sched_param {
            sched_priority: priority,
        };
        // SAFETY: valid sched_param.
        if unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) } != 0 {
            report.warnings.push(format!(
                "SCHED_FIFO priority {priority} refused, running SCHED_OTHER: {}",
                errno()
            ));
        }
    }
    report
}

/// Waits until `fd` is readable or `timeout_ns` passed, with `ppoll` (an hrtimer: exact to
/// the timer slack, unlike a socket receive timeout, which is rounded up to kernel ticks of
/// several ms). True when readable. Returns early on a signal.
pub fn wait_readable(fd: i32, timeout_ns: u64) -> bool {
    let mut pollfd = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    let timeout = libc::timespec {
        tv_sec: (timeout_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (timeout_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: one valid pollfd, a valid timespec, no signal mask change.
    let rc = unsafe { libc::ppoll(&mut pollfd, 1, &timeout, core::ptr::null()) };
    rc > 0 && pollfd.revents & libc::POLLIN != 0
}

/// Makes the process `command` starts die with this one: the kernel sends it SIGTERM when the
/// thread that spawns it exits (`PR_SET_PDEATHSIG`; spawn from a thread that outlives the
/// child, as the bench's main loop does), so a SIGKILLed bench or test leaves no plant,
/// estimator or controller running. A child started just as the parent died (before the
/// `prctl`) sees another parent and does not start. The child gets a process group of its
/// own, so that a *stopped* child (a `pause` event's SIGSTOP, which holds the SIGTERM back) is
/// continued and hung up by the kernel when its group is orphaned by the parent's death
/// (SIGHUP + SIGCONT, POSIX's orphaned process group rule); a terminal's Ctrl-C then reaches
/// the parent alone, which stops its children itself.
pub fn die_with_parent(command: &mut std::process::Command) -> &mut std::process::Command {
    use std::os::unix::process::CommandExt;
    // The parent's pid, read before the fork.
    let parent = std::process::id() as libc::pid_t;
    command.process_group(0);
    // SAFETY: only async-signal-safe calls (prctl, getppid) between fork and exec.
    unsafe {
        command.pre_exec(move || {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            if libc::getppid() != parent {
                return Err(std::io::Error::from_raw_os_error(libc::ESRCH));
            }
            Ok(())
        })
    }
}
