"""Point the ROS wheels' exported CMake files at this machine's Python and NumPy headers.

The ``ros-*`` wheels are built in a manylinux image; the CMake exports of their
``rosidl_generator_py`` targets name ``/opt/python/cp3XX-cp3XX/include/python3.XX`` and the
NumPy include directory below it. CMake refuses imported targets with missing include
directories, so building ``msg_defs`` against the wheels fails until those paths are
rewritten to ``sysconfig``'s include directory and ``numpy.get_include()``.

Run with the venv's Python: ``python scripts/fix_wheel_cmake.py VENV``. Idempotent. Exits
non-zero, with one line on stderr, when a build-image path remains or a target is missing.
"""

from __future__ import annotations

import re
import sys
import sysconfig
from pathlib import Path

import numpy

_PREFIX = r"/opt/python/cp3\d+-cp3\d+"
_NUMPY_INCLUDE = re.compile(_PREFIX + r"/lib/python3\.\d+/site-packages/numpy/_core/include")
_PYTHON_INCLUDE = re.compile(_PREFIX + r"/include/python3\.\d+")
_ANY_BUILD_PATH = re.compile(_PREFIX + r"[^\";\s]*")


def cmake_files(venv: Path) -> list[Path]:
    roots = [venv / "share", venv / "lib" / "cmake", venv / "lib64" / "cmake"]
    return sorted(p for root in roots if root.is_dir() for p in root.rglob("*.cmake"))


def fix(venv: Path) -> int:
    python_include = sysconfig.get_paths()["include"]
    numpy_include = numpy.get_include()
    for needed, what in ((Path(python_include) / "Python.h", "Python headers"),
                         (Path(numpy_include) / "numpy", "NumPy headers")):
        if not needed.exists():
            raise SystemExit(f"fix_wheel_cmake: {what} not found at {needed.parent}")
    changed = 0
    leftovers: list[str] = []
    for path in cmake_files(venv):
        text = path.read_text(encoding="utf-8")
        if "/opt/python/" not in text:
            continue
        new = _NUMPY_INCLUDE.sub(numpy_include, text)
        new = _PYTHON_INCLUDE.sub(python_include, new)
        if new != text:
            path.write_text(new, encoding="utf-8")
            changed += 1
        leftovers += [f"{path}: {m.group(0)}" for m in _ANY_BUILD_PATH.finditer(new)]
    if leftovers:
        raise SystemExit(f"fix_wheel_cmake: unhandled build-image path {leftovers[0]}")
    return changed


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        sys.stderr.write("usage: fix_wheel_cmake.py VENV\n")
        return 2
    changed = fix(Path(argv[0]))
    print(f"fix_wheel_cmake: rewrote {changed} CMake file(s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
