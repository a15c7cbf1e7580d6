"""Twin experiment: does NSGA-II find known parameters again from noisy roll benchmarks?

The problem is :func:`~vehicle_roll_sim.tuning.twin.identification_setup` (docs/tuning.md,
"Twin experiment"):

* truth: the paper's Table 3, 14-DOF model; every parameter that is not tuned is the
  truth's;
* the paper's eleven design variables, each with bounds a factor of three wide (upper =
  3 x lower) around its true value, the truth at a seeded random place between a quarter
  and three quarters of each range on a log scale (never at the centre of the box);
* the start: a random Latin hypercube sample of those bounds, no injected design
  (``include_initial_design=False``);
* benchmarks: the ISO double lane change at 70 km/h (first 6 s) and the roll-mode bump at a
  constant 20 km/h (3 s, no speed-up phase), sampled every 10 ms, with seeded Gaussian noise
  of 1 % of each test's RMS roll angle added to the reference;
* budget: population 60 x 200 generations = 12,000 designs = 24,000 simulations of 6 s and
  3 s (2 ms step); 20-25 s on two idle cores, about 60 s on a busy machine. (Population 40 needed
  300 generations and still missed once in six seeds; 60 x 200 recovered all three
  quantities within 0.6 % for each of six seeds.)

Identifiable and checked on the tuned (compromise) design: the total roll stiffness (springs'
roll contribution + anti-roll bars) within 2 %, the roll inertia within 5 % and the total roll
damping (dampers' contribution + roll_damping) within 5 %. The same check fails on the design
the tuner starts from, so it needs the tuner to pass. Not identifiable from roll alone (the
split of the total roll stiffness between springs and bars, the split of the total roll damping
between dampers and roll_damping): checked by simulation, without a tuning run.
"""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_roll_sim.physics.params import PAPER_DESIGN_VARIABLES, VehicleParameters
from vehicle_roll_sim.tuning.design import TuningSetup
from vehicle_roll_sim.tuning.evaluators import InProcessEvaluator
from vehicle_roll_sim.tuning.runner import NsgaSettings, TuningRun, run_tuning
from vehicle_roll_sim.tuning.selection import non_dominated_mask
from vehicle_roll_sim.tuning.twin import (
    IDENTIFICATION_BOUND_RATIO,
    IDENTIFICATION_NOISE,
    PAPER_TABLE3,
    factor_bounds,
    identification_setup,
    spring_roll_stiffness,
    total_roll_damping,
    total_roll_stiffness,
    with_damper_share,
    with_spring_share,
)

TRUTH = VehicleParameters().replace(**PAPER_TABLE3)
BUDGET = NsgaSettings(generations=200, population=60, seed=1, include_initial_design=False)
#: What the tuned design must recover (relative error).
TOLERANCES = {"total roll stiffness": 0.02, "roll inertia": 0.05, "total roll damping": 0.05}


def recovery_errors(params: VehicleParameters) -> dict[str, float]:
    """Relative errors of the identifiable quantities of ``params`` against the truth."""
    return {
        "total roll stiffness": total_roll_stiffness(params) / total_roll_stiffness(TRUTH) - 1,
        "roll inertia": params.roll_inertia / TRUTH.roll_inertia - 1,
        "total roll damping": total_roll_damping(params) / total_roll_damping(TRUTH) - 1,
    }


def recovered(params: VehicleParameters) -> bool:
    errors = recovery_errors(params)
    return all(abs(errors[name]) <= tolerance for name, tolerance in TOLERANCES.items())


def describe(params: VehicleParameters) -> str:
    errors = ", ".join(f"{name} {100 * e:+.2f} %" for name, e in recovery_errors(params).items())
    share = spring_roll_stiffness(params) / total_roll_stiffness(params)
    return f"{errors}; springs' share of the roll stiffness {share:.3f}"


def relative(setup: TuningSetup, objectives: np.ndarray) -> np.ndarray:
    """Objectives as fractions of each benchmark's RMS roll angle."""
    return objectives / np.array([setup.handling.reference_rms, setup.ride.reference_rms])


def as_row(setup: TuningSetup, params: VehicleParameters) -> np.ndarray:
    return np.array([getattr(params, name) for name in setup.names])


@pytest.fixture(scope="module")
def setup() -> TuningSetup:
    return identification_setup(seed=BUDGET.seed)


@pytest.fixture(scope="module")
def tuned(setup: TuningSetup) -> TuningRun:
    return run_tuning(setup, InProcessEvaluator(setup), BUDGET)


