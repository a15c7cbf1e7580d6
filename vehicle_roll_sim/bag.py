"""Benchmark bags: rosbag2 directories with MCAP storage, written and read with rosbags.

A bag is what ``ros2 bag record -s mcap`` writes: a directory with ``metadata.yaml`` and one
``.mcap`` file. It is readable by ``ros2 bag``, rosbags, the mcap library and Foxglove; no
ROS build is needed here: the message types come from the ``.msg`` files of the interface
package (``msg_defs/msg``), ``std_msgs/Header`` from rosbags' ROS 2 typestore.

Topics of a benchmark bag:

* ``/benchmark/driver_input`` (``vehicle_roll_sim_msgs/msg/DriverInput``)
* ``/benchmark/road_input`` (``vehicle_roll_sim_msgs/msg/RoadInput``)
* ``/benchmark/roll_state`` (``vehicle_roll_sim_msgs/msg/RollState``)

Every message's header stamp equals its log time. Provenance travels in the bag metadata
(``custom_data`` of ``metadata.yaml``, also in the MCAP file's ``rosbag2`` metadata record)
as JSON strings under ``vehicle_roll_sim.<key>``, one per key of :attr:`Benchmark.metadata`
(``provenance``, ``vehicle_parameters``, ``derived``, ...).
"""

from __future__ import annotations

import functools
import json
import math
import os
import shutil
import struct
import sys
import tempfile
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import yaml

from vehicle_roll_sim.errors import BagError, ScenarioError
from vehicle_roll_sim.paths import source_root
from vehicle_roll_sim.series import ROLL_FIELDS, InputSeries, RollSeries

if TYPE_CHECKING:
    from rosbags.typesys.store import Typestore

MSG_PACKAGE = "vehicle_roll_sim_msgs"
DRIVER_INPUT_TYPE = f"{MSG_PACKAGE}/msg/DriverInput"
ROAD_INPUT_TYPE = f"{MSG_PACKAGE}/msg/RoadInput"
ROLL_STATE_TYPE = f"{MSG_PACKAGE}/msg/RollState"

DRIVER_INPUT_TOPIC = "/benchmark/driver_input"
ROAD_INPUT_TOPIC = "/benchmark/road_input"
ROLL_STATE_TOPIC = "/benchmark/roll_state"

BENCHMARK_TOPICS: dict[str, str] = {
    DRIVER_INPUT_TOPIC: DRIVER_INPUT_TYPE,
    ROAD_INPUT_TOPIC: ROAD_INPUT_TYPE,
    ROLL_STATE_TOPIC: ROLL_STATE_TYPE,
}

METADATA_PREFIX = "vehicle_roll_sim."
FORMAT_KEY = f"{METADATA_PREFIX}format"
START_KEY = f"{METADATA_PREFIX}start_ns"
FORMAT_VERSION = "benchmark-1"
FRAME_ID = "base_link"

# rosbag2 metadata version 8 is read by ros2 bag from Jazzy on (Kilted writes 9).
BAG_VERSION: Literal[8, 9] = 8
MSG_DIR_ENV = "VEHICLE_ROLL_SIM_MSG_DIR"


@dataclass(frozen=True)
class Benchmark:
    """Inputs that drive the model, the reference response, and metadata.

    ``metadata`` holds JSON-compatible values: ``provenance`` (source files, CarSim run
    title, vehicle, units, channels), ``vehicle_parameters`` (our names, SI), ``derived``
    (series computed rather than read), ...
    """

    inputs: InputSeries
    reference: RollSeries
    metadata: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not isinstance(self.inputs, InputSeries):
            raise ScenarioError("Benchmark.inputs must be an InputSeries")
        if not isinstance(self.reference, RollSeries):
            raise ScenarioError("Benchmark.reference must be a RollSeries")
        if not isinstance(self.metadata, Mapping):
            raise ScenarioError("Benchmark.metadata must be a mapping")
        object.__setattr__(self, "metadata", dict(self.metadata))

    @property
    def vehicle_parameters(self) -> dict[str, float]:
        """Vehicle parameters that came with the benchmark (empty when none)."""
        params = self.metadata.get("vehicle_parameters") or {}
        return {str(name): float(value) for name, value in params.items()}


# ------------------------------------------------------------------------- type store


