"""tuner_node as real processes over DDS: with two sim_node processes it finds the same
Pareto front as the in-process backend and publishes tuner/progress per generation; a sim
node killed mid-run (SIGKILL) and then one that stops answering (SIGSTOP, later SIGCONT:
it rejoins) change nothing but the time; no sim node at all fails after the bounded wait;
bad parameters and configs exit 2 with one line."""

from __future__ import annotations

import contextlib
import functools
import json
import os
import signal
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from ros_helpers import (
    REPO_ROOT,
    NodeProcess,
    executable_command,
    ros_test_node,
    running_node,
    start_node,
)

from vehicle_roll_sim.tuning.config import load_tuning_config
from vehicle_roll_sim.tuning.evaluators import InProcessEvaluator
from vehicle_roll_sim.tuning.results import read_pareto_csv
from vehicle_roll_sim.tuning.runner import TuningRun, run_tuning
from vehicle_roll_sim_msgs.msg import TunerProgress

pytestmark = pytest.mark.slow

TRUTH = REPO_ROOT / "config" / "paper_table3.yaml"
# Short twin benchmarks (a 4 s DLC, a 7 s roll bump compared from 5 s) and six of the
# paper's variables: a generation of 8 takes well under 0.1 s on two sim nodes.
SMALL_CONFIG = f"""
model: 14dof
benchmarks:
  handling:
    twin: {{scenario: dlc, vehicle: {TRUTH}, duration: 4.0}}
  ride:
    twin: {{scenario: roll_bump, vehicle: {TRUTH}, duration: 7.0}}
variables:
  roll_inertia: [100.0, 1000.0]
  spring_stiffness_fl: [20000.0, 40000.0]
  spring_stiffness_fr: [20000.0, 40000.0]
  damping_fl: [500.0, 1000.0]
  roll_damping: [100.0, 4000.0]
  roll_stiffness: [100.0, 60000.0]
nsga2: {{generations: 3, population: 8, seed: 7}}
"""
RESULT_FILES = {"pareto.csv", "selected.yaml", "history.csv", "summary.json", "pareto.png",
                "overlay_handling.png", "overlay_ride.png", "checkpoint.pkl"}
