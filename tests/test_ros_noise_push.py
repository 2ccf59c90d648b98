"""Noise and pushes through the node graph: the same seed gives the same run as direct mode, bit
for bit (sensory noise in the controller, motor noise in the plant), and a push published on
stance/push ahead of its time acts exactly as the direct-mode push.

SI units; pushes + anterior. Short episodes of the shipped preset in one process.
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import rclpy.node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from ros_util import ros_context, spin_until
import ros_util as gc
from stance_sim.schema import contract as C
from stance_sim.ros import ros_common as rc

DURATION = 0.4
NOISE = {"seed": 7, "sensory_noise": 0.002, "sensory_velocity_noise": 0.01, "motor_noise": 0.02,
         "noise_cutoff_hz": 10.0}


def _direct(model, preset, **cfg):
    from stance_controller.episode import EpisodeConfig, run_episodes

    spec, p = gc.episode_spec(model, preset)
    c = EpisodeConfig(duration=DURATION, tau_fb=p.tau_fb, tau_trans=p.tau_trans, record_every=1, **cfg)
    return run_episodes(model, spec, c, nthread=1)


def _run_graph(domain, preset, plant_params=(), ctrl_params=(), before_start=None):
    from stance_controller.controller_node import ControllerNode
    from stance_sim.ros.plant_node import PlantNode

    with ros_context(domain, "events") as (ctx, ex):
        plant = PlantNode(context=ctx, parameter_overrides=[
            Parameter("preset", value=preset), Parameter("duration", value=DURATION),
            Parameter("excitation_timeout", value=20.0), Parameter("autostart", value=before_start is None),
            *plant_params])
        ctrl = ControllerNode(context=ctx, parameter_overrides=[Parameter("preset", value=preset), *ctrl_params])
        rec = gc.Recorder(rclpy.node.Node("test_recorder", context=ctx))
        for n in (rec.node, plant, ctrl):
            ex.add_node(n)
        if before_start is not None:
            before_start(ctx, ex, plant)
            plant.state = "waiting"
        assert spin_until(ex, lambda: rec.ended(1), gc.WALL_LIMIT), rec.last_status
        assert spin_until(ex, lambda: rec.complete(1), 5.0)
        return rec.episode(1), plant, ctrl


@pytest.fixture(scope="module")
def model():
    return gc.model()


@pytest.fixture(scope="module")
def preset(tmp_path_factory, model):
    return str(gc.write_presets(tmp_path_factory.mktemp("presets"), model)["stands"])


def test_noisy_graph_equals_noisy_direct_mode(ros_domain, model, preset):
    ref = _direct(model, preset, **NOISE)
    quiet = _direct(model, preset)
    assert not np.array_equal(ref.j_stability, quiet.j_stability)
    rec, plant, ctrl = _run_graph(
        ros_domain, preset,
        plant_params=[Parameter("motor_noise", value=NOISE["motor_noise"]),
                      Parameter("noise_cutoff_hz", value=NOISE["noise_cutoff_hz"]),
                      Parameter("noise_seed", value=NOISE["seed"])],
        ctrl_params=[Parameter("sensory_noise", value=NOISE["sensory_noise"]),
                     Parameter("sensory_velocity_noise", value=NOISE["sensory_velocity_noise"]),
                     Parameter("noise_cutoff_hz", value=NOISE["noise_cutoff_hz"]),
                     Parameter("noise_seed", value=NOISE["seed"])])
    gc.assert_matches(rec, ref, plant)
    assert ctrl.gaps == 0


def test_push_topic_acts_as_the_direct_mode_push(ros_domain, model, preset):
    push = ("torso", 60.0, 0.1, 0.05)
    ref = _direct(model, preset, pushes=(push,))

    def publish_push(ctx, ex, plant):
        node = rclpy.node.Node("test_pusher", context=ctx)
        ex.add_node(node)
        pub = node.create_publisher(Float64MultiArray, C.TOPIC_PUSH, rc.qos_profile(C.QOS_PERTURBATION))
        assert spin_until(ex, lambda: pub.get_subscription_count() > 0, 10.0)
        msg = Float64MultiArray(data=[push[2], push[3], push[1], 0.0])
        msg.layout.dim = [MultiArrayDimension(label=push[0], size=4, stride=4)]
        pub.publish(msg)
        assert spin_until(ex, lambda: len(plant._pushes) == 1, 10.0)

    rec, plant, _ = _run_graph(ros_domain, preset, before_start=publish_push)
    gc.assert_matches(rec, ref, plant)


def test_preset_noise_section_drives_direct_mode_and_the_nodes(ros_domain, model, preset, tmp_path):
    """A preset carrying noise: stance-episode's config and the two nodes (no noise parameters
    given) run the same noisy episode as EpisodeConfig with those values, bit for bit."""
    import yaml

    from stance_sim.schema.preset import load_preset

    doc = yaml.safe_load(open(preset))
    doc["noise"] = {"seed": NOISE["seed"], "sensory_noise": NOISE["sensory_noise"],
                    "sensory_velocity_noise": NOISE["sensory_velocity_noise"],
                    "motor_noise": NOISE["motor_noise"], "noise_cutoff_hz": NOISE["noise_cutoff_hz"]}
    noisy = tmp_path / "noisy.yaml"
    noisy.write_text(yaml.safe_dump(doc))
    assert load_preset(noisy).noise["motor_noise_mode"] == "additive"
    ref = _direct(model, str(noisy), **NOISE)
    rec, plant, ctrl = _run_graph(ros_domain, str(noisy))
    gc.assert_matches(rec, ref, plant)

    from stance_controller import episode_cli

    args = episode_cli._parser().parse_args(["--preset", str(noisy), "--duration", str(DURATION)])
    _m, _spec, cfg, _info = episode_cli.build(args)
    assert (cfg.seed, cfg.sensory_noise, cfg.motor_noise, cfg.noise_cutoff_hz) == (
        NOISE["seed"], NOISE["sensory_noise"], NOISE["motor_noise"], NOISE["noise_cutoff_hz"])
    args = episode_cli._parser().parse_args(["--preset", str(noisy), "--motor-noise", "0", "--seed", "3"])
    _m, _spec, cfg, _info = episode_cli.build(args)
    assert cfg.motor_noise == 0.0 and cfg.seed == 3 and cfg.sensory_noise == NOISE["sensory_noise"]
