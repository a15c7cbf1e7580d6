"""Twin experiments: benchmarks simulated from known parameters, for tests and benchmarks.

The "truth" defaults to the paper's Table 3 (the chosen solution, PAPER-NOTES reading) and
the tuning starts from Table 1 (the defaults of
:class:`~vehicle_roll_sim.physics.params.VehicleParameters`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from vehicle_roll_sim.physics.engine import default_dt, simulate
from vehicle_roll_sim.physics.params import PAPER_DESIGN_VARIABLES, VehicleParameters
from vehicle_roll_sim.physics.scenarios import SCENARIOS, make_scenario
from vehicle_roll_sim.series import RollSeries
from vehicle_roll_sim.tuning.design import BenchmarkCase, DesignVariable, TuningSetup
from vehicle_roll_sim.tuning.objectives import ObjectiveSettings

#: Table 1 bounds under the PAPER-NOTES reading (springs and dampers columns swapped).
PAPER_BOUNDS: dict[str, tuple[float, float]] = {
    "roll_inertia": (100.0, 1000.0),
    **{f"spring_stiffness_{c}": (20000.0, 40000.0) for c in ("fr", "fl", "rr", "rl")},
    **{f"damping_{c}": (500.0, 1000.0) for c in ("fr", "fl", "rr", "rl")},
    "roll_damping": (100.0, 4000.0),
    "roll_stiffness": (100.0, 60000.0),
}

#: Table 3 (the paper's chosen solution) under the PAPER-NOTES reading.
PAPER_TABLE3: dict[str, float] = {
    "roll_inertia": 825.0,
    "spring_stiffness_fr": 35019.0, "spring_stiffness_fl": 34560.0,
    "spring_stiffness_rr": 35009.0, "spring_stiffness_rl": 36008.0,
    "damping_fr": 829.0, "damping_fl": 798.0, "damping_rr": 813.0, "damping_rl": 802.0,
    "roll_damping": 3905.0, "roll_stiffness": 57240.0,
}


def paper_variables(base: VehicleParameters | None = None) -> tuple[DesignVariable, ...]:
    """The eleven design variables with Table 1 bounds; initial values from ``base``
    (default: Table 1's initial design)."""
    base = base or VehicleParameters()
    return tuple(DesignVariable(name, *PAPER_BOUNDS[name], getattr(base, name))
                 for name in PAPER_DESIGN_VARIABLES)


def total_roll_stiffness(params: VehicleParameters) -> float:
    """Suspension springs' roll stiffness sum k_i (t_i / 2)^2 plus the bars', N m/rad."""
    front = (params.spring_stiffness_fl + params.spring_stiffness_fr) * (
        params.track_front / 2.0) ** 2
    rear = (params.spring_stiffness_rl + params.spring_stiffness_rr) * (
        params.track_rear / 2.0) ** 2
    return float(front + rear + params.roll_stiffness)


def twin_case(
    name: str,
    scenario: str,
    truth: VehicleParameters,
    *,
    model: str = "14dof",
    dt: float | None = None,
    speed_kmh: float | None = None,
    duration: float | None = None,
    output_step: float | None = None,
    window_start: float | None = None,
    options: Mapping[str, object] | None = None,
) -> BenchmarkCase:
    """A benchmark case whose reference is the model itself with ``truth``.

    The reference is sampled every ``output_step`` s (default: the scenario's input
    sample time); the window starts at ``window_start`` (default: the scenario's
    ``ignore_before``).
    """
    dt = default_dt(model) if dt is None else dt
    inputs = make_scenario(scenario, truth, speed_kmh=speed_kmh, duration=duration,
                           options=options)
    if output_step is None:
        time = inputs.time
    else:
        time = np.arange(int(round(inputs.duration / output_step)) + 1) * output_step
    result = simulate(truth, inputs, model=model, dt=dt, output_time=time)
    reference = RollSeries(time=time.copy(), **{
        field: result.channel(field).copy()
        for field in ("roll_angle", "roll_rate", "roll_acceleration", "lateral_acceleration",
                      "yaw_rate", "sideslip_angle", "longitudinal_speed", "lateral_speed",
                      "heave", "pitch_angle")})
    start = SCENARIOS[scenario].ignore_before if window_start is None else window_start
    return BenchmarkCase(name=name, inputs=inputs, reference=reference, window_start=start,
                         source=f"twin {scenario} ({model}, simulated)")


def twin_setup(
    *,
    truth: VehicleParameters | None = None,
    start: VehicleParameters | None = None,
    model: str = "14dof",
    dt: float | None = None,
    handling_duration: float | None = None,
    ride_duration: float | None = None,
    output_step: float | None = None,
    objective: ObjectiveSettings | None = None,
) -> TuningSetup:
    """The paper's problem on twin benchmarks: DLC at 70 km/h and the roll bump at 20 km/h
    simulated with ``truth`` (default Table 3), variables starting from ``start`` (default
    Table 1)."""
    truth = truth or VehicleParameters().replace(**PAPER_TABLE3)
    start = start or VehicleParameters()
    dt = default_dt(model) if dt is None else dt
    handling = twin_case("handling", "dlc", truth, model=model, dt=dt,
                         duration=handling_duration, output_step=output_step)
    ride = twin_case("ride", "roll_bump", truth, model=model, dt=dt, duration=ride_duration,
                     output_step=output_step)
    return TuningSetup(variables=paper_variables(start), handling=handling, ride=ride,
                       base=start, model=model, dt=dt,
                       objective=objective or ObjectiveSettings())
