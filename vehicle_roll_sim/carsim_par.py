"""CarSim parameter files (``*_echo.par``, ``Run_all.par``) to vehicle parameters in SI units.

A CarSim Parsfile is a list of keyword lines ``KEYWORD value ; unit ! comment``. Keywords of
one axle or wheel carry an index, ``L_TRACK(1)`` (axle 1) or ``FS_COMP_COEFFICIENT(1,2)``
(axle 1, side 2 = right). Configurable functions are given as a ``_CONSTANT``, a
``_COEFFICIENT`` (a slope, its unit in the comment: ``(N/mm)``) or a ``_TABLE`` followed by
rows ``x, y`` up to ``ENDTABLE`` (column units in the comment line ``! 1D table: col 1 =
... (mm), col 2 = ... (N)`` just above). The echo file also lists values that CarSim
calculated as comments: ``! KA_ROLL(1) 1045.06 ; N-m/deg ! CALC -- ...``.

The expanded input file ``Run_all.par`` has the same keywords without indices; the
current ``IAXLE`` and ``ISIDE`` set the index, and its numbers are in CarSim's default
units unless a ``REDEFINE_UNITS`` line has changed a unit type before them.

:func:`read_par` parses either kind into a :class:`ParFile`; :func:`vehicle_parameters`
reduces it to our parameter names (see ``docs/carsim.md`` for every rule) and
:func:`write_vehicle_file` writes the result as a ROS parameter file.
"""

from __future__ import annotations

import ast
import functools
import math
import operator
import re
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from vehicle_roll_sim.carsim.units import Dimension, UnitError, parse_unit
from vehicle_roll_sim.errors import CarsimError, ParameterError
from vehicle_roll_sim.physics.params import SIM_NODE_KEY

# --------------------------------------------------------------------------------- parsing

TABLE_METHODS = frozenset(
    {
        "SPLINE",
        "LINEAR",
        "STEP",
        "FLAT",
        "SPLINE_FLAT",
        "LINEAR_FLAT",
        "SPLINE_LOOP",
        "LINEAR_LOOP",
        "SPLINE_EXTRAPOLATE",
        "LINEAR_EXTRAPOLATE",
        "CARPET",
    }
)

# Number of indices of the keywords read here when Run_all.par gives them without one
# (1 = axle from IAXLE, 2 = axle and side from IAXLE, ISIDE). Keyword families of
# configurable functions (prefix before _COEFFICIENT/_TABLE/_GAIN/...) are listed once.
_AXLE_KEYWORDS = frozenset(
    {
        "L_TRACK",
        "LX_AXLE",
        "M_US_AXLE",
        "DAUX",
        "L_SPRINGS",
        "L_DAMPERS",
        "MX_AUX",
        "RACK_TRAVEL",
        "GEAR_ROT",
        "OPT_RACK",
    }
)
_WHEEL_KEYWORDS = frozenset(
    {
        "M_US_IND",
        "M_US_STR",
        "M_TIRE",
        "R0",
        "RRE",
        "FS_COMP",
        "FS_EXT",
        "CMP_SPR_SEAT",
        "CMP_DAMP",
        "FD",
        "FZ_TIRE",
        "RACK_KIN",
        "STEER_KIN",
        "SUSP_LAT",
        "CAMBER",
    }
)
_FUNCTION_SUFFIXES = (
    "_FSTATIC_CONSTANT",
    "_FSTATIC_COEFFICIENT",
    "_FSTATIC_TABLE",
    "_COEFFICIENT",
    "_TABLE",
    "_CONSTANT",
    "_GAIN",
    "_OFFSET",
    "_COMBINE",
)
# Input scale keywords that do not scale the 1D input (other-side jounce, static load).
_OTHER_INPUT_PREFIXES = ("JNC2", "FSTATIC")
_SCALE_START_RE = re.compile(r"^[A-Z0-9]+(?:_[A-Z0-9]+)*?_(SCALE|START)_(?P<family>[A-Z0-9_]+)$")

# CarSim's default unit labels for the unit types of the keywords read here, used for
# Run_all.par (which writes no units) unless REDEFINE_UNITS changed them.
_DEFAULT_TYPE_LABELS: dict[str, str] = {
    "MM": "mm",
    "KG": "kg",
    "KG-M2": "kg-m2",
    "N": "N",
    "N-M": "N-m",
    "DEG": "deg",
    "MM/S": "mm/s",
    "N-M-S/DEG": "N-m-s/deg",
    "-": "-",
}
# keyword (or family) -> unit type of the value; for functions: (x type, y type)
_VALUE_TYPES: dict[str, str] = {
    "M_SU": "KG",
    "IXX_SU": "KG-M2",
    "IYY_SU": "KG-M2",
    "IZZ_SU": "KG-M2",
    "H_CG_SU": "MM",
    "LX_CG_SU": "MM",
    "L_TRACK": "MM",
    "LX_AXLE": "MM",
    "M_US_IND": "KG",
    "M_US_STR": "KG",
    "M_US_AXLE": "KG",
    "M_US": "KG",
    "M_TIRE": "KG",
    "R0": "MM",
    "RRE": "MM",
    "L_SPRINGS": "MM",
    "L_DAMPERS": "MM",
    "DAUX": "N-M-S/DEG",
    "KA_ROLL": "N-M/DEG",
    "CMP_DESIGN": "MM",
    "FZ_STATIC": "N",
    "FS_STATIC": "N",
}
_FUNCTION_TYPES: dict[str, tuple[str, str]] = {
    "FS_COMP": ("MM", "N"),
    "FS_EXT": ("MM", "N"),
    "CMP_SPR_SEAT": ("MM", "MM"),
    "CMP_DAMP": ("MM", "MM"),
    "FD": ("MM/S", "N"),
    "FZ_TIRE": ("MM", "N"),
    "MX_AUX": ("DEG", "N-M"),
    "RACK_TRAVEL": ("DEG", "MM"),
    "RACK_KIN": ("MM", "DEG"),
    "GEAR_ROT": ("DEG", "DEG"),
    "STEER_KIN": ("DEG", "DEG"),
    "SUSP_LAT": ("MM", "MM"),
    "CAMBER": ("MM", "DEG"),
}

_KEYWORD_RE = re.compile(
    r"^(?P<name>[A-Za-z_*][A-Za-z0-9_]*)(?:\((?P<index>[0-9 ,]*)\))?(?:\s+(?P<rest>.*))?$"
)
_CALC_RE = re.compile(
    r"^!\s*(?P<name>[A-Za-z_][A-Za-z0-9_]*)(?:\((?P<index>[0-9 ,]*)\))?\s+(?P<value>\S+)"
    r"\s*(?:;\s*(?P<unit>[^!]*?))?\s*!\s*CALC\b(?P<comment>.*)$"
)
_TABLE_HEADER_RE = re.compile(r"^!\s*1D table:\s*(?P<cols>.*)$", re.IGNORECASE)
_TABLE_COLUMN_RE = re.compile(r"col\s*(?P<n>\d+)\s*=\s*.*?\((?P<unit>[^()]*)\)\s*(?:,|$)")
_PAREN_RE = re.compile(r"\(([^()]{1,24})\)")
_VEHICLE_LOG_RE = re.compile(
    r"Used Dataset:\s*Vehicle:\s*Assembly;\s*(?:\{[^}]*\}\s*)?(?P<name>.+)$"
)


