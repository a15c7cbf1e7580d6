# Progress of an NSGA-II tuning run, one message per generation.
std_msgs/Header header
uint32 generation
uint32 evaluations
float64 best_f1                # rad, best handling objective so far
float64 best_f2                # rad, best ride objective so far
float64 hypervolume            # rad^2, of the current front against the reference point
float64 elapsed                # s
