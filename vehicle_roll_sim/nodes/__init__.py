"""ROS 2 nodes: thin adapters around the ROS-free core.

* :mod:`.sim_node`: the simulator (``sim_node``), real-time or lockstep.
* :mod:`.benchmark_player_node`: plays a benchmark bag into the simulator.
* :mod:`.arb_controller_node`: an example active anti-roll bar controller.
* :mod:`.recorder`: records topics to a rosbag2/MCAP directory (``vrs record``,
  ``recorder_node``).
* :mod:`.conversions`: messages <-> core arrays; :mod:`.parameters`: parameter descriptors.

Only this package imports rclpy; the core (``vehicle_roll_sim.*`` outside ``nodes``) never
does.
"""

import os as _os


def prefer_synchronous_publishing() -> None:
    """Ask rmw_fastrtps for synchronous publication unless the user chose a mode
    (``RMW_FASTRTPS_PUBLICATION_MODE``): the sample goes out in the publishing thread
    instead of being handed to a writer thread, which halves the round trip of a
    lockstep replay. Read when the DDS participant is created, so call it before
    ``rclpy.init``; other RMWs ignore the variable."""
    _os.environ.setdefault("RMW_FASTRTPS_PUBLICATION_MODE", "SYNCHRONOUS")
