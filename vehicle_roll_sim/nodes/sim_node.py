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

* realtime (:mod:`.pacer`): every period of ``publish_rate`` (node clock, or the steady
  clock when the node publishes ``/clock`` itself) the model advances from the latest
  inputs, held constant, to the time elapsed since the reset in whole periods, and
  publishes the outputs stamped with the time the state belongs to: reset time +
  simulation time on the node's clock, or the simulation time itself when
  ``publish_clock`` is true (then ``/clock`` carries it, starting at 0 at each reset).
  A pacing thread sleeps to the absolute deadlines; with ``use_sim_time`` (set at start)
  a ROS timer on the ``/clock`` time ticks instead.
* lockstep (:mod:`.lockstep`): the model advances exactly to each input stamp and the
  outputs carry that stamp (deterministic replay); road_input(t) before driver_input(t),
  a controller's arb_command(t) answering roll_state(t) acts one sample later; see that
  module for the pairing rules and the 1 s waits.

Bad input messages (non-finite, or outside the plausibility limits of
``vehicle_roll_sim.nodes.sim_io.LIMITS``) are dropped, never integrated.
"""

from __future__ import annotations

import functools
import math
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from sensor_msgs.msg import Imu
from std_msgs.msg import UInt64

from vehicle_roll_sim.errors import ParameterError, ScenarioError, SimulationDiverged
from vehicle_roll_sim.nodes import conversions as conv
from vehicle_roll_sim.nodes import parameters as prm
from vehicle_roll_sim.nodes.codec import clock_message
from vehicle_roll_sim.nodes.lockstep import LockstepPairing
from vehicle_roll_sim.nodes.pacer import Pacer, RealtimeRun
from vehicle_roll_sim.nodes.publishing import publish_reliably
from vehicle_roll_sim.nodes.sim_io import SimOutput, Values
from vehicle_roll_sim.nodes.spin import run_node, spin
from vehicle_roll_sim.physics.engine import (
    DEFAULT_DT,
    MAX_DT,
    MIN_DT,
    MODELS,
    Stepper,
    check_dt,
    simulate,
)
from vehicle_roll_sim.physics.params import PARAMETER_NAMES, PARAMETER_SPECS, VehicleParameters
from vehicle_roll_sim.physics.tyre_table import TyreTables
from vehicle_roll_sim.tyre_file import TYRE_TABLE_KEY, read_tyre_file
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
COUNT_CACHE_S = 0.2  # s a publisher count is trusted
DRAIN_PERIOD_S = 0.05  # lockstep: how often the waits are looked at without new input
MODES = ("realtime", "lockstep")
MAX_INITIAL_SPEED = 100.0

INPUT_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=QUEUE_DEPTH,
                       reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.VOLATILE)
OUTPUT_QOS = INPUT_QOS
LATCHED_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
CLOCK_QOS = QoSProfile(depth=10)


def check_settings(model: str, dt: float, initial_speed: float, mode: str) -> str:
    """Why these node settings are refused ('' when they are fine)."""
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


def reset_problem(request: Any, model: str, current: dict[str, float]
                  ) -> tuple[str, dict[str, float]]:
    """(why a ResetSimulation request is refused or '', the vehicle parameter values it
    asks for) given the values in force."""
    names, values = list(request.parameter_names), list(request.parameter_values)
    speed = float(request.initial_speed)
    candidate = dict(current)
    problem = ""
    if len(names) != len(values):
        problem = (f"parameter_names has {len(names)} entries but parameter_values has "
                   f"{len(values)}")
    elif model not in MODELS:
        problem = f"model {request.model!r} is unknown; choose one of: {', '.join(MODELS)}"
    elif not (math.isfinite(speed) and 0.0 <= speed <= MAX_INITIAL_SPEED):
        problem = f"initial_speed = {speed!r} m/s is outside [0, {MAX_INITIAL_SPEED:g}] m/s"
    elif len(set(names)) != len(names):
        problem = "parameter_names names a parameter twice"
    else:
        unknown = [name for name in names if name not in PARAMETER_SPECS]
        if unknown:
            problem = f"unknown vehicle parameter '{unknown[0]}'"
        candidate.update((name, float(value)) for name, value in zip(names, values, strict=True))
    return problem, candidate


def load_tyre_tables(path: str) -> TyreTables | None:
    """The table tyres of ``tyre_table_file`` (None for an empty name); ParameterError
    naming the file and the problem."""
    return read_tyre_file(path) if path else None


class SimNode(Node):
    """The simulator; see the module docstring for topics, modes and parameters."""

    def __init__(self, **kwargs: Any) -> None:
        # before Node.__init__: a node that fails to start is destroyed, and destroy_node
        # stops the pacing thread
        self._stopping = threading.Event()
        self._pacer: Pacer | None = None
        super().__init__(NODE_NAME, **kwargs)
        self._declare_parameters()
        self._model = str(self.get_parameter("model").value)
        self._dt_setting = float(self.get_parameter("dt").value)
        self._initial_speed = float(self.get_parameter("initial_speed").value)
        self._mode = str(self.get_parameter("mode").value)
        publish_rate = float(self.get_parameter("publish_rate").value)
        publish_clock = bool(self.get_parameter("publish_clock").value)
        problem = check_settings(self._model, self._dt_setting, self._initial_speed,
                                 self._mode)
        if problem:
            raise ParameterError(problem)
        self._tyre_tables = load_tyre_tables(str(self.get_parameter(TYRE_TABLE_KEY).value))
        self._params = self._vehicle(self._vehicle_values)
        self.add_on_set_parameters_callback(self._on_set_parameters)

        self._roll_pub = self.create_publisher(RollState, "roll_state", OUTPUT_QOS)
        self._wheel_pub = self.create_publisher(WheelStates, "wheel_states", OUTPUT_QOS)
        self._imu_pub = self.create_publisher(Imu, "imu", OUTPUT_QOS)
        self._dropped_pub = self.create_publisher(UInt64, "~/dropped_input_count",
                                                  LATCHED_QOS)
        self._clock_pub = (self.create_publisher(ClockMsg, "/clock", CLOCK_QOS)
                           if publish_clock else None)
        self._outputs = conv.Outputs(str(self.get_parameter("frame_id").value))
        self.dropped_inputs = 0
        self._publish_dropped()
        self._counts: dict[str, tuple[float, int]] = {}
        self.pacer_error: BaseException | None = None
        self._lockstep: LockstepPairing | None = None
        self._realtime: RealtimeRun | None = None
        # with publish_clock the node makes the time itself, from the steady clock
        clock = Clock(clock_type=ClockType.STEADY_TIME) if publish_clock else self.get_clock()
        adders: dict[str, Callable[[int, Values], None]] = {}
        if self._mode == "realtime":
            self._realtime = RealtimeRun(
                self._start_run, self._emit_realtime, now_ns=lambda: clock.now().nanoseconds,
                period_ns=int(round(1e9 / publish_rate)), log=self.get_logger(),
                sim_time_stamps=publish_clock)
            self._realtime.reset(self._initial_speed)
        else:
            lockstep = self._lockstep = LockstepPairing(
                self._start_run, self._emit_lockstep,
                road_has_publishers=lambda: self._publisher_count("road_input") > 0,
                arb_has_publishers=lambda: self._publisher_count("arb_command") > 0,
                log=self.get_logger(), on_drop=self._drop)
            adders = {conv.DRIVER_INPUT.topic: lockstep.add_driver,
                      conv.ROAD_INPUT.topic: lockstep.add_road,
                      conv.ARB_COMMAND.topic: lockstep.add_arb}
        # inputs as raw CDR, decoded by their codecs: no Python message objects per sample
        for msg_type, channel in ((DriverInput, conv.DRIVER_INPUT),
                                  (RoadInput, conv.ROAD_INPUT),
                                  (AntiRollBarCommand, conv.ARB_COMMAND)):
            self.create_subscription(
                msg_type, channel.topic,
                functools.partial(self._on_input, channel, adders.get(channel.topic)),
                INPUT_QOS, raw=True)
        self.create_service(ResetSimulation, "~/reset", self._on_reset)
        self.create_service(RunScenario, "~/run_scenario", self._on_run_scenario)

        if self._lockstep is not None:
            self.create_timer(DRAIN_PERIOD_S, self._lockstep.drain)
        elif self.get_parameter("use_sim_time").value and not publish_clock:
            assert self._realtime is not None
            self.create_timer(1.0 / publish_rate, self._realtime.tick, clock=clock)
        else:
            assert self._realtime is not None
            self._pacer = Pacer(self._realtime.tick, self._realtime.next_deadline_ns,
                                lambda: clock.now().nanoseconds, self._on_pacer_error)
            self._pacer.start()
        self.get_logger().info(
            f"sim_node ready: model {self._model}, mode {self._mode}, dt {self._dt:g} s"
            + (f", {publish_rate:g} Hz" if self._mode == "realtime" else ""))

    def _declare_parameters(self) -> None:
        self.declare_parameter("model", "14dof", prm.string_descriptor(
            "vehicle model", choices=tuple(MODELS)))
        self._vehicle_values = prm.declare_vehicle_parameters(self, VehicleParameters())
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
        self.declare_parameter(TYRE_TABLE_KEY, "", prm.string_descriptor(
            "table tyre file (vrs import-carsim --extended-physics writes one beside "
            "vehicle.yaml); absolute, or relative to the working directory; empty: the "
            "Magic Formula"))
        self.declare_parameter("initial_speed", 0.0, prm.double_descriptor(
            "speed of the equilibrium a reset starts from [m/s] (realtime mode and "
            "~/run_scenario; a lockstep run starts at its first target speed)",
            0.0, MAX_INITIAL_SPEED))

    # ----------------------------------------------------------------------- settings
    @property
    def _dt(self) -> float:
        return self._dt_setting or DEFAULT_DT[self._model]

    def _start_run(self, initial_speed: float) -> Stepper:
        return Stepper(self._params, model=self._model, dt=self._dt,
                       initial_speed=initial_speed)

    def _vehicle(self, values: Mapping[str, float]) -> VehicleParameters:
        return prm.check_vehicle(values).with_tyre_tables(self._tyre_tables)

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = prm.values_of(parameters)
        vehicle = dict(self._vehicle_values)
        vehicle.update({k: v for k, v in changes.items() if k in PARAMETER_SPECS})
        model = str(changes.get("model", self.get_parameter("model").value))
        dt = float(changes.get("dt", self.get_parameter("dt").value))
        speed = float(changes.get("initial_speed", self.get_parameter("initial_speed").value))
        problem = check_settings(model, dt, speed, self._mode)
        if problem:
            return prm.refuse(problem)
        tables = self._tyre_tables
        try:
            if TYRE_TABLE_KEY in changes:
                tables = load_tyre_tables(str(changes[TYRE_TABLE_KEY]))
            prm.check_vehicle(vehicle).with_tyre_tables(tables)
        except ParameterError as err:
            return prm.refuse(str(err))
        self._vehicle_values = vehicle
        self._tyre_tables = tables  # in force from the next ~/reset
        if "frame_id" in changes:
            self._outputs.set_frame_id(str(changes["frame_id"]))
        return prm.accept()

    # ----------------------------------------------------------------------- inputs
    def _on_input(self, channel: conv.Input, add: Callable[[int, Values], None] | None,
                  data: bytes) -> None:
        """An input message: checked, then held (realtime) or paired (lockstep, ``add``)."""
        stamp, values = channel.codec.decode_any(data)
        problem = channel.problem(values)
        if problem:
            self._drop(channel.topic, problem)
        elif add is not None:
            add(stamp, values)
        elif self._realtime is not None:
            self._realtime.set_inputs(channel.slot, values)

    def _drop(self, what: str, problem: str) -> None:
        self.dropped_inputs += 1
        self._publish_dropped()
        self.get_logger().warning(
            f"dropped {what}: {problem} ({self.dropped_inputs} dropped so far)",
            throttle_duration_sec=1.0)

    def _publish_dropped(self) -> None:
        self._dropped_pub.publish(UInt64(data=self.dropped_inputs))

    def _publisher_count(self, topic: str) -> int:
        now = time.monotonic()
        cached = self._counts.get(topic)
        if cached is not None and now - cached[0] < COUNT_CACHE_S:
            return cached[1]
        count = self.count_publishers(topic)
        self._counts[topic] = (now, count)
        return count

    # ---------------------------------------------------------------------- outputs
    def _emit_lockstep(self, out: SimOutput) -> None:
        self._publish(out)
        if self._clock_pub is not None:
            self._clock_pub.publish(clock_message(out.stamp_ns))

    def _emit_realtime(self, out: SimOutput) -> None:
        if self._clock_pub is not None:  # the stamp is the simulation time
            self._clock_pub.publish(clock_message(out.stamp_ns))
        self._publish(out)

    def _publish(self, out: SimOutput) -> None:
        """Publish the outputs; a topic without subscribers is skipped (the count is DDS's
        matched count, so a late subscriber gets every message from its match on)."""
        stamp, ch, outputs = out.stamp_ns, out.channels, self._outputs
        stopping = self._stopping.is_set
        if self._roll_pub.get_subscription_count() > 0:
            publish_reliably(self, self._roll_pub, outputs.roll_state(stamp, ch), stopping)
        if self._wheel_pub.get_subscription_count() > 0:
            publish_reliably(self, self._wheel_pub, outputs.wheel_states(stamp, ch), stopping)
        if self._imu_pub.get_subscription_count() > 0:
            publish_reliably(self, self._imu_pub,
                             outputs.imu(stamp, ch, out.pitch_rate, out.accel_x), stopping)

    # ------------------------------------------------------------------ realtime pacer
    def _on_pacer_error(self, err: BaseException) -> None:
        if self._stopping.is_set() or not self.context.ok():
            return  # shutting down: the publishers are gone
        self.pacer_error = err
        self.get_logger().fatal(f"realtime pacing stopped: {err!r}")
        self.context.try_shutdown()

    def destroy_node(self) -> None:
        self._stopping.set()
        if self._pacer is not None:
            self._pacer.stop()
        super().destroy_node()

    # --------------------------------------------------------------------- services
    def _effective(self, response: Any) -> None:
        values = self._params.as_dict()
        response.effective_names = list(PARAMETER_NAMES)
        response.effective_values = conv.float_array([values[n] for n in PARAMETER_NAMES])

    def _on_reset(self, request: ResetSimulation.Request,
                  response: ResetSimulation.Response) -> ResetSimulation.Response:
        model = request.model or str(self.get_parameter("model").value)
        speed = float(request.initial_speed)
        problem, candidate = reset_problem(request, model, self._vehicle_values)
        params = self._params
        if not problem:
            try:
                params = self._vehicle(candidate)
            except ParameterError as err:
                problem = str(err)
        if problem:
            response.success = False
            response.message = f"reset refused: {problem}; parameters and state unchanged"
            self._effective(response)
            return response
        # apply: ROS parameters first (so get_parameters agrees), then the model
        updates: list[Parameter] = [
            Parameter(n, Parameter.Type.DOUBLE, float(v)) for n, v in candidate.items()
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
        if self._lockstep is not None:
            self._lockstep.reset()
        if self._realtime is not None:
            self._realtime.reset(self._initial_speed)
        response.success = True
        response.message = (f"reset: model {self._model}, dt {self._dt:g} s, initial speed "
                            f"{speed:g} m/s")
        self._effective(response)
        return response

    def _on_run_scenario(self, request: RunScenario.Request,
                         response: RunScenario.Response) -> RunScenario.Response:
        try:
            inputs, output_time = conv.scenario_inputs(request)
            result = simulate(self._params, inputs, model=self._model, dt=self._dt,
                              output_time=output_time, initial_speed=self._initial_speed)
        except (ValueError, ScenarioError) as err:
            response.success = False
            response.message = f"run_scenario refused: {err}"
            return response
        except SimulationDiverged as err:
            response.success = False
            response.message = f"run_scenario: simulation diverged: {err}"
            return response
        response.success = True
        response.message = f"{result.steps} steps of {result.dt:g} s"
        for name in conv.SCENARIO_OUTPUTS:
            setattr(response, name, conv.float_array(result.channel(name)))
        response.wall_time = float(result.wall_time_s)
        return response


def _run(node: SimNode) -> int:
    spin(node)
    return 1 if node.pacer_error is not None else 0


def main(args: list[str] | None = None) -> None:
    run_node(NODE_NAME, SimNode, args=args, run=_run, synchronous_publishing=True)


if __name__ == "__main__":
    main()
