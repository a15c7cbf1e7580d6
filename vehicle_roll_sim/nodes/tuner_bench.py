"""Benchmark of tuner_node (``vrs bench``): the paper-scale run through two sim nodes.

The processes are real (installed executables, else ``python -m``), in a ROS domain of
their own leased with the test helpers' ``flock`` protocol, with DDS kept on this machine;
this module itself imports no rclpy (the nodes run in their own processes).
"""

from __future__ import annotations

import json
import resource
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from vehicle_roll_sim.nodes.bench_nodes import EXECUTABLE_DIR, REPO_ROOT, Proc, domain_lease

PAPER_CONFIG = REPO_ROOT / "config" / "tuning_paper.yaml"
MODULES = {"sim_node": "vehicle_roll_sim.nodes.sim_node",
           "tuner_node": "vehicle_roll_sim.nodes.tuner_node"}


def _command(name: str, *params: str) -> list[str]:
    exe = EXECUTABLE_DIR / name
    base = [str(exe)] if exe.is_file() else [sys.executable, "-m", MODULES[name]]
    return [*base, "--ros-args", *[a for p in params for a in ("-p", p)]]


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def bench_tuner_node_paper_scale(*, sims: int = 2, generations: int | None = None,
                                 timeout: float = 1800.0) -> dict[str, Any]:
    """The paper-scale run (config/tuning_paper.yaml: 500 generations x 30, the bundled
    10 s DLC and roll-bump bags, 14-DOF) through tuner_node with ``sims`` sim nodes.

    Returns ``tuner_node_paper_scale_s`` (wall time from starting tuner_node until it
    exits: start-up, discovery, the run and the result files), ``tuner_node_tuning_s``
    (the tuning run itself, summary.json's wall_time_s), ``tuner_node_cpu_s`` (CPU time of
    all the processes: on a shared machine ``cpu_s / cores`` is what the run costs),
    ``tuner_node_designs_per_s`` and ``tuner_node_ms_per_design_per_node`` (the round trip
    of reset + run_scenario twice, per sim node).
    """
    with tempfile.TemporaryDirectory(prefix="vrs-tuner-bench-") as tmp, \
            domain_lease() as domain:
        work = Path(tmp)
        cpu_before = _children_cpu_s()
        procs: list[Proc] = []
        try:
            for i in range(sims):
                procs.append(Proc(_command("sim_node", "mode:=lockstep") + [
                    "-r", f"__ns:=/sim{i}"], domain, work / f"sim{i}.log"))
            for proc in procs:
                proc.wait_for("sim_node ready", timeout=120.0)
            namespaces = ",".join(f"/sim{i}" for i in range(sims))
            params = [f"config:={PAPER_CONFIG}", f"out_dir:={work / 'out'}",
                      f"sim_namespaces:=[{namespaces}]"]
            if generations is not None:
                params.append(f"generations:={generations}")
            started = time.perf_counter()
            tuner = Proc(_command("tuner_node", *params), domain, work / "tuner.log")
            procs.append(tuner)
            code = tuner.process.wait(timeout)
            wall = time.perf_counter() - started
            if code != 0:
                raise RuntimeError(f"tuner_node exited with {code}:\n{tuner.text()[-3000:]}")
        finally:
            for proc in reversed(procs):
                proc.stop()
        cpu = _children_cpu_s() - cpu_before
        summary = json.loads((work / "out" / "summary.json").read_text())
    tuning = float(summary["wall_time_s"])
    designs = int(summary["evaluations"])
    return {
        "tuner_node_paper_scale_s": round(wall, 3),
        "tuner_node_tuning_s": round(tuning, 3),
        "tuner_node_cpu_s": round(cpu, 3),
        "tuner_node_generations": int(summary["generations"]),
        "tuner_node_evaluations": designs,
        "tuner_node_designs_per_s": round(designs / tuning, 1),
        "tuner_node_ms_per_design_per_node": round(1e3 * tuning * sims / designs, 2),
        "tuner_node_sim_nodes": sims,
    }
