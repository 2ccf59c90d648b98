"""The stance graph's contract in one place: topic and service names, message types, QoS, choices, validators.

Pure data and small checks, no rclpy import, so every package (plant, controllers, optimizer,
recorder, replay, bag reader) takes its names from here. Example::

    from stance_sim.schema import contract as C

    C.TOPIC_MUSCLE_STATES            # 'stance/muscle_states' (relative: namespace-able)
    C.absolute(C.TOPIC_MUSCLE_STATES)            # '/stance/muscle_states' (the default graph)
    C.absolute(C.TOPIC_MUSCLE_STATES, "/g1")     # '/g1/stance/muscle_states'
    C.GRAPH_TOPICS['/stance/status']  # 'diagnostic_msgs/msg/DiagnosticStatus'
    C.check_choice("tendon", "rigid", C.TENDONS)  # returns 'rigid'; ValueError naming the field otherwise

Names are relative (no leading '/'): a node in the root namespace resolves them to exactly
``/stance/...``, ``/joint_states`` and ``/clock``; a node started in namespace ``/g1`` (``--ros-args
-r __ns:=/g1``) to ``/g1/stance/...``. rclpy's time source always subscribes to the absolute
``/clock``, so a namespaced node that wants its graph's sim time remaps it: ``-r
/clock:=/g1/clock`` (docs/ros.md, "Several graphs on one domain").
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

from stance_sim.errors import UserInputError

# --- topics (relative names; type names in rosbag2's "pkg/msg/Type" form) ------------------------
TOPIC_CLOCK = "clock"
TOPIC_MUSCLE_STATES = "stance/muscle_states"
TOPIC_FIBER_STATES = "stance/fiber_states"
TOPIC_ACTIVATION = "stance/activation"
TOPIC_JOINT_STATES = "joint_states"
TOPIC_COM = "stance/com"
TOPIC_COM_VELOCITY = "stance/com_velocity"
TOPIC_COP = "stance/cop"
TOPIC_GRF_RIGHT = "stance/grf/right"
TOPIC_GRF_LEFT = "stance/grf/left"
TOPIC_STATUS = "stance/status"
TOPIC_EXCITATION = "stance/excitation"
TOPIC_MARKERS = "stance/markers"
TOPIC_METRICS = "stance/eval/metrics"
#: vestibular and visual signals of the plant, every tick (stance_sim.physics.sensors; published while
#: someone subscribes, e.g. a controller with vestibular/visual gains)
TOPIC_IMU = "stance/imu"
TOPIC_HEAD_POSITION = "stance/head_position"
TOPIC_HEAD_VELOCITY = "stance/head_velocity"
#: perturbations the plant subscribes to (std_msgs/Float64MultiArray; see plant_node)
TOPIC_PUSH = "stance/push"
TOPIC_GROUND_SHIFT = "stance/ground_shift"

#: The fifteen topics of the plant and its controller (relative name → type), in publishing order.
GRAPH_TOPIC_TYPES: dict[str, str] = {
    TOPIC_CLOCK: "rosgraph_msgs/msg/Clock",
    TOPIC_MUSCLE_STATES: "sensor_msgs/msg/JointState",
    TOPIC_FIBER_STATES: "sensor_msgs/msg/JointState",
    TOPIC_ACTIVATION: "sensor_msgs/msg/JointState",
    TOPIC_JOINT_STATES: "sensor_msgs/msg/JointState",
    TOPIC_COM: "geometry_msgs/msg/PointStamped",
    TOPIC_COM_VELOCITY: "geometry_msgs/msg/Vector3Stamped",
    TOPIC_COP: "geometry_msgs/msg/PointStamped",
    TOPIC_GRF_RIGHT: "geometry_msgs/msg/WrenchStamped",
    TOPIC_GRF_LEFT: "geometry_msgs/msg/WrenchStamped",
    TOPIC_STATUS: "diagnostic_msgs/msg/DiagnosticStatus",
    TOPIC_EXCITATION: "sensor_msgs/msg/JointState",
    TOPIC_IMU: "sensor_msgs/msg/Imu",
    TOPIC_HEAD_POSITION: "geometry_msgs/msg/PointStamped",
    TOPIC_HEAD_VELOCITY: "geometry_msgs/msg/Vector3Stamped",
}
MARKERS_TYPE = "visualization_msgs/msg/MarkerArray"
METRICS_TYPE = "std_msgs/msg/String"

# --- services (std_srvs/Trigger, served by the plant) -------------------------------------------
SRV_RESET = "stance/plant/reset"
SRV_START = "stance/plant/start"
SRV_STOP = "stance/plant/stop"

WORLD_FRAME = "world"
PELVIS_NAMES = ("pelvis_tx", "pelvis_ty", "pelvis_tilt")
PLANT_NODE = "stance_plant"
CONTROLLER_NODE = "stance_controller"
PD_CONTROLLER_NODE = "stance_pd_controller"


def absolute(name: str, namespace: str = "/") -> str:
    """The fully qualified name of a relative topic/service name in ``namespace`` ('/' = root)."""
    if name.startswith("/"):
        return name
    ns = "/" + namespace.strip("/") if namespace.strip("/") else ""
    return f"{ns}/{name}"


#: Absolute name → type of the default (root namespace) graph: what the recorder takes by default.
GRAPH_TOPICS: dict[str, str] = {absolute(k): v for k, v in GRAPH_TOPIC_TYPES.items()}

# --- QoS (plain data; stance_sim.ros.ros_common turns them into rclpy QoSProfiles) --------------------


@dataclass(frozen=True)
class QosSpec:
    """A QoS profile as data: reliability 'reliable' | 'best_effort', durability 'volatile' |
    'transient_local', history keep-last ``depth``."""

    depth: int
    reliability: str = "reliable"
    durability: str = "volatile"


#: Depth of the per-tick streams. The plant runs at most (tau_fb + tau_trans) / period ticks ahead
#: of the controller (80 at the defaults), so 1000 samples never overflow in normal operation.
STREAM_DEPTH = 1000
#: Per-tick data the loop depends on and the display streams: nothing is ever dropped.
QOS_STREAM = QosSpec(STREAM_DEPTH)
#: /clock (rclpy's time source subscribes reliable or best effort; both match). As deep as the
#: streams: a 10-deep history let a slow reliable reader (the recorder) lose clock samples.
QOS_CLOCK = QosSpec(STREAM_DEPTH)
#: The plant's status: latched, so a node that joins late sees the last episode state.
QOS_STATUS = QosSpec(10, durability="transient_local")
#: Markers for RViz: a display stream; a late viewer needs only the next frame.
QOS_MARKERS = QosSpec(10)
#: perturbation commands: reliable, keep-last 10, volatile
QOS_PERTURBATION = QosSpec(10)
#: The recorder's, replay's and evaluator's subscriptions / publishers (status: depth 10).
QOS_RECORD = QosSpec(100)
QOS_RECORD_STATUS = QosSpec(10)
#: Episode-worker requests and responses.
QOS_WORKER = QosSpec(64)


def record_qos(topic: str) -> QosSpec:
    """Recording / replay QoS of an absolute topic name: depth 10 for a status topic, else 100."""
    return QOS_RECORD_STATUS if topic.rstrip("/").endswith("/" + TOPIC_STATUS) else QOS_RECORD


# --- choices ------------------------------------------------------------------------------------
MODELS = ("stance70",)
MUSCLE_SETS = ("gait2392", "toy")
TENDONS = ("compliant", "rigid")
MOTOR_NOISE_MODES = ("additive", "multiplicative")
STORAGES = ("mcap", "sqlite3")
CONTROLLERS = ("neural", "pd")
SIDES = ("r", "l", "both")
PRESET_KINDS = ("full", "gains_only")

#: The nine muscle groups of Eq 11 (each muscle of the model card belongs to exactly one).
GAIN_GROUPS: tuple[str, ...] = (
    "lumbar_ext", "lumbar_flex", "hip_ext", "hip_flex", "knee_ext", "knee_flex",
    "ankle_ext", "ankle_flex", "biarticular",
)
#: The 18 gain names (proportional before derivative, group by group): the ``gains.<name>``
#: parameters of the neural controller and the order of (B, 18) gain arrays.
GAIN_NAMES: tuple[str, ...] = tuple(f"{k}_{g}" for g in GAIN_GROUPS for k in ("kp", "kd"))
#: The group gains of the force-feedback (kf, dimensionless) and integral (ki, 1/s) pathways, in
#: GAIN_GROUPS order: the ``force_feedback.gains.<name>`` / ``integral.gains.<name>`` parameters.
FORCE_GAIN_NAMES: tuple[str, ...] = tuple(f"kf_{g}" for g in GAIN_GROUPS)
INTEGRAL_GAIN_NAMES: tuple[str, ...] = tuple(f"ki_{g}" for g in GAIN_GROUPS)
#: The controller's optional pathway sections (presets) and node parameter prefixes.
PATHWAY_NAMES: tuple[str, ...] = ("force_feedback", "integral", "command_filter")

#: The vestibular and visual channels of the neural controller (stance_controller.channels): their
#: names, the two signals each senses (the noise keys of a preset's channel section; units rad,
#: rad/s and m, m/s) and their default sensory delays (s).
CHANNEL_NAMES: tuple[str, ...] = ("vestibular", "visual")
CHANNEL_SIGNALS: dict[str, tuple[str, str]] = {"vestibular": ("pitch", "pitch_rate"),
                                               "visual": ("head_position", "head_velocity")}
CHANNEL_DELAYS: dict[str, float] = {"vestibular": 0.05, "visual": 0.10}

#: The shipped preset a node runs when it is given none (models/presets/default.yaml).
DEFAULT_PRESET = "default"

# --- validators (ValueError naming the field) ---------------------------------------------------


def check_choice(field: str, value: Any, choices: Sequence[str]) -> str:
    """``value`` if it is one of ``choices``, else ValueError naming ``field`` and the choices."""
    if not isinstance(value, str) or value not in choices:
        raise UserInputError(f"{field}: must be one of {', '.join(repr(c) for c in choices)}, got {value!r}")
    return value


def check_number(field: str, value: Any, *, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = False) -> float:
    """A finite float in [lo, hi] (lo excluded with ``lo_open``); ValueError naming ``field``."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserInputError(f"{field}: must be a finite number, got {value!r}")
    v = float(value)
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise UserInputError(f"{field}: must be {'>' if lo_open else '≥'} {lo:g}, got {v!r}")
    if hi is not None and v > hi:
        raise UserInputError(f"{field}: must be ≤ {hi:g}, got {v!r}")
    return v


def period_ns(period: float, field: str = "control_period") -> int:
    """A control period (s) in integer nanoseconds; ValueError if it is not a positive whole number of ns."""
    if isinstance(period, bool) or not isinstance(period, (int, float)) or not math.isfinite(period):
        raise UserInputError(f"{field}: {period!r} s is not a positive whole number of nanoseconds")
    ns = round(period * 1e9)
    if ns <= 0 or abs(ns - period * 1e9) > 1e-3:
        raise UserInputError(f"{field}: {period!r} s is not a positive whole number of nanoseconds")
    return int(ns)


def check_namespace(field: str, value: Any) -> str:
    """A ROS namespace ('/' or '/a/b', letters, digits, '_'); returned without a trailing '/'."""
    import re

    if not isinstance(value, str) or not re.fullmatch(r"/|(/[A-Za-z_][A-Za-z0-9_]*)+/?", value):
        raise UserInputError(f"{field}: {value!r} is not a ROS namespace such as '/' or '/g1'")
    return value.rstrip("/") or "/"
