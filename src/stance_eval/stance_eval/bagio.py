"""Read a recorded stance bag (or a direct-mode trajectory .npz) into numpy arrays, no rclpy.

Time base: each stream's time is its messages' ``header.stamp`` (sim time at which the plant
sampled the state); /clock and bag timestamps (the latest /clock at reception) are kept only
for the clock stream. Units and frames as in docs/architecture.md (world: x anterior, y left,
z up; joints in rad with OpenSim signs).
"""
from __future__ import annotations

import pathlib
import zipfile
from dataclasses import dataclass, field

import numpy as np
import yaml
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError

from stance_sim.schema import contract as _C
from stance_sim.errors import UserInputError

from stance_sim.tools import bag_paths
from stance_sim.tools.bag_paths import storage_files

from .bagrecover import BagRecoveryError, Recovery, scan_storage
from .bagwriter import BagWriter, typestore


class BagFormatError(UserInputError):
    """The bag or run directory lacks what the evaluation needs (names the topic or field)."""


@dataclass
class Stream:
    """One topic's samples: t (N,) s and values (N, ...)."""

    t: np.ndarray
    values: np.ndarray
    names: list[str] = field(default_factory=list)
    extra: np.ndarray | None = None   # e.g. excitation beside activation, velocities beside positions


@dataclass
class StanceRecording:
    """Arrays read from one recording. Missing topics are None."""

    source: str
    com: Stream | None = None            # (N, 3) m
    com_velocity: Stream | None = None   # (N, 3) m/s
    cop: Stream | None = None            # (N, 3) m
    joints: Stream | None = None         # (N, J) rad/m, names = joint names; extra = velocities
    activation: Stream | None = None     # (N, 70), names = muscles; extra = excitation
    clock: np.ndarray | None = None      # (N,) s, /clock values
    status: list[dict] = field(default_factory=list)  # {t, level, message, values}
    counts: dict[str, int] = field(default_factory=dict)
    types: dict[str, str] = field(default_factory=dict)
    recovered: str | None = None         # set when the bag was not intact: what was recovered

    def require(self, name: str) -> Stream:
        s = getattr(self, name)
        if s is None or len(s.t) == 0:
            raise BagFormatError(f"{self.source}: no samples for '{name}' (topic {TOPIC_OF[name]})")
        return s

    @property
    def failed(self) -> dict | None:
        """The first status with level ERROR (failure), or None."""
        for s in self.status:
            if s["level"] >= 2:
                return s
        return None


TOPIC_OF = {k: _C.absolute(t) for k, t in (
    ("com", _C.TOPIC_COM), ("com_velocity", _C.TOPIC_COM_VELOCITY), ("cop", _C.TOPIC_COP),
    ("joints", _C.TOPIC_JOINT_STATES), ("activation", _C.TOPIC_ACTIVATION), ("clock", _C.TOPIC_CLOCK),
    ("status", _C.TOPIC_STATUS))}


def _level(v) -> int:
    """DiagnosticStatus.level (ROS 'byte': int, bytes or numpy scalar) as int."""
    if isinstance(v, (bytes, bytearray)):
        return int.from_bytes(v, "little")
    return int(v)


def _stamp(h) -> float:
    return h.stamp.sec + 1e-9 * h.stamp.nanosec


def find_bag(path: str | pathlib.Path) -> pathlib.Path:
    """:func:`stance_sim.tools.bag_paths.find_bag`, its error as BagFormatError (naming the path)."""
    try:
        return bag_paths.find_bag(path)
    except bag_paths.BagPathError as exc:
        raise BagFormatError(str(exc)) from None


def read_metadata(bag: str | pathlib.Path) -> dict:
    """The parsed rosbag2_bagfile_information of a bag's metadata.yaml (BagFormatError naming
    the file when it cannot be parsed)."""
    path = pathlib.Path(bag) / "metadata.yaml"
    try:
        with open(path, encoding="utf-8") as f:
            return yaml.safe_load(f)["rosbag2_bagfile_information"]
    except (OSError, UnicodeDecodeError, yaml.YAMLError, KeyError, TypeError) as exc:
        raise BagFormatError(f"{path}: not a rosbag2 metadata file ({type(exc).__name__}: {exc})") from exc


