"""Writing a text file safely: the reader finds the old file or the whole new one.

:func:`write_text_file` writes to a temporary file beside the target and moves it into
place (``os.replace``), so a failure part-way leaves no half-written file behind. The
vehicle file and the tyre table file are written with it.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from vehicle_roll_sim.errors import ParameterError


def write_text_file(path: Path | str, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path``, creating its folder; returns the path.

    :class:`ParameterError` names the path when the file cannot be written (the files
    written here are parameter files).
    """
    path = Path(path)
    staging = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        try:
            with staging.open("w", encoding="utf-8") as handle:
                handle.write(text)
            os.replace(staging, path)
        except BaseException:
            with contextlib.suppress(OSError):
                staging.unlink(missing_ok=True)
            raise
    except OSError as err:
        raise ParameterError(f"{path}: cannot write: {err.strerror or err}") from err
    return path
