//! The two timing modes of the plant process (bench.md "Timing modes").

use super::ledger::Ledger;
use super::{Ports, RunArgs};
use esail_bus::Phase;
use esail_bus::connect::{Mode, Stream};
use esail_bus::process::HEARTBEAT_PERIOD_NS;
use esail_bus::runtime::{monotonic_ns, sleep_until_ns, termination_requested};
use std::time::Duration;

const HEARTBEAT: Duration = Duration::from_nanos(HEARTBEAT_PERIOD_NS);

/// Waits for the start condition, then runs the mode's loop.
pub fn run_loops(
    args: &RunArgs,
    ports: &mut Ports,
    core: &mut Ledger,
    dt_s: f64,
) -> anyhow::Result<()> {
    if !wait_for_start(args, ports, core)? {
        return Ok(());
    }
    let report = ports.report(core, Phase::Running);
    ports.heartbeat.publish(&report);
    let ticks = core.schedule().control_ticks_in(args.duration_s, dt_s);
    match args.mode {
        Mode::Lockstep => lockstep(ports, core, ticks, args.busy_poll),
        Mode::Realtime => realtime(args, ports, core, ticks, dt_s),
    }
}

/// Ready until Start (with `--wait-for-start`) or until an estimator and a controller are
/// connected. False when stopped before starting.
fn wait_for_start(args: &RunArgs, ports: &mut Ports, core: &mut Ledger) -> anyhow::Result<bool> {
    let mut announced = false;
    loop {
        let report = ports.report(core, Phase::Ready);
        ports.heartbeat.tick(&report);
        ports.drain(core)?;
        if core.stop_requested || termination_requested() {
            return Ok(false);
        }
        let ready = if args.wait_for_start {
            core.started
        } else {
            ports.bus.subscriber_count(Stream::State) >= 1
                && ports.bus.publisher_count(Stream::Command) >= 1
        };
        if ready {
            return Ok(true);
        }
        if !announced && !args.wait_for_start {
            eprintln!("esail-plant: waiting for an estimator and a controller on this prefix");
            announced = true;
        }
        let _ = ports
            .control_ready
            .timed_wait(|_| {}, Duration::from_millis(10));
    }
}

/// Lockstep: publish, wait for the command answering this very state, step. With
/// `busy_poll` the plant spins on the command queue instead of sleeping on its event (the
/// chain is sequential, so on two CPUs the spinning plant does not slow the others much).
fn lockstep(
    ports: &mut Ports,
    core: &mut Ledger,
    ticks: u64,
    busy_poll: bool,
) -> anyhow::Result<()> {
    let steps = core.schedule().steps_per_control_tick();
    for tick in 0..=ticks {
        let wake_ns = monotonic_ns();
        ports.drain(core)?;
        core.apply_due_events();
        core.activate_due(tick);
        ports.publish_state(core, tick, 0, wake_ns)?;
        if tick == ticks {
            break;
        }
        while !core.ready_to_step(tick) {
            if busy_poll {
                ports.drain_commands(core)?;
                if core.ready_to_step(tick) {
                    break;
                }
                std::hint::spin_loop();
                if !ports.heartbeat.due() {
                    continue;
                }
            } else {
                let _ = ports.command_ready.timed_wait(|_| {}, HEARTBEAT);
            }
            ports.drain(core)?;
            if core.stop_requested || termination_requested() {
                return Ok(());
            }
            let report = ports.report(core, Phase::Running);
            ports.heartbeat.tick(&report);
        }
        core.activate_due(tick);
        core.close_tick(tick)?;
        for _ in 0..steps {
            core.step()?;
        }
        let report = ports.report(core, Phase::Running);
        ports.heartbeat.tick(&report);
        if core.stop_requested || termination_requested() {
            return Ok(());
        }
    }
    Ok(())
}

