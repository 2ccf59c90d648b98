"""Small vector helpers over the last axis (3) of numpy arrays."""
from __future__ import annotations

import numpy as np


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis (3): np.cross's arithmetic without its axis handling overhead."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    np.subtract(ay * bz, az * by, out=out[..., 0])
    np.subtract(az * bx, ax * bz, out=out[..., 1])
    np.subtract(ax * by, ay * bx, out=out[..., 2])
    return out


def point_velocity(cvel: np.ndarray, subtree_com: np.ndarray, body_root: np.ndarray, bodies: np.ndarray,
                   points: np.ndarray) -> np.ndarray:
    """World-frame velocity (B,P,3) of points (B,P,3) fixed to ``bodies`` (P,), from MuJoCo's
    cvel (B,nbody,6) [angular, linear at the root subtree CoM] and subtree_com (B,nbody,3)."""
    cv = cvel[:, bodies, :]
    return cv[..., 3:] + cross(cv[..., :3], points - subtree_com[:, body_root[bodies], :])
