"""Joint u_ff + gains design: parametrisation, held norm, cost, Pareto front, EMG ranges, and a
tiny real run of `stance-optimize joint` killed with SIGKILL and resumed bit-identically."""
from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import sys

import numpy as np
import pytest

from proc_util import kill_when

from stance_optimizer import checkpoint
from stance_optimizer import joint_design as JD
from stance_optimizer.emg_ranges import EmgRangeError, emg_deviations, load_emg_ranges, outside_count

REPO = pathlib.Path(__file__).resolve().parents[1]
SEED_PRESET = REPO / "models" / "presets" / "opt_uff3p44_seed1.yaml"


def _problem(seed_uff=None) -> JD.JointProblem:
    groups = ["hip_ext"] * 70
    pair_index = np.repeat(np.arange(35), 2)
    u = np.linspace(0.01, 0.6, 35) if seed_uff is None else seed_uff
    return JD.JointProblem(posture=np.zeros(7), groups=groups, pair_index=pair_index, seed_uff=u,
                           seed_gains=np.linspace(0.0, 30.0, 18))


def test_parametrisation_x0_is_the_seed_and_stays_in_bounds():
    prob = _problem()
    for mode in ("logit", "bounded"):
        p = JD.JointParametrisation(prob, mode)
        u, g, raw = p.to_controller(p.x0())
        np.testing.assert_allclose(u[0], np.clip(prob.seed_uff, JD.LOGIT_EPS, 1), rtol=1e-12)
        np.testing.assert_allclose(g[0], np.maximum(prob.seed_gains, 1e-3), rtol=1e-12)
        assert raw[0] == pytest.approx(2 * np.sum(u[0] ** 2))
    p = JD.JointParametrisation(prob, "logit")
    u, g, _ = p.to_controller(np.random.default_rng(0).normal(0, 5, (50, JD.N_X)))
    assert np.all((u > 0) & (u < 1)) and np.all(g > 0)
    lo, hi = JD.JointParametrisation(prob, "bounded").bounds()
    np.testing.assert_allclose(prob.seed_uff + np.array(lo[:35]), 0)
    np.testing.assert_allclose(prob.seed_uff + np.array(hi[:35]), 1)
    with pytest.raises(ValueError, match="53"):
        p.to_controller(np.zeros((1, 18)))


def test_held_norm_projects_onto_the_target_with_caps():
    w = np.full(35, 2.0)
    rng = np.random.default_rng(1)
    u = rng.uniform(0.05, 0.9, (6, 35))
    for target in (2.07, 30.0):  # 30 of at most 70: several pairs reach 1 and are held there
        h = JD.hold_sum_squares(u, w, target)
        np.testing.assert_allclose((w * h ** 2).sum(axis=1), target, rtol=1e-12)
        assert np.all(h <= 1.0) and np.all(h > 0)
        free = h < 1.0  # the pattern of the uncapped pairs is kept (one scale per row)
        ratio = np.where(free, h / u, np.nan)
        np.testing.assert_allclose(np.nanmax(ratio, axis=1), np.nanmin(ratio, axis=1), rtol=1e-12)
    assert np.any(JD.hold_sum_squares(u, w, 30.0) == 1.0)
    with pytest.raises(ValueError, match="not reachable"):
        JD.hold_sum_squares(u, w, 70.0)
    p = JD.JointParametrisation(_problem(), "logit", hold_norm=2.07)
    uu, _, raw = p.to_controller(np.random.default_rng(2).normal(0, 1, (5, JD.N_X)))
    np.testing.assert_allclose((2 * uu ** 2).sum(axis=1), 2.07, rtol=1e-12)
    assert not np.allclose(raw, 2.07)


def test_cost_adds_effort_or_anchor():
    jf, js = np.array([0.0, 0.5]), np.array([0.2, 0.2])
    norm = np.array([3.0, 2.0])
    base = JD.episode_cost(jf, js)
    s = JD.JointSettings(w_effort=10.0)
    np.testing.assert_allclose(JD.joint_cost(jf, js, norm, norm, s), base + 10.0 * norm)
    h = JD.JointSettings(hold_norm=2.07, w_effort=10.0, w_anchor=2.0)
    raw = np.array([2.07, 2.07 * np.e])
    np.testing.assert_allclose(JD.joint_cost(jf, js, norm, raw, h), base + np.array([0.0, 2.0]))
    with pytest.raises(ValueError, match="w_effort"):
        JD.JointSettings(w_effort=-1.0)
    with pytest.raises(ValueError, match="duration"):
        JD.Stage(0.0, 3, 0.1)


