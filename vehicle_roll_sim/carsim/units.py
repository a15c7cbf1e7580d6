"""CarSim unit strings and their conversion to SI units (angles in radians).

CarSim labels units with short strings such as ``deg``, ``deg/s``, ``km/h``, ``g``, ``mm``,
``N-m/deg`` or ``kg-m2``. A label is read as a product of factors: the part before the first
``/`` is the numerator, every later ``/``-separated part is a denominator, factors inside a
part are joined by ``-`` and may carry an integer power (``m2``, ``s2``, ``mm3``). Each
factor is looked up in :data:`UNIT_FACTORS`, giving an SI scale factor and a dimension
(exponents of length, mass, time and angle). Angles are a dimension of their own so that a
roll angle in ``km/h`` is refused. ``g`` is the standard gravity acceleration (CarSim writes
accelerations in g), never the gram.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

# Dimension vector: exponents of (length, mass, time, angle).
Dimension = tuple[int, int, int, int]

DIMENSIONLESS: Dimension = (0, 0, 0, 0)
LENGTH: Dimension = (1, 0, 0, 0)
ANGLE: Dimension = (0, 0, 0, 1)
ANGULAR_RATE: Dimension = (0, 0, -1, 1)
ANGULAR_ACCELERATION: Dimension = (0, 0, -2, 1)
SPEED: Dimension = (1, 0, -1, 0)
ACCELERATION: Dimension = (1, 0, -2, 0)
TIME: Dimension = (0, 0, 1, 0)

STANDARD_GRAVITY = 9.80665  # m/s^2

DIMENSION_NAMES: dict[Dimension, str] = {
    DIMENSIONLESS: "dimensionless",
    LENGTH: "length",
    ANGLE: "angle",
    ANGULAR_RATE: "angular rate",
    ANGULAR_ACCELERATION: "angular acceleration",
    SPEED: "speed",
    ACCELERATION: "acceleration",
    TIME: "time",
}

# Examples of accepted unit strings per dimension (for error messages and the docs).
KNOWN_UNITS: dict[Dimension, tuple[str, ...]] = {
    ANGLE: ("deg", "Degrees", "rad", "rev"),
    ANGULAR_RATE: ("deg/s", "rad/s", "rpm", "rev/s"),
    ANGULAR_ACCELERATION: ("deg/s2", "rad/s2"),
    SPEED: ("km/h", "m/s", "mph", "mi/h", "ft/s"),
    ACCELERATION: ("g", "m/s2", "ft/s2"),
    LENGTH: ("m", "mm", "cm", "km", "in", "ft"),
    TIME: ("s", "ms", "min", "h"),
    DIMENSIONLESS: ("-", "1", "%"),
}

_DEG = math.pi / 180.0

# factor name -> (SI scale factor, dimension)
UNIT_FACTORS: dict[str, tuple[float, Dimension]] = {
    # length
    "m": (1.0, LENGTH),
    "mm": (1e-3, LENGTH),
    "cm": (1e-2, LENGTH),
    "km": (1e3, LENGTH),
    "in": (0.0254, LENGTH),
    "ft": (0.3048, LENGTH),
    "mi": (1609.344, LENGTH),
    # mass
    "kg": (1.0, (0, 1, 0, 0)),
    "t": (1e3, (0, 1, 0, 0)),
    "lbm": (0.45359237, (0, 1, 0, 0)),
    # time
    "s": (1.0, TIME),
    "sec": (1.0, TIME),
    "ms": (1e-3, TIME),
    "min": (60.0, TIME),
    "h": (3600.0, TIME),
    "hr": (3600.0, TIME),
    # angle
    "rad": (1.0, ANGLE),
    "deg": (_DEG, ANGLE),
    "degrees": (_DEG, ANGLE),
    "degree": (_DEG, ANGLE),
    "rev": (2.0 * math.pi, ANGLE),
    # compound shorthands
    "rpm": (2.0 * math.pi / 60.0, ANGULAR_RATE),
    "mph": (1609.344 / 3600.0, SPEED),
    "kph": (1.0 / 3.6, SPEED),
    "g": (STANDARD_GRAVITY, ACCELERATION),
    "g's": (STANDARD_GRAVITY, ACCELERATION),
    "gs": (STANDARD_GRAVITY, ACCELERATION),
    # force, moment helpers
    "n": (1.0, (1, 1, -2, 0)),
    "kn": (1e3, (1, 1, -2, 0)),
    "lbf": (4.4482216152605, (1, 1, -2, 0)),
    "pa": (1.0, (-1, 1, -2, 0)),
    "kpa": (1e3, (-1, 1, -2, 0)),
    "mpa": (1e6, (-1, 1, -2, 0)),
    "w": (1.0, (2, 1, -3, 0)),
    "kw": (1e3, (2, 1, -3, 0)),
    # dimensionless
    "-": (1.0, DIMENSIONLESS),
    "1": (1.0, DIMENSIONLESS),
    "%": (0.01, DIMENSIONLESS),
}

_FACTOR_RE = re.compile(r"^(?P<name>[a-z%'\-1]+?)(?P<power>[2-4])?$")


class UnitError(ValueError):
    """A unit string cannot be read (unknown factor or malformed)."""


@dataclass(frozen=True)
class Unit:
    """A parsed unit: multiply a value by ``factor`` to get SI (radians for angles)."""

    label: str
    factor: float
    dimension: Dimension

    @property
    def dimension_name(self) -> str:
        return DIMENSION_NAMES.get(self.dimension, str(self.dimension))


def _factor(token: str, label: str) -> tuple[float, Dimension]:
    key = token.strip().lower()
    if key in UNIT_FACTORS:
        return UNIT_FACTORS[key]
    match = _FACTOR_RE.match(key)
    if match and match.group("power") and match.group("name") in UNIT_FACTORS:
        scale, dim = UNIT_FACTORS[match.group("name")]
        power = int(match.group("power"))
        return scale**power, (dim[0] * power, dim[1] * power, dim[2] * power, dim[3] * power)
    raise UnitError(f"unknown unit factor {token!r} in {label!r}")


def parse_unit(label: str) -> Unit:
    """Read a CarSim unit label such as ``deg/s``, ``N-m/deg`` or ``kg-m2``.

    Raises :class:`UnitError` for anything not built from :data:`UNIT_FACTORS`.
    """
    text = label.strip()
    if not text:
        raise UnitError("empty unit")
    key = text.lower()
    if key in UNIT_FACTORS:  # whole-label match first: "-", "g's", "%"
        scale, dim = UNIT_FACTORS[key]
        return Unit(text, scale, dim)
    if key.startswith("(") and key.endswith(")"):
        return parse_unit(text[1:-1])
    parts = key.split("/")
    if any(not part for part in parts):
        raise UnitError(f"malformed unit {label!r}")
    factor = 1.0
    dims = [0, 0, 0, 0]
    for index, part in enumerate(parts):
        sign = 1 if index == 0 else -1
        tokens = [part] if part in UNIT_FACTORS else part.split("-")
        for token in tokens:
            if not token:
                raise UnitError(f"malformed unit {label!r}")
            if token == "1" and index == 0:
                continue
            scale, dim = _factor(token, label)
            factor = factor * scale if sign > 0 else factor / scale
            for axis in range(4):
                dims[axis] += sign * dim[axis]
    dimension: Dimension = (dims[0], dims[1], dims[2], dims[3])
    return Unit(text, factor, dimension)


def known_units_text(dimension: Dimension) -> str:
    """Comma-separated examples of accepted units for a dimension (for messages)."""
    examples = KNOWN_UNITS.get(dimension)
    if examples is None:
        return "any CarSim unit built from " + ", ".join(sorted(UNIT_FACTORS))
    return ", ".join(examples)