@dataclass(frozen=True)
class ParEntry:
    """One keyword assignment (the last one wins when a keyword is set twice)."""

    name: str  # upper case, without index
    index: tuple[int, ...]
    text: str  # the value as written
    value: float | None  # None when not a number (e.g. MULTIPLY)
    unit: str | None  # unit as resolved when parsed (None: not known)
    unit_source: str  # "file" (after ';'), "comment", "default", "none"
    comment: str
    line: int
    calculated: bool = False  # a "! KEY value ; unit ! CALC" line of an echo file

    @property
    def keyword(self) -> str:
        return keyword_text(self.name, self.index)


@dataclass(frozen=True)
class ParTable:
    """A 1D table: ``rows`` is (k, m) with k >= 1, or None when it could not be read."""

    name: str
    index: tuple[int, ...]
    method: str
    rows: np.ndarray | None
    column_units: tuple[str | None, ...]
    unit_source: str
    line: int
    problem: str = ""

    @property
    def keyword(self) -> str:
        return keyword_text(self.name, self.index)


@dataclass
class ParFile:
    """A parsed Parsfile."""

    path: Path
    entries: dict[tuple[str, tuple[int, ...]], ParEntry] = field(default_factory=dict)
    calculated: dict[tuple[str, tuple[int, ...]], ParEntry] = field(default_factory=dict)
    tables: dict[tuple[str, tuple[int, ...]], ParTable] = field(default_factory=dict)
    title: str | None = None
    vehicle: str | None = None
    redefined_units: dict[str, str] = field(default_factory=dict)
    expanded: bool = False  # True for Run_all.par style (indices from IAXLE/ISIDE)

    def get(self, name: str, *index: int) -> ParEntry | None:
        return self.entries.get((name, tuple(index)))

    def calc(self, name: str, *index: int) -> ParEntry | None:
        return self.calculated.get((name, tuple(index)))

    def table(self, name: str, *index: int) -> ParTable | None:
        return self.tables.get((name, tuple(index)))

    def find_scale(self, family: str, index: tuple[int, ...]) -> list[ParEntry]:
        """The ``*_SCALE_<family>`` entries (input scale factors) of a configurable function."""
        found = []
        for (name, idx), entry in self.entries.items():
            if idx != index:
                continue
            match = _SCALE_START_RE.match(name)
            if (
                match
                and match.group(1) == "SCALE"
                and match.group("family") == family
                and not name.startswith(_OTHER_INPUT_PREFIXES)
            ):
                found.append(entry)
        return found


def entry_key(entry: ParEntry) -> tuple[str, tuple[int, ...]]:
    return (entry.name, entry.index)


def keyword_text(name: str, index: tuple[int, ...]) -> str:
    return f"{name}({','.join(str(i) for i in index)})" if index else name


_BINARY: dict[type[ast.operator], Callable[[float, float], float]] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Div: operator.truediv,
}


def evaluate_number(text: str) -> float | None:
    """A number or a plain arithmetic expression of numbers (``44.12/360``); else None."""
    text = text.strip()
    if not text or len(text) > 80:
        return None
    try:
        value = float(text)
    except ValueError:
        pass
    else:
        return value if math.isfinite(value) else None
    if not re.fullmatch(r"[0-9eE.+\-*/() ]+", text):
        return None
    try:
        tree = ast.parse(text, mode="eval")
        result = _evaluate(tree.body)
    except (SyntaxError, ValueError, ZeroDivisionError, OverflowError, RecursionError, MemoryError):
        return None
    return result if math.isfinite(result) else None


def _evaluate(node: ast.expr) -> float:
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        if isinstance(node.value, bool):
            raise ValueError("bool")
        return float(node.value)
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
        value = _evaluate(node.operand)
        return -value if isinstance(node.op, ast.USub) else value
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        return _BINARY[type(node.op)](_evaluate(node.left), _evaluate(node.right))
    raise ValueError("not arithmetic")


def _family(name: str) -> str:
    for suffix in _FUNCTION_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[: -len(suffix)]
    match = _SCALE_START_RE.match(name)
    if match:
        return match.group("family")
    return name


def _implied_index(name: str, axle: int, side: int) -> tuple[int, ...]:
    family = _family(name)
    if family in _WHEEL_KEYWORDS:
        return (axle, side)
    if family in _AXLE_KEYWORDS:
        return (axle,)
    return ()


