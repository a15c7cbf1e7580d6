# tuner_node parameter file: every parameter of tuner_node (ros2 run vehicle_roll_sim
# tuner_node --ros-args --params-file config/tuner_node.yaml), with its default.
# tuner_node runs NSGA-II (as vrs tune does) and simulates each design on the sim nodes
# through <namespace>/<sim_node_name>/reset + run_scenario, one design in flight per node.
# It writes the same result directory as vrs tune and exits (0 done, 2 bad input, 1 failed).
# See docs/tuning.md ("Tuning through ROS") and vehicle_roll_sim/nodes/tuner_node.py.
/**/tuner_node:
  ros__parameters:
    # tuning config (docs/tuning.md); a relative path is looked up in the current directory,
    # then in the package's share directory
    config: config/tuning_paper.yaml
    handling_bag: ""          # '' = the config's handling benchmark; else a bag directory
    ride_bag: ""              # '' = the config's ride benchmark
    out_dir: results/tuner    # result directory (relative to the current directory)
    generations: 0            # 0 = the config's (nsga2.generations)
    population: 0             # 0 = the config's; else >= 4
    seed: -1                  # -1 = the config's
    objective: ""             # '' = the config's; rmse or paper
    resume: false             # continue from the checkpoint in out_dir
    # the sim nodes: services <namespace>/<sim_node_name>/reset, .../run_scenario and
    # .../set_parameters (the tuner sets each node's dt to the config's step), e.g.
    # /sim0/sim_node/reset; the root namespace "/" gives /sim_node/reset
    sim_namespaces: ["/sim0", "/sim1"]
    sim_node_name: sim_node
    # failures (s; may be changed while it runs): a call unanswered for call_timeout drops
    # the node from the pool and restarts its design on another node; a dropped node is
    # tried again every retry_interval (0 = never); with no node in the pool for
    # wait_timeout (at start, or when all are gone) the run fails (exit 1); once one node
    # has joined, the first generation waits up to start_grace for the others
    call_timeout: 10.0
    retry_interval: 5.0
    wait_timeout: 30.0
    start_grace: 10.0
