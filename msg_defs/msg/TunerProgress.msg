# Progress of an NSGA-II tuning run, one message per generation.
std_msgs/Header header
uint32 generation
uint32 evaluations
float64 best_f1                # rad, best handling objective so far
float64 best_f2                # rad, best ride objective so far
float64 hypervolume            # 1, of the front normalised by the reference point (1.1 x the initial design's objectives), in [0, 1]
float64 elapsed                # s
