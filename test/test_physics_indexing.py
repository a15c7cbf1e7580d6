"""indexing.at: the kernel's table reads without the negative-index wrap."""

from __future__ import annotations

import numba as nb
import numpy as np

from vehicle_roll_sim.physics.indexing import at


@nb.njit(cache=False)
def _read(a: np.ndarray, i: int) -> float:
    return at(a, i)


def test_at_reads_the_element_of_any_layout() -> None:
    a = np.arange(10.0)
    assert _read(a, 3) == 3.0
    assert _read(a[::2], 3) == 6.0  # strided
    column = np.asfortranarray(np.arange(12.0).reshape(3, 4))[:, 1]
    assert _read(column, 2) == 9.0
    frozen = a.copy()
    frozen.flags.writeable = False
    assert _read(frozen, 7) == 7.0  # read-only, as the kernel gets its coefficients
