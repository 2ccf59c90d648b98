"""Simulated activations against measured EMG ranges (Jiang 2016 Fig 5 / Table 3), no rclpy.

Activation is the model's 0–1 muscle activation; reference ranges are fractions of MVC (0–1),
compared directly as Jiang 2016 did (the paper notes the normalisation caveat).

Model → measured muscle mapping (ToyLandingModel names, right side by default):

| measured (Panzer 1995 / Jiang Table 3) | model muscle | why |
|---|---|---|
| biceps femoris        | bifemlh | long head: the surface-EMG site; bifemsh is deep |
| medial gastrocnemius  | med_gas | same muscle |
| lateral gastrocnemius | lat_gas | same muscle |
| soleus                | soleus  | same muscle |
| tibialis anterior     | tib_ant | same muscle |
| erector spinae        | ercspn  | the model's lumbar extensor |
| rectus abdominus 1    | intobl  | see below |
| rectus abdominus 2    | extobl  | see below |

The model has no rectus abdominis: its only lumbar flexors are the internal and external
obliques, and Jiang 2016 (Discussion) says the lumbar flexion function "is condensed into only
two lumbar flexors (rectus abdominus 1 and rectus abdominus 2) in the musculoskeletal model".
Table 3 lists the eight muscles in the model file's muscle order (bifemlh, med_gas, lat_gas,
soleus, tib_ant, ercspn, intobl, extobl), so RA1 = intobl (listed first) and RA2 = extobl.
"""
from __future__ import annotations

import pathlib

import numpy as np

from stance_sim.schema.emg_reference import (MEASURED_MUSCLES, MODEL_MUSCLE, EmgRange, EmgRangeError,  # noqa: F401
                                      deviation, load_emg_reference, shipped_ranges_path)

DEFAULT_RANGES = shipped_ranges_path()
"""The shipped ranges (``stance_sim/schema/data/emg_ranges.yaml``, read by ``stance_sim.schema.emg_reference``)."""


def load_ranges(path: str | pathlib.Path | None = None) -> dict[str, EmgRange]:
    """Read a ranges YAML (``muscles: {name: {range: [low, high], source_id, note}}``; also the
    short form ``name: [low, high]``) with :func:`stance_sim.schema.emg_reference.load_emg_reference`.

    Unknown muscle names and malformed ranges raise ValueError (EmgRangeError) naming the field.
    """
    return load_emg_reference(path)


def muscle_indices(muscle_names: list[str], side: str = "r") -> dict[str, int]:
    """Index of each measured muscle's model muscle in ``muscle_names`` for side 'r' or 'l'."""
    if side not in ("r", "l"):
        raise ValueError(f"side: expected 'r' or 'l', got {side!r}")
    idx = {}
    for m, base in MODEL_MUSCLE.items():
        name = f"{base}_{side}"
        if name not in muscle_names:
            raise ValueError(f"muscle_names: model muscle {name!r} (for {m}) not found")
        idx[m] = muscle_names.index(name)
    return idx


def compare_activations(activation: np.ndarray, muscle_names: list[str],
                        ranges: dict[str, EmgRange], side: str = "r") -> dict[str, dict]:
    """Mean activation (over the given samples, (T, M) or (M,)) of the 8 measured muscles
    against ``ranges``. Per muscle: model muscle, activation, low, high, deviation (Table 3
    sign convention), status 'inside' / 'below' / 'above' / 'within_known_bound' (one
    bound unknown, the known one respected) / 'not_comparable'."""
    a = np.asarray(activation, dtype=float)
    if a.ndim == 2:
        a = a.mean(axis=0)
    if a.shape != (len(muscle_names),):
        raise ValueError(f"activation: expected {len(muscle_names)} muscles, got shape {np.shape(activation)}")
    out: dict[str, dict] = {}
    for m, i in muscle_indices(muscle_names, side).items():
        r = ranges.get(m, EmgRange(m, None, None))
        val = float(a[i])
        dev = float(deviation(val, r.low, r.high))
        if not r.comparable:
            status = "not_comparable"
        elif dev < 0:
            status = "below"
        elif dev > 0:
            status = "above"
        else:
            status = "inside" if (r.low is not None and r.high is not None) else "within_known_bound"
        out[m] = {"model_muscle": muscle_names[i], "activation": val, "low": r.low, "high": r.high,
                  "deviation": None if np.isnan(dev) else dev, "status": status, "source_id": r.source_id}
    return out
