"""Compiled (numba) kernels for the per-physics-step work of the plant, and the backend switch.

Each kernel repeats, entry by entry and in the same operation order, the arithmetic of the numpy
reference in :mod:`stance_sim.muscles`, :mod:`stance_sim.contact` and :mod:`stance_sim.activation`
(compiled with ``fastmath=False``: IEEE semantics, no reassociation, no fused multiply–add), so the
two backends agree to round-off; along plant trajectories they agree bit for bit (only a libm
``exp`` or a summation order, as in the foot wrenches, may differ from numpy's by an ulp).
Differences to the numpy code, both outside the model's range: a curve argument more than
2^63 table intervals above the domain uses the last interval (numpy's integer cast wraps to
interval 0), and a non-finite sphere force of one foot does not leak into the other foot's
wrench. The kernels are serial (no ``parallel=True``):
the same inputs give the same bits on every run and for every thread count.

Backends: ``'numba'`` (default when numba imports) or ``'numpy'`` (the reference). The environment
variable ``STANCE_BACKEND`` overrides the default; an explicit ``backend=`` argument overrides both.
Kernels compile on first call (``cache=True``: later processes load them from ``__pycache__``).

Units: SI (m, m/s, N, s); world frame x anterior, y left, z up (ground z = 0).
"""
from __future__ import annotations

import os
import warnings

import numpy as np

from .errors import ModelError

__all__ = ["NUMBA_AVAILABLE", "BACKENDS", "select_backend", "readonly", "curve_pack",
           "muscle_tables", "MUSCLE_CONST_ROWS", "muscle_step_compliant", "activation_step_rows",
           "activation_step_flat", "contact_fused", "sphere_forces_kernel", "foot_wrenches_kernel",
           "diverged_rows"]

BACKENDS = ("numba", "numpy")
_BLOCK = 32   #: entries per block in the muscle kernel's Newton sweep

try:  # numba is optional: without it every caller runs the numpy reference
    import numba as _numba

    NUMBA_AVAILABLE = True
    _jit = _numba.njit(cache=True, fastmath=False, error_model="numpy", nogil=True)
except Exception:  # pragma: no cover - depends on the environment
    _numba = None
    NUMBA_AVAILABLE = False

    def _jit(fn):  # the kernels stay importable (as slow pure Python) but are not selected
        return fn


def select_backend(backend: str | None = None) -> str:
    """Resolve a backend name: explicit argument, else ``$STANCE_BACKEND``, else numba if importable.

    Raises ModelError for an unknown name or an explicit ``'numba'`` when numba cannot be imported;
    ``STANCE_BACKEND=numba`` without numba falls back to ``'numpy'`` with a RuntimeWarning.
    """
    if backend is None:
        env = os.environ.get("STANCE_BACKEND", "").strip().lower()
        if env:
            if env not in BACKENDS:
                raise ModelError(f"STANCE_BACKEND must be one of {BACKENDS}, got {env!r}")
            if env == "numba" and not NUMBA_AVAILABLE:
                warnings.warn("STANCE_BACKEND=numba but numba cannot be imported; using numpy",
                              RuntimeWarning, stacklevel=2)
                return "numpy"
            return env
        return "numba" if NUMBA_AVAILABLE else "numpy"
    if backend not in BACKENDS:
        raise ModelError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "numba" and not NUMBA_AVAILABLE:
        raise ModelError("backend 'numba' requested but numba cannot be imported "
                         "(pip install numba, or use backend='numpy')")
    return backend


def readonly(arr, dtype=float) -> np.ndarray:
    """C-contiguous read-only view (copy only if needed) so every caller hits one compiled signature."""
    if type(arr) is np.ndarray and arr.dtype == dtype and arr.flags.c_contiguous:
        if not arr.flags.writeable:
            return arr
        out = arr.view()
    else:
        out = np.ascontiguousarray(arr, dtype=dtype).view()
    out.flags.writeable = False
    return out


def curve_pack(table) -> tuple[np.ndarray, np.ndarray]:
    """A :class:`stance_sim.curves.CurveTable` as kernel input: coefficients (n+1, 7), (x_start, 1/hx, i_max)."""
    coef = np.ascontiguousarray(np.column_stack(table._cols))
    par = np.array([table._x_start, table.inv_hx, float(table._i_max)])
    return coef, par


