"""Print ``name==version`` for every distribution installed from a wheel in this Python.

Used by ``make lock`` to write requirements-lock.txt. The ROS wheels also carry
``*.egg-info`` metadata of their inner packages (``rclpy``, ``std_msgs``, ...) that are not
on any index; those have no ``WHEEL`` file and are left out.
"""

from __future__ import annotations

import importlib.metadata

SKIP = {"pip"}


def main() -> int:
    pins: dict[str, str] = {}
    for dist in importlib.metadata.distributions():
        name = dist.metadata["Name"]
        if name and name.lower() not in SKIP and dist.read_text("WHEEL") is not None:
            pins[name.lower()] = f"{name}=={dist.version}"
    for key in sorted(pins):
        print(pins[key])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
