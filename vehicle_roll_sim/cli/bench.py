"""``vrs bench``: performance benchmarks, a table on stderr and JSON on stdout."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from vehicle_roll_sim.errors import VrsInputError


def register(subparsers: Any) -> None:
    from vehicle_roll_sim.bench import BENCHMARKS

    parser = subparsers.add_parser("bench", help="performance benchmarks",
                                   description="Run the performance benchmarks.")
    parser.add_argument("--only", action="append", choices=sorted(BENCHMARKS),
                        help="run only this benchmark (repeatable)")
    parser.add_argument("--out", type=Path, help="also write the JSON to this file")
    parser.add_argument("--json", action="store_true", help="print the JSON on stdout")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from vehicle_roll_sim.bench import BENCHMARKS, TARGETS, meets

    names = args.only or list(BENCHMARKS)
    results: dict[str, Any] = {}
    for name in names:
        started = time.perf_counter()
        sys.stderr.write(f"bench {name} ...\n")
        try:
            values = BENCHMARKS[name]()
        except ImportError as err:
            raise VrsInputError(f"benchmark '{name}' needs a missing package: {err}") from err
        results.update(values)
        results[f"{name}_bench_s"] = time.perf_counter() - started
    width = max(len(k) for k in results)
    for key, value in results.items():
        verdict = meets(key, value) if isinstance(value, float) else None
        target = ""
        if key in TARGETS:
            op, goal = TARGETS[key]
            target = f"  target {op} {goal:g}: {'met' if verdict else 'NOT met'}"
        shown = f"{value:.6g}" if isinstance(value, float) else str(value)
        sys.stderr.write(f"  {key:<{width}}  {shown}{target}\n")
    text = json.dumps(results, indent=None)
    if args.out:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text + "\n")
    if args.json or not args.out:
        sys.stdout.write(text + "\n")
    return 0
