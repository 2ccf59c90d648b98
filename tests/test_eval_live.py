"""stance-replay republishes a bag; the evaluator node publishes metrics when status turns ERROR."""
from __future__ import annotations

import json
import pathlib
import sys
import threading
import time

import pytest

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from test_eval_report import _synthetic  # noqa: E402

pytestmark = pytest.mark.ros


@pytest.mark.timeout(120)
def test_replay_feeds_evaluator(tmp_path, ros_domain):
    rclpy = pytest.importorskip("rclpy")
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.parameter import Parameter
    from std_msgs.msg import String

    from stance_eval.evaluator_node import EvaluatorNode
    from stance_eval.replay import replay
    from stance_eval.topics import METRICS_TOPIC

    bag = _synthetic(tmp_path, fail_time=11.0)
    ctx = rclpy.context.Context()
    rclpy.init(context=ctx)
    ev = EvaluatorNode(context=ctx, parameter_overrides=[Parameter("window", value=[2.0, 12.0]),
                                                         Parameter("duration", value=0.0)])
    listener = Node("listener", context=ctx)
    got = []
    listener.create_subscription(String, METRICS_TOPIC, lambda m: got.append(json.loads(m.data)), 10)
    player = Node("player", context=ctx)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(ev)
    ex.add_node(listener)
    result = {}
    th = threading.Thread(target=lambda: result.setdefault("n", replay(player, bag, rate=10.0, discovery_wait=1.0)))
    try:
        th.start()
        end = time.monotonic() + 60
        while not got and time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
        th.join(timeout=30)
    finally:
        ex.shutdown()
        for n in (ev, listener, player):
            n.destroy_node()
        rclpy.shutdown(context=ctx)
    assert got, "no metrics published"
    m = got[0]
    assert "error" not in m, m
    assert m["episode_end"].startswith("failed: com_low")
    assert m["status"]["failed"] and m["status"]["fail_reason"] == "com_low"
    from stance_eval.bagio import read_metadata
    assert result["n"] == read_metadata(bag)["message_count"]      # every recorded message republished
    assert m["sway"]["com_ap_range_m"] == pytest.approx(0.004, rel=1e-2)
    assert m["joint_correlations"]["hip-knee"] == pytest.approx(-1.0, abs=1e-6)
    assert not m["sway"]["window"]["complete"]      # episode failed at 11 s, window asked to 12 s
