"""Translations between ROS messages and the core's arrays (no node state here).

* input messages -> the engine's input row (layout ``layout.IN_*``), with the checks that
  decide whether an input message is usable (:func:`driver_input_problem`, ...);
* the engine's output channels (layout ``layout.CH_*``) -> ``RollState``,
  ``WheelStates`` and ``sensor_msgs/Imu`` (:class:`OutputMessages`);
* ``RunScenario`` requests -> :class:`~vehicle_roll_sim.series.InputSeries`;
* stamps: ``builtin_interfaces/Time`` <-> integer nanoseconds.
"""

from __future__ import annotations

import array
import math
import struct
from typing import Any

import numpy as np
from builtin_interfaces.msg import Time
from sensor_msgs.msg import Imu
from std_msgs.msg import Header

from vehicle_roll_sim.physics.layout import (
    CH_HEADING,
    CH_LATERAL_ACCELERATION,
    CH_PITCH_ANGLE,
    CH_ROLL_ANGLE,
    CH_ROLL_RATE,
    CH_YAW_RATE,
    IN_DRIVE_TORQUE,
    IN_ROAD_HEIGHT,
    IN_ROAD_WHEEL_ANGLE_FL,
    IN_ROAD_WHEEL_ANGLE_FR,
    IN_ROLL_MOMENT_FRONT,
    IN_ROLL_MOMENT_REAR,
    IN_STEERING_WHEEL_ANGLE,
    IN_TARGET_SPEED,
    N_INPUTS,
    ROLL_STATE_CHANNELS,
    WHEEL_STATE_CHANNELS,
)
from vehicle_roll_sim.physics.params import GRAVITY
from vehicle_roll_sim.series import ROLL_FIELDS, InputSeries
from vehicle_roll_sim_msgs.msg import RollState, WheelStates

NS_PER_S = 1_000_000_000

# Plausibility limits of input messages; a message outside them is dropped (and counted).
MAX_STEERING_WHEEL_ANGLE = 4.0 * math.pi  # rad, two turns
MAX_ROAD_WHEEL_ANGLE = 0.5 * math.pi  # rad
MAX_TARGET_SPEED = 100.0  # m/s (the engine's equilibrium range is [0, 100] m/s)
MAX_DRIVE_TORQUE = 1.0e5  # N m
MAX_ROAD_HEIGHT = 1.0  # m
MAX_ROLL_MOMENT = 1.0e6  # N m

_ROLL_ITEMS = tuple(ROLL_STATE_CHANNELS.items())
_ROLL_INDEX = np.array([ROLL_STATE_CHANNELS[name] for name in ROLL_FIELDS])
_WHEEL_ITEMS = tuple(WHEEL_STATE_CHANNELS.items())


# ------------------------------------------------------------------------------ stamps
def stamp_to_ns(stamp: Any) -> int:
    return int(stamp.sec) * NS_PER_S + int(stamp.nanosec)


def ns_to_stamp(ns: int) -> Time:
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def make_header(stamp_ns: int, frame_id: str) -> Header:
    return Header(stamp=ns_to_stamp(stamp_ns), frame_id=frame_id)


# --------------------------------------------------------------------------------- CDR
# The simulator's hot path reads its inputs and writes roll_state as raw CDR (what DDS
# carries: a 4-byte encapsulation header, then the fields, each aligned to its size
# relative to the payload start). That skips building Python message objects for every
# sample. Only plain CDR (XCDR1, little or big endian: what rmw_fastrtps and
# rmw_cyclonedds send) is parsed here; anything else goes through rclpy's deserializer.
_CDR_LE = b"\x00\x01\x00\x00"


def parse_stamped_doubles(data: bytes, count: int) -> tuple[int, tuple[float, ...]] | None:
    """(stamp ns, the ``count`` float64 fields after the header) of a CDR message whose
    fields are ``std_msgs/Header header`` then ``count`` float64 values; None when the
    encoding is not plain CDR or the data is too short."""
    if len(data) < 16 or data[0] != 0 or data[1] > 1:
        return None
    order = "<" if data[1] == 1 else ">"
    sec, nanosec, length = struct.unpack_from(order + "iII", data, 4)
    offset = (8 + 4 + length + 7) & ~7  # payload offset of the first float64
    if 4 + offset + 8 * count > len(data):
        return None
    return (sec * NS_PER_S + nanosec,
            struct.unpack_from(f"{order}{count}d", data, 4 + offset))