def message_definition_dirs() -> list[Path]:
    """Where the ``.msg`` files of ``vehicle_roll_sim_msgs`` are looked for, in order:
    ``$VEHICLE_ROLL_SIM_MSG_DIR``, the source tree (``msg_defs/msg``), installed
    ``share/vehicle_roll_sim_msgs/msg`` (``$AMENT_PREFIX_PATH``, the Python prefix)."""
    candidates: list[Path] = []
    env = os.environ.get(MSG_DIR_ENV)
    if env:
        candidates.append(Path(env))
    candidates.append(source_root() / "msg_defs" / "msg")
    prefixes = [p for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(sys.prefix)
    for prefix in prefixes:
        candidates.append(Path(prefix) / "share" / MSG_PACKAGE / "msg")
        candidates.append(Path(prefix) / "share" / "vehicle_roll_sim" / "msg")
    return candidates


def _find_message_dir() -> Path:
    searched = message_definition_dirs()
    for directory in searched:
        if (directory / "RollState.msg").is_file():
            return directory
    raise BagError(
        f"cannot find the {MSG_PACKAGE} message definitions (RollState.msg); looked in "
        + ", ".join(str(p) for p in searched)
        + f"; set {MSG_DIR_ENV}"
    )


@functools.lru_cache(maxsize=1)
def make_typestore() -> Typestore:
    """rosbags typestore (ROS 2 Kilted, else the latest) plus our message types.

    Cached: treat the returned store as read-only.
    """
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    base = Stores.ROS2_KILTED if hasattr(Stores, "ROS2_KILTED") else Stores.LATEST
    store = get_typestore(base)
    directory = _find_message_dir()
    types: dict[str, Any] = {}
    for path in sorted(directory.glob("*.msg")):
        try:
            types.update(
                get_types_from_msg(
                    path.read_text(encoding="utf-8"), f"{MSG_PACKAGE}/msg/{path.stem}"
                )
            )
        except Exception as err:  # rosbags raises its own parser errors
            raise BagError(f"{path}: cannot parse the message definition: {err}") from err
    store.register(types)
    return store


def _header(store: Typestore, stamp_ns: int) -> Any:
    header_type = store.types["std_msgs/msg/Header"]
    time_type = store.types["builtin_interfaces/msg/Time"]
    sec, nanosec = divmod(int(stamp_ns), 1_000_000_000)
    return header_type(stamp=time_type(sec=sec, nanosec=nanosec), frame_id=FRAME_ID)


def stamp_of(message: Any) -> int:
    """Header stamp of a decoded message, in ns."""
    stamp = message.header.stamp
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


# ------------------------------------------------------------------- generic writing


def _clear_target(path: Path, *, overwrite: bool) -> None:
    if not path.exists() and not path.is_symlink():
        return
    if not overwrite:
        raise BagError(f"{path}: exists already (overwrite=True / --overwrite replaces it)")
    if path.is_dir() and not path.is_symlink():
        contents = list(path.iterdir())
        looks_like_bag = (path / "metadata.yaml").is_file() or not contents
        if not looks_like_bag:
            raise BagError(f"{path}: exists and is not a rosbag2 directory; not replacing it")
        shutil.rmtree(path)
    else:
        raise BagError(f"{path}: exists and is not a directory; not replacing it")


def write_messages(
    path: Path | str,
    topics: Mapping[str, str],
    messages: Iterable[tuple[str, int, Any]],
    *,
    metadata: Mapping[str, Any] | None = None,
    overwrite: bool = False,
) -> Path:
    """Write a rosbag2 directory with MCAP storage.

    ``topics`` maps topic name -> message type (``pkg/msg/Name``, known to
    :func:`make_typestore`); ``messages`` yields ``(topic, log_time_ns, message)``;
    ``metadata`` becomes ``custom_data`` (strings as they are, anything else as JSON).
    The bag is written to a temporary sibling and moved into place at the end, so a
    failure leaves no half-written bag. Returns the bag directory.
    """
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.errors import WriterError

    path = Path(path)
    store = make_typestore()
    unknown = sorted(t for t in topics.values() if t not in store.types)
    if unknown:
        raise BagError(f"{path}: unknown message type(s) {', '.join(unknown)}")
    custom = {str(k): v if isinstance(v, str) else _to_json(v) for k, v in (metadata or {}).items()}
    if not overwrite and (path.exists() or path.is_symlink()):
        raise BagError(f"{path}: exists already (overwrite=True / --overwrite replaces it)")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    except OSError as err:
        raise BagError(f"{path}: cannot create: {err.strerror or err}") from err
    staged = staging / path.name
    try:
        with Writer(staged, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as writer:
            for key, value in custom.items():
                writer.set_custom_data(key, value)
            connections = {
                topic: writer.add_connection(topic, msgtype, typestore=store)
                for topic, msgtype in topics.items()
            }
            for topic, stamp_ns, message in messages:
                connection = connections.get(topic)
                if connection is None:
                    raise BagError(f"{path}: message on topic {topic!r}, which is not in topics")
                if int(stamp_ns) < 0:
                    raise BagError(f"{path}: negative log time {stamp_ns} on {topic}")
                data = store.serialize_cdr(message, connection.msgtype)
                writer.write(connection, int(stamp_ns), data)
        _clear_target(path, overwrite=overwrite)
        staged.rename(path)
    except WriterError as err:
        raise BagError(f"{path}: cannot write the bag: {err}") from err
    except OSError as err:
        raise BagError(f"{path}: cannot write the bag: {err.strerror or err}") from err
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return path


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, set | frozenset | tuple):
        return list(value)
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def _sanitise(value: Any) -> Any:
    if isinstance(value, float | np.floating) and not math.isfinite(float(value)):
        return None
    if isinstance(value, Mapping):
        return {str(k): _sanitise(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_sanitise(v) for v in value]
    return value


def _to_json(value: Any) -> str:
    try:
        return json.dumps(_sanitise(value), default=_json_default, allow_nan=False, sort_keys=False)
    except (TypeError, ValueError) as err:
        raise BagError(f"metadata value cannot be stored as JSON: {err}") from err


# ------------------------------------------------------------------- generic reading


def _resolve_bag(path: Path | str) -> Path:
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag (expected a rosbag2 directory or an .mcap file)")
    if path.is_dir():
        if not (path / "metadata.yaml").is_file():
            mcaps = sorted(path.glob("*.mcap"))
            if len(mcaps) == 1:
                return mcaps[0]
            raise BagError(f"{path}: not a rosbag2 directory (no metadata.yaml)")
        return path
    if path.suffix != ".mcap":
        raise BagError(f"{path}: not a bag (expected a rosbag2 directory or an .mcap file)")
    return path


def read_bag_metadata(path: Path | str) -> dict[str, str]:
    """The ``custom_data`` of a bag (directory: ``metadata.yaml``; bare ``.mcap``: its
    ``rosbag2`` metadata record). Empty when there is none."""
    resolved = _resolve_bag(path)
    if resolved.is_dir():
        try:
            document = yaml.safe_load((resolved / "metadata.yaml").read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, yaml.YAMLError) as err:
            raise BagError(f"{resolved}: unreadable metadata.yaml: {err}") from err
        info = document.get("rosbag2_bagfile_information") if isinstance(document, dict) else None
        if not isinstance(info, dict):
            raise BagError(f"{resolved}: metadata.yaml has no rosbag2_bagfile_information")
        custom = info.get("custom_data") or {}
    else:
        custom = _mcap_custom_data(resolved)
    if not isinstance(custom, dict):
        raise BagError(f"{resolved}: custom_data is not a mapping")
    return {str(k): str(v) for k, v in custom.items()}


def _mcap_custom_data(path: Path) -> dict[str, Any]:
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    try:
        with path.open("rb") as handle:
            reader = make_reader(handle)
            for record in reader.iter_metadata():
                if record.name == "rosbag2":
                    text = record.metadata.get("serialized_metadata", "")
                    document = yaml.safe_load(text) if text else None
                    if isinstance(document, dict):
                        info = document.get("rosbag2_bagfile_information", document)
                        if isinstance(info, dict):
                            custom = info.get("custom_data") or {}
                            return custom if isinstance(custom, dict) else {}
    except (OSError, McapError, yaml.YAMLError, ValueError, KeyError, EOFError) as err:
        raise BagError(f"{path}: unreadable MCAP metadata: {err}") from err
    return {}


def bag_topics(path: Path | str) -> dict[str, tuple[str, int]]:
    """Topic -> (message type, message count) of a bag."""
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    resolved = _resolve_bag(path)
    try:
        with Reader(resolved) as reader:
            return {
                topic: (info.msgtype or "", int(info.msgcount))
                for topic, info in reader.topics.items()
            }
    except (ReaderError, OSError, ValueError, KeyError) as err:
        raise BagError(f"{resolved}: unreadable bag: {err}") from err


def iter_messages(
    path: Path | str, topics: Sequence[str] | None = None
) -> Iterator[tuple[str, int, Any]]:
    """Yield ``(topic, log_time_ns, decoded message)`` in log-time order.

    ``topics`` restricts the topics; each must be in the bag, which is checked before
    this returns (:class:`BagError` naming the bag and listing the topics present). Types
    are decoded with :func:`make_typestore`; types it does not know are registered from
    the definitions stored in the bag.
    """
    resolved = _checked_topics(path, topics)
    return _messages(resolved, None if topics is None else list(topics))


def iter_raw_messages(
    path: Path | str, topics: Sequence[str] | None = None
) -> Iterator[tuple[str, int, str, bytes]]:
    """Yield ``(topic, log_time_ns, message type, serialized CDR bytes as stored)`` in
    log-time order, nothing decoded (a player can publish the bytes as they are).
    ``topics`` as for :func:`iter_messages`."""
    resolved = _checked_topics(path, topics)
    return _raw_messages(resolved, None if topics is None else set(topics))


def _checked_topics(path: Path | str, topics: Sequence[str] | None) -> Path:
    """The resolved bag; BagError when one of ``topics`` is not in it."""
    resolved = _resolve_bag(path)
    present = bag_topics(resolved)
    if topics is not None:
        missing = [t for t in topics if t not in present]
        if missing:
            raise BagError(
                f"{resolved}: topic(s) {', '.join(missing)} not in the bag; topics present: "
                + (", ".join(sorted(present)) or "none")
            )
    return resolved


def _raw_messages(resolved: Path, wanted: set[str] | None
                  ) -> Iterator[tuple[str, int, str, bytes]]:
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError

    try:
        with Reader(resolved) as reader:
            connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
            if not connections:
                return
            for connection, timestamp, raw in reader.messages(connections=connections):
                yield connection.topic, int(timestamp), connection.msgtype, bytes(raw)
    except ReaderError as err:
        raise BagError(f"{resolved}: unreadable bag: {err}") from err
    except (OSError, ValueError, KeyError, AssertionError, struct.error) as err:
        raise BagError(f"{resolved}: unreadable bag: {err}") from err


def _messages(resolved: Path, topics: list[str] | None) -> Iterator[tuple[str, int, Any]]:
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError
    from rosbags.typesys import get_types_from_idl, get_types_from_msg

    store = make_typestore()
    try:
        with Reader(resolved) as reader:
            wanted = None if topics is None else set(topics)
            connections = [c for c in reader.connections if wanted is None or c.topic in wanted]
            for connection in connections:
                if connection.msgtype not in store.types:
                    definition = connection.msgdef.data
                    try:
                        if definition.startswith("=" * 80 + "\nIDL:"):
                            types = get_types_from_idl(definition)
                        else:
                            types = get_types_from_msg(definition, connection.msgtype)
                    except Exception as err:  # rosbags parser errors
                        raise BagError(
                            f"{resolved}: cannot decode type {connection.msgtype} "
                            f"on {connection.topic}: {err}"
                        ) from err
                    store.register(types)
            if not connections:
                return
            for connection, timestamp, raw in reader.messages(connections=connections):
                try:
                    message = store.deserialize_cdr(raw, connection.msgtype)
                except Exception as err:  # CDR decoding errors of any kind
                    raise BagError(
                        f"{resolved}: cannot decode a {connection.msgtype} message "
                        f"on {connection.topic} "
                        f"at {timestamp} ns: {err}"
                    ) from err
                yield connection.topic, int(timestamp), message
    except ReaderError as err:
        raise BagError(f"{resolved}: unreadable bag: {err}") from err
    except (OSError, ValueError, KeyError, AssertionError, struct.error) as err:
        raise BagError(f"{resolved}: unreadable bag: {err}") from err


# ------------------------------------------------------------------------- benchmarks


def _stamps(time: np.ndarray, start_ns: int) -> np.ndarray:
    return start_ns + np.rint(np.asarray(time, dtype=np.float64) * 1e9).astype(np.int64)


def benchmark_messages(
    benchmark: Benchmark, *, start_ns: int = 0
) -> Iterator[tuple[str, int, Any]]:
    """The messages of a benchmark bag, in log-time order (inputs before state at equal
    stamps). Header stamps equal log times: ``start_ns + round(time * 1e9)``."""
    store = make_typestore()
    driver_type = store.types[DRIVER_INPUT_TYPE]
    road_type = store.types[ROAD_INPUT_TYPE]
    state_type = store.types[ROLL_STATE_TYPE]
    inputs, reference = benchmark.inputs, benchmark.reference
    input_stamps = _stamps(inputs.time, start_ns)
    state_stamps = _stamps(reference.time, start_ns)
    for name, stamps in (("inputs", input_stamps), ("reference", state_stamps)):
        if stamps.size and int(stamps[0]) < 0:
            raise BagError(
                f"{name}.time starts before the bag's start (stamp {int(stamps[0])} ns < 0)"
            )
        if stamps.size > 1 and np.any(np.diff(stamps) <= 0):
            raise BagError(f"{name}.time has samples closer than 1 ns; stamps would repeat")
    heights = np.asarray(inputs.road_height, dtype=np.float64)
    state_columns = [np.asarray(getattr(reference, name), dtype=np.float64) for name in ROLL_FIELDS]
    i = j = 0
    while i < input_stamps.size or j < state_stamps.size:
        if j >= state_stamps.size or (i < input_stamps.size and input_stamps[i] <= state_stamps[j]):
            stamp = int(input_stamps[i])
            header = _header(store, stamp)
            yield (
                DRIVER_INPUT_TOPIC,
                stamp,
                driver_type(
                    header=header,
                    steering_wheel_angle=float(inputs.steering_wheel_angle[i]),
                    road_wheel_angle_fl=float(inputs.road_wheel_angle_fl[i]),
                    road_wheel_angle_fr=float(inputs.road_wheel_angle_fr[i]),
                    target_speed=float(inputs.target_speed[i]),
                    drive_torque=float(inputs.drive_torque[i]),
                ),
            )
            yield ROAD_INPUT_TOPIC, stamp, road_type(header=header, height=heights[i].copy())
            i += 1
        else:
            stamp = int(state_stamps[j])
            values = {
                name: float(column[j])
                for name, column in zip(ROLL_FIELDS, state_columns, strict=True)
            }
            yield ROLL_STATE_TOPIC, stamp, state_type(header=_header(store, stamp), **values)
            j += 1


def write_benchmark_bag(
    path: Path | str, benchmark: Benchmark, *, start_ns: int = 0, overwrite: bool = False
) -> Path:
    """Write a benchmark as a rosbag2/MCAP bag (see the module docstring for the layout).

    Sample ``k`` of a series is stamped ``start_ns + round(time[k] * 1e9)``; the metadata
    goes to ``custom_data`` as ``vehicle_roll_sim.<key>`` JSON strings.
    """
    if isinstance(start_ns, bool) or not isinstance(start_ns, int | np.integer) or start_ns < 0:
        raise BagError(f"start_ns must be a non-negative integer, got {start_ns!r}")
    if not isinstance(benchmark, Benchmark):
        raise BagError("benchmark must be a Benchmark")
    metadata: dict[str, Any] = {FORMAT_KEY: FORMAT_VERSION, START_KEY: str(int(start_ns))}
    for key, value in benchmark.metadata.items():
        metadata[f"{METADATA_PREFIX}{key}"] = _to_json(value)
    return write_messages(
        path,
        BENCHMARK_TOPICS,
        benchmark_messages(benchmark, start_ns=int(start_ns)),
        metadata=metadata,
        overwrite=overwrite,
    )


def read_benchmark_bag(path: Path | str) -> Benchmark:
    """Read a benchmark bag (rosbag2 directory or bare ``.mcap``).

    Needs ``/benchmark/driver_input`` and ``/benchmark/roll_state``; without
    ``/benchmark/road_input`` the road is flat. Times are header stamps minus the bag's
    ``vehicle_roll_sim.start_ns`` (else minus the first stamp), in seconds.
    """
    resolved = _resolve_bag(path)
    custom = read_bag_metadata(resolved)
    present = bag_topics(resolved)
    required = [DRIVER_INPUT_TOPIC, ROLL_STATE_TOPIC]
    missing = [t for t in required if t not in present]
    if missing:
        raise BagError(
            f"{resolved}: not a benchmark bag: topic(s) {', '.join(missing)} missing; "
            "topics present: "
            + (", ".join(f"{t} ({present[t][0]})" for t in sorted(present)) or "none")
        )
    for topic in (*required, ROAD_INPUT_TOPIC):
        if topic in present and present[topic][0] != BENCHMARK_TOPICS[topic]:
            raise BagError(
                f"{resolved}: topic {topic} has type {present[topic][0]}, "
                f"expected {BENCHMARK_TOPICS[topic]}"
            )
    topics = [t for t in BENCHMARK_TOPICS if t in present]
    driver: list[Any] = []
    road: list[Any] = []
    state: list[Any] = []
    lists = {DRIVER_INPUT_TOPIC: driver, ROAD_INPUT_TOPIC: road, ROLL_STATE_TOPIC: state}
    for topic, _log_time, message in iter_messages(resolved, topics):
        lists[topic].append(message)
    if not driver or not state:
        raise BagError(
            f"{resolved}: no messages on {DRIVER_INPUT_TOPIC if not driver else ROLL_STATE_TOPIC}"
        )
    driver.sort(key=stamp_of)
    state.sort(key=stamp_of)
    road.sort(key=stamp_of)
    driver_stamps = np.array([stamp_of(m) for m in driver], dtype=np.int64)
    state_stamps = np.array([stamp_of(m) for m in state], dtype=np.int64)
    start = _start_ns(custom, resolved, int(min(driver_stamps[0], state_stamps[0])))
    notes: list[str] = []
    if road:
        road_stamps = np.array([stamp_of(m) for m in road], dtype=np.int64)
        if road_stamps.shape != driver_stamps.shape or np.any(road_stamps != driver_stamps):
            raise BagError(
                f"{resolved}: {ROAD_INPUT_TOPIC} stamps ({road_stamps.size} messages) differ from "
                f"{DRIVER_INPUT_TOPIC} stamps ({driver_stamps.size}); "
                "a benchmark needs one input time axis"
            )
        heights = np.array([np.asarray(m.height, dtype=np.float64) for m in road], dtype=np.float64)
    else:
        heights = np.zeros((driver_stamps.size, 4))
        notes.append(f"no {ROAD_INPUT_TOPIC}: flat road")
    try:
        inputs = InputSeries(
            time=(driver_stamps - start) / 1e9,
            steering_wheel_angle=np.array(
                [m.steering_wheel_angle for m in driver], dtype=np.float64
            ),
            road_wheel_angle_fl=np.array([m.road_wheel_angle_fl for m in driver], dtype=np.float64),
            road_wheel_angle_fr=np.array([m.road_wheel_angle_fr for m in driver], dtype=np.float64),
            target_speed=np.array([m.target_speed for m in driver], dtype=np.float64),
            drive_torque=np.array([m.drive_torque for m in driver], dtype=np.float64),
            road_height=heights.reshape(-1, 4),
        )
        reference = RollSeries(
            time=(state_stamps - start) / 1e9,
            **{
                name: np.array([getattr(m, name) for m in state], dtype=np.float64)
                for name in ROLL_FIELDS
            },
        )
    except ScenarioError as err:
        raise BagError(f"{resolved}: {err}") from err
    metadata: dict[str, Any] = {}
    for key, text in custom.items():
        if not key.startswith(METADATA_PREFIX) or key in (FORMAT_KEY, START_KEY):
            continue
        try:
            metadata[key[len(METADATA_PREFIX) :]] = json.loads(text)
        except json.JSONDecodeError:
            metadata[key[len(METADATA_PREFIX) :]] = text
    if notes:
        metadata["read_notes"] = notes
    return Benchmark(inputs, reference, metadata)


def _start_ns(custom: Mapping[str, str], path: Path, fallback: int) -> int:
    text = custom.get(START_KEY)
    if text is None:
        return fallback
    try:
        value = int(text)
    except ValueError as err:
        raise BagError(f"{path}: metadata {START_KEY} = {text!r} is not an integer") from err
    return value
