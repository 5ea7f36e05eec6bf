"""The serve loop of a controller (or estimator) written in Python, on iceoryx2's own Python
binding (`pip install iceoryx2==0.10.0`). It mirrors the Rust loop (bus/src/serve.rs) and the
protocol of docs/contract.md:

- joins the run's services `esail/<prefix>/...` (the prefix from `ESAIL_PREFIX` or the
  argument), waiting for the plant to create them, and takes the timing mode from the state
  service (safe overflow = realtime);
- creates its ports in the contract's order (input and control subscribers and listeners,
  then the output publisher and notifier, then status), publishes Status Ready, Running on
  Start, a heartbeat every 100 ms, Finished on the way out (Failed on an error);
- reads `control` before its input at every wake-up, queues timed events (Setpoint) by
  simulated time and applies each at the first input at or after it (timing faults on its
  input stream are realised only by the Rust serve loop: the bench refuses them for a process
  of your own, and realises faults on the command stream in the plant);
- answers every input with one output whose header, `source`, timing and link fields are
  filled exactly as the Rust stage does (the plant computes loop latency and hops from them);
- ends on Stop, SIGINT/SIGTERM, or when the plant has gone: removes its ports and node (so
  its iceoryx2 files) and returns. An exception in the user's function publishes Failed,
  removes the ports and is re-raised: Python prints the traceback and exits 1.

    from esail_bench.serve import serve, Setpoint
    from esail_bench import bus_types as bt

    def law(estimate: bt.Estimate, setpoint: Setpoint) -> bt.Command | None:
        ...

    serve(law)

The estimate handed to the law is a view of the shared-memory sample, valid during the call
only (copy it, `bt.Estimate.from_buffer_copy(estimate)`, to keep it).
"""

from __future__ import annotations

import ctypes
import dataclasses
import math
import os
import signal
import sys
import time
from typing import Callable, Optional

from . import bus_types as bt

try:
    import iceoryx2 as iox2
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        "esail_bench.serve needs iceoryx2's Python binding: python3 -m pip install iceoryx2==0.10.0"
    ) from e

__all__ = ["Setpoint", "ServeOutcome", "serve", "serve_estimator", "settings_from_env"]


@dataclasses.dataclass
class Setpoint:
    """The setpoint in force: sail angle α, clock angle δ (rad), spin rate Ω (rad/s)."""

    sail_angle_rad: float = 0.0
    clock_angle_rad: float = 0.0
    spin_rate_rad_s: float = 0.004


@dataclasses.dataclass
class ServeOutcome:
    """How a serve loop ended: `end` is "stopped", "terminated" or "plant-gone"."""

    end: str
    answered: int
    lost: int


def _env_float(name: str, default: float) -> float:
    value = os.environ.get(name)
    return default if value in (None, "") else float(value)


def settings_from_env() -> dict:
    """The run's settings the bench passes in the environment (docs/your-controller.md)."""
    return {
        "prefix": os.environ.get("ESAIL_PREFIX"),
        "role": os.environ.get("ESAIL_ROLE"),
        "mode": os.environ.get("ESAIL_MODE"),
        "run_id": int(os.environ.get("ESAIL_RUN_ID", "0") or 0),
        "law_config": os.environ.get("ESAIL_LAW_CONFIG") or None,
        "setpoint": Setpoint(
            sail_angle_rad=math.radians(_env_float("ESAIL_SAIL_ANGLE_DEG", 0.0)),
            clock_angle_rad=math.radians(_env_float("ESAIL_CLOCK_ANGLE_DEG", 0.0)),
            spin_rate_rad_s=_env_float("ESAIL_SPIN_RATE_RAD_S", 0.004),
        ),
    }


class _Stage:
    """One answering hop: input and output types, process kind, link."""

    def __init__(self, role, process, inp, out, link):
        self.role, self.process, self.inp, self.out = role, process, inp, out
        self.link = link


def _link_command(e: bt.Estimate, c: bt.Command, received_ns: int, compute_ns: int) -> None:
    c.reserved = 0
    c.source.state_seq = e.source.state_seq
    c.source.state_publish_time_ns = e.source.state_publish_time_ns
    c.source.received_time_ns = received_ns
    c.source.compute_ns = compute_ns
    c.estimate_seq = e.header.seq
    c.estimate_publish_time_ns = e.header.publish_time_ns
    c.estimator_source = e.source