class _Parser:
    def __init__(self, path: Path) -> None:
        self.par = ParFile(path)
        self.axle = 1
        self.side = 1
        self.type_labels = dict(_DEFAULT_TYPE_LABELS)
        self.last_entry_key: tuple[str, tuple[int, ...]] | None = None
        self.last_comment_lines: list[str] = []
        self.table_header_units: tuple[str | None, ...] | None = None

    # unit helpers ------------------------------------------------------------------
    def _type_label(self, unit_type: str) -> str:
        return self.type_labels.get(
            unit_type, _DEFAULT_TYPE_LABELS.get(unit_type, unit_type.lower())
        )

    def _default_value_unit(self, name: str) -> str | None:
        if name in _VALUE_TYPES:
            return self._type_label(_VALUE_TYPES[name])
        family = _family(name)
        if family in _FUNCTION_TYPES and name.endswith("_COEFFICIENT"):
            x_type, y_type = _FUNCTION_TYPES[family]
            return f"{self._type_label(y_type)}/{self._type_label(x_type)}"
        return None

    def _default_table_units(self, name: str) -> tuple[str | None, ...]:
        family = _family(name)
        if family in _FUNCTION_TYPES:
            x_type, y_type = _FUNCTION_TYPES[family]
            return (self._type_label(x_type), self._type_label(y_type))
        return ()

    # ------------------------------------------------------------------------------
    def _finish_comment(self) -> None:
        """Attach collected continuation comment lines to the last entry."""
        key = self.last_entry_key
        lines, self.last_comment_lines = self.last_comment_lines, []
        entry = self.par.entries.get(key) if key is not None else None
        if entry is None or not lines:
            return
        comment = " ".join([entry.comment, *lines]).strip()
        unit, source = entry.unit, entry.unit_source
        if source in ("default", "none"):
            found = _unit_in_comment(comment)
            if found is not None:
                unit, source = found, "comment"
        self.par.entries[entry_key(entry)] = replace(
            entry, unit=unit, unit_source=source, comment=comment
        )

    def parse(self, text: str) -> ParFile:
        lines = text.splitlines()
        number = 0
        total = len(lines)
        while number < total:
            raw = lines[number]
            number += 1
            stripped = raw.strip()
            if not stripped:
                self._finish_comment()
                self.last_entry_key = None
                self.table_header_units = None
                continue
            if stripped.startswith("!"):
                if raw[:1].isspace() and self.last_entry_key is not None:
                    self.last_comment_lines.append(stripped.lstrip("!").strip())
                    continue
                self._finish_comment()
                self.last_entry_key = None
                self._comment_line(stripped, number)
                continue
            self._finish_comment()
            self.last_entry_key = None
            if stripped.startswith("#"):
                continue
            number = self._keyword_line(stripped, number, lines)
        self._finish_comment()
        return self.par

    def _comment_line(self, stripped: str, number: int) -> None:
        calc = _CALC_RE.match(stripped)
        if calc:
            name = calc.group("name").upper()
            index = _index_tuple(calc.group("index"))
            text = calc.group("value")
            unit = (calc.group("unit") or "").strip() or None
            self.par.calculated[(name, index)] = ParEntry(
                name,
                index,
                text,
                evaluate_number(text),
                unit,
                "file" if unit else "none",
                calc.group("comment").strip(" -"),
                number,
                calculated=True,
            )
            return
        header = _TABLE_HEADER_RE.match(stripped)
        if header:
            units: dict[int, str] = {}
            for column in _TABLE_COLUMN_RE.finditer(header.group("cols")):
                units[int(column.group("n"))] = column.group("unit").strip()
            if units:
                count = max(units)
                self.table_header_units = tuple(units.get(i) for i in range(1, count + 1))

    def _keyword_line(self, stripped: str, number: int, lines: list[str]) -> int:
        match = _KEYWORD_RE.match(stripped)
        if not match:
            return number
        name = match.group("name").upper()
        rest = match.group("rest") or ""
        comment = ""
        if "!" in rest:
            rest, comment = rest.split("!", 1)
        unit_text: str | None = None
        if ";" in rest:
            rest, unit_text = rest.split(";", 1)
            unit_text = unit_text.strip() or None
        value_text = rest.strip()
        explicit_index = match.group("index")
        if explicit_index is not None:
            index = _index_tuple(explicit_index)
        else:
            index = _implied_index(name, self.axle, self.side)
            if index:
                self.par.expanded = True

        if name in ("IAXLE", "ISIDE"):
            value = evaluate_number(value_text)
            if value is not None and value.is_integer() and 1 <= value <= 99:
                if name == "IAXLE":
                    self.axle = int(value)
                else:
                    self.side = int(value)
            return number
        if name == "REDEFINE_UNITS":
            parts = value_text.split()
            if len(parts) >= 2:
                self.type_labels[parts[0].upper()] = parts[1]
                self.par.redefined_units[parts[0].upper()] = parts[1]
            return number
        if name in ("TITLE", "DATASET_TITLE") and value_text:
            if name == "TITLE" or self.par.title is None:
                self.par.title = value_text
            return number
        if name == "LOG_ENTRY":
            log_match = _VEHICLE_LOG_RE.search(stripped)
            if log_match:
                self.par.vehicle = log_match.group("name").strip()
            return number

        first = value_text.split()[0].upper() if value_text else ""
        if first in TABLE_METHODS and (name.endswith("_TABLE") or name.endswith("_CARPET")):
            return self._table(name, index, first, number, lines)
        self.table_header_units = None

        value = evaluate_number(value_text)
        if unit_text is not None:
            unit: str | None = unit_text
            source = "file"
        else:
            found = _unit_in_comment(comment)
            if found is not None:
                unit, source = found, "comment"
            else:
                unit = self._default_value_unit(name)
                source = "default" if unit is not None else "none"
        key = (name, index)
        self.par.entries[key] = ParEntry(
            name, index, value_text, value, unit, source, comment.strip(), number
        )
        self.last_entry_key = key
        return number

    def _table(
        self, name: str, index: tuple[int, ...], method: str, start: int, lines: list[str]
    ) -> int:
        rows: list[list[float]] = []
        problem = ""
        number = start
        closed = False
        while number < len(lines):
            row_text = lines[number].strip()
            number += 1
            if not row_text:
                continue
            if row_text.upper().startswith("ENDTABLE"):
                closed = True
                break
            if row_text.startswith("!"):
                continue
            cells = [c for c in re.split(r"[,\s]+", row_text) if c]
            values = [evaluate_number(c) for c in cells]
            if not cells or any(v is None for v in values):
                # not a table row: the table ended without ENDTABLE
                problem = problem or f"line {number}: not a table row: {row_text[:40]!r}"
                number -= 1
                break
            rows.append([v for v in values if v is not None])
        if not closed and not problem:
            problem = f"no ENDTABLE after line {start}"
        array: np.ndarray | None = None
        if rows and len({len(r) for r in rows}) == 1 and len(rows[0]) >= 2:
            array = np.asarray(rows, dtype=np.float64)
        elif not problem:
            problem = "rows of different lengths" if rows else "no rows"
        if self.table_header_units is not None:
            units, source = self.table_header_units, "comment"
        else:
            units = self._default_table_units(name)
            source = "default" if units else "none"
        self.table_header_units = None
        self.par.tables[(name, index)] = ParTable(
            name, index, method, array, units, source, start, problem
        )
        return number


def _index_tuple(text: str | None) -> tuple[int, ...]:
    if not text:
        return ()
    parts = [p for p in re.split(r"[ ,]+", text.strip()) if p]
    try:
        return tuple(int(p) for p in parts)
    except ValueError:
        return ()


def _unit_in_comment(comment: str) -> str | None:
    for candidate in _PAREN_RE.findall(comment):
        text = candidate.strip()
        if not text or " " in text:
            continue
        try:
            parse_unit(text)
        except UnitError:
            continue
        return text
    return None


def parse_par_text(text: str, *, path: Path | str = "<text>") -> ParFile:
    """Parse the text of a Parsfile (echo or expanded)."""
    return _Parser(Path(path)).parse(text)


def read_par(path: Path | str) -> ParFile:
    """Read and parse a ``*_echo.par`` or ``Run_all.par`` file."""
    path = Path(path)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise CarsimError(f"{path}: cannot read: {err.strerror or err}") from err
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        text = data.decode("latin-1")
    return parse_par_text(text, path=path)


def find_par_file(folder: Path | str, *, stem: str | None = None) -> Path | None:
    """The Parsfile of a run folder: ``<stem>_echo.par``, else the only ``*_echo.par``,
    else ``Run_all.par``; None when there is none."""
    folder = Path(folder)
    if stem:
        candidate = folder / f"{stem}_echo.par"
        if candidate.is_file():
            return candidate
    echoes = sorted(p for p in folder.glob("*_echo.par") if p.is_file())
    if len(echoes) == 1:
        return echoes[0]
    for preferred in ("LastRun_echo.par", "Run_echo.par"):
        if (folder / preferred).is_file():
            return folder / preferred
    run_all = folder / "Run_all.par"
    if run_all.is_file():
        return run_all
    return echoes[0] if echoes else None


def vehicle_name_from_folder(folder: Path | str) -> str | None:
    """The vehicle assembly name from a ``Run_all.par`` in the folder (echo files lack it)."""
    run_all = Path(folder) / "Run_all.par"
    if not run_all.is_file():
        return None
    name: str | None = None
    try:
        with run_all.open(encoding="latin-1") as handle:
            for line in handle:
                if "Vehicle: Assembly" in line and line.startswith("LOG_ENTRY"):
                    found = _VEHICLE_LOG_RE.search(line.strip())
                    if found:
                        name = found.group("name").strip()
    except OSError:
        return None
    return name


# ------------------------------------------------------------------------ reduction rules

