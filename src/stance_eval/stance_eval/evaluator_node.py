"""`stance-evaluator`: live metrics at the end of each episode, published as JSON.

Subscribes to /stance/com, /stance/com_velocity, /stance/cop, /joint_states,
/stance/activation and /stance/status (reliable, keep-last 100/10), buffers the samples by
header stamp (sim time), and when the episode ends — /stance/status turns to ERROR (failed),
its value state = 'ended', or the sim time reaches the ``duration`` parameter (s; 0 = only on failure) — computes
stance_eval.evaluate.evaluate over ``window`` and publishes it once on /stance/eval/metrics as
std_msgs/String holding strict JSON (chosen over DiagnosticArray: the result is nested and
typed; JSON keeps it whole). A new episode (status value ``episode`` changes) clears the buffers.

Parameters: duration (float s, default 60), window (float[2] s, default [30, 60]; clipped to
the episode), side ('r' | 'l' | 'both'), emg_ranges (YAML path, '' = shipped).
"""
from __future__ import annotations

import math
import os
import sys
import traceback

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PointStamped, Vector3Stamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from stance_sim.errors import UserInputError
from stance_sim.schema.contract import SIDES

from . import emg
from .bagio import StanceRecording, Stream
from .evaluate import evaluate
from .jsonutil import dumps
from .recorder_node import _qos_profile
from .topics import METRICS_TOPIC


def _t(h) -> float:
    return h.stamp.sec + 1e-9 * h.stamp.nanosec


