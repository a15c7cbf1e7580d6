"""The simulator's raw-CDR fast path agrees with rclpy's (de)serialisation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message

from vehicle_roll_sim.nodes import conversions as conv
from vehicle_roll_sim.physics.layout import N_CHANNELS, ROLL_STATE_CHANNELS
from vehicle_roll_sim_msgs.msg import DriverInput, RoadInput, RollState


@pytest.mark.parametrize("frame_id", ["", "base_link", "a", "abcdefg", "car/base_link_2"])
def test_parse_inputs(frame_id: str) -> None:
    msg = DriverInput(steering_wheel_angle=0.25, road_wheel_angle_fl=math.nan,
                      road_wheel_angle_fr=-0.01, target_speed=19.5, drive_torque=math.inf)
    msg.header.stamp = conv.ns_to_stamp(12_345_678_901)
    msg.header.frame_id = frame_id
    stamp, values = conv.parse_stamped_doubles(serialize_message(msg), 5)
    assert stamp == 12_345_678_901
    assert values[0] == 0.25 and math.isnan(values[1]) and values[2:] == (-0.01, 19.5,
                                                                             math.inf)
    road = RoadInput(height=[0.1, -0.2, 0.3, 0.04])
    road.header.frame_id = frame_id
    stamp, heights = conv.parse_stamped_doubles(serialize_message(road), 4)
    assert stamp == 0 and heights == (0.1, -0.2, 0.3, 0.04)
    assert conv.stamp_of_cdr(serialize_message(msg)) == 12_345_678_901
    assert conv.parse_stamped_doubles(b"\x00\x07\x00\x00" + bytes(60), 5) is None


@pytest.mark.parametrize("frame_id", ["", "base_link", "xyz"])
def test_roll_state_writer(frame_id: str) -> None:
    ch = np.random.default_rng(0).normal(size=N_CHANNELS)
    data = conv.RollStateWriter(frame_id).serialise(3_000_000_007, ch)
    msg = deserialize_message(data, RollState)
    assert msg.header.frame_id == frame_id
    assert conv.stamp_to_ns(msg.header.stamp) == 3_000_000_007
    for name, index in ROLL_STATE_CHANNELS.items():
        assert getattr(msg, name) == ch[index], name
    expected = RollState(**{name: float(ch[i]) for name, i in ROLL_STATE_CHANNELS.items()})
    expected.header = msg.header
    reference = serialize_message(expected)
    # equal but for the padding after frame_id (rclpy leaves those bytes uninitialised)
    assert len(reference) == len(data) and reference[-80:] == data[-80:]
    assert reference[:16 + len(frame_id)] == data[:16 + len(frame_id)]
