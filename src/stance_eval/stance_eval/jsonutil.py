"""JSON output of metrics: numpy scalars/arrays to Python, NaN/inf to null (strict JSON)."""
from __future__ import annotations

import json
import math

import numpy as np


def clean(o):
    """Recursively convert ``o`` to strict-JSON-compatible Python objects."""
    if isinstance(o, dict):
        return {str(k): clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [clean(v) for v in o]
    if isinstance(o, np.ndarray):
        return clean(o.tolist())
    if isinstance(o, np.generic):
        o = o.item()
    if isinstance(o, float) and not math.isfinite(o):
        return None
    return o


def dumps(o, indent: int | None = 2) -> str:
    """Strict JSON text of a metrics dict."""
    return json.dumps(clean(o), indent=indent, allow_nan=False)
