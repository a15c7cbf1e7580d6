"""Evaluators: design vectors in, objectives out.

The optimiser knows designs only through an :class:`Evaluator`. :class:`InProcessEvaluator`
simulates both tests in one :func:`~vehicle_roll_sim.physics.engine.simulate_batches` call on
all cores; the ROS tuner node provides another one that calls sim nodes' ``~/reset`` and
``~/run_scenario`` services. Both use the same :class:`~.design.TuningSetup` to turn design
vectors into parameters and roll series into objectives, so they score a design alike.
"""

from __future__ import annotations

import time
from typing import Protocol, runtime_checkable

import numpy as np

from vehicle_roll_sim.physics.engine import (
    BatchResult,
    BatchScenario,
    batch_scenario,
    simulate_batches,
)
from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.tuning.design import TuningSetup
from vehicle_roll_sim.tuning.objectives import DIVERGED_OBJECTIVE


@runtime_checkable
class Evaluator(Protocol):
    """Scores design vectors.

    ``evaluate(designs)`` takes an array (n, n_var) of design vectors (columns in the order
    of ``TuningSetup.variables``) and returns the objectives (n, 2): f1 (handling), f2
    (ride). It must be deterministic for deterministic tuning runs, and it returns
    :data:`~.objectives.DIVERGED_OBJECTIVE` for a design whose run failed rather than
    raising. ``name`` says what it is (shown in logs and the result summary).
    """

    name: str

    def evaluate(self, designs: np.ndarray) -> np.ndarray: ...


class InProcessEvaluator:
    """Simulates every design of a call in both tests, all runs in one parallel batch
    (:func:`~vehicle_roll_sim.physics.engine.simulate_batches`) on ``workers`` cores."""

    def __init__(self, setup: TuningSetup, *, workers: int | None = None) -> None:
        if workers is not None and (isinstance(workers, bool) or int(workers) < 1):
            raise ValueError(f"workers must be a positive integer, got {workers!r}")
        self.setup = setup
        self.workers = None if workers is None else int(workers)
        self.name = "in-process" + ("" if workers is None else f" ({self.workers} workers)")
        self.simulations = 0
        self.simulation_time_s = 0.0
        self._scenarios: tuple[BatchScenario, BatchScenario] | None = None

    def scenarios(self) -> tuple[BatchScenario, BatchScenario]:
        """The two tests sampled onto the step grid (once, at the first call)."""
        if self._scenarios is None:
            handling, ride = (
                batch_scenario(case.inputs, model=self.setup.model, dt=self.setup.dt,
                               output_time=case.output_time, initial_speed=case.start_speed)
                for case in self.setup.cases)
            self._scenarios = (handling, ride)
        return self._scenarios

    def _simulate(self, params: list[VehicleParameters]) -> list[BatchResult]:
        batches = simulate_batches(params, self.scenarios(), model=self.setup.model,
                                   workers=self.workers, channels=("roll_angle", "roll_rate"))
        self.simulations += len(batches) * len(params)
        return batches

    def evaluate(self, designs: np.ndarray) -> np.ndarray:
        designs = np.atleast_2d(np.asarray(designs, dtype=np.float64))
        if designs.shape[1] != self.setup.n_var:
            raise ValueError(f"designs have {designs.shape[1]} columns, expected "
                             f"{self.setup.n_var} (the design variables)")
        objectives = np.full((designs.shape[0], 2), DIVERGED_OBJECTIVE)
        sets = self.setup.parameter_sets(designs)
        valid = [i for i, p in enumerate(sets) if p is not None]
        if not valid:
            return objectives
        params = [p for p in sets if p is not None]
        started = time.perf_counter()
        handling, ride = self._simulate(params)
        self.simulation_time_s += time.perf_counter() - started
        angle_h, rate_h, angle_r, rate_r = (handling.roll_angle(), handling.roll_rate(),
                                            ride.roll_angle(), ride.roll_rate())
        # a diverged run has NaN outputs from its failure on; make the whole row NaN so the
        # objective is the penalty even if the failure came after the last output time
        angle_h[~handling.ok] = np.nan
        angle_r[~ride.ok] = np.nan
        weighted = self.setup.objective.roll_rate_weight > 0.0
        objectives[valid] = self.setup.objectives_from_batch(
            angle_h, angle_r, rate_h if weighted else None, rate_r if weighted else None)
        return objectives
