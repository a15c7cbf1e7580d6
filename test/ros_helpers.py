"""Helpers for tests that talk ROS 2 over DDS, on this machine only.

Three pieces, all with bounded waits:

* ROS domains: :func:`acquire_domain_id` leases a ``ROS_DOMAIN_ID`` in 1..101 that no other
  test process on this machine holds (an ``flock`` per id, released when the lease is
  released or its process dies). The fixtures ``ros_domain_id`` (per test) and
  ``ros_domain_id_module`` (per test module) in ``conftest.py`` use it.
* Node processes: :func:`running_node` starts a real process (``python -m module``, a script,
  or an installed executable from ``install/vehicle_roll_sim/lib/vehicle_roll_sim``) in that
  domain with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, writes its stdout and stderr to a
  log file, waits for it to be ready, and stops it like Ctrl-C would: SIGINT, a bounded
  wait, then SIGTERM and SIGKILL. A process that does not exit after SIGINT, or exits with
  an unexpected code, fails the test.
* In-test ROS: :func:`ros_test_node` gives a node in its own rclpy ``Context`` whose executor
  spins in a background thread, with :meth:`RosTestNode.wait_for`,
  :meth:`RosTestNode.call` and :meth:`RosTestNode.collect`. Only the public rclpy API.
"""

from __future__ import annotations

import contextlib
import fcntl
import itertools
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, Generic, NoReturn, TypeVar

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
INSTALL_DIR = REPO_ROOT / "install"
EXECUTABLE_DIR = INSTALL_DIR / "vehicle_roll_sim" / "lib" / "vehicle_roll_sim"

DOMAIN_ID_MIN = 1
DOMAIN_ID_MAX = 101  # the ids whose ports never collide with the ephemeral range
LOCALHOST = "LOCALHOST"

_lease_counter = itertools.count()


# ------------------------------------------------------------------------------- domains
@dataclass
class DomainLease:
    """A ``ROS_DOMAIN_ID`` held by this process until :meth:`release`."""

    domain_id: int
    _lock_file: IO[bytes] | None = field(repr=False)

    def release(self) -> None:
        if self._lock_file is not None:
            self._lock_file.close()  # closing drops the flock
            self._lock_file = None

    def __enter__(self) -> DomainLease:
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


