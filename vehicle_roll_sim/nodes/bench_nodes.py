"""Benchmarks of the ROS nodes (``vrs bench``), and helpers they share with the tests.

Each benchmark starts real node processes (installed executables, or ``python -m`` when
``install/`` is missing) in a ROS domain of its own, leased with the same ``flock``
protocol as ``test/ros_helpers.py`` so benches and tests never share a domain, with DDS
kept on this machine (``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``).

* :func:`bench_lockstep_replay`: a 1 kHz input bag (10 s) through benchmark_player_node
  (rate 0) and sim_node (lockstep): simulated seconds per wall second.
* :func:`bench_reset_run_scenario`: ``~/reset`` + ``~/run_scenario`` round trip of a 10 s
  double lane change.
* :func:`bench_realtime_jitter`: realtime mode at 100 Hz: error of the publish period.
* :func:`bench_player_throughput`: messages per second of the player in its
  as-fast-as-possible mode (rate 0, no simulator).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from vehicle_roll_sim.paths import source_root
from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.series import InputSeries

REPO_ROOT = source_root()
EXECUTABLE_DIR = REPO_ROOT / "install" / "vehicle_roll_sim" / "lib" / "vehicle_roll_sim"
MODULES = {
    "sim_node": "vehicle_roll_sim.nodes.sim_node",
    "benchmark_player_node": "vehicle_roll_sim.nodes.benchmark_player_node",
    "arb_controller_node": "vehicle_roll_sim.nodes.arb_controller_node",
    "recorder_node": "vehicle_roll_sim.nodes.recorder",
}


# ------------------------------------------------------------------- shared helpers
def make_input_bag(path: Path, *, rate_hz: float = 1000.0, duration: float = 10.0,
                   speed: float = 70.0 / 3.6, amplitude: float = 1.0,
                   frequency: float = 0.5, road: bool = True,
                   params: VehicleParameters | None = None, model: str = "14dof") -> Path:
    """A benchmark bag: a sine steer at ``speed``, sampled at ``rate_hz``, with the
    model's response as the reference (so it doubles as a test bag)."""
    from vehicle_roll_sim.bag import Benchmark, write_benchmark_bag
    from vehicle_roll_sim.physics.engine import simulate

    n = int(round(duration * rate_hz)) + 1
    t = np.arange(n) / rate_hz
    heights = np.zeros((n, 4))
    if road:
        heights[:, 0] = heights[:, 2] = 0.01 * np.sin(2.0 * np.pi * 1.5 * t)
    inputs = InputSeries.build(t, steering_wheel_angle=amplitude * np.sin(
        2.0 * np.pi * frequency * t), target_speed=speed, road_height=heights)
    params = params or VehicleParameters()
    result = simulate(params, inputs, model=model)
    return write_benchmark_bag(path, Benchmark(inputs, result.roll_series(),
                                               {"made_by": "bench_nodes.make_input_bag"}))


def recorded_series(path: Path | str, topic: str = "/roll_state",
                    field: str = "roll_angle") -> list[tuple[int, float]]:
    """(header stamp ns, value) of every message of ``topic`` in a recorded bag, in
    log-time order."""
    from vehicle_roll_sim.bag import iter_messages, stamp_of

    return [(stamp_of(m), float(getattr(m, field))) for _t, _s, m in
            ((t, s, m) for t, s, m in iter_messages(path, [topic]))]


def split_passes(series: Sequence[tuple[int, float]]) -> list[list[tuple[int, float]]]:
    """Cut a recorded series where the stamps go backwards (a replay starting again)."""
    passes: list[list[tuple[int, float]]] = []
    for item in series:
        if not passes or item[0] <= passes[-1][-1][0]:
            passes.append([])
        passes[-1].append(item)
    return passes


# ---------------------------------------------------------------- domains, processes
@contextlib.contextmanager
def domain_lease() -> Iterator[int]:
    """A ROS_DOMAIN_ID in 1..101 held with the test helpers' flock protocol."""
    directory = Path(tempfile.gettempdir()) / "vrs-ros-domains"
    directory.mkdir(parents=True, exist_ok=True)
    deadline = time.monotonic() + 60.0
    start = os.getpid() % 101
    while True:
        for offset in range(101):
            domain_id = 1 + (start + offset) % 101
            handle = (directory / f"{domain_id}.lock").open("wb")
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                handle.close()
                continue
            try:
                yield domain_id
            finally:
                handle.close()
            return
        if time.monotonic() > deadline:
            raise RuntimeError("no free ROS domain id")
        time.sleep(0.2)


