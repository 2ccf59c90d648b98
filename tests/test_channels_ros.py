"""Vestibular and visual channels through the node graph: the Imu and head topics carry the
plant's own signals, and a controller with channel gains reproduces direct mode bit for bit."""
from __future__ import annotations

import numpy as np
import pytest
import rclpy.node
import yaml
from rclpy.parameter import Parameter

from ros_util import ros_context, spin_until
import ros_util as gc

pytestmark = pytest.mark.ros
DURATION = 0.3


@pytest.fixture(scope="module")
def model():
    return gc.model()


@pytest.fixture(scope="module")
def ms_preset(tmp_path_factory, model):
    """The 'falls' graph-test preset (20 + 20 ms) with both channels: a vestibular delay shorter
    than τ_fb (the node's lead is then τ_trans + τ_vest), channel noise, a seed."""
    from stance_controller.gains import GAIN_NAMES
    folder = tmp_path_factory.mktemp("ms_presets")
    base = gc.write_presets(folder, model)["falls"]
    doc = yaml.safe_load(base.read_text())
    vg = {g: 0.0 for g in GAIN_NAMES}
    vg.update(kp_ankle_ext=2.0, kd_ankle_ext=0.3, kp_hip_flex=-1.0)
    sg = {g: 0.0 for g in GAIN_NAMES}
    sg.update(kp_ankle_ext=1.5, kd_ankle_flex=-0.4)
    doc.update(name="test_ms", vestibular={"delay": 0.01, "gains": vg, "noise": {"pitch": 0.002, "pitch_rate": 0.01}},
               visual={"delay": 0.05, "gains": sg, "noise": {"head_position": 0.001, "head_velocity": 0.0}},
               noise={"seed": 7, "sensory_noise": 1e-4, "sensory_velocity_noise": 0.0, "motor_noise": 0.0,
                      "motor_noise_mode": "additive", "noise_cutoff_hz": 5.0})
    path = folder / "test_ms.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _direct(model, path):
    """The direct-mode episode of the preset, tick by tick (to see every tick's sensing)."""
    from stance_controller.episode import EpisodeConfig, preset_episode, run_episodes
    from stance_sim.schema.preset import load_preset
    p = load_preset(path, pair_names=list(model.pair_names))
    spec, fields = preset_episode(model, p)
    n = p.noise
    cfg = EpisodeConfig(duration=DURATION, tau_fb=p.tau_fb, tau_trans=p.tau_trans, record_every=1, seed=n["seed"],
                        sensory_noise=n["sensory_noise"], noise_cutoff_hz=n["noise_cutoff_hz"], **fields)
    seen = {}

    def on_tick(k, s, u):
        if k == 0:
            seen[0] = _row(s)
    ref = run_episodes(model, spec, cfg, nthread=1)
    traj = run_episodes(model, spec, cfg, nthread=1, on_tick=on_tick)
    assert ref.j_stability[0] == traj.j_stability[0]
    return ref, seen


def _row(s) -> np.ndarray:
    return np.concatenate([s.imu_orientation[0], s.imu_angular_velocity[0], s.imu_linear_acceleration[0],
                           s.head_position[0], s.head_velocity[0]])


class ChannelRecorder:
    """Imu, head position and velocity messages by stamp (ns)."""

    def __init__(self, node):
        from geometry_msgs.msg import PointStamped, Vector3Stamped
        from sensor_msgs.msg import Imu
        from stance_sim.schema import contract as C
        from stance_sim.ros import ros_common as rc
        self.rc = rc
        self.node = node
        self.imu, self.head, self.head_vel = {}, {}, {}
        self.frames = set()
        node.create_subscription(Imu, C.TOPIC_IMU, self._imu, rc.QOS_STREAM)
        node.create_subscription(PointStamped, C.TOPIC_HEAD_POSITION,
                                 lambda m: self.head.setdefault(rc.stamp_ns(m.header.stamp),
                                                                (m.point.x, m.point.y, m.point.z)), rc.QOS_STREAM)
        node.create_subscription(Vector3Stamped, C.TOPIC_HEAD_VELOCITY,
                                 lambda m: self.head_vel.setdefault(rc.stamp_ns(m.header.stamp),
                                                                    (m.vector.x, m.vector.y, m.vector.z)), rc.QOS_STREAM)

    def _imu(self, m):
        o, w, a = m.orientation, m.angular_velocity, m.linear_acceleration
        self.frames.add(m.header.frame_id)
        assert not any(m.orientation_covariance) and not any(m.linear_acceleration_covariance)
        self.imu.setdefault(self.rc.stamp_ns(m.header.stamp), (o.w, o.x, o.y, o.z, w.x, w.y, w.z, a.x, a.y, a.z))


def test_graph_with_channels_matches_direct_mode_and_the_imu_is_the_plants(ros_domain, model, ms_preset):
    from stance_controller.controller_node import ControllerNode
    from stance_sim.ros.plant_node import PlantNode
    from stance_sim.physics.sensors import IMU_FRAME

    ref, seen = _direct(model, ms_preset)
    with ros_context(ros_domain, "events") as (ctx, ex):
        rec = gc.Recorder(rclpy.node.Node("test_recorder", context=ctx))
        chan = ChannelRecorder(rclpy.node.Node("test_channels", context=ctx))
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter("preset", value=str(ms_preset)), Parameter("duration", value=DURATION),
            Parameter("excitation_timeout", value=20.0)])
        ctrl = ControllerNode(context=ctx, parameter_overrides=[Parameter("preset", value=str(ms_preset))])
        assert ctrl.config.channels.active == (True, True)
        for n in (rec.node, chan.node, plant, ctrl):
            ex.add_node(n)
        assert spin_until(ex, lambda: rec.ended(1), gc.WALL_LIMIT), rec.last_status
        assert spin_until(ex, lambda: rec.complete(1), 5.0)
        gc.assert_matches(rec.episode(1), ref, plant)
        assert ctrl.gaps == 0 and ctrl._stream.lead == 20 + 10
        n_ticks = int(rec.final[1]["tick"]) + 1
        assert spin_until(ex, lambda: len(chan.imu) >= n_ticks and len(chan.head_vel) >= n_ticks, 5.0)
    # the Imu of tick 0 is the plant's own sensing, bit for bit; its frame is the documented one
    got0 = np.array(chan.imu[0] + chan.head[0] + chan.head_vel[0])
    np.testing.assert_array_equal(got0, seen[0])
    assert chan.frames == {IMU_FRAME}
    # physics: a unit quaternion about y only; at rest after the reset the specific force is −g
    q = np.array([chan.imu[t][:4] for t in sorted(chan.imu)])
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    assert np.all(q[:, 1] == 0.0) and np.all(q[:, 3] == 0.0)
    R0 = np.array(chan.imu[0][7:10])
    np.testing.assert_allclose(np.linalg.norm(R0), 9.81, rtol=1e-3)
    assert R0[2] > 9.7
