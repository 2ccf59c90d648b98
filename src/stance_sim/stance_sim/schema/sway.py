"""Anterior-posterior CoP sway measures defined exactly as the human reference data (no rclpy).

The human table (``stance_sim/schema/data/human_sway_bds.yaml``: Santos & Duarte 2016 BDS, 42 trials
of young adults, eyes open, firm surface) was computed from COPx at 100 Hz, low-passed at 10 Hz,
over 60-s trials. A simulated CoP AP series (m, + anterior, world frame x) goes through the same
steps here:

1. checked: 1-D, finite, strictly increasing and uniformly sampled (any rate ≥ 20 Hz whose ratio
   to 100 Hz is p/q with q ≤ 100, e.g. 1 kHz from the 1-ms control tick);
2. resampled to 100 Hz with an anti-aliasing polyphase FIR (``scipy.signal.resample_poly``,
   Kaiser window; the series is extended by odd reflection at both ends first, so the ends
   carry no padding transient);
3. low-passed at 10 Hz by a 4th-order Butterworth run forward and backward
   (``scipy.signal.sosfiltfilt``: zero phase, −6 dB at 10 Hz);
4. cut to ``window`` (s, default: the whole series) and the window's mean removed;
5. the measures of the file's header (x in m at 100 Hz):

   - ``rms_mm = 1000·std(x)``, ``range_mm = 1000·(max x − min x)``,
   - ``mvelo_mm_s = 1000·mean(|diff x|)·100`` (mean AP speed),
   - periodogram ``P(f) = |rfft(x·hann(N))|²`` (symmetric Hann), band B = 0.05 ≤ f ≤ 5 Hz,
   - ``mfreq_hz = Σ_B f P / Σ_B P``, ``f95_hz`` = the lowest f in B with Σ_{B, ≤ f} P ≥ 0.95 Σ_B P,
   - ``low_frac = Σ_{B, f ≤ 0.5 Hz} P / Σ_B P``.

   The spectral measures are nan when the window holds no power in B or its std is below
   :data:`STILL_M` (a constant CoP, up to rounding).

A window shorter than :data:`MIN_WINDOW_S` is refused (the periodogram's resolution is 1/T).
The human comparison (:func:`inside_human_range`, :func:`human_distance`) uses the table's
10th–90th percentiles.
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from fractions import Fraction
from importlib import resources
import pathlib

import numpy as np
import yaml
from scipy import signal

FS_HZ = 100.0
"""Rate of the human data and of the measures (Hz)."""
LOWPASS_HZ = 10.0
"""Low-pass cut-off (Hz): the BDS files are filtered at 10 Hz."""
LOWPASS_ORDER = 4
"""Order of the Butterworth low-pass (applied forward and backward)."""
BAND_HZ: tuple[float, float] = (0.05, 5.0)
"""Frequency band B of the spectral measures (Hz, both ends included)."""
LOW_HZ = 0.5
"""Upper edge (Hz, included) of the low-frequency share ``low_frac``."""
F95_SHARE = 0.95
"""Share of the band power below ``f95_hz``."""
MIN_WINDOW_S = 10.0
"""Shortest window (s) the measures are computed on."""
MIN_RATE_HZ = 20.0
"""Lowest input rate (Hz): the 10-Hz band must be sampled."""
UNIFORM_RTOL = 0.01
"""Largest deviation of a sampling interval from the median, relative to it."""
STILL_M = 1e-12
"""A window whose CoP AP std is below this (m: rounding of a constant) has no spectrum."""
MEASURES: tuple[str, ...] = ("rms_mm", "range_mm", "mvelo_mm_s", "mfreq_hz", "f95_hz", "low_frac")
"""The six measures, in the human table's order."""
HUMAN_SWAY_FILE = "human_sway_bds.yaml"
"""The shipped human table, in ``stance_sim/schema/data``."""

