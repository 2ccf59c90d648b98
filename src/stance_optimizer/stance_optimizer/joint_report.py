"""Tables and choices from joint-design candidates (``joint_design.candidate_record`` dicts).

* :func:`save_candidates` / :func:`load_candidates`: ``joint_<label>_candidates.json`` in a run folder.
* :func:`pareto_table`: Markdown table of Σc², J_stability, T_fail per validation and the EMG
  deviations (Jiang 2016 Table 3 convention), with the Pareto front of (Σc², J_stability) over the
  candidates that stood the longest validation marked.
* :func:`most_plausible`: the stander of the longest validation with the fewest muscles outside the
  EMG ranges, then the smallest Σ|deviation|, then the smallest Σc².

Σc² is over the 70 muscles; J_stability in rad·s over the episode named in the column; activations
are the mean over the second half of the episode, right side.
"""
from __future__ import annotations

import json
import pathlib
from collections.abc import Sequence
from typing import Any

import numpy as np

from .emg_ranges import MODEL_MUSCLE, EmgBounds, emg_deviations, measured_activations, outside_count
from .joint_design import pareto_front

#: model muscles whose activation the table shows beside the EMG columns (right side)
SHOWN_ACTIVATIONS = ("vas_int", "soleus", "glut_max3", "ercspn", "extobl")


def save_candidates(path: str | pathlib.Path, cands: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    """Write the candidates with the run's settings (``meta``) as JSON (tmp + replace)."""
    p = pathlib.Path(path)
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(json.dumps({"meta": meta, "candidates": cands}, indent=1))
    tmp.replace(p)


def load_candidates(paths: Sequence[str | pathlib.Path]) -> list[dict[str, Any]]:
    """Candidates of several ``joint_*_candidates.json`` files, each tagged with its run's label."""
    out = []
    for path in paths:
        doc = json.loads(pathlib.Path(path).read_text())
        for c in doc["candidates"]:
            out.append({**c, "label": doc["meta"].get("label", pathlib.Path(path).stem)})
    return out


def _longest(cands: list[dict[str, Any]]) -> str | None:
    keys = {k for c in cands for k in c["validation"]}
    return max(keys, key=float) if keys else None


def stands(c: dict[str, Any], key: str) -> bool:
    v = c["validation"].get(key)
    return v is not None and v["t_fail"] >= float(key) and not v["fail_reason"]


def most_plausible(cands: list[dict[str, Any]], muscle_names: Sequence[str],
                   ranges: dict[str, EmgBounds]) -> dict[str, Any] | None:
    """The most physiologically plausible stander of the longest validation (None if none stood)."""
    key = _longest(cands)
    standers = [c for c in cands if key is not None and stands(c, key)]
    if not standers:
        return None

    def score(c: dict[str, Any]) -> tuple[int, float, float]:
        n, s = outside_count(emg_deviations(np.asarray(c["validation"][key]["mean_activation"]), muscle_names, ranges))
        return int(n[0]), float(s[0]), float(c["u_ff_norm"])
    return min(standers, key=score)


def pareto_table(cands: list[dict[str, Any]], muscle_names: Sequence[str], ranges: dict[str, EmgBounds]) -> str:
    """Markdown table, one row per candidate, sorted by Σc²; '*' marks the Pareto front.

    Activations and deviations are those of the longest validation, or of the stage episode for a
    candidate that fell before that validation's second half."""
    if not cands:
        return "(no candidates)\n"
    keys = sorted({k for c in cands for k in c["validation"]}, key=float)
    longest = keys[-1] if keys else None
    bounded = [m for m in MODEL_MUSCLE if ranges.get(m, (None, None)) != (None, None)]
    standers = [i for i, c in enumerate(cands) if longest is not None and stands(c, longest)]
    front: set[int] = set()
    if standers:
        norm = np.array([cands[i]["u_ff_norm"] for i in standers])
        stab = np.array([cands[i]["validation"][longest]["j_stability"] for i in standers])
        front = {standers[k] for k in pareto_front(norm, stab)}
    names = list(muscle_names)
    head = (["", "run", "stage/gen/row", "Σc²", "J_stab (stage, rad·s)"] + [f"T_fail {k} s" for k in keys]
            + ([f"J_stab {longest} s"] if longest else []) + [f"{m} dev" for m in bounded] + ["outside"]
            + [f"{m}" for m in SHOWN_ACTIVATIONS])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for i in sorted(range(len(cands)), key=lambda i: cands[i]["u_ff_norm"]):
        c = cands[i]
        src = c["validation"][longest] if longest else None
        act = np.asarray(src["mean_activation"] if src else c["mean_activation"])
        if np.any(np.isnan(act)):  # fell before the second half of the validation: the stage's window
            act = np.asarray(c["mean_activation"])
        dev = emg_deviations(act, names, ranges)
        n_out, _ = outside_count(dev)
        row = ["*" if i in front else "", str(c.get("label", "")),
               f"{c['stage'] + 1}/{c['generation']}/{c['row']}", f"{c['u_ff_norm']:.3f}",
               f"{c['j_stability']:.3f} ({c['stage_duration']:g} s)"]
        for k in keys:
            v = c["validation"].get(k)
            row.append("-" if v is None else (f"{v['t_fail']:.2f}" + ("" if not v["fail_reason"] else f" {v['fail_reason']}")))
        if longest:
            v = c["validation"].get(longest)
            row.append(f"{v['j_stability']:.3f}" if v is not None and stands(c, longest) else "-")
        row += [f"{float(dev[m]):+.3f}" for m in bounded] + [str(int(n_out[0]))]
        row += [f"{float(act[names.index(m + '_r')]):.3f}" for m in SHOWN_ACTIVATIONS]
        lines.append("| " + " | ".join(row) + " |")
    return "\n".join(lines) + "\n"


def measured_summary(activation: np.ndarray, muscle_names: Sequence[str], ranges: dict[str, EmgBounds]) -> dict[str, Any]:
    """Activation and deviation of the 8 measured muscles (right side) as plain data for provenance."""
    acts = measured_activations(np.asarray(activation), muscle_names)
    devs = emg_deviations(np.asarray(activation), muscle_names, ranges)
    return {m: {"activation": float(acts[m]), "deviation": None if np.isnan(devs[m]) else float(devs[m])}
            for m in acts}