MASS: Dimension = (0, 1, 0, 0)
LENGTH: Dimension = (1, 0, 0, 0)
INERTIA: Dimension = (2, 1, 0, 0)
FORCE: Dimension = (1, 1, -2, 0)
MOMENT: Dimension = (2, 1, -2, 0)
ANGLE: Dimension = (0, 0, 0, 1)
SPEED: Dimension = (1, 0, -1, 0)
RATIO: Dimension = (0, 0, 0, 0)
STIFFNESS: Dimension = (0, 1, -2, 0)  # N/m
DAMPING: Dimension = (0, 1, -1, 0)  # N s/m
ROLL_STIFFNESS: Dimension = (2, 1, -2, -1)  # N m/rad
ROLL_DAMPING: Dimension = (2, 1, -1, -1)  # N m s/rad

DAMPER_WINDOW = 0.5  # m/s: damper tables are linearised over +-0.5 m/s
DAMPER_GRID_POINTS = 201
AUX_ROLL_WINDOW = math.radians(3.0)  # rad: anti-roll tables linearised over +-3 deg
SPRING_WINDOW = 0.05  # m: spring tables fitted over +-50 mm around the design compression
KINEMATICS_WINDOW = 0.010  # m: jounce tables (camber, lateral) fitted over +-10 mm
STEERING_WINDOW_RACK = 0.005  # m of rack travel around centre
STEERING_WINDOW_ANGLE = math.radians(5.0)  # rad of pitman arm angle around centre

CORNERS: tuple[tuple[str, tuple[int, int]], ...] = (
    ("fl", (1, 1)),
    ("fr", (1, 2)),
    ("rl", (2, 1)),
    ("rr", (2, 2)),
)
AXLES: tuple[tuple[str, int], ...] = (("front", 1), ("rear", 2))


@dataclass(frozen=True)
class CarsimVehicle:
    """Vehicle parameters (our names, SI) read from a Parsfile, with provenance per name."""

    parameters: dict[str, float]
    provenance: dict[str, dict[str, Any]]
    source: Path
    title: str | None = None
    vehicle: str | None = None


class _Missing(Exception):
    """A keyword a rule needs is not in the file (the parameter is left out)."""


@dataclass
class _Quantity:
    value: float  # SI
    inputs: list[dict[str, Any]]


class _Reducer:
    def __init__(self, par: ParFile) -> None:
        self.par = par

    # ---------------------------------------------------------------- conversion
    def _convert(
        self, value: float, unit: str | None, dim: Dimension, where: str, line: int
    ) -> float:
        if unit is None and dim == RATIO:
            return value
        if unit is None:
            raise CarsimError(f"{self.par.path}: line {line}: {where}: no unit given or known")
        try:
            parsed = parse_unit(unit)
        except UnitError as err:
            raise CarsimError(
                f"{self.par.path}: line {line}: {where}: unknown unit {unit!r} ({err})"
            ) from err
        if parsed.dimension != dim:
            raise CarsimError(
                f"{self.par.path}: line {line}: {where}: unit {unit!r} has dimension "
                f"{parsed.dimension_name}, expected {_dimension_text(dim)}"
            )
        return value * parsed.factor

    def _record(self, entry: ParEntry) -> dict[str, Any]:
        return {
            "keyword": entry.keyword,
            "raw_value": entry.text,
            "unit": entry.unit,
            "unit_source": entry.unit_source,
            "line": entry.line,
            **({"calculated": True} if entry.calculated else {}),
        }

    def scalar(
        self, name: str, index: tuple[int, ...], dim: Dimension, *, calc: bool = False
    ) -> _Quantity:
        entry = self.par.calc(name, *index) if calc else self.par.get(name, *index)
        if entry is None or entry.value is None:
            raise _Missing(keyword_text(name, index))
        value = self._convert(entry.value, entry.unit, dim, entry.keyword, entry.line)
        return _Quantity(value, [self._record(entry)])

    def optional(
        self, name: str, index: tuple[int, ...], dim: Dimension, default: float
    ) -> _Quantity:
        try:
            return self.scalar(name, index, dim)
        except _Missing:
            return _Quantity(default, [])

    def table(
        self, name: str, index: tuple[int, ...], x_dim: Dimension, y_dim: Dimension
    ) -> tuple[np.ndarray, np.ndarray, dict[str, Any]]:
        table = self.par.table(name, *index)
        if table is None:
            raise _Missing(keyword_text(name, index))
        if table.rows is None or table.rows.shape[1] < 2 or table.rows.shape[0] < 2:
            raise CarsimError(
                f"{self.par.path}: line {table.line}: {table.keyword}: cannot use this table "
                f"({table.problem or 'fewer than two rows'})"
            )
        units = table.column_units
        x_unit = units[0] if len(units) > 0 else None
        y_unit = units[1] if len(units) > 1 else None
        x = self._convert_array(
            table.rows[:, 0], x_unit, x_dim, f"{table.keyword} column 1", table.line
        )
        y = self._convert_array(
            table.rows[:, 1], y_unit, y_dim, f"{table.keyword} column 2", table.line
        )
        order = np.argsort(x, kind="stable")
        record = {
            "keyword": table.keyword,
            "raw_value": f"{table.method} table, {table.rows.shape[0]} rows",
            "unit": f"{x_unit}, {y_unit}",
            "unit_source": table.unit_source,
            "line": table.line,
        }
        return x[order], y[order], record

    def _convert_array(
        self, values: np.ndarray, unit: str | None, dim: Dimension, where: str, line: int
    ) -> np.ndarray:
        return values * self._convert(1.0, unit, dim, where, line)

    # ------------------------------------------------------- configurable functions
    def function_slope(
        self,
        family: str,
        index: tuple[int, ...],
        x_dim: Dimension,
        y_dim: Dimension,
        table_rule: Callable[[np.ndarray, np.ndarray], tuple[float, str]],
    ) -> tuple[_Quantity, str]:
        """Slope dy/dx of a configurable function at its working point, SI units.

        COEFFICIENT: the coefficient. TABLE: ``table_rule``. CONSTANT: 0. Then times
        ``<family>_GAIN`` and divided by the input scale factor ``*_SCALE_<family>``; a
        MULTIPLY combination with a static component multiplies by ``<family>_FSTATIC_CONSTANT``.
        """
        slope_dim = (
            y_dim[0] - x_dim[0],
            y_dim[1] - x_dim[1],
            y_dim[2] - x_dim[2],
            y_dim[3] - x_dim[3],
        )
        inputs: list[dict[str, Any]] = []
        coefficient = self.par.get(f"{family}_COEFFICIENT", *index)
        table = self.par.table(f"{family}_TABLE", *index)
        constant = self.par.get(f"{family}_CONSTANT", *index)
        if coefficient is not None and coefficient.value is not None:
            slope = self._convert(
                coefficient.value,
                coefficient.unit,
                slope_dim,
                coefficient.keyword,
                coefficient.line,
            )
            inputs.append(self._record(coefficient))
            rule = "coefficient"
        elif table is not None:
            x, y, record = self.table(f"{family}_TABLE", index, x_dim, y_dim)
            slope, rule = table_rule(x, y)
            inputs.append(record)
        elif constant is not None and constant.value is not None:
            slope = 0.0
            inputs.append(self._record(constant))
            rule = "constant (slope 0)"
        else:
            raise _Missing(f"{family}_COEFFICIENT/_TABLE{_index_suffix(index)}")
        gain = self.optional(f"{family}_GAIN", index, RATIO, 1.0)
        inputs.extend(gain.inputs)
        slope *= gain.value
        scales = self.par.find_scale(family, index)
        for scale in scales:
            if scale.value is not None and scale.value != 0.0:
                slope /= scale.value
                inputs.append(self._record(scale))
        combine = self.par.get(f"{family}_COMBINE", *index)
        if combine is not None and combine.text.upper().startswith("MULT"):
            static = self.par.get(f"{family}_FSTATIC_CONSTANT", *index)
            if static is not None and static.value is not None:
                slope *= static.value
                inputs.extend([self._record(combine), self._record(static)])
                if static.value != 1.0:
                    rule += f", times {static.keyword} (MULTIPLY)"
        if gain.inputs and gain.value != 1.0:
            rule += f", times gain {gain.value:g}"
        return _Quantity(slope, inputs), rule


