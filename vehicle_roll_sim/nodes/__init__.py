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
