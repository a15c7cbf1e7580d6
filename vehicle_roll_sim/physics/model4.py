"""The 4-DOF simplified model (paper Section 2, eqs 1-15, with the PAPER-NOTES decisions).

A half car seen from the front (body bounce z_s, roll phi, left and right wheel hop) joined
to a linear single-track model with roll (lateral speed, yaw rate). The model shares the
14-DOF model's state and channel layout so that both run through one integrator: the
"front left" and "front right" unsprung slots hold the lumped left and right wheels, the
rear slots and the wheel spins stay zero.

Decisions (PAPER-NOTES):

* eq 1: one sum; eqs 2-3: the actuator forces are forces in N, divided by the unsprung
  mass; eq 4: ``e F_f`` is the actuator's roll moment, divided by I_s. The active roll
  moment ``M = roll_moment_front + roll_moment_rear`` acts on the body and reacts on the
  wheels as ``F_L = -M / (b_L + b_R)``, ``F_R = +M / (b_L + b_R)``.
* eqs 5/13: ``V_x * yaw rate`` (not ``dV_x/dt * yaw rate``).
* eq 7/15: no gravity term by default; ``roll_gravity_4dof = 1`` adds ``m_s g h phi``.
* The roll equation is the sum of the half-car terms (eq 4) and the single-track terms
  (eq 15); the rolling mass in eq 15 is the sprung mass, h its CG height above the roll
  axis.

Lumping (so that the two models describe the same vehicle): each side's spring and damper
is the sum of its front and rear corner values, its unsprung mass the sum of both corners,
its tyre stiffness twice the tyre's and its road input the mean of the front and rear road
heights on that side (exact for equal tyres). ``b_L = b_R`` is half the mean track. The
axle cornering stiffnesses C_f, C_r are those of the Magic Formula tyres at static load
(two tyres each). V_x is the target speed input (floored at 1 m/s in the slip angles).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from vehicle_roll_sim.physics.layout import (
    CH_LATERAL_FORCE,
    CH_LONGITUDINAL_FORCE,
    CH_NORMAL_FORCE,
    CH_SLIP_ANGLE,
    CH_SLIP_RATIO,
    CH_SUSPENSION_DEFLECTION,
    CH_UNSPRUNG_POSITION,
    CH_UNSPRUNG_VELOCITY,
    CH_WHEEL_SPEED,
    HEAVE,
    HEAVE_RATE,
    IN_ROAD_HEIGHT,
    IN_ROAD_WHEEL_ANGLE_FL,
    IN_ROAD_WHEEL_ANGLE_FR,
    IN_ROLL_MOMENT_FRONT,
    IN_ROLL_MOMENT_REAR,
    IN_STEERING_WHEEL_ANGLE,
    IN_TARGET_SPEED,
    LATERAL_SPEED,
    LONGITUDINAL_SPEED,
    N_STATES,
    ROLL_ANGLE,
    ROLL_RATE,
    UNSPRUNG_POSITION,
    UNSPRUNG_VELOCITY,
    V_LOW,
    YAW_RATE,
)
from vehicle_roll_sim.physics.model14 import static_tyre_loads, write_body_channels
from vehicle_roll_sim.physics.params import GRAVITY, VehicleParameters
from vehicle_roll_sim.physics.tyre import cornering_stiffness, tyre_coefficients
from vehicle_roll_sim.physics.tyre_table import cornering_stiffness_from_tables

# --- compiled coefficient block ------------------------------------------------------------
K4_SPRUNG_MASS = 0
K4_TOTAL_MASS = 1
K4_ROLL_INERTIA = 2
K4_YAW_INERTIA = 3
K4_A = 4
K4_B = 5
K4_HALF_TRACK = 6
K4_SPRING_LEFT = 7
K4_SPRING_RIGHT = 8
K4_DAMPER_LEFT = 9
K4_DAMPER_RIGHT = 10
K4_UNSPRUNG_LEFT = 11
K4_UNSPRUNG_RIGHT = 12
K4_TYRE_STIFFNESS_SIDE = 13
K4_CORNERING_FRONT = 14
K4_CORNERING_REAR = 15
K4_ROLL_ARM = 16
K4_ROLL_STIFFNESS = 17
K4_ROLL_DAMPING = 18
K4_STEERING_RATIO = 19
K4_GRAVITY_TERM = 20
K4_STATIC_LOAD_FRONT = 21
K4_STATIC_LOAD_REAR = 22
K4_TYRE_STIFFNESS = 23
K4_WHEEL_RADIUS = 24
N_COEFFICIENTS_4DOF = 25


def axle_cornering_stiffness(params: VehicleParameters) -> tuple[float, float]:
    """C_f, C_r: cornering stiffness of each axle (two tyres) at static load, N/rad."""
    loads = static_tyre_loads(params)
    if params.tyre_tables is not None:
        c = [cornering_stiffness_from_tables(params.tyre_tables, i, float(loads[i]))
             for i in range(4)]
        return c[0] + c[1], c[2] + c[3]
    tc = np.array(tyre_coefficients(params))
    return (2.0 * cornering_stiffness(tc, 0, float(loads[0])),
            2.0 * cornering_stiffness(tc, 0, float(loads[2])))


def coefficients(params: VehicleParameters) -> np.ndarray:
    """The compiled 4-DOF coefficient block for one parameter set."""
    p = params
    kc = np.zeros(N_COEFFICIENTS_4DOF)
    a, b = p.cg_to_front_axle, p.cg_to_rear_axle
    kc[K4_SPRUNG_MASS] = p.sprung_mass
    kc[K4_TOTAL_MASS] = p.total_mass
    kc[K4_ROLL_INERTIA] = p.roll_inertia
    # the same total yaw inertia as the 14-DOF model
    corner = np.array([a * a + p.track_front**2 / 4] * 2 + [b * b + p.track_rear**2 / 4] * 2)
    unsprung = np.array([p.unsprung_mass_front] * 2 + [p.unsprung_mass_rear] * 2)
    kc[K4_YAW_INERTIA] = p.yaw_inertia + float(np.sum(unsprung * corner))
    kc[K4_A] = a
    kc[K4_B] = b
    kc[K4_HALF_TRACK] = (p.track_front + p.track_rear) / 4.0
    kc[K4_SPRING_LEFT] = p.spring_stiffness_fl + p.spring_stiffness_rl
    kc[K4_SPRING_RIGHT] = p.spring_stiffness_fr + p.spring_stiffness_rr
    kc[K4_DAMPER_LEFT] = p.damping_fl + p.damping_rl
    kc[K4_DAMPER_RIGHT] = p.damping_fr + p.damping_rr
    kc[K4_UNSPRUNG_LEFT] = p.unsprung_mass_front + p.unsprung_mass_rear
    kc[K4_UNSPRUNG_RIGHT] = p.unsprung_mass_front + p.unsprung_mass_rear
    kc[K4_TYRE_STIFFNESS_SIDE] = 2.0 * p.tyre_vertical_stiffness
    c_f, c_r = axle_cornering_stiffness(p)
    kc[K4_CORNERING_FRONT] = c_f
    kc[K4_CORNERING_REAR] = c_r
    kc[K4_ROLL_ARM] = p.roll_arm
    kc[K4_ROLL_STIFFNESS] = p.roll_stiffness
    kc[K4_ROLL_DAMPING] = p.roll_damping
    kc[K4_STEERING_RATIO] = p.steering_ratio
    kc[K4_GRAVITY_TERM] = p.roll_gravity_4dof
    loads = static_tyre_loads(p)
    kc[K4_STATIC_LOAD_FRONT] = loads[0]
    kc[K4_STATIC_LOAD_REAR] = loads[2]
    kc[K4_TYRE_STIFFNESS] = p.tyre_vertical_stiffness
    kc[K4_WHEEL_RADIUS] = p.wheel_radius
    return kc


def initial_state(params: VehicleParameters, initial_speed: float,
                  road_height: np.ndarray | None = None,
                  road_rate: np.ndarray | None = None) -> np.ndarray:
    """The start at ``initial_speed`` on the road under the wheels (FL, FR, RL, RR, m), as
    the 14-DOF model's (:func:`vehicle_roll_sim.physics.model14.initial_state`): the body
    level in roll at the mean road height, both lumped sides' springs at their design length,
    the tyres taking up each side's road."""
    del params  # the start does not depend on the vehicle
    x = np.zeros(N_STATES)
    x[LONGITUDINAL_SPEED] = initial_speed
    for road, heave, wheels in ((road_height, HEAVE, UNSPRUNG_POSITION),
                                (road_rate, HEAVE_RATE, UNSPRUNG_VELOCITY)):
        if road is not None and np.any(road != 0.0):
            x[heave] = float(np.mean(road))
            x[wheels] = x[heave]
            x[wheels + 1] = x[heave]
    return x