def test_emg_term_counts_only_known_bounds():
    preset, model = _seed_and_model()
    ranges = {"soleus": (None, 0.05), "tibialis_anterior": (0.02, 0.1), "erector_spinae": (None, None)}
    prob = JD.JointProblem.from_preset(preset, model, emg_ranges=ranges)
    names = list(model.muscle_names)
    assert [names[i] for i in prob.emg_index] == ["soleus_r", "tib_ant_r"]
    act = np.full((3, 70), 0.03)
    act[1, names.index("soleus_r")] = 0.15                # 0.10 above the upper bound
    act[2, names.index("tib_ant_r")] = 0.0                # 0.02 below the lower bound
    act[2, names.index("ercspn_r")] = 0.9                 # no bound: not counted
    np.testing.assert_allclose(prob.emg_sq_deviation(act), [0.0, 0.01, 0.0004])
    s = JD.JointSettings(w_emg=100.0)
    j = JD.joint_cost(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3), s, prob.emg_sq_deviation(act))
    np.testing.assert_allclose(j, [0.0, 1.0, 0.04])


def test_pareto_front():
    a = np.array([1.0, 2.0, 3.0, 1.5, 2.5, 0.5])
    b = np.array([5.0, 2.0, 1.0, 4.0, 3.0, 9.0])
    assert JD.pareto_front(a, b).tolist() == [5, 0, 3, 1, 2]  # 4 is dominated by 1
    # a held Σc² equal up to rounding: only the lowest J_stability is on the front
    assert JD.pareto_front([2.07, 2.07 + 1e-13, 2.07 - 1e-13], [0.3, 0.2, 0.4]).tolist() == [1]


def test_emg_ranges_loader(tmp_path):
    r = load_emg_ranges()  # the evaluator's data file: only the soleus upper bound is known
    assert r["soleus"] == (None, 0.05) and r["biceps_femoris"] == (None, None)
    names = [f"{m}_{s}" for s in ("r", "l") for m in
             ("bifemlh", "med_gas", "lat_gas", "soleus", "tib_ant", "ercspn", "intobl", "extobl")]
    act = np.full((2, 16), 0.03)
    act[1, names.index("soleus_r")] = 0.18
    dev = emg_deviations(act, names, r)
    np.testing.assert_allclose(dev["soleus"], [0.0, 0.13])
    assert np.all(np.isnan(dev["tibialis_anterior"]))
    n, s = outside_count(dev)
    assert n.tolist() == [0, 1] and s[1] == pytest.approx(0.13)
    bad = tmp_path / "bad.yaml"
    bad.write_text("muscles:\n  quadriceps: {range: [0.0, 0.1]}\n")
    with pytest.raises(EmgRangeError, match="quadriceps"):
        load_emg_ranges(bad)
    bad.write_text("muscles:\n  soleus: {range: [0.2, 0.1]}\n")
    with pytest.raises(EmgRangeError, match="low 0.2 > high 0.1"):
        load_emg_ranges(bad)


def _cli_args(out: pathlib.Path) -> list[str]:
    return ["joint", "--out", str(out), "--seed-preset", str(SEED_PRESET), "--popsize", "4", "--seed", "3",
            "--stages", "0.2", "0.3", "--stage-generations", "4", "2", "--stage-sigmas", "0.1", "0.05",
            "--w-effort", "10", "--validate-durations", "0.4", "--validate-top", "2",
            "--preset-dir", str(out / "presets"), "--nthread", "1", "--quiet"]


def _histories(out: pathlib.Path) -> list:
    return [checkpoint.load(out / f"joint_w10_stage{k}.pkl")["history"] for k in range(2)]


