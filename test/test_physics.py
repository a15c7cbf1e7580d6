"""Physics checks of the 14-DOF and 4-DOF models against analytic results."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle_roll_sim.physics.engine import DEFAULT_DT, simulate
from vehicle_roll_sim.physics.model4 import axle_cornering_stiffness
from vehicle_roll_sim.physics.params import GRAVITY, VehicleParameters
from vehicle_roll_sim.physics.scenarios import (
    ISO_3888_1_LANES,
    make_scenario,
    understeer_gradient,
)
from vehicle_roll_sim.series import InputSeries

PARAMS = VehicleParameters()


def _steady_turn(params: VehicleParameters, *, speed: float, swa: float, model: str = "14dof"
                 ) -> tuple[float, float, float]:
    """(yaw rate, lateral acceleration, roll angle) after settling in a constant turn."""
    t = np.linspace(0.0, 8.0, 801)
    ramp = np.clip(t / 2.0, 0.0, 1.0) * swa
    result = simulate(params, InputSeries.build(t, steering_wheel_angle=ramp,
                                                target_speed=speed), model=model)
    tail = slice(-50, None)
    return (float(np.mean(result.channel("yaw_rate")[tail])),
            float(np.mean(result.channel("lateral_acceleration")[tail])),
            float(np.mean(result.roll_angle[tail])))


@pytest.mark.parametrize("speed_kmh", [40.0, 80.0])
def test_yaw_rate_gain_matches_linear_bicycle(speed_kmh: float) -> None:
    speed = speed_kmh / 3.6
    swa = math.radians(10.0)
    yaw_rate, lateral_acc, _ = _steady_turn(PARAMS, speed=speed, swa=swa)
    delta = swa / PARAMS.steering_ratio
    k_us = understeer_gradient(PARAMS)
    expected_yaw = speed * delta / (PARAMS.wheelbase + k_us * speed**2)
    assert lateral_acc < 0.2 * GRAVITY  # linear range
    assert yaw_rate == pytest.approx(expected_yaw, rel=0.05)
    assert lateral_acc == pytest.approx(speed * expected_yaw, rel=0.05)


def analytic_roll_gradient(p: VehicleParameters) -> float:
    """Steady roll angle per lateral acceleration (rad per m/s^2) of the 14-DOF model.

    Per axle the springs and the bar (body to axle) act in series with the tyres (axle to
    ground); the roll-centre (link) forces roll the axle on its tyres too:
    phi = a_y [m_s h + sum_i K_i F_i h_rc,i / K_t,i] / (sum_i K_i - m_s g h),
    with F_i the axle's share of m a_y and K_i the series roll stiffness of axle i.
    """
    share = p.roll_stiffness_front_share
    axles = (
        (p.spring_stiffness_fl, p.track_front, p.roll_stiffness * share,
         p.roll_centre_height_front, p.cg_to_rear_axle / p.wheelbase),
        (p.spring_stiffness_rl, p.track_rear, p.roll_stiffness * (1 - share),
         p.roll_centre_height_rear, p.cg_to_front_axle / p.wheelbase),
    )
    h = p.roll_arm
    numerator = p.sprung_mass * h
    denominator = -p.sprung_mass * GRAVITY * h
    for spring, track, bar, h_rc, weight in axles:
        k_suspension = spring * track**2 / 2 + bar
        k_tyre = p.tyre_vertical_stiffness * track**2 / 2
        k_axle = k_suspension * k_tyre / (k_suspension + k_tyre)
        numerator += k_axle * p.total_mass * weight * h_rc / k_tyre
        denominator += k_axle
    return numerator / denominator


def test_roll_gradient_matches_roll_stiffness() -> None:
    _, lateral_acc, roll = _steady_turn(PARAMS, speed=60 / 3.6, swa=math.radians(20.0))
    gradient = roll / lateral_acc
    assert gradient == pytest.approx(analytic_roll_gradient(PARAMS), rel=0.05)
    # the roll gradient in deg/g is the usual way to quote it; a sedan's lies in 1-8
    assert 1.0 < math.degrees(gradient) * GRAVITY < 8.0


def _dominant_period(signal: np.ndarray, dt: float) -> float:
    signal = signal - np.mean(signal)
    crossings = np.nonzero(np.diff(np.signbit(signal)))[0]
    assert crossings.size >= 6, "no oscillation to measure"
    return float(2.0 * np.mean(np.diff(crossings)) * dt)


def test_bounce_and_wheel_hop_frequencies() -> None:
    """A symmetric, lightly damped vehicle on a road step: the body bounces and the wheels
    hop at the two natural frequencies of the quarter car (m_s/4, m_u, k, k_t)."""
    p = PARAMS.replace(cg_to_front_axle=PARAMS.wheelbase / 2, unsprung_mass_rear=40.0,
                       damping_fl=10.0, damping_fr=10.0, damping_rl=10.0, damping_rr=10.0,
                       roll_damping=0.0)
    dt_out = 1e-4
    t = np.arange(0.0, 4.0, dt_out)
    step = np.where(t > 0.05, 0.01, 0.0)
    heights = np.column_stack([step] * 4)
    result = simulate(p, InputSeries.build(t, road_height=heights, target_speed=0.0),
                      dt=1e-4)
    m_s, m_u = p.sprung_mass / 4, p.unsprung_mass_front
    k, k_t = p.spring_stiffness_fl, p.tyre_vertical_stiffness
    stiffness = np.array([[k, -k], [-k, k + k_t]])
    mass = np.diag([m_s, m_u])
    omega2 = np.sort(np.linalg.eigvals(np.linalg.solve(mass, stiffness)).real)
    f_bounce, f_hop = np.sqrt(omega2) / (2 * np.pi)
    after = t > 0.1
    heave = result.channel("heave")[after]
    hop = (result.wheel("unsprung_position")[:, 0] - result.channel("heave"))[after]
    assert 1.0 / _dominant_period(heave, dt_out) == pytest.approx(f_bounce, rel=0.02)
    assert 1.0 / _dominant_period(hop - np.convolve(hop, np.ones(200) / 200, "same"),
                                  dt_out) == pytest.approx(f_hop, rel=0.03)
    assert 0.8 < f_bounce < 2.5 and 8.0 < f_hop < 20.0  # a passenger car's ranges


@pytest.mark.parametrize("model", ["14dof", "4dof"])
@pytest.mark.parametrize("scenario", ["dlc", "roll_bump", "combined_bump"])
def test_mirrored_input_gives_mirrored_response(model: str, scenario: str) -> None:
    inputs = make_scenario(scenario, PARAMS)
    result = simulate(PARAMS, inputs, model=model)
    mirrored = simulate(PARAMS, inputs.mirrored(), model=model)
    peak = np.max(np.abs(result.roll_angle))
    assert peak > 1e-3
    np.testing.assert_allclose(mirrored.roll_angle, -result.roll_angle, atol=1e-9 * peak + 1e-15)
    np.testing.assert_allclose(mirrored.channel("heave"), result.channel("heave"), atol=1e-12)
    np.testing.assert_allclose(mirrored.channel("yaw_rate"), -result.channel("yaw_rate"),
                               atol=1e-12)


@pytest.mark.parametrize("model", ["14dof", "4dof"])
def test_straight_run_on_flat_road_stays_at_rest(model: str) -> None:
    t = np.linspace(0.0, 10.0, 1001)
    result = simulate(PARAMS, InputSeries.build(t, target_speed=25.0), model=model)
    assert np.max(np.abs(result.roll_angle)) < 1e-12
    assert np.max(np.abs(result.channel("yaw_rate"))) < 1e-12
    assert np.max(np.abs(result.channel("lateral_speed"))) < 1e-12
    assert np.max(np.abs(result.channel("heave"))) < 1e-4  # drag and drive squat only
    assert result.channel("longitudinal_speed")[-1] == pytest.approx(25.0, abs=0.05)


@pytest.mark.parametrize("model", ["14dof", "4dof"])
def test_left_bump_rolls_left_side_up_first(model: str) -> None:
    result = simulate(PARAMS, make_scenario("roll_bump", PARAMS), model=model)
    roll = result.roll_angle
    first = np.nonzero(np.abs(roll) > 0.05 * np.max(np.abs(roll)))[0][0]
    assert roll[first] > 0.0


@pytest.mark.parametrize("model", ["14dof", "4dof"])
def test_left_turn_gives_positive_lateral_acceleration_and_roll(model: str) -> None:
    _, lateral_acc, roll = _steady_turn(PARAMS, speed=20.0, swa=math.radians(30.0), model=model)
    assert lateral_acc > 1.0
    assert roll > 0.0


@pytest.mark.parametrize("model", ["14dof", "4dof"])
@pytest.mark.parametrize("scenario", ["dlc", "roll_bump"])
def test_default_step_is_converged(model: str, scenario: str) -> None:
    inputs = make_scenario(scenario, PARAMS)
    coarse = simulate(PARAMS, inputs, model=model, dt=DEFAULT_DT[model])
    fine = simulate(PARAMS, inputs, model=model, dt=DEFAULT_DT[model] / 10)
    error = np.sqrt(np.mean((coarse.roll_angle - fine.roll_angle) ** 2))
    assert error / np.max(np.abs(fine.roll_angle)) < 0.01


def test_dlc_steering_passes_the_iso_3888_1_course() -> None:
    """The open-loop steering of ``dlc`` keeps the 14-DOF vehicle (1.75 m wide) inside the
    gates of ISO 3888-1 at 70 km/h."""
    result = simulate(PARAMS, make_scenario("dlc", PARAMS))
    station = result.channel("x_position") - 10.0  # 10 m lead-in before the course
    lateral = result.channel("y_position")
    width = 1.75
    for start, end, centre, factor in ISO_3888_1_LANES:
        inside = (station >= start) & (station <= end)
        assert inside.any()
        half_free = (factor * width + 0.25) / 2 - width / 2
        assert np.max(np.abs(lateral[inside] - centre)) < half_free


def test_four_and_fourteen_dof_agree_in_trend() -> None:
    """Paper Section 5: the 4-DOF model follows the 14-DOF model in the bump test and the
    single lane change (same parameters)."""
    for scenario, min_correlation in (("slc", 0.95), ("roll_bump", 0.8)):
        inputs = make_scenario(scenario, PARAMS)
        full = simulate(PARAMS, inputs, model="14dof")
        simple = simulate(PARAMS, inputs, model="4dof")
        correlation = np.corrcoef(full.roll_angle, simple.roll_angle)[0, 1]
        assert correlation > min_correlation, (scenario, correlation)


def test_cornering_stiffness_at_static_load_is_the_tyre_value() -> None:
    c_f, c_r = axle_cornering_stiffness(PARAMS)
    # the static front load is near the nominal load: close to 2 x the nominal stiffness
    assert 1.6 * PARAMS.tyre_cornering_stiffness < c_f < 2.2 * PARAMS.tyre_cornering_stiffness
    assert c_r < c_f  # less load on the rear tyres
