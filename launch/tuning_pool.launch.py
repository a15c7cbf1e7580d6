"""A pool of simulator nodes and the tuner that evaluates individuals on them.

    ros2 launch vehicle_roll_sim tuning_pool.launch.py count:=2 vehicle:=/path/vehicle.yaml

Starts ``count`` sim_node processes in the namespaces ``sim0``, ``sim1``, ... (lockstep
mode, so that they idle between requests) and tuner_node with
``sim_namespaces: [/sim0, /sim1, ...]``: it evaluates each individual through
``<namespace>/sim_node/reset`` + ``<namespace>/sim_node/run_scenario``, in parallel over
the pool, and publishes ``tuner/progress``. (tuner_node belongs to the tuning work; this
file names it and its ``sim_namespaces`` parameter.)
"""

from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from launch import LaunchContext, LaunchDescription

PACKAGE = "vehicle_roll_sim"


def _pool(context: LaunchContext) -> list[Node]:
    count = int(LaunchConfiguration("count").perform(context))
    vehicle = LaunchConfiguration("vehicle")
    namespaces = [f"sim{i}" for i in range(count)]
    actions = [
        Node(package=PACKAGE, executable="sim_node", name="sim_node", namespace=ns,
             output="screen", parameters=[vehicle, {"mode": "lockstep"}])
        for ns in namespaces
    ]
    actions.append(Node(
        package=PACKAGE, executable="tuner_node", name="tuner_node", output="screen",
        parameters=[{"sim_namespaces": ["/" + ns for ns in namespaces]}]))
    return actions


def generate_launch_description() -> LaunchDescription:
    share = FindPackageShare(PACKAGE)
    return LaunchDescription([
        DeclareLaunchArgument("count", default_value="2",
                              description="number of sim_node processes"),
        DeclareLaunchArgument("vehicle", default_value=PathJoinSubstitution(
            [share, "config", "sim_node.yaml"]), description="sim_node parameter file"),
        OpaqueFunction(function=_pool),
    ])