def test_joint_cli_resumes_bit_identically_after_kill9(tmp_path):
    """A tiny real run (popsize 4, 0.2 s and 0.3 s stages, 0.4 s validation) killed with SIGKILL
    after its first checkpointed generation, resumed, equals an uninterrupted run."""
    from stance_optimizer.cli import main
    ref = tmp_path / "ref"
    assert main(_cli_args(ref)) == 0
    killed = tmp_path / "killed"
    ck = killed / "joint_w10_stage0.pkl"
    env = dict(os.environ)
    proc = subprocess.Popen([sys.executable, "-m", "stance_optimizer.cli", *_cli_args(killed)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    kill_when(proc, lambda: ck.exists() and len(checkpoint.load(ck)["history"]) >= 1)
    assert proc.returncode == -signal.SIGKILL, "the run should have been killed, not finished"
    done = len(checkpoint.load(ck)["history"])
    assert 1 <= done < 4 and not (killed / "joint_w10_candidates.json").exists()
    assert main(_cli_args(killed) + ["--resume"]) == 0
    for ha, hb in zip(_histories(ref), _histories(killed)):
        assert len(ha) == len(hb) > 0
        for ra, rb in zip(ha, hb):
            np.testing.assert_array_equal(ra.x, rb.x)
            np.testing.assert_array_equal(ra.j, rb.j)
            np.testing.assert_array_equal(ra.info["t_fail"], rb.info["t_fail"])
    a = json.loads((ref / "joint_w10_candidates.json").read_text())["candidates"]
    b = json.loads((killed / "joint_w10_candidates.json").read_text())["candidates"]
    assert len(a) == 2 and a == b
    # the curriculum moved u_ff (not only the gains) and validated over 0.4 s
    seed_u = JD.JointProblem.from_preset(*_seed_and_model()).seed_uff
    assert not np.allclose(a[0]["u_ff"], seed_u)
    assert set(a[0]["validation"]) == {"0.4"}
    import yaml
    ya, yb = (yaml.safe_load((d / "presets" / "opt_joint_w10_seed3.yaml").read_text()) for d in (ref, killed))
    for doc in (ya, yb):  # what differs between two runs by nature: when, how long, the command line
        for key in ("date", "stage_wall_s", "command"):
            doc["provenance"].pop(key)
    assert ya == yb and ya["provenance"]["validation"]["0.4"]["t_fail"] == 0.4


def _seed_and_model():
    from stance_sim.schema.preset import load_preset
    from stance_sim.physics.model import load_model
    model = load_model()
    return load_preset(SEED_PRESET, pair_names=model.pair_names), model


def test_channel_gains_are_searched_signed_over_the_chosen_groups():
    prob = _problem()
    p = JD.JointParametrisation(prob, "logit", channels=("vestibular",), channel_groups=("ankle_ext", "hip_ext"))
    assert p.n_x == JD.N_X + 4 and p.x0().shape == (JD.N_X + 4,)
    assert p.channel_gains(p.x0()[None])[0].tolist() == [0.0] * 36
    x = np.zeros((1, p.n_x))
    x[0, JD.N_X:] = [-1.0, 2.0, 0.5, -0.5]     # GAIN_NAMES order: kp, kd of hip_ext, then of ankle_ext
    g = p.channel_gains(x)[0]
    from stance_controller.gains import GAIN_NAMES
    named = {n: g[i] for i, n in enumerate(GAIN_NAMES) if g[i] != 0}
    sc = {k[1]: v for k, v in JD.CHANNEL_SCALE.items() if k[0] == "vestibular"}
    assert named == {"kp_hip_ext": -1.0 * sc["kp"], "kd_hip_ext": 2.0 * sc["kd"], "kp_ankle_ext": 0.5 * sc["kp"],
                     "kd_ankle_ext": -0.5 * sc["kd"]}
    assert not np.any(g[18:])                 # the visual channel is not searched
    assert JD.JointParametrisation(prob).channel_gains(np.zeros((1, JD.N_X))) is None
    with pytest.raises(ValueError, match="unknown"):
        JD.JointSettings(channels=("vision",))


def test_joint_cli_with_channels_writes_a_multisensory_preset(tmp_path):
    """A tiny real run over the vestibular and visual ankle gains: the preset carries both
    sections, and its candidate replays in stance-episode to the same J_stability."""
    from stance_optimizer.cli import main
    run = tmp_path / "ms"
    args = _cli_args(run) + ["--channels", "vestibular", "visual", "--channel-groups", "ankle_ext", "ankle_flex",
                             "--visual-delay", "0.12", "--label", "ms"]
    assert main(args) == 0
    cands = json.loads((run / "joint_ms_candidates.json").read_text())["candidates"]
    assert len(cands[0]["channel_gains"]) == 36 and any(v != 0 for v in cands[0]["channel_gains"])
    from stance_sim.schema.preset import load_preset
    from stance_controller.channels import Channels
    from stance_sim.physics.model import load_model
    model = load_model()
    pre = load_preset(run / "presets" / "opt_joint_ms_seed3.yaml", pair_names=model.pair_names)
    ch = Channels.from_preset(pre)
    assert ch.visual.delay == 0.12 and ch.vestibular.delay == 0.05
    np.testing.assert_array_equal(ch.group_gains(), cands[0]["channel_gains"])
    from stance_controller.episode import EpisodeConfig, preset_episode, run_episodes
    spec, fields = preset_episode(model, pre)
    r = run_episodes(model, spec, EpisodeConfig(duration=0.4, **fields))
    assert r.j_stability[0] == pytest.approx(cands[0]["validation"]["0.4"]["j_stability"], rel=1e-12)
