"""Twin experiment: benchmarks simulated (14-DOF) from the paper's Table 3 parameters; the
tuning starts from Table 1 and must recover the roll behaviour and the total roll stiffness.

Budget (the paper's settings stay the config default): population 30 (Table 2 operators),
80 generations = 2,400 designs = 4,800 simulations of shortened tests: the DLC at 70 km/h
over its first 6 s (both lane changes) and the roll bump over 7.5 s (window from 5 s),
reference sampled every 10 ms. About 10 s on two cores.
"""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.tuning.evaluators import InProcessEvaluator
from vehicle_roll_sim.tuning.runner import NsgaSettings, run_tuning
from vehicle_roll_sim.tuning.selection import non_dominated_mask
from vehicle_roll_sim.tuning.twin import PAPER_TABLE3, total_roll_stiffness, twin_setup

BUDGET = NsgaSettings(generations=80, population=30, seed=1)


@pytest.mark.slow
def test_twin_experiment_recovers_roll_behaviour_and_roll_stiffness() -> None:
    truth = VehicleParameters().replace(**PAPER_TABLE3)
    start = VehicleParameters()  # Table 1 initial design
    setup = twin_setup(truth=truth, start=start, handling_duration=6.0, ride_duration=7.5,
                       output_step=0.01)
    rms_handling, rms_ride = setup.handling.reference_rms, setup.ride.reference_rms
    evaluator = InProcessEvaluator(setup)
    initial = evaluator.evaluate(setup.initial[None, :])[0]
    assert initial[0] > 0.05 * rms_handling and initial[1] > 0.05 * rms_ride  # not trivial
    run = run_tuning(setup, evaluator, BUDGET)
    assert run.evaluations <= BUDGET.generations * BUDGET.population
    assert np.all(non_dominated_mask(run.pareto_objectives))
    f1, f2 = run.selected_objectives
    assert f1 <= 0.02 * rms_handling, f"f1 = {100 * f1 / rms_handling:.2f} % of RMS"
    assert f2 <= 0.02 * rms_ride, f"f2 = {100 * f2 / rms_ride:.2f} % of RMS"
    tuned = setup.parameters(run.selected_design)
    error = total_roll_stiffness(tuned) / total_roll_stiffness(truth) - 1.0
    assert abs(error) <= 0.05, f"total roll stiffness off by {100 * error:.2f} %"
    # the tuning moved away from the initial design's total roll stiffness (9 % lower)
    assert total_roll_stiffness(start) / total_roll_stiffness(truth) - 1.0 < -0.08
