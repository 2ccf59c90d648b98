"""Human sway measures on a survival map: per standing episode, per cell, against the human table.

Every grid episode that stands the whole duration gets the six AP CoP measures of the human
table (``stance_sim.schema.sway.ap_measures``: rms_mm, range_mm, mvelo_mm_s, mfreq_hz, f95_hz,
low_frac) and the CoP/CoM AP range ratio (``com_cop_range_ratio``), from the episode's CoM x and
CoP x after every control tick (m, x anterior, world frame; ``run_episodes(..., trace=True)``).
The window is the human table's 60-s window, 10–70 s, for a 70-s episode; otherwise the second
half of the episode (the result says which), and none below 20 s (the measures need 10 s).

Per cell the measures are averaged over the seeds that stood; a mean outside the human
p10–p90 is marked. The trend summary fits ``mean = a + b·strength + c·extra_delay`` (least
squares) over the surviving cells (every seed stood) of each noise level and reports the signs
of b and c: a measure with b < 0 rises as strength falls, one with c > 0 rises as delay grows.
"""
from __future__ import annotations

import math
import os
import pathlib
from typing import Any

import numpy as np

from stance_sim.schema import sway

#: The human table's protocol: 60 s of CoP from 10 s into a 70-s trial (s).
HUMAN_EPISODE_S = 70.0
HUMAN_WINDOW_S = (10.0, 70.0)
#: The CoP/CoM AP range ratio's key (dimensionless), recorded beside the six measures.
RATIO = "cop_com_range_ratio"
_LABELS = {"rms_mm": "CoP AP RMS (mm)", "range_mm": "CoP AP range (mm)", "mvelo_mm_s": "CoP AP mean speed (mm/s)",
           "mfreq_hz": "mean frequency (Hz)", "f95_hz": "95 % power frequency (Hz)",
           "low_frac": "power share < 0.5 Hz", RATIO: "CoP/CoM AP range"}
_DIGITS = {"rms_mm": 2, "range_mm": 1, "mvelo_mm_s": 2, "mfreq_hz": 3, "f95_hz": 3, "low_frac": 3, RATIO: 2}


def sway_window(duration: float) -> dict[str, Any] | None:
    """{'t0_s', 't1_s', 'human', 'rule'} of the window the measures use in a ``duration``-s
    episode: 10–70 s for 70 s (the human table's), else the second half; None below 20 s."""
    if math.isclose(duration, HUMAN_EPISODE_S, rel_tol=0.0, abs_tol=1e-9):
        t0, t1 = HUMAN_WINDOW_S
        return {"t0_s": t0, "t1_s": t1, "human": True,
                "rule": "10–70 s, the human table's 60-s window of a 70-s trial"}
    t0 = round(duration / 2.0, 6)
    if duration - t0 < sway.MIN_WINDOW_S - 1e-9:
        return None
    return {"t0_s": t0, "t1_s": float(duration), "human": False,
            "rule": (f"{t0:g}–{duration:g} s, the second half of the {duration:g}-s episode (not the human "
                     f"table's 60-s window, which needs {HUMAN_EPISODE_S:g}-s episodes)")}


def _num(v: float) -> float | None:
    """A JSON-safe number: nan (e.g. no spectral power) → None."""
    return None if v is None or not math.isfinite(v) else float(v)


def episode_sway(trace: np.ndarray, period: float, window: dict[str, Any]) -> dict[str, float | None]:
    """The six measures and the CoP/CoM range ratio of one standing episode.

    ``trace`` (T + 1, 2): CoM x, CoP x (m) at t = k·``period`` s; ``window`` from :func:`sway_window`.
    A measure that is undefined (a still CoP: no spectrum; a still CoM: no ratio) is None."""
    trace = np.asarray(trace, dtype=float)
    t = np.arange(trace.shape[0]) * period
    win = (window["t0_s"], window["t1_s"])
    out: dict[str, float | None] = {k: _num(v) for k, v in sway.ap_measures(t, trace[:, 1], win).items()}
    try:
        out[RATIO] = _num(sway.com_cop_range_ratio(t, trace[:, 0], trace[:, 1], win))
    except ValueError:
        out[RATIO] = None
    return out


def cell_sway(records: list[dict]) -> dict[str, Any] | None:
    """{'n': seeds with measures, 'mean': {measure: mean over them or None}} of one cell's
    episode records (those with a 'sway' block); None when no episode of the cell has one."""
    blocks = [r["sway"] for r in records if r.get("sway")]
    if not blocks:
        return None
    mean = {}
    for k in (*sway.MEASURES, RATIO):
        vals = [b[k] for b in blocks if b.get(k) is not None]
        mean[k] = float(np.mean(vals)) if vals else None
    return {"n": len(blocks), "mean": mean}