def _link_estimate(s: bt.PlantState, e: bt.Estimate, received_ns: int, compute_ns: int) -> None:
    e.source.state_seq = s.header.seq
    e.source.state_publish_time_ns = s.header.publish_time_ns
    e.source.received_time_ns = received_ns
    e.source.compute_ns = compute_ns


CONTROLLER = _Stage("controller", bt.ProcessKind.CONTROLLER, bt.Estimate, bt.Command, _link_command)
ESTIMATOR = _Stage("estimator", bt.ProcessKind.ESTIMATOR, bt.PlantState, bt.Estimate, _link_estimate)


class _Terminate:
    """SIGINT/SIGTERM set a flag the loop reads after each wake-up (as the Rust processes)."""

    def __init__(self):
        self.requested = False
        self._previous = {}

    def install(self):
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._previous[sig] = signal.signal(sig, self._handler)

    def _handler(self, _signum, _frame):
        self.requested = True

    def restore(self):
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)


class _Bus:
    """The ports of one stage, opened under a run prefix; `close()` removes them all."""

    def __init__(self, prefix: str, stage: _Stage, join_timeout_s: float):
        self._ports, self._services = [], []
        try:
            self._join(prefix, stage, join_timeout_s)
        except BaseException:
            self.close()  # a refused port or a timeout: leave nothing behind
            raise

    def _join(self, prefix: str, stage: _Stage, join_timeout_s: float):
        self.prefix = prefix
        self.node = (
            iox2.NodeBuilder.new()
            .name(iox2.NodeName.new(f"esail-{stage.role}.{prefix}"))
            .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
            .create(iox2.ServiceType.Ipc)
        )
        # A killed predecessor (restart) leaves its ports registered: the command service
        # admits one publisher, so remove dead nodes first, as the Rust processes do.
        try:
            self.node.try_cleanup_dead_nodes()
        except Exception:
            pass
        deadline = time.monotonic() + join_timeout_s
        state = self._open(bt.PlantState, deadline)
        self._services.append(state)
        self.realtime = state.static_config.has_safe_overflow
        self.state_service = state
        services = {bt.PlantState: state}
        for t in (stage.inp, bt.BenchControl, stage.out, bt.Status):
            if t not in services:
                services[t] = self._open(t, deadline)
                self._services.append(services[t])
        # Ports in the contract's order: input, control (with listeners), output, status.
        self.inputs = self._port(services[stage.inp].subscriber_builder().create())
        self.input_ready = self._port(self._event(stage.inp.STREAM).listener_builder().create())
        self.control = self._port(services[bt.BenchControl].subscriber_builder().create())
        self.control_ready = self._port(self._event("control").listener_builder().create())
        self.outputs = self._port(services[stage.out].publisher_builder().create())
        self.output_ready = self._port(self._event(stage.out.STREAM).notifier_builder().create())
        self.status = self._port(services[bt.Status].publisher_builder().create())
        self.status_ready = self._port(self._event("status").notifier_builder().create())

    def _port(self, port):
        self._ports.append(port)
        return port

    def _open(self, t, deadline):
        name = iox2.ServiceName.new(bt.service_name(self.prefix, t.STREAM))
        while True:
            try:
                return self.node.service_builder(name).publish_subscribe(t).open()
            except Exception as e:  # the plant has not created it yet
                if "DoesNotExist" not in repr(e) or time.monotonic() > deadline:
                    raise
                time.sleep(0.02)

    def _event(self, stream: str):
        # The run's contract (esail_bus::connect): opening asks for no more than the creator set.
        _, notifiers, listeners, _, _ = bt.SERVICE_SETTINGS[stream]
        service = (
            self.node.service_builder(iox2.ServiceName.new(bt.service_name(self.prefix, stream)))
            .event()
            .max_notifiers(notifiers)
            .max_listeners(listeners)
            .max_nodes(bt.RUN_NODES)
            .open_or_create()
        )
        self._ports.append(service)
        return service

    def plant_publishers(self) -> int:
        return self.state_service.dynamic_config.number_of_publishers

    def close(self):
        """Drop every port, service and the node: this removes the process's iceoryx2 files."""
        for port in reversed(self._ports):
            try:
                port.delete()
            except Exception:
                pass
        self._ports.clear()
        for service in self._services:
            try:
                service.delete()
            except Exception:
                pass
        self._services = []
        node = getattr(self, "node", None)
        try:
            if node is not None:
                node.delete()
        except Exception:
            pass