PROGRESS_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture(scope="module")
def small_config(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("tuner-config") / "small.yaml"
    path.write_text(SMALL_CONFIG)
    return path


@functools.cache
def in_process(config: Path, generations: int) -> TuningRun:
    loaded = load_tuning_config(config, generations=generations)
    return run_tuning(loaded.setup, InProcessEvaluator(loaded.setup, workers=1),
                      loaded.settings)


@contextlib.contextmanager
def sim_pool(domain_id: int, log_dir: Path, count: int = 2,
             killable: int | None = None) -> Iterator[list[NodeProcess]]:
    """``count`` sim nodes (lockstep, idle between requests) in /sim0, /sim1, ..."""
    with contextlib.ExitStack() as stack:
        sims = [stack.enter_context(running_node(
            executable_command("sim_node", "--ros-args", "-r", f"__ns:=/sim{i}",
                               "-p", "mode:=lockstep"),
            domain_id=domain_id, log_dir=log_dir, name=f"sim{i}",
            ok_returncodes=None if i == killable else (0,)))
            for i in range(count)]
        for sim in sims:
            sim.wait_for_log("sim_node ready", 30.0)
        yield sims


def start_tuner(domain_id: int, log_dir: Path, config: Path, out: Path, *params: str,
                namespaces: str = "[/sim0,/sim1]") -> NodeProcess:
    args = [f"config:={config}", f"out_dir:={out}", f"sim_namespaces:={namespaces}", *params]
    return start_node(executable_command("tuner_node", "--ros-args",
                                         *[a for p in args for a in ("-p", p)]),
                      domain_id=domain_id, log_dir=log_dir, name="tuner_node")


def finish(tuner: NodeProcess, timeout: float = 60.0) -> int:
    code = tuner.wait_exit(timeout)
    if code is None:
        tuner.stop(ok_returncodes=None)
        pytest.fail(f"tuner_node did not finish within {timeout} s:\n{tuner.log_tail()}")
    return code


def assert_same_front(out: Path, reference: TuningRun) -> None:
    """The front of pareto.csv equals the in-process one: the same designs (same count,
    same order) and objectives within 1e-9 relative (they are bit-identical in practice:
    the objectives come from the same code on the same simulated series)."""
    names, designs, objectives = read_pareto_csv(out / "pareto.csv")
    assert tuple(names) == reference.setup.names
    assert designs.shape == reference.pareto_designs.shape
    np.testing.assert_allclose(designs, reference.pareto_designs, rtol=1e-12, atol=0)
    np.testing.assert_allclose(objectives, reference.pareto_objectives, rtol=1e-9, atol=0)


def test_ros_backend_equals_in_process_and_publishes_progress(
        ros_domain_id: int, node_log_dir: Path, tmp_path: Path, small_config: Path) -> None:
    out = tmp_path / "ros"
    reference = in_process(small_config, 3)
    with sim_pool(ros_domain_id, node_log_dir), \
            ros_test_node(domain_id=ros_domain_id) as rt:
        progress = rt.collect(TunerProgress, "/tuner/progress", PROGRESS_QOS)
        tuner = start_tuner(ros_domain_id, node_log_dir, small_config, out)
        assert finish(tuner) == 0, tuner.log_tail()
        messages = rt.wait_for_messages(progress, 3, timeout=10.0)
    log = tuner.log_text()
    assert "done: 3 generations" in log and str(out) in log
    assert_same_front(out, reference)
    assert RESULT_FILES <= {p.name for p in out.iterdir()}
    summary = json.loads((out / "summary.json").read_text())
    assert summary["evaluator"].startswith("ros (2 sim nodes: /sim0/sim_node, /sim1/sim_node")
    assert summary["f1_selected"] == pytest.approx(float(reference.selected_objectives[0]),
                                                   rel=1e-9)
    # one message per generation, matching history.csv
    assert [m.generation for m in messages] == [1, 2, 3]
    for msg, record in zip(messages, reference.history, strict=True):
        assert msg.evaluations == record.evaluations
        assert msg.best_f1 == pytest.approx(record.best_f1, rel=1e-9)
        assert msg.best_f2 == pytest.approx(record.best_f2, rel=1e-9)
        assert msg.hypervolume == pytest.approx(record.hypervolume, rel=1e-9)
    assert [m.elapsed for m in messages] == sorted(m.elapsed for m in messages)
    assert log.count("generation ") >= 3


def test_a_killed_and_a_stalled_sim_node_lose_nothing(
        ros_domain_id: int, node_log_dir: Path, tmp_path: Path, small_config: Path) -> None:
    """SIGKILL of /sim1 after the first generation: its design moves to /sim0. Then
    SIGSTOP of /sim0, the last node: the tuner waits (bounded) with an empty pool; after
    SIGCONT /sim0 answers its retry and rejoins. Same front as in process."""
    out = tmp_path / "killed"
    generations = 20
    reference = in_process(small_config, generations)
    with sim_pool(ros_domain_id, node_log_dir, killable=1) as sims:
        tuner = start_tuner(ros_domain_id, node_log_dir, small_config, out,
                            f"generations:={generations}", "call_timeout:=2.0",
                            "retry_interval:=0.5")
        # the first generation starts with the whole pool (start_grace)
        tuner.wait_for_log(r"sim node /sim1/sim_node joined the pool", 60.0)
        tuner.wait_for_log(rf"generation 1/{generations}", 60.0)
        assert "2 sim node(s) in the pool" in tuner.log_text(), tuner.log_tail()
        os.killpg(sims[1].pid, signal.SIGKILL)
        tuner.wait_for_log(r"sim node /sim1/sim_node did not answer", 30.0)
        os.killpg(sims[0].pid, signal.SIGSTOP)
        try:
            tuner.wait_for_log(r"sim node /sim0/sim_node did not answer", 30.0)
        finally:
            os.killpg(sims[0].pid, signal.SIGCONT)
        tuner.wait_for_log(r"sim node /sim0/sim_node is back in the pool", 30.0)
        assert finish(tuner) == 0, tuner.log_tail()
        assert sims[0].running()
    log = tuner.log_text()
    assert "starts again on another node; dropped from the pool" in log
    assert "in the pool: none" in log
    assert f"done: {generations} generations" in log
    assert_same_front(out, reference)
    history = (out / "history.csv").read_text().splitlines()
    assert len(history) == generations + 1  # no generation lost


def test_without_sim_nodes_it_fails_after_the_bounded_wait(
        ros_domain_id: int, node_log_dir: Path, tmp_path: Path, small_config: Path) -> None:
    tuner = start_tuner(ros_domain_id, node_log_dir, small_config, tmp_path / "none",
                        "wait_timeout:=1.0", namespaces="[/nobody]")
    assert finish(tuner, 30.0) == 1
    errors = [line for line in tuner.log_text().splitlines() if "[ERROR]" in line]
    assert len(errors) == 1, errors
    assert "no sim node in the pool for 1 s" in errors[0]
    assert "/nobody/sim_node: waiting for its services" in errors[0]


@pytest.mark.parametrize("param, message", [
    ("population:=2", "'population' = 2 must be 0 (the config's) or at least 4"),
    ("config:=/nonexistent/tuning.yaml", "cannot read tuning config /nonexistent/tuning.yaml"),
    ("handling_bag:=/nonexistent/bag", "handling benchmark bag /nonexistent/bag does not exist"),
])
def test_bad_input_exits_2_with_one_line(ros_domain_id: int, node_log_dir: Path,
                                         tmp_path: Path, small_config: Path, param: str,
                                         message: str) -> None:
    tuner = start_tuner(ros_domain_id, node_log_dir, small_config, tmp_path / "bad", param,
                        "wait_timeout:=1.0")
    assert finish(tuner, 30.0) == 2
    errors = [line for line in tuner.log_text().splitlines() if line.strip()]
    errors = [line for line in errors if "[ERROR]" in line]
    assert len(errors) == 1 and message in errors[0], tuner.log_text()


def test_two_nodes_answering_for_one_namespace_are_warned_about(
        ros_domain_id: int, node_log_dir: Path, tmp_path: Path, small_config: Path) -> None:
    """A second node named /dup/sim_node on the graph (here an in-test node without
    services: sim_node itself refuses to start twice): the tuner warns when the sim node
    joins."""
    from rclpy.node import Node

    with running_node(executable_command("sim_node", "--ros-args", "-r", "__ns:=/dup",
                                         "-p", "mode:=lockstep"),
                      domain_id=ros_domain_id, log_dir=node_log_dir, name="sim_dup",
                      ready="sim_node ready"), \
            ros_test_node(domain_id=ros_domain_id) as rt:
        twin = Node("sim_node", namespace="/dup", context=rt.context,
                    start_parameter_services=False)
        try:
            rt.wait_for(lambda: rt.node.get_node_names_and_namespaces().count(
                ("sim_node", "/dup")) == 2, 15.0, "both /dup/sim_node on the graph")
            # two generations: the tuner looks at the join and after each generation
            tuner = start_tuner(ros_domain_id, node_log_dir, small_config, tmp_path / "dup",
                                "generations:=2", namespaces="[/dup]")
            assert finish(tuner) == 0, tuner.log_tail()
        finally:
            twin.destroy_node()
    warnings = [line for line in tuner.log_text().splitlines()
                if "2 nodes on the graph are named /dup/sim_node" in line]
    assert len(warnings) == 1 and "[WARN]" in warnings[0], tuner.log_tail()
