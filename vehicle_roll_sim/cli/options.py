"""What the parsers of the ``vrs`` subcommands share: registering a subcommand with the
function it runs, the ``--json`` flag, and the help of a CarSim run argument."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

#: ``--json``: exactly one JSON object on stdout (logs go to stderr).
JSON_HELP = "print one JSON object on stdout"
#: What ``import-carsim`` and ``validate`` accept as a CarSim run.
CARSIM_RUN_HELP = "CarSim CSV, .vs (with its .vsb), or run folder"


def add_command(subparsers: Any, name: str, run: Callable[[argparse.Namespace], int], *,
                help: str, description: str) -> argparse.ArgumentParser:
    """The parser of subcommand ``name``; ``vrs`` calls ``run(args)`` for its exit code."""
    parser: argparse.ArgumentParser = subparsers.add_parser(
        name, help=help, description=description)
    parser.set_defaults(func=run)
    return parser


def add_json_flag(parser: argparse.ArgumentParser, help: str = JSON_HELP) -> None:
    """``--json`` (``args.json``)."""
    parser.add_argument("--json", action="store_true", help=help)


def add_physics_flags(parser: argparse.ArgumentParser) -> None:
    """``--basic-physics`` / ``--extended-physics`` of the CarSim commands: which .par vehicle
    (``args.extended_physics``, default the extended one: docs/carsim.md)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--extended-physics", dest="extended_physics", action="store_true",
                       default=True,
                       help="the .par vehicle with what the model can take of it: table tyres "
                            "(carpets, road friction, relaxation lengths, aligning moments), "
                            "suspension tables, kinematics, parallel-axis inertias, lateral-"
                            "roll coupling, aero (the default)")
    group.add_argument("--basic-physics", dest="extended_physics", action="store_false",
                       help="the .par reduced to the paper model's linear scalars only (the "
                            "import before the extended physics; Magic Formula tyres)")
