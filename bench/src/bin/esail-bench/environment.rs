//! The machine a run measured: kernel, CPU, governor, and which real-time settings this user
//! is granted (each tried and undone).

use serde_json::{Value, json};

fn read_trimmed(path: &str) -> Option<String> {
    std::fs::read_to_string(path)
        .ok()
        .map(|s| s.trim().to_string())
}

fn kernel() -> String {
    // SAFETY: uname fills a zeroed utsname.
    let mut u: libc::utsname = unsafe { std::mem::zeroed() };
    if unsafe { libc::uname(&mut u) } != 0 {
        return "unknown".into();
    }
    let field = |f: &[libc::c_char]| {
        let bytes: Vec<u8> = f
            .iter()
            .take_while(|&&c| c != 0)
            .map(|&c| c as u8)
            .collect();
        String::from_utf8_lossy(&bytes).into_owned()
    };
    format!(
        "{} {} {}",
        field(&u.sysname),
        field(&u.release),
        field(&u.machine)
    )
}

fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
}

/// Whether SCHED_FIFO is granted: tried on a short-lived thread, which then exits.
fn fifo_granted() -> bool {
    std::thread::spawn(|| {
        let param = libc::sched_param { sched_priority: 1 };
        // SAFETY: valid sched_param; the policy applies to this thread only (pid 0 = caller).
        unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 }
    })
    .join()
    .unwrap_or(false)
}

/// Whether mlockall is granted (locked, then unlocked at once).
fn mlock_granted() -> bool {
    // SAFETY: plain flags; undone right away.
    unsafe {
        if libc::mlockall(libc::MCL_CURRENT) == 0 {
            libc::munlockall();
            true
        } else {
            false
        }
    }
}

/// The environment record of the report.
pub fn record() -> Value {
    json!({
        "kernel": kernel(),
        "cpu_model": cpu_model(),
        "cpu_count": std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        "governor": read_trimmed("/sys/devices/system/cpu/cpu0/cpufreq/scaling_governor"),
        "sched_fifo_granted": fifo_granted(),
        "mlockall_granted": mlock_granted(),
        "rt_runtime_us": read_trimmed("/proc/sys/kernel/sched_rt_runtime_us"),
        "esail_bench_version": env!("CARGO_PKG_VERSION"),
    })
}