def _index_suffix(index: tuple[int, ...]) -> str:
    return f"({','.join(str(i) for i in index)})" if index else ""


def _dimension_text(dim: Dimension) -> str:
    names = ("m", "kg", "s", "rad")
    parts = [f"{n}^{p}" if p != 1 else n for n, p in zip(names, dim, strict=True) if p]
    return " ".join(parts) or "dimensionless"


def _ls_line(
    x: np.ndarray, y: np.ndarray, centre: float, window: float, what: str
) -> tuple[float, str]:
    """Least-squares line (with intercept) through the rows with |x - centre| <= window."""
    mask = np.abs(x - centre) <= window * (1 + 1e-9)
    if np.count_nonzero(mask) < 2:
        mask = np.ones_like(x, dtype=bool)
        used = f"all {x.size} rows"
    else:
        used = (
            f"the {np.count_nonzero(mask)} rows within +-{_fmt_window(window, what)} "
            f"of {_fmt_window(centre, what)}"
        )
    xs, ys = x[mask], y[mask]
    if np.ptp(xs) == 0.0:
        return 0.0, "degenerate table (one x value)"
    slope = float(np.polyfit(xs, ys, 1)[0])
    return slope, f"table: least-squares line slope over {used}"


def _centre_slope(x: np.ndarray, y: np.ndarray, *, window: float, what: str) -> tuple[float, str]:
    """Least-squares line slope over the rows within +-window of x = 0."""
    return _ls_line(x, y, 0.0, window, what)


def _ls_origin(x: np.ndarray, y: np.ndarray, window: float, what: str) -> tuple[float, str]:
    """Least-squares slope through the origin of the linearly interpolated table, sampled
    on a uniform grid over [-window, window] (clipped to the table's range)."""
    low = max(-window, float(x[0]))
    high = min(window, float(x[-1]))
    if not high > low:
        return _ls_line(x, y, 0.0, window, what)
    grid = np.linspace(low, high, DAMPER_GRID_POINTS)
    values = np.interp(grid, x, y)
    denominator = float(np.dot(grid, grid))
    if denominator == 0.0:
        return 0.0, "degenerate table"
    slope = float(np.dot(grid, values)) / denominator
    return slope, (
        f"table: least-squares slope through the origin of the linearly interpolated table "
        f"on {DAMPER_GRID_POINTS} uniform points over "
        f"[{_fmt_window(low, what)}, {_fmt_window(high, what)}]"
    )


def _fmt_window(value: float, what: str) -> str:
    if what == "speed":
        return f"{value:g} m/s"
    if what == "angle":
        return f"{math.degrees(value):g} deg"
    if what == "length":
        return f"{value * 1000:g} mm"
    return f"{value:g}"


def _mean(values: list[float]) -> float:
    return float(sum(values) / len(values))