def human_block(human: sway.HumanSway | None = None) -> dict[str, Any]:
    """The human table's source and p10/p50/p90 per measure (JSON-ready)."""
    h = human or sway.load_human_sway()
    return {"source": h.source, "n_trials": h.n_trials,
            "measures": {m: {"p10": s.p10, "p50": s.p50, "p90": s.p90} for m, s in h.measures.items()}}


def outside(value: float | None, name: str, human: dict[str, Any]) -> bool:
    """True when ``value`` of measure ``name`` lies outside the human p10–p90 (the ratio never is)."""
    if value is None or name not in human["measures"]:
        return False
    h = human["measures"][name]
    return not (h["p10"] <= value <= h["p90"])


def _fmt(value: float | None, name: str, human: dict[str, Any]) -> str:
    if value is None:
        return "—"
    text = f"{value:.{_DIGITS[name]}f}"
    return f"**{text}**" if outside(value, name, human) else text


def sway_table(result: dict) -> str:
    """Markdown: per cell its survival (k of n seeds) and each measure's mean over the seeds that
    stood, bold when outside the human p10–p90."""
    g, human, win = result["grid"], result["sway_human"], result["sway_window"]
    cols = (*sway.MEASURES, RATIO)
    several = len(g["noise_levels"]) > 1
    head = ["F0 ×", "extra delay"] + (["noise ×"] if several else []) + ["stands (seeds)"] + [_LABELS[c] for c in cols]
    band = ["human p10–p90", ""] + ([""] if several else []) + [""] + [
        f"{human['measures'][c]['p10']:g}–{human['measures'][c]['p90']:g}" if c in human["measures"] else "—"
        for c in cols]
    L = [f"Sway of the standing episodes over {win['rule']}; mean over the seeds that stood, **bold** = outside "
         f"the human p10–p90 ({human['source']}).", "",
         "| " + " | ".join(head) + " |", "|" + "---|" * len(head), "| " + " | ".join(band) + " |"]
    for c in result["cells"]:
        sw = c.get("sway")
        row = [f"{c['strength']:.2f}", f"+{1e3 * c['extra_delay_s']:.0f} ms"] + ([f"{c['noise']:g}"] if several else [])
        row.append(f"{c['stood']}/{c['episodes']}")
        row += [_fmt(None if sw is None else sw["mean"][k], k, human) for k in cols]
        L.append("| " + " | ".join(row) + " |")
    return "\n".join(L) + "\n"


def _fit(cells: list[dict], name: str) -> tuple[float | None, float | None]:
    """(b per unit F0 factor, c per s) of mean = a + b·strength + c·delay over ``cells``; an axis
    with one value among them (or not separable from the other) gives None."""
    pts = [(c["strength"], c["extra_delay_s"], c["sway"]["mean"][name]) for c in cells
           if c["sway"]["mean"][name] is not None]
    if len(pts) < 2:
        return None, None
    s, d, y = (np.array(v, dtype=float) for v in zip(*pts))
    axes = [a for a in (s, d) if np.unique(a).size > 1]
    X = np.column_stack([np.ones_like(y), *axes])
    if np.linalg.matrix_rank(X) < X.shape[1]:
        return None, None
    coef = np.linalg.lstsq(X, y, rcond=None)[0]
    # a slope whose change over its axis is rounding of the values (≤ 1e-9 of them) is 0: flat
    spans = [np.ptp(a) for a in axes]
    coef[1:] = [0.0 if abs(c * w) <= 1e-9 * np.max(np.abs(y)) else c for c, w in zip(coef[1:], spans)]
    it = iter(coef[1:])
    return (float(next(it)) if np.unique(s).size > 1 else None), (float(next(it)) if np.unique(d).size > 1 else None)


def sway_trends(result: dict) -> list[dict[str, Any]]:
    """Per noise level: the surviving cells with measures and, per measure, the slopes of its mean
    against strength (per unit F0 factor) and extra delay (per s), None where not determined."""
    out = []
    for n in result["grid"]["noise_levels"]:
        cells = [c for c in result["cells"] if c["noise"] == n and c["stood"] == c["episodes"] and c.get("sway")]
        slopes = {k: dict(zip(("per_strength", "per_delay_s"), _fit(cells, k))) for k in (*sway.MEASURES, RATIO)}
        out.append({"noise": n, "cells": len(cells), "slopes": slopes})
    return out


