"""Magic Formula tyre: pure slip, load dependence, combined slip."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.physics.tyre import cornering_stiffness, tyre_coefficients, tyre_forces

P = VehicleParameters()
TC = np.array(tyre_coefficients(P))
FZ0 = P.tyre_nominal_load


def test_cornering_stiffness_at_nominal_load_is_the_parameter() -> None:
    assert cornering_stiffness(TC, 0, FZ0) == pytest.approx(P.tyre_cornering_stiffness)
    _, fy, _ = tyre_forces(TC, 0, FZ0, 0.0, 1e-4)
    assert fy / 1e-4 == pytest.approx(P.tyre_cornering_stiffness, rel=1e-6)


def test_cornering_stiffness_peaks_at_the_peak_load() -> None:
    loads = np.linspace(0.2, 5.0, 500) * FZ0
    stiffness = [cornering_stiffness(TC, 0, fz) for fz in loads]
    assert loads[int(np.argmax(stiffness))] / FZ0 == pytest.approx(
        P.tyre_cornering_stiffness_peak_load, abs=0.02)


def test_peak_lateral_force_is_friction_times_load() -> None:
    alphas = np.radians(np.linspace(0.0, 30.0, 3001))
    for fz in (0.5 * FZ0, FZ0, 2.0 * FZ0):
        peak = max(tyre_forces(TC, 0, fz, 0.0, a)[1] for a in alphas)
        mu = P.tyre_friction * (1 + P.tyre_friction_load_sensitivity * (fz - FZ0) / FZ0)
        assert peak == pytest.approx(mu * fz, rel=1e-3)


def test_longitudinal_slip_stiffness_and_peak() -> None:
    fx, _, slope = tyre_forces(TC, 0, FZ0, 1e-5, 0.0)
    assert fx / 1e-5 == pytest.approx(P.tyre_slip_stiffness * FZ0, rel=1e-6)
    assert slope == pytest.approx(fx / 1e-5)
    peak = max(tyre_forces(TC, 0, FZ0, k, 0.0)[0] for k in np.linspace(0, 0.5, 2001))
    assert peak == pytest.approx(P.tyre_friction * FZ0, rel=1e-3)


def test_forces_are_odd_in_slip() -> None:
    for kappa, alpha in ((0.05, 0.02), (-0.1, 0.07), (0.3, -0.2)):
        fx, fy, _ = tyre_forces(TC, 0, FZ0, kappa, alpha)
        fx_m, fy_m, _ = tyre_forces(TC, 0, FZ0, -kappa, -alpha)
        assert (fx_m, fy_m) == pytest.approx((-fx, -fy), rel=1e-12)


def test_combined_slip_stays_inside_the_friction_circle() -> None:
    rng = np.random.default_rng(1)
    for _ in range(2000):
        fz = rng.uniform(0.1, 3.0) * FZ0
        kappa = rng.uniform(-1.0, 1.0)
        alpha = rng.uniform(-0.8, 0.8)
        fx, fy, _ = tyre_forces(TC, 0, fz, kappa, alpha)
        mu = max(P.tyre_friction * (1 + P.tyre_friction_load_sensitivity * (fz - FZ0) / FZ0),
                 0.05 * P.tyre_friction)
        assert math.hypot(fx, fy) <= mu * fz * (1 + 1e-9)


def test_combined_slip_reduces_lateral_force() -> None:
    _, pure, _ = tyre_forces(TC, 0, FZ0, 0.0, math.radians(3.0))
    _, braking, _ = tyre_forces(TC, 0, FZ0, -0.1, math.radians(3.0))
    assert 0.0 < braking < pure


def test_airborne_tyre_carries_nothing() -> None:
    assert tyre_forces(TC, 0, 0.0, 0.1, 0.1) == (0.0, 0.0, 0.0)
    assert tyre_forces(TC, 0, -10.0, 0.1, 0.1) == (0.0, 0.0, 0.0)