def vehicle_parameters(par: ParFile) -> CarsimVehicle:
    """Reduce a parsed Parsfile to our vehicle parameters (SI) with provenance.

    Parameters whose keywords are missing are left out (the model keeps its defaults).
    Unusable units or tables that a rule needs raise :class:`CarsimError`.
    """
    reducer = _Reducer(par)
    params: dict[str, float] = {}
    provenance: dict[str, dict[str, Any]] = {}

    def put(name: str, value: float, inputs: list[dict[str, Any]], rule: str, si_unit: str) -> None:
        if not math.isfinite(value):
            raise CarsimError(f"{par.path}: {name}: rule gives a non-finite value ({rule})")
        params[name] = float(value)
        provenance[name] = _provenance(value, inputs, rule, si_unit, par.path)

    def attempt(function: Callable[[], None]) -> None:
        try:
            function()
        except _Missing:
            pass

    # --- body -----------------------------------------------------------------------
    for ours, keyword, dim, si_unit in (
        ("sprung_mass", "M_SU", MASS, "kg"),
        ("roll_inertia", "IXX_SU", INERTIA, "kg m^2"),
        ("pitch_inertia", "IYY_SU", INERTIA, "kg m^2"),
        ("yaw_inertia", "IZZ_SU", INERTIA, "kg m^2"),
        ("cg_height", "H_CG_SU", LENGTH, "m"),
    ):

        def body(
            ours: str = ours, keyword: str = keyword, dim: Dimension = dim, si_unit: str = si_unit
        ) -> None:
            quantity = reducer.scalar(keyword, (), dim)
            rule = f"{keyword}" + (
                " (height above ground at design load)" if keyword == "H_CG_SU" else ""
            )
            put(ours, quantity.value, quantity.inputs, rule, si_unit)

        attempt(body)

    def geometry() -> None:
        cg = reducer.scalar("LX_CG_SU", (), LENGTH)
        front = reducer.optional("LX_AXLE", (1,), LENGTH, 0.0)
        put(
            "cg_to_front_axle",
            cg.value - front.value,
            cg.inputs + front.inputs,
            "LX_CG_SU - LX_AXLE(1) (LX_AXLE(1) = 0 when absent)",
            "m",
        )

    attempt(geometry)

    def wheelbase() -> None:
        rear = reducer.scalar("LX_AXLE", (2,), LENGTH)
        front = reducer.optional("LX_AXLE", (1,), LENGTH, 0.0)
        put(
            "wheelbase",
            rear.value - front.value,
            rear.inputs + front.inputs,
            "LX_AXLE(2) - LX_AXLE(1)",
            "m",
        )

    attempt(wheelbase)

    tracks: dict[int, float] = {}
    for axle_name, axle in AXLES:

        def track(axle_name: str = axle_name, axle: int = axle) -> None:
            quantity = reducer.scalar("L_TRACK", (axle,), LENGTH)
            tracks[axle] = quantity.value
            put(f"track_{axle_name}", quantity.value, quantity.inputs, f"L_TRACK({axle})", "m")

        attempt(track)

    # --- unsprung masses ------------------------------------------------------------
    for axle_name, axle in AXLES:

        def unsprung(axle_name: str = axle_name, axle: int = axle) -> None:
            total = par.calc("M_US", axle)
            if total is not None and total.value is not None:
                quantity = reducer.scalar("M_US", (axle,), MASS, calc=True)
                put(
                    f"unsprung_mass_{axle_name}",
                    quantity.value / 2.0,
                    quantity.inputs,
                    f"M_US({axle}) / 2: CarSim's calculated total unsprung mass of the axle "
                    "(suspension, steered parts, wheels and tyres), per wheel",
                    "kg",
                )
                return
            parts: list[dict[str, Any]] = []
            per_side: list[float] = []
            axle_mass = reducer.optional("M_US_AXLE", (axle,), MASS, 0.0)
            parts.extend(axle_mass.inputs)
            found = bool(axle_mass.inputs)
            for side in (1, 2):
                mass = axle_mass.value / 2.0
                for keyword in ("M_US_IND", "M_US_STR", "M_TIRE"):
                    quantity = reducer.optional(keyword, (axle, side), MASS, 0.0)
                    found = found or (bool(quantity.inputs) and keyword != "M_TIRE")
                    mass += quantity.value
                    parts.extend(quantity.inputs)
                per_side.append(mass)
            if not found:
                raise _Missing(f"M_US_IND/M_US_AXLE({axle})")
            put(
                f"unsprung_mass_{axle_name}",
                _mean(per_side),
                parts,
                f"per wheel: M_US_AXLE({axle})/2 + M_US_IND + M_US_STR + M_TIRE of the wheel, "
                "mean of left and right (missing terms count 0)",
                "kg",
            )

        attempt(unsprung)

    # --- motion ratios ----------------------------------------------------------------
    def motion_ratio(
        family: str, spacing_keyword: str, axle: int, side: int
    ) -> tuple[float, list[dict[str, Any]], str]:
        quantity, rule = reducer.function_slope(
            family,
            (axle, side),
            LENGTH,
            LENGTH,
            lambda x, y: _ls_line(x, y, 0.0, KINEMATICS_WINDOW, "length"),
        )
        ratio = quantity.value
        inputs = list(quantity.inputs)
        text = f"{family}({axle},{side}) ({rule})"
        spacing = par.get(spacing_keyword, axle)
        if (
            spacing is not None
            and spacing.value is not None
            and axle in tracks
            and tracks[axle] > 0
        ):
            distance = reducer.scalar(spacing_keyword, (axle,), LENGTH)
            ratio *= distance.value / tracks[axle]
            inputs.extend(distance.inputs)
            inputs.extend(reducer.scalar("L_TRACK", (axle,), LENGTH).inputs)
            text += f" x {spacing_keyword}({axle}) / L_TRACK({axle}) (solid axle, roll-equivalent)"
        return ratio, inputs, text

    # --- springs ----------------------------------------------------------------------
    for corner, (axle, side) in CORNERS:

        def spring(corner: str = corner, axle: int = axle, side: int = side) -> None:
            design = par.calc("CMP_DESIGN", axle, side)
            centre = 0.0
            design_inputs: list[dict[str, Any]] = []
            if design is not None and design.value is not None:
                centre_q = reducer.scalar("CMP_DESIGN", (axle, side), LENGTH, calc=True)
                centre = centre_q.value
                design_inputs = centre_q.inputs
            rate, rate_rule = reducer.function_slope(
                "FS_COMP",
                (axle, side),
                LENGTH,
                FORCE,
                lambda x, y: _ls_line(x, y, centre, SPRING_WINDOW, "length"),
            )
            ratio, ratio_inputs, ratio_rule = motion_ratio("CMP_SPR_SEAT", "L_SPRINGS", axle, side)
            table_used = any(r["keyword"].startswith("FS_COMP_TABLE") for r in rate.inputs)
            put(
                f"spring_stiffness_{corner}",
                rate.value * ratio**2,
                rate.inputs + (design_inputs if table_used else []) + ratio_inputs,
                f"wheel rate = spring rate [FS_COMP({axle},{side}): {rate_rule}"
                + (
                    " (centre: CMP_DESIGN, the compression at design load)"
                    if table_used and design_inputs
                    else ""
                )
                + f"] x motion ratio^2 [{ratio_rule}]",
                "N/m",
            )

        attempt(spring)

    # --- dampers ----------------------------------------------------------------------
    for corner, (axle, side) in CORNERS:

        def damper(corner: str = corner, axle: int = axle, side: int = side) -> None:
            rate, rate_rule = reducer.function_slope(
                "FD",
                (axle, side),
                SPEED,
                FORCE,
                lambda x, y: _ls_origin(x, y, DAMPER_WINDOW, "speed"),
            )
            try:
                ratio, ratio_inputs, ratio_rule = motion_ratio("CMP_DAMP", "L_DAMPERS", axle, side)
            except _Missing:
                ratio, ratio_inputs, ratio_rule = motion_ratio(
                    "CMP_SPR_SEAT", "L_DAMPERS", axle, side
                )
                ratio_rule += " (no CMP_DAMP: the spring's ratio)"
            put(
                f"damping_{corner}",
                rate.value * ratio**2,
                rate.inputs + ratio_inputs,
                f"wheel damping = damper rate [FD({axle},{side}) force vs compression speed: "
                f"{rate_rule}]"
                f" x motion ratio^2 [{ratio_rule}]",
                "N s/m",
            )

        attempt(damper)

    # --- auxiliary roll stiffness (anti-roll bars) ---------------------------------------
    aux: dict[int, tuple[float, list[dict[str, Any]], str]] = {}
    for _axle_name, axle in AXLES:
        try:
            quantity, rule = reducer.function_slope(
                "MX_AUX",
                (axle,),
                ANGLE,
                MOMENT,
                lambda x, y: _ls_origin(x, y, AUX_ROLL_WINDOW, "angle"),
            )
        except _Missing:
            continue
        aux[axle] = (quantity.value, quantity.inputs, rule)
    if aux:
        total = sum(v[0] for v in aux.values())
        inputs = [record for v in aux.values() for record in v[1]]
        rules = "; ".join(f"MX_AUX({axle}): {v[2]}" for axle, v in sorted(aux.items()))
        put(
            "roll_stiffness",
            total,
            inputs,
            f"sum over axles of the auxiliary roll moment slope ({rules})",
            "N m/rad",
        )
        if 1 in aux and 2 in aux and total > 0:
            put(
                "roll_stiffness_front_share",
                aux[1][0] / total,
                inputs,
                "MX_AUX slope of axle 1 / sum over axles",
                "1",
            )

    def roll_damping() -> None:
        values: list[_Quantity] = []
        for axle in (1, 2):
            try:
                values.append(reducer.scalar("DAUX", (axle,), ROLL_DAMPING))
            except _Missing:
                continue
        if not values:
            raise _Missing("DAUX")
        put(
            "roll_damping",
            sum(q.value for q in values),
            [r for q in values for r in q.inputs],
            "sum over axles of DAUX (auxiliary roll damping)",
            "N m s/rad",
        )

    attempt(roll_damping)

    # --- tyres ------------------------------------------------------------------------
    def tyre_stiffness() -> None:
        values: list[float] = []
        inputs: list[dict[str, Any]] = []
        rules: set[str] = set()
        for _corner, (axle, side) in CORNERS:

            def table_rule(
                x: np.ndarray, y: np.ndarray, axle: int = axle, side: int = side
            ) -> tuple[float, str]:
                static = par.calc("FZ_STATIC", axle, side)
                if static is not None and static.value is not None and np.all(np.diff(y) > 0):
                    load = reducer.scalar("FZ_STATIC", (axle, side), FORCE, calc=True).value
                    centre = float(np.interp(load, y, x))
                    slope, rule = _ls_line(x, y, centre, SPRING_WINDOW / 2, "length")
                    return slope, rule + " (centre: compression at the static load FZ_STATIC)"
                return _ls_line(x, y, 0.0, float("inf"), "length")

            try:
                quantity, rule = reducer.function_slope(
                    "FZ_TIRE", (axle, side), LENGTH, FORCE, table_rule
                )
            except _Missing:
                continue
            values.append(quantity.value)
            inputs.extend(quantity.inputs)
            rules.add(rule)
        if not values:
            raise _Missing("FZ_TIRE")
        put(
            "tyre_vertical_stiffness",
            _mean(values),
            inputs,
            f"mean over the {len(values)} tyres of the FZ_TIRE slope ({'; '.join(sorted(rules))})",
            "N/m",
        )

    attempt(tyre_stiffness)

    for ours, keyword, rule_text in (
        ("wheel_radius", "RRE", "mean over the tyres of RRE (effective rolling radius)"),
        ("tyre_unloaded_radius", "R0", "mean over the tyres of R0 (free radius; R0 = 0 means RRE)"),
    ):

        def radius(ours: str = ours, keyword: str = keyword, rule_text: str = rule_text) -> None:
            values: list[float] = []
            inputs: list[dict[str, Any]] = []
            for _corner, index in CORNERS:
                try:
                    quantity = reducer.scalar(keyword, index, LENGTH)
                except _Missing:
                    continue
                value = quantity.value
                if keyword == "R0" and value == 0.0:
                    rre = reducer.scalar("RRE", index, LENGTH)
                    value = rre.value
                    inputs.extend(rre.inputs)
                values.append(value)
                inputs.extend(quantity.inputs)
            if not values:
                raise _Missing(keyword)
            put(ours, _mean(values), inputs, rule_text, "m")

        attempt(radius)

    # --- steering ratio ---------------------------------------------------------------
    def steering_ratio() -> None:
        rack = par.get("RACK_TRAVEL_COEFFICIENT", 1) or par.table("RACK_TRAVEL_TABLE", 1)
        if rack is not None:
            first, first_rule = reducer.function_slope(
                "RACK_TRAVEL",
                (1,),
                ANGLE,
                LENGTH,
                lambda x, y: _ls_line(x, y, 0.0, STEERING_WINDOW_ANGLE, "angle"),
            )
            second_family, second_x, window, what = (
                "RACK_KIN",
                LENGTH,
                STEERING_WINDOW_RACK,
                "length",
            )
            first_text = "rack travel per steering wheel angle RACK_TRAVEL(1)"
        else:
            first, first_rule = reducer.function_slope(
                "GEAR_ROT",
                (1,),
                ANGLE,
                ANGLE,
                lambda x, y: _ls_line(x, y, 0.0, STEERING_WINDOW_ANGLE, "angle"),
            )
            second_family, second_x, window, what = (
                "STEER_KIN",
                ANGLE,
                STEERING_WINDOW_ANGLE,
                "angle",
            )
            first_text = "pitman arm angle per steering wheel angle GEAR_ROT(1)"
        slopes: list[float] = []
        inputs = list(first.inputs)
        second_rule = ""
        for side in (1, 2):
            quantity, second_rule = reducer.function_slope(
                second_family,
                (1, side),
                second_x,
                ANGLE,
                functools.partial(_centre_slope, window=window, what=what),
            )
            slopes.append(quantity.value)
            inputs.extend(quantity.inputs)
        gain = first.value * _mean(slopes)
        if gain <= 0.0:
            raise CarsimError(
                f"{par.path}: steering gain {gain!r} from {first_text} is not positive"
            )
        put(
            "steering_ratio",
            1.0 / gain,
            inputs,
            f"1 / ({first_text} [{first_rule}] x mean over left and right of road wheel angle per "
            f"input at centre {second_family}(1,1|2) [{second_rule}]); kinematic, "
            "without steering compliance",
            "1",
        )

    attempt(steering_ratio)

    # --- roll centres (independent suspensions only) -------------------------------------
    for axle_name, axle in AXLES:

        def roll_centre(axle_name: str = axle_name, axle: int = axle) -> None:
            if par.get("L_SPRINGS", axle) is not None or par.get("M_US_AXLE", axle) is not None:
                raise _Missing("solid axle")
            if axle not in tracks:
                raise _Missing("L_TRACK")
            heights: list[float] = []
            inputs: list[dict[str, Any]] = []
            for side in (1, 2):
                lateral, _ = reducer.function_slope(
                    "SUSP_LAT",
                    (axle, side),
                    LENGTH,
                    LENGTH,
                    lambda x, y: _ls_line(x, y, 0.0, KINEMATICS_WINDOW, "length"),
                )
                camber, _ = reducer.function_slope(
                    "CAMBER",
                    (axle, side),
                    LENGTH,
                    ANGLE,
                    lambda x, y: _ls_line(x, y, 0.0, KINEMATICS_WINDOW, "length"),
                )
                radius_q = _loaded_radius(reducer, par, (axle, side))
                outward = -lateral.value - radius_q.value * camber.value
                heights.append(tracks[axle] / 2.0 * outward)
                inputs.extend(lateral.inputs + camber.inputs + radius_q.inputs)
            put(
                f"roll_centre_height_{axle_name}",
                _mean(heights),
                inputs,
                "kinematic roll centre at design position (swing-arm rule): L_TRACK/2 x outward "
                "lateral motion of the contact point per unit jounce, where that motion = "
                "-d(SUSP_LAT, inward)/d(jounce) - loaded radius x d(CAMBER)/d(jounce), slopes "
                f"by least squares over +-{KINEMATICS_WINDOW * 1000:g} mm of jounce, loaded radius "
                "R0 - FZ_STATIC/FZ_TIRE slope (else RRE); mean of left and right",
                "m",
            )

        attempt(roll_centre)

    # --- information only: CarSim's calculated total roll stiffness per axle ---------
    for axle_name, axle in AXLES:
        entry = par.calc("KA_ROLL", axle)
        if entry is not None and entry.value is not None:
            value = reducer.scalar("KA_ROLL", (axle,), ROLL_STIFFNESS, calc=True)
            provenance[f"ka_roll_{axle_name}"] = _provenance(
                value.value,
                value.inputs,
                f"information only (not a model parameter): CarSim's calculated total roll "
                f"stiffness of axle {axle} (springs + auxiliary)",
                "N m/rad",
                par.path,
            )

    return CarsimVehicle(params, provenance, par.path, par.title, par.vehicle)


