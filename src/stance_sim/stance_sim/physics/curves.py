"""Millard 2012 default muscle curves (OpenSim's quintic-Bézier construction), vectorised.

Each curve is built once from OpenSim's construction rules (chains of C2-continuous quintic
Bézier segments), tabulated on a uniform grid (value and exact slope at the nodes) and then
evaluated with cubic-Hermite interpolation. Outside its domain a curve is extended linearly
with its end value and end slope (constant where the end slope is 0).

Curves (all dimensionless, arguments normalised):
  * ``tendon_force_length``   f_T(l̂_T),  l̂_T = l_T / l_s            (tendon strain at F0 = 0.049)
  * ``fiber_force_length``    f_PE(l̂_M), l̂_M = l_M / l_o            (passive fibre)
  * ``active_force_length``   f_L(l̂_M)                             (damped model: minimum 0)
  * ``force_velocity``        f_V(v̂),    v̂ = v_M / (l_o · v_max)    (lengthening +)
  * ``force_velocity_inverse`` v̂(f_V) on [0, 1.4] (for Newton initial guesses only)

Every evaluator accepts any-shape array input and returns arrays of the same shape.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

__all__ = [
    "BezierCurve",
    "CurveTable",
    "tendon_curve",
    "fiber_curve",
    "active_curve",
    "velocity_curve",
    "tendon_force_length",
    "fiber_force_length",
    "active_force_length",
    "force_velocity",
    "force_velocity_inverse",
    "TABLE_NODES",
]

#: nodes per tabulated curve (cubic-Hermite value error < 1e-11, slope error < 2e-7)
TABLE_NODES = 8001


# --------------------------------------------------------------------------------------------
# Construction (quintic Bézier segments)
# --------------------------------------------------------------------------------------------
def corner_control_points(x0: float, y0: float, s0: float, x1: float, y1: float, s1: float,
                          curviness: float) -> tuple[np.ndarray, np.ndarray]:
    """Control points (X0..X5, Y0..Y5) of one C-shaped quintic Bézier corner (OpenSim rule)."""
    if not 0.0 <= curviness <= 1.0:
        raise ValueError(f"curviness must be in [0, 1], got {curviness}")
    c = 0.1 + 0.8 * curviness
    if abs(s0 - s1) <= 1.49e-8:
        xc = 0.5 * (x0 + x1)
    else:
        # intersection of y = y0 + s0 (x - x0) and y = y1 + s1 (x - x1)
        xc = (y1 - y0 - s1 * x1 + s0 * x0) / (s0 - s1)
    yc = y1 + s1 * (xc - x1)
    xa, ya = x0 + c * (xc - x0), y0 + c * (yc - y0)
    xb, yb = x1 + c * (xc - x1), y1 + c * (yc - y1)
    return np.array([x0, xa, xa, xb, xb, x1]), np.array([y0, ya, ya, yb, yb, y1])


_BINOM5 = np.array([1.0, 5.0, 10.0, 10.0, 5.0, 1.0])


def _bezier(ctrl: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Quintic Bézier value for control points ``ctrl`` (..., 6) at parameters u (...)."""
    k = np.arange(6)
    uu = u[..., None]
    basis = _BINOM5 * uu ** k * (1.0 - uu) ** (5 - k)
    return np.sum(basis * ctrl, axis=-1)


def _bezier_du(ctrl: np.ndarray, u: np.ndarray) -> np.ndarray:
    """d/du of a quintic Bézier (a quartic Bézier on the differenced control points)."""
    d = 5.0 * np.diff(ctrl, axis=-1)
    k = np.arange(5)
    uu = u[..., None]
    basis = np.array([1.0, 4.0, 6.0, 4.0, 1.0]) * uu ** k * (1.0 - uu) ** (4 - k)
    return np.sum(basis * d, axis=-1)


