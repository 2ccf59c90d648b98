"""The ``stance-optimizer`` node: a tiny joint design driven through ``~/start``, ``~/stop`` and
``~/status`` (stopped after a generation, resumed) ends with what ``stance-optimize joint`` writes
for the same options: the same CMA-ES histories and best J, candidates and preset."""
from __future__ import annotations

import json
import pathlib

import numpy as np
import pytest

pytestmark = pytest.mark.ros

rclpy = pytest.importorskip("rclpy")

from ros_util import call_trigger, ros_context, spin_until  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
SEED_PRESET = REPO / "models" / "presets" / "opt_uff3p44_seed1.yaml"
#: the budget: popsize 4, a 0.2 s stage of 4 generations and a 0.3 s stage of 2, one 0.4 s validation
BUDGET = {"popsize": 4, "seed": 3, "stages": [0.2, 0.3], "stage_generations": [4, 2],
          "stage_sigmas": [0.1, 0.05], "w_effort": 10.0, "validate_durations": [0.4], "validate_top": 2,
          "nthread": 1}


def _cli_args(out: pathlib.Path) -> list[str]:
    argv = ["joint", "--out", str(out), "--seed-preset", str(SEED_PRESET), "--preset-dir", str(out / "presets"),
            "--backend", "direct", "--quiet"]
    for k, v in BUDGET.items():
        argv += [f"--{k.replace('_', '-')}", *(str(x) for x in (v if isinstance(v, list) else [v]))]
    return argv


def _node_params(out: pathlib.Path) -> list:
    from rclpy.parameter import Parameter
    values = {"stage": "joint", "out": str(out), "seed_preset": str(SEED_PRESET),
              "preset_dir": str(out / "presets"), "backend": "direct", "quiet": True, **BUDGET}
    return [Parameter(k, value=v) for k, v in values.items()]


def _history(run: pathlib.Path, k: int) -> list:
    from stance_optimizer import checkpoint
    return checkpoint.load(run / f"joint_w10_stage{k}.pkl")["history"]


def _best_j(run: pathlib.Path) -> float:
    from stance_optimizer import checkpoint
    return float(checkpoint.load(run / "joint_w10_stage1.pkl")["es"].result.fbest)


def _preset(run: pathlib.Path) -> dict:
    import yaml
    doc = yaml.safe_load((run / "presets" / "opt_joint_w10_seed3.yaml").read_text())
    for key in ("date", "stage_wall_s", "command"):  # when, how long, and the process's command line
        doc["provenance"].pop(key)
    return doc


def test_node_stops_resumes_and_matches_the_cli(tmp_path, ros_domain):
    from std_msgs.msg import String

    from stance_optimizer.cli import main
    from stance_optimizer.optimizer_node import OptimizerNode

    ref = tmp_path / "cli"
    assert main(_cli_args(ref)) == 0
    run = tmp_path / "node"
    with ros_context(ros_domain) as (ctx, ex):
        node = OptimizerNode(context=ctx, parameter_overrides=_node_params(run))
        client = rclpy.create_node("test_optimizer_client", context=ctx)
        ex.add_node(node)
        ex.add_node(client)
        progress: list[dict] = []
        client.create_subscription(String, "/stance_optimizer/progress",
                                   lambda m: progress.append(json.loads(m.data)), 10)

        def status() -> dict:
            r = call_trigger(client, ex, "/stance_optimizer/status")
            assert r.success
            return json.loads(r.message)

        assert status()["state"] == "idle"
        assert not call_trigger(client, ex, "/stance_optimizer/stop").success   # nothing to stop
        start = call_trigger(client, ex, "/stance_optimizer/start")
        assert start.success, start.message
        assert not call_trigger(client, ex, "/stance_optimizer/start").success  # one run at a time
        assert call_trigger(client, ex, "/stance_optimizer/stop").success
        assert spin_until(ex, lambda: node.state["state"] == "stopped", 300.0), node.state
        st = status()
        done = len(_history(run, 0))
        assert 1 <= done < 4 and st["generation"] == done, (st, done)  # stopped after a checkpointed generation
        assert not (run / "joint_w10_stage1.pkl").exists() and not (run / "presets").exists()
        assert spin_until(ex, lambda: any(p.get("generation") == done for p in progress), 10.0), progress

        from rclpy.parameter import Parameter
        assert node.set_parameters([Parameter("resume", value=True)])[0].successful
        bad = node.set_parameters([Parameter("uff_param", value="linear")])[0]
        assert not bad.successful and "uff_param" in bad.reason
        assert call_trigger(client, ex, "/stance_optimizer/start").success
        assert spin_until(ex, lambda: node.state["state"] in ("completed", "failed"), 600.0), node.state
        st = status()
        assert st["state"] == "completed", st
        assert spin_until(ex, lambda: progress and progress[-1]["state"] == "completed", 10.0), progress[-1:]
        gens = [p for p in progress if p.get("generation") is not None]
        assert all(isinstance(p["eta_s"], (float, type(None))) for p in gens) and gens[-1]["total"] == 2

    for k in range(2):
        ha, hb = _history(ref, k), _history(run, k)
        assert len(ha) == len(hb) == BUDGET["stage_generations"][k]
        for ra, rb in zip(ha, hb):
            np.testing.assert_array_equal(ra.x, rb.x)
            np.testing.assert_array_equal(ra.j, rb.j)
    assert st["best_j"] == _best_j(ref) == _best_j(run)
    a = json.loads((ref / "joint_w10_candidates.json").read_text())["candidates"]
    b = json.loads((run / "joint_w10_candidates.json").read_text())["candidates"]
    assert len(a) == 2 and a == b
    assert _preset(ref) == _preset(run)
    assert (ref / "joint_w10_pareto.md").read_text() == (run / "joint_w10_pareto.md").read_text()


def test_node_parameters_mirror_the_cli_options(ros_domain):
    """One parameter per option of the gains and joint stages, with the CLI's default; a bad value
    at start-up names the parameter."""
    from rclpy.parameter import Parameter

    from stance_optimizer import cli
    from stance_optimizer.optimizer_node import NOT_PARAMETERS, OptimizerNode
    from stance_sim.errors import UserInputError

    with ros_context(ros_domain) as (ctx, ex):
        node = OptimizerNode(context=ctx)
        ex.add_node(node)
        opts = node.options()
        defaults = cli.stage_defaults("joint")
        for a in cli.option_actions():
            if a.dest in NOT_PARAMETERS:
                assert a.dest not in node._parameters
                continue
            assert a.dest in node._parameters, a.dest
            want = "ros" if a.dest == "backend" else getattr(defaults, a.dest)
            got = getattr(opts, a.dest)
            assert (list(got) if isinstance(got, (list, tuple)) else got) == \
                (list(want) if isinstance(want, (list, tuple)) else want), a.dest
        with pytest.raises(UserInputError, match="stage"):
            OptimizerNode("stance_optimizer_bad", context=ctx, parameter_overrides=[Parameter("stage", value="uff")])
