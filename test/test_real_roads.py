"""Roads with absolute elevation and grade (CarSim's Zgnd is a height in the global frame)."""

from __future__ import annotations

import numpy as np
import pytest

from vehicle_roll_sim.physics.engine import initial_state, simulate
from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.physics.scenarios import make_scenario
from vehicle_roll_sim.series import InputSeries

PARAMS = VehicleParameters()


def _on_a_hill(inputs: InputSeries, params: VehicleParameters, *, offset: float,
               grade: float) -> InputSeries:
    """The same inputs on a road ``offset`` lower and climbing at ``grade`` (rise per run),
    each wheel at its own station (front wheels a wheelbase ahead of the rear ones)."""
    station = np.concatenate([[0.0], np.cumsum(np.diff(inputs.time)
                                                * 0.5 * (inputs.target_speed[1:]
                                                         + inputs.target_speed[:-1]))])
    ahead = np.array([params.wheelbase, params.wheelbase, 0.0, 0.0])
    road = inputs.road_height + offset + grade * (station[:, None] + ahead[None, :])
    return InputSeries.build(inputs.time, steering_wheel_angle=inputs.steering_wheel_angle,
                             target_speed=inputs.target_speed, road_height=road)


@pytest.mark.parametrize("model", ["14dof", "4dof"])
@pytest.mark.parametrize("scenario", ["slc", "roll_bump"])
def test_a_run_5_m_below_the_origin_is_the_flat_run(model: str, scenario: str) -> None:
    flat = make_scenario(scenario, PARAMS)
    low = _on_a_hill(flat, PARAMS, offset=-5.0, grade=0.0)
    ref = simulate(PARAMS, flat, model=model)
    run = simulate(PARAMS, low, model=model)
    assert np.max(np.abs(run.roll_angle - ref.roll_angle)) < 1e-9


@pytest.mark.parametrize(("model", "scenario", "tolerance"), [
    ("14dof", "slc", 0.015), ("14dof", "roll_bump", 0.01),
    ("4dof", "slc", 0.01), ("4dof", "roll_bump", 0.01)])
def test_a_run_on_a_hill_rolls_as_on_the_flat(model: str, scenario: str,
                                              tolerance: float) -> None:
    """On a 2 % grade the 14-DOF body pitches nose up with the road and gravity moves load
    to the rear axle (m g grade h / L, ~25 N a wheel here), which shifts the SLC's roll by
    1.2 % of its peak (measured); everything else about the hill must not matter."""
    flat = make_scenario(scenario, PARAMS)
    hill = _on_a_hill(flat, PARAMS, offset=-5.0, grade=0.02)
    ref = simulate(PARAMS, flat, model=model)
    run = simulate(PARAMS, hill, model=model)
    peak = float(np.max(np.abs(ref.roll_angle)))
    assert float(np.max(np.abs(run.roll_angle - ref.roll_angle))) <= tolerance * peak


def test_the_start_rests_on_the_road() -> None:
    road = np.array([-5.0, -5.0, -5.05, -5.05])  # 5 m down, rear lower: nose up
    x = initial_state(PARAMS, "14dof", 20.0, road)
    flat = initial_state(PARAMS, "14dof", 20.0)
    assert not np.any(flat[6:20])
    changed = simulate(PARAMS, InputSeries.build(np.array([0.0, 1.0]), target_speed=20.0,
                                                 road_height=np.tile(road, (2, 1))))
    # at rest on the road: no heave or roll motion from the start
    assert float(np.max(np.abs(changed.roll_angle))) < 1e-9
    assert float(np.max(np.abs(np.diff(changed.channel("heave"))))) < 1e-3
    assert x[8] == pytest.approx(0.0, abs=1e-12)  # roll
    assert x[10] < 0.0  # pitch > 0 is nose down; this road pitches the nose up