def acquire_domain_id(timeout: float = 30.0, lock_dir: Path | None = None) -> DomainLease:
    """Lease a domain id in 1..101 that no other process using this helper holds.

    The search starts at a place derived from the pid and a per-process counter, so
    parallel test runs spread over the range; each id is guarded by an ``flock`` on
    ``$TMPDIR/vrs-ros-domains/<id>.lock``.
    """
    directory = lock_dir or Path(tempfile.gettempdir()) / "vrs-ros-domains"
    directory.mkdir(parents=True, exist_ok=True)
    span = DOMAIN_ID_MAX - DOMAIN_ID_MIN + 1
    start = (os.getpid() * 7 + next(_lease_counter)) % span
    deadline = time.monotonic() + timeout
    while True:
        for offset in range(span):
            domain_id = DOMAIN_ID_MIN + (start + offset) % span
            lock_file = (directory / f"{domain_id}.lock").open("wb")
            try:
                fcntl.flock(lock_file, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                lock_file.close()
                continue
            return DomainLease(domain_id, lock_file)
        if time.monotonic() > deadline:
            raise RuntimeError(f"no free ROS domain id in {DOMAIN_ID_MIN}..{DOMAIN_ID_MAX} "
                               f"within {timeout} s (locks in {directory})")
        time.sleep(0.2)


def ros_environment(domain_id: int, base: Mapping[str, str] | None = None,
                    **extra: str) -> dict[str, str]:
    """The environment for a node process: ``base`` (default: this process's) with the
    domain id, DDS kept on this machine, and unbuffered, uncoloured output."""
    env = dict(os.environ if base is None else base)
    env.update(
        ROS_DOMAIN_ID=str(domain_id),
        ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST,
        PYTHONUNBUFFERED="1",
        RCUTILS_LOGGING_BUFFERED_STREAM="0",
        RCUTILS_COLORIZED_OUTPUT="0",
    )
    env.update(extra)
    return env


# ------------------------------------------------------------------------- node processes
def module_command(module: str, *args: str) -> list[str]:
    """``python -m module args...`` with this interpreter (the venv's Python)."""
    return [sys.executable, "-m", module, *args]


def script_command(script: Path | str, *args: str) -> list[str]:
    """``python script args...`` with this interpreter."""
    return [sys.executable, str(script), *args]


def executable_command(name: str, *args: str) -> list[str]:
    """An installed executable, e.g. ``executable_command("sim_node", "--ros-args", ...)``."""
    path = EXECUTABLE_DIR / name
    if not path.is_file():
        pytest.fail(f"executable {name} is not installed in {EXECUTABLE_DIR} (run make setup)")
    return [str(path), *args]


@dataclass
class NodeProcess:
    """A node process started by :func:`start_node`, logging to :attr:`log_path`."""

    name: str
    command: list[str]
    process: subprocess.Popen[bytes]
    log_path: Path

    @property
    def pid(self) -> int:
        return self.process.pid

    def running(self) -> bool:
        return self.process.poll() is None

    def log_text(self) -> str:
        try:
            return self.log_path.read_text(encoding="utf-8", errors="replace")
        except FileNotFoundError:
            return ""

    def log_tail(self, lines: int = 40) -> str:
        return "\n".join(self.log_text().splitlines()[-lines:])

    def _fail(self, message: str) -> NoReturn:
        pytest.fail(f"{self.name}: {message}; log {self.log_path}:\n{self.log_tail()}",
                    pytrace=False)

    def wait_until(self, predicate: Callable[[], bool], timeout: float = 30.0,
                   what: str = "condition", poll: float = 0.05) -> None:
        """Wait until ``predicate()`` is true; fail if the process exits or time runs out."""
        deadline = time.monotonic() + timeout
        while not predicate():
            if not self.running():
                self._fail(f"exited with code {self.process.returncode} "
                           f"while waiting for {what}")
            if time.monotonic() > deadline:
                self._fail(f"no {what} within {timeout} s")
            time.sleep(poll)

    def wait_for_log(self, pattern: str, timeout: float = 30.0) -> re.Match[str]:
        """Wait until the log matches the regular expression ``pattern``; return the match."""
        regex = re.compile(pattern, re.MULTILINE)
        found: list[re.Match[str]] = []

        def matched() -> bool:
            match = regex.search(self.log_text())
            if match:
                found.append(match)
            return match is not None

        self.wait_until(matched, timeout, what=f"log line matching {pattern!r}")
        return found[0]

    def wait_exit(self, timeout: float) -> int | None:
        """The exit code, or None if the process is still running after ``timeout`` s."""
        try:
            return self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            return None

    def _signal(self, signum: int) -> None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(self.process.pid, signum)  # its own session: the node and its children

    def stop(self, timeout: float = 10.0,
             ok_returncodes: Collection[int] | None = (0,)) -> int:
        """Stop like Ctrl-C: SIGINT, wait up to ``timeout`` s, then SIGTERM and SIGKILL.

        Fails the test when the process needed more than SIGINT, or (unless
        ``ok_returncodes`` is None) when it exited with a code not in ``ok_returncodes``,
        also when it had already exited on its own before.
        """
        already = self.process.poll()
        if already is None:
            self._signal(signal.SIGINT)
            code = self.wait_exit(timeout)
            if code is None:
                self._signal(signal.SIGTERM)
                if self.wait_exit(5.0) is None:
                    self._signal(signal.SIGKILL)
                    self.wait_exit(5.0)
                self._fail(f"did not exit within {timeout} s of SIGINT (killed)")
        else:
            code = already
        self._signal(signal.SIGKILL)  # leave no stray children behind
        assert code is not None
        if ok_returncodes is not None and code not in ok_returncodes:
            how = "had exited by itself" if already is not None else "exited after SIGINT"
            self._fail(f"{how} with code {code}, expected one of {sorted(ok_returncodes)}")
        return code


def _default_name(command: Sequence[str]) -> str:
    if len(command) > 2 and command[0] == sys.executable and command[1] == "-m":
        return command[2].rsplit(".", 1)[-1]
    if len(command) > 1 and command[0] == sys.executable:
        return Path(command[1]).stem
    return Path(command[0]).name


def start_node(command: Sequence[str], *, domain_id: int, log_dir: Path,
               name: str | None = None, env: Mapping[str, str] | None = None,
               cwd: Path | None = None) -> NodeProcess:
    """Start ``command`` in domain ``domain_id``; stdout and stderr go to
    ``log_dir/<name>.log``. ``env`` replaces the base environment (see
    :func:`ros_environment`). Prefer :func:`running_node`, which also stops it."""
    name = name or _default_name(command)
    log_dir.mkdir(parents=True, exist_ok=True)
    log_path = log_dir / f"{name}.log"
    environment = ros_environment(domain_id, env)
    environment.setdefault("ROS_LOG_DIR", str(log_dir / "ros-log"))  # not ~/.ros/log
    with open(log_path, "wb") as log:
        process = subprocess.Popen(
            list(command), stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
            env=environment, cwd=cwd or REPO_ROOT,
            start_new_session=True,
        )
    return NodeProcess(name, list(command), process, log_path)


@contextlib.contextmanager
def running_node(command: Sequence[str], *, domain_id: int, log_dir: Path,
                 name: str | None = None, env: Mapping[str, str] | None = None,
                 cwd: Path | None = None,
                 ready: str | Callable[[NodeProcess], bool] | None = None,
                 ready_timeout: float = 30.0, stop_timeout: float = 10.0,
                 ok_returncodes: Collection[int] | None = (0,)) -> Iterator[NodeProcess]:
    """Run a node process for the duration of the ``with`` block.

    ``ready`` is a regular expression its log must match, or a predicate on the
    :class:`NodeProcess` (e.g. one asking a :class:`RosTestNode` whether a service is up);
    the block starts once it holds (at most ``ready_timeout`` s). On leaving, the process is
    stopped with :meth:`NodeProcess.stop`.
    """
    node = start_node(command, domain_id=domain_id, log_dir=log_dir, name=name, env=env,
                      cwd=cwd)
    try:
        if isinstance(ready, str):
            node.wait_for_log(ready, ready_timeout)
        elif ready is not None:
            node.wait_until(lambda: ready(node), ready_timeout, what="readiness")
        yield node
    except BaseException:
        with contextlib.suppress(BaseException):  # the original failure is the news
            node.stop(stop_timeout, ok_returncodes=None)
        raise
    node.stop(stop_timeout, ok_returncodes=ok_returncodes)


# --------------------------------------------------------------------------- in-test ROS
MsgT = TypeVar("MsgT")


class Collector(Generic[MsgT]):
    """Messages received on one topic, in arrival order (filled by the executor thread)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._messages: list[MsgT] = []
        self.subscription: Any = None

    def __call__(self, message: MsgT) -> None:
        with self._lock:
            self._messages.append(message)

    @property
    def messages(self) -> list[MsgT]:
        with self._lock:
            return list(self._messages)

    def __len__(self) -> int:
        with self._lock:
            return len(self._messages)

    def clear(self) -> None:
        with self._lock:
            self._messages.clear()


class RosTestNode:
    """A node in its own rclpy context, spun by a background thread (see
    :func:`ros_test_node`). Create publishers, subscriptions and clients on :attr:`node`."""

    def __init__(self, node: Any, context: Any) -> None:
        self.node = node
        self.context = context

    def wait_for(self, predicate: Callable[[], bool], timeout: float = 10.0,
                 what: str = "condition", poll: float = 0.02) -> None:
        """Wait until ``predicate()`` is true; fail the test after ``timeout`` s."""
        deadline = time.monotonic() + timeout
        while not predicate():
            if time.monotonic() > deadline:
                pytest.fail(f"timed out after {timeout} s waiting for {what}", pytrace=False)
            time.sleep(poll)

    def wait_for_service(self, client: Any, timeout: float = 15.0) -> None:
        self.wait_for(client.service_is_ready, timeout, what=f"service {client.srv_name}")

    def call(self, client: Any, request: Any, timeout: float = 15.0) -> Any:
        """Call a service (waiting for it first) and return the response."""
        self.wait_for_service(client, timeout)
        future = client.call_async(request)
        self.wait_for(future.done, timeout, what=f"response of {client.srv_name}")
        exception = future.exception()
        if exception is not None:
            raise exception
        return future.result()

    def collect(self, msg_type: type[MsgT], topic: str, qos: Any = 10) -> Collector[MsgT]:
        """Subscribe ``topic`` and keep every message received."""
        collector: Collector[MsgT] = Collector()
        collector.subscription = self.node.create_subscription(msg_type, topic, collector, qos)
        return collector

    def wait_for_messages(self, collector: Collector[Any], count: int = 1,
                          timeout: float = 10.0) -> list[Any]:
        self.wait_for(lambda: len(collector) >= count, timeout,
                      what=f"{count} message(s) on {collector.subscription.topic_name}")
        return collector.messages


@contextlib.contextmanager
def ros_test_node(name: str = "test_node", *, domain_id: int,
                  namespace: str | None = None) -> Iterator[RosTestNode]:
    """A :class:`RosTestNode` in domain ``domain_id``; everything is shut down on exit."""
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.signals import SignalHandlerOptions

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = LOCALHOST  # read by rcl at init
    context = Context()
    rclpy.init(context=context, domain_id=domain_id,
               signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node(name, namespace=namespace, context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    stop = threading.Event()
    errors: list[BaseException] = []

    def spin() -> None:
        try:
            while not stop.is_set() and context.ok():
                executor.spin_once(timeout_sec=0.05)
        except BaseException as err:  # surfaced when the block ends
            errors.append(err)

    thread = threading.Thread(target=spin, name=f"spin-{name}", daemon=True)
    thread.start()
    try:
        yield RosTestNode(node, context)
    finally:
        stop.set()
        thread.join(timeout=10.0)
        alive = thread.is_alive()
        if not alive:
            executor.shutdown(timeout_sec=5.0)
            node.destroy_node()
        context.try_shutdown()
        if alive:
            pytest.fail(f"executor thread of {name} did not stop within 10 s")
        if errors:
            raise errors[0]
