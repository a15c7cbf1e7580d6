"""ROS 2 nodes: thin adapters around the ROS-free core.

* :mod:`.sim_node`: the simulator (``sim_node``); its modes are the ROS-free
  :mod:`.lockstep` (pairing inputs to stamps) and :mod:`.pacer` (realtime stepping and
  the pacing thread), which exchange :mod:`.sim_io`'s rows and outputs with it.
  :mod:`.service_work` holds its checks, request size limits and the scenario worker
  process.
* :mod:`.benchmark_player_node`: plays a benchmark bag into the simulator.
* :mod:`.arb_controller_node`: an example active anti-roll bar controller.
* :mod:`.recorder`: records topics to a rosbag2/MCAP directory (``vrs record``,
  ``recorder_node``).
* :mod:`.tuner_node` with :mod:`.ros_evaluator`: NSGA-II tuning on a pool of sim nodes.
* :mod:`.codec`: one CDR codec per message type, from the generated classes;
  :mod:`.conversions`: messages <-> core arrays; :mod:`.parameters`: parameter
  descriptors; :mod:`.publishing`: publishing a slow subscriber cannot break;
  :mod:`.spin`: the ``main()`` every node executable runs.

Only this package imports rclpy; the core (``vehicle_roll_sim.*`` outside ``nodes``) never
does, nor do :mod:`.lockstep`, :mod:`.pacer`, :mod:`.sim_io`, :mod:`.service_work` and
:mod:`.recorder_topics`.
"""
