# Active anti-roll bar command: roll moment applied between axle and sprung mass.
std_msgs/Header header
float64 roll_moment_front      # N m, active roll moment on the sprung mass, front axle (> 0 rolls left side up)
float64 roll_moment_rear       # N m, rear axle