def _words(slopes: dict[str, dict], key: str, sign: int) -> str:
    names = [k for k, v in slopes.items() if v[key] is not None and np.sign(v[key]) == sign]
    return ", ".join(names) if names else "none"


def trends_summary(trends: list[dict[str, Any]]) -> str:
    """Markdown: which measures rise (and which fall) as strength falls and as delay grows."""
    L = ["Which measures rise as strength falls or delay grows (sign of the least-squares slope of each cell mean "
         "against strength and extra delay, over the cells where every seed stood):", ""]
    for tr in trends:
        sl = tr["slopes"]
        level = "off" if tr["noise"] == 0 else f"× {tr['noise']:g}"
        head = f"- noise {level}, {tr['cells']} surviving cells: "
        if not any(v["per_strength"] is not None or v["per_delay_s"] is not None for v in sl.values()):
            L.append(head + "not determined (fewer than two surviving cells along an axis).")
            continue
        parts = []
        if any(v["per_strength"] is not None for v in sl.values()):
            parts.append(f"as strength falls, rise: {_words(sl, 'per_strength', -1)}; fall: {_words(sl, 'per_strength', 1)}")
        else:
            parts.append("strength: one value among the surviving cells")
        if any(v["per_delay_s"] is not None for v in sl.values()):
            parts.append(f"as delay grows, rise: {_words(sl, 'per_delay_s', 1)}; fall: {_words(sl, 'per_delay_s', -1)}")
        else:
            parts.append("delay: one value among the surviving cells")
        L.append(head + ". ".join(parts) + ".")
    return "\n".join(L) + "\n"


def sway_figure(result: dict, path: str | os.PathLike) -> pathlib.Path | None:
    """PNG: the six measures' cell means against strength (one line per extra delay) and against
    extra delay (one line per strength), two rows per noise level, the human p10–p90 shaded and
    its source in the caption. None when no cell has measures."""
    if not any(c.get("sway") for c in result["cells"]):
        return None
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    g, human = result["grid"], result["sway_human"]
    levels, S, D = g["noise_levels"], g["strengths"], g["extra_delays"]
    fig, axes = plt.subplots(2 * len(levels), len(sway.MEASURES), figsize=(3.0 * len(sway.MEASURES), 5.4 * len(levels)),
                             squeeze=False)
    for li, n in enumerate(levels):
        cells = {(c["strength"], c["extra_delay_s"]): c for c in result["cells"] if c["noise"] == n}
        for j, m in enumerate(sway.MEASURES):
            for row, (xs, lines, xlab, lab) in enumerate(((S, D, "muscle strength (F0 ×)", lambda d: f"+{1e3 * d:.0f} ms"),
                                                          (D, S, "extra loop delay (ms)", lambda s: f"F0 × {s:.2f}"))):
                ax = axes[2 * li + row][j]
                h = human["measures"][m]
                ax.axhspan(h["p10"], h["p90"], color="0.85", zorder=0)
                for line in lines:
                    key = (lambda x: (x, line)) if row == 0 else (lambda x: (line, x))
                    pts = [(x, cells[key(x)]["sway"]["mean"][m]) for x in xs
                           if cells[key(x)].get("sway") and cells[key(x)]["sway"]["mean"][m] is not None]
                    if pts:
                        px, py = zip(*pts)
                        ax.plot([1e3 * x for x in px] if row else px, py, "o-", ms=3, label=lab(line))
                ticks = [1e3 * x for x in xs] if row else list(xs)
                ax.set_xticks(ticks, [f"{v:g}" for v in ticks])
                ax.set_xlabel(xlab, fontsize=8)
                ax.set_title(_LABELS[m] + ("" if n == 0 and len(levels) == 1 else f", noise × {n:g}"), fontsize=8)
                ax.tick_params(labelsize=7)
                if j == 0:
                    ax.legend(fontsize=6)
    fig.text(0.01, -0.01, f"Shaded: human p10–p90 ({human['source']}). Mean over the seeds that stood; window "
             f"{result['sway_window']['rule']}.", fontsize=8, ha="left", va="top", wrap=True)
    fig.suptitle(f"Sway against strength and delay: {pathlib.Path(g['preset']).stem}, {g['duration']:g} s episodes",
                 fontsize=10)
    fig.tight_layout()
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100, bbox_inches="tight")
    plt.close(fig)
    return path