class _Heartbeat:
    """Status publishing: Ready, Running, Finished/Failed, at least every 100 ms."""

    def __init__(self, bus: _Bus, process: int):
        self.bus, self.process, self.pid = bus, int(process), os.getpid()
        self.seq, self.last_ns, self.run_id = 0, 0, 0
        self.phase, self.sim_time_s, self.step = bt.Phase.READY, 0.0, 0
        self.handled, self.dropped, self.error_code = 0, 0, 0

    def publish(self):
        sample = self.bus.status.loan_uninit()
        s = sample.payload().contents
        ctypes.memset(ctypes.addressof(s), 0, ctypes.sizeof(s))
        now = time.monotonic_ns()
        s.header.run_id = self.run_id
        s.header.seq = self.seq
        s.header.sim_time_s = self.sim_time_s
        s.header.step = self.step
        s.header.publish_time_ns = now
        s.process = self.process
        s.phase = int(self.phase)
        s.pid = self.pid
        s.error_code = self.error_code
        s.handled = self.handled
        s.dropped = self.dropped
        del s
        sample.assume_init().send()
        self.bus.status_ready.notify()
        self.seq += 1
        self.last_ns = now

    def tick(self):
        if time.monotonic_ns() - self.last_ns >= bt.HEARTBEAT_PERIOD_NS:
            self.publish()


def _serve(stage: _Stage, respond, on_event, handles, prefix, join_timeout_s, log) -> ServeOutcome:
    prefix = prefix or os.environ.get("ESAIL_PREFIX")
    if not prefix:
        raise SystemExit("esail_bench.serve: no run prefix (set ESAIL_PREFIX or pass prefix=)")
    iox2.set_log_level_from_env_or(iox2.LogLevel.Error)
    terminate = _Terminate()
    terminate.install()
    bus = _Bus(prefix, stage, join_timeout_s)
    heartbeat = _Heartbeat(bus, stage.process)
    ok = False
    waitset, guards = None, []
    try:
        heartbeat.publish()
        name = f"esail-{stage.role} (python)"
        if log:
            mode = "realtime" if bus.realtime else "lockstep"
            print(f"{name}: joined run {prefix!r} ({mode} mode)", file=sys.stderr, flush=True)
        waitset = iox2.WaitSetBuilder.new().signal_handling_mode(iox2.SignalHandlingMode.Disabled).create(
            iox2.ServiceType.Ipc
        )
        guards = [waitset.attach_notification(bus.input_ready), waitset.attach_notification(bus.control_ready)]
        timeout = iox2.Duration.from_nanos(bt.HEARTBEAT_PERIOD_NS)
        pending = []  # timed events, sorted by sim time, ties in arrival order
        seq = 0
        last_seq = None
        lost = 0
        plant_seen = False
        out_size = ctypes.sizeof(stage.out)
        end = None
        while end is None:
            waitset.wait_and_process_with_timeout(timeout)
            if terminate.requested:
                end = "terminated"
                break
            bus.control_ready.try_wait()
            bus.input_ready.try_wait()
            # Control first: events published before an input are queued before it is answered.
            while end is None:
                message = bus.control.receive()
                if message is None:
                    break
                m = message.payload().contents
                kind = m.kind
                if kind == bt.ControlKind.STOP:
                    end = "stopped"
                elif kind == bt.ControlKind.START:
                    heartbeat.run_id = m.header.run_id
                    heartbeat.phase = bt.Phase.RUNNING
                    heartbeat.publish()
                elif kind in handles:
                    event = bt.BenchControl.from_buffer_copy(m)
                    t = event.header.sim_time_s
                    at = len(pending)
                    while at > 0 and pending[at - 1].header.sim_time_s > t:
                        at -= 1
                    pending.insert(at, event)
                del m
                del message
            if end is not None:
                break
            while True:
                sample_in = bus.inputs.receive()
                if sample_in is None:
                    break
                received_ns = time.monotonic_ns()
                inp = sample_in.payload().contents
                upstream = inp.header
                if last_seq is not None and upstream.seq > last_seq + 1:
                    lost += upstream.seq - last_seq - 1
                last_seq = upstream.seq
                t = upstream.sim_time_s
                while pending and pending[0].header.sim_time_s <= t:
                    on_event(pending.pop(0))
                answer = respond(inp)
                out = bus.outputs.loan_uninit()
                o = out.payload().contents
                if answer is None:
                    ctypes.memset(ctypes.addressof(o), 0, out_size)
                    o.n_main = inp.n_main
                else:
                    ctypes.memmove(ctypes.addressof(o), ctypes.addressof(answer), out_size)
                # Receipt to the answer written in the sample (the Rust law writes in place).
                compute_ns = time.monotonic_ns() - received_ns
                stage.link(inp, o, received_ns, compute_ns)
                o.header.run_id = upstream.run_id
                o.header.seq = seq
                o.header.sim_time_s = upstream.sim_time_s
                o.header.step = upstream.step
                o.header.publish_time_ns = time.monotonic_ns()
                heartbeat.sim_time_s, heartbeat.step = upstream.sim_time_s, upstream.step
                del o, inp, upstream
                out.assume_init().send()
                bus.output_ready.notify()
                del sample_in
                seq += 1
                heartbeat.handled, heartbeat.dropped = seq, lost
                if heartbeat.phase == bt.Phase.READY:
                    heartbeat.phase = bt.Phase.RUNNING
                    heartbeat.publish()
            plants = bus.plant_publishers()
            plant_seen |= plants > 0
            if plant_seen and plants == 0:
                end = "plant-gone"
                break
            heartbeat.tick()
        ok = True
        if log and end == "plant-gone":
            print(f"{name}: the plant has gone, stopping", file=sys.stderr, flush=True)
        if log:
            print(f"{name}: {seq} answered, {lost} lost upstream", file=sys.stderr, flush=True)
        return ServeOutcome(end=end, answered=seq, lost=lost)
    finally:
        heartbeat.phase = bt.Phase.FINISHED if ok else bt.Phase.FAILED
        heartbeat.error_code = 0 if ok else 1
        try:
            heartbeat.publish()
        except Exception:
            pass
        for guard in guards:
            try:
                guard.delete()
            except Exception:
                pass
        if waitset is not None:
            try:
                waitset.delete()
            except Exception:
                pass
        bus.close()
        terminate.restore()