class BagSource:
    """Messages of one bag in bag-timestamp order, whether it was closed properly or not.

    A closed, intact bag is read through its index with rosbags; a bag that rosbags refuses
    (never closed, cut short, index damaged) is scanned with stance_eval.bagrecover up to its
    last complete chunk, and ``recovered`` then says how much that was (one line, for a
    warning). ``messages(topics)`` yields (topic, msgtype, bag timestamp ns, CDR bytes).
    """

    def __init__(self, path: str | pathlib.Path) -> None:
        self.path = find_bag(path)
        self.recovered: str | None = None
        self.topics: dict[str, str] = {}
        self._reader = None
        self._scans: list[Recovery] = []
        self._ts = typestore()
        self._open()

    def _open(self) -> None:
        if self.path.is_dir() and (self.path / "metadata.yaml").exists():
            read_metadata(self.path)   # a garbage metadata.yaml is an error of its own
            try:
                reader = AnyReader([self.path], default_typestore=self._ts)
                reader.open()
                self._reader = reader
                self.topics = {c.topic: c.msgtype for c in reader.connections}
                return
            except Exception as exc:   # any rosbags reader/storage error: reported in ``recovered``, then a scan
                why = f"{type(exc).__name__}: {exc}"
        else:
            why = "the bag was never closed (no metadata.yaml)"
        files = [self.path] if self.path.is_file() else storage_files(self.path)
        if not files:
            raise BagFormatError(f"{self.path}: no storage file (.mcap or .db3) in the bag ({why})")
        try:
            self._scans = [scan_storage(f) for f in files]
        except BagRecoveryError as exc:
            indexed = self.path.is_dir() and (self.path / "metadata.yaml").exists()
            raise BagFormatError(f"{exc} [rosbags: {why}]" if indexed else str(exc)) from exc
        for r in self._scans:
            self.topics.update(r.topics)
        self.recovered = f"{why}; " + "; ".join(r.summary() for r in self._scans)

    def messages(self, topics: set[str] | None = None):
        if self._reader is not None:
            conns = [c for c in self._reader.connections if topics is None or c.topic in topics]
            for conn, ts, raw in self._reader.messages(connections=conns):
                yield conn.topic, conn.msgtype, ts, raw
            return
        for r in self._scans:
            for m in r.messages:
                if topics is None or m[0] in topics:
                    yield m

    def deserialize(self, raw: bytes, msgtype: str):
        try:
            return self._ts.deserialize_cdr(raw, msgtype)
        except Exception as exc:  # rosbags' deserializer: re-raised as a BagFormatError naming the bag (chained)
            raise BagFormatError(f"{self.path}: a {msgtype} message cannot be deserialized "
                                 f"({type(exc).__name__}: {exc})") from exc

    def close(self) -> None:
        if self._reader is not None:
            self._reader.close()
            self._reader = None

    def __enter__(self) -> "BagSource":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def read_bag(path: str | pathlib.Path, topics: list[str] | None = None) -> StanceRecording:
    """Read the evaluation topics of a bag (MCAP or sqlite3) into a StanceRecording."""
    with BagSource(path) as src:
        rec = StanceRecording(source=str(src.path), recovered=src.recovered)
        try:
            _collect(src, rec, set(TOPIC_OF.values()) if topics is None else set(topics))
        except BagFormatError:
            raise
        except (ReaderError, AnyReaderError) as exc:
            raise BagFormatError(f"{src.path}: unreadable ({type(exc).__name__}: {exc})") from exc
        except (AttributeError, KeyError, TypeError, ValueError) as exc:
            raise BagFormatError(f"{src.path}: a message does not have the contract's fields "
                                 f"({type(exc).__name__}: {exc})") from exc
    return rec