_SOS = signal.butter(LOWPASS_ORDER, LOWPASS_HZ, btype="lowpass", fs=FS_HZ, output="sos")
_EDGE_S = 1.0     # odd-reflection extension (s) at each end before resampling


# --------------------------------------------------------------------------------------------
# the processing chain
# --------------------------------------------------------------------------------------------
def _check_series(t: np.ndarray, x: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray, float]:
    """(t, x, rate Hz) of a checked uniform series; ValueError naming ``t`` or ``name``."""
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.ndim != 1 or x.ndim != 1:
        raise ValueError(f"t, {name}: expected 1-D arrays, got shapes {t.shape} and {x.shape}")
    if t.size != x.size:
        raise ValueError(f"{name}: {x.size} samples but t has {t.size}")
    if t.size < 3:
        raise ValueError(f"t: need at least 3 samples, got {t.size}")
    if not np.all(np.isfinite(t)):
        raise ValueError("t: contains NaN or infinite values")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        raise ValueError(f"{name}: {bad.size} NaN or infinite samples (first at t = {t[bad[0]]:g} s)")
    d = np.diff(t)
    if np.any(d <= 0):
        raise ValueError("t: must be strictly increasing")
    dt = float(np.median(d))
    if np.max(np.abs(d - dt)) > UNIFORM_RTOL * dt:
        raise ValueError(f"t: not uniformly sampled (median dt {dt:g} s, intervals {d.min():g}–{d.max():g} s); "
                         "interpolate onto a uniform grid first")
    rate = 1.0 / dt
    if rate < MIN_RATE_HZ:
        raise ValueError(f"t: sampled at {rate:g} Hz, need at least {MIN_RATE_HZ:g} Hz")
    return t, x, rate


