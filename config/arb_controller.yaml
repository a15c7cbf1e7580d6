# arb_controller_node parameter file (every parameter): the example PD roll controller
#   M = -(kp phi + kd phi_dot), |M| <= max_moment, front = front_share M, rear = (1 - front_share) M
# These gains lower the peak roll of bags/dlc_70kmh by about 40 % (test/test_arb_controller.py).
/**/arb_controller_node:
  ros__parameters:
    kp: 80000.0          # N m/rad
    kd: 5000.0           # N m s/rad
    front_share: 0.55    # 1
    max_moment: 10000.0  # N m
    enabled: true