def _collect(src: "BagSource", rec: StanceRecording, want: set[str]) -> None:
    """Append the messages of ``want`` topics to ``rec`` (arrays sorted by header stamp)."""
    bag = src.path
    acc: dict[str, list] = {k: [] for k in TOPIC_OF}
    names: dict[str, list[str]] = {}
    clock = []
    rec.types.update(src.topics)
    for topic, msgtype, _ts, raw in src.messages(want):
        rec.counts[topic] = rec.counts.get(topic, 0) + 1
        msg = src.deserialize(raw, msgtype)
        if topic == "/clock":
            clock.append(msg.clock.sec + 1e-9 * msg.clock.nanosec)
        elif topic in ("/stance/com", "/stance/cop"):
            key = "com" if topic == "/stance/com" else "cop"
            acc[key].append((_stamp(msg.header), (msg.point.x, msg.point.y, msg.point.z)))
        elif topic == "/stance/com_velocity":
            acc["com_velocity"].append((_stamp(msg.header), (msg.vector.x, msg.vector.y, msg.vector.z)))
        elif topic in ("/joint_states", "/stance/activation"):
            key = "joints" if topic == "/joint_states" else "activation"
            if key not in names:
                names[key] = list(msg.name)
            elif list(msg.name) != names[key] and len(msg.name) > 0:
                raise BagFormatError(f"{bag}: {topic}: joint/muscle names change between messages")
            vel = np.asarray(msg.velocity, dtype=float)
            acc[key].append((_stamp(msg.header), np.asarray(msg.position, dtype=float),
                             vel if vel.size == len(msg.position) else None))
        elif topic == "/stance/status":
            vals = {kv.key: kv.value for kv in msg.values}
            t = float(vals["time"]) if "time" in vals else (clock[-1] if clock else float("nan"))
            rec.status.append({"t": t, "level": _level(msg.level), "message": msg.message, "values": vals})
    for key in ("com", "cop", "com_velocity"):
        if acc[key]:
            t = np.array([a[0] for a in acc[key]])
            v = np.array([a[1] for a in acc[key]], dtype=float)
            setattr(rec, key, _sorted_stream(t, v))
    for key in ("joints", "activation"):
        if acc[key]:
            t = np.array([a[0] for a in acc[key]])
            v = np.stack([a[1] for a in acc[key]])
            ex = np.stack([a[2] for a in acc[key]]) if all(a[2] is not None for a in acc[key]) else None
            setattr(rec, key, _sorted_stream(t, v, names.get(key, []), ex))
    rec.clock = np.asarray(clock, dtype=float) if clock else None


def _sorted_stream(t, v, names=None, extra=None) -> Stream:
    """Sort by time and drop duplicate stamps (keeps the first), so time is strictly increasing."""
    order = np.argsort(t, kind="stable")
    t, v = t[order], v[order]
    keep = np.concatenate([[True], np.diff(t) > 0])
    extra = None if extra is None else extra[order][keep]
    return Stream(t[keep], v[keep], list(names or []), extra)


def read_npz(path: str | pathlib.Path) -> StanceRecording:
    """Read a direct-mode trajectory (.npz with 't' (T,), 'com', 'cop' (T,[1,]3), 'q' (T,[1,]7),
    'activation' (T,[1,]70), optional 'com_vel', 'joint_names', 'muscle_names'); batch index 0."""
    p = pathlib.Path(path)
    try:
        d = np.load(p, allow_pickle=False)
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise BagFormatError(f"{p}: not a readable trajectory .npz ({type(exc).__name__}: {exc})") from exc
    if not hasattr(d, "files"):
        raise BagFormatError(f"{p}: a single array, not a trajectory .npz archive")
    if "t" not in d:
        raise BagFormatError(f"{p}: missing array 't'")
    t = np.asarray(d["t"], dtype=float)

    def arr(k):
        if k not in d:
            return None
        a = np.asarray(d[k], dtype=float)
        return a[:, 0] if a.ndim == 3 else a

    rec = StanceRecording(source=str(p))
    jn = [str(x) for x in d["joint_names"]] if "joint_names" in d else []
    mn = [str(x) for x in d["muscle_names"]] if "muscle_names" in d else []
    for key, k, names in (("com", "com", None), ("cop", "cop", None), ("com_velocity", "com_vel", None),
                          ("joints", "q", jn), ("activation", "activation", mn)):
        a = arr(k)
        if a is not None:
            setattr(rec, key, Stream(t, a, names or []))
    return rec


def read_recording(path: str | pathlib.Path) -> StanceRecording:
    """A bag directory, a run directory holding one bag, or a trajectory .npz."""
    p = pathlib.Path(path)
    if p.suffix == ".npz":
        return read_npz(p)
    if p.is_dir() and not (p / "metadata.yaml").exists() and (p / "trajectory.npz").exists():
        return read_npz(p / "trajectory.npz")
    return read_bag(p)


