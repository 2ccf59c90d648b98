"""OpenSim's SimmSpline, evaluated exactly as OpenSim 4 does (value and first derivative).

A SimmSpline is the Forsythe–Malcolm–Moler cubic spline: the end conditions match the third
derivative at each end to the one of the cubic through the four nearest knots (not the
natural end condition f'' = 0), and outside the knots it extrapolates linearly with the end
slope. The code follows ``SimmSpline::calcCoefficients`` / ``calcValue`` line by line.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

_TINY = 0.0000001


@dataclass(frozen=True)
class SimmSpline:
    """Spline through knots ``x`` (strictly increasing) with values ``y`` (any units)."""

    x: np.ndarray
    y: np.ndarray
    b: np.ndarray = field(init=False, repr=False)
    c: np.ndarray = field(init=False, repr=False)
    d: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        x = np.asarray(self.x, dtype=float)
        y = np.asarray(self.y, dtype=float)
        if x.ndim != 1 or x.shape != y.shape or x.size < 2:
            raise ValueError("SimmSpline needs two 1-D arrays of equal length >= 2")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "y", y)
        b, c, d = _coefficients(x, y)
        object.__setattr__(self, "b", b)
        object.__setattr__(self, "c", c)
        object.__setattr__(self, "d", d)

    def __call__(self, q, deriv: int = 0) -> np.ndarray:
        """Value (deriv=0) or first derivative (deriv=1) at ``q`` (scalar or array)."""
        q = np.asarray(q, dtype=float)
        x, y, b, c, d = self.x, self.y, self.b, self.c, self.d
        n = x.size
        k = np.clip(np.searchsorted(x, q, side="right") - 1, 0, n - 1)
        dx = q - x[k]
        if deriv == 0:
            val = y[k] + dx * (b[k] + dx * (c[k] + dx * d[k]))
            val = np.where(q < x[0], y[0] + (q - x[0]) * b[0], val)
            val = np.where(q > x[-1], y[-1] + (q - x[-1]) * b[-1], val)
            return val
        if deriv == 1:
            val = b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k])
            val = np.where(q < x[0], b[0], val)
            val = np.where(q > x[-1], b[-1], val)
            return val
        raise ValueError("deriv must be 0 or 1")


def _coefficients(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = x.size
    b = np.zeros(n)
    c = np.zeros(n)
    d = np.zeros(n)
    if n == 2:
        t = max(_TINY, x[1] - x[0])
        b[:] = (y[1] - y[0]) / t
        return b, c, d
    nm1, nm2 = n - 1, n - 2
    d[0] = max(_TINY, x[1] - x[0])
    c[1] = (y[1] - y[0]) / d[0]
    for i in range(1, nm1):
        d[i] = max(_TINY, x[i + 1] - x[i])
        b[i] = 2.0 * (d[i - 1] + d[i])
        c[i + 1] = (y[i + 1] - y[i]) / d[i]
        c[i] = c[i + 1] - c[i]
    b[0] = -d[0]
    b[nm1] = -d[nm2]
    c[0] = 0.0
    c[nm1] = 0.0
    if n > 3:
        d31 = max(_TINY, x[3] - x[1])
        d20 = max(_TINY, x[2] - x[0])
        d1 = max(_TINY, x[nm1] - x[n - 3])
        d2 = max(_TINY, x[nm2] - x[n - 4])
        d30 = max(_TINY, x[3] - x[0])
        d3 = max(_TINY, x[nm1] - x[n - 4])
        c[0] = c[2] / d31 - c[1] / d20
        c[nm1] = c[nm2] / d1 - c[n - 3] / d2
        c[0] = c[0] * d[0] * d[0] / d30
        c[nm1] = -c[nm1] * d[nm2] * d[nm2] / d3
    for i in range(1, n):
        t = d[i - 1] / b[i - 1]
        b[i] -= t * d[i - 1]
        c[i] -= t * c[i - 1]
    c[nm1] /= b[nm1]
    for j in range(nm1):
        i = nm2 - j
        c[i] = (c[i] - d[i] * c[i + 1]) / b[i]
    b[nm1] = (y[nm1] - y[n - 2]) / d[n - 2] + d[n - 2] * (c[n - 2] + 2.0 * c[nm1])
    for i in range(nm1):
        b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i])
        d[i] = (c[i + 1] - c[i]) / d[i]
        c[i] *= 3.0
    c[nm1] *= 3.0
    d[nm1] = d[n - 2]
    return b, c, d
