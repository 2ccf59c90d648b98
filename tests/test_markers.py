"""The plant's RViz markers: namespaces, ids, frame, rate, and muscle colours from the activation."""
from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.ros

rclpy = pytest.importorskip("rclpy")

from rclpy.parameter import Parameter  # noqa: E402
from ros_util import ros_context, spin_until  # noqa: E402

from stance_sim.ros import ros_common as rc  # noqa: E402


def test_marker_topic_carries_namespaces_ids_and_activation_colours(ros_domain):
    from sensor_msgs.msg import JointState
    from visualization_msgs.msg import MarkerArray

    from stance_controller.controller_node import ControllerNode
    from stance_sim.ros.plant_node import PlantNode
    from stance_sim.physics.scene import activation_colour

    duration, period = 0.1, 0.02
    frames, acts = [], {}
    with ros_context(ros_domain) as (ctx, ex):
        watch = rclpy.create_node("test_markers", context=ctx)
        watch.create_subscription(MarkerArray, rc.TOPIC_MARKERS, frames.append, rc.QOS_MARKERS)
        watch.create_subscription(JointState, rc.TOPIC_ACTIVATION,
                                  lambda m: acts.setdefault(rc.stamp_ns(m.header.stamp), rc.as_numpy(m.position)),
                                  rc.QOS_DISPLAY)
        ex.add_node(watch)
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter("duration", value=duration), Parameter("marker_period", value=period),
            Parameter("autostart", value=False)])
        ex.add_node(plant)
        assert spin_until(ex, lambda: plant._pub_markers.get_subscription_count() > 0, 10.0)
        ex.add_node(ControllerNode(context=ctx))
        from ros_util import call_trigger

        assert call_trigger(watch, ex, "/stance/plant/start").success
        n_expected = round(duration / period) + 1
        assert spin_until(ex, lambda: plant.state == "ended" and len(frames) >= n_expected, 120.0), len(frames)
        spin_until(ex, lambda: False, 0.3)
        assert plant._markers is not None
        bad = plant.set_parameters([Parameter("marker_period", value=-1.0)])
        assert not bad[0].successful and "marker_period" in bad[0].reason
    stamps = [rc.stamp_ns(f.markers[0].header.stamp) for f in frames]
    assert stamps == [round(k * period * 1e9) for k in range(n_expected)], stamps
    for f in frames:
        ids: dict[str, set] = {}
        for m in f.markers:
            assert m.header.frame_id == "world"
            ids.setdefault(m.ns, set()).add(m.id)
        assert ids == {"segments": {0}, "muscles": set(range(70)), "contact": set(range(8)),
                       "com": {0}, "cop": {0}, "grf": {0, 1}, "clock": {0}}, ids
    last = frames[-1]
    ns = rc.stamp_ns(last.markers[0].header.stamp)
    colours = np.array([[m.color.r, m.color.g, m.color.b] for m in last.markers if m.ns == "muscles"])
    np.testing.assert_allclose(colours, activation_colour(acts[ns]), atol=1e-6)
    assert np.ptp(colours[:, 0]) > 0.01   # the muscles differ: the colour follows each one's activation
    seg = next(m for m in last.markers if m.ns == "segments")
    assert len(seg.points) % 2 == 0 and len(seg.points) >= 18
    assert max(p.z for p in seg.points) > 1.4 and min(p.z for p in seg.points) < 0.1


def test_shipped_rviz_config_shows_the_marker_topic_in_world():
    import pathlib

    import yaml

    from stance_sim.schema import contract as C
    from stance_sim.ros.markers import NAMESPACES

    cfg = yaml.safe_load((pathlib.Path(__file__).resolve().parents[1] / "rviz" / "stance.rviz").read_text())
    vm = cfg["Visualization Manager"]
    assert vm["Global Options"]["Fixed Frame"] == C.WORLD_FRAME
    arrays = [d for d in vm["Displays"] if d["Class"] == "rviz_default_plugins/MarkerArray"]
    assert [d["Topic"]["Value"] for d in arrays] == [C.absolute(C.TOPIC_MARKERS)]
    assert sorted(arrays[0]["Namespaces"]) == sorted(NAMESPACES)
    assert arrays[0]["Topic"]["Depth"] == C.QOS_MARKERS.depth
