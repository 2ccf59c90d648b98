"""stance_eval metrics on synthetic signals with known answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from stance_eval import emg, metrics

FS = 200.0


def _t(duration=60.0, fs=FS):
    return np.arange(int(duration * fs) + 1) / fs


def test_sine_sway_range_velocity_rms_and_spectral_peak():
    A, f = 0.004, 0.5                       # 4 mm amplitude, 0.5 Hz
    t = _t()
    x = 0.03 + A * np.sin(2 * np.pi * f * t)
    m, w = metrics.window_mask(t, (30.0, 60.0))
    tw, xw = t[m], x[m]
    assert w.complete and w.n_samples == 30 * int(FS) + 1
    assert metrics.displacement_range(xw) == pytest.approx(2 * A, rel=1e-4)
    assert metrics.mean_velocity(tw, xw) == pytest.approx(4 * A * f, rel=1e-3)   # mean |dx/dt|
    assert metrics.rms_distance(xw) == pytest.approx(A / math.sqrt(2), rel=1e-3)
    fr, p = metrics.welch_psd(xw, FS)
    s = metrics.spectral_summary(fr, p)
    df = fr[1] - fr[0]
    assert abs(s["peak_hz"] - f) <= df
    assert abs(s["mean_hz"] - f) < 0.05
    # Parseval: integrated PSD ≈ variance A²/2
    assert s["power"] == pytest.approx(A * A / 2, rel=0.05)


def test_two_tone_spectrum_peaks_at_stronger_tone():
    t = _t(40.0)
    x = 1.0 * np.sin(2 * np.pi * 1.5 * t) + 0.3 * np.sin(2 * np.pi * 0.25 * t)
    fr, p = metrics.welch_psd(x, FS, nperseg=int(20 * FS))
    s = metrics.spectral_summary(fr, p)
    assert abs(s["peak_hz"] - 1.5) <= fr[1]
    expected_mean = (1.0 * 1.5 + 0.09 * 0.25) / 1.09
    assert s["mean_hz"] == pytest.approx(expected_mean, abs=0.05)


def test_ellipse_area_known_covariance_and_sagittal_zero():
    rng = np.random.default_rng(0)
    sx, sy = 0.004, 0.002
    xy = rng.normal(size=(200_000, 2)) * [sx, sy]
    area = metrics.ellipse_area_95(xy)
    assert area == pytest.approx(np.pi * 5.991464547 * sx * sy, rel=0.01)
    xy[:, 1] = 0.0   # sagittal model: ML ≡ 0
    assert metrics.ellipse_area_95(xy) == 0.0


def test_joint_correlations_identical_opposite_and_both_sides():
    t = _t(10.0)
    s = np.sin(2 * np.pi * 0.3 * t)
    names = ["lumbar_extension", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
             "hip_flexion_l", "knee_angle_l", "ankle_angle_l"]
    q = np.zeros((t.size, 7))
    q[:, 1] = 0.1 * s          # hip
    q[:, 2] = 0.3 * s + 0.2    # knee: same shape, scaled and offset → r = +1
    q[:, 3] = -0.05 * s        # ankle: opposite → r = −1 with hip and knee
    q[:, 4:7] = q[:, 1:4]
    q[:, 6] = np.cos(2 * np.pi * 0.3 * t)  # left ankle in quadrature with hip → r ≈ 0
    r = metrics.joint_correlations(q, names, side="r")
    assert r["hip-knee"] == pytest.approx(1.0, abs=1e-12)
    assert r["hip-ankle"] == pytest.approx(-1.0, abs=1e-12)
    assert r["knee-ankle"] == pytest.approx(-1.0, abs=1e-12)
    both = metrics.joint_correlations(q, names, side="both")
    assert both["hip-knee_l"] == pytest.approx(1.0, abs=1e-12)
    assert abs(both["hip-ankle_l"]) < 0.02
    # the paper's q = −q_OpenSim gives the same coefficients
    assert metrics.joint_correlations(-q, names) == pytest.approx(r)
    with pytest.raises(ValueError, match="joint_names"):
        metrics.joint_correlations(q[:, :3], names[:3])


def test_correlation_of_constant_signal_is_nan():
    assert math.isnan(metrics.correlation(np.ones(10), np.arange(10.0)))


def test_phase_portrait_classes():
    t = _t(30.0, 100.0)
    w = 2 * np.pi * 0.4
    base = 0.001 * np.sin(w * t)
    assert metrics.classify_phase_portrait(t, base).kind == "limit_cycle"
    assert metrics.classify_phase_portrait(t, base * np.exp(-0.1 * t)).kind == "decaying"
    grow = metrics.classify_phase_portrait(t, base * np.exp(0.05 * t))
    assert grow.kind == "growing" and grow.growth_rate == pytest.approx(0.05, rel=0.15)
    assert metrics.classify_phase_portrait(t, 1e-8 * np.sin(w * t) + 0.02).kind == "fixed_point"


def test_sway_metrics_summary_and_window_errors():
    t = _t(60.0, 100.0)
    com = np.zeros((t.size, 3))
    cop = np.zeros((t.size, 3))
    com[:, 0] = 0.002 * np.sin(2 * np.pi * 0.2 * t)
    com[:, 2] = 0.95 + 0.0005 * np.sin(2 * np.pi * 0.4 * t)
    cop[:, 0] = 0.005 * np.sin(2 * np.pi * 0.2 * t)
    out = metrics.sway_metrics(t, com, cop)
    assert out["com_ap_range_m"] == pytest.approx(0.004, rel=1e-3)
    assert out["cop_ap_range_m"] == pytest.approx(0.010, rel=1e-3)
    assert out["com_height"]["mean"] == pytest.approx(0.95, abs=1e-5)
    assert out["com_height"]["range"] == pytest.approx(0.001, rel=1e-3)
    assert out["cop_ellipse95_area_m2"] == 0.0
    assert out["phase_portrait"]["kind"] == "limit_cycle"
    assert out["window"]["complete"]
    short = metrics.sway_metrics(t[:4001], com[:4001], cop[:4001])   # 0–40 s: clipped window
    assert not short["window"]["complete"] and short["window"]["used"][1] == pytest.approx(40.0)
    with pytest.raises(ValueError, match="window"):
        metrics.sway_metrics(t[:2001], com[:2001], cop[:2001])      # 0–20 s: no 30–60 s data
    with pytest.raises(ValueError, match="cop"):
        metrics.sway_metrics(t, com, cop[:, :2])


def test_emg_deviation_sign_convention():
    assert float(emg.deviation(0.10, 0.02, 0.075)) == pytest.approx(0.025)
    assert float(emg.deviation(0.01, 0.03, 0.2)) == pytest.approx(-0.02)
    assert float(emg.deviation(0.05, 0.03, 0.2)) == 0.0
    assert float(emg.deviation(0.5, None, 0.05)) == pytest.approx(0.45)
    assert math.isnan(float(emg.deviation(0.5, None, None)))


def _muscles():
    base = ["glut_med1", "bifemlh", "bifemsh", "med_gas", "lat_gas", "soleus", "tib_ant",
            "ercspn", "intobl", "extobl"]
    return [f"{b}_{s}" for s in ("r", "l") for b in base]


def test_compare_activations_mapping_and_status(tmp_path):
    names = _muscles()
    a = np.full((50, len(names)), 0.02)
    a[:, names.index("extobl_r")] = 0.30      # RA2 above its range
    a[:, names.index("soleus_r")] = 0.01      # soleus below its range
    f = tmp_path / "ranges.yaml"
    f.write_text("muscles:\n  rectus_abdominis_2: {range: [0.0, 0.275], source_id: test}\n"
                 "  soleus: [0.03, 0.2]\n  biceps_femoris: [0.0, 0.1]\n")
    res = emg.compare_activations(a, names, emg.load_ranges(f))
    assert res["rectus_abdominis_2"]["model_muscle"] == "extobl_r"
    assert res["rectus_abdominis_2"]["deviation"] == pytest.approx(0.025)
    assert res["rectus_abdominis_2"]["status"] == "above"
    assert res["soleus"]["deviation"] == pytest.approx(-0.02) and res["soleus"]["status"] == "below"
    assert res["biceps_femoris"]["status"] == "inside" and res["biceps_femoris"]["deviation"] == 0.0
    assert res["rectus_abdominis_1"]["model_muscle"] == "intobl_r"
    assert res["rectus_abdominis_1"]["status"] == "not_comparable"
    left = emg.compare_activations(a, names, emg.load_ranges(f), side="l")
    assert left["rectus_abdominis_2"]["model_muscle"] == "extobl_l" and left["rectus_abdominis_2"]["status"] == "inside"


def test_emg_ranges_bad_input_names_field(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("muscles:\n  soleus: {range: [0.3, 0.1]}\n")
    with pytest.raises(ValueError, match=r"muscles\.soleus\.range"):
        emg.load_ranges(f)
    f.write_text("muscles:\n  rectus_femoris: [0.0, 0.1]\n")
    with pytest.raises(ValueError, match=r"muscles\.rectus_femoris"):
        emg.load_ranges(f)


def test_shipped_emg_ranges_are_sourced():
    ranges = emg.load_ranges()
    assert set(ranges) == set(emg.MEASURED_MUSCLES)
    from stance_eval.reference import human_reference
    ref = human_reference()
    for r in ranges.values():
        assert r.source_id in ref, r
        if r.comparable:   # every shipped number has a quoted source
            assert ref[r.source_id]["quote"]
    assert ranges["soleus"].high == pytest.approx(0.05) and ranges["soleus"].low is None


def test_human_sway_uses_10_70_s_when_covered_else_the_analysis_window():
    from stance_eval import human_sway
    t = _t(80.0, 1000.0)
    com = 0.003 * np.sin(2 * np.pi * 0.25 * t)
    cop = 1.25 * com + 0.002 * np.where(t < 10.0, 1.0, 0.0)          # a step before 10 s only
    hs = human_sway.human_sway_metrics(t, com, cop, (30.0, 60.0))
    assert hs["computed"] and hs["window_s"] == [10.0, 70.0] and "60 s" in hs["window_rule"]
    assert hs["measures"]["range_mm"] == pytest.approx(2 * 3.75, rel=1e-3)
    assert hs["cop_com_range_ratio"] == pytest.approx(1.25, rel=1e-3)
    assert hs["cop_com_range_ratio_human"]["value"] == pytest.approx(20.48 / 17.36)
    short = human_sway.human_sway_metrics(t[:40001], com[:40001], cop[:40001], (30.0, 40.0))
    assert short["window_s"] == [30.0, 40.0] and short["computed"]
    holes = np.delete(np.arange(t.size), np.arange(20000, 20050))      # 50 lost ticks at 20 s
    gappy = human_sway.human_sway_metrics(t[holes], com[holes], cop[holes], (30.0, 60.0))
    assert gappy["interpolated_holes"] and gappy["measures"]["range_mm"] == pytest.approx(7.5, rel=1e-3)
    tiny = human_sway.human_sway_metrics(t[:5001], com[:5001], cop[:5001], (0.0, 5.0))
    assert tiny["computed"] is False and "at least 10 s" in tiny["reason"]