# --------------------------------------------------------------------------------------------
# synthetic bags (tests, examples): the contract topics from arrays, written with rosbags
# --------------------------------------------------------------------------------------------
def write_synthetic_bag(path: str | pathlib.Path, t: np.ndarray, com: np.ndarray, cop: np.ndarray,
                        q: np.ndarray, joint_names: list[str], activation: np.ndarray,
                        muscle_names: list[str], storage: str = "mcap",
                        fail_time: float | None = None, fail_reason: str = "com_low",
                        flush_every: int = 0) -> pathlib.Path:
    """Write /clock, /stance/com, /stance/com_velocity, /stance/cop, /joint_states,
    /stance/activation and /stance/status (one OK at start, one ERROR at ``fail_time`` if given)
    for samples t (T,) s; bag timestamps = header stamps. ``flush_every`` > 0 ends a chunk every
    that many samples (as the recorder does every wall second)."""
    ts = typestore()
    T = ts.types
    Header, Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
    Point, PS = T["geometry_msgs/msg/Point"], T["geometry_msgs/msg/PointStamped"]
    V3, V3S = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Vector3Stamped"]
    JS, Clock = T["sensor_msgs/msg/JointState"], T["rosgraph_msgs/msg/Clock"]
    DS, KV = T["diagnostic_msgs/msg/DiagnosticStatus"], T["diagnostic_msgs/msg/KeyValue"]
    t = np.asarray(t, dtype=float)
    com_vel = np.gradient(np.asarray(com, dtype=float), t, axis=0)
    out = pathlib.Path(path)
    topics = {"/clock": "rosgraph_msgs/msg/Clock", "/stance/com": "geometry_msgs/msg/PointStamped",
              "/stance/com_velocity": "geometry_msgs/msg/Vector3Stamped",
              "/stance/cop": "geometry_msgs/msg/PointStamped", "/joint_states": "sensor_msgs/msg/JointState",
              "/stance/activation": "sensor_msgs/msg/JointState",
              "/stance/status": "diagnostic_msgs/msg/DiagnosticStatus"}
    with BagWriter(out, storage) as w:
        for tp, ty in topics.items():
            w.add_topic(tp, ty)

        def status(tk, level, message, ep=0):
            vals = [KV("time", f"{tk:.6f}"), KV("t_fail", "nan" if level == 0 else f"{tk:.6f}"),
                    KV("episode", str(ep))]
            msg = DS(level=level, name="stance/plant",
                     message=message, hardware_id="", values=vals)
            return w.serialize(msg, "diagnostic_msgs/msg/DiagnosticStatus")

        for k, tk in enumerate(t):
            ns = int(round(tk * 1e9))
            hdr = Header(stamp=Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000), frame_id="world")
            if k == 0:
                w.write("/stance/status", ns, status(tk, 0, ""))
            w.write("/clock", ns, w.serialize(Clock(clock=hdr.stamp), "rosgraph_msgs/msg/Clock"))
            w.write("/stance/com", ns, w.serialize(PS(header=hdr, point=Point(*map(float, com[k]))), topics["/stance/com"]))
            w.write("/stance/com_velocity", ns, w.serialize(V3S(header=hdr, vector=V3(*map(float, com_vel[k]))), topics["/stance/com_velocity"]))
            w.write("/stance/cop", ns, w.serialize(PS(header=hdr, point=Point(*map(float, cop[k]))), topics["/stance/cop"]))
            w.write("/joint_states", ns, w.serialize(JS(header=hdr, name=list(joint_names), position=np.asarray(q[k], float),
                                                        velocity=np.zeros(len(joint_names)), effort=np.zeros(0)), topics["/joint_states"]))
            w.write("/stance/activation", ns, w.serialize(JS(header=hdr, name=list(muscle_names), position=np.asarray(activation[k], float),
                                                             velocity=np.asarray(activation[k], float), effort=np.zeros(0)), topics["/stance/activation"]))
            if fail_time is not None and k > 0 and t[k - 1] < fail_time <= tk:
                w.write("/stance/status", ns, status(tk, 2, fail_reason))
            if flush_every > 0 and (k + 1) % flush_every == 0:
                w.flush(sync=False)
    return out
