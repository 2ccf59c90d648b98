"""Survival maps (stance-optimize robustness): the grid reproduces run_episodes cell by cell (the
preset's own episode at F0 × 1.0, +0 ms), checkpoints guard their grid, and a run killed with
SIGKILL after its first checkpoint resumes to the same table as an uninterrupted run."""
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

from stance_optimizer import robustness as R

REPO = pathlib.Path(__file__).resolve().parents[1]
PRESET = REPO / "models" / "presets" / "default.yaml"


@pytest.fixture(scope="module")
def model():
    from stance_sim.model import load_model
    return load_model()


def _preset_episode(model, config):
    """run_episodes of default.yaml's own parameters, built here independently of the module."""
    from stance_controller.episode import EpisodeSpec, run_episodes
    from stance_controller.gains import expand_gains
    from stance_controller.neural import expand_pairs
    from stance_controller.preset import load_preset
    p = load_preset(PRESET, pair_names=list(model.pair_names))
    u = np.atleast_2d(expand_pairs(p.u_ff_array(list(model.pair_names)), model.pair_index))
    kp, kd = expand_gains(p.gains_array()[None], model.groups)
    spec = EpisodeSpec(initial_posture=p.posture_array("initial")[None],
                       objective_posture=p.posture_array("objective")[None],
                       initial_activation=u.copy(), u_ff=u, kp=kp, kd=kd)
    return run_episodes(model, spec, config, nthread=1), p


