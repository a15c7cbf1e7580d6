"""How the benchmarks time things, and how fast the machine is while they run.

Every benchmark warms up first (numba compilation or cache loading is not measured) and
repeats its timed part, reporting the best of the repeats (the least disturbed by the
other processes of a shared machine). Comparisons (``ratio_vs_commonroad_mb``) take the
same number of repeats for both sides.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def wall_time(run: Callable[[], object]) -> float:
    """Seconds of one call of ``run``."""
    started = time.perf_counter()
    run()
    return time.perf_counter() - started


def best_of(repeats: int, run: Callable[[], object]) -> float:
    """The shortest wall time of ``repeats`` calls of ``run`` (at least one)."""
    return min(wall_time(run) for _ in range(max(1, repeats)))


def bench_machine_reference(*, repeats: int = 9) -> dict[str, float]:
    """How fast this machine runs plain Python right now: ns per iteration of a
    ``for`` loop that adds integers (about 60-80 ns on an idle 2 GHz Xeon core). A shared
    VM's speed changes with its host's load; this number lets runs on different days be
    compared (every other number here scales with it, roughly)."""
    def once() -> None:
        total = 0
        for i in range(2_000_000):
            total += i

    times = [wall_time(once) for _ in range(max(1, repeats))]
    # the median, not the best: this is the machine's speed during the run, the
    # context every other (best-of) number was taken in
    return {"machine_python_loop_ns": float(np.median(times)) / 2_000_000 * 1e9,
            "machine_python_loop_best_ns": min(times) / 2_000_000 * 1e9}