def test_problem_bounds_and_noise(setup: TuningSetup) -> None:
    assert setup.names == PAPER_DESIGN_VARIABLES
    for variable in setup.variables:
        truth = getattr(TRUTH, variable.name)
        assert variable.upper / variable.lower == pytest.approx(IDENTIFICATION_BOUND_RATIO)
        position = np.log(truth / variable.lower) / np.log(IDENTIFICATION_BOUND_RATIO)
        assert 0.25 <= position <= 0.75, variable.name
        assert variable.initial != pytest.approx(truth, rel=1e-3)  # the truth is not given
    positions = [np.log(getattr(TRUTH, v.name) / v.lower) for v in setup.variables]
    assert np.ptp(positions) > 0.2  # not one common place for every variable
    assert factor_bounds({"roll_inertia": 825.0}, seed=1) == factor_bounds(
        {"roll_inertia": 825.0}, seed=1)
    clean = identification_setup(seed=BUDGET.seed, noise=0.0)
    for noisy_case, clean_case in zip(setup.cases, clean.cases, strict=True):
        noise = noisy_case.reference_roll_angle - clean_case.reference_roll_angle
        assert np.std(noise) / clean_case.reference_rms == pytest.approx(
            IDENTIFICATION_NOISE, rel=0.1)
        assert abs(np.mean(noise)) < 0.2 * np.std(noise)
    # the truth scores the noise: about 1 % of each test's RMS roll angle
    floor = relative(setup, InProcessEvaluator(setup).evaluate(as_row(setup, TRUTH)[None]))[0]
    assert floor == pytest.approx([IDENTIFICATION_NOISE] * 2, rel=0.1)


def test_split_of_roll_stiffness_and_damping_is_not_identifiable() -> None:
    """The roll sees the totals: moving roll stiffness between springs and bars, or roll
    damping between dampers and roll_damping, changes the roll angle by less than the 1 %
    noise in both tests (and by under a fifth of it in the handling test), while moving
    the same amount into or out of the total changes it by several times the noise."""
    setup = identification_setup(seed=BUDGET.seed, noise=0.0)
    evaluator = InProcessEvaluator(setup)
    moved_stiffness = 0.1 * spring_roll_stiffness(TRUTH)  # 5.6 % of the total
    same_total = [with_spring_share(TRUTH, 0.9), with_spring_share(TRUTH, 1.1),
                  with_damper_share(TRUTH, 0.6), with_damper_share(TRUTH, 1.8)]
    for params in same_total:
        assert total_roll_stiffness(params) == pytest.approx(total_roll_stiffness(TRUTH))
        assert total_roll_damping(params) == pytest.approx(total_roll_damping(TRUTH))
    other_total = [TRUTH.replace(roll_stiffness=TRUTH.roll_stiffness + moved_stiffness),
                   TRUTH.replace(roll_stiffness=TRUTH.roll_stiffness - moved_stiffness),
                   TRUTH.replace(roll_damping=TRUTH.roll_damping * 0.8)]
    f = relative(setup, evaluator.evaluate(np.array(
        [as_row(setup, p) for p in same_total + other_total])))
    split, total = f[:len(same_total)], f[len(same_total):]
    assert np.all(split < IDENTIFICATION_NOISE), split
    assert np.all(split[:, 0] < 0.2 * IDENTIFICATION_NOISE), split
    assert np.all(total.max(axis=1) > 4 * IDENTIFICATION_NOISE), total


@pytest.mark.slow
def test_twin_experiment_recovers_the_identifiable_parameters(setup: TuningSetup,
                                                             tuned: TuningRun) -> None:
    assert tuned.evaluations <= BUDGET.generations * BUDGET.population
    assert np.all(non_dominated_mask(tuned.pareto_objectives))
    f1, f2 = relative(setup, tuned.selected_objectives)
    assert f1 <= 2 * IDENTIFICATION_NOISE and f2 <= 2 * IDENTIFICATION_NOISE, (f1, f2)
    params = setup.parameters(tuned.selected_design)
    assert recovered(params), describe(params)


@pytest.mark.slow
def test_twin_experiment_fails_without_the_tuner(setup: TuningSetup) -> None:
    """The power of the check above: the design the tuner starts from (the compromise of
    the random initial population, i.e. a "tuning" of one generation) misses it, and so
    does every one of the 60 random designs."""
    start = run_tuning(setup, InProcessEvaluator(setup), BUDGET.replace(generations=1))
    params = setup.parameters(start.selected_design)
    assert not recovered(params), describe(params)
    population = [setup.parameters(row) for row in start.population_designs]
    assert len(population) == BUDGET.population
    assert not any(recovered(p) for p in population)
    f1, f2 = relative(setup, start.selected_objectives)
    assert min(f1, f2) > 2 * IDENTIFICATION_NOISE, (f1, f2)
