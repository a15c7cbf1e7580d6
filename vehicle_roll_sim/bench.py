"""Performance benchmarks (``vrs bench``, ``make bench``).

Each benchmark is a function returning a dict of named numbers; :data:`BENCHMARKS` lists
them in run order. Every benchmark warms up first (numba compilation or cache loading is
not measured) and repeats its timed part, reporting the best of the repeats (the least
disturbed by the other processes of a shared machine).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba as nb
import numpy as np

from vehicle_roll_sim.paths import shared_carsim_dir
from vehicle_roll_sim.physics.engine import simulate, simulate_batch
from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.physics.scenarios import make_scenario
from vehicle_roll_sim.series import InputSeries

BENCH_SPEED_KMH = 70.0
BENCH_DURATION = 10.0  # s


def _bench_inputs(params: VehicleParameters) -> InputSeries:
    """The 10 s manoeuvre of the speed benchmarks: a 30 deg, 0.5 Hz sine steer at 70 km/h."""
    return make_scenario("sine_steer", params, speed_kmh=BENCH_SPEED_KMH,
                         duration=BENCH_DURATION)


def _best_of(repeats: int, run: Callable[[], float]) -> float:
    return min(run() for _ in range(repeats))


def bench_machine_reference(*, repeats: int = 9) -> dict[str, float]:
    """How fast this machine runs plain Python right now: ns per iteration of a
    ``for`` loop that adds integers (about 60-80 ns on an idle 2 GHz Xeon core). A shared
    VM's speed changes with its host's load; this number lets runs on different days be
    compared (every other number here scales with it, roughly)."""
    def once() -> float:
        started = time.perf_counter()
        total = 0
        for i in range(2_000_000):
            total += i
        return time.perf_counter() - started

    times = [once() for _ in range(repeats)]
    # the median, not the best: this is the machine's speed during the run, the
    # context every other (best-of) number was taken in
    return {"machine_python_loop_ns": float(np.median(times)) / 2_000_000 * 1e9,
            "machine_python_loop_best_ns": min(times) / 2_000_000 * 1e9}


def bench_real_time_factor(*, repeats: int = 20) -> dict[str, float]:
    """Simulated seconds per wall second of one run on one core, both models."""
    params = VehicleParameters()
    inputs = _bench_inputs(params)
    out: dict[str, float] = {}
    for model in ("14dof", "4dof"):
        simulate(params, inputs, model=model)  # warm-up

        def once(model: str = model) -> float:
            started = time.perf_counter()
            simulate(params, inputs, model=model)
            return time.perf_counter() - started

        wall = _best_of(repeats, once)
        out[f"rtf_{model}"] = BENCH_DURATION / wall
        out[f"wall_per_run_{model}_ms"] = wall * 1e3
    return out


def bench_batch(*, n_sets: int = 120, repeats: int = 5) -> dict[str, float]:
    """10 s 14-DOF runs per second on all cores (one scenario, varied parameters)."""
    base = VehicleParameters()
    inputs = _bench_inputs(base)
    rng = np.random.default_rng(0)
    sets = [base.replace(roll_stiffness=float(k), roll_inertia=float(i))
            for k, i in zip(rng.uniform(20000, 60000, n_sets), rng.uniform(300, 1000, n_sets),
                            strict=True)]
    simulate_batch(sets[:4], inputs)  # warm-up

    def once() -> float:
        started = time.perf_counter()
        result = simulate_batch(sets, inputs)
        wall = time.perf_counter() - started
        assert bool(result.ok.all())
        return wall

    wall = _best_of(repeats, once)
    return {"batch_sims_per_s": n_sets / wall, "batch_threads": float(nb.get_num_threads())}


def bench_commonroad(*, repeats: int = 3) -> dict[str, float]:
    """The 14-DOF model against CommonRoad's multi-body model on the same manoeuvre.

    CommonRoad (``commonroad-vehicle-models``, a benchmark-only dependency) is run as its
    documentation shows: ``vehicle_dynamics_mb`` integrated with ``scipy.integrate.odeint``
    over the output grid, with the steering rate of the same sine steer as its input. Both
    produce outputs every 10 ms over 10 s.
    """
    from scipy.integrate import odeint
    from vehiclemodels.init_mb import init_mb
    from vehiclemodels.parameters_vehicle2 import parameters_vehicle2
    from vehiclemodels.vehicle_dynamics_mb import vehicle_dynamics_mb

    params = VehicleParameters()
    inputs = _bench_inputs(params)
    t = np.arange(0.0, BENCH_DURATION + 1e-9, 0.01)
    road_wheel = np.interp(t, inputs.time, inputs.steering_wheel_angle) / params.steering_ratio
    steer_rate = np.gradient(road_wheel, t)
    speed = BENCH_SPEED_KMH / 3.6
    p = parameters_vehicle2()
    x0 = init_mb([0.0, 0.0, 0.0, speed, 0.0, 0.0, 0.0], p)

    def rhs(x: list[float], time_s: float) -> list[float]:
        k = min(int(time_s / 0.01), t.size - 1)
        return vehicle_dynamics_mb(x, [float(steer_rate[k]), 0.0], p)

    def once_commonroad() -> float:
        started = time.perf_counter()
        odeint(rhs, x0, t)
        return time.perf_counter() - started

    def once_ours() -> float:
        started = time.perf_counter()
        simulate(params, inputs, output_time=t)
        return time.perf_counter() - started

    simulate(params, inputs, output_time=t)
    ours = _best_of(20, once_ours)
    theirs = _best_of(repeats, once_commonroad)
    return {"commonroad_mb_wall_s": theirs, "ours_14dof_wall_s": ours,
            "ratio_vs_commonroad_mb": theirs / ours}


def bench_paper_scale_tuning() -> dict[str, Any]:
    """The paper-scale NSGA-II run in-process (500 generations x 30, both tests)."""
    from vehicle_roll_sim.tuning.bench import paper_scale_benchmark

    return paper_scale_benchmark()


CARSIM_ROUGH_ROAD = "vhf_rough_road_accel"


def _shared_carsim() -> Path | None:
    """``../shared/carsim`` beside the repository (test fixtures; not part of the package)."""
    return shared_carsim_dir()


def bench_carsim_import(*, repeats: int = 5) -> dict[str, Any]:
    """Import of the 699-channel, 3.6 MB CarSim CSV (with its .vs and .par)."""
    from vehicle_roll_sim.carsim import import_carsim

    carsim = _shared_carsim()
    if carsim is None:
        return {"carsim_import_s": float("nan"), "carsim_import_note": "../shared/carsim absent"}
    csv_path = next((carsim / CARSIM_ROUGH_ROAD).glob("*.csv"))
    import_carsim(csv_path)  # warm-up (module imports, first-call costs)

    def once() -> float:
        started = time.perf_counter()
        import_carsim(csv_path)
        return time.perf_counter() - started

    return {"carsim_import_s": _best_of(repeats, once),
            "carsim_import_mb": csv_path.stat().st_size / 1e6}


def _node_benchmark(name: str) -> Callable[[], dict[str, Any]]:
    """A benchmark of the ROS nodes (``vehicle_roll_sim.nodes.bench_nodes``: real node
    processes over DDS on this machine); rclpy is imported only when it runs."""
    def run() -> dict[str, Any]:
        import importlib

        bench_nodes = importlib.import_module("vehicle_roll_sim.nodes.bench_nodes")
        result: dict[str, Any] = bench_nodes.BENCHMARKS[name]()
        return result

    return run


BENCHMARKS: dict[str, Callable[[], dict[str, Any]]] = {
    "machine_reference": bench_machine_reference,
    "real_time_factor": bench_real_time_factor,
    "batch": bench_batch,
    "commonroad": bench_commonroad,
    "carsim_import": bench_carsim_import,
    "paper_scale_tuning": bench_paper_scale_tuning,
    "node_lockstep_replay": _node_benchmark("node_lockstep_replay"),
    "node_reset_run_scenario": _node_benchmark("node_reset_run_scenario"),
    "node_realtime_jitter": _node_benchmark("node_realtime_jitter"),
    "node_player_throughput": _node_benchmark("node_player_throughput"),
    # tuner_node with two sim nodes (processes over DDS); imported when it runs
    "tuner_node_paper_scale": lambda: __import__(
        "vehicle_roll_sim.nodes.tuner_bench",
        fromlist=["bench_tuner_node_paper_scale"]).bench_tuner_node_paper_scale(),
}

#: Targets (issue text); ``vrs bench`` prints each number against its target.
TARGETS: dict[str, tuple[str, float]] = {
    "rtf_14dof": (">=", 3000.0),
    "rtf_4dof": (">=", 30000.0),
    "batch_sims_per_s": (">=", 600.0),
    "ratio_vs_commonroad_mb": (">=", 100.0),
    "carsim_import_s": ("<=", 1.0),
    "paper_scale_tune_s": ("<=", 60.0),
}


def meets(name: str, value: float) -> bool | None:
    if name not in TARGETS or not math.isfinite(value):
        return None
    op, target = TARGETS[name]
    return value >= target if op == ">=" else value <= target
