# Road height under each wheel, ordered FL, FR, RL, RR.
std_msgs/Header header
float64[4] height              # m, road height under each wheel (z up)
