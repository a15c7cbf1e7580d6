"""Parameter tuning with NSGA-II (the paper's Section 4), ROS-free.

The pieces, and what the ROS tuner node reuses:

* :class:`TuningSetup` (design.py): the problem: design variables, base vehicle, model,
  step, the two :class:`BenchmarkCase` tests (inputs, reference, window, output times) and
  the :class:`ObjectiveSettings`; turns design vectors into parameters and simulated roll
  series into objectives.
* :class:`Evaluator` (evaluators.py): ``evaluate(designs (n, n_var)) -> objectives (n, 2)``
  plus ``name``; :class:`InProcessEvaluator` simulates with ``simulate_batch``.
* :func:`run_tuning` (runner.py): NSGA-II with :class:`NsgaSettings` (Table 2 defaults),
  checkpoint/resume, hypervolume history; returns a :class:`TuningRun`.
* :func:`write_results` (results.py): the result directory; :func:`load_tuning_config`
  (config.py): YAML configs. (The paper-scale timing run is a benchmark:
  :mod:`vehicle_roll_sim.bench.tuning`.)
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from vehicle_roll_sim.tuning.config import TuningConfig, load_tuning_config
    from vehicle_roll_sim.tuning.design import BenchmarkCase, DesignVariable, TuningSetup
    from vehicle_roll_sim.tuning.evaluators import Evaluator, InProcessEvaluator
    from vehicle_roll_sim.tuning.objectives import DIVERGED_OBJECTIVE, ObjectiveSettings
    from vehicle_roll_sim.tuning.results import write_results
    from vehicle_roll_sim.tuning.runner import (
        GenerationRecord,
        NsgaSettings,
        TuningRun,
        run_tuning,
    )
    from vehicle_roll_sim.tuning.selection import compromise_index, non_dominated_mask

# Imported on first use, so that importing one submodule (e.g. the objectives for the CLI's
# --help) does not load pymoo and matplotlib.
_HOMES: dict[str, str] = {
    "TuningConfig": "config", "load_tuning_config": "config", "BenchmarkCase": "design",
    "DesignVariable": "design", "TuningSetup": "design", "Evaluator": "evaluators",
    "InProcessEvaluator": "evaluators",
    "DIVERGED_OBJECTIVE": "objectives", "ObjectiveSettings": "objectives",
    "write_results": "results", "GenerationRecord": "runner", "NsgaSettings": "runner",
    "TuningRun": "runner", "run_tuning": "runner", "compromise_index": "selection",
    "non_dominated_mask": "selection",
}


def __getattr__(name: str) -> Any:
    if name not in _HOMES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_HOMES[name]}"), name)


__all__ = [
    "DIVERGED_OBJECTIVE",
    "BenchmarkCase",
    "DesignVariable",
    "Evaluator",
    "GenerationRecord",
    "InProcessEvaluator",
    "NsgaSettings",
    "ObjectiveSettings",
    "TuningConfig",
    "TuningRun",
    "TuningSetup",
    "compromise_index",
    "load_tuning_config",
    "non_dominated_mask",
    "run_tuning",
    "write_results",
]