# ------------------------------------------------------------------------------------------------
# scalar helpers (numpy's NaN-propagating minimum/maximum, Hermite table lookup)
# ------------------------------------------------------------------------------------------------
@_jit
def _fmax(a, b):
    """np.maximum for two floats (NaN if either is NaN)."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


@_jit
def _fmin(a, b):
    """np.minimum for two floats (NaN if either is NaN)."""
    if a != a or b != b:
        return a + b
    return a if a <= b else b


@_jit
def _value(tab, par, k, x):
    """Value of table k of the stacked tables ``tab`` (K, n, 8) at x (CurveTable.value)."""
    s = (x - par[k, 0]) * par[k, 1]
    if s >= 0.0:
        i = int(par[k, 2]) if s >= par[k, 2] else int(s)
    else:
        i = 0
    t = s - i
    return tab[k, i, 0] + t * (tab[k, i, 1] + t * (tab[k, i, 2] + t * tab[k, i, 3]))


@_jit
def _value_slope(tab, par, k, x):
    """Value and slope of table k at x (CurveTable.value_slope); NaN → interval 0, NaN propagates."""
    s = (x - par[k, 0]) * par[k, 1]
    if s >= 0.0:
        i = int(par[k, 2]) if s >= par[k, 2] else int(s)
    else:
        i = 0
    t = s - i
    v = tab[k, i, 0] + t * (tab[k, i, 1] + t * (tab[k, i, 2] + t * tab[k, i, 3]))
    d = tab[k, i, 4] + t * (tab[k, i, 5] + t * tab[k, i, 6])
    return v, d


@_jit
def _residual(tab, par, x, ac, L, xp, inv_lo, inv_ls, h2, kv, beta):
    """Backward-Euler fibre residual g(x) (normalised force) and dg/dx (1/m) for one muscle
    (MillardMuscles._residual): fibre length x [m], activation ac, MT length L [m], previous
    fibre length xp [m]; inv_lo = 1/l_o, inv_ls = 1/l_s, h2 = (l_o sin α_o)², kv = 1/(l_o v_max dt)."""
    lm = x * inv_lo
    fl, dfl = _value_slope(tab, par, _L, lm)
    fpe, dfpe = _value_slope(tab, par, _PE, lm)
    s = np.sqrt(x * x - h2)
    cos = s / x
    ft, dft = _value_slope(tab, par, _T, (L - s) * inv_ls)
    vhat = (x - xp) * kv
    fv, dfv = _value_slope(tab, par, _V, vhat)
    afl = ac * fl
    fm = afl * fv + fpe + beta * vhat
    dfm = (ac * dfl * fv + dfpe) * inv_lo + (afl * dfv + beta) * kv
    g = fm * cos - ft
    dg = cos * dfm + fm * h2 / (x * x * s) + dft * inv_ls / cos
    return g, dg


def muscle_tables(fT, fPE, fL, fV) -> tuple[np.ndarray, np.ndarray]:
    """Stack the tendon, passive, active and velocity CurveTables: (4, n, 8) coefficients, (4, 3) params."""
    packs = [curve_pack(t) for t in (fT, fPE, fL, fV)]
    n = max(c.shape[0] for c, _ in packs)
    # rows padded to 8 doubles on a 64-byte boundary: one cache line per lookup
    raw = np.zeros(4 * n * 8 + 8)
    off = (-raw.ctypes.data % 64) // 8
    tab = raw[off: off + 4 * n * 8].reshape(4, n, 8)
    for k, (c, _) in enumerate(packs):
        tab[k, : c.shape[0], :7] = c
    return tab, np.stack([p for _, p in packs])


# table indices in the stacked muscle tables
_T, _PE, _L, _V = 0, 1, 2, 3
# rows of the per-muscle constant array (7, M)
MUSCLE_CONST_ROWS = ("F0", "inv_lo", "inv_ls", "h2", "h", "l_min", "kv")


# ------------------------------------------------------------------------------------------------
# muscles (MillardMuscles.step, compliant tendon)
# ------------------------------------------------------------------------------------------------
@_jit
def muscle_step_compliant(L, a, xp, xpp, cm, tab, par, beta, inv_dt, a_min, tol, fixed_iters,
                          max_extra, x_out, ft_out, vel_out, pen_out):
    """One backward-Euler fibre step of B×M compliant Millard muscles; returns the extra-iteration count.

    L (B,M) MT length m; a (B,M) activation (clipped to [a_min, 1] here); xp, xpp (B,M) fibre
    length at the last two steps m; cm (7, M) per-muscle constants in the order
    ``MUSCLE_CONST_ROWS`` (F0 N, 1/l_o, 1/l_s, h² m², h m, l_Mmin m, kv = 1/(l_o·v_max·dt) 1/m);
    tab, par the stacked curve tables of :func:`muscle_tables`; inv_dt 1/s. Writes fibre length
    x_out m, tendon force ft_out N, fibre velocity vel_out m/s and s = l_M·cos φ m into pen_out
    (all (B,M); the caller sets the pennation φ = atan2(h, s) rad). Same iteration policy and arithmetic as the numpy reference: ``fixed_iters`` clipped
    Newton steps for every entry, then, for the entries whose residual is still above ``tol``
    (and not clamped at the floor), safeguarded Newton/bisection iterated together until all of
    them are done or ``max_extra`` iterations. (The residual g, dg/dx of
    MillardMuscles._residual is written out in both phases: a helper taking the table arrays
    would not be inlined cheaply.)
    """
    B, M = L.shape
    n = B * M
    bad = np.empty(n, dtype=np.int64)
    bg = np.empty(n)
    bdg = np.empty(n)
    nbad = 0
    # Entries are processed in blocks with the Newton iteration as the outer loop, so that the
    # residuals of independent entries overlap in the CPU pipeline.
    blk = _BLOCK
    xb = np.empty(blk)
    hib = np.empty(blk)
    acb = np.empty(blk)
    for e0 in range(0, n, blk):
        e1 = min(e0 + blk, n)
        b0 = e0 // M
        j0 = e0 - b0 * M
        b = b0
        j = j0
        for e in range(e0, e1):
            ac = a[b, j]
            if ac < a_min:
                ac = a_min
            elif ac > 1.0:
                ac = 1.0
            Lb = L[b, j]
            xo = xp[b, j]
            hi = _fmax(np.sqrt(Lb * Lb + cm[3, j]), xo)
            xb[e - e0] = _fmin(_fmax(2.0 * xo - xpp[b, j], cm[5, j]), hi)
            hib[e - e0] = hi
            acb[e - e0] = ac
            j += 1
            if j == M:
                j = 0
                b += 1
        for it in range(fixed_iters + 1):
            b = b0
            j = j0
            for e in range(e0, e1):
                x = xb[e - e0]
                ac = acb[e - e0]
                inv_lo = cm[1, j]
                inv_ls = cm[2, j]
                h2 = cm[3, j]
                kv = cm[6, j]
                g, dg = _residual(tab, par, x, ac, L[b, j], xp[b, j], inv_lo, inv_ls, h2, kv, beta)
                if it < fixed_iters:
                    xb[e - e0] = _fmin(_fmax(x - g / dg, cm[5, j]), hib[e - e0])
                else:
                    x_out[b, j] = x
                    if np.abs(g) > tol and not (x <= cm[5, j] and g > 0.0):
                        bad[nbad] = e
                        bg[nbad] = g
                        bdg[nbad] = dg
                        nbad += 1
                j += 1
                if j == M:
                    j = 0
                    b += 1
    if nbad > 0:
        xs = np.empty(nbad)
        a_lo = np.empty(nbad)
        a_hi = np.empty(nbad)
        step_old = np.empty(nbad)
        acs = np.empty(nbad)
        for q in range(nbad):
            k = bad[q]
            b = k // M
            j = k - b * M
            xs[q] = x_out[b, j]
            lo = cm[5, j]
            hi = _fmax(np.sqrt(L[b, j] * L[b, j] + cm[3, j]), xp[b, j])
            a_lo[q] = lo
            a_hi[q] = hi
            step_old[q] = hi - lo
            ac = a[b, j]
            if ac < a_min:
                ac = a_min
            elif ac > 1.0:
                ac = 1.0
            acs[q] = ac
        for _ in range(max_extra):
            all_done = True
            for q in range(nbad):
                k = bad[q]
                b = k // M
                j = k - b * M
                gs = bg[q]
                xq = xs[q]
                if gs > 0.0:
                    a_hi[q] = xq
                else:
                    a_lo[q] = xq
                dx = gs / bdg[q]
                xn = xq - dx
                ok = (xn > a_lo[q]) and (xn < a_hi[q]) and (np.abs(dx) < 0.5 * np.abs(step_old[q])) \
                    and np.isfinite(xn)
                if ok:
                    step_old[q] = dx
                else:
                    xn = 0.5 * (a_lo[q] + a_hi[q])
                    step_old[q] = a_hi[q] - a_lo[q]
                xs[q] = xn
                x = xn
                ac = acs[q]
                inv_lo = cm[1, j]
                inv_ls = cm[2, j]
                h2 = cm[3, j]
                kv = cm[6, j]
                g, dg = _residual(tab, par, x, ac, L[b, j], xp[b, j], inv_lo, inv_ls, h2, kv, beta)
                bg[q] = g
                bdg[q] = dg
                done = (np.abs(g) <= tol) or ((a_hi[q] - a_lo[q]) <= 1e-15 * a_hi[q])
                if not done:
                    done = (xn <= cm[5, j] * (1.0 + 1e-14)) and (g > 0.0)
                if not done:
                    all_done = False
            if all_done:
                break
        for q in range(nbad):
            k = bad[q]
            b = k // M
            j = k - b * M
            floor = cm[5, j]
            xq = xs[q]
            if bg[q] > 0.0 and xq <= floor * (1.0 + 1e-12):
                xq = floor
            x_out[b, j] = xq
    for b in range(B):
        for j in range(M):
            x = x_out[b, j]
            vel_out[b, j] = (x - xp[b, j]) * inv_dt
            s = np.sqrt(x * x - cm[3, j])
            ft = _value(tab, par, _T, (L[b, j] - s) * cm[2, j])
            ft = _fmax(ft, 0.0)
            ft_out[b, j] = ft * cm[0, j]
            pen_out[b, j] = s   # the caller turns this into atan2(h, s) (numpy's vectorised atan2)
    return nbad


# ------------------------------------------------------------------------------------------------
# activation (activation_step, exponential midpoint)
# ------------------------------------------------------------------------------------------------
@_jit
def _act1(a, u, dt, t_act, t_dact, a_min):
    if a < a_min:
        a = a_min
    elif a > 1.0:
        a = 1.0
    if u < a_min:
        u = a_min
    elif u > 1.0:
        u = 1.0
    act = u > a
    diff = a - u
    if act:
        tau1 = t_act * (0.5 + 1.5 * a)
    else:
        tau1 = t_dact / (0.5 + 1.5 * a)
    a_half = u + diff * np.exp(-0.5 * dt / tau1)
    if act:
        tau2 = t_act * (0.5 + 1.5 * a_half)
    else:
        tau2 = t_dact / (0.5 + 1.5 * a_half)
    return u + diff * np.exp(-dt / tau2)


@_jit
def activation_step_flat(a, u, dt, t_act, t_dact, a_min, out):
    """activation_step on 1-D arrays a, u (n,) → out (n,) (dimensionless, dt and time constants s)."""
    for i in range(a.shape[0]):
        out[i] = _act1(a[i], u[i], dt, t_act, t_dact, a_min)


@_jit
def activation_step_rows(a, u, dt, t_act, t_dact, a_min, running, out):
    """activation_step on (B,M) rows where ``running`` (B,) is True; other rows copy ``a`` unchanged."""
    B, M = a.shape
    for b in range(B):
        if running[b]:
            for j in range(M):
                out[b, j] = _act1(a[b, j], u[b, j], dt, t_act, t_dact, a_min)
        else:
            for j in range(M):
                out[b, j] = a[b, j]


# ------------------------------------------------------------------------------------------------
# contact (sphere_forces + foot_wrenches, point velocities from cvel / subtree_com)
# ------------------------------------------------------------------------------------------------
@_jit
def _sphere(cx, cy, cz, vx, vy, vz, r, k, c15, mu_d, mu_s, mu_v, v_t):
    """One sphere: force (fx, fy, fz) N and contact point (px, py, pz) m (contact.sphere_forces)."""
    h = r - cz
    pz = cz - (r - 0.5 * h)
    hdot = -vz
    hp = _fmax(h, 0.0)
    f = k * (hp * np.sqrt(hp)) * (1.0 + c15 * hdot)
    if h > 0.0:
        fn = _fmax(f, 0.0)
    else:
        fn = 0.0
    fn = _fmax(fn, 0.0)
    slip = np.sqrt(vx * vx + vy * vy + 0.0 * 0.0)
    x = slip / v_t
    g = (mu_d + 2.0 * (mu_s - mu_d) / (1.0 + x * x)) / _fmax(slip, v_t) + mu_v
    m = -(fn * g)
    return m * vx, m * vy, m * 0.0 + fn, cx, cy, pz


@_jit
def sphere_forces_kernel(centers, vel, radii, k, c15, mu_d, mu_s, mu_v, v_t, force_out, point_out):
    """contact.sphere_forces for centres and point velocities (B,S,3); writes force and point (B,S,3)."""
    B, S, _ = centers.shape
    for b in range(B):
        for s in range(S):
            fx, fy, fz, px, py, pz = _sphere(centers[b, s, 0], centers[b, s, 1], centers[b, s, 2],
                                             vel[b, s, 0], vel[b, s, 1], vel[b, s, 2],
                                             radii[s], k[s], c15, mu_d, mu_s, mu_v, v_t)
            force_out[b, s, 0] = fx
            force_out[b, s, 1] = fy
            force_out[b, s, 2] = fz
            point_out[b, s, 0] = px
            point_out[b, s, 1] = py
            point_out[b, s, 2] = pz


@_jit
def foot_wrenches_kernel(force, point, com, idx, out):
    """contact.foot_wrenches: per-foot [force, torque about the foot CoM] (B,F,6) from (B,S,3) inputs."""
    B, S, _ = force.shape
    F = com.shape[1]
    for b in range(B):
        for f in range(F):
            for c in range(6):
                out[b, f, c] = 0.0
        for s in range(S):
            f = idx[s]
            fx = force[b, s, 0]
            fy = force[b, s, 1]
            fz = force[b, s, 2]
            rx = point[b, s, 0] - com[b, f, 0]
            ry = point[b, s, 1] - com[b, f, 1]
            rz = point[b, s, 2] - com[b, f, 2]
            out[b, f, 0] += fx
            out[b, f, 1] += fy
            out[b, f, 2] += fz
            out[b, f, 3] += ry * fz - rz * fy
            out[b, f, 4] += rz * fx - rx * fz
            out[b, f, 5] += rx * fy - ry * fx


@_jit
def contact_fused(site_xpos, cvel, subtree_com, xipos, site_ids, body_ids, root_ids, radii, k, c15,
                  mu_d, mu_s, mu_v, v_t, foot_idx, foot_body_ids, force_out, point_out, wrench_out):
    """Plant contact in one pass: sphere forces/points (B,S,3) and foot wrenches (B,F,6), world frame.

    Reads MuJoCo's site_xpos (B,nsite,3), cvel (B,nbody,6) [angular, linear at the root subtree
    CoM], subtree_com and xipos (B,nbody,3). The contact point velocity is v + ω × (p − c_root)
    (Plant._point_velocity); the wrench torque is about each foot body's CoM (xipos).
    """
    B = site_xpos.shape[0]
    S = site_ids.shape[0]
    F = foot_body_ids.shape[0]
    for b in range(B):
        for f in range(F):
            for c in range(6):
                wrench_out[b, f, c] = 0.0
        for s in range(S):
            st = site_ids[s]
            bd = body_ids[s]
            rt = root_ids[s]
            r = radii[s]
            cx = site_xpos[b, st, 0]
            cy = site_xpos[b, st, 1]
            cz = site_xpos[b, st, 2]
            h = r - cz
            pz = cz - (r - 0.5 * h)
            wx = cvel[b, bd, 0]
            wy = cvel[b, bd, 1]
            wz = cvel[b, bd, 2]
            dx = cx - subtree_com[b, rt, 0]
            dy = cy - subtree_com[b, rt, 1]
            dz = pz - subtree_com[b, rt, 2]
            vx = cvel[b, bd, 3] + (wy * dz - wz * dy)
            vy = cvel[b, bd, 4] + (wz * dx - wx * dz)
            vz = cvel[b, bd, 5] + (wx * dy - wy * dx)
            fx, fy, fz, px, py, pz = _sphere(cx, cy, cz, vx, vy, vz, r, k[s], c15, mu_d, mu_s, mu_v, v_t)
            force_out[b, s, 0] = fx
            force_out[b, s, 1] = fy
            force_out[b, s, 2] = fz
            point_out[b, s, 0] = px
            point_out[b, s, 1] = py
            point_out[b, s, 2] = pz
            f = foot_idx[s]
            fb = foot_body_ids[f]
            rx = px - xipos[b, fb, 0]
            ry = py - xipos[b, fb, 1]
            rz = pz - xipos[b, fb, 2]
            wrench_out[b, f, 0] += fx
            wrench_out[b, f, 1] += fy
            wrench_out[b, f, 2] += fz
            wrench_out[b, f, 3] += ry * fz - rz * fy
            wrench_out[b, f, 4] += rz * fx - rx * fz
            wrench_out[b, f, 5] += rx * fy - ry * fx


# ------------------------------------------------------------------------------------------------
# plant divergence check
# ------------------------------------------------------------------------------------------------
@_jit
def diverged_rows(qpos, qvel, tendon_force, ids, speed_limit, out):
    """out[k] = row ids[k] has a non-finite qpos/qvel/tendon force or a |qvel| above speed_limit."""
    for k in range(ids.shape[0]):
        i = ids[k]
        bad = False
        for c in range(qpos.shape[1]):
            if not np.isfinite(qpos[i, c]):
                bad = True
        for c in range(qvel.shape[1]):
            v = qvel[i, c]
            if not np.isfinite(v) or np.abs(v) > speed_limit:
                bad = True
        for c in range(tendon_force.shape[1]):
            if not np.isfinite(tendon_force[i, c]):
                bad = True
        out[k] = bad
