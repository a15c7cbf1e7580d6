"""Analyses of the vehicle models that sit on top of the physics (ROS-free).

* :mod:`.modes`: the models linearised about straight running at a speed, their modes
  (natural frequency, damping ratio, named by the dominant degree of freedom) and frequency
  responses (steering to roll and lateral acceleration, active roll moment to roll).
"""