def _loaded_radius(reducer: _Reducer, par: ParFile, index: tuple[int, int]) -> _Quantity:
    try:
        free = reducer.scalar("R0", index, LENGTH)
        load = reducer.scalar("FZ_STATIC", index, FORCE, calc=True)
        stiffness, _ = reducer.function_slope(
            "FZ_TIRE",
            index,
            LENGTH,
            FORCE,
            lambda x, y: _ls_line(x, y, 0.0, float("inf"), "length"),
        )
        if free.value > 0 and stiffness.value > 0:
            return _Quantity(
                free.value - load.value / stiffness.value,
                free.inputs + load.inputs + stiffness.inputs,
            )
    except _Missing:
        pass
    return reducer.scalar("RRE", index, LENGTH)


_IDENTITY_RE = re.compile(r"_(GAIN|COMBINE|FSTATIC_CONSTANT)\(|_SCALE_")


def _is_identity(record: Mapping[str, Any]) -> bool:
    """Gains and scale factors of 1 (and MULTIPLY with 1): shown in ``inputs`` only."""
    if not _IDENTITY_RE.search(str(record["keyword"])):
        return False
    return str(record["raw_value"]).strip() in ("1", "1.0", "MULTIPLY", "ADD")


def _provenance(
    value: float, inputs: list[dict[str, Any]], rule: str, si_unit: str, path: Path
) -> dict[str, Any]:
    shown = list({r["keyword"]: r for r in inputs if not _is_identity(r)}.values())
    return {
        "keyword": ", ".join(r["keyword"] for r in shown),
        "raw_value": "; ".join(f"{r['keyword']} = {r['raw_value']}" for r in shown),
        "unit": "; ".join(f"{r['keyword']}: {r['unit']}" for r in shown),
        "rule": rule,
        "value": float(value),
        "si_unit": si_unit,
        "file": str(path),
        "inputs": inputs,
    }


