"""Magic Formula tyre with load dependence and combined slip (compiled with numba).

Pure slip follows Pacejka's Magic Formula ``F = D sin(C atan(B x - E (B x - atan(B x))))``.

* Peak force ``D = mu(Fz) Fz`` with ``mu = tyre_friction (1 + tyre_friction_load_sensitivity
  dfz)``, ``dfz = (Fz - Fz0) / Fz0``.
* Lateral: the cornering stiffness ``K_y = B C D`` follows Pacejka's load law
  ``K_y(Fz) ~ sin(2 atan(Fz / (p Fz0)))``, scaled so that ``K_y(Fz0)`` equals
  ``tyre_cornering_stiffness``; it peaks at ``Fz = p Fz0``. (The identity
  ``sin(2 atan q) = 2 q / (1 + q^2)`` saves two transcendental calls.)
* Longitudinal: the slip stiffness ``K_x = tyre_slip_stiffness Fz``.
* Combined slip: the similarity method. The slips are normalised by their pure-slip peak
  positions (``x_peak = tan(pi / (2 C)) / B``, exact for E = 0), the resultant normalised
  slip ``s`` is fed to both pure-slip curves, and each force takes its share ``s_i / s``.
  Pure slip is reproduced exactly and the resultant force never exceeds ``D``.

Sign conventions: slip angle > 0 gives lateral force > 0 (to the left of the wheel);
slip ratio > 0 (driving) gives longitudinal force > 0. A tyre with ``Fz <= 0`` is airborne
and carries no force.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from vehicle_roll_sim.physics.params import VehicleParameters

# Layout of the compiled tyre coefficient block (see :func:`tyre_coefficients`).
TYRE_FRICTION = 0
TYRE_FRICTION_LOAD_SENSITIVITY = 1
TYRE_NOMINAL_LOAD = 2
TYRE_CORNERING_STIFFNESS = 3
TYRE_PEAK_LOAD_RATIO = 4
TYRE_LOAD_LAW_NORM = 5
TYRE_LATERAL_SHAPE = 6
TYRE_LATERAL_CURVATURE = 7
TYRE_LATERAL_PEAK = 8
TYRE_SLIP_STIFFNESS = 9
TYRE_LONGITUDINAL_SHAPE = 10
TYRE_LONGITUDINAL_CURVATURE = 11
TYRE_LONGITUDINAL_PEAK = 12
N_TYRE_COEFFICIENTS = 13


def tyre_coefficients(params: VehicleParameters) -> list[float]:
    """The tyre block, in the layout above, with the constant parts precomputed."""
    q0 = 1.0 / params.tyre_cornering_stiffness_peak_load
    return [
        params.tyre_friction,
        params.tyre_friction_load_sensitivity,
        params.tyre_nominal_load,
        params.tyre_cornering_stiffness,
        params.tyre_cornering_stiffness_peak_load,
        2.0 * q0 / (1.0 + q0 * q0),
        params.tyre_lateral_shape,
        params.tyre_lateral_curvature,
        math.tan(math.pi / (2.0 * params.tyre_lateral_shape)),
        params.tyre_slip_stiffness,
        params.tyre_longitudinal_shape,
        params.tyre_longitudinal_curvature,
        math.tan(math.pi / (2.0 * params.tyre_longitudinal_shape)),
    ]


@nb.njit(cache=True, inline="always")
def magic_formula(b: float, c: float, d: float, e: float, slip: float) -> float:
    """Pacejka's pure-slip curve."""
    bx = b * slip
    if e == 0.0:  # saves one arctangent for the common E = 0
        return d * math.sin(c * math.atan(bx))
    return d * math.sin(c * math.atan(bx - e * (bx - math.atan(bx))))


@nb.njit(cache=True, inline="always")
def cornering_stiffness(tc: np.ndarray, offset: int, fz: float) -> float:
    """K_y(Fz) in N/rad (0 for an airborne tyre)."""
    if fz <= 0.0:
        return 0.0
    q = fz / (tc[offset + TYRE_PEAK_LOAD_RATIO] * tc[offset + TYRE_NOMINAL_LOAD])
    return (tc[offset + TYRE_CORNERING_STIFFNESS] * (2.0 * q / (1.0 + q * q))
            / tc[offset + TYRE_LOAD_LAW_NORM])


@nb.njit(cache=True, inline="always")
def tyre_forces(tc: np.ndarray, offset: int, fz: float, slip_ratio: float,
                slip_angle: float) -> tuple[float, float, float]:
    """(Fx, Fy, dFx/dslip_ratio) in the tyre frame for one tyre.

    ``tc[offset:offset + N_TYRE_COEFFICIENTS]`` is the tyre block. The third value is the
    secant slope Fx / slip_ratio (the pure-slip stiffness near zero slip), which the wheel
    spin integration uses to stay stable at any step size.
    """
    if fz <= 0.0:
        return 0.0, 0.0, 0.0
    fz0 = tc[offset + TYRE_NOMINAL_LOAD]
    dfz = (fz - fz0) / fz0
    mu = tc[offset + TYRE_FRICTION] * (1.0 + tc[offset + TYRE_FRICTION_LOAD_SENSITIVITY] * dfz)
    mu_floor = 0.05 * tc[offset + TYRE_FRICTION]
    if mu < mu_floor:
        mu = mu_floor
    d = mu * fz
    c_y = tc[offset + TYRE_LATERAL_SHAPE]
    c_x = tc[offset + TYRE_LONGITUDINAL_SHAPE]
    k_y = cornering_stiffness(tc, offset, fz)
    k_x = tc[offset + TYRE_SLIP_STIFFNESS] * fz
    b_y = k_y / (c_y * d)
    b_x = k_x / (c_x * d)
    alpha_peak = tc[offset + TYRE_LATERAL_PEAK] / b_y
    kappa_peak = tc[offset + TYRE_LONGITUDINAL_PEAK] / b_x
    s_x = slip_ratio / kappa_peak
    s_y = slip_angle / alpha_peak
    s = math.sqrt(s_x * s_x + s_y * s_y)
    if s < 1e-9:
        return k_x * slip_ratio, k_y * slip_angle, k_x
    fx = magic_formula(b_x, c_x, d, tc[offset + TYRE_LONGITUDINAL_CURVATURE], s * kappa_peak)
    fy = magic_formula(b_y, c_y, d, tc[offset + TYRE_LATERAL_CURVATURE], s * alpha_peak)
    fx *= s_x / s
    fy *= s_y / s
    if abs(slip_ratio) > 1e-9:
        slope = fx / slip_ratio
    else:
        slope = k_x
    return fx, fy, slope