class EvaluatorNode(Node):
    """Buffers one episode and publishes its metrics when it ends."""

    def __init__(self, **kwargs) -> None:
        super().__init__("stance_evaluator", **kwargs)
        self.declare_parameter("duration", 60.0)
        self.declare_parameter("window", [30.0, 60.0])
        self.declare_parameter("side", "r")
        self.declare_parameter("emg_ranges", "")
        self.check_parameters({})   # ValueError naming the parameter
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.pub = self.create_publisher(String, METRICS_TOPIC, 10)
        self.last_metrics: dict | None = None
        self._reset()
        for topic, cls, key in (("/stance/com", PointStamped, "com"), ("/stance/cop", PointStamped, "cop"),
                                ("/stance/com_velocity", Vector3Stamped, "com_velocity")):
            self.create_subscription(cls, topic, lambda m, key=key: self._vec(key, m), _qos_profile(topic))
        for topic, key in (("/joint_states", "joints"), ("/stance/activation", "activation")):
            self.create_subscription(JointState, topic, lambda m, key=key: self._js(key, m), _qos_profile(topic))
        self.create_subscription(DiagnosticStatus, "/stance/status", self._status, _qos_profile("/stance/status"))

    def check_parameters(self, changes: dict) -> dict:
        """Current values with ``changes`` applied, validated; ValueError names the parameter."""
        names = ("duration", "window", "side", "emg_ranges")
        v = {n: changes[n] if n in changes else self.get_parameter(n).value for n in names}
        dur = v["duration"]
        if isinstance(dur, bool) or not isinstance(dur, (int, float)) or not math.isfinite(dur) or dur < 0:
            raise UserInputError(f"duration: must be >= 0 s of sim time (0 = evaluate on failure only), got {dur!r}")
        w = v["window"]
        try:
            w = [float(x) for x in w]
        except (TypeError, ValueError):
            raise UserInputError(f"window: must be two numbers [t0, t1] in s, got {w!r}") from None
        if len(w) != 2 or not all(math.isfinite(x) for x in w) or w[0] < 0 or not w[0] < w[1]:
            raise UserInputError(f"window: must be [t0, t1] s with 0 <= t0 < t1, got {w!r}")
        if v["side"] not in SIDES:
            raise UserInputError(f"side: must be 'r', 'l' or 'both', got {v['side']!r}")
        path = v["emg_ranges"]
        if not isinstance(path, str):
            raise UserInputError(f"emg_ranges: must be a file path ('' = the shipped ranges), got {path!r}")
        if path:
            if not os.path.isfile(path):
                raise UserInputError(f"emg_ranges: file {path!r} not found")
            try:
                emg.load_ranges(path)
            except ValueError as exc:  # emg.load_ranges names the file and the field
                raise UserInputError(f"emg_ranges: {exc}") from None
        v["duration"], v["window"] = float(dur), w
        return v

    def _on_set_parameters(self, params) -> SetParametersResult:
        try:
            self.check_parameters({p.name: p.value for p in params if p.name != "use_sim_time"})
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _reset(self, episode: str | None = None) -> None:
        self.episode = episode
        self.buf = {k: [] for k in ("com", "cop", "com_velocity", "joints", "activation")}
        self.names: dict[str, list[str]] = {}
        self.status: list[dict] = []
        self.finished = False

    def _vec(self, key: str, m) -> None:
        v = m.point if hasattr(m, "point") else m.vector
        self.buf[key].append((_t(m.header), (v.x, v.y, v.z)))
        if key == "com":
            dur = float(self.get_parameter("duration").value)
            if dur > 0 and _t(m.header) >= dur - 1e-9:
                self._finish("duration reached")

    def _js(self, key: str, m: JointState) -> None:
        self.names.setdefault(key, list(m.name))
        self.buf[key].append((_t(m.header), np.asarray(m.position, dtype=float)))

    def _status(self, m: DiagnosticStatus) -> None:
        vals = {kv.key: kv.value for kv in m.values}
        ep = vals.get("episode")
        if ep is not None and ep != self.episode:
            self._reset(ep)
        level = int.from_bytes(m.level, "little") if isinstance(m.level, (bytes, bytearray)) else int(m.level)
        t = float(vals.get("time", "nan"))
        self.status.append({"t": t, "level": level, "message": m.message, "values": vals})
        if level >= 2:   # DiagnosticStatus.ERROR
            self._finish(f"failed: {m.message}")
        elif vals.get("state") == "ended":   # the plant's own end of episode (duration reached)
            self._finish("episode ended")

    def recording(self) -> StanceRecording:
        rec = StanceRecording(source=f"live episode {self.episode}")
        for key, rows in self.buf.items():
            if not rows:
                continue
            t = np.array([r[0] for r in rows])
            v = np.array([r[1] for r in rows], dtype=float)
            order = np.argsort(t, kind="stable")
            t, v = t[order], v[order]
            keep = np.concatenate([[True], np.diff(t) > 0])
            setattr(rec, key, Stream(t[keep], v[keep], self.names.get(key, [])))
        rec.status = list(self.status)
        return rec

    def _finish(self, why: str) -> None:
        if self.finished:
            return
        self.finished = True
        w = [float(x) for x in self.get_parameter("window").value]
        try:
            rec = self.recording()
            kw = dict(emg_ranges=self.get_parameter("emg_ranges").value or None, side=self.get_parameter("side").value)
            try:
                res = evaluate(rec, window=(w[0], w[1]), **kw)   # clipped (and flagged) if the episode is shorter
            except ValueError as exc:
                if "window" not in str(exc):
                    raise
                res = evaluate(rec, window=None, **kw)           # episode ended before the window: whole episode
                res["window_fallback"] = f"whole episode ({exc})"
            res["episode_end"] = why
        except Exception as exc:   # report (log with traceback, and in the metrics), don't die: the next episode may be fine
            self.get_logger().error(f"episode {self.episode}: evaluation failed: {exc}\n{traceback.format_exc()}")
            res = {"episode_end": why, "error": f"{type(exc).__name__}: {exc}"}
        self.last_metrics = res
        self.pub.publish(String(data=dumps(res, indent=None)))
        self.get_logger().info(f"episode {self.episode} ended ({why}); metrics published on {METRICS_TOPIC}")


def main(argv: list[str] | None = None) -> int:
    """Console entry point `stance-evaluator` (through ``stance_sim.ros.ros_common.run_main``)."""
    from stance_sim.ros.ros_common import run_main

    return run_main(EvaluatorNode, sys.argv if argv is None else ["stance-evaluator", *argv],
                    executor="single")


if __name__ == "__main__":
    sys.exit(main())
