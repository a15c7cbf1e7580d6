"""Pareto filtering and the choice of one compromise solution.

Rule (PAPER-NOTES: "a solution in the central region of the trade-off"): normalise both
objectives to [0, 1] over the front, ``g_i = (f_i - min f_i) / (max f_i - min f_i)`` (an
objective that does not vary on the front is 0 for every point), and choose the point
closest, in the Euclidean sense, to the ideal point (0, 0) of the normalised front. For a
convex front this is its knee. Ties go to the point with the smaller f1 (then f2).
"""

from __future__ import annotations

import numpy as np


def non_dominated_mask(objectives: np.ndarray) -> np.ndarray:
    """True for rows that no other row dominates (minimisation; equal rows both stay)."""
    f = np.atleast_2d(np.asarray(objectives, dtype=np.float64))
    no_worse = np.all(f[:, None, :] <= f[None, :, :], axis=2)  # [j, i]: j no worse than i
    better = np.any(f[:, None, :] < f[None, :, :], axis=2)
    dominated = np.any(no_worse & better, axis=0)
    return np.asarray(~dominated)


def normalised_front(objectives: np.ndarray) -> np.ndarray:
    """Each objective scaled to [0, 1] over the given points."""
    f = np.atleast_2d(np.asarray(objectives, dtype=np.float64))
    low, high = f.min(axis=0), f.max(axis=0)
    span = np.where(high > low, high - low, 1.0)
    return np.asarray((f - low) / span)


def compromise_index(objectives: np.ndarray) -> int:
    """Row of the point closest to the ideal point of the normalised front (see above)."""
    f = np.atleast_2d(np.asarray(objectives, dtype=np.float64))
    if f.shape[0] == 0:
        raise ValueError("an empty front has no compromise solution")
    distance = np.hypot(*normalised_front(f).T)
    order = np.lexsort((f[:, 1], f[:, 0], distance))
    return int(order[0])
