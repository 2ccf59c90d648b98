"""stance-eval report / metrics from a short synthetic bag written with the contract topics."""
from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from stance_eval import bagio, cli
from stance_eval.emg import MODEL_MUSCLE

JOINTS = ["lumbar_extension", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
          "hip_flexion_l", "knee_angle_l", "ankle_angle_l", "pelvis_tx", "pelvis_ty", "pelvis_tilt"]
MUSCLES = [f"{b}_{s}" for s in ("r", "l") for b in ["glut_med1", *MODEL_MUSCLE.values()]]


def _synthetic(tmp_path, storage="mcap", fail_time=None):
    fs, dur = 50.0, 12.0
    t = np.arange(int(dur * fs) + 1) / fs
    s = np.sin(2 * np.pi * 0.5 * t)
    com = np.stack([0.03 + 0.002 * s, np.zeros_like(t), 0.95 + 1e-4 * s], axis=1)
    cop = np.stack([0.03 + 0.006 * s, np.zeros_like(t), np.zeros_like(t)], axis=1)
    q = np.zeros((t.size, len(JOINTS)))
    q[:, 1], q[:, 2], q[:, 3] = 0.05 * s, -0.1 * s, -0.02 * s
    q[:, 4:7] = q[:, 1:4]
    act = np.full((t.size, len(MUSCLES)), 0.02)
    act[:, MUSCLES.index("soleus_r")] = 0.08     # above the shipped 5 % MVC upper bound
    bag = bagio.write_synthetic_bag(tmp_path / "run" / "bag", t, com, cop, q, JOINTS, act, MUSCLES,
                                    storage=storage, fail_time=fail_time)
    return bag


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_read_synthetic_bag(tmp_path, storage):
    bag = _synthetic(tmp_path, storage, fail_time=11.0)
    rec = bagio.read_recording(tmp_path / "run")          # a run directory holding one bag
    assert rec.com.values.shape == (601, 3) and rec.activation.values.shape == (601, len(MUSCLES))
    assert rec.joints.names == JOINTS
    np.testing.assert_allclose(rec.com.t, np.arange(601) / 50.0, atol=1e-9)
    assert rec.failed is not None and rec.failed["message"] == "com_low"
    assert rec.failed["t"] == pytest.approx(11.0, abs=0.03)
    assert rec.counts["/stance/com"] == 601
    assert bagio.read_metadata(bag)["storage_identifier"] == storage


def test_report_command_writes_files(tmp_path):
    _synthetic(tmp_path)
    out = tmp_path / "rep"
    rc = cli.main(["report", str(tmp_path / "run"), "--out", str(out), "--window", "2", "12"])
    assert rc == 0
    for name in ("report.md", "metrics.json", "sway.png", "phase_portrait.png", "cop_spectrum.png", "activations.png"):
        f = out / name
        assert f.exists() and f.stat().st_size > 500, name
        if name.endswith(".png"):
            assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    m = json.loads((out / "metrics.json").read_text())
    assert m["sway"]["cop_ap_range_m"] == pytest.approx(0.012, rel=1e-3)
    assert m["sway"]["com_ap_range_m"] == pytest.approx(0.004, rel=1e-3)
    assert m["sway"]["cop_ap_spectrum"]["peak_hz"] == pytest.approx(0.5, abs=0.11)
    assert m["joint_correlations"]["hip-knee"] == pytest.approx(-1.0, abs=1e-9)
    assert m["joint_correlations"]["hip-ankle"] == pytest.approx(-1.0, abs=1e-9)
    assert m["joint_correlations"]["knee-ankle"] == pytest.approx(1.0, abs=1e-9)
    sol = m["emg"]["r"]["soleus"]
    assert sol["model_muscle"] == "soleus_r" and sol["status"] == "above"
    assert sol["deviation"] == pytest.approx(0.03)
    assert m["emg"]["r"]["erector_spinae"]["status"] == "not_comparable"
    md = (out / "report.md").read_text()
    assert "Table 4" in md and "20.48 ± 6.97" in md and "1.60" in md   # human and paper (2.07) CoP AP range
    assert "12.00" in md                                                   # this run's CoP AP range in mm
    assert "-0.579" in md                                                  # paper hip-ankle at 2.07
    assert "Panzer 1995's ranges" in md
    hs = m["sway_human"]                                                   # 10-s analysis window: 2–12 s
    assert hs["computed"] and hs["window_s"] == [2.0, 12.0] and hs["window_length_s"] == 10.0
    assert hs["measures"]["rms_mm"] == pytest.approx(6.0 / np.sqrt(2), rel=1e-3)
    assert hs["measures"]["mvelo_mm_s"] == pytest.approx(4 * 6.0 * 0.5, rel=1e-3)
    assert hs["cop_com_range_ratio"] == pytest.approx(3.0, rel=1e-3)
    assert hs["inside"]["range_mm"] is False and hs["inside"]["rms_mm"] is True
    assert "## Sway against human data" in md and "2.61 – 4.07 – 6.45" in md and "(10 s;" in md
    assert "BDS (Santos & Duarte 2016" in md and "≈ 1.18" in md


def test_metrics_command_prints_strict_json(tmp_path):
    _synthetic(tmp_path)
    p = subprocess.run([sys.executable, "-m", "stance_eval.cli", "metrics", str(tmp_path / "run"), "--whole"],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    m = json.loads(p.stdout)
    assert m["sway"]["window"]["complete"] and m["n_samples"] == 601
    assert m["sway"]["phase_portrait"]["kind"] == "limit_cycle"


def test_cli_short_recording_clear_error(tmp_path, capsys):
    _synthetic(tmp_path)
    assert cli.main(["metrics", str(tmp_path / "run")]) == 2          # default 30–60 s window, 12-s bag
    assert "window" in capsys.readouterr().err
    assert cli.main(["metrics", str(tmp_path / "nowhere")]) == 2
