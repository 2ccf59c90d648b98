"""stance_sim.schema.sway: the human AP CoP sway measures on signals whose values are known analytically."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml
from scipy import signal

from stance_sim.schema import sway

A, F0, T = 0.004, 0.3, 60.0   # sinusoid: amplitude (m), frequency (Hz), duration (s, 18 whole cycles)


def _grid(rate: float, duration: float = T, t0: float = 0.0) -> np.ndarray:
    return t0 + np.arange(int(round(duration * rate)) + 1) / rate


@pytest.mark.parametrize("rate", [1000.0, 100.0, 250.0])
def test_sinusoid_gives_the_analytic_measures(rate):
    t = _grid(rate, t0=3.0)
    m = sway.ap_measures(t, 0.02 + A * np.sin(2 * np.pi * F0 * t))   # offset removed with the mean
    assert list(m) == list(sway.MEASURES)
    assert m["rms_mm"] == pytest.approx(1e3 * A / math.sqrt(2), rel=1e-3)
    assert m["range_mm"] == pytest.approx(2e3 * A, rel=1e-3)
    assert m["mvelo_mm_s"] == pytest.approx(2 * 2e3 * A * F0, rel=1e-3)     # 2·p2p·f
    df = 1.0 / T                                                           # periodogram bin
    assert m["mfreq_hz"] == pytest.approx(F0, abs=1e-3 * df)               # Hann lobe symmetric about F0
    assert F0 <= m["f95_hz"] <= F0 + df + 1e-9                             # 95 % reached one bin above F0
    assert m["low_frac"] == pytest.approx(1.0, abs=1e-6)


def test_window_cut_and_mean_removal():
    t = _grid(1000.0, 80.0)
    x = np.where(t < 10.0, 0.05, 0.0) + A * np.sin(2 * np.pi * F0 * t)   # a step outside the window
    inside = sway.ap_measures(t, x, window=(10.0 + 1 / F0, 70.0 + 1 / F0))
    assert inside["range_mm"] == pytest.approx(2e3 * A, rel=1e-3)
    assert sway.ap_measures(t, x)["range_mm"] > 40.0


def test_low_frac_orders_white_and_low_passed_noise():
    rng = np.random.default_rng(3)
    t = _grid(100.0)
    white = 1e-3 * rng.standard_normal(t.size)
    slow = signal.sosfiltfilt(signal.butter(2, 0.3, fs=100.0, output="sos"), 1e-3 * rng.standard_normal(t.size))
    mw, ms = sway.ap_measures(t, white), sway.ap_measures(t, slow)
    # white: the share of the 0.05–5 Hz band below 0.5 Hz is its share of the width, 0.45/4.95
    assert mw["low_frac"] == pytest.approx(0.45 / 4.95, abs=0.03)
    assert ms["low_frac"] > 0.9 > mw["low_frac"]
    assert ms["mfreq_hz"] < mw["mfreq_hz"] and ms["f95_hz"] < mw["f95_hz"]


def _smooth(t: np.ndarray) -> np.ndarray:
    return (3e-3 * np.sin(2 * np.pi * 0.2 * t + 0.3) + 1e-3 * np.sin(2 * np.pi * 1.1 * t)
            + 5e-4 * np.cos(2 * np.pi * 3.0 * t))


def test_1khz_series_resampled_equals_direct_100hz_sampling():
    t1, t100 = _grid(1000.0, t0=1.0), _grid(100.0, t0=1.0)
    ta, xa = sway.processed_ap(t1, _smooth(t1))
    tb, xb = sway.processed_ap(t100, _smooth(t100))
    np.testing.assert_allclose(ta, tb, rtol=0, atol=1e-9)
    np.testing.assert_allclose(xa, xb, rtol=0, atol=1e-6)      # 1 µm, ends included (signal: mm)
    ma, mb = sway.ap_measures(t1, _smooth(t1)), sway.ap_measures(t100, _smooth(t100))
    for k in sway.MEASURES:
        assert ma[k] == pytest.approx(mb[k], rel=1e-3), k


def test_com_cop_range_ratio():
    t = _grid(1000.0)
    com = A * np.sin(2 * np.pi * F0 * t)
    assert sway.com_cop_range_ratio(t, com, 1.2 * com + 0.01) == pytest.approx(1.2, rel=1e-6)
    with pytest.raises(ValueError, match="com_x"):
        sway.com_cop_range_ratio(t, np.zeros_like(t), com)


def test_bad_input_errors():
    t = _grid(100.0)
    x = A * np.sin(2 * np.pi * F0 * t)
    with pytest.raises(ValueError, match="cop_x: 1 NaN"):
        sway.ap_measures(t, np.where(t == 5.0, np.nan, x))
    with pytest.raises(ValueError, match="not uniformly sampled"):
        sway.ap_measures(np.delete(t, 300), np.delete(x, 300))
    with pytest.raises(ValueError, match="strictly increasing"):
        sway.ap_measures(t[::-1], x)
    with pytest.raises(ValueError, match="cop_x: 100 samples but t has"):
        sway.ap_measures(t, x[:100])
    with pytest.raises(ValueError, match="need at least 10 s"):
        sway.ap_measures(t[:501], x[:501])
    with pytest.raises(ValueError, match="window: 50–70 s is not inside"):
        sway.ap_measures(t, x, window=(50.0, 70.0))
    with pytest.raises(ValueError, match="window"):
        sway.ap_measures(t, x, window=(20.0, 10.0))
    with pytest.raises(ValueError, match="at least 20 Hz"):
        sway.ap_measures(_grid(10.0), np.zeros(_grid(10.0).size))
    t3 = np.arange(3001) / 30.0 * 1.0007   # 29.98 Hz: no p/q ratio to 100 Hz with q <= 100
    with pytest.raises(ValueError, match="p/q"):
        sway.ap_measures(t3, np.sin(t3))


def test_constant_cop_has_no_spectrum():
    t = _grid(100.0)
    m = sway.ap_measures(t, np.full(t.size, 0.03))
    assert m["rms_mm"] < 1e-9 and m["range_mm"] < 1e-9        # 0 up to the filter's rounding
    assert math.isnan(m["mfreq_hz"]) and math.isnan(m["f95_hz"]) and math.isnan(m["low_frac"])


def test_human_distance_zero_inside_and_growing_outside():
    human = sway.load_human_sway()
    median = {k: s.p50 for k, s in human.measures.items()}
    assert sway.human_distance(median, human) == 0.0
    assert all(sway.inside_human_range(median, human).values())
    edge = {k: s.p90 for k, s in human.measures.items()}
    assert sway.human_distance(edge, human) == 0.0
    s = human.measures["rms_mm"]
    width = math.log(s.p90 / s.p10)
    prev = 0.0
    for factor in (1.01, 1.5, 3.0, 10.0):
        d = sway.human_distance({**median, "rms_mm": s.p90 * factor}, human)
        assert d == pytest.approx((math.log(factor) / width) ** 2, rel=1e-12) and d > prev
        prev = d
    below = sway.human_distance({**median, "rms_mm": s.p10 / 2}, human)
    assert below == pytest.approx((math.log(2) / width) ** 2, rel=1e-12)
    inside = sway.inside_human_range({**median, "rms_mm": s.p10 / 2}, human)
    assert not inside["rms_mm"] and sum(inside.values()) == 5
    still = sway.human_distance({**median, "rms_mm": 0.0}, human)     # floored at 1e-3·p10: finite
    assert math.isfinite(still) and still == pytest.approx((math.log(1e3) / width) ** 2, rel=1e-12)
    assert sway.human_distance({**median, "mfreq_hz": math.nan}, human) == math.inf
    with pytest.raises(ValueError, match="f95_hz missing"):
        sway.human_distance({k: v for k, v in median.items() if k != "f95_hz"}, human)


def test_packaged_table_equals_the_shared_reference(shared_dir):
    ref = shared_dir / "reference" / "human_sway_bds.yaml"
    if not ref.exists():
        pytest.skip(f"{ref} not found (set STANCE_SHARED to the shared/ folder)")
    human = sway.load_human_sway()
    doc = yaml.safe_load(ref.read_text(encoding="utf-8"))
    assert human.source == doc["source"] and human.n_trials == doc["n_trials"] == 42
    assert set(doc["measures"]) == set(sway.MEASURES)
    for name, stats in doc["measures"].items():
        assert vars(human.measures[name]) == {k: float(v) for k, v in stats.items()}, name
    assert sway.load_human_sway(ref) == sway.HumanSway(human.source, 42, human.measures, str(ref), human.related)
    packaged = open(human.path, encoding="utf-8").read()
    assert packaged == ref.read_text(encoding="utf-8")            # header with the definitions intact


def test_load_human_sway_bad_file_names_field(tmp_path):
    f = tmp_path / "h.yaml"
    f.write_text("source: x\nn_trials: 3\nmeasures:\n  rms_mm: {mean: 1, sd: 1, p10: 2, p50: 1, p90: 3}\n")
    with pytest.raises(ValueError, match=r"h\.yaml: measures\.rms_mm: expected 0 < p10"):
        sway.load_human_sway(f)
    f.write_text("source: x\nn_trials: 3\nmeasures: {}\n")
    with pytest.raises(ValueError, match=r"measures\.rms_mm: missing"):
        sway.load_human_sway(f)
    with pytest.raises(ValueError, match="cannot read"):
        sway.load_human_sway(tmp_path / "absent.yaml")
