"""Matplotlib figures (Agg backend: files only, no display needed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def plot_roll(
    path: Path | str,
    curves: Sequence[tuple[str, np.ndarray, np.ndarray, np.ndarray]],
    *,
    title: str,
    window_start: float | None = None,
) -> Path:
    """Roll angle (deg) and roll rate (deg/s) against time, one line per curve.

    ``curves`` holds (label, time s, roll angle rad, roll rate rad/s). A shaded band marks
    the part before ``window_start`` that a comparison ignores.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig, (ax_angle, ax_rate) = plt.subplots(2, 1, figsize=(8.0, 6.0), sharex=True)
    for label, time, angle, rate in curves:
        ax_angle.plot(time, np.degrees(angle), label=label, linewidth=1.2)
        ax_rate.plot(time, np.degrees(rate), label=label, linewidth=1.2)
    for ax in (ax_angle, ax_rate):
        ax.grid(True, alpha=0.3)
        if window_start:
            ax.axvspan(0.0, window_start, color="0.9", zorder=0)
    ax_angle.set_ylabel("roll angle [deg]")
    ax_rate.set_ylabel("roll rate [deg/s]")
    ax_rate.set_xlabel("time [s]")
    ax_angle.set_title(title)
    ax_angle.legend(loc="best", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path

