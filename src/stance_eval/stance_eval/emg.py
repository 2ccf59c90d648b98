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
from dataclasses import dataclass

import numpy as np
import yaml

from stance_sim.errors import UserInputError

DATA = pathlib.Path(__file__).resolve().parent / "data"
DEFAULT_RANGES = DATA / "emg_ranges.yaml"

MEASURED_MUSCLES: tuple[str, ...] = (
    "biceps_femoris", "medial_gastrocnemius", "lateral_gastrocnemius", "soleus",
    "tibialis_anterior", "erector_spinae", "rectus_abdominis_1", "rectus_abdominis_2",
)
"""Jiang 2016 Table 3 rows, in the paper's order."""

MODEL_MUSCLE: dict[str, str] = {
    "biceps_femoris": "bifemlh", "medial_gastrocnemius": "med_gas",
    "lateral_gastrocnemius": "lat_gas", "soleus": "soleus", "tibialis_anterior": "tib_ant",
    "erector_spinae": "ercspn", "rectus_abdominis_1": "intobl", "rectus_abdominis_2": "extobl",
}
"""Measured muscle → model muscle base name (append _r / _l)."""


@dataclass(frozen=True)
class EmgRange:
    """Reference range [low, high] (fraction of MVC; None = unknown bound) with its source."""

    muscle: str
    low: float | None
    high: float | None
    source_id: str | None = None
    note: str | None = None

    @property
    def comparable(self) -> bool:
        return self.low is not None or self.high is not None


def load_ranges(path: str | pathlib.Path | None = None) -> dict[str, EmgRange]:
    """Read a ranges YAML (``muscles: {name: {range: [low, high], source_id, note}}``).

    Also accepts the short form ``name: [low, high]``. Unknown muscle names and malformed
    ranges raise ValueError naming the field.
    """
    path = pathlib.Path(path) if path is not None else DEFAULT_RANGES
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f) or {}
    except OSError as exc:
        raise UserInputError(f"{path}: cannot read the EMG ranges file ({exc.strerror or exc})") from exc
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise UserInputError(f"{path}: not a YAML EMG ranges file ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''})") from exc
    entries = doc.get("muscles", doc) if isinstance(doc, dict) else None
    if not isinstance(entries, dict):
        raise UserInputError(f"{path}: expected a mapping 'muscles: {{name: {{range: [low, high]}}}}'")
    out: dict[str, EmgRange] = {}
    for name, spec in entries.items():
        if name in ("units", "source"):
            continue
        if name not in MODEL_MUSCLE:
            raise UserInputError(f"{path}: muscles.{name}: unknown muscle (expected one of {', '.join(MEASURED_MUSCLES)})")
        rng = spec.get("range") if isinstance(spec, dict) else spec
        if not (isinstance(rng, (list, tuple)) and len(rng) == 2):
            raise UserInputError(f"{path}: muscles.{name}.range: expected [low, high], got {rng!r}")
        try:
            lo, hi = (None if v is None else float(v) for v in rng)
        except (TypeError, ValueError):
            raise UserInputError(f"{path}: muscles.{name}.range: expected numbers, got {rng!r}") from None
        for v in (lo, hi):
            if v is not None and not 0.0 <= v <= 1.0:
                raise UserInputError(f"{path}: muscles.{name}.range: {v} is not a fraction of MVC in [0, 1]")
        if lo is not None and hi is not None and lo > hi:
            raise UserInputError(f"{path}: muscles.{name}.range: low {lo} > high {hi}")
        meta = spec if isinstance(spec, dict) else {}
        out[name] = EmgRange(name, lo, hi, meta.get("source_id"), meta.get("note"))
    return out


def deviation(value: np.ndarray | float, low: float | None, high: float | None) -> np.ndarray:
    """Table 3 deviation: value − low if below low (negative), value − high if above high
    (positive), 0 otherwise; an unknown (None) bound is not checked; nan when both are unknown."""
    v = np.asarray(value, dtype=float)
    out = np.zeros_like(v)
    if low is not None:
        out = np.where(v < low, v - low, out)
    if high is not None:
        out = np.where(v > high, v - high, out)
    if low is None and high is None:
        out = np.full_like(v, np.nan)
    return out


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