def node_command(name: str, *ros_args: str) -> list[str]:
    exe = EXECUTABLE_DIR / name
    base = [str(exe)] if exe.is_file() else [sys.executable, "-m", MODULES[name]]
    return [*base, "--ros-args", *ros_args] if ros_args else base


class Proc:
    """A node process logging to a file; ``wait_for(pattern)`` polls the log."""

    def __init__(self, command: list[str], domain_id: int, log: Path) -> None:
        env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST", PYTHONUNBUFFERED="1",
                   RCUTILS_LOGGING_BUFFERED_STREAM="0")
        self.log = log
        with open(log, "wb") as handle:
            self.process = subprocess.Popen(command, stdout=handle, stderr=subprocess.STDOUT,
                                            stdin=subprocess.DEVNULL, env=env,
                                            start_new_session=True)

    def text(self) -> str:
        return self.log.read_text(errors="replace")

    def wait_for(self, pattern: str, timeout: float = 60.0, count: int = 1) -> list[str]:
        regex = re.compile(pattern)
        deadline = time.monotonic() + timeout
        while True:
            found = regex.findall(self.text())
            if len(found) >= count:
                return found
            if self.process.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"no {pattern!r} in {self.log}:\n{self.text()[-2000:]}")
            time.sleep(0.05)

    def stop(self) -> None:
        if self.process.poll() is None:
            with contextlib.suppress(ProcessLookupError):
                os.killpg(self.process.pid, signal.SIGINT)
            try:
                self.process.wait(10.0)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(self.process.pid, signal.SIGKILL)
                self.process.wait(5.0)


@contextlib.contextmanager
def processes() -> Iterator[list[Proc]]:
    started: list[Proc] = []
    try:
        yield started
    finally:
        for proc in reversed(started):
            proc.stop()


