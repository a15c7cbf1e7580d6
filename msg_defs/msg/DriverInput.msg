# Driver inputs to the vehicle model. Angles in rad, speeds in m/s.
std_msgs/Header header
float64 steering_wheel_angle   # rad, > 0 turns left
float64 road_wheel_angle_fl    # rad; NaN = use steering_wheel_angle / steering ratio
float64 road_wheel_angle_fr    # rad; NaN as above
float64 target_speed           # m/s, followed by the speed controller
float64 drive_torque           # N m, total; NaN = speed controller decides
