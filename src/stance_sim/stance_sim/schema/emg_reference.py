"""Measured EMG reference ranges (fractions of MVC, 0–1) and the Table 3 deviation, no rclpy.

The one reader of the range file format, shared by the evaluator (``stance_eval.emg``) and the
optimizer (``stance_optimizer.emg_ranges``)::

    units: fraction of MVC
    muscles:
      soleus: {range: [null, 0.05], source_id: ..., note: ...}   # null = bound unknown
      tibialis_anterior: [0.0, 0.1]                              # short form

The shipped file is ``stance_sim/schema/data/emg_ranges.yaml`` (its ``source_id`` values refer to
``stance_eval/data/human_reference.yaml``). ``MODEL_MUSCLE`` maps each measured muscle (Jiang
2016 Table 3 rows) to its model muscle base name; docs/eval.md explains the choices.
"""
from __future__ import annotations

import pathlib
from dataclasses import dataclass
from importlib import resources

import numpy as np
import yaml

from stance_sim.errors import UserInputError

EMG_RANGES_FILE = "emg_ranges.yaml"
"""The shipped range file, in ``stance_sim/schema/data``."""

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


class EmgRangeError(UserInputError):
    """A range file that cannot be read or has a malformed entry (the message names file and field)."""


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


def shipped_ranges_path() -> pathlib.Path:
    """Path of the shipped range file (inside the installed stance_sim package)."""
    return pathlib.Path(str(resources.files("stance_sim.schema").joinpath("data", EMG_RANGES_FILE)))


def _read(path: pathlib.Path) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f) or {}
    except OSError as exc:
        raise EmgRangeError(f"{path}: cannot read the EMG ranges file ({exc.strerror or exc})") from None
    except (UnicodeDecodeError, yaml.YAMLError) as exc:
        raise EmgRangeError(f"{path}: not a YAML EMG ranges file ({type(exc).__name__}: "
                            f"{str(exc).splitlines()[0] if str(exc) else ''})") from None
    entries = doc.get("muscles", doc) if isinstance(doc, dict) else None
    if not isinstance(entries, dict):
        raise EmgRangeError(f"{path}: expected a mapping 'muscles: {{name: {{range: [low, high]}}}}'")
    return entries


def _bounds(path: pathlib.Path, name: str, spec) -> tuple[float | None, float | None]:
    rng = spec.get("range") if isinstance(spec, dict) else spec
    if not (isinstance(rng, (list, tuple)) and len(rng) == 2):
        raise EmgRangeError(f"{path}: muscles.{name}.range: expected [low, high], got {rng!r}")
    try:
        lo, hi = (None if v is None else float(v) for v in rng)
    except (TypeError, ValueError):
        raise EmgRangeError(f"{path}: muscles.{name}.range: expected numbers, got {rng!r}") from None
    for v in (lo, hi):
        if v is not None and not 0.0 <= v <= 1.0:
            raise EmgRangeError(f"{path}: muscles.{name}.range: {v} is not a fraction of MVC in [0, 1]")
    if lo is not None and hi is not None and lo > hi:
        raise EmgRangeError(f"{path}: muscles.{name}.range: low {lo} > high {hi}")
    return lo, hi


def load_emg_reference(path: str | pathlib.Path | None = None) -> dict[str, EmgRange]:
    """Measured muscle → :class:`EmgRange` from a range YAML (default: the shipped file).

    Unknown muscle names, malformed ranges and unreadable files raise :class:`EmgRangeError`
    (a ValueError) naming the file and the field.
    """
    path = pathlib.Path(path) if path is not None else shipped_ranges_path()
    out: dict[str, EmgRange] = {}
    for name, spec in _read(path).items():
        if name in ("units", "source"):
            continue
        if name not in MODEL_MUSCLE:
            raise EmgRangeError(f"{path}: muscles.{name}: unknown muscle (expected one of {', '.join(MEASURED_MUSCLES)})")
        lo, hi = _bounds(path, name, spec)
        meta = spec if isinstance(spec, dict) else {}
        out[name] = EmgRange(name, lo, hi, meta.get("source_id"), meta.get("note"))
    return out


def deviation(value: np.ndarray | float, low: float | None, high: float | None) -> np.ndarray:
    """Table 3 deviation: value − low if below low (negative), value − high if above high
    (positive), 0 otherwise; an unknown (None) bound is not checked; nan when both are unknown."""
    v = np.asarray(value, dtype=float)
    if low is None and high is None:
        return np.full_like(v, np.nan)
    out = np.zeros_like(v)
    if low is not None:
        out = np.where(v < low, v - low, out)
    if high is not None:
        out = np.where(v > high, v - high, out)
    return out