def serve(
    law: Callable[[bt.Estimate, Setpoint], Optional[bt.Command]],
    *,
    setpoint: Optional[Setpoint] = None,
    prefix: Optional[str] = None,
    join_timeout_s: float = 60.0,
    log: bool = True,
) -> ServeOutcome:
    """Serve `law` as the run's controller until Stop, SIGINT/SIGTERM or the plant's end.

    `law(estimate, setpoint)` returns the Command to send (its header, `source`, timing and
    link fields are filled by the loop; fill `n_main`, `actuators`, the outputs and
    `saturated`), or None to command nothing (the safe input). `setpoint` starts as given, else
    from the bench's environment (`ESAIL_SAIL_ANGLE_DEG`, `ESAIL_CLOCK_ANGLE_DEG`,
    `ESAIL_SPIN_RATE_RAD_S`), and is updated in place by timed Setpoint events. An exception
    raised by `law` ends the loop (Status Failed, ports removed) and propagates.
    """
    sp = setpoint if setpoint is not None else settings_from_env()["setpoint"]

    def on_event(event):
        if event.kind == bt.ControlKind.SETPOINT:
            sp.sail_angle_rad, sp.clock_angle_rad, sp.spin_rate_rad_s = (
                event.values[0],
                event.values[1],
                event.values[2],
            )

    return _serve(
        CONTROLLER,
        lambda estimate: law(estimate, sp),
        on_event,
        (bt.ControlKind.SETPOINT,),
        prefix,
        join_timeout_s,
        log,
    )


def serve_estimator(
    estimator: Callable[[bt.PlantState], Optional[bt.Estimate]],
    *,
    prefix: Optional[str] = None,
    join_timeout_s: float = 60.0,
    log: bool = True,
) -> ServeOutcome:
    """Serve `estimator(state)` as the run's estimator (returns an Estimate, or None for an
    invalid one); the loop fills the header and `source`. Otherwise as `serve`."""
    return _serve(ESTIMATOR, estimator, lambda _e: None, (), prefix, join_timeout_s, log)
