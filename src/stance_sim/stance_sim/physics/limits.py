"""Coordinate limit forces (OpenSim ``CoordinateLimitForce``), as the ToyLandingModel defines them.

For a coordinate q (rad) with speed q̇ (rad/s), limits q_up > q_low, stiffnesses K_up, K_low
(N·m/rad), damping D (N·m·s/rad) and transition width w (rad):

    s_up  = step((q − q_up)/w),      s_low = step((q_low − q)/w)
    τ     = −K_up·(q − q_up)⁺·s_up + K_low·(q_low − q)⁺·s_low − D·q̇·max(s_up, s_low)

with Simbody's quintic ``stepUp`` ``step(x) = x³(10 − 15x + 6x²)`` on [0, 1] (0 below, 1 above).
This reproduces ``CoordinateLimitForce::calcLimitForce`` of OpenSim 4.6 (tests/test_limits.py).
The knee limit starts at 5° of flexion, so at a mildly flexed standing knee it already carries
load: it stands for the ligaments and capsule that stop hyperextension.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def step_up(x: np.ndarray) -> np.ndarray:
    """Simbody's stepUp: 0 for x ≤ 0, 1 for x ≥ 1, x³(10 − 15x + 6x²) between (C2-continuous)."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (10.0 + x * (6.0 * x - 15.0))


@dataclass(frozen=True)
class LimitForces:
    """The enabled limit forces of a model card, as arrays over the n limited coordinates."""

    names: tuple[str, ...]
    coordinates: tuple[str, ...]
    upper: np.ndarray            # (n,) rad
    lower: np.ndarray            # (n,) rad
    k_upper: np.ndarray          # (n,) N·m/rad
    k_lower: np.ndarray          # (n,) N·m/rad
    damping: np.ndarray          # (n,) N·m·s/rad
    transition: np.ndarray       # (n,) rad

    @classmethod
    def from_card(cls, card_limits: dict, enabled_only: bool = True) -> "LimitForces":
        items = [(k, v) for k, v in sorted(card_limits.items()) if v.get("enabled", False) or not enabled_only]
        arr = lambda key: np.array([float(v[key]) for _, v in items])  # noqa: E731
        return cls(
            names=tuple(k for k, _ in items),
            coordinates=tuple(v["coordinate"] for _, v in items),
            upper=arr("upper_limit"), lower=arr("lower_limit"),
            k_upper=arr("upper_stiffness"), k_lower=arr("lower_stiffness"),
            damping=arr("damping"), transition=arr("transition"),
        )

    def __len__(self) -> int:
        return len(self.names)

    def torque(self, q: np.ndarray, qdot: np.ndarray) -> np.ndarray:
        """Generalised force (B, n) in N·m on the limited coordinates at q, q̇ (B, n)."""
        over = q - self.upper
        under = self.lower - q
        s_up = step_up(over / self.transition)
        s_low = step_up(under / self.transition)
        return (-self.k_upper * np.maximum(over, 0.0) * s_up
                + self.k_lower * np.maximum(under, 0.0) * s_low
                - self.damping * qdot * np.maximum(s_up, s_low))
