"""A simulation run as a rosbag2/MCAP bag (``vrs simulate --out BAG``).

Topics (relative names of sim_node, rooted): ``/roll_state`` (RollState), ``/wheel_states``
(WheelStates) at the output times, and the inputs that drove the run, ``/driver_input``
(DriverInput) and ``/road_input`` (RoadInput), at the input samples. The parameters in
force travel in the metadata (``vehicle_roll_sim.vehicle_parameters``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from vehicle_roll_sim.bag import (
    DRIVER_INPUT_TYPE,
    FRAME_ID,
    MSG_PACKAGE,
    ROAD_INPUT_TYPE,
    ROLL_STATE_TYPE,
    make_typestore,
    write_messages,
)
from vehicle_roll_sim.physics.engine import SimulationResult
from vehicle_roll_sim.physics.layout import WHEEL_STATE_CHANNELS
from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.series import ROLL_FIELDS, InputSeries

WHEEL_STATES_TYPE = f"{MSG_PACKAGE}/msg/WheelStates"
SIMULATION_TOPICS: dict[str, str] = {
    "/driver_input": DRIVER_INPUT_TYPE,
    "/road_input": ROAD_INPUT_TYPE,
    "/roll_state": ROLL_STATE_TYPE,
    "/wheel_states": WHEEL_STATES_TYPE,
}


def _stamp(store: Any, time_s: float) -> tuple[int, Any]:
    stamp_ns = int(round(time_s * 1e9))
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    header = store.types["std_msgs/msg/Header"](
        stamp=store.types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec),
        frame_id=FRAME_ID)
    return stamp_ns, header


def simulation_messages(result: SimulationResult, inputs: InputSeries
                        ) -> Iterator[tuple[str, int, Any]]:
    """Inputs and outputs of a run in log-time order (inputs first at equal stamps)."""
    store = make_typestore()
    driver_type = store.types[DRIVER_INPUT_TYPE]
    road_type = store.types[ROAD_INPUT_TYPE]
    state_type = store.types[ROLL_STATE_TYPE]
    wheel_type = store.types[WHEEL_STATES_TYPE]
    events = [(float(t), 0, i) for i, t in enumerate(inputs.time)]
    events += [(float(t), 1, j) for j, t in enumerate(result.time)]
    events.sort()
    roll = {name: result.channel(name) for name in ROLL_FIELDS}
    wheels = {name: result.wheel(name) for name in WHEEL_STATE_CHANNELS}
    for time_s, kind, index in events:
        stamp_ns, header = _stamp(store, time_s)
        if kind == 0:
            yield "/driver_input", stamp_ns, driver_type(
                header=header,
                steering_wheel_angle=float(inputs.steering_wheel_angle[index]),
                road_wheel_angle_fl=float(inputs.road_wheel_angle_fl[index]),
                road_wheel_angle_fr=float(inputs.road_wheel_angle_fr[index]),
                target_speed=float(inputs.target_speed[index]),
                drive_torque=float(inputs.drive_torque[index]))
            yield "/road_input", stamp_ns, road_type(
                header=header, height=np.array(inputs.road_height[index], dtype=np.float64))
        else:
            yield "/roll_state", stamp_ns, state_type(
                header=header, **{name: float(values[index]) for name, values in roll.items()})
            yield "/wheel_states", stamp_ns, wheel_type(
                header=header,
                **{name: np.array(values[index], dtype=np.float64)
                   for name, values in wheels.items()})


def write_simulation_bag(
    path: Path | str,
    result: SimulationResult,
    inputs: InputSeries,
    *,
    params: VehicleParameters,
    metadata: Mapping[str, Any] | None = None,
) -> Path:
    """Write a run as a bag; an existing bag at ``path`` is replaced."""
    custom: dict[str, Any] = {
        "vehicle_roll_sim.model": result.model,
        "vehicle_roll_sim.dt": str(result.dt),
        "vehicle_roll_sim.vehicle_parameters": params.as_dict(),
    }
    for key, value in (metadata or {}).items():
        custom[f"vehicle_roll_sim.{key}"] = value
    return write_messages(path, SIMULATION_TOPICS, simulation_messages(result, inputs),
                          metadata=custom, overwrite=True)