def read_vehicle_parameters(path: Path | str) -> CarsimVehicle:
    """Read a Parsfile and reduce it to our vehicle parameters."""
    par = read_par(path)
    vehicle = vehicle_parameters(par)
    if vehicle.vehicle is None:
        name = vehicle_name_from_folder(Path(path).parent)
        if name is not None:
            vehicle = CarsimVehicle(
                vehicle.parameters, vehicle.provenance, vehicle.source, vehicle.title, name
            )
    return vehicle


# ---------------------------------------------------------------- vehicle parameter files


def format_float(value: float) -> str:
    """A YAML float literal that PyYAML and ROS both read as a double (always has a '.')."""
    text = repr(float(value))
    if "e" in text or "E" in text:
        mantissa, exponent = text.lower().split("e")
        if "." not in mantissa:
            mantissa += ".0"
        text = f"{mantissa}e{exponent}"
    elif "." not in text and text not in ("inf", "-inf", "nan"):
        text += ".0"
    return text


def write_vehicle_file(
    path: Path | str,
    params: Mapping[str, float],
    provenance: Mapping[str, Mapping[str, Any]] | None = None,
    *,
    node_name: str = SIM_NODE_KEY,
    title: str | None = None,
    known: Collection[str] | None = None,
) -> Path:
    """Write a ROS 2 parameter file ``{node_name: {ros__parameters: {...}}}``.

    Each parameter line carries its CarSim source (keyword and raw value) as a comment;
    the rule of every reduction is listed in the header comment. With ``known`` (the
    parameter names the model accepts), other parameters are written as comments only.
    """
    path = Path(path)
    if not node_name or any(c.isspace() for c in node_name):
        raise ParameterError(f"node name {node_name!r} is not valid")
    for name, value in params.items():
        if (
            not isinstance(value, int | float)
            or isinstance(value, bool)
            or not math.isfinite(float(value))
        ):
            raise ParameterError(f"{path}: parameter {name} = {value!r} is not a finite number")
    provenance = provenance or {}
    lines = ["# Vehicle parameters (SI units, radians), generated by vehicle_roll_sim."]
    if title:
        lines.append(f"# Source: {_one_line(title)}")
    files = sorted({str(p.get("file")) for p in provenance.values() if p.get("file")})
    for file in files:
        lines.append(f"# Read from: {_one_line(file)}")
    if provenance:
        lines.append("# Rules:")
        for name in params:
            if name in provenance:
                lines.append(f"#   {name}: {_one_line(str(provenance[name].get('rule', '')))}")
        extra = [name for name in provenance if name not in params]
        for name in extra:
            entry = provenance[name]
            lines.append(
                f"#   ({name} = {format_float(float(entry.get('value', float('nan'))))} "
                f"{entry.get('si_unit', '')}: {_one_line(str(entry.get('rule', '')))})"
            )
    lines.append(f"{_yaml_key(node_name)}:")
    lines.append("  ros__parameters:")
    for name, value in params.items():
        comment = ""
        if name in provenance:
            comment = f"  # {_one_line(str(provenance[name].get('raw_value', '')))}"
        prefix = "" if known is None or name in known else "# (not a model parameter) "
        lines.append(f"    {prefix}{_yaml_key(name)}: {format_float(float(value))}{comment}")
    text = "\n".join(lines) + "\n"
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    except OSError as err:
        raise ParameterError(f"{path}: cannot write: {err.strerror or err}") from err
    return path


def _one_line(text: str) -> str:
    return " ".join(text.split())


def _yaml_key(name: str) -> str:
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_.]*", name):
        return name
    return '"' + name.replace("\\", "\\\\").replace('"', '\\"') + '"'


def read_vehicle_file(path: Path | str, *, node_name: str | None = None) -> dict[str, float]:
    """Read vehicle parameters from a ROS parameter file or a flat ``name: value`` mapping.

    A ROS file may key the parameters by any node name or ``/**``; with several node
    sections, ``node_name`` (or ``/**``) picks one, else they must agree. Nested mappings
    are flattened with dots. Non-numeric entries (e.g. ``model: 14dof``) are ignored.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ParameterError(f"{path}: cannot read: {err.strerror or err}") from err
    except UnicodeDecodeError as err:
        raise ParameterError(f"{path}: not UTF-8 text") from err
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
        raise ParameterError(f"{path}: {where}not valid YAML") from err
    if document is None:
        return {}
    if not isinstance(document, dict):
        raise ParameterError(
            f"{path}: expected a mapping of parameters, got {type(document).__name__}"
        )
    sections = {
        str(key): value["ros__parameters"]
        for key, value in document.items()
        if isinstance(value, dict) and "ros__parameters" in value
    }
    if not sections:
        mapping: Any = document
    elif node_name is not None and node_name in sections:
        mapping = sections[node_name]
    elif node_name is not None and "/**" in sections:
        mapping = sections["/**"]
    elif node_name is not None:
        raise ParameterError(
            f"{path}: no section for node {node_name!r} or '/**' (sections: {', '.join(sections)})"
        )
    elif len(sections) == 1:
        mapping = next(iter(sections.values()))
    else:
        merged: dict[str, float] = {}
        for key, section in sections.items():
            for name, value in _flatten(section, path).items():
                if name in merged and merged[name] != value:
                    raise ParameterError(
                        f"{path}: parameter {name} differs between node sections "
                        f"({', '.join(sections)}); pass node_name"
                    )
                merged[name] = value
            _ = key
        return merged
    if not isinstance(mapping, dict):
        raise ParameterError(f"{path}: ros__parameters is not a mapping")
    return _flatten(mapping, path)


def _flatten(mapping: Mapping[Any, Any], path: Path, prefix: str = "") -> dict[str, float]:
    result: dict[str, float] = {}
    for key, value in mapping.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            result.update(_flatten(value, path, f"{name}."))
        elif isinstance(value, bool) or not isinstance(value, int | float):
            continue
        else:
            number = float(value)
            if not math.isfinite(number):
                raise ParameterError(f"{path}: parameter {name} = {value!r} is not finite")
            result[name] = number
    return result
