"""docs/own-controller.md stays true: its controller drives the plant, and its optimisation script
runs through the graph backend (shortened: 0.2 s episodes, one generation)."""
from __future__ import annotations

import json
import pathlib
import re
import subprocess
import sys

import pytest

pytestmark = pytest.mark.ros

pytest.importorskip("rclpy")

from ros_util import python_module  # noqa: E402

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "own-controller.md"


def _blocks() -> dict[str, str]:
    """'file: NAME' and 'run: NAME' blocks of the tutorial (the fenced code after each marker)."""
    text = DOC.read_text(encoding="utf-8")
    found = re.findall(r"<!-- (file|run): (\S+) -->\n```\w*\n(.*?)```", text, flags=re.S)
    return {f"{kind}:{name}": body for kind, name, body in found}


def test_tutorial_controller_runs_against_the_plant_and_is_optimised(tmp_path, ros_domain):
    blocks = _blocks()
    assert {"file:my_controller.py", "run:plant", "file:optimise_mine.py"} <= set(blocks)
    for key, body in blocks.items():
        if key.startswith("file:"):
            (tmp_path / key[5:]).write_text(body)
    # step 2 as written: the plant command line of the tutorial (shortened), then the controller
    plant_line = blocks["run:plant"].splitlines()[0].rstrip(" &")
    args = plant_line.split()[1:]
    assert plant_line.split()[0] == "stance-plant" and "exit_on_end:=true" in args
    args = [a.replace("duration:=1.0", "duration:=0.2") for a in args]
    plant = python_module("stance_sim.ros.plant_node", *args)
    ctrl = subprocess.Popen([sys.executable, "my_controller.py"], cwd=tmp_path, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)
    try:
        out = plant.communicate(timeout=180)[0]
    finally:
        ctrl.terminate()
        ctrl_out = ctrl.communicate(timeout=30)[0]
    lines = [ln for ln in out.splitlines() if ln.startswith("STANCE_RESULT ")]
    assert plant.returncode == 0 and len(lines) == 1, (out[-2000:], ctrl_out[-2000:])
    res = json.loads(lines[0][len("STANCE_RESULT "):])
    assert res["reason"] != "controller_timeout" and res["tick"] > 0 and res["rejected"] == 0, res
    # step 3: the optimisation script, one short generation
    opt = subprocess.run([sys.executable, "optimise_mine.py", "0.2", "1"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=400)
    assert opt.returncode == 0, opt.stdout[-2000:] + opt.stderr[-3000:]
    assert re.search(r"generation 1: best J \S+", opt.stdout), opt.stdout
    best = re.search(r"best: gain (\S+), u0 (\S+), J (\S+)", opt.stdout)
    assert best and 0.0 <= float(best.group(2)) <= 1.0 and float(best.group(3)) >= 0.0, opt.stdout
