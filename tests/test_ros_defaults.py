"""Out of the box: `stance-plant` and `stance-controller` with no arguments run the shipped preset
and stand its 5 s episode; every entry point goes through `ros_common.run_main`."""
from __future__ import annotations

import ast
import pathlib
import time

import pytest

pytestmark = pytest.mark.ros

rclpy = pytest.importorskip("rclpy")

from ros_util import python_module, ros_context, spin_until  # noqa: E402

from stance_sim.ros import ros_common as rc  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]


def test_plant_and_controller_with_no_arguments_stand_the_default_episode(ros_domain):
    from diagnostic_msgs.msg import DiagnosticStatus

    procs = [python_module("stance_sim.ros.plant_node"), python_module("stance_controller.controller_node")]
    final: dict = {}
    try:
        with ros_context(ros_domain) as (ctx, ex):
            node = rclpy.create_node("test_watch", context=ctx)
            ex.add_node(node)

            def on_status(msg):
                vals = {kv.key: kv.value for kv in msg.values}
                if vals.get("state") == "ended":
                    final.update(vals, message=msg.message)

            node.create_subscription(DiagnosticStatus, rc.TOPIC_STATUS, on_status, rc.QOS_STATUS)
            ok = spin_until(ex, lambda: bool(final) or any(p.poll() is not None for p in procs), 240.0)
    finally:
        for p in procs:
            p.terminate()
        outs = [p.communicate(timeout=30)[0] for p in procs]
    assert ok and final, outs
    assert final["message"] == "completed", (final, outs)
    assert float(final["time"]) == pytest.approx(5.0) and float(final["t_fail"]) == 5.0, final
    assert int(final["tick"]) == 5000 and int(final["rejected"]) == 0, final


def _mains(path: pathlib.Path) -> ast.FunctionDef | None:
    tree = ast.parse(path.read_text())
    return next((n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name == "main"), None)


def test_every_node_entry_point_goes_through_run_main():
    """The console entry points that start a node call ros_common.run_main (which sets the
    LOCALHOST discovery default and owns init/spin/shutdown) and never rclpy.init themselves."""
    modules = ["stance_sim/stance_sim/ros/plant_node.py", "stance_sim/stance_sim/ros/topic_tool.py",
               "stance_controller/stance_controller/controller_node.py",
               "stance_controller/stance_controller/pd_node.py",
               "stance_eval/stance_eval/recorder_node.py", "stance_eval/stance_eval/replay.py",
               "stance_eval/stance_eval/evaluator_node.py",
               "stance_optimizer/stance_optimizer/worker_node.py",
               "stance_optimizer/stance_optimizer/optimizer_node.py"]
    for rel in modules:
        fn = _mains(REPO / "src" / rel)
        assert fn is not None, rel
        src = ast.unparse(fn)
        assert "run_main(" in src, f"{rel}: main() does not use ros_common.run_main"
        assert "rclpy.init(" not in src, f"{rel}: main() initialises rclpy itself"


def test_run_main_sets_localhost_and_exits_2_on_bad_parameters(ros_domain, monkeypatch):
    import subprocess
    import sys

    monkeypatch.delenv("ROS_AUTOMATIC_DISCOVERY_RANGE", raising=False)
    code = ("import os, sys; from stance_sim.ros.topic_tool import main; "
            "rc = main(['echo', '/nowhere', '--timeout', '0.2']); "
            "print('RANGE', os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE']); sys.exit(rc)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 2 and "RANGE LOCALHOST" in out.stdout, (out.stdout, out.stderr)
    assert "error: topic: '/nowhere' not found" in out.stderr, out.stderr
    t0 = time.monotonic()
    p = python_module("stance_sim.ros.plant_node", "--ros-args", "-p", "tendon:=stiff")
    text = p.communicate(timeout=60)[0]
    assert p.returncode == 2 and "tendon: must be one of 'compliant', 'rigid'" in text, text
    assert time.monotonic() - t0 < 60


def test_importing_the_nodes_leaves_the_environment_alone():
    """The LOCALHOST default is set by run_main (or before an rclpy.init), never by an import."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    code = ("import os; import stance_sim.ros.ros_common, stance_sim.ros.plant_node, stance_sim.ros.topic_tool, "
            "stance_controller.controller_node, stance_controller.pd_node, stance_optimizer.optimizer_node, "
            "stance_optimizer.pool, stance_eval.recorder_node; "
            "print('RANGE', os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE'))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert out.returncode == 0 and "RANGE None" in out.stdout, (out.stdout, out.stderr)


@pytest.mark.parametrize("raised, code, traceback", [("UserInputError('popsize: must be >= 2')", 2, False),
                                                     ("ValueError('a bug')", 1, True)])
def test_run_main_one_line_only_for_user_input(ros_domain, raised, code, traceback):
    """Bad user input: one line, exit 2; any other error (a ValueError of the program included)
    keeps its traceback."""
    import subprocess
    import sys

    src = ("import sys; from stance_sim.ros import ros_common as rc; from stance_sim.errors import UserInputError\n"
           f"def make():\n    raise {raised}\n"
           "sys.exit(rc.run_main(make, ['x']))")
    out = subprocess.run([sys.executable, "-c", src], capture_output=True, text=True, timeout=60)
    assert out.returncode == code, out.stderr
    assert ("Traceback" in out.stderr) is traceback, out.stderr
    if not traceback:
        assert out.stderr.strip() == "error: popsize: must be >= 2", out.stderr