@dataclass(frozen=True)
class BezierCurve:
    """A chain of quintic Bézier segments y(x) with linear extrapolation beyond its ends.

    ``X`` and ``Y`` have shape (n_segments, 6); x(u) is monotone increasing in every segment.
    """

    X: np.ndarray
    Y: np.ndarray

    @property
    def x_min(self) -> float:
        return float(self.X[0, 0])

    @property
    def x_max(self) -> float:
        return float(self.X[-1, -1])

    def _solve_u(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment index and Bézier parameter u with x(u) = x (bisection, then Newton polish)."""
        seg = np.searchsorted(self.X[:, -1], x, side="left")
        seg = np.clip(seg, 0, len(self.X) - 1)
        cx = self.X[seg]
        lo = np.zeros_like(x)
        hi = np.ones_like(x)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            above = _bezier(cx, mid) > x
            hi = np.where(above, mid, hi)
            lo = np.where(above, lo, mid)
        u = 0.5 * (lo + hi)
        for _ in range(2):
            du = _bezier_du(cx, u)
            u = np.clip(u - (_bezier(cx, u) - x) / np.where(du == 0.0, 1.0, du), 0.0, 1.0)
        return seg, u

    def exact(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Value and slope dy/dx evaluated on the Bézier curve itself (slow; for tabulation/tests)."""
        x = np.asarray(x, dtype=float)
        xc = np.clip(x, self.x_min, self.x_max)
        seg, u = self._solve_u(xc.ravel())
        y = _bezier(self.Y[seg], u)
        dy = _bezier_du(self.Y[seg], u) / _bezier_du(self.X[seg], u)
        y = y.reshape(x.shape)
        dy = dy.reshape(x.shape)
        return y + dy * (x - xc), dy


def _chain(nodes: list[tuple[float, float, float]], curviness: list[float]) -> BezierCurve:
    """Bézier chain through (x, y, slope) nodes, one corner per consecutive pair."""
    xs, ys = [], []
    for (x0, y0, s0), (x1, y1, s1), k in zip(nodes[:-1], nodes[1:], curviness):
        X, Y = corner_control_points(x0, y0, s0, x1, y1, s1, k)
        xs.append(X)
        ys.append(Y)
    return BezierCurve(np.array(xs), np.array(ys))


def build_tendon_curve(strain_at_one: float = 0.049, force_at_toe: float = 2.0 / 3.0,
                       curviness: float = 0.5) -> BezierCurve:
    """OpenSim default TendonForceLengthCurve (stiffness at F0 = 1.375 / strain)."""
    if not 0.0 < strain_at_one < 1.0:
        raise ValueError(f"tendon strain_at_one must be in (0, 1), got {strain_at_one}")
    e0 = strain_at_one
    k = 1.375 / e0
    x_iso = 1.0 + e0
    x_toe = x_iso + (force_at_toe - 1.0) / k
    x_foot = 1.0 + (x_toe - 1.0) / 10.0
    x_mid = x_iso + (force_at_toe / 2.0 - 1.0) / k
    s_mid = (force_at_toe / 2.0) / (x_mid - x_foot)
    x_ctl = x_foot + (x_mid - x_foot) / 2.0
    y_ctl = s_mid * (x_ctl - x_foot)
    return _chain([(1.0, 0.0, 0.0), (x_ctl, y_ctl, s_mid), (x_toe, force_at_toe, k)],
                  [curviness, curviness])


def build_fiber_curve(strain_at_zero: float = 0.0, strain_at_one: float = 0.7,
                      stiffness_low: float = 0.2, curviness: float = 0.75) -> BezierCurve:
    """OpenSim default FiberForceLengthCurve (passive fibre force)."""
    k_iso = 2.0 / (strain_at_one - strain_at_zero)
    x_z = 1.0 + strain_at_zero
    x_i = 1.0 + strain_at_one
    delta = min(0.1 / k_iso, 0.1 * (x_i - x_z))
    x_low = x_z + delta
    x_f = x_z + delta / 2.0
    y_low = stiffness_low * (x_low - x_f)
    return _chain([(x_z, 0.0, 0.0), (x_low, y_low, stiffness_low), (x_i, 1.0, k_iso)],
                  [curviness, curviness])


def build_active_curve(min_active: float = 0.4441, transition: float = 0.73,
                       max_active: float = 1.8123, shallow_slope: float = 0.8616,
                       min_value: float = 0.0, curviness: float = 1.0) -> BezierCurve:
    """OpenSim default ActiveForceLengthCurve; ``min_value`` 0 is the damped-model setting."""
    x0, x1, x2, x3 = min_active, transition, 1.0, max_active
    y_min = min_value
    xd = 0.05 * x2
    xs = x2 - xd
    y1 = 1.0 - shallow_slope * (xs - x1)
    s01 = 1.25 * (y1 - y_min) / (x1 - x0)
    x01, y01 = 0.5 * (x0 + x1), y_min + 0.5 * (y1 - y_min)
    x1s, y1s = 0.5 * (x1 + xs), 0.5 * (1.0 + y1)
    x23 = (x2 + xd) + 0.5 * (x3 - x2 - xd)
    y23 = y_min + 0.5 * (1.0 - y_min)
    s23 = (y_min - 1.0) / ((x3 - xd) - (x2 + xd))
    nodes = [(x0, y_min, 0.0), (x01, y01, s01), (x1s, y1s, shallow_slope), (x2, 1.0, 0.0),
             (x23, y23, s23), (x3, y_min, 0.0)]
    return _chain(nodes, [curviness] * 5)


def build_velocity_curve(conc_slope_at_vmax: float = 0.0, conc_slope_near_vmax: float = 0.25,
                         iso_slope: float = 5.0, ecc_slope_at_vmax: float = 0.0,
                         ecc_slope_near_vmax: float = 0.15, max_ecc_force: float = 1.4,
                         conc_curviness: float = 0.6, ecc_curviness: float = 0.9) -> BezierCurve:
    """OpenSim ForceVelocityCurve with the damped-model settings (end slopes 0)."""
    y_nc = 0.5 * (conc_slope_near_vmax + conc_slope_at_vmax) * 0.1
    y_ne = max_ecc_force - 0.5 * (ecc_slope_near_vmax + ecc_slope_at_vmax) * 0.1
    nodes = [(-1.0, 0.0, conc_slope_at_vmax), (-0.9, y_nc, conc_slope_near_vmax), (0.0, 1.0, iso_slope),
             (0.9, y_ne, ecc_slope_near_vmax), (1.0, max_ecc_force, ecc_slope_at_vmax)]
    return _chain(nodes, [conc_curviness, conc_curviness, ecc_curviness, ecc_curviness])


# --------------------------------------------------------------------------------------------
# Tabulation and fast evaluation
# --------------------------------------------------------------------------------------------
class CurveTable:
    """Cubic-Hermite table of a :class:`BezierCurve` on ``n`` uniform nodes over its domain.

    ``value(x)`` and ``value_slope(x)`` extrapolate linearly with the end value and end slope.
    """

    def __init__(self, curve: BezierCurve, n: int = TABLE_NODES):
        if n < 3:
            raise ValueError(f"table needs at least 3 nodes, got n={n}")
        self.curve = curve
        self.x_min = curve.x_min
        self.x_max = curve.x_max
        xs = np.linspace(self.x_min, self.x_max, n)
        y, m = curve.exact(xs)
        hx = (self.x_max - self.x_min) / (n - 1)
        self.hx = hx
        self.inv_hx = 1.0 / hx
        y0, y1 = y[:-1], y[1:]
        m0, m1 = m[:-1] * hx, m[1:] * hx
        c2 = 3.0 * (y1 - y0) - 2.0 * m0 - m1
        c3 = 2.0 * (y0 - y1) + m0 + m1
        # interval 0 and interval n are the linear extrapolations (end value, end slope), so an
        # argument outside the domain needs no branch: its index is clipped to them and the local
        # coordinate t runs beyond [0, 1] on an exactly linear piece.
        lin_lo = [y[0] - m[0] * hx, m[0] * hx, 0.0, 0.0]
        lin_hi = [y[-1], m[-1] * hx, 0.0, 0.0]
        c = np.vstack([lin_lo, np.column_stack([y0, m0, c2, c3]), lin_hi])
        # columns: value c0..c3 (Horner in t), slope d1..d3 (already divided by hx)
        coef = np.column_stack([c, c[:, 1] / hx, 2.0 * c[:, 2] / hx, 3.0 * c[:, 3] / hx])
        self._cols = tuple(np.ascontiguousarray(coef[:, k]) for k in range(7))
        self._x_start = self.x_min - hx          # left end of interval 0
        self._i_max = n                          # index of the last (linear) interval
        self.y_end = (float(y[0]), float(y[-1]))
        self.s_end = (float(m[0]), float(m[-1]))

    def _locate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = (x - self._x_start) * self.inv_hx
        # clip, not minimum: a NaN argument casts to a huge negative index (NaN then propagates
        # through t); truncation towards 0 is harmless because interval 0 is linear
        i = np.clip(s.astype(np.intp), 0, self._i_max)
        return i, s - i

    def value(self, x) -> np.ndarray:
        """Curve value at x (any shape)."""
        x = np.asarray(x, dtype=float)
        i, t = self._locate(x)
        c0, c1, c2, c3 = (c.take(i) for c in self._cols[:4])
        return c0 + t * (c1 + t * (c2 + t * c3))

    def value_slope(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Curve value and slope dy/dx at x (any shape)."""
        x = np.asarray(x, dtype=float)
        i, t = self._locate(x)
        c0, c1, c2, c3, d1, d2, d3 = (c.take(i) for c in self._cols)
        return c0 + t * (c1 + t * (c2 + t * c3)), d1 + t * (d2 + t * d3)

    def slope(self, x) -> np.ndarray:
        """Curve slope dy/dx at x (any shape)."""
        return self.value_slope(x)[1]


@functools.lru_cache(maxsize=None)
def tendon_curve(strain_at_one: float = 0.049) -> CurveTable:
    """Tabulated tendon force–length curve f_T(l̂_T) (cached per strain at F0)."""
    return CurveTable(build_tendon_curve(float(strain_at_one)))


@functools.lru_cache(maxsize=None)
def fiber_curve() -> CurveTable:
    """Tabulated passive fibre force–length curve f_PE(l̂_M)."""
    return CurveTable(build_fiber_curve())


@functools.lru_cache(maxsize=None)
def active_curve(min_value: float = 0.0) -> CurveTable:
    """Tabulated active force–length curve f_L(l̂_M) (min value 0 = damped model)."""
    return CurveTable(build_active_curve(min_value=float(min_value)))


@functools.lru_cache(maxsize=None)
def velocity_curve() -> CurveTable:
    """Tabulated force–velocity curve f_V(v̂) (damped model: end slopes 0)."""
    return CurveTable(build_velocity_curve())


@functools.lru_cache(maxsize=None)
def _velocity_inverse_table() -> tuple[np.ndarray, np.ndarray]:
    curve = build_velocity_curve()
    v = np.linspace(-1.0, 1.0, TABLE_NODES)
    f, _ = curve.exact(v)
    return f, v


def tendon_force_length(lt_norm, strain_at_one: float = 0.049) -> np.ndarray:
    """f_T(l̂_T): normalised tendon force at normalised tendon length (0 when slack)."""
    return tendon_curve(strain_at_one).value(lt_norm)


def fiber_force_length(lm_norm) -> np.ndarray:
    """f_PE(l̂_M): normalised passive fibre force (0 below l̂_M = 1)."""
    return fiber_curve().value(lm_norm)


def active_force_length(lm_norm) -> np.ndarray:
    """f_L(l̂_M): active force–length multiplier, 0 outside [0.4441, 1.8123]."""
    return active_curve().value(lm_norm)


def force_velocity(v_norm) -> np.ndarray:
    """f_V(v̂): force–velocity multiplier; 0 below v̂ = −1, 1.4 above v̂ = +1 (lengthening +)."""
    return velocity_curve().value(v_norm)


def force_velocity_inverse(fv) -> np.ndarray:
    """v̂ = f_V⁻¹(fv), clipped to [−1, 1] (fv outside [0, 1.4] maps to the ends)."""
    f, v = _velocity_inverse_table()
    fv = np.asarray(fv, dtype=float)
    return np.interp(fv, f, v)
