"""Piecewise integration for the node: :class:`engine.Stepper` semantics in O(1) memory.

:class:`vehicle_roll_sim.engine.Stepper` builds an input array indexed by the absolute step
number on every call (and fills it from step 0), so one call costs O(steps since the run
began): fine for a replay of a few seconds, not for a simulator that runs in real time
for hours. :class:`PiecewiseStepper` computes exactly the same input rows (the same
``row_last * (1 - w) + row * w`` interpolation on the same absolute grid ``k dt``) but
hands the compiled kernel only the steps of the current call, indexed from the step the
last call stopped at. The physics does not depend on the absolute step number; only the
output-time arithmetic is done relative to that step, which changes results by at most a
few units in the last place.

(Asked for in the report: an offset argument for ``Stepper`` in the core would make this
adapter unnecessary.)
"""

from __future__ import annotations

import numpy as np

from vehicle_roll_sim import kernel
from vehicle_roll_sim.engine import (
    ALL_CHANNELS,
    _diverged,
    check_dt,
    check_model,
    coefficients,
    default_dt,
    initial_state,
    step_count,
)
from vehicle_roll_sim.errors import ScenarioError
from vehicle_roll_sim.model14 import N_CHANNELS, N_INPUTS, PITCH_RATE
from vehicle_roll_sim.params import VehicleParameters


class PiecewiseStepper:
    """One run advanced piecewise; ``advance_to(t, row)`` as in ``engine.Stepper``."""

    def __init__(self, params: VehicleParameters, *, model: str = "14dof",
                 dt: float | None = None, initial_speed: float = 0.0) -> None:
        self.model = model
        self._code = check_model(model)
        self.dt = check_dt(default_dt(model) if dt is None else dt)
        self.params = params
        self._kc = coefficients(params, model)
        self._x = initial_state(params, model, initial_speed)
        self._prev_ch = np.zeros(N_CHANNELS)
        self._k = 0  # absolute step whose state self._x is
        self._t_last = 0.0
        self._row_last: np.ndarray | None = None
        self._status = np.zeros(2, dtype=np.int64)
        self._out = np.empty((1, N_CHANNELS))
        self._out_time = np.empty(1)

    @property
    def time(self) -> float:
        return self._t_last

    @property
    def pitch_rate(self) -> float:
        return float(self._x[PITCH_RATE])

    def advance_to(self, t: float, row: np.ndarray) -> np.ndarray:
        """Channels at time ``t`` (>= the previous target); raises SimulationDiverged.

        The returned array is new on every call (messages may keep views of it)."""
        row = np.asarray(row, dtype=np.float64)
        fresh = self._row_last is None
        if self._row_last is None:
            self._row_last = row.copy()
            self._t_last = 0.0
        if t < self._t_last:
            raise ScenarioError(f"time {t} s is before the current time {self._t_last} s")
        base = self._k
        k_stop = max(step_count(t, self.dt), base)
        grid = np.arange(base, k_stop + 1) * self.dt
        t0, t1 = self._t_last, t
        if t1 > t0:
            w = np.clip((grid - t0) / (t1 - t0), 0.0, 1.0)[:, None]
            rows = self._row_last * (1.0 - w) + row * w
        else:
            rows = np.broadcast_to(row, (grid.size, N_INPUTS)).copy()
        self._out_time[0] = t - base * self.dt
        out = np.empty((1, N_CHANNELS))
        kernel.advance(self._code, self._kc, self._x, rows, self.dt, 0, k_stop - base,
                       self._out_time, ALL_CHANNELS, out, 0, self._prev_ch, self._status,
                       fresh)
        if self._status[0] != kernel.OK:
            raise _diverged(self.model, int(self._status[0]),
                            int(self._status[1]) + base, self.dt, self._x)
        self._k = base + int(self._status[1])
        self._t_last = t
        self._row_last = row.copy()
        return out[0]