def test_grid_cells_reproduce_run_episodes_bit_for_bit(model, tmp_path):
    """2×2 grid of 1 s episodes on 2 threads: F0 × 1.0 / +0 ms is the preset's own episode (its
    delays, full strength), and every cell is run_episodes with strength and τ_trans + extra."""
    from stance_controller.episode import EpisodeConfig
    from stance_controller.preset import load_preset
    grid = R.GridSpec(preset=str(PRESET), duration=1.0, strengths=(1.0, 0.6), extra_delays=(0.0, 0.06))
    res = R.run_grid(grid, tmp_path / "ck.json", threads=2)
    p = load_preset(PRESET)
    own, _ = _preset_episode(model, EpisodeConfig(duration=1.0, tau_fb=p.tau_fb, tau_trans=p.tau_trans))
    cell = {(c["strength"], c["extra_delay_s"]): c for c in res["episodes"]}
    base = cell[(1.0, 0.0)]
    assert base["t_fail_s"] == float(own.t_fail[0]) and base["j_stability"] == float(own.j_stability[0])
    assert base["fail_reason"] == str(own.fail_reason[0] or "")
    assert base["tau_fb_s"] == p.tau_fb and base["tau_trans_s"] == p.tau_trans
    for (s, d), rec in cell.items():
        ref, _ = _preset_episode(model, EpisodeConfig(duration=1.0, tau_fb=p.tau_fb, tau_trans=round(p.tau_trans + d, 6),
                                                      strength=s))
        assert rec["t_fail_s"] == float(ref.t_fail[0]), (s, d)
        assert rec["j_stability"] == float(ref.j_stability[0]), (s, d)
    # the axes act: the weakest, slowest cell falls inside the second (so a failing T_fail and its
    # reason are compared bit for bit above too)
    weak = cell[(0.6, 0.06)]
    assert weak["t_fail_s"] < 1.0 and weak["fail_reason"] and weak["j_stability"] != base["j_stability"]
    text = R.markdown_table(res)
    assert "| F0 × | +0 ms | +60 ms |" in text and "| 1.00 |" in text and "| 0.60 |" in text
    png = R.heat_map(res, tmp_path / "map.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_checkpoint_guards_its_grid(tmp_path):
    grid = R.GridSpec(preset=str(PRESET), duration=0.2, strengths=(1.0,), extra_delays=(0.0,))
    ck = tmp_path / "ck.json"
    R.run_grid(grid, ck, threads=1)
    with pytest.raises(R.RobustnessError, match="exists: pass resume"):
        R.run_grid(grid, ck, threads=1)
    other = R.GridSpec(preset=str(PRESET), duration=0.3, strengths=(1.0,), extra_delays=(0.0,))
    with pytest.raises(R.RobustnessError, match="written for another grid"):
        R.run_grid(other, ck, threads=1, resume=True)
    with pytest.raises(R.RobustnessError, match="repeated values"):
        R.GridSpec(preset=str(PRESET), strengths=(1.0, 1.0))
    with pytest.raises(R.RobustnessError, match="positive factors"):
        R.GridSpec(preset=str(PRESET), strengths=(0.0,))


def _cli(out: pathlib.Path) -> list[str]:
    return ["robustness", str(PRESET), "--out", str(out), "--duration", "1.0", "--strengths", "1.0", "0.8", "0.6",
            "--extra-delays-ms", "0", "60", "--threads", "1", "--quiet"]


def test_cli_resumes_after_kill9_to_the_same_table(tmp_path):
    """3×2 grid of 1 s episodes, one thread: SIGKILL after the first checkpointed episode, then
    --resume, gives the table and the episodes of an uninterrupted run."""
    from stance_optimizer.cli import main
    ref = tmp_path / "ref"
    assert main(_cli(ref)) == 0
    killed = tmp_path / "killed"
    ck = killed / "robustness_default.checkpoint.json"
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.Popen([sys.executable, "-m", "stance_optimizer.cli", *_cli(killed)], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    kill_when(proc, lambda: ck.exists() and len(json.loads(ck.read_text())["episodes"]) >= 1, poll=0.005)
    assert proc.returncode == -signal.SIGKILL, "the run should have been killed, not finished"
    done = len(json.loads(ck.read_text())["episodes"])
    assert 1 <= done < 6 and not (killed / "robustness_default.json").exists()
    with pytest.raises(SystemExit, match="pass resume"):
        main(_cli(killed))
    assert main(_cli(killed) + ["--resume"]) == 0
    a, b = (json.loads((d / "robustness_default.json").read_text()) for d in (ref, killed))
    assert a["table_markdown"] == b["table_markdown"] and a["cells"] == b["cells"]
    strip = [{k: v for k, v in e.items() if k != "wall_s"} for e in a["episodes"]]
    assert strip == [{k: v for k, v in e.items() if k != "wall_s"} for e in b["episodes"]]
    assert len(strip) == 6 and (killed / "robustness_default.png").exists()


def test_report_embeds_the_survival_map_found_beside_the_recording(tmp_path):
    """stance-eval report of a run folder that holds a robustness result adds its table and heat map."""
    from stance_eval import bagio, cli as eval_cli
    from stance_optimizer.cli import main
    run = tmp_path / "run"
    assert main(["robustness", "default", "--out", str(run), "--duration", "0.2", "--strengths", "1.0",
                 "--extra-delays-ms", "0", "--threads", "1", "--quiet"]) == 0
    t = np.arange(601) / 50.0
    s = np.sin(2 * np.pi * 0.5 * t)
    com = np.stack([0.03 + 0.002 * s, 0 * t, 0.95 + 1e-4 * s], axis=1)
    cop = np.stack([0.03 + 0.006 * s, 0 * t, 0 * t], axis=1)
    joints = ["hip_flexion_r", "knee_angle_r", "ankle_angle_r"]
    q = np.stack([0.05 * s, -0.1 * s, -0.02 * s], axis=1)
    from stance_eval.emg import MODEL_MUSCLE
    muscles = [f"{b}_{side}" for side in ("r", "l") for b in ["glut_med1", *MODEL_MUSCLE.values()]]
    bagio.write_synthetic_bag(run / "bag", t, com, cop, q, joints, np.full((t.size, len(muscles)), 0.02), muscles)
    out = tmp_path / "rep"
    assert eval_cli.main(["report", str(run), "--out", str(out), "--window", "2", "12"]) == 0
    md = (out / "report.md").read_text()
    assert "## Survival map: `default.yaml`" in md and "| 1.00 | stands 0.2 s |" in md
    assert "![survival map](robustness_default.png)" in md
    assert (out / "robustness_default.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # --robustness alone: none; --robustness FILE: that file, wherever it lies
    moved = tmp_path / "elsewhere"
    (run / "robustness_default.json").rename(moved.with_suffix(".json"))
    assert eval_cli.main(["report", str(run), "--out", str(tmp_path / "rep2"), "--window", "2", "12",
                          "--robustness"]) == 0
    assert "Survival map" not in (tmp_path / "rep2" / "report.md").read_text()
    assert eval_cli.main(["report", str(run), "--out", str(tmp_path / "rep3"), "--window", "2", "12",
                          "--robustness", str(moved.with_suffix(".json"))]) == 0
    assert "| 1.00 | stands 0.2 s |" in (tmp_path / "rep3" / "report.md").read_text()
    bad = tmp_path / "bad.json"
    bad.write_text("{}")
    assert eval_cli.main(["report", str(run), "--out", str(tmp_path / "rep4"), "--robustness", str(bad)]) == 2


def test_noise_axis_runs_each_seed_as_its_own_episode(model, tmp_path):
    """Noise level × the profile, one episode per seed: the cell at seed 2 is run_episodes with that
    noise and seed; seeds differ from each other and from the noise-free cell."""
    import dataclasses
    grid = R.GridSpec(preset=str(PRESET), duration=0.3, strengths=(1.0,), extra_delays=(0.0,),
                      noise_levels=(0.0, 2.0), seeds=2, noise_cutoff_hz=8.0, motor_noise=0.01)
    res = R.run_grid(grid, tmp_path / "ck.json", threads=2)
    eps = {(e["noise"], e["seed"]): e for e in res["episodes"]}
    assert set(eps) == {(0.0, None), (2.0, 1), (2.0, 2)}
    from stance_controller.episode import EpisodeConfig
    from stance_controller.preset import load_preset
    p = load_preset(PRESET)
    cfg = EpisodeConfig(duration=0.3, tau_fb=p.tau_fb, tau_trans=p.tau_trans, seed=2, sensory_noise=2e-4,
                        sensory_velocity_noise=2e-4, motor_noise=0.02, noise_cutoff_hz=8.0)
    ref, _ = _preset_episode(model, cfg)
    assert eps[(2.0, 2)]["j_stability"] == float(ref.j_stability[0])
    js = [eps[k]["j_stability"] for k in ((0.0, None), (2.0, 1), (2.0, 2))]
    assert len(set(js)) == 3
    assert R.episode_config(grid, p, R.Episode(1.0, 0.0, 2.0, 2)) == dataclasses.replace(cfg, strength=1.0)
    text = R.markdown_table(res)
    assert ("noise × 2 (sensory SD 0.0002·L0 on L and ·V_max on L̇, motor SD 0.02, 8 Hz low-pass), "
            "2 seeds per cell") in text
    assert "| 1.00 | 2/2 stand |" in text


def test_kernel_header_carries_strength_and_noise(model):
    """Workers run what direct mode runs: header[12:19] carries strength, seed and the noise fields,
    and the episode kernel's rows equal run_episodes of the config bit for bit."""
    import dataclasses
    from stance_controller.episode import EpisodeConfig, run_episodes
    from stance_optimizer import kernels as K
    from stance_optimizer.graph_backend import neural_jobs
    spec, p = R.preset_spec(model, PRESET)
    cfg = EpisodeConfig(duration=0.3, tau_fb=p.tau_fb, tau_trans=round(p.tau_trans + 0.06, 6), strength=0.6, seed=7,
                        sensory_noise=3e-4, sensory_velocity_noise=2e-4, motor_noise=0.01,
                        motor_noise_mode="multiplicative", noise_cutoff_hz=8.0)
    kw, ms = K.unpack_episode_header(K.pack_episode_header(cfg))
    kw.pop("failure_spheres_code")
    assert ms == "gait2392" and EpisodeConfig(**kw) == cfg
    kw, _ = K.unpack_episode_header(K.pack_episode_header(EpisodeConfig(duration=1.0)))
    assert kw["seed"] is None and kw["strength"] == 1.0 and kw["motor_noise_mode"] == "additive"
    res, reasons = K.EpisodeKernel(nthread=1)(K.pack_episode_header(cfg), K.pack_episode_rows(spec.normalised(70)))
    ref = run_episodes(model, spec, cfg, nthread=1)
    assert res[0, 0] == ref.t_fail[0] and res[0, 3] == ref.j_stability[0] and reasons == [str(ref.fail_reason[0] or "")]
    with pytest.raises(ValueError, match="not transported"):
        K.pack_episode_header(dataclasses.replace(cfg, pushes=(("pelvis", 10.0, 0.1, 0.1),)))
    with pytest.raises(ValueError, match="strength and noise"):
        neural_jobs(K.pack_episode_header(cfg), K.pack_episode_rows(spec.normalised(70)), model)