/// Realtime: step k starts at the absolute deadline t0 + k·dt/rtf on CLOCK_MONOTONIC.
/// Between deadlines the plant sleeps on the command event (or spins with `--busy-poll`),
/// so each command is stamped when it arrives.
fn realtime(
    args: &RunArgs,
    ports: &mut Ports,
    core: &mut Ledger,
    ticks: u64,
    dt_s: f64,
) -> anyhow::Result<()> {
    let steps_per_tick = core.schedule().steps_per_control_tick();
    let total_steps = ticks * steps_per_tick;
    let period_ns = (dt_s / args.rtf * 1e9).round().max(1.0) as u64;
    let t0 = monotonic_ns() + 1_000_000;
    let delay_zero = core.schedule().actuation_delay_ticks() == 0;
    for k in 0..=total_steps {
        let deadline = t0 + k * period_ns;
        if !wait_until(args, ports, core, deadline)? {
            return Ok(());
        }
        let wake_ns = monotonic_ns();
        if wake_ns > deadline + period_ns {
            core.commands.counters.overruns += 1;
        }
        ports.drain(core)?;
        if core.stop_requested {
            return Ok(());
        }
        if let Some(tick) = core.schedule().control_tick_at(k) {
            core.apply_due_events();
            core.activate_due(tick);
            ports.publish_state(core, tick, deadline, wake_ns)?;
            if k == total_steps {
                break;
            }
            if delay_zero {
                // The command answering this state is due before the next step's deadline.
                if !wait_for_answer(args, ports, core, tick, deadline + period_ns)? {
                    return Ok(());
                }
                core.activate_due(tick);
            }
            core.close_tick(tick)?;
        }
        core.step()?;
        let report = ports.report(core, Phase::Running);
        ports.heartbeat.tick(&report);
    }
    Ok(())
}

/// Receives commands until `deadline_ns`, then sleeps to it exactly. False on SIGINT/SIGTERM.
fn wait_until(
    args: &RunArgs,
    ports: &Ports,
    core: &mut Ledger,
    deadline_ns: u64,
) -> anyhow::Result<bool> {
    // The last stretch is slept with clock_nanosleep(TIMER_ABSTIME): the event wait's
    // relative timeout is less exact.
    const MARGIN_NS: u64 = 100_000;
    loop {
        if termination_requested() {
            return Ok(false);
        }
        let now = monotonic_ns();
        if now + MARGIN_NS >= deadline_ns {
            break;
        }
        if args.busy_poll {
            ports.drain_commands(core)?;
            core::hint::spin_loop();
        } else {
            // Wake for a command whose fault hold ends before the deadline, too.
            let until = core
                .commands
                .next_held_release_ns()
                .map_or(deadline_ns - MARGIN_NS, |r| {
                    r.clamp(now + 1, deadline_ns - MARGIN_NS)
                });
            listen(ports, until - now);
            ports.drain_commands(core)?;
        }
    }
    Ok(sleep_until_ns(deadline_ns))
}

/// Waits (event-driven) for the command answering `tick` until `deadline_ns`.
fn wait_for_answer(
    args: &RunArgs,
    ports: &Ports,
    core: &mut Ledger,
    tick: u64,
    deadline_ns: u64,
) -> anyhow::Result<bool> {
    loop {
        ports.drain_commands(core)?;
        if core.answered(tick) {
            return Ok(true);
        }
        if termination_requested() {
            return Ok(false);
        }
        let now = monotonic_ns();
        if now >= deadline_ns {
            return Ok(true);
        }
        if args.busy_poll {
            core::hint::spin_loop();
        } else {
            listen(ports, deadline_ns - now);
        }
    }
}

/// Sleeps on the command event for at most `timeout_ns`. With `ppoll` on the listener's
/// descriptor: the listener's own timed wait is a socket receive timeout, rounded up to whole
/// kernel ticks (4 ms seen here), and a zero one blocks forever.
fn listen(ports: &Ports, timeout_ns: u64) {
    use iceoryx2::prelude::FileDescriptorBased;
    // SAFETY: the descriptor belongs to the listener, which outlives this call; it is only
    // polled, never closed or read here.
    let fd = unsafe { ports.command_ready.file_descriptor().native_handle() };
    esail_bus::runtime::wait_readable(fd, timeout_ns);
}

/// After Finished (bench-driven runs): wait up to 10 s for Stop so the bench reads every
/// state before the publisher goes away.
pub fn linger_for_stop(ports: &Ports, core: &mut Ledger) {
    let end = monotonic_ns() + 10_000_000_000;
    while !core.stop_requested && !termination_requested() && monotonic_ns() < end {
        let _ = ports.control_ready.timed_wait(|_| {}, HEARTBEAT);
        if ports.drain(core).is_err() {
            return;
        }
    }
}
