"""Performance benchmarks (``vrs bench``, ``make bench``), all in this subpackage.

Each benchmark is a function returning a dict of named numbers; :data:`BENCHMARKS` lists
them in run order and imports a benchmark's module only when it runs (the node benchmarks
need rclpy, the CommonRoad one ``vehiclemodels``). :data:`TARGETS` holds the target of
every number that has one; :func:`evaluate_targets` gives a verdict per target.

=====================  =============================================================
module                 benchmarks
=====================  =============================================================
``timing``             ``machine_reference``; the best-of-N timing all of them use
``physics``            ``real_time_factor``, ``batch``
``commonroad``         ``commonroad``: ours against CommonRoad's multi-body model
``carsim``             ``carsim_import``
``tuning``             ``paper_scale_tuning`` (in process)
``nodes``              ``node_lockstep_replay``, ``node_reset_run_scenario``,
                       ``node_realtime_jitter``, ``node_player_throughput``
``tuner_node``         ``tuner_node_paper_scale`` (tuner_node and two sim nodes)
``processes``          what the node benchmarks run on: ROS domains, node processes,
                       an rclpy client (the tests' ``test/ros_helpers.py`` builds on it)
=====================  =============================================================
"""

from __future__ import annotations

import importlib
import inspect
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Benchmark:
    """A benchmark: ``function`` of module ``vehicle_roll_sim.bench.<module>``."""

    name: str
    module: str
    function: str

    def options(self) -> set[str]:
        """The keyword options the benchmark takes (``repeats``, ``duration``, ...)."""
        return set(inspect.signature(self._resolve()).parameters)

    def _resolve(self) -> Any:
        return getattr(importlib.import_module(f"{__name__}.{self.module}"), self.function)

    def __call__(self, **options: Any) -> dict[str, Any]:
        """Run it; options it does not take are left out (e.g. ``repeats`` for a
        benchmark that runs once)."""
        function = self._resolve()
        accepted = inspect.signature(function).parameters
        result: dict[str, Any] = function(**{k: v for k, v in options.items()
                                             if k in accepted and v is not None})
        return result


BENCHMARKS: dict[str, Benchmark] = {b.name: b for b in (
    Benchmark("machine_reference", "timing", "bench_machine_reference"),
    Benchmark("real_time_factor", "physics", "bench_real_time_factor"),
    Benchmark("batch", "physics", "bench_batch"),
    Benchmark("commonroad", "commonroad", "bench_commonroad"),
    Benchmark("carsim_import", "carsim", "bench_carsim_import"),
    Benchmark("paper_scale_tuning", "tuning", "bench_paper_scale_tuning"),
    Benchmark("node_lockstep_replay", "nodes", "bench_lockstep_replay"),
    Benchmark("node_reset_run_scenario", "nodes", "bench_reset_run_scenario"),
    Benchmark("node_realtime_jitter", "nodes", "bench_realtime_jitter"),
    Benchmark("node_player_throughput", "nodes", "bench_player_throughput"),
    Benchmark("tuner_node_paper_scale", "tuner_node", "bench_tuner_node_paper_scale"),
)}

#: How far CommonRoad's peak roll may be from ours, relative: the tyre models cannot be
#: matched exactly (:mod:`vehicle_roll_sim.bench.commonroad`).
PEAK_ROLL_TOLERANCE = 0.10

#: The targets (the issue's, and the README's Performance table): number -> (op, value).
TARGETS: dict[str, tuple[str, float]] = {
    "rtf_14dof": (">=", 3000.0),
    "rtf_4dof": (">=", 30000.0),
    "batch_sims_per_s": (">=", 600.0),
    "ratio_vs_commonroad_mb": (">=", 100.0),
    # CommonRoad's answer checked: its peak roll within the tolerance of ours
    "commonroad_peak_roll_rel_diff": ("<=", PEAK_ROLL_TOLERANCE),
    "carsim_import_s": ("<=", 1.0),
    "paper_scale_tune_s": ("<=", 60.0),
    "tuner_node_paper_scale_s": ("<=", 600.0),
    "reset_run_scenario_median_ms": ("<=", 30.0),
    # the README's row: the player's lockstep_window 100
    "lockstep_replay_rtf_window100": (">=", 2.0),
    "player_messages_per_s": (">=", 2000.0),
    "realtime_100hz_p99_period_error_ms": ("<=", 2.0),
}

#: Which benchmark produces each target's number.
TARGET_BENCHMARKS: dict[str, str] = {
    "rtf_14dof": "real_time_factor", "rtf_4dof": "real_time_factor",
    "batch_sims_per_s": "batch", "ratio_vs_commonroad_mb": "commonroad",
    "commonroad_peak_roll_rel_diff": "commonroad", "carsim_import_s": "carsim_import",
    "paper_scale_tune_s": "paper_scale_tuning",
    "tuner_node_paper_scale_s": "tuner_node_paper_scale",
    "reset_run_scenario_median_ms": "node_reset_run_scenario",
    "lockstep_replay_rtf_window100": "node_lockstep_replay",
    "player_messages_per_s": "node_player_throughput",
    "realtime_100hz_p99_period_error_ms": "node_realtime_jitter",
}


def meets(name: str, value: float) -> bool | None:
    """Whether ``value`` meets the target of ``name`` (None: no target, or no number)."""
    if name not in TARGETS or not isinstance(value, int | float) or not math.isfinite(value):
        return None
    op, target = TARGETS[name]
    return value >= target if op == ">=" else value <= target


def evaluate_targets(results: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """A verdict for every target: ``{"op", "target", "value", "meets", "benchmark"}``;
    ``value`` and ``meets`` are None for a benchmark that did not run (or gave no
    finite number)."""
    verdicts: dict[str, dict[str, Any]] = {}
    for name, (op, target) in TARGETS.items():
        value = results.get(name)
        number = float(value) if isinstance(value, int | float) else None
        verdicts[name] = {"op": op, "target": target, "value": number,
                          "meets": meets(name, number) if number is not None else None,
                          "benchmark": TARGET_BENCHMARKS[name]}
    return verdicts


def run_benchmarks(names: list[str] | None = None, **options: Any) -> dict[str, Any]:
    """Run ``names`` (default: all, in order) with ``options`` (e.g. ``repeats=1``);
    the numbers of all of them in one dict, plus ``<name>_bench_s`` (each one's wall
    time) and ``targets`` (:func:`evaluate_targets`)."""
    import sys
    import time

    results: dict[str, Any] = {}
    for name in names or list(BENCHMARKS):
        started = time.perf_counter()
        sys.stderr.write(f"bench {name} ...\n")
        results.update(BENCHMARKS[name](**options))
        results[f"{name}_bench_s"] = time.perf_counter() - started
    results["targets"] = evaluate_targets(results)
    return results
