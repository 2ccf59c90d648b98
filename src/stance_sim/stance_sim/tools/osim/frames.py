"""Rigid transforms with OpenSim's joint semantics, and the OpenSim → MuJoCo frame map.

OpenSim frames: y up, x anterior, z right. MuJoCo frames used by stance: z up, x anterior,
y left; a vector (x, y, z)_OpenSim is C·v = (x, −z, y)_MuJoCo.
"""
from __future__ import annotations

import numpy as np

from .reader import Joint, OffsetFrame, OsimModel

C = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def rot(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rotation matrix about unit ``axis`` by ``angle`` rad (Rodrigues)."""
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def xyz_body_fixed(o: np.ndarray) -> np.ndarray:
    """OpenSim PhysicalOffsetFrame orientation: body-fixed x-y-z sequence."""
    return rot([1, 0, 0], o[0]) @ rot([0, 1, 0], o[1]) @ rot([0, 0, 1], o[2])


def compose(a, b):
    """(R_ab, p_ab) ∘ (R_bc, p_bc) → (R_ac, p_ac)."""
    return a[0] @ b[0], a[0] @ b[1] + a[1]


def inverse(a):
    return a[0].T, -a[0].T @ a[1]


def offset(f: OffsetFrame):
    """Pose of an offset frame in its parent body frame."""
    return xyz_body_fixed(f.orientation), np.asarray(f.translation, float)


def joint_motion(j: Joint, q: dict[str, float]):
    """X_FM: child offset frame M in parent offset frame F for coordinate values ``q``.

    CustomJoint: successive rotations about the three rotation axes (given in F), and a
    translation Σ f_i(q)·a_i along the three translation axes, also in F.
    """
    R = np.eye(3)
    p = np.zeros(3)
    for ax in j.axes:
        v = float(ax.function(q.get(ax.coordinate, 0.0) if ax.coordinate else 0.0))
        a = ax.axis / np.linalg.norm(ax.axis)
        if ax.name.startswith("rotation"):
            R = R @ rot(a, v)
        else:
            p = p + v * a
    return R, p


def child_in_parent(j: Joint, q: dict[str, float]):
    """X_PB: child body frame in the parent body frame."""
    return compose(compose(offset(j.parent_frame), joint_motion(j, q)), inverse(offset(j.child_frame)))


def body_in(model: OsimModel, body: str, ancestor: str, q: dict[str, float]):
    """Pose of ``body`` in the frame of ``ancestor`` (must be on its path to ground)."""
    X = (np.eye(3), np.zeros(3))
    b = body
    while b != ancestor:
        j = model.joint_of_child(b)
        X = compose(child_in_parent(j, q), X)
        b = j.parent
    return X


def to_mj_pose(X):
    """Conjugate an OpenSim-frame pose into stance's MuJoCo convention."""
    return C @ X[0] @ C.T, C @ X[1]


def mat2quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z), w >= 0, of rotation matrix R."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * np.sqrt(t + 1.0)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.empty(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = q / np.linalg.norm(q)
    return -q if q[0] < 0 else q