def _to_100hz(x: np.ndarray, rate: float) -> np.ndarray:
    """x (uniform at ``rate`` Hz, first sample at t0) → samples at t0 + k/100 s, k = 0, 1, …"""
    ratio = Fraction(FS_HZ / rate).limit_denominator(100)
    if abs(float(ratio) * rate - FS_HZ) > 1e-6 * FS_HZ:
        raise ValueError(f"t: sampling rate {rate:g} Hz is not p/q × 100 Hz with q ≤ 100; "
                         "interpolate onto a uniform grid at a rate such as 1000 Hz first")
    up, down = ratio.numerator, ratio.denominator
    if up == down:
        return x.copy()
    n = x.size
    npad = min(down * math.ceil(_EDGE_S * rate / down), down * ((n - 1) // down))
    ext = np.concatenate([2 * x[0] - x[npad:0:-1], x, 2 * x[-1] - x[-2:-npad - 2:-1]])
    y = signal.resample_poly(ext, up, down)
    first = npad * up // down
    count = int(math.floor((n - 1) * up / down + 1e-9)) + 1
    return y[first:first + count]


def _window_mask(t100: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    if window is None:
        mask = np.ones(t100.size, dtype=bool)
    else:
        try:
            w0, w1 = (float(v) for v in window)
        except (TypeError, ValueError):
            raise ValueError(f"window: expected (t0, t1) in s, got {window!r}") from None
        if not (math.isfinite(w0) and math.isfinite(w1) and w1 > w0):
            raise ValueError(f"window: expected finite t0 < t1, got {window!r}")
        tol = 1.5 / FS_HZ       # the 100-Hz grid may end up to one sample before the data
        if w0 < t100[0] - tol or w1 > t100[-1] + tol:
            raise ValueError(f"window: {w0:g}–{w1:g} s is not inside the data ({t100[0]:g}–{t100[-1]:g} s)")
        mask = (t100 >= w0 - 1e-9) & (t100 <= w1 + 1e-9)
    span = (int(mask.sum()) - 1) / FS_HZ
    if span < MIN_WINDOW_S - 1e-9:
        raise ValueError(f"window: {span:g} s of data, the sway measures need at least {MIN_WINDOW_S:g} s")
    return mask


def processed_ap(t: np.ndarray, x: np.ndarray, window: tuple[float, float] | None = None,
                 name: str = "cop_x") -> tuple[np.ndarray, np.ndarray]:
    """(t100 s, x m) of steps 1–4: the 100-Hz, 10-Hz low-passed, windowed, mean-free series."""
    t, x, rate = _check_series(t, x, name)
    x100 = _to_100hz(x, rate)
    t100 = t[0] + np.arange(x100.size) / FS_HZ
    if x100.size <= 3 * (2 * len(_SOS) + 1):
        raise ValueError(f"t: {x100.size} samples at 100 Hz are too few to filter")
    xf = signal.sosfiltfilt(_SOS, x100)
    mask = _window_mask(t100, window)
    xw = xf[mask]
    return t100[mask], xw - xw.mean()


def _spectral(x: np.ndarray) -> dict[str, float]:
    """mfreq_hz, f95_hz, low_frac of a mean-free 100-Hz series (nan without power in B)."""
    p = np.abs(np.fft.rfft(x * signal.windows.hann(x.size, sym=True))) ** 2
    f = np.fft.rfftfreq(x.size, d=1.0 / FS_HZ)
    band = (f >= BAND_HZ[0] - 1e-12) & (f <= BAND_HZ[1] + 1e-12)
    fb, pb = f[band], p[band]
    total = float(pb.sum())
    if not (total > 0.0 and np.std(x) > STILL_M):
        return {"mfreq_hz": math.nan, "f95_hz": math.nan, "low_frac": math.nan}
    cum = np.cumsum(pb)
    i95 = min(int(np.searchsorted(cum, F95_SHARE * cum[-1], side="left")), fb.size - 1)
    return {"mfreq_hz": float(np.sum(fb * pb) / total), "f95_hz": float(fb[i95]),
            "low_frac": float(pb[fb <= LOW_HZ + 1e-12].sum() / total)}


def ap_measures(t: np.ndarray, cop_x: np.ndarray, window: tuple[float, float] | None = None) -> dict[str, float]:
    """The six human-table measures (see the module docstring) of CoP AP ``cop_x`` (m, + anterior)
    sampled at times ``t`` (s, uniform), over ``window`` (s, default: the whole series).

    Units: rms_mm, range_mm in mm; mvelo_mm_s in mm/s; mfreq_hz, f95_hz in Hz; low_frac 0–1.
    """
    _, x = processed_ap(t, cop_x, window)
    out = {"rms_mm": 1e3 * float(np.std(x)), "range_mm": 1e3 * float(np.ptp(x)),
           "mvelo_mm_s": 1e3 * float(np.mean(np.abs(np.diff(x)))) * FS_HZ}
    out.update(_spectral(x))
    return {k: out[k] for k in MEASURES}


def com_cop_range_ratio(t: np.ndarray, com_x: np.ndarray, cop_x: np.ndarray,
                        window: tuple[float, float] | None = None) -> float:
    """CoP AP range / CoM AP range (both m, + anterior, processed as in :func:`ap_measures`)."""
    _, cop = processed_ap(t, cop_x, window, name="cop_x")
    _, com = processed_ap(t, com_x, window, name="com_x")
    com_range = float(np.ptp(com))
    if not com_range > 0.0:
        raise ValueError("com_x: the CoM AP range over the window is 0; the ratio is undefined")
    return float(np.ptp(cop)) / com_range


# --------------------------------------------------------------------------------------------
# the human table
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MeasureStats:
    """Across-trial statistics of one measure (the measure's units)."""

    mean: float
    sd: float
    p10: float
    p50: float
    p90: float


@dataclass(frozen=True)
class HumanSway:
    """The human sway table: per measure its statistics, the data's source and where it was read."""

    source: str
    n_trials: int
    measures: Mapping[str, MeasureStats]
    path: str
    related: tuple[str, ...] = ()


def _stats(doc: Mapping, where: str, name: str) -> MeasureStats:
    spec = doc.get(name)
    if not isinstance(spec, Mapping):
        raise ValueError(f"{where}: measures.{name}: missing (expected {{mean, sd, p10, p50, p90}})")
    vals = {}
    for key in ("mean", "sd", "p10", "p50", "p90"):
        v = spec.get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{where}: measures.{name}.{key}: expected a finite number, got {v!r}")
        vals[key] = float(v)
    if not 0.0 < vals["p10"] <= vals["p50"] <= vals["p90"]:
        raise ValueError(f"{where}: measures.{name}: expected 0 < p10 <= p50 <= p90, got "
                         f"{vals['p10']}, {vals['p50']}, {vals['p90']}")
    return MeasureStats(**vals)


def load_human_sway(path: str | pathlib.Path | None = None) -> HumanSway:
    """The human sway table: the shipped ``stance_sim/schema/data/human_sway_bds.yaml``, or ``path``.

    ValueError naming the file and field for an unreadable or malformed table.
    """
    if path is None:
        res = resources.files("stance_sim.schema").joinpath("data", HUMAN_SWAY_FILE)
        where = str(res)
    else:
        res = pathlib.Path(path)
        where = str(res)
    try:
        doc = yaml.safe_load(res.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(f"{where}: cannot read the human sway table ({exc})") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"{where}: invalid YAML ({exc})") from None
    if not isinstance(doc, Mapping) or not isinstance(doc.get("measures"), Mapping):
        raise ValueError(f"{where}: expected a mapping with 'measures: {{name: {{mean, sd, p10, p50, p90}}}}'")
    if not isinstance(doc.get("source"), str) or not doc["source"].strip():
        raise ValueError(f"{where}: source: expected the data's source as a string")
    n = doc.get("n_trials")
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"{where}: n_trials: expected a positive integer, got {n!r}")
    measures = {m: _stats(doc["measures"], where, m) for m in MEASURES}
    related = tuple(str(r) for r in doc.get("related") or ())
    return HumanSway(source=doc["source"], n_trials=n, measures=measures, path=where, related=related)


def _value(measures: Mapping[str, float], name: str) -> float:
    if name not in measures:
        raise ValueError(f"measures: {name} missing (expected {', '.join(MEASURES)})")
    return float(measures[name])


def inside_human_range(measures: Mapping[str, float], human: HumanSway) -> dict[str, bool]:
    """Per measure of the human table: p10 ≤ value ≤ p90 (False for nan)."""
    out = {}
    for name, s in human.measures.items():
        v = _value(measures, name)
        out[name] = bool(s.p10 <= v <= s.p90)
    return out


def human_distance(measures: Mapping[str, float], human: HumanSway) -> float:
    """Dimensionless distance of ``measures`` from the human 10th–90th percentile box.

    ``D = Σ_m d_m²`` with ``d_m = max(0, ln p10 − ln v, ln v − ln p90) / (ln p90 − ln p10)``:
    0 when every measure is inside [p10, p90]; d_m = 1 is one interval width (in log space)
    outside. The squared hinge is continuous with a continuous slope, so it can be a design
    cost term. A value ≤ 1e-3·p10 (e.g. 0 for a CoP that never moves) counts as 1e-3·p10, which
    keeps D finite; a nan measure (no spectral power) gives D = inf.
    """
    total = 0.0
    for name, s in human.measures.items():
        v = _value(measures, name)
        if math.isnan(v):
            return math.inf
        lv = math.log(max(v, 1e-3 * s.p10))
        lo, hi = math.log(s.p10), math.log(s.p90)
        width = hi - lo
        if not width > 0.0:
            raise ValueError(f"human: measures.{name}: p10 = p90 = {s.p10}; the interval has no width")
        d = max(0.0, lo - lv, lv - hi) / width
        total += d * d
    return total
