"""Benchmark of tuner_node (``vrs bench``): the paper-scale run through two sim nodes.

The processes are real (installed executables, else ``python -m``), in a ROS domain of
their own (:mod:`vehicle_roll_sim.bench.processes`), with DDS kept on this machine; this
module itself imports no rclpy (the nodes run in their own processes).
"""

from __future__ import annotations

import contextlib
import json
import resource
import time
from typing import Any

from vehicle_roll_sim.bench.processes import REPO_ROOT, bench_node, bench_workspace

PAPER_CONFIG = REPO_ROOT / "config" / "tuning_paper.yaml"


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def bench_tuner_node_paper_scale(*, sims: int = 2, generations: int | None = None,
                                 timeout: float = 1800.0) -> dict[str, Any]:
    """The paper-scale run (config/tuning_paper.yaml: 500 generations x 30, the bundled
    10 s DLC and roll-bump bags, 14-DOF) through tuner_node with ``sims`` sim nodes
    (``generations`` overrides the config's, for a short run).

    Returns ``tuner_node_paper_scale_s`` (wall time from starting tuner_node until it
    exits: start-up, discovery, the run and the result files), ``tuner_node_tuning_s``
    (the tuning run itself, summary.json's wall_time_s), ``tuner_node_cpu_s`` (CPU time of
    all the processes: on a shared machine ``cpu_s / cores`` is what the run costs),
    ``tuner_node_designs_per_s`` and ``tuner_node_ms_per_design_per_node`` (the round trip
    of reset + run_scenario twice, per sim node).
    """
    with bench_workspace() as (domain, work), contextlib.ExitStack() as nodes:
        cpu_before = _children_cpu_s()
        for i in range(sims):
            nodes.enter_context(bench_node("sim_node", ["mode:=lockstep"], domain, work,
                                           remaps=[f"__ns:=/sim{i}"], log_name=f"sim{i}",
                                           ready="sim_node ready"))
        namespaces = ",".join(f"/sim{i}" for i in range(sims))
        params = [f"config:={PAPER_CONFIG}", f"out_dir:={work / 'out'}",
                  f"sim_namespaces:=[{namespaces}]"]
        if generations is not None:
            params.append(f"generations:={generations}")
        started = time.perf_counter()
        tuner = nodes.enter_context(bench_node("tuner_node", params, domain, work))
        code = tuner.wait_exit(timeout)
        wall = time.perf_counter() - started
        if code != 0:
            what = f"did not finish within {timeout} s" if code is None else f"exited with {code}"
            raise RuntimeError(f"tuner_node {what}:\n{tuner.log_tail(60)}")
        nodes.close()  # the sim nodes too, so that their CPU time is counted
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
