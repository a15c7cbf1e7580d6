"""Replay a benchmark bag through the simulator in lockstep and record the result.

    ros2 launch vehicle_roll_sim replay.launch.py bag:=/path/to/bag out:=/tmp/replay \
        vehicle:=/path/to/vehicle.yaml rate:=0.0

Starts sim_node (lockstep, the vehicle parameter file), benchmark_player_node (the bag, at
``rate``; 0 = as fast as the simulator answers) and recorder_node (every vehicle_roll_sim
topic into ``out``, an MCAP rosbag2 directory, closed cleanly on Ctrl-C). All in the
namespace ``namespace`` (default: none).

Each launch argument reaches its node parameter as the parameter's declared type
(``ParameterValue(..., value_type=...)``): ``rate:=1`` is the double 1.0, ``out:=2024``
the string "2024".
"""

from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue
from launch_ros.substitutions import FindPackageShare

from launch import LaunchDescription

PACKAGE = "vehicle_roll_sim"


def generate_launch_description() -> LaunchDescription:
    share = FindPackageShare(PACKAGE)
    return LaunchDescription([
        DeclareLaunchArgument("bag", default_value=PathJoinSubstitution(
            [share, "bags", "dlc_70kmh"]), description="benchmark bag to play"),
        DeclareLaunchArgument("vehicle", default_value=PathJoinSubstitution(
            [share, "config", "sim_node.yaml"]), description="sim_node parameter file"),
        DeclareLaunchArgument("rate", default_value="0.0",
                              description="playback rate factor; 0 = lockstep"),
        DeclareLaunchArgument("out", default_value="replay_bag",
                              description="bag directory the recorder writes"),
        DeclareLaunchArgument("namespace", default_value="",
                              description="namespace of all three nodes"),
        Node(package=PACKAGE, executable="sim_node", name="sim_node",
             namespace=LaunchConfiguration("namespace"), output="screen",
             parameters=[LaunchConfiguration("vehicle"), {"mode": "lockstep"}]),
        Node(package=PACKAGE, executable="recorder_node", name="recorder_node",
             namespace=LaunchConfiguration("namespace"), output="screen",
             parameters=[{"out": ParameterValue(LaunchConfiguration("out"), value_type=str)}]),
        Node(package=PACKAGE, executable="benchmark_player_node",
             name="benchmark_player_node", namespace=LaunchConfiguration("namespace"),
             output="screen",
             parameters=[PathJoinSubstitution([share, "config", "benchmark_player.yaml"]),
                         {"bag": ParameterValue(LaunchConfiguration("bag"), value_type=str),
                          "rate": ParameterValue(LaunchConfiguration("rate"),
                                                 value_type=float)}]),
    ])
