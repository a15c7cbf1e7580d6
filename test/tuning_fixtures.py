"""The small twin tuning setup that the runner and the Dask tests share."""

from __future__ import annotations

from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.tuning.design import TuningSetup
from vehicle_roll_sim.tuning.twin import PAPER_TABLE3, paper_variables, twin_case


def small_tuning_setup() -> TuningSetup:
    """Three variables, short benchmarks (3 s DLC, 2.5 s bump), coarse reference."""
    truth = VehicleParameters().replace(**PAPER_TABLE3)
    handling = twin_case("handling", "dlc", truth, duration=3.0, output_step=0.02)
    ride = twin_case("ride", "roll_bump", truth, duration=2.5, output_step=0.02,
                     window_start=1.0, options={"accelerate_time": 0.5, "bump_time": 1.0})
    variables = tuple(v for v in paper_variables()
                      if v.name in ("roll_inertia", "spring_stiffness_fl", "roll_stiffness"))
    return TuningSetup(variables=variables, handling=handling, ride=ride)
