"""The few sway numbers a design cost needs, taken from an episode's CoM/CoP trace where it ran.

``run_episodes(trace=True)`` gives ``extra['trace']`` (B, T + 1, 2): CoM x and CoP x (m, world
frame, x anterior) at t = k·control_period, k = 0 … T. Per row, over a window (t1, t2) s:

* ``cop_p2p_mm``: CoP AP peak-to-peak (max − min, mm) of the raw 1-kHz samples in the window;
* the six human-table measures of :func:`stance_sim.schema.sway.ap_measures` (rms_mm, range_mm,
  mvelo_mm_s, mfreq_hz, f95_hz, low_frac) over the window; nan when it is shorter than
  :data:`stance_sim.schema.sway.MIN_WINDOW_S`;
* ``range_ratio``: CoP/CoM AP range ratio (:func:`stance_sim.schema.sway.com_cop_range_ratio`), same window.

A row that fell before the window's end (t_fail < t2) gets nan everywhere.
"""
from __future__ import annotations

import numpy as np

#: column names of the block, in order (kernels.py result columns [81:89])
COLUMNS: tuple[str, ...] = ("cop_p2p_mm", "rms_mm", "range_mm", "mvelo_mm_s", "mfreq_hz", "f95_hz", "low_frac",
                            "range_ratio")
N_COLUMNS = len(COLUMNS)


def trace_measures(trace: np.ndarray, t_fail: np.ndarray, period: float,
                   window: tuple[float, float]) -> np.ndarray:
    """(B, 8) block of :data:`COLUMNS` from a (B, T + 1, 2) trace sampled every ``period`` s."""
    from stance_sim.schema.sway import MEASURES, MIN_WINDOW_S, ap_measures, com_cop_range_ratio
    trace = np.asarray(trace, dtype=float)
    t1, t2 = float(window[0]), float(window[1])
    if not 0.0 <= t1 < t2:
        raise ValueError(f"sway window ({t1}, {t2}) s must satisfy 0 <= t1 < t2")
    t = np.arange(trace.shape[1]) * float(period)
    inside = (t >= t1 - 1e-9) & (t <= t2 + 1e-9)
    out = np.full((trace.shape[0], N_COLUMNS), np.nan)
    for b in range(trace.shape[0]):
        if t_fail[b] < t2 or not inside.any():
            continue
        com, cop = trace[b, :, 0], trace[b, :, 1]
        if not np.all(np.isfinite(cop[inside])):
            continue
        out[b, 0] = 1e3 * float(np.ptp(cop[inside]))
        if t2 - t1 >= MIN_WINDOW_S:
            m = ap_measures(t, cop, (t1, t2))
            out[b, 1:7] = [m[k] for k in MEASURES]
            try:
                out[b, 7] = com_cop_range_ratio(t, com, cop, (t1, t2))
            except ValueError:  # a CoM that never moved: no ratio
                pass
    return out
