# Per-wheel states, arrays ordered FL, FR, RL, RR.
std_msgs/Header header
float64[4] unsprung_position     # m, from equilibrium
float64[4] unsprung_velocity     # m/s
float64[4] suspension_deflection # m, > 0 compression
float64[4] normal_force          # N
float64[4] longitudinal_force    # N, tyre frame
float64[4] lateral_force         # N, tyre frame
float64[4] slip_angle            # rad
float64[4] slip_ratio            # 1
float64[4] wheel_speed           # rad/s
