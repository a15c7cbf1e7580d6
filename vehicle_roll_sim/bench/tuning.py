"""Benchmark of the tuner in process (``vrs bench``): the paper-scale NSGA-II run."""

from __future__ import annotations

import tempfile
import time
from typing import Any

from vehicle_roll_sim.tuning.evaluators import InProcessEvaluator
from vehicle_roll_sim.tuning.runner import NsgaSettings, run_tuning
from vehicle_roll_sim.tuning.twin import twin_setup


def paper_scale_benchmark(*, workers: int | None = None, generations: int | None = None,
                          checkpoint: bool = True) -> dict[str, Any]:
    """Time the paper-scale tuning run: Table 2 settings (500 generations x population 30),
    both tests (DLC 70 km/h and roll bump 20 km/h, 10 s each, 14-DOF at its default step) on
    twin benchmarks generated in memory from Table 3, starting from Table 1; about 15,000
    designs = 30,000 simulations. Checkpoints go to a temporary directory, as in a real run.

    Returns ``paper_scale_tune_s`` (wall time of the tuning run, benchmark generation and
    compilation excluded), ``paper_scale_tune_cpu_s`` (CPU time of all threads: on a
    machine shared with other work, ``cpu_s / cores`` is what the run costs),
    ``evaluations`` (designs), ``simulations``, ``generations``, ``simulations_per_s``,
    ``hypervolume``, and how close the run comes to its batches' own rate:
    ``paper_scale_batch_sims_per_s`` (simulations over the time spent in the evaluator's
    ``simulate_batches`` calls, in this run, under its load) and ``paper_scale_vs_batch``
    (``simulations_per_s`` over it: the share of the run's time that simulates; the rest is
    NSGA-II, checkpoints, design checks and scoring).
    """
    setup = twin_setup()
    settings = NsgaSettings() if generations is None else NsgaSettings(generations=generations)
    evaluator = InProcessEvaluator(setup, workers=workers)
    evaluator.evaluate(setup.initial[None, :])  # compile and warm up outside the timing
    evaluator.simulations = 0
    evaluator.simulation_time_s = 0.0
    with tempfile.TemporaryDirectory(prefix="vrs-tune-bench-") as tmp:
        started, cpu_started = time.perf_counter(), time.process_time()
        run = run_tuning(setup, evaluator, settings, out_dir=tmp if checkpoint else None)
        elapsed = time.perf_counter() - started
        cpu = time.process_time() - cpu_started
    return {
        "paper_scale_tune_s": round(elapsed, 3),
        "paper_scale_tune_cpu_s": round(cpu, 3),
        "evaluations": run.evaluations,
        "simulations": evaluator.simulations,
        "generations": run.generations,
        "simulations_per_s": round(evaluator.simulations / elapsed, 1),
        "hypervolume": run.hypervolume,
        "paper_scale_batch_sims_per_s": round(
            evaluator.simulations / evaluator.simulation_time_s, 1),
        "paper_scale_vs_batch": round(evaluator.simulation_time_s / elapsed, 4),
    }


def bench_paper_scale_tuning(*, generations: int | None = None) -> dict[str, Any]:
    """``vrs bench``'s ``paper_scale_tuning``: :func:`paper_scale_benchmark` with its
    defaults (``generations`` overrides the 500, for a short run)."""
    return paper_scale_benchmark(generations=generations)
