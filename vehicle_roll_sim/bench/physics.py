"""Benchmarks of the simulation core (``vrs bench``): one run on one core, and batches."""

from __future__ import annotations

import numba as nb
import numpy as np

from vehicle_roll_sim.bench.timing import best_of
from vehicle_roll_sim.physics.engine import simulate, simulate_batch
from vehicle_roll_sim.physics.params import VehicleParameters
from vehicle_roll_sim.physics.scenarios import make_scenario
from vehicle_roll_sim.series import InputSeries

BENCH_SPEED_KMH = 70.0
BENCH_DURATION = 10.0  # s


def bench_inputs(params: VehicleParameters) -> InputSeries:
    """The 10 s manoeuvre of the speed benchmarks: a 30 deg, 0.5 Hz sine steer at 70 km/h."""
    return make_scenario("sine_steer", params, speed_kmh=BENCH_SPEED_KMH,
                         duration=BENCH_DURATION)


def bench_real_time_factor(*, repeats: int = 20) -> dict[str, float]:
    """Simulated seconds per wall second of one run on one core, both models."""
    params = VehicleParameters()
    inputs = bench_inputs(params)
    out: dict[str, float] = {}
    for model in ("14dof", "4dof"):
        def once(model: str = model) -> None:
            simulate(params, inputs, model=model)

        once()  # warm-up
        wall = best_of(repeats, once)
        out[f"rtf_{model}"] = BENCH_DURATION / wall
        out[f"wall_per_run_{model}_ms"] = wall * 1e3
    return out


def bench_batch(*, n_sets: int = 120, repeats: int = 5) -> dict[str, float]:
    """10 s 14-DOF runs per second on all cores (one scenario, varied parameters)."""
    base = VehicleParameters()
    inputs = bench_inputs(base)
    rng = np.random.default_rng(0)
    sets = [base.replace(roll_stiffness=float(k), roll_inertia=float(i))
            for k, i in zip(rng.uniform(20000, 60000, n_sets), rng.uniform(300, 1000, n_sets),
                            strict=True)]
    simulate_batch(sets[:4], inputs)  # warm-up

    def once() -> None:
        result = simulate_batch(sets, inputs)
        assert bool(result.ok.all())

    wall = best_of(repeats, once)
    return {"batch_sims_per_s": n_sets / wall, "batch_threads": float(nb.get_num_threads())}