@nb.njit(cache=True, inline="always")
def evaluate(kc: np.ndarray, x: np.ndarray, u_in: np.ndarray, acc: np.ndarray,
             wheel_torque: np.ndarray, wheel_fx: np.ndarray, wheel_slope: np.ndarray,
             ch: np.ndarray) -> int:
    """Accelerations of the 4-DOF model (same contract as the 14-DOF ``evaluate``)."""
    m_s = kc[K4_SPRUNG_MASS]
    m = kc[K4_TOTAL_MASS]
    a = kc[K4_A]
    b = kc[K4_B]
    half_track = kc[K4_HALF_TRACK]
    u = x[LONGITUDINAL_SPEED]
    v = x[LATERAL_SPEED]
    r = x[YAW_RATE]
    z_s = x[HEAVE]
    zd_s = x[HEAVE_RATE]
    phi = x[ROLL_ANGLE]
    phid = x[ROLL_RATE]
    z_ul = x[UNSPRUNG_POSITION]
    z_ur = x[UNSPRUNG_POSITION + 1]
    zd_ul = x[UNSPRUNG_VELOCITY]
    zd_ur = x[UNSPRUNG_VELOCITY + 1]

    swa = u_in[IN_STEERING_WHEEL_ANGLE]
    delta_fl = u_in[IN_ROAD_WHEEL_ANGLE_FL]
    delta_fr = u_in[IN_ROAD_WHEEL_ANGLE_FR]
    if delta_fl != delta_fl:
        delta_fl = swa / kc[K4_STEERING_RATIO]
    if delta_fr != delta_fr:
        delta_fr = swa / kc[K4_STEERING_RATIO]
    delta = 0.5 * (delta_fl + delta_fr)

    # single-track model (eqs 8-14)
    u_div = max(abs(u), V_LOW)
    alpha_f = delta - (v + a * r) / u_div
    alpha_r = -(v - b * r) / u_div
    fy_f = kc[K4_CORNERING_FRONT] * alpha_f
    fy_r = kc[K4_CORNERING_REAR] * alpha_r
    a_y = (fy_f + fy_r) / m
    acc[LATERAL_SPEED] = a_y - u * r
    acc[YAW_RATE] = (a * fy_f - b * fy_r) / kc[K4_YAW_INERTIA]
    acc[LONGITUDINAL_SPEED] = 0.0  # V_x is an input (the target speed)

    # half car (eqs 1-4)
    zr_l = 0.5 * (u_in[IN_ROAD_HEIGHT] + u_in[IN_ROAD_HEIGHT + 2])
    zr_r = 0.5 * (u_in[IN_ROAD_HEIGHT + 1] + u_in[IN_ROAD_HEIGHT + 3])
    defl_l = z_ul - (z_s + half_track * phi)
    defl_r = z_ur - (z_s - half_track * phi)
    defl_rate_l = zd_ul - (zd_s + half_track * phid)
    defl_rate_r = zd_ur - (zd_s - half_track * phid)
    f_l = kc[K4_SPRING_LEFT] * defl_l + kc[K4_DAMPER_LEFT] * defl_rate_l
    f_r = kc[K4_SPRING_RIGHT] * defl_r + kc[K4_DAMPER_RIGHT] * defl_rate_r
    moment = u_in[IN_ROLL_MOMENT_FRONT] + u_in[IN_ROLL_MOMENT_REAR]
    actuator = moment / (2.0 * half_track)
    kt = kc[K4_TYRE_STIFFNESS_SIDE]
    acc[HEAVE_RATE] = (f_l + f_r) / m_s
    acc[UNSPRUNG_VELOCITY] = (kt * (zr_l - z_ul) - f_l - actuator) / kc[K4_UNSPRUNG_LEFT]
    acc[UNSPRUNG_VELOCITY + 1] = (kt * (zr_r - z_ur) - f_r + actuator) / kc[K4_UNSPRUNG_RIGHT]
    acc[UNSPRUNG_VELOCITY + 2] = 0.0
    acc[UNSPRUNG_VELOCITY + 3] = 0.0
    h = kc[K4_ROLL_ARM]
    roll_acc = (half_track * (f_l - f_r) + moment + m_s * h * a_y
                - kc[K4_ROLL_DAMPING] * phid - kc[K4_ROLL_STIFFNESS] * phi
                + kc[K4_GRAVITY_TERM] * m_s * GRAVITY * h * phi) / kc[K4_ROLL_INERTIA]
    acc[ROLL_RATE] = roll_acc
    acc[HEAVE] = 0.0
    for i in range(4):
        wheel_torque[i] = 0.0
        wheel_fx[i] = 0.0
        wheel_slope[i] = 0.0

    kt_tyre = kc[K4_TYRE_STIFFNESS]
    for i in range(4):
        left = i == 0 or i == 2
        zu = z_ul if left else z_ur
        ch[CH_UNSPRUNG_POSITION + i] = zu
        ch[CH_UNSPRUNG_VELOCITY + i] = zd_ul if left else zd_ur
        ch[CH_SUSPENSION_DEFLECTION + i] = defl_l if left else defl_r
        static = kc[K4_STATIC_LOAD_FRONT] if i < 2 else kc[K4_STATIC_LOAD_REAR]
        ch[CH_NORMAL_FORCE + i] = static + kt_tyre * (u_in[IN_ROAD_HEIGHT + i] - zu)
        ch[CH_LONGITUDINAL_FORCE + i] = 0.0
        ch[CH_LATERAL_FORCE + i] = 0.5 * (fy_f if i < 2 else fy_r)
        ch[CH_SLIP_ANGLE + i] = alpha_f if i < 2 else alpha_r
        ch[CH_SLIP_RATIO + i] = 0.0
        ch[CH_WHEEL_SPEED + i] = u / kc[K4_WHEEL_RADIUS]

    write_body_channels(ch, x, roll_acc, a_y, 0.0)
    return 4


__all__ = ["IN_TARGET_SPEED", "coefficients", "evaluate", "initial_state"]
