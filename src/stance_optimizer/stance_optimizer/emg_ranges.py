"""Measured EMG ranges for the optimizer's plausibility columns (fractions of MVC, 0–1).

The optimizer must not import ``stance_eval`` (the evaluator is bound to the rest only by
topics), so this module reads the evaluator's range file format itself:
``muscles: {measured_name: {range: [low, high], source_id, note}}`` (or ``name: [low, high]``),
``null`` for an unknown bound. The default file is the evaluator's
``src/stance_eval/stance_eval/data/emg_ranges.yaml`` found beside this package in the source
tree; pass another path to use other ranges. ``MODEL_MUSCLE`` is the Jiang 2016 Table 3 mapping
(measured muscle → model muscle base name), the same as the evaluator's.

Example::

    ranges = load_emg_ranges()                      # {'soleus': (None, 0.05), ...}
    dev = emg_deviations(mean_activation, model.muscle_names, ranges)
    dev['soleus']                                   # > 0: above the upper bound, None: no bound
"""
from __future__ import annotations

import pathlib
from collections.abc import Mapping, Sequence

import numpy as np
import yaml

from stance_sim.errors import UserInputError

#: The evaluator's range file in the source tree (may be absent in an installed copy).
DEFAULT_PATH = pathlib.Path(__file__).resolve().parents[2] / "stance_eval" / "stance_eval" / "data" / "emg_ranges.yaml"

#: Jiang 2016 Table 3 rows (measured muscle) → model muscle base name (append _r / _l).
MODEL_MUSCLE: dict[str, str] = {
    "biceps_femoris": "bifemlh", "medial_gastrocnemius": "med_gas",
    "lateral_gastrocnemius": "lat_gas", "soleus": "soleus", "tibialis_anterior": "tib_ant",
    "erector_spinae": "ercspn", "rectus_abdominis_1": "intobl", "rectus_abdominis_2": "extobl",
}

EmgBounds = tuple[float | None, float | None]


class EmgRangeError(UserInputError):
    """A range file that cannot be read or has a malformed entry (the message names file and field)."""


def load_emg_ranges(path: str | pathlib.Path | None = None) -> dict[str, EmgBounds]:
    """Measured muscle → (low, high) fraction of MVC (None = unknown bound) from a range YAML."""
    p = pathlib.Path(path) if path is not None else DEFAULT_PATH
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
    except OSError as exc:
        raise EmgRangeError(f"{p}: cannot read EMG ranges ({exc})") from None
    except yaml.YAMLError as exc:
        raise EmgRangeError(f"{p}: invalid YAML ({exc})") from None
    entries = doc.get("muscles", doc) if isinstance(doc, Mapping) else None
    if not isinstance(entries, Mapping):
        raise EmgRangeError(f"{p}: expected a mapping 'muscles: {{name: {{range: [low, high]}}}}'")
    out: dict[str, EmgBounds] = {}
    for name, spec in entries.items():
        if name in ("units", "source"):
            continue
        if name not in MODEL_MUSCLE:
            raise EmgRangeError(f"{p}: muscles.{name}: unknown muscle (expected one of {', '.join(MODEL_MUSCLE)})")
        rng = spec.get("range") if isinstance(spec, Mapping) else spec
        if not (isinstance(rng, (list, tuple)) and len(rng) == 2):
            raise EmgRangeError(f"{p}: muscles.{name}.range: expected [low, high], got {rng!r}")
        lo, hi = (None if v is None else float(v) for v in rng)
        for v in (lo, hi):
            if v is not None and not 0.0 <= v <= 1.0:
                raise EmgRangeError(f"{p}: muscles.{name}.range: {v} is not a fraction of MVC in [0, 1]")
        if lo is not None and hi is not None and lo > hi:
            raise EmgRangeError(f"{p}: muscles.{name}.range: low {lo} > high {hi}")
        out[name] = (lo, hi)
    return out


def deviation(value: np.ndarray | float, low: float | None, high: float | None) -> np.ndarray:
    """Table 3 convention: value − low below the range (< 0), value − high above it (> 0), else 0.

    An unknown bound is not checked; nan when both are unknown.
    """
    v = np.asarray(value, dtype=float)
    if low is None and high is None:
        return np.full_like(v, np.nan)
    out = np.zeros_like(v)
    if low is not None:
        out = np.where(v < low, v - low, out)
    if high is not None:
        out = np.where(v > high, v - high, out)
    return out


def measured_activations(activation: np.ndarray, muscle_names: Sequence[str], side: str = "r") -> dict[str, np.ndarray]:
    """Activation (B, M) or (M,) of each measured muscle's model muscle on ``side`` → (B,) or ()."""
    if side not in ("r", "l"):
        raise ValueError(f"side: expected 'r' or 'l', got {side!r}")
    a = np.asarray(activation, dtype=float)
    names = list(muscle_names)
    out = {}
    for m, base in MODEL_MUSCLE.items():
        name = f"{base}_{side}"
        if name not in names:
            raise ValueError(f"muscle_names: model muscle {name!r} (for {m}) not found")
        out[m] = a[..., names.index(name)]
    return out


def emg_deviations(activation: np.ndarray, muscle_names: Sequence[str], ranges: Mapping[str, EmgBounds],
                   side: str = "r") -> dict[str, np.ndarray]:
    """Table 3 deviation of each measured muscle (nan where the range has no bound)."""
    acts = measured_activations(activation, muscle_names, side)
    return {m: deviation(v, *ranges.get(m, (None, None))) for m, v in acts.items()}


def outside_count(devs: Mapping[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(number of muscles outside their range, Σ|deviation|) over the comparable muscles."""
    d = np.stack([np.atleast_1d(v) for v in devs.values()], axis=0)
    known = np.where(np.isnan(d), 0.0, d)
    return (known != 0).sum(axis=0), np.abs(known).sum(axis=0)
