"""Measured EMG ranges for the optimizer's plausibility columns (fractions of MVC, 0–1).

The range file and its one reader live in the bottom layer (``stance_sim.schema.emg_reference``), which
the evaluator uses too: ``muscles: {measured_name: {range: [low, high], source_id, note}}`` (or
``name: [low, high]``), ``null`` for an unknown bound. The default is the shipped
``stance_sim/schema/data/emg_ranges.yaml``; pass another path to use other ranges. ``MODEL_MUSCLE`` is
the Jiang 2016 Table 3 mapping (measured muscle → model muscle base name).

Example::

    ranges = load_emg_ranges()                      # {'soleus': (None, 0.05), ...}
    dev = emg_deviations(mean_activation, model.muscle_names, ranges)
    dev['soleus']                                   # > 0: above the upper bound, None: no bound
"""
from __future__ import annotations

import pathlib
from collections.abc import Mapping, Sequence

import numpy as np

from stance_sim.schema.emg_reference import MODEL_MUSCLE, EmgRangeError, deviation, load_emg_reference, shipped_ranges_path

__all__ = ["DEFAULT_PATH", "MODEL_MUSCLE", "EmgBounds", "EmgRangeError", "deviation", "emg_deviations",
           "load_emg_ranges", "measured_activations", "outside_count"]

#: The shipped range file (``stance_sim/schema/data/emg_ranges.yaml``).
DEFAULT_PATH = shipped_ranges_path()

EmgBounds = tuple[float | None, float | None]


def load_emg_ranges(path: str | pathlib.Path | None = None) -> dict[str, EmgBounds]:
    """Measured muscle → (low, high) fraction of MVC (None = unknown bound) from a range YAML
    (default: the shipped file); EmgRangeError naming the file and field for a bad one."""
    return {m: (r.low, r.high) for m, r in load_emg_reference(path).items()}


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