def stamp_of_cdr(data: bytes) -> int | None:
    """Header stamp (ns) of a plain-CDR message that starts with a std_msgs/Header."""
    if len(data) < 12 or data[0] != 0 or data[1] > 1:
        return None
    sec, nanosec = struct.unpack_from("<iI" if data[1] == 1 else ">iI", data, 4)
    return sec * NS_PER_S + nanosec


class RollStateWriter:
    """Serialises RollState messages (little-endian CDR) straight from the channels."""

    def __init__(self, frame_id: str) -> None:
        self.set_frame_id(frame_id)

    def set_frame_id(self, frame_id: str) -> None:
        text = frame_id.encode("utf-8") + b"\x00"
        pad = (-(12 + len(text))) % 8
        self._middle = struct.pack("<I", len(text)) + text + b"\x00" * pad

    def serialise(self, stamp_ns: int, ch: np.ndarray) -> bytes:
        sec, nanosec = divmod(int(stamp_ns), NS_PER_S)
        return b"".join((_CDR_LE, struct.pack("<iI", sec, nanosec), self._middle,
                         np.ascontiguousarray(ch[_ROLL_INDEX], dtype="<f8").tobytes()))


# ------------------------------------------------------------------------------ inputs
def neutral_row(target_speed: float = 0.0) -> np.ndarray:
    """An input row with no steering, flat road, no active moment, the speed controller
    holding ``target_speed``."""
    row = np.zeros(N_INPUTS)
    row[IN_ROAD_WHEEL_ANGLE_FL] = math.nan
    row[IN_ROAD_WHEEL_ANGLE_FR] = math.nan
    row[IN_DRIVE_TORQUE] = math.nan
    row[IN_TARGET_SPEED] = target_speed
    return row


def _bad(name: str, value: float, limit: float, unit: str, *, nan_ok: bool = False) -> str:
    if math.isnan(value) and nan_ok:
        return ""
    if not math.isfinite(value):
        return f"{name} = {value!r} is not finite"
    if abs(value) > limit:
        return f"{name} = {value:g} {unit} is outside [-{limit:g}, {limit:g}] {unit}"
    return ""


def driver_input_problem(msg: Any) -> str:
    """Why a DriverInput message is unusable ('' when it is fine)."""
    return driver_values_problem((msg.steering_wheel_angle, msg.road_wheel_angle_fl,
                                  msg.road_wheel_angle_fr, msg.target_speed,
                                  msg.drive_torque))


def driver_values_problem(values: tuple[float, ...]) -> str:
    """Like :func:`driver_input_problem`, for (steering wheel angle, road wheel angle fl,
    fr, target speed, drive torque)."""
    steering, rwa_fl, rwa_fr, speed, torque = (float(v) for v in values)
    if not math.isfinite(speed):
        return f"target_speed = {speed!r} is not finite"
    if not 0.0 <= speed <= MAX_TARGET_SPEED:
        return f"target_speed = {speed:g} m/s is outside [0, {MAX_TARGET_SPEED:g}] m/s"
    return (_bad("steering_wheel_angle", steering, MAX_STEERING_WHEEL_ANGLE, "rad")
            or _bad("road_wheel_angle_fl", rwa_fl, MAX_ROAD_WHEEL_ANGLE, "rad", nan_ok=True)
            or _bad("road_wheel_angle_fr", rwa_fr, MAX_ROAD_WHEEL_ANGLE, "rad", nan_ok=True)
            or _bad("drive_torque", torque, MAX_DRIVE_TORQUE, "N m", nan_ok=True))


def road_input_problem(msg: Any) -> str:
    return road_values_problem(tuple(msg.height))


def road_values_problem(heights: tuple[float, ...]) -> str:
    if len(heights) != 4:
        return f"height has {len(heights)} values, expected 4"
    for wheel, value in zip(("fl", "fr", "rl", "rr"), heights, strict=True):
        problem = _bad(f"height[{wheel}]", float(value), MAX_ROAD_HEIGHT, "m")
        if problem:
            return problem
    return ""


def arb_command_problem(msg: Any) -> str:
    return (_bad("roll_moment_front", float(msg.roll_moment_front), MAX_ROLL_MOMENT, "N m")
            or _bad("roll_moment_rear", float(msg.roll_moment_rear), MAX_ROLL_MOMENT, "N m"))


