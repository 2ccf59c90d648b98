"""Plant and controller in two processes: same numbers as direct mode; a killed controller ends
the episode with 'controller_timeout'; stance-graph runs an episode and takes the graph down."""
from __future__ import annotations

import json
import math
import signal
import subprocess
import sys

import pytest
import rclpy.node
from rclpy.parameter import Parameter

import ros_util as gc
from ros_util import python_module, ros_context, ros_params, spin_until

pytestmark = pytest.mark.ros


@pytest.fixture(scope="module")
def model():
    return gc.model()


@pytest.fixture(scope="module")
def presets(tmp_path_factory, model):
    return gc.write_presets(tmp_path_factory.mktemp("presets"), model)


def _plant(ctx, preset, duration, timeout):
    from stance_sim.ros.plant_node import PlantNode

    return PlantNode(context=ctx, parameter_overrides=[
        Parameter("preset", value=str(preset)), Parameter("duration", value=duration),
        Parameter("excitation_timeout", value=timeout)])


def _stop(proc: subprocess.Popen) -> str:
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
    return proc.communicate()[0] or ""


def test_two_process_graph_matches_direct_mode(ros_domain, presets, model):
    ref = gc.direct_episode(model, presets["falls"], gc.DURATION["falls"])
    ctrl = python_module("stance_controller.controller_node",
                         *ros_params({"preset": str(presets["falls"])}))
    try:
        with ros_context(ros_domain) as (ctx, ex):
            plant = _plant(ctx, presets["falls"], gc.DURATION["falls"], 30.0)
            rec = gc.Recorder(rclpy.node.Node("test_recorder", context=ctx))
            ex.add_node(rec.node)
            ex.add_node(plant)
            ok = spin_until(ex, lambda: rec.ended(1) or ctrl.poll() is not None, gc.WALL_LIMIT)
            assert ok and rec.ended(1), (rec.last_status, ctrl.poll())
            assert spin_until(ex, lambda: rec.complete(1), 5.0)
            gc.assert_matches(rec.episode(1), ref, plant)
    finally:
        out = _stop(ctrl)
    assert ctrl.returncode in (0, -signal.SIGINT), out[-2000:]
    assert "Traceback" not in out, out[-3000:]


def test_killed_controller_process_ends_episode_with_reason(ros_domain, presets):
    ctrl = python_module("stance_controller.controller_node",
                         *ros_params({"preset": str(presets["stands"])}))
    try:
        with ros_context(ros_domain) as (ctx, ex):
            plant = _plant(ctx, presets["stands"], 30.0, 2.0)
            rec = gc.Recorder(rclpy.node.Node("test_recorder", context=ctx))
            ex.add_node(rec.node)
            ex.add_node(plant)
            assert spin_until(ex, lambda: plant._k >= 150 or plant.state == "ended", gc.WALL_LIMIT)
            assert plant.state == "running", rec.last_status
            ctrl.kill()  # SIGKILL: no goodbye
            ctrl.wait(timeout=10)
            assert spin_until(ex, lambda: rec.ended(1), 30.0), rec.last_status
            st = rec.final[1]
            assert st["level"] == 2 and st["message"] == "controller_timeout", st
            assert math.isnan(float(st["t_fail"]))
            # the plant reached at most the ticks the controller had streamed (loop delay ahead)
            assert 150 <= int(st["tick"]) and plant.state == "ended"
    finally:
        _stop(ctrl)


def test_stance_graph_runs_one_episode_and_exits(ros_domain, presets):
    proc = subprocess.run(
        [sys.executable, "-m", "stance_controller.graph", "--preset", str(presets["falls"]),
         "--duration", "0.2", "--grace", "5", "--wall-limit", "150"],
        capture_output=True, text=True, timeout=200)
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("STANCE_RESULT ")]
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert len(lines) == 1, proc.stdout
    res = json.loads(lines[0].split(" ", 1)[1])
    assert res["episode"] == 1 and int(res["tick"]) >= 1
    assert res["reason"] != "controller_timeout"
    assert float(res["time"]) <= 0.2 + 1e-12
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
