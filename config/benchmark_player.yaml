# benchmark_player_node parameter file (every parameter):
#   ros2 run vehicle_roll_sim benchmark_player_node --ros-args --params-file config/benchmark_player.yaml
# bag: rosbag2 directory or .mcap (relative paths are relative to the working directory).
# rate: speed factor, 1 = recorded timing, 0 = lockstep (wait for sim_node's roll_state of
# each sample; as fast as possible when no roll_state publisher exists).
/**/benchmark_player_node:
  ros__parameters:
    bag: bags/dlc_70kmh
    rate: 0.0
    loop: false
    start_offset: 0.0            # s
    publish_clock: false
    wait_for_subscribers: 10.0   # s
    lockstep_timeout: 5.0        # s
    lockstep_window: 100         # samples ahead of the last roll_state (rate 0)