@contextlib.contextmanager
def client_node(domain_id: int) -> Iterator[Any]:
    """An rclpy node in its own context, spun by a background thread."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    context = Context()
    rclpy.init(context=context, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("bench_client", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    stop = threading.Event()

    def spin() -> None:
        while not stop.is_set() and context.ok():
            executor.spin_once(timeout_sec=0.05)

    thread = threading.Thread(target=spin, daemon=True)
    thread.start()
    try:
        yield node
    finally:
        stop.set()
        thread.join(5.0)
        executor.shutdown(timeout_sec=2.0)
        node.destroy_node()
        context.try_shutdown()


def _wait(predicate: Any, timeout: float, what: str) -> None:
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            raise RuntimeError(f"timed out waiting for {what}")
        time.sleep(0.01)


def call(client: Any, request: Any, timeout: float = 30.0) -> Any:
    """A service call that wakes as soon as the response is there."""
    if not client.service_is_ready():
        _wait(client.service_is_ready, timeout, f"service {client.srv_name}")
    done = threading.Event()
    future = client.call_async(request)
    future.add_done_callback(lambda _f: done.set())
    if not done.wait(timeout):
        raise RuntimeError(f"no response of {client.srv_name} within {timeout} s")
    return future.result()


# ------------------------------------------------------------------------ benchmarks
def bench_lockstep_replay(*, duration: float = 10.0) -> dict[str, float]:
    """Lockstep replay of a 1 kHz input bag: player (rate 0) -> sim_node -> player."""
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory() as tmp, domain_lease() as domain:
        bag = make_input_bag(Path(tmp) / "bag_1khz", rate_hz=1000.0, duration=duration)
        for window in (1, 100):
            with processes() as procs:
                sim = Proc(node_command("sim_node", "-p", "mode:=lockstep"), domain,
                           Path(tmp) / f"sim{window}.log")
                procs.append(sim)
                sim.wait_for("sim_node ready")
                player = Proc(node_command("benchmark_player_node", "-p", f"bag:={bag}",
                                           "-p", "rate:=0.0", "-p",
                                           f"lockstep_window:={window}"),
                              domain, Path(tmp) / f"player{window}.log")
                procs.append(player)
                line = player.wait_for(r"playback done: .*", timeout=300.0)[0]
            match = re.search(r"([\d.]+) s of bag in ([\d.]+) s", line)
            assert match is not None, line
            span, wall = float(match.group(1)), float(match.group(2))
            suffix = "" if window == 1 else f"_window{window}"
            out[f"lockstep_replay_rtf{suffix}"] = span / wall
            out[f"lockstep_replay_samples_per_s{suffix}"] = (span * 1000.0 + 1) / wall
    return out


def bench_reset_run_scenario(*, repeats: int = 50) -> dict[str, float]:
    """Round trip of ``~/reset`` + ``~/run_scenario`` for a 10 s double lane change."""
    from vehicle_roll_sim.physics.scenarios import make_scenario
    from vehicle_roll_sim_msgs.srv import ResetSimulation, RunScenario

    params = VehicleParameters()
    inputs = make_scenario("dlc", params, speed_kmh=70.0)
    with tempfile.TemporaryDirectory() as tmp, domain_lease() as domain, \
            processes() as procs:
        sim = Proc(node_command("sim_node", "-p", "mode:=lockstep"), domain,
                   Path(tmp) / "sim.log")
        procs.append(sim)
        sim.wait_for("sim_node ready")
        with client_node(domain) as node:
            reset = node.create_client(ResetSimulation, "/sim_node/reset")
            run = node.create_client(RunScenario, "/sim_node/run_scenario")
            request = RunScenario.Request()
            request.time = inputs.time.tolist()
            request.steering_wheel_angle = inputs.steering_wheel_angle.tolist()
            request.target_speed = inputs.target_speed.tolist()
            rng = np.random.default_rng(1)
            times = []
            for i in range(repeats + 5):
                r = ResetSimulation.Request()
                r.parameter_names = ["roll_stiffness", "roll_inertia"]
                r.parameter_values = [float(rng.uniform(30000, 60000)),
                                      float(rng.uniform(400, 900))]
                r.initial_speed = float(inputs.target_speed[0])
                started = time.perf_counter()
                assert call(reset, r).success
                response = call(run, request)
                elapsed = time.perf_counter() - started
                assert response.success, response.message
                if i >= 5:
                    times.append(elapsed)
    arr = np.array(times) * 1e3
    return {"reset_run_scenario_median_ms": float(np.median(arr)),
            "reset_run_scenario_p95_ms": float(np.percentile(arr, 95)),
            "reset_run_scenario_best_ms": float(arr.min())}


def sleep_loop_jitter(seconds: float = 3.0, period: float = 0.01) -> float:
    """p99 of |period - 10 ms| of a plain ``time.sleep`` loop to absolute deadlines:
    what the machine itself allows (a VM on a shared host is descheduled now and then)."""
    times = []
    start = time.monotonic()
    for n in range(1, int(seconds / period) + 1):
        delay = start + n * period - time.monotonic()
        if delay > 0.0:
            time.sleep(delay)
        times.append(time.monotonic())
    return float(np.percentile(np.abs(np.diff(times) - period), 99) * 1e3)


def bench_realtime_jitter(*, seconds: float = 10.0) -> dict[str, float]:
    """Realtime mode at 100 Hz: p99 of |publish period - 10 ms| from the DDS source
    timestamps (the sim node's system clock when it published each message); the same
    for the arrival times at a subscriber in another process (publish jitter plus
    transport and the subscriber's own wake-up); the share of stamps more than one
    period apart (ticks the node had to catch up); and the p99 of a plain sleep loop
    (the machine's own scheduling noise) for comparison."""
    from rclpy.qos import QoSProfile

    from vehicle_roll_sim_msgs.msg import RollState

    stamps: list[int] = []
    arrivals: list[float] = []
    published: list[int] = []
    with tempfile.TemporaryDirectory() as tmp, domain_lease() as domain, \
            processes() as procs:
        sim = Proc(node_command("sim_node", "-p", "mode:=realtime", "-p",
                                "publish_rate:=100.0", "-p", "initial_speed:=20.0"),
                   domain, Path(tmp) / "sim.log")
        procs.append(sim)
        sim.wait_for("sim_node ready")
        with client_node(domain) as node:
            def on_state(msg: RollState, info: Any) -> None:
                arrivals.append(time.monotonic())
                published.append(int(info["source_timestamp"]))
                stamps.append(msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec)

            node.create_subscription(RollState, "/roll_state", on_state, QoSProfile(depth=100))
            # The window opens once messages flow: discovery can take a few seconds, and
            # the first messages after matching may arrive in a burst.
            deadline = time.monotonic() + 30.0
            while len(arrivals) < 100 and time.monotonic() < deadline:
                time.sleep(0.05)
            if len(arrivals) < 100:
                raise RuntimeError("realtime bench: sim_node's /roll_state did not arrive "
                                   "within 30 s")
            # the machine's own scheduling noise, in another process, at the same time
            floor = subprocess.Popen(
                [sys.executable, "-c", "from vehicle_roll_sim.nodes.bench_nodes import "
                 f"sleep_loop_jitter; print(sleep_loop_jitter({seconds!r}))"],
                stdout=subprocess.PIPE, text=True)
            stamps.clear()
            arrivals.clear()
            published.clear()
            time.sleep(seconds)
            floor_out, _ = floor.communicate(timeout=60.0)
    period = 0.01
    steps = np.diff(np.array(stamps))
    arrival_err = np.abs(np.diff(np.array(arrivals)) - period) * 1e3
    publish_err = np.abs(np.diff(np.array(published)) / 1e9 - period) * 1e3
    return {"realtime_100hz_p99_period_error_ms": float(np.percentile(publish_err, 99)),
            "realtime_100hz_median_period_error_ms": float(np.median(publish_err)),
            "realtime_100hz_p99_arrival_period_error_ms": float(
                np.percentile(arrival_err, 99)),
            "realtime_100hz_caught_up_fraction": float(np.mean(steps > 10_000_000)),
            "realtime_100hz_messages_per_s": (len(published) - 1) / (
                (published[-1] - published[0]) / 1e9),  # the node's own publish rate
            "sleep_loop_100hz_p99_error_ms": float(floor_out.split()[-1])}


def bench_player_throughput(*, duration: float = 10.0) -> dict[str, float]:
    """Player at rate 0 with no simulator (as fast as possible) into a reliable keep-all
    subscriber in another process, which back-pressures the player rather than drop:
    messages per second, and the share received (1.0: nothing lost)."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    from vehicle_roll_sim_msgs.msg import DriverInput, RoadInput, RollState

    counts = {"driver_input": 0, "road_input": 0, "benchmark/roll_state": 0}
    lock = threading.Lock()
    with tempfile.TemporaryDirectory() as tmp, domain_lease() as domain, \
            processes() as procs:
        bag = make_input_bag(Path(tmp) / "bag_1khz", rate_hz=1000.0, duration=duration)
        with client_node(domain) as node:
            for topic, kind in (("road_input", RoadInput), ("driver_input", DriverInput),
                                ("benchmark/roll_state", RollState)):
                def count(msg: Any, topic: str = topic) -> None:
                    with lock:
                        counts[topic] += 1

                # raw: the count, not Python deserialisation, is what this process does
                node.create_subscription(kind, "/" + topic, count, QoSProfile(
                    history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE),
                    raw=True)
            player = Proc(node_command("benchmark_player_node", "-p", f"bag:={bag}", "-p",
                                       "rate:=0.0"), domain, Path(tmp) / "player.log")
            procs.append(player)
            line = player.wait_for(r"playback done: .*", timeout=300.0)[0]
            match = re.search(r"(\d+) messages, [\d.]+ s of bag in ([\d.]+) s", line)
            assert match is not None, line
            messages, wall = int(match.group(1)), float(match.group(2))
            # the subscriber takes what DDS has delivered into its history at its own pace
            deadline = time.monotonic() + 60.0
            while sum(counts.values()) < messages and time.monotonic() < deadline:
                time.sleep(0.1)
    return {"player_messages_per_s": messages / wall,
            "player_received_fraction": sum(counts.values()) / messages}


BENCHMARKS = {
    "node_lockstep_replay": bench_lockstep_replay,
    "node_reset_run_scenario": bench_reset_run_scenario,
    "node_realtime_jitter": bench_realtime_jitter,
    "node_player_throughput": bench_player_throughput,
}

TARGETS: dict[str, tuple[str, float]] = {
    "lockstep_replay_rtf": (">=", 2.0),
    "reset_run_scenario_median_ms": ("<=", 30.0),
    "realtime_100hz_p99_period_error_ms": ("<=", 2.0),
    "player_messages_per_s": (">=", 2000.0),
}
