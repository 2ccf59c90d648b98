"""The live graph's topic contract (docs/architecture.md, "ROS 2 interface") and recording QoS.

Pure data, no rclpy: names and ROS 2 type names ("pkg/msg/Type", the form rosbag2 stores).
"""
from __future__ import annotations

from dataclasses import dataclass

CONTRACT_TOPICS: dict[str, str] = {
    "/clock": "rosgraph_msgs/msg/Clock",
    "/stance/muscle_states": "sensor_msgs/msg/JointState",
    "/stance/fiber_states": "sensor_msgs/msg/JointState",
    "/stance/activation": "sensor_msgs/msg/JointState",
    "/joint_states": "sensor_msgs/msg/JointState",
    "/stance/com": "geometry_msgs/msg/PointStamped",
    "/stance/com_velocity": "geometry_msgs/msg/Vector3Stamped",
    "/stance/cop": "geometry_msgs/msg/PointStamped",
    "/stance/grf/right": "geometry_msgs/msg/WrenchStamped",
    "/stance/grf/left": "geometry_msgs/msg/WrenchStamped",
    "/stance/status": "diagnostic_msgs/msg/DiagnosticStatus",
    "/stance/excitation": "sensor_msgs/msg/JointState",
}
"""Topic → type of every topic the recorder takes by default (all /stance/*, /joint_states, /clock)."""

METRICS_TOPIC = "/stance/eval/metrics"
"""Where the evaluator node publishes its end-of-episode metrics (std_msgs/String, JSON)."""

METRICS_TYPE = "std_msgs/msg/String"


@dataclass(frozen=True)
class QosSpec:
    """Recording QoS: reliable, volatile, keep-last ``depth`` (matches the plant's publishers;
    a reliable subscriber does not match a best-effort publisher, so override per topic then)."""

    reliability: str = "reliable"   # 'reliable' | 'best_effort'
    depth: int = 100


DEFAULT_QOS = QosSpec()
STATUS_QOS = QosSpec(depth=10)


def qos_for(topic: str) -> QosSpec:
    """Recording QoS for a topic: depth 100 for per-tick topics, 10 for the status topic."""
    return STATUS_QOS if topic == "/stance/status" else DEFAULT_QOS


def ros_type_to_rclpy(msgtype: str) -> type:
    """Import the rclpy message class for 'pkg/msg/Type' (imports the ROS interface package)."""
    import importlib

    parts = msgtype.split("/")
    if len(parts) != 3:
        raise ValueError(f"msgtype: expected 'pkg/msg/Type', got {msgtype!r}")
    mod = importlib.import_module(f"{parts[0]}.{parts[1]}")
    return getattr(mod, parts[2])
