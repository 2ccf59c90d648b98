"""Force feedback, integral and command filter through the node graph: the controller node (force
from the effort of stance/muscle_states) reproduces direct mode bit for bit."""
from __future__ import annotations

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


@pytest.fixture(scope="module", params=["proprioceptive", "with_channels"])
def pw_preset(request, tmp_path_factory, model):
    """The 'falls' graph-test preset (20 + 20 ms) with the three pathways on; the force delay
    (10 ms) is the shortest sensory delay, so it sets the node's lead."""
    from stance_controller.gains import GAIN_NAMES
    folder = tmp_path_factory.mktemp("pw_presets")
    doc = yaml.safe_load(gc.write_presets(folder, model)["falls"].read_text())
    doc.update(name="test_pw", force_feedback={"delay": 0.01, "gains": {"kf_ankle_ext": 0.4, "kf_knee_ext": 0.2,
                                                                          "kf_ankle_flex": -0.3}},
               integral={"gains": {"ki_ankle_ext": 3.0, "ki_hip_ext": 1.0}, "limit": 0.05},
               command_filter={"tau": 0.01},
               noise={"seed": 5, "sensory_noise": 1e-4, "sensory_velocity_noise": 0.0, "motor_noise": 0.0,
                      "motor_noise_mode": "additive", "noise_cutoff_hz": 0.0})
    if request.param == "with_channels":
        vg = {g: 0.0 for g in GAIN_NAMES}
        vg.update(kp_ankle_ext=2.0, kd_ankle_ext=0.3)
        doc["vestibular"] = {"delay": 0.03, "gains": vg, "noise": {"pitch": 0.001, "pitch_rate": 0.0}}
    path = folder / f"test_pw_{request.param}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _direct(model, path):
    from stance_controller.episode import EpisodeConfig, preset_episode, run_episodes
    from stance_sim.schema.preset import load_preset
    p = load_preset(path, pair_names=list(model.pair_names))
    spec, fields = preset_episode(model, p)
    n = p.noise
    cfg = EpisodeConfig(duration=DURATION, tau_fb=p.tau_fb, tau_trans=p.tau_trans, record_every=1, seed=n["seed"],
                        sensory_noise=n["sensory_noise"], **fields)
    ref = run_episodes(model, spec, cfg, nthread=1)
    fast = run_episodes(model, spec, EpisodeConfig(**{**cfg.__dict__, "record_every": 0}), nthread=1)
    assert ref.j_stability[0] == fast.j_stability[0] and ref.t_fail[0] == fast.t_fail[0]
    return ref


def test_graph_with_pathways_matches_direct_mode(ros_domain, model, pw_preset):
    from stance_controller.controller_node import ControllerNode
    from stance_sim.ros.plant_node import PlantNode

    ref = _direct(model, pw_preset)
    with ros_context(ros_domain, "events") as (ctx, ex):
        rec = gc.Recorder(rclpy.node.Node("test_recorder", context=ctx))
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter("preset", value=str(pw_preset)), Parameter("duration", value=DURATION),
            Parameter("excitation_timeout", value=20.0)])
        ctrl = ControllerNode(context=ctx, parameter_overrides=[Parameter("preset", value=str(pw_preset))])
        assert ctrl.config.uses_pathways and ctrl.config.force_delay == 0.01
        for n in (rec.node, plant, ctrl):
            ex.add_node(n)
        assert spin_until(ex, lambda: rec.ended(1), gc.WALL_LIMIT), rec.last_status
        assert spin_until(ex, lambda: rec.complete(1), 5.0)
        gc.assert_matches(rec.episode(1), ref, plant)
        assert ctrl.gaps == 0 and ctrl._stream.lead == 20 + 10
