"""vehicle_roll_sim: vehicle roll dynamics (4-DOF and 14-DOF models) for active anti-roll bar work.

The package's core (everything outside :mod:`vehicle_roll_sim.nodes`) is free of ROS; the
nodes translate messages and call it.
"""

__version__ = "0.1.0"