def set_driver(row: np.ndarray, msg: Any) -> None:
    row[IN_STEERING_WHEEL_ANGLE] = msg.steering_wheel_angle
    row[IN_ROAD_WHEEL_ANGLE_FL] = msg.road_wheel_angle_fl
    row[IN_ROAD_WHEEL_ANGLE_FR] = msg.road_wheel_angle_fr
    row[IN_TARGET_SPEED] = msg.target_speed
    row[IN_DRIVE_TORQUE] = msg.drive_torque


def set_road(row: np.ndarray, heights: Any) -> None:
    row[IN_ROAD_HEIGHT:IN_ROAD_HEIGHT + 4] = heights


def set_roll_moment(row: np.ndarray, front: float, rear: float) -> None:
    row[IN_ROLL_MOMENT_FRONT] = front
    row[IN_ROLL_MOMENT_REAR] = rear


# ----------------------------------------------------------------------------- outputs
def quaternion_from_euler(roll: float, pitch: float, yaw: float) -> tuple[float, ...]:
    """Rotation ``Rz(yaw) Ry(pitch) Rx(roll)`` (REP 103 fixed axes x-y-z) as (x, y, z, w)."""
    cr, sr = math.cos(0.5 * roll), math.sin(0.5 * roll)
    cp, sp = math.cos(0.5 * pitch), math.sin(0.5 * pitch)
    cy, sy = math.cos(0.5 * yaw), math.sin(0.5 * yaw)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def specific_force(roll: float, pitch: float, accel_x: float, accel_y: float
                   ) -> tuple[float, float, float]:
    """What an accelerometer fixed to the body reads, m/s^2, gravity included (REP 145).

    The planar acceleration (accel_x, accel_y) of the vehicle and the reaction to
    gravity (0, 0, +g), both in the yaw-aligned road frame, resolved in the rolled and
    pitched body axes: ``(Ry(pitch) Rx(roll))^T (a_x, a_y, g)``. A level vehicle at rest
    reads (0, 0, +9.81); in a steady turn the lateral accelerometer reads about
    ``a_y cos(phi) + g sin(phi)``, i.e. it sees the roll angle, as a real one does.
    """
    cphi, sphi = math.cos(roll), math.sin(roll)
    cth, sth = math.cos(pitch), math.sin(pitch)
    bx = cth * accel_x - sth * GRAVITY
    bz = sth * accel_x + cth * GRAVITY
    return bx, cphi * accel_y + sphi * bz, -sphi * accel_y + cphi * bz


class OutputMessages:
    """The three output messages of the simulator, built once and refilled per sample
    (publishing serialises them at once, so reuse is safe and saves the constructors).

    Imu (sensor_msgs/Imu), an ideal IMU at the body's reference point, axes fixed to the
    body (REP 103/145):

    * orientation: from roll, pitch and heading (``Rz Ry Rx``);
    * angular_velocity: (roll rate, pitch rate, yaw rate), rad/s (small-angle body rates);
    * linear_acceleration: the specific force, GRAVITY INCLUDED (see
      :func:`specific_force`): +9.81 m/s^2 on z when level;
    * covariances: all zeros, which sensor_msgs/Imu defines as "covariance unknown"; the
      simulated values are exact (no noise model). Element 0 would be -1 for data that is
      not produced; every field is produced here.
    """

    def __init__(self, frame_id: str) -> None:
        self.roll_state = RollState()
        self.wheel_states = WheelStates()
        self.imu = Imu()
        self.set_frame_id(frame_id)

    def set_frame_id(self, frame_id: str) -> None:
        for msg in (self.roll_state, self.wheel_states, self.imu):
            msg.header.frame_id = frame_id

    def fill(self, stamp_ns: int, ch: np.ndarray, pitch_rate: float, accel_x: float,
             roll_state: bool = True, wheel_states: bool = True, imu: bool = True) -> None:
        """Fill the messages (those whose flag is true) from the channels ``ch`` (layout
        ``layout.CH_*``) at ``stamp_ns``; ``accel_x`` is the longitudinal acceleration
        of the body, m/s^2."""
        sec, nanosec = divmod(int(stamp_ns), NS_PER_S)
        values = ch.tolist()
        if roll_state:
            msg = self.roll_state
            msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
            for name, index in _ROLL_ITEMS:
                setattr(msg, name, values[index])
        if wheel_states:
            wheels = self.wheel_states
            wheels.header.stamp.sec, wheels.header.stamp.nanosec = sec, nanosec
            for name, start in _WHEEL_ITEMS:
                setattr(wheels, name, ch[start:start + 4].copy())
        if not imu:
            return
        self._fill_imu(sec, nanosec, values, pitch_rate, accel_x)

    def _fill_imu(self, sec: int, nanosec: int, values: list[float], pitch_rate: float,
                  accel_x: float) -> None:
        imu = self.imu
        imu.header.stamp.sec, imu.header.stamp.nanosec = sec, nanosec
        roll, pitch = values[CH_ROLL_ANGLE], values[CH_PITCH_ANGLE]
        q = imu.orientation
        q.x, q.y, q.z, q.w = quaternion_from_euler(roll, pitch, values[CH_HEADING])
        w = imu.angular_velocity
        w.x, w.y, w.z = values[CH_ROLL_RATE], float(pitch_rate), values[CH_YAW_RATE]
        a = imu.linear_acceleration
        a.x, a.y, a.z = specific_force(roll, pitch, float(accel_x),
                                       values[CH_LATERAL_ACCELERATION])


