"""CarSim import: output files (CSV, ``.vs``/``.vsb``) to benchmark series in SI units.

* :func:`import_carsim` - a run (file or folder) to a :class:`~vehicle_roll_sim.bag.Benchmark`
* :func:`locate_run_files` - which data, ``.vs`` and Parsfile a path stands for
* :func:`read_csv`, :func:`read_vs`, :func:`read_vsb` - the raw file readers
* :func:`parse_units_option` - ``--units`` overrides (``Roll=rad,Vx=m/s`` or a file)

The vehicle parameters of a run's Parsfile are read by :mod:`vehicle_roll_sim.carsim_par`.
"""

from __future__ import annotations

from vehicle_roll_sim.carsim.importer import (
    DEFAULT_UNITS,
    RunFiles,
    import_carsim,
    locate_run_files,
    parse_units_option,
)
from vehicle_roll_sim.carsim.readers import (
    ChannelTable,
    VsChannel,
    VsFile,
    parse_csv_text,
    parse_vs_text,
    parse_vsb_bytes,
    read_csv,
    read_vs,
    read_vsb,
)
from vehicle_roll_sim.carsim.units import Unit, UnitError, parse_unit

__all__ = [
    "DEFAULT_UNITS",
    "ChannelTable",
    "RunFiles",
    "Unit",
    "UnitError",
    "VsChannel",
    "VsFile",
    "import_carsim",
    "locate_run_files",
    "parse_csv_text",
    "parse_unit",
    "parse_units_option",
    "parse_vs_text",
    "parse_vsb_bytes",
    "read_csv",
    "read_vs",
    "read_vsb",
]
