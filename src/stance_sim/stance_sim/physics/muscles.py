"""Millard 2012 damped-equilibrium muscles (fixed-width pennation), vectorised over (B, M).

Per muscle: max isometric force F0 [N], optimal fibre length l_o [m], tendon slack length l_s [m],
pennation at optimal α_o [rad], max contraction velocity v_max [l_o/s], fibre damping β.
Lengths are along the musculotendon path; velocities are lengthening-positive [m/s].

    fibre force  F_M = F0·[ã·f_L(l̂_M)·f_V(v̂_M) + f_PE(l̂_M) + β·v̂_M],  ã = clip(a, 0.01, 1)
    tendon force F_T = F0·f_T(l_T / l_s),  l_T = L − l_M·cos φ,  sin φ = h / l_M,  h = l_o·sin α_o
    equilibrium  F_M·cos φ = F_T

Compliant tendon: the fibre length is advanced by backward Euler, v̂ = (l_M,n − l_M,n−1)/(dt·l_o·v_max),
with the equilibrium solved for l_M,n by vectorised Newton (warm start from the previous velocity,
``newton_iters`` iterations for every entry — 2 by default, which converge every entry of a
stance from the warm start — then safeguarded Newton/bisection only where the residual is still
above tolerance). The fibre is clamped at l_Mmin = max(0.4441·l_o, h / sin φ_max). The update is
unconditionally stable (no step limit from the stiff tendon–fibre mode).
Rigid tendon: l_T ≡ l_s, l_M = sqrt(h² + (L − l_s)²), v_M = L̇·cos φ (closed form, no state).

This module is the readable reference. The plant's compiled tick runs the same solve per
simulation (:func:`stance_sim.physics.kernels.muscle_row_compliant`, same arithmetic and iteration
policy); tests compare the two.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import curves, kernels
from .constants import ACTIVATION_MIN
from stance_sim.errors import ModelError

__all__ = ["MuscleParams", "MillardMuscles", "PHI_MAX", "A_FORCE_MIN"]

PHI_MAX = math.acos(0.1)   #: maximum pennation angle [rad] (84.26°)
A_FORCE_MIN = ACTIVATION_MIN  #: activation floor used by the force model
_MIN_ACTIVE = 0.4441       #: f_L minimum active normalised length (fibre floor)
#: Newton steps of the compliant fibre solve before the convergence check. Measured on the
#: shipped preset standing 150 s (bench/RESULTS.md): from the extrapolated warm start two steps
#: leave no entry for the safeguarded phase and J_stability within 1e-12 of three steps; one
#: step leaves 0.035 entries per physics step above tolerance and moves J by 1e-8.
NEWTON_ITERS = 2


def _as_param(name: str, value, n: int | None) -> np.ndarray:
    arr = np.atleast_1d(np.asarray(value, dtype=float))
    if arr.ndim != 1:
        raise ModelError(f"muscle parameter {name} must be 1-D (M,), got shape {arr.shape}")
    if n is not None and arr.size == 1 and n != 1:
        arr = np.full(n, float(arr[0]))
    if n is not None and arr.size != n:
        raise ModelError(f"muscle parameter {name} has {arr.size} entries, expected {n}")
    if not np.all(np.isfinite(arr)):
        raise ModelError(f"muscle parameter {name} has non-finite entries")
    return arr


@dataclass(frozen=True)
class MuscleParams:
    """Per-muscle Millard parameters, arrays of shape (M,) (scalars are broadcast).

    F0 [N], l_o [m], l_s [m], alpha_o [rad], vmax [l_o/s]; beta (fibre damping, > 0) and
    tendon_strain (tendon strain at F0) are scalars. Derived: h = l_o·sin α_o [m] and
    l_min = max(0.4441·l_o, h / sin φ_max) [m].
    """

    F0: np.ndarray
    l_o: np.ndarray
    l_s: np.ndarray
    alpha_o: np.ndarray
    vmax: np.ndarray
    beta: float = 0.1
    tendon_strain: float = 0.049
    names: tuple[str, ...] | None = None
    h: np.ndarray = field(init=False, repr=False)
    l_min: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        F0 = _as_param("F0", self.F0, None)
        n = F0.size
        values = {"F0": F0}
        for name in ("l_o", "l_s", "alpha_o", "vmax"):
            values[name] = _as_param(name, getattr(self, name), n)
        for name in ("F0", "l_o", "l_s", "vmax"):
            bad = np.flatnonzero(values[name] <= 0.0)
            if bad.size:
                raise ModelError(f"muscle parameter {name} must be > 0 (entries {bad[:5].tolist()})")
        bad = np.flatnonzero((values["alpha_o"] < 0.0) | (values["alpha_o"] >= PHI_MAX))
        if bad.size:
            raise ModelError(f"muscle parameter alpha_o must be in [0, {PHI_MAX:.4f}) rad "
                             f"(entries {bad[:5].tolist()})")
        if not (math.isfinite(self.beta) and self.beta >= 0.001):
            raise ModelError(f"muscle parameter beta (fibre damping) must be >= 0.001 for the "
                             f"damped model, got {self.beta}")
        if not (math.isfinite(self.tendon_strain) and 0.0 < self.tendon_strain < 1.0):
            raise ModelError(f"muscle parameter tendon_strain must be in (0, 1), got {self.tendon_strain}")
        if self.names is not None and len(self.names) != n:
            raise ModelError(f"muscle parameter names has {len(self.names)} entries, expected {n}")
        for name, arr in values.items():
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "beta", float(self.beta))
        object.__setattr__(self, "tendon_strain", float(self.tendon_strain))
        h = values["l_o"] * np.sin(values["alpha_o"])
        l_min = np.maximum(_MIN_ACTIVE * values["l_o"], h / math.sin(PHI_MAX))
        h.setflags(write=False)
        l_min.setflags(write=False)
        object.__setattr__(self, "h", h)
        object.__setattr__(self, "l_min", l_min)

    @classmethod
    def from_arrays(cls, F0, l_o, l_s, alpha_o, vmax=10.0, beta: float = 0.1,
                    tendon_strain: float = 0.049, names=None) -> "MuscleParams":
        """Build from any array-likes (scalars broadcast to the length of F0)."""
        return cls(F0=F0, l_o=l_o, l_s=l_s, alpha_o=alpha_o, vmax=vmax, beta=beta,
                   tendon_strain=tendon_strain, names=None if names is None else tuple(names))

    @property
    def n_muscles(self) -> int:
        return int(self.F0.size)


class MillardMuscles:
    """Batched Millard 2012 muscles: ``n_sims`` simulations × M muscles, fixed step ``dt`` [s].

    State arrays, shape (B, M): ``fiber_length`` [m] (l_M,n), ``fiber_length_prev`` [m] (l_M,n−1),
    ``fiber_velocity`` [m/s] (= (l_M,n − l_M,n−1)/dt, compliant), ``tendon_force`` [N],
    ``pennation`` [rad]. Call :meth:`equilibrate` once, then :meth:`step` every dt.
    """

    def __init__(self, params: MuscleParams, n_sims: int = 1, dt: float = 0.0005,
                 tendon: str = "compliant", tol: float = 1e-8, newton_iters: int = NEWTON_ITERS,
                 max_extra_iters: int = 60):
        if not isinstance(params, MuscleParams):
            raise ModelError(f"params must be a MuscleParams, got {type(params).__name__}")
        if tendon not in ("compliant", "rigid"):
            raise ModelError(f"tendon must be 'compliant' or 'rigid', got {tendon!r}")
        if int(n_sims) < 1:
            raise ModelError(f"n_sims must be >= 1, got {n_sims}")
        if not (math.isfinite(dt) and dt > 0.0):
            raise ModelError(f"dt must be > 0 s, got {dt}")
        if not tol > 0.0:
            raise ModelError(f"tol must be > 0, got {tol}")
        self.params = params
        self.n_sims = int(n_sims)
        self.n_muscles = params.n_muscles
        self.dt = float(dt)
        self.tendon = tendon
        self.tol = float(tol)               # residual tolerance, normalised force (× F0 N)
        self.newton_iters = int(newton_iters)
        self.max_extra_iters = int(max_extra_iters)
        p = params
        # per-muscle constants (M,)
        self._F0 = np.asarray(p.F0)
        self._inv_lo = 1.0 / p.l_o
        self._inv_ls = 1.0 / p.l_s
        self._ls = np.asarray(p.l_s)
        self._h2 = p.h * p.h
        self._h = np.asarray(p.h)
        self._lmin = np.asarray(p.l_min)
        self._inv_vlo = 1.0 / (p.l_o * p.vmax)          # m/s -> v̂
        self._kv = self._inv_vlo / self.dt              # Δl_M [m] -> v̂ over one step
        self._beta = p.beta
        self._fT = curves.tendon_curve(p.tendon_strain)
        self._fPE = curves.fiber_curve()
        self._fL = curves.active_curve(0.0)
        self._fV = curves.velocity_curve()
        shape = (self.n_sims, self.n_muscles)
        self.fiber_length = np.broadcast_to(p.l_o, shape).copy()
        self.fiber_length_prev = self.fiber_length.copy()
        self.fiber_velocity = np.zeros(shape)
        self.tendon_force = np.zeros(shape)
        self.pennation = np.broadcast_to(p.alpha_o, shape).copy()
        self.n_extra_last = 0   #: entries that needed iterations beyond the fixed ones (last step)
        # compiled-kernel inputs: stacked curve tables and per-muscle constants (kernels.MUSCLE_CONST_ROWS)
        self._tab, self._tab_par = kernels.muscle_tables(self._fT, self._fPE, self._fL, self._fV)
        self._const = np.ascontiguousarray(np.stack(
            [self._F0, self._inv_lo, self._inv_ls, self._h2, self._h, self._lmin, self._kv, self._ls,
             self._inv_vlo]))

    # ----------------------------------------------------------------------------------------
    def _check(self, name: str, arr) -> np.ndarray:
        arr = np.asarray(arr, dtype=float)
        shape = (self.n_sims, self.n_muscles)
        if arr.shape != shape:
            try:
                arr = np.broadcast_to(arr, shape)
            except ValueError:
                raise ModelError(f"{name} must have shape {shape}, got {arr.shape}") from None
        return arr

    def _activation(self, a) -> np.ndarray:
        return np.clip(self._check("a", a), A_FORCE_MIN, 1.0)

    # ----------------------------------------------------------------------------------------
    def _residual(self, x, L, ac, xp, kv, c):
        """Backward-Euler (kv > 0) or static (kv = None) equilibrium residual g and dg/dx.

        ``c`` = (inv_lo, inv_ls, h2, beta) broadcastable to x. Normalised by F0.
        """
        inv_lo, inv_ls, h2 = c
        beta = self._beta
        lm = x * inv_lo
        fl, dfl = self._fL.value_slope(lm)
        fpe, dfpe = self._fPE.value_slope(lm)
        s = np.sqrt(x * x - h2)
        cos = s / x
        ft, dft = self._fT.value_slope((L - s) * inv_ls)
        if kv is None:
            fm = ac * fl + fpe
            dfm = (ac * dfl + dfpe) * inv_lo
        else:
            vhat = (x - xp) * kv
            fv, dfv = self._fV.value_slope(vhat)
            afl = ac * fl
            fm = afl * fv + fpe + beta * vhat
            dfm = (ac * dfl * fv + dfpe) * inv_lo + (afl * dfv + beta) * kv
        g = fm * cos - ft
        dg = cos * dfm + fm * h2 / (x * x * s) + dft * inv_ls / cos
        return g, dg

    def _solve(self, x, L, ac, xp, kv, lo, hi, fixed_iters: int):
        """Solve g(x) = 0 on [lo, hi] (g(lo) ≤ 0 ≤ g(hi) unless clamped at lo). Arrays (B, M)."""
        c = (self._inv_lo, self._inv_ls, self._h2)
        for _ in range(fixed_iters):
            g, dg = self._residual(x, L, ac, xp, kv, c)
            x = np.minimum(np.maximum(x - g / dg, lo), hi)
        g, dg = self._residual(x, L, ac, xp, kv, c)
        # converged, or clamped: at the floor with the fibre pushing to be shorter
        bad = (np.abs(g) > self.tol) & ~((x <= lo) & (g > 0.0))
        bad_idx = np.flatnonzero(bad)
        self.n_extra_last = int(bad_idx.size)
        if bad_idx.size == 0:
            return x
        # safeguarded Newton / bisection on the few unconverged entries
        B, M = x.shape
        col = bad_idx % M
        xs = x.ravel()[bad_idx]
        Ls = np.broadcast_to(L, x.shape).ravel()[bad_idx]
        acs = np.broadcast_to(ac, x.shape).ravel()[bad_idx]
        xps = None if xp is None else np.broadcast_to(xp, x.shape).ravel()[bad_idx]
        kvs = None if kv is None else np.broadcast_to(kv, (M,))[col]
        a_lo = np.broadcast_to(lo, x.shape).ravel()[bad_idx].copy()
        a_hi = np.broadcast_to(hi, x.shape).ravel()[bad_idx].copy()
        cs = (self._inv_lo[col], self._inv_ls[col], self._h2[col])
        gs = g.ravel()[bad_idx]
        dgs = dg.ravel()[bad_idx]
        floor = a_lo.copy()
        step_old = a_hi - a_lo
        active = np.ones(bad_idx.size, dtype=bool)   # each entry stops at its own convergence
        for _ in range(self.max_extra_iters):
            pos = gs > 0.0
            a_hi = np.where(active & pos, xs, a_hi)
            a_lo = np.where(active & ~pos, xs, a_lo)
            dx = gs / dgs
            xn = xs - dx
            # Newton only when it stays inside the bracket and at least halves the step size
            # (otherwise bisect): guards against Newton cycles on the curved f_V.
            ok = (xn > a_lo) & (xn < a_hi) & (np.abs(dx) < 0.5 * np.abs(step_old)) & np.isfinite(xn)
            mid = 0.5 * (a_lo + a_hi)
            xn = np.where(ok, xn, mid)
            step_old = np.where(active, np.where(ok, dx, a_hi - a_lo), step_old)
            xs = np.where(active, xn, xs)
            g_new, dg_new = self._residual(xs, Ls, acs, xps, kvs, cs)
            gs = np.where(active, g_new, gs)
            dgs = np.where(active, dg_new, dgs)
            done = (np.abs(gs) <= self.tol) | ((a_hi - a_lo) <= 1e-15 * a_hi)
            done |= (xs <= floor * (1.0 + 1e-14)) & (gs > 0.0)
            active &= ~done
            if not active.any():
                break
        # clamped entries: exactly at the floor
        xs = np.where((gs > 0.0) & (xs <= floor * (1.0 + 1e-12)), floor, xs)
        out = x.copy()
        out.ravel()[bad_idx] = xs
        return out

    def _finish(self, x, L) -> None:
        s = np.sqrt(x * x - self._h2)
        ft = self._fT.value((L - s) * self._inv_ls)
        np.maximum(ft, 0.0, out=ft)   # table round-off near the slack point
        np.multiply(ft, self._F0, out=self.tendon_force)
        self.pennation[...] = np.arctan2(self._h, s)

    # ----------------------------------------------------------------------------------------
    def equilibrate(self, L, a) -> np.ndarray:
        """Static equilibrium (v = 0) at MT lengths L [m] (B, M) and activations a (B, M).

        Sets fibre length (also as the previous one), zero fibre velocity, tendon force and
        pennation; returns the tendon force F_T [N] (B, M). Newton from l_T = 1.01·l_s,
        safeguarded by bisection on [l_Mmin, sqrt(L² + h²)] (converges to 1e-8·F0 or clamps).
        """
        L = self._check("L", L)
        ac = self._activation(a)
        if self.tendon == "rigid":
            self._rigid(L, np.zeros_like(L), ac)
            self.fiber_length_prev[...] = self.fiber_length
            self.fiber_velocity[...] = 0.0
            return self.tendon_force
        lo = np.broadcast_to(self._lmin, L.shape)
        hi = np.maximum(np.sqrt(L * L + self._h2), lo)
        x0 = np.sqrt(np.maximum(L - 1.01 * self._ls, 0.0) ** 2 + self._h2)
        x0 = np.minimum(np.maximum(x0, lo), hi)
        x = self._solve(x0, L, ac, None, None, lo, hi, fixed_iters=6)
        self.fiber_length[...] = x
        self.fiber_length_prev[...] = x
        self.fiber_velocity[...] = 0.0
        self._finish(x, L)
        return self.tendon_force

    def step(self, L, Ldot, a) -> np.ndarray:
        """Advance the fibres by one dt to MT length L [m] (B, M) at activation a; returns F_T [N].

        Compliant: backward Euler in l_M (``Ldot`` [m/s] is not needed and only checked for
        shape). Rigid: closed form using L and L̇. Updates the state arrays in place.
        """
        L = self._check("L", L)
        ac = self._activation(a)
        if self.tendon == "rigid":
            self._rigid(L, self._check("Ldot", Ldot), ac)
            return self.tendon_force
        xp = self.fiber_length
        lo = np.broadcast_to(self._lmin, L.shape)
        hi = np.maximum(np.sqrt(L * L + self._h2), xp)
        x0 = np.minimum(np.maximum(2.0 * xp - self.fiber_length_prev, lo), hi)
        x = self._solve(x0, L, ac, xp, self._kv, lo, hi, fixed_iters=self.newton_iters)
        self.fiber_length_prev = xp
        self.fiber_length = x
        np.multiply(x - xp, 1.0 / self.dt, out=self.fiber_velocity)
        self._finish(x, L)
        return self.tendon_force

    # ----------------------------------------------------------------------------------------
    def _rigid(self, L, Ldot, ac) -> None:
        """Rigid tendon: closed-form fibre state and force (buckled below l_Mmin: v = 0, f_V = 1)."""
        along = np.maximum(L - self._ls, 0.0)
        x_raw = np.sqrt(along * along + self._h2)
        x = np.maximum(x_raw, self._lmin)
        s = np.sqrt(x * x - self._h2)
        cos = s / x
        v = Ldot * cos
        clamped = (x_raw < self._lmin) | ((x_raw <= self._lmin) & (v <= 0.0))
        v = np.where(clamped, 0.0, v)
        vhat = v * self._inv_vlo
        lm = x * self._inv_lo
        fl = self._fL.value(lm)
        fpe = self._fPE.value(lm)
        fv = self._fV.value(vhat)
        fm = ac * fl * fv + fpe + self._beta * vhat
        self.fiber_length_prev = self.fiber_length
        self.fiber_length = x
        self.fiber_velocity = v
        np.multiply(np.maximum(fm * cos, 0.0), self._F0, out=self.tendon_force)
        self.pennation[...] = np.arctan2(self._h, s)

    # ----------------------------------------------------------------------------------------
    def fiber_force_along_tendon(self, L, a) -> np.ndarray:
        """Fibre force projected on the tendon [N] for the current state (diagnostic)."""
        L = self._check("L", L)
        ac = self._activation(a)
        x = self.fiber_length
        s = np.sqrt(x * x - self._h2)
        vhat = self.fiber_velocity * self._inv_vlo
        lm = x * self._inv_lo
        fm = ac * self._fL.value(lm) * self._fV.value(vhat) + self._fPE.value(lm) + self._beta * vhat
        return self._F0 * fm * s / x