def float_array(values: np.ndarray) -> array.array:
    """A float64 sequence field value (``array('d')``), built without a Python loop."""
    out = array.array("d")
    out.frombytes(np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return out


# ------------------------------------------------------------------------- RunScenario
SCENARIO_OPTIONAL = ("road_wheel_angle_fl", "road_wheel_angle_fr", "road_height_fl",
                     "road_height_fr", "road_height_rl", "road_height_rr")


def scenario_inputs(request: Any) -> tuple[InputSeries, np.ndarray | None]:
    """The InputSeries and output times of a RunScenario request.

    Raises ValueError naming the field for: empty or non-increasing ``time`` or one that
    does not start at 0, arrays whose length differs from ``time``, non-finite values,
    bad ``output_time``.
    """
    time = np.frombuffer(request.time, dtype=np.float64) if len(request.time) else np.empty(0)
    n = time.size
    if n == 0:
        raise ValueError("time is empty: give at least one sample, starting at 0 s")
    if not np.all(np.isfinite(time)):
        raise ValueError(f"time has a non-finite value at index "
                         f"{int(np.argmax(~np.isfinite(time)))}")
    if time[0] != 0.0:
        raise ValueError(f"time must start at 0 s, got time[0] = {time[0]:g} s")
    if n > 1 and np.any(np.diff(time) <= 0.0):
        raise ValueError(f"time must be strictly increasing (at index "
                         f"{int(np.argmax(np.diff(time) <= 0.0)) + 1})")

    def column(name: str, required: bool) -> np.ndarray | None:
        values = getattr(request, name)
        if len(values) == 0:
            if required:
                raise ValueError(f"{name} is empty; it needs {n} values, one per time sample")
            return None
        if len(values) != n:
            raise ValueError(f"{name} has {len(values)} values, time has {n}")
        data = np.frombuffer(values, dtype=np.float64)
        if not np.all(np.isfinite(data)):
            raise ValueError(f"{name} has a non-finite value at index "
                             f"{int(np.argmax(~np.isfinite(data)))}")
        return data

    steering = column("steering_wheel_angle", True)
    speed = column("target_speed", True)
    assert steering is not None and speed is not None
    if np.any(speed < 0.0) or np.any(speed > MAX_TARGET_SPEED):
        raise ValueError(f"target_speed must be within [0, {MAX_TARGET_SPEED:g}] m/s")
    optional = {name: column(name, False) for name in SCENARIO_OPTIONAL}
    nan = np.full(n, np.nan)
    road = np.zeros((n, 4))
    for i, wheel in enumerate(("fl", "fr", "rl", "rr")):
        values = optional[f"road_height_{wheel}"]
        if values is not None:
            road[:, i] = values
    rwa_fl = optional["road_wheel_angle_fl"]
    rwa_fr = optional["road_wheel_angle_fr"]
    inputs = InputSeries(
        time=time.copy(), steering_wheel_angle=steering.copy(),
        road_wheel_angle_fl=nan if rwa_fl is None else rwa_fl.copy(),
        road_wheel_angle_fr=nan.copy() if rwa_fr is None else rwa_fr.copy(),
        target_speed=speed.copy(), drive_torque=nan.copy(), road_height=road)
    output_time: np.ndarray | None = None
    if len(request.output_time):
        output_time = np.frombuffer(request.output_time, dtype=np.float64).copy()
        if not np.all(np.isfinite(output_time)):
            raise ValueError("output_time has a non-finite value")
        if output_time[0] < 0.0 or np.any(np.diff(output_time) < 0.0):
            raise ValueError("output_time must be >= 0 s and non-decreasing")
    return inputs, output_time
