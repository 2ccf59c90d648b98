"""Musculotendon path lengths computed directly with OpenSim semantics (numpy, no MuJoCo):
active conditional points, moving points evaluated from their SimmSplines. Used by the
converter to classify muscles by moment-arm sign and as an independent check."""
from __future__ import annotations

import numpy as np

from .frames import body_in
from .reader import Muscle, OsimModel


def active_points(m: Muscle, q: dict[str, float]):
    """Path points active at coordinates ``q`` (ConditionalPathPoint ranges are inclusive)."""
    out = []
    for p in m.path:
        if p.kind == "conditional":
            lo, hi = p.range
            if not (lo <= q.get(p.coordinate, 0.0) <= hi):
                continue
        out.append(p)
    return out


def mt_length(model: OsimModel, m: Muscle, q: dict[str, float]) -> float:
    """Musculotendon length (m) of ``m`` at coordinates ``q`` (unset coordinates are 0)."""
    pts = []
    for p in active_points(m, q):
        R, o = body_in(model, p.body, "pelvis", q)
        loc = p.at(q.get(p.coordinate, 0.0)) if p.kind == "moving" else p.location
        pts.append(R @ loc + o)
    pts = np.array(pts)
    return float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())


def moment_arm(model: OsimModel, m: Muscle, q: dict[str, float], coord: str, h: float = 1e-5) -> float:
    """r = −∂L/∂q by central difference (m per rad)."""
    qp, qm = dict(q), dict(q)
    qp[coord] = q.get(coord, 0.0) + h
    qm[coord] = q.get(coord, 0.0) - h
    return -(mt_length(model, m, qp) - mt_length(model, m, qm)) / (2 * h)
