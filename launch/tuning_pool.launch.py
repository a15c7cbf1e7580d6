"""A pool of simulator nodes and the tuner that evaluates individuals on them.

    ros2 launch vehicle_roll_sim tuning_pool.launch.py count:=2 vehicle:=/path/vehicle.yaml \
        tuner:=/path/tuner.yaml

Starts ``count`` sim_node processes in the namespaces ``sim0``, ``sim1``, ... (lockstep
mode, so that they idle between requests) and tuner_node with its parameter file
(``tuner``, default ``config/tuner_node.yaml``: the paper's tuning config, results in
``results/tuner`` of the current directory) and ``sim_namespaces: [/sim0, /sim1, ...]``:
it evaluates each individual through ``<namespace>/sim_node/reset`` +
``<namespace>/sim_node/run_scenario``, in parallel over the pool, publishes
``tuner/progress``, writes the result directory and exits; the launch then ends
(the sim nodes' vehicle parameters do not matter: every reset sets all of them).
"""

from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

from launch import LaunchContext, LaunchDescription

PACKAGE = "vehicle_roll_sim"


def _pool(context: LaunchContext) -> list[Node | RegisterEventHandler]:
    count = int(LaunchConfiguration("count").perform(context))
    vehicle = LaunchConfiguration("vehicle")
    namespaces = [f"sim{i}" for i in range(count)]
    actions = [
        Node(package=PACKAGE, executable="sim_node", name="sim_node", namespace=ns,
             output="screen", parameters=[vehicle, {"mode": "lockstep"}])
        for ns in namespaces
    ]
    tuner = Node(
        package=PACKAGE, executable="tuner_node", name="tuner_node", output="screen",
        parameters=[LaunchConfiguration("tuner"),
                    {"sim_namespaces": ["/" + ns for ns in namespaces]}])
    return [*actions, tuner, RegisterEventHandler(OnProcessExit(
        target_action=tuner, on_exit=[EmitEvent(event=Shutdown(reason="tuning done"))]))]


def generate_launch_description() -> LaunchDescription:
    share = FindPackageShare(PACKAGE)
    return LaunchDescription([
        DeclareLaunchArgument("count", default_value="2",
                              description="number of sim_node processes"),
        DeclareLaunchArgument("vehicle", default_value=PathJoinSubstitution(
            [share, "config", "sim_node.yaml"]), description="sim_node parameter file"),
        DeclareLaunchArgument("tuner", default_value=PathJoinSubstitution(
            [share, "config", "tuner_node.yaml"]), description="tuner_node parameter file"),
        OpaqueFunction(function=_pool),
    ])
