"""sim_node: the vehicle roll simulator as a ROS 2 node.

Topics (relative names, so namespaces work):

* subscribes ``driver_input`` (DriverInput), ``road_input`` (RoadInput), ``arb_command``
  (AntiRollBarCommand): reliable, volatile, keep last 1000;
* publishes ``roll_state`` (RollState), ``wheel_states`` (WheelStates), ``imu``
  (sensor_msgs/Imu): reliable, keep last 1000 (a sample the writer refuses because a
  subscriber is behind is retried, see ``publishing``); ``~/dropped_input_count``
  (std_msgs/UInt64, transient local, depth 1): how many input messages were dropped
  because a value was non-finite or out of range (also logged, throttled);
  ``/clock`` when ``publish_clock`` is true.
* services ``~/reset`` (ResetSimulation), ``~/run_scenario`` (RunScenario).

Parameters: ``model`` ('4dof' | '14dof'), every vehicle parameter (see
``vehicle_roll_sim.physics.params.PARAMETER_SPECS``; double, with unit and range), ``dt`` (s,
0 = the model's default), ``publish_rate`` (Hz, realtime mode), ``mode`` ('realtime' |
'lockstep'), ``publish_clock``, ``frame_id``, ``initial_speed`` (m/s). ``mode``,
``publish_rate`` and ``publish_clock`` are read-only (fixed at start). Values are checked
when set (range, and the combination: a VehicleParameters is built from the candidate
values); a refused set leaves every parameter as it was. A change of ``model``, ``dt``,
``initial_speed`` or a vehicle parameter takes effect at the next ``~/reset`` (a reset
with empty lists applies them); until then the node keeps simulating with the parameters
in force. ``~/reset`` applies the model, the named parameters and the initial speed
atomically, resets the state to equilibrium and sets the ROS parameters to the values now
in force.

Modes:

* realtime: every period of ``publish_rate`` (node clock, or the steady clock when the
  node publishes ``/clock`` itself) the model advances in fixed steps of ``dt`` from the
  latest inputs, held constant (zero-order hold), to the time elapsed since the reset in
  whole periods (a late tick is caught up: simulation time never drifts from the
  clock), and publishes the outputs stamped with the time the state belongs to: reset
  time + simulation time on the node's clock, or the simulation time itself when
  ``publish_clock`` is true (then ``/clock`` carries it, starting at 0 at each reset).
  The ticks come from a pacing thread that sleeps to absolute deadlines (an executor
  timer wakes with about ten times the jitter); with ``use_sim_time`` (set at start) a
  ROS timer on the ``/clock`` time paces them instead.
* lockstep: the model advances exactly to each input stamp and the outputs carry that
  stamp (deterministic replay). Protocol (the benchmark player follows it): for every
  sample the publisher sends ``road_input`` (stamp t), then ``driver_input`` (stamp t).
  Stamp t is processed once driver_input(t) has arrived and either a road_input with
  stamp >= t has arrived or ``road_input`` has no publishers (then the road is flat); the
  road used is the road_input stamped exactly t, else the latest one before t. The first
  stamp processed after start-up, a reset, or a stamp going backwards (a replay starting
  again) starts a run: simulation time is the stamp minus that first stamp, and the
  state starts at equilibrium at that sample's target speed (as ``vrs simulate --inputs``
  does). Inputs between samples are interpolated linearly, as ``engine.simulate`` does.
  The active roll moment used for stamp t is the latest arb_command received before t is
  processed. While ``arb_command`` has a publisher, stamp t_i also waits for an
  arb_command stamped >= t_(i-1): a controller that answers each roll_state(t) with
  arb_command(t) therefore acts with exactly one sample of delay, deterministically. A
  sample that has waited 1 s (wall time) for its road or command is processed with what
  has arrived (warning); a controller that missed the wait is not waited for again in
  that run.

Bad input messages (non-finite, or outside the plausibility limits of
``vehicle_roll_sim.nodes.conversions``) are dropped, never integrated.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections import deque
from typing import Any

import numpy as np
import rclpy
from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu
from std_msgs.msg import UInt64

from vehicle_roll_sim.errors import ParameterError, ScenarioError, SimulationDiverged, VrsError
from vehicle_roll_sim.nodes import conversions as conv
from vehicle_roll_sim.nodes import parameters as prm
from vehicle_roll_sim.nodes import prefer_synchronous_publishing
from vehicle_roll_sim.nodes.publishing import publish_reliably
from vehicle_roll_sim.physics.engine import (
    DEFAULT_DT,
    MAX_DT,
    MIN_DT,
    MODELS,
    Stepper,
    check_dt,
    simulate,
)
from vehicle_roll_sim.physics.layout import (
    CH_LATERAL_SPEED,
    CH_LONGITUDINAL_SPEED,
    CH_YAW_RATE,
    PITCH_RATE,
)
from vehicle_roll_sim.physics.params import PARAMETER_NAMES, PARAMETER_SPECS, VehicleParameters
from vehicle_roll_sim_msgs.msg import (
    AntiRollBarCommand,
    DriverInput,
    RoadInput,
    RollState,
    WheelStates,
)
from vehicle_roll_sim_msgs.srv import ResetSimulation, RunScenario

NODE_NAME = "sim_node"
QUEUE_DEPTH = 1000
MAX_PENDING = 100_000  # lockstep samples waiting for their road / command
LOCKSTEP_WAIT_TIMEOUT = 1.0  # s of wall time a lockstep sample waits for road / command
COUNT_CACHE_S = 0.2  # s a publisher count is trusted
MODES = ("realtime", "lockstep")
MAX_INITIAL_SPEED = 100.0
MAX_CATCH_UP_TICKS = 100  # realtime: late timer ticks caught up; a larger jump is not

INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=QUEUE_DEPTH,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
OUTPUT_QOS = INPUT_QOS
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK_QOS = QoSProfile(depth=10)


class _Run:
    """One lockstep run: the stepper and the stamps it has processed."""

    def __init__(self, stepper: Stepper, first_ns: int) -> None:
        self.stepper = stepper
        self.first_ns = first_ns
        self.prev_ns: int | None = None
        self.prev_t = 0.0
        self.prev_u = math.nan
        self.arb_synced = True  # wait for the controller's answer to the previous sample
        self.failed = False


class SimNode(Node):
    """The simulator; see the module docstring for topics, modes and parameters."""

    def __init__(self, **kwargs: Any) -> None:
        # before Node.__init__: the context destroys a node that failed to start, and
        # destroy_node stops the pacing thread
        self._rt_stop = threading.Event()
        self._pacer: threading.Thread | None = None
        super().__init__(NODE_NAME, **kwargs)
        defaults = VehicleParameters()
        self.declare_parameter("model", "14dof", prm.string_descriptor(
            "vehicle model", choices=tuple(MODELS)))
        self._vehicle_values = prm.declare_vehicle_parameters(self, defaults)
        self.declare_parameter("dt", 0.0, prm.double_descriptor(
            f"integration step [s]; 0 = the model's default "
            f"({DEFAULT_DT['14dof']:g} s for 14dof, {DEFAULT_DT['4dof']:g} s for 4dof); "
            f"else within [{MIN_DT:g}, {MAX_DT:g}] s", 0.0, MAX_DT))
        self.declare_parameter("publish_rate", 100.0, prm.double_descriptor(
            "realtime mode: output rate [Hz]", 1.0, 1000.0, read_only=True))
        self.declare_parameter("mode", "realtime", prm.string_descriptor(
            "realtime (timer-paced, zero-order hold of the latest inputs) or lockstep "
            "(advance to each input stamp)", choices=MODES, read_only=True))
        self.declare_parameter("publish_clock", False, prm.bool_descriptor(
            "publish /clock with the simulation time (realtime) or the processed input "
            "stamp (lockstep)", read_only=True))
        self.declare_parameter("frame_id", "base_link", prm.string_descriptor(
            "frame_id of the published headers"))
        self.declare_parameter("initial_speed", 0.0, prm.double_descriptor(
            "speed of the equilibrium a reset starts from [m/s] (realtime mode and "
            "~/run_scenario; a lockstep run starts at its first target speed)",
            0.0, MAX_INITIAL_SPEED))

        self._model = str(self.get_parameter("model").value)
        self._dt_setting = float(self.get_parameter("dt").value)
        self._initial_speed = float(self.get_parameter("initial_speed").value)
        self._mode = str(self.get_parameter("mode").value)
        self._publish_rate = float(self.get_parameter("publish_rate").value)
        self._publish_clock = bool(self.get_parameter("publish_clock").value)
        self._frame_id = str(self.get_parameter("frame_id").value)
        problem = self._check_settings(self._model, self._dt_setting, self._initial_speed,
                                       self._mode)
        if problem:
            raise ParameterError(problem)
        self._params = prm.check_vehicle(self._vehicle_values)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._roll_pub = self.create_publisher(RollState, "roll_state", OUTPUT_QOS)
        self._wheel_pub = self.create_publisher(WheelStates, "wheel_states", OUTPUT_QOS)
        self._imu_pub = self.create_publisher(Imu, "imu", OUTPUT_QOS)
        self._dropped_pub = self.create_publisher(UInt64, "~/dropped_input_count",
                                                  LATCHED_QOS)
        self._clock_pub = (self.create_publisher(ClockMsg, "/clock", CLOCK_QOS)
                           if self._publish_clock else None)
        self._out = conv.OutputMessages(self._frame_id)
        self._roll_writer = conv.RollStateWriter(self._frame_id)
        self.dropped_inputs = 0
        self._publish_dropped()

        # lockstep buffers
        self._pending: deque[tuple[int, int, tuple[float, ...]]] = deque()
        self._driver_epoch = 0
        self._last_driver_ns: int | None = None
        self._driver_first_ns: int | None = None
        self._roads: dict[int, deque[tuple[int, tuple[float, ...]]]] = {}
        self._road_label = -1  # the driver epoch the current road stream belongs to
        self._last_road_ns: int | None = None
        self._run_epoch = -1
        self._arb_ns = -1
        self._arb = (0.0, 0.0)
        self._run: _Run | None = None
        self._blocked_since: float | None = None
        self._counts: dict[str, tuple[float, int]] = {}

        # realtime state; the pacing thread and the executor share it under _rt_lock
        self._rt_lock = threading.Lock()
        self.pacer_error: BaseException | None = None
        self._row = conv.neutral_row(self._initial_speed)
        self._row_changed = False
        self._rt_stepper: Stepper | None = None
        self._rt_tick = 0
        self._rt_prev_u = math.nan
        self._rt_period_ns = int(round(1e9 / self._publish_rate))

        # inputs as raw CDR: parsed with struct, no Python message objects per sample
        self.create_subscription(DriverInput, "driver_input", self._on_driver_raw, INPUT_QOS,
                                 raw=True)
        self.create_subscription(RoadInput, "road_input", self._on_road_raw, INPUT_QOS,
                                 raw=True)
        self.create_subscription(AntiRollBarCommand, "arb_command", self._on_arb, INPUT_QOS)
        self.create_service(ResetSimulation, "~/reset", self._on_reset)
        self.create_service(RunScenario, "~/run_scenario", self._on_run_scenario)

        if self._mode == "realtime":
            # with publish_clock the node makes the time itself, from the steady clock
            self._rt_clock = (Clock(clock_type=ClockType.STEADY_TIME) if self._publish_clock
                              else self.get_clock())
            self._reset_realtime()
            if self.get_parameter("use_sim_time").value and not self._publish_clock:
                self.create_timer(1.0 / self._publish_rate, self._on_tick,
                                  clock=self._rt_clock)
            else:
                # a short GIL switch interval: the pacer gets the interpreter within
                # 0.5 ms of its deadline even while a callback runs Python code
                sys.setswitchinterval(0.0005)
                self._pacer = threading.Thread(target=self._pace, name="sim_node_pacer",
                                               daemon=True)
                self._pacer.start()
        else:
            self.create_timer(0.05, self._drain)
        self.get_logger().info(
            f"sim_node ready: model {self._model}, mode {self._mode}, dt {self._dt:g} s"
            + (f", {self._publish_rate:g} Hz" if self._mode == "realtime" else ""))

    # ----------------------------------------------------------------------- settings
    @property
    def _dt(self) -> float:
        return self._dt_setting or DEFAULT_DT[self._model]

    @staticmethod
    def _check_settings(model: str, dt: float, initial_speed: float, mode: str) -> str:
        if model not in MODELS:
            return f"parameter 'model' = {model!r} must be one of: {', '.join(MODELS)}"
        if mode not in MODES:
            return f"parameter 'mode' = {mode!r} must be one of: {', '.join(MODES)}"
        if dt != 0.0:
            try:
                check_dt(dt)
            except ScenarioError:
                return (f"parameter 'dt' = {dt!r} s is outside [{MIN_DT:g}, {MAX_DT:g}] s "
                        "(or 0 for the model's default)")
        if not (math.isfinite(initial_speed) and 0.0 <= initial_speed <= MAX_INITIAL_SPEED):
            return (f"parameter 'initial_speed' = {initial_speed!r} m/s is outside "
                    f"[0, {MAX_INITIAL_SPEED:g}] m/s")
        return ""

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = prm.values_of(parameters)
        vehicle = dict(self._vehicle_values)
        vehicle.update({k: v for k, v in changes.items() if k in PARAMETER_SPECS})
        model = str(changes.get("model", self.get_parameter("model").value))
        dt = float(changes.get("dt", self.get_parameter("dt").value))
        speed = float(changes.get("initial_speed", self.get_parameter("initial_speed").value))
        problem = self._check_settings(model, dt, speed, self._mode)
        if problem:
            return prm.refuse(problem)
        try:
            prm.check_vehicle(vehicle)
        except ParameterError as err:
            return prm.refuse(str(err))
        self._vehicle_values = vehicle
        if "frame_id" in changes:
            with self._rt_lock:
                self._frame_id = str(changes["frame_id"])
                self._out.set_frame_id(self._frame_id)
                self._roll_writer.set_frame_id(self._frame_id)
        return prm.accept()

    # ------------------------------------------------------------------- bad inputs
    def _drop(self, what: str, problem: str) -> None:
        self.dropped_inputs += 1
        self._publish_dropped()
        self.get_logger().warning(
            f"dropped {what}: {problem} ({self.dropped_inputs} dropped so far)",
            throttle_duration_sec=1.0)

    def _publish_dropped(self) -> None:
        self._dropped_pub.publish(UInt64(data=self.dropped_inputs))

    # ----------------------------------------------------------------------- inputs
    def _on_driver_raw(self, data: bytes) -> None:
        parsed = conv.parse_stamped_doubles(data, 5)
        if parsed is None:  # not plain CDR: let rclpy decode it
            msg = deserialize_message(data, DriverInput)
            parsed = (conv.stamp_to_ns(msg.header.stamp), (
                msg.steering_wheel_angle, msg.road_wheel_angle_fl, msg.road_wheel_angle_fr,
                msg.target_speed, msg.drive_torque))
        self._on_driver(*parsed)

    def _on_road_raw(self, data: bytes) -> None:
        parsed = conv.parse_stamped_doubles(data, 4)
        if parsed is None:
            msg = deserialize_message(data, RoadInput)
            parsed = (conv.stamp_to_ns(msg.header.stamp), tuple(float(h) for h in msg.height))
        self._on_road(*parsed)

    def _on_driver(self, stamp: int, values: tuple[float, ...]) -> None:
        problem = conv.driver_values_problem(values)
        if problem:
            self._drop("driver_input", problem)
            return
        if self._mode == "realtime":
            with self._rt_lock:
                self._row[0:5] = values
                self._row_changed = True
            return
        if self._last_driver_ns is None or stamp <= self._last_driver_ns:
            if self._last_driver_ns is not None:
                self._driver_epoch += 1  # the stamps started again: a new run
            self._driver_first_ns = stamp
        self._last_driver_ns = stamp
        if len(self._pending) >= MAX_PENDING:
            self._pending.popleft()
            self._drop("a waiting lockstep sample", f"more than {MAX_PENDING} waiting")
        self._pending.append((self._driver_epoch, stamp, values))
        self._drain()

    def _on_road(self, stamp: int, heights: tuple[float, ...]) -> None:
        problem = conv.road_values_problem(heights)
        if problem:
            self._drop("road_input", problem)
            return
        if self._mode == "realtime":
            with self._rt_lock:
                conv.set_road(self._row, heights)
                self._row_changed = True
            return
        if self._last_road_ns is None or stamp <= self._last_road_ns:
            # a road stream starts: it belongs to the driver stream that starts with the
            # same stamp (the current one when its driver_input came first, else the next)
            if self._last_driver_ns is None or (
                    self._driver_epoch not in self._roads
                    and self._driver_first_ns == stamp):
                self._road_label = self._driver_epoch
            else:
                self._road_label = self._driver_epoch + 1
            self._roads[self._road_label] = deque()
        self._last_road_ns = stamp
        self._roads[self._road_label].append((stamp, heights))
        self._drain()

    def _on_arb(self, msg: AntiRollBarCommand) -> None:
        problem = conv.arb_command_problem(msg)
        if problem:
            self._drop("arb_command", problem)
            return
        if self._mode == "realtime":
            with self._rt_lock:
                conv.set_roll_moment(self._row, msg.roll_moment_front,
                                     msg.roll_moment_rear)
                self._row_changed = True
            return
        self._arb = (float(msg.roll_moment_front), float(msg.roll_moment_rear))
        self._arb_ns = max(self._arb_ns, conv.stamp_to_ns(msg.header.stamp))
        self._drain()

    def _publisher_count(self, topic: str) -> int:
        now = time.monotonic()
        cached = self._counts.get(topic)
        if cached is not None and now - cached[0] < COUNT_CACHE_S:
            return cached[1]
        count = self.count_publishers(topic)
        self._counts[topic] = (now, count)
        return count

    # --------------------------------------------------------------------- lockstep
    def _road_ready(self, epoch: int, stamp: int) -> bool:
        roads = self._roads.get(epoch)
        if roads and roads[-1][0] >= stamp:
            return True
        if self._road_label > epoch:
            return True  # the road has moved on to a later replay: this one is complete
        return self._publisher_count("road_input") == 0

    def _road_for(self, epoch: int, stamp: int) -> tuple[float, ...]:
        for old in [e for e in self._roads if e < epoch]:
            del self._roads[old]
        roads = self._roads.get(epoch)
        if not roads:
            return (0.0, 0.0, 0.0, 0.0)
        while len(roads) >= 2 and roads[1][0] <= stamp:
            roads.popleft()
        if roads[0][0] <= stamp:
            return roads[0][1]
        return (0.0, 0.0, 0.0, 0.0)

    def _arb_ready(self, epoch: int) -> bool:
        run = self._run
        if run is None or run.prev_ns is None or not run.arb_synced \
                or epoch != self._run_epoch:
            return True
        if self._arb_ns >= run.prev_ns:
            return True
        return self._publisher_count("arb_command") == 0

    def _drain(self) -> None:
        """Process every pending lockstep sample whose inputs are complete."""
        while self._pending:
            epoch, stamp, driver = self._pending[0]
            road_ok = self._road_ready(epoch, stamp)
            arb_ok = self._arb_ready(epoch)
            if not (road_ok and arb_ok):
                now = time.monotonic()
                if self._blocked_since is None:
                    self._blocked_since = now
                    return
                if now - self._blocked_since < LOCKSTEP_WAIT_TIMEOUT:
                    return
                if not arb_ok and self._run is not None:
                    self._run.arb_synced = False
                    self.get_logger().warning(
                        "lockstep: no arb_command answering the previous sample within "
                        f"{LOCKSTEP_WAIT_TIMEOUT:g} s; not waiting for the controller for "
                        "the rest of this run")
                if not road_ok:
                    self.get_logger().warning(
                        f"lockstep: no road_input stamped >= {stamp} ns within "
                        f"{LOCKSTEP_WAIT_TIMEOUT:g} s; using the latest road before it",
                        throttle_duration_sec=2.0)
            self._blocked_since = None
            self._pending.popleft()
            self._process(epoch, stamp, driver, self._road_for(epoch, stamp))

    def _process(self, epoch: int, stamp: int, driver: tuple[float, ...],
                 road: tuple[float, ...]) -> None:
        run = self._run
        if run is None or epoch != self._run_epoch:
            if run is not None and epoch != self._run_epoch:
                self.get_logger().info("lockstep: input stamps started again: new run")
            try:
                stepper = Stepper(self._params, model=self._model, dt=self._dt,
                                           initial_speed=float(driver[3]))
            except ScenarioError as err:
                self.get_logger().error(f"lockstep: cannot start a run: {err}")
                return
            if run is not None and self._arb_ns >= run.first_ns:
                self._arb = (0.0, 0.0)  # a controller's answers to the last run are stale
            self._arb_ns = -1
            run = self._run = _Run(stepper, stamp)
            self._run_epoch = epoch
        if run.failed:
            return
        row = conv.neutral_row()
        row[0:5] = driver
        conv.set_road(row, road)
        conv.set_roll_moment(row, *self._arb)
        t = (stamp - run.first_ns) / 1e9
        try:
            ch = run.stepper.advance_to(t, row)
        except SimulationDiverged as err:
            run.failed = True
            self.get_logger().error(f"lockstep run stopped (reset to start again): {err}")
            return
        dt_out = t - run.prev_t
        ax = ((ch[CH_LONGITUDINAL_SPEED] - run.prev_u) / dt_out
              if run.prev_ns is not None and dt_out > 0.0 else 0.0)
        run.prev_ns, run.prev_t, run.prev_u = stamp, t, float(ch[CH_LONGITUDINAL_SPEED])
        self._publish(stamp, ch, float(run.stepper.state[PITCH_RATE]), ax)
        if self._clock_pub is not None:
            self._clock_pub.publish(ClockMsg(clock=conv.ns_to_stamp(stamp)))

    # --------------------------------------------------------------------- realtime
    def _reset_realtime(self) -> None:
        self._rt_stepper = Stepper(self._params, model=self._model, dt=self._dt,
                                   initial_speed=self._initial_speed)
        self._row = conv.neutral_row(self._initial_speed)
        self._row_changed = False
        self._rt_stepper.advance_to(0.0, self._row)
        self._rt_tick = 0
        self._rt_prev_u = self._initial_speed
        self._rt_start_ns = self._rt_clock.now().nanoseconds

    def _pace(self) -> None:
        """The pacing thread: sleep to the next period's absolute deadline on the node's
        clock, then tick. A reset moves the deadlines (it restarts the periods)."""
        period_ns = self._rt_period_ns
        try:
            while not self._rt_stop.is_set():
                with self._rt_lock:
                    deadline_ns = self._rt_start_ns + (self._rt_tick + 1) * period_ns
                delay = (deadline_ns - self._rt_clock.now().nanoseconds) / 1e9
                if delay > 0.0:
                    self._rt_stop.wait(min(delay, 0.1))
                    continue
                with self._rt_lock:
                    self._on_tick()
        except Exception as err:  # noqa: BLE001 - reported, then the node stops
            if self._rt_stop.is_set() or not self.context.ok():
                return  # shutting down: the publishers are gone
            self.pacer_error = err
            self.get_logger().fatal(f"realtime pacing stopped: {err!r}")
            self.context.try_shutdown()

    def destroy_node(self) -> None:
        self._rt_stop.set()
        if self._pacer is not None and self._pacer is not threading.current_thread():
            self._pacer.join(timeout=2.0)
        super().destroy_node()

    def _on_tick(self) -> None:
        """One real-time period: advance to the time elapsed since the reset (in whole
        periods, so a late or missed timer tick is caught up, never drifts) and publish
        the state stamped with the time it belongs to."""
        stepper = self._rt_stepper
        assert stepper is not None
        period_ns = self._rt_period_ns
        period = period_ns / 1e9
        now_ns = self._rt_clock.now().nanoseconds
        elapsed_ns = now_ns - self._rt_start_ns
        # whole periods elapsed, in integers (at the pacer's deadline exactly the next
        # tick): the published state never belongs to the future
        tick = elapsed_ns // period_ns
        if tick > self._rt_tick + MAX_CATCH_UP_TICKS:  # the clock jumped (e.g. /clock began)
            self.get_logger().warning(
                f"realtime: the clock jumped {(elapsed_ns - self._rt_tick * period_ns) / 1e9:.3f}"
                " s ahead; continuing from now instead of simulating the gap")
            tick = self._rt_tick + 1
            self._rt_start_ns = now_ns - tick * period_ns
        if tick <= self._rt_tick:
            if elapsed_ns < 0:  # the clock went backwards (e.g. a replayed /clock)
                self._rt_start_ns = now_ns - self._rt_tick * period_ns
            return
        t_prev = self._rt_tick * period
        try:
            if self._row_changed:  # zero-order hold: the new inputs from now on
                stepper.advance_to(stepper.time, self._row)
                self._row_changed = False
            self._rt_tick = tick
            t = tick * period
            ch = stepper.advance_to(t, self._row)
        except SimulationDiverged as err:
            self.get_logger().error(f"realtime run diverged; reset to equilibrium: {err}")
            self._reset_realtime()
            return
        ax = (ch[CH_LONGITUDINAL_SPEED] - self._rt_prev_u) / (t - t_prev)
        self._rt_prev_u = float(ch[CH_LONGITUDINAL_SPEED])
        sim_ns = tick * period_ns
        if self._clock_pub is not None:
            stamp = sim_ns
            self._clock_pub.publish(ClockMsg(clock=conv.ns_to_stamp(stamp)))
        else:
            stamp = self._rt_start_ns + sim_ns
        self._publish(stamp, ch, float(stepper.state[PITCH_RATE]), ax)

    # ---------------------------------------------------------------------- outputs
    def _publish(self, stamp: int, ch: np.ndarray, pitch_rate: float, ax: float) -> None:
        """Publish the outputs at ``stamp``; ``ax`` is du/dt, m/s^2. A topic without
        subscribers is skipped (the count is DDS's matched count, so a late subscriber
        gets every message from its match on)."""
        # body-frame longitudinal acceleration: du/dt - v r
        ax_body = float(ax) - float(ch[CH_LATERAL_SPEED]) * float(ch[CH_YAW_RATE])
        out = self._out
        wanted = (self._roll_pub.get_subscription_count() > 0,
                  self._wheel_pub.get_subscription_count() > 0,
                  self._imu_pub.get_subscription_count() > 0)
        out.fill(stamp, ch, pitch_rate, ax_body, False, wanted[1], wanted[2])
        stopping = self._rt_stop.is_set
        if wanted[0]:
            publish_reliably(self, self._roll_pub, self._roll_writer.serialise(stamp, ch),
                             stopping)
        if wanted[1]:
            publish_reliably(self, self._wheel_pub, out.wheel_states, stopping)
        if wanted[2]:
            publish_reliably(self, self._imu_pub, out.imu, stopping)

    # --------------------------------------------------------------------- services
    def _effective(self, response: Any) -> None:
        values = self._params.as_dict()
        response.effective_names = list(PARAMETER_NAMES)
        response.effective_values = conv.float_array(
            np.array([values[n] for n in PARAMETER_NAMES]))

    def _on_reset(self, request: ResetSimulation.Request,
                  response: ResetSimulation.Response) -> ResetSimulation.Response:
        names = list(request.parameter_names)
        values = list(request.parameter_values)
        model = request.model or str(self.get_parameter("model").value)
        speed = float(request.initial_speed)
        problem = ""
        if len(names) != len(values):
            problem = (f"parameter_names has {len(names)} entries but parameter_values has "
                       f"{len(values)}")
        elif model not in MODELS:
            problem = f"model {request.model!r} is unknown; choose one of: {', '.join(MODELS)}"
        elif not (math.isfinite(speed) and 0.0 <= speed <= MAX_INITIAL_SPEED):
            problem = (f"initial_speed = {speed!r} m/s is outside "
                       f"[0, {MAX_INITIAL_SPEED:g}] m/s")
        elif len(set(names)) != len(names):
            problem = "parameter_names names a parameter twice"
        candidate = dict(self._vehicle_values)
        if not problem:
            for name, value in zip(names, values, strict=True):
                if name not in PARAMETER_SPECS:
                    problem = f"unknown vehicle parameter '{name}'"
                    break
                candidate[name] = float(value)
        params = self._params
        if not problem:
            try:
                params = prm.check_vehicle(candidate)
            except ParameterError as err:
                problem = str(err)
        if problem:
            response.success = False
            response.message = f"reset refused: {problem}; parameters and state unchanged"
            self._effective(response)
            return response
        # apply: ROS parameters first (so get_parameters agrees), then the model
        updates = [Parameter(n, Parameter.Type.DOUBLE, float(v)) for n, v in candidate.items()
                   if float(self.get_parameter(n).value) != float(v)]
        if model != self.get_parameter("model").value:
            updates.append(Parameter("model", Parameter.Type.STRING, model))
        if speed != float(self.get_parameter("initial_speed").value):
            updates.append(Parameter("initial_speed", Parameter.Type.DOUBLE, speed))
        if updates:
            result = self.set_parameters_atomically(updates)
            if not result.successful:
                response.success = False
                response.message = f"reset refused: {result.reason}"
                self._effective(response)
                return response
        self._params = params
        self._model = model
        self._initial_speed = speed
        self._dt_setting = float(self.get_parameter("dt").value)
        self._run = None
        self._run_epoch = -1
        if self._mode == "realtime":
            with self._rt_lock:
                self._reset_realtime()
        response.success = True
        response.message = (f"reset: model {self._model}, dt {self._dt:g} s, initial speed "
                            f"{speed:g} m/s")
        self._effective(response)
        return response

    def _on_run_scenario(self, request: RunScenario.Request,
                         response: RunScenario.Response) -> RunScenario.Response:
        try:
            inputs, output_time = conv.scenario_inputs(request)
        except (ValueError, ScenarioError) as err:
            response.success = False
            response.message = f"run_scenario refused: {err}"
            return response
        try:
            result = simulate(self._params, inputs, model=self._model, dt=self._dt,
                              output_time=output_time, initial_speed=self._initial_speed)
        except SimulationDiverged as err:
            response.success = False
            response.message = f"run_scenario: simulation diverged: {err}"
            return response
        except ScenarioError as err:
            response.success = False
            response.message = f"run_scenario refused: {err}"
            return response
        response.success = True
        response.message = f"{result.steps} steps of {result.dt:g} s"
        response.roll_angle = conv.float_array(result.channel("roll_angle"))
        response.roll_rate = conv.float_array(result.channel("roll_rate"))
        response.lateral_acceleration = conv.float_array(
            result.channel("lateral_acceleration"))
        response.yaw_rate = conv.float_array(result.channel("yaw_rate"))
        response.wall_time = float(result.wall_time_s)
        return response


def main(args: list[str] | None = None) -> None:
    prefer_synchronous_publishing()
    try:
        with rclpy.init(args=args):
            node = SimNode()
            try:
                rclpy.spin(node)
            finally:
                node.destroy_node()
            if node.pacer_error is not None:
                raise SystemExit(1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (VrsError, ParameterException) as err:  # bad parameters or bag: one clear line
        sys.stderr.write(f"sim_node: error: {err}\n")
        raise SystemExit(2) from None


if __name__ == "__main__":
    main()
