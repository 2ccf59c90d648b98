"""`stance-pd-controller`: a minimal alternative controller written only against the topic contract.

It needs no model file and no stance core: it learns the muscle names from the first
/stance/muscle_states message and holds each muscle–tendon length near the length it had at t = 0
(the initial posture) with a stretch-reflex-like PD law:

    u_i(t_k + d) = clip(u_base + kp·(L_i − L_i(0))/L_i(0) + kd·L̇_i/L_i(0)·(1 s), 0, 1)

from the muscle states (L m, L̇ m/s) stamped t_k, published on /stance/excitation stamped t_k + d.
With ``delay`` d = 0 (default) it is a zero-delay PD: the plant then waits for each excitation
(a lockstep round trip per tick — correct, just slower than a delayed controller). The first d
seconds of an episode use u_base (published when the sensing stamped 0 arrives).
Parameters: kp, kd (dimensionless), u_base (0–1), delay (s, a multiple of the sensing period);
a change takes effect at the next episode start (the next sensing stamped 0). Topics are relative
(``stance/muscle_states`` → ``stance/excitation``), so the node runs in any graph namespace: it
keeps the contract of docs/own-controller.md and the graph backend can optimise kp, kd, u_base.
"""
from __future__ import annotations

import math
import sys

import numpy as np

from stance_sim.errors import UserInputError
from stance_sim.ros import ros_common as rc

from rclpy.node import Node  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rcl_interfaces.msg import SetParametersResult  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402


class PDControllerNode(Node):
    """Zero-delay (or fixed-delay) PD on muscle–tendon lengths, from messages alone."""

    def __init__(self, node_name: str = "stance_pd_controller", *, context=None,
                 parameter_overrides=None, cli_args=None) -> None:
        # use_sim_time stays false unless asked for, as for ControllerNode: this node too runs on
        # the stamps of the muscle states.
        super().__init__(node_name, context=context, parameter_overrides=list(parameter_overrides or []),
                         cli_args=cli_args)
        self.declare_parameter("kp", 2.0)
        self.declare_parameter("kd", 0.2)
        self.declare_parameter("u_base", 0.05)
        self.declare_parameter("delay", 0.0)
        self.declare_parameter("control_period", 0.001)
        self._check({})
        self.add_on_set_parameters_callback(self._on_set)
        self._names: list[str] | None = None
        self._L_ref: np.ndarray | None = None
        self._pub = self.create_publisher(JointState, rc.TOPIC_EXCITATION, rc.QOS_STREAM)
        self.create_subscription(JointState, rc.TOPIC_MUSCLE_STATES, self._on_sensing, rc.QOS_STREAM)

    def _check(self, changes: dict) -> dict:
        v = {n: changes.get(n, self.get_parameter(n).value)
             for n in ("kp", "kd", "u_base", "delay", "control_period")}
        for n, x in v.items():
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                raise UserInputError(f"{n}: must be a finite number, got {x!r}")
        if not 0 <= v["u_base"] <= 1:
            raise UserInputError(f"u_base: must lie in [0, 1], got {v['u_base']!r}")
        if v["delay"] < 0:
            raise UserInputError(f"delay: must be ≥ 0 s, got {v['delay']!r}")
        per = rc.period_ns(v["control_period"])
        d_ns = round(v["delay"] * 1e9)
        if d_ns % per:
            raise UserInputError(f"delay: {v['delay']} s is not a multiple of control_period")
        # applied at the next episode start (the next sensing stamped 0), never mid-episode
        self._pending = (per, d_ns // per, v)
        if not hasattr(self, "_p"):
            self._per_ns, self._n_delay, self._p = self._pending
        return v

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        try:
            self._check({p.name: p.value for p in params if p.name != "use_sim_time"})
        except ValueError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        return SetParametersResult(successful=True)

    def _on_sensing(self, msg: JointState) -> None:
        k = rc.tick_of(msg.header.stamp, self._per_ns)
        if k is None:
            return
        L = rc.as_numpy(msg.position)
        Ld = rc.as_numpy(msg.velocity)
        if k == 0 or self._L_ref is None or self._names != list(msg.name):
            if k != 0:
                return  # wait for an episode start
            self._per_ns, self._n_delay, self._p = self._pending
            self._names = list(msg.name)
            self._L_ref = L.copy()
            base = np.full(L.shape, self._p["u_base"])
            for j in range(self._n_delay):
                self._publish(j, base)
        p = self._p
        u = p["u_base"] + p["kp"] * (L - self._L_ref) / self._L_ref + p["kd"] * Ld / self._L_ref
        self._publish(k + self._n_delay, np.clip(u, 0.0, 1.0))

    def _publish(self, k: int, u: np.ndarray) -> None:
        msg = JointState()
        rc.fill_joint_state(msg, k * self._per_ns, self._names, u)
        self._pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    """Console entry point `stance-pd-controller` / `ros2 run stance_controller pd_controller`."""
    return rc.run_main(PDControllerNode, args)   # run_main sets the LOCALHOST discovery default


if __name__ == "__main__":
    sys.exit(main())
