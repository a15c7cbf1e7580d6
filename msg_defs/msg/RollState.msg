# Body motion relevant to roll. SI units, REP 103 axes (x forward, y left, z up).
std_msgs/Header header
float64 roll_angle             # rad, > 0 left side up
float64 roll_rate              # rad/s
float64 roll_acceleration      # rad/s^2
float64 lateral_acceleration   # m/s^2
float64 yaw_rate               # rad/s
float64 sideslip_angle         # rad
float64 longitudinal_speed     # m/s
float64 lateral_speed          # m/s
float64 heave                  # m, body vertical displacement from equilibrium
float64 pitch_angle            # rad
