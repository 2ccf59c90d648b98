"""Compiled (numba) physics of one simulation: muscles, activation, feet, limit forces, events.

Each function works on the arrays of ONE simulation (one row of the plant's (B, ...) state), so
that :mod:`stance_sim.tick` can run a whole control tick — or a whole episode — of a simulation
inside compiled code, and any split of the simulations over threads gives the same bits. Every
kernel repeats, entry by entry and in the same operation order, the arithmetic of the numpy
reference (:mod:`stance_sim.muscles`, :mod:`stance_sim.activation`, :mod:`stance_sim.contact`,
:mod:`stance_sim.limits`); compiled with ``fastmath=False`` (IEEE semantics, no reassociation, no
fused multiply–add) the two agree to round-off (a libm ``exp``/``atan2`` may differ by an ulp).
Differences to the numpy code, both outside the model's range: a curve argument more than 2^63
table intervals above the domain uses the last interval (numpy's integer cast wraps to interval
0), and a non-finite sphere force of one foot does not leak into the other foot's wrench.

Units: SI (m, m/s, N, s); world frame x anterior, y left, z up (ground z = 0).

Kernels compile on first call (``cache=True``: later processes load them from ``__pycache__``).
Without numba this module still imports (the functions stay plain Python) and ``NUMBA_AVAILABLE``
is False: the plant then runs its numpy reference backend.
"""
from __future__ import annotations

import numpy as np

__all__ = ["NUMBA_AVAILABLE", "jit", "curve_pack", "muscle_tables", "MUSCLE_CONST_ROWS",
           "muscle_row_compliant", "muscle_row_rigid", "muscle_equilibrium_row", "activation_row",
           "contact_row", "limit_torques_row", "row_diverged", "stability_increment"]

try:  # numba is optional: without it every caller runs the numpy reference
    import numba as _numba

    NUMBA_AVAILABLE = True
    jit = _numba.njit(cache=True, fastmath=False, error_model="numpy", nogil=True)
except Exception:  # pragma: no cover - depends on the environment
    _numba = None
    NUMBA_AVAILABLE = False

    def jit(fn):  # the kernels stay importable (as slow pure Python) but are not selected
        return fn


def curve_pack(table) -> tuple[np.ndarray, np.ndarray]:
    """A :class:`stance_sim.curves.CurveTable` as kernel input: coefficients (n+1, 7), (x_start, 1/hx, i_max)."""
    coef = np.ascontiguousarray(np.column_stack(table._cols))
    par = np.array([table._x_start, table.inv_hx, float(table._i_max)])
    return coef, par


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
#: rows of the per-muscle constant array (9, M)
MUSCLE_CONST_ROWS = ("F0", "inv_lo", "inv_ls", "h2", "h", "l_min", "kv", "l_s", "inv_vlo")


# ------------------------------------------------------------------------------------------------
# scalar helpers (numpy's NaN-propagating minimum/maximum, Hermite table lookup)
# ------------------------------------------------------------------------------------------------
@jit
def _fmax(a, b):
    """np.maximum for two floats (NaN if either is NaN)."""
    if a != a or b != b:
        return a + b
    return a if a >= b else b


@jit
def _fmin(a, b):
    """np.minimum for two floats (NaN if either is NaN)."""
    if a != a or b != b:
        return a + b
    return a if a <= b else b


@jit
def _clip(x, lo, hi):
    """np.clip(x, lo, hi) for a float."""
    return _fmin(_fmax(x, lo), hi)


@jit
def _locate(par, k, x):
    s = (x - par[k, 0]) * par[k, 1]
    if s >= 0.0:
        i = int(par[k, 2]) if s >= par[k, 2] else int(s)
    else:
        i = 0   # NaN lands here too; the NaN then propagates through t
    return i, s - i


@jit
def _value(tab, par, k, x):
    """Value of table k of the stacked tables ``tab`` (K, n, 8) at x (CurveTable.value)."""
    i, t = _locate(par, k, x)
    return tab[k, i, 0] + t * (tab[k, i, 1] + t * (tab[k, i, 2] + t * tab[k, i, 3]))


@jit
def _value_slope(tab, par, k, x):
    """Value and slope of table k at x (CurveTable.value_slope)."""
    i, t = _locate(par, k, x)
    v = tab[k, i, 0] + t * (tab[k, i, 1] + t * (tab[k, i, 2] + t * tab[k, i, 3]))
    d = tab[k, i, 4] + t * (tab[k, i, 5] + t * tab[k, i, 6])
    return v, d


# ------------------------------------------------------------------------------------------------
# muscles (MillardMuscles: damped equilibrium, backward Euler, compliant or rigid tendon)
# ------------------------------------------------------------------------------------------------
@jit
def _residual(tab, par, x, ac, L, xp, inv_lo, inv_ls, h2, kv, beta, dynamic):
    """Fibre equilibrium residual g(x) (normalised force) and dg/dx (1/m) of one muscle
    (MillardMuscles._residual): backward Euler when ``dynamic`` (v̂ = (x − xp)·kv), else static."""
    lm = x * inv_lo
    fl, dfl = _value_slope(tab, par, _L, lm)
    fpe, dfpe = _value_slope(tab, par, _PE, lm)
    s = np.sqrt(x * x - h2)
    cos = s / x
    ft, dft = _value_slope(tab, par, _T, (L - s) * inv_ls)
    if dynamic:
        vhat = (x - xp) * kv
        fv, dfv = _value_slope(tab, par, _V, vhat)
        afl = ac * fl
        fm = afl * fv + fpe + beta * vhat
        dfm = (ac * dfl * fv + dfpe) * inv_lo + (afl * dfv + beta) * kv
    else:
        fm = ac * fl + fpe
        dfm = (ac * dfl + dfpe) * inv_lo
    g = fm * cos - ft
    dg = cos * dfm + fm * h2 / (x * x * s) + dft * inv_ls / cos
    return g, dg


@jit
def _solve(tab, par, x, ac, L, xp, j, cm, beta, lo, hi, tol, fixed_iters, max_extra, dynamic):
    """MillardMuscles._solve for one entry: ``fixed_iters`` clipped Newton steps, then — if the
    residual is above ``tol`` and the fibre is not clamped at the floor — safeguarded
    Newton/bisection on the bracket [lo, hi] for at most ``max_extra`` iterations.
    Returns (x, 1 if the safeguarded phase ran else 0)."""
    inv_lo = cm[1, j]
    inv_ls = cm[2, j]
    h2 = cm[3, j]
    kv = cm[6, j]
    for _ in range(fixed_iters):
        g, dg = _residual(tab, par, x, ac, L, xp, inv_lo, inv_ls, h2, kv, beta, dynamic)
        x = _fmin(_fmax(x - g / dg, lo), hi)
    g, dg = _residual(tab, par, x, ac, L, xp, inv_lo, inv_ls, h2, kv, beta, dynamic)
    if not (np.abs(g) > tol) or (x <= lo and g > 0.0):
        return x, 0
    a_lo = lo
    a_hi = hi
    floor = lo
    step_old = a_hi - a_lo
    for _ in range(max_extra):
        if g > 0.0:
            a_hi = x
        else:
            a_lo = x
        dx = g / dg
        xn = x - dx
        # Newton only when it stays inside the bracket and at least halves the step size
        # (otherwise bisect): guards against Newton cycles on the curved f_V.
        if (xn > a_lo) and (xn < a_hi) and (np.abs(dx) < 0.5 * np.abs(step_old)) and np.isfinite(xn):
            step_old = dx
        else:
            xn = 0.5 * (a_lo + a_hi)
            step_old = a_hi - a_lo
        x = xn
        g, dg = _residual(tab, par, x, ac, L, xp, inv_lo, inv_ls, h2, kv, beta, dynamic)
        if (np.abs(g) <= tol) or ((a_hi - a_lo) <= 1e-15 * a_hi) or ((x <= floor * (1.0 + 1e-14)) and (g > 0.0)):
            break
    if g > 0.0 and x <= floor * (1.0 + 1e-12):   # clamped: exactly at the floor
        x = floor
    return x, 1


@jit
def _tendon_force(tab, par, cm, j, x, L):
    """F_T (N) of muscle j at fibre length x and MT length L (table round-off clipped at 0)."""
    s = np.sqrt(x * x - cm[3, j])
    ft = _value(tab, par, _T, (L - s) * cm[2, j])
    return _fmax(ft, 0.0) * cm[0, j]


@jit
def muscle_row_compliant(L, a, xp, xpp, cm, tab, par, beta, inv_dt, a_min, tol, fixed_iters,
                         max_extra, x_out, ft_out, vel_out):
    """One backward-Euler fibre step of the M compliant muscles of one simulation.

    L (M,) MT length m; a (M,) activation (clipped to [a_min, 1]); xp, xpp (M,) fibre length at
    the last two steps m; cm (9, M) per-muscle constants (``MUSCLE_CONST_ROWS``); tab, par the
    stacked curve tables of :func:`muscle_tables`; inv_dt 1/s. Writes fibre length x_out m,
    tendon force ft_out N and fibre velocity vel_out m/s; returns how many entries needed the
    safeguarded phase. Warm start: linear extrapolation 2·xp − xpp, clipped to the bracket.
    The Newton sweeps run over all muscles per iteration (independent entries overlap in the
    CPU pipeline); the rare unconverged entry then finishes alone (:func:`_solve`).
    """
    M = L.shape[0]
    hi = np.empty(M)
    ac = np.empty(M)
    for j in range(M):
        ac[j] = _clip(a[j], a_min, 1.0)
        Lj = L[j]
        h = _fmax(np.sqrt(Lj * Lj + cm[3, j]), xp[j])
        hi[j] = h
        x_out[j] = _fmin(_fmax(2.0 * xp[j] - xpp[j], cm[5, j]), h)
    for _ in range(fixed_iters):
        for j in range(M):
            x = x_out[j]
            g, dg = _residual(tab, par, x, ac[j], L[j], xp[j], cm[1, j], cm[2, j], cm[3, j], cm[6, j], beta, True)
            x_out[j] = _fmin(_fmax(x - g / dg, cm[5, j]), hi[j])
    extra = 0
    for j in range(M):
        x, e = _solve(tab, par, x_out[j], ac[j], L[j], xp[j], j, cm, beta, cm[5, j], hi[j], tol, 0, max_extra, True)
        extra += e
        x_out[j] = x
        vel_out[j] = (x - xp[j]) * inv_dt
        ft_out[j] = _tendon_force(tab, par, cm, j, x, L[j])
    return extra


@jit
def muscle_equilibrium_row(L, a, cm, tab, par, a_min, tol, max_extra, x_out, ft_out):
    """Static equilibrium (v = 0) of one simulation's compliant muscles (MillardMuscles.equilibrate):
    Newton from l_T = 1.01·l_s, 6 clipped steps, then safeguarded on [l_Mmin, sqrt(L² + h²)]."""
    for j in range(L.shape[0]):
        ac = _clip(a[j], a_min, 1.0)
        Lj = L[j]
        lo = cm[5, j]
        hi = _fmax(np.sqrt(Lj * Lj + cm[3, j]), lo)
        d = _fmax(Lj - 1.01 * cm[7, j], 0.0)
        x0 = _fmin(_fmax(np.sqrt(d * d + cm[3, j]), lo), hi)
        x, _ = _solve(tab, par, x0, ac, Lj, 0.0, j, cm, 0.0, lo, hi, tol, 6, max_extra, False)
        x_out[j] = x
        ft_out[j] = _tendon_force(tab, par, cm, j, x, Lj)


@jit
def muscle_row_rigid(L, Ldot, a, cm, tab, par, beta, a_min, x_out, ft_out, vel_out):
    """Rigid tendon (MillardMuscles._rigid) for one simulation: closed-form fibre state and force."""
    for j in range(L.shape[0]):
        ac = _clip(a[j], a_min, 1.0)
        along = _fmax(L[j] - cm[7, j], 0.0)
        x_raw = np.sqrt(along * along + cm[3, j])
        x = _fmax(x_raw, cm[5, j])
        s = np.sqrt(x * x - cm[3, j])
        cos = s / x
        v = Ldot[j] * cos
        if (x_raw < cm[5, j]) or ((x_raw <= cm[5, j]) and (v <= 0.0)):
            v = 0.0
        vhat = v * cm[8, j]
        lm = x * cm[1, j]
        fm = ac * _value(tab, par, _L, lm) * _value(tab, par, _V, vhat) + _value(tab, par, _PE, lm) + beta * vhat
        x_out[j] = x
        vel_out[j] = v
        ft_out[j] = _fmax(fm * cos, 0.0) * cm[0, j]


# ------------------------------------------------------------------------------------------------
# activation (activation_step, exponential midpoint)
# ------------------------------------------------------------------------------------------------
@jit
def _act1(a, u, dt, t_act, t_dact, a_min):
    a = _clip(a, a_min, 1.0)
    u = _clip(u, a_min, 1.0)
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


@jit
def activation_row(a, u, dt, t_act, t_dact, a_min, out):
    """activation_step on one simulation's (M,) activations a and excitations u → out (may be a)."""
    for j in range(a.shape[0]):
        out[j] = _act1(a[j], u[j], dt, t_act, t_dact, a_min)


# ------------------------------------------------------------------------------------------------
# contact (sphere_forces + foot_wrenches, point velocities from cvel / subtree_com)
# ------------------------------------------------------------------------------------------------
@jit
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


@jit
def contact_row(site_xpos, cvel, subtree_com, xipos, site_ids, body_ids, root_ids, radii, k, cpar,
                foot_idx, foot_body_ids, ground, sphere_out, wrench_out):
    """Foot contact of one simulation: sphere forces and points, and the foot wrenches.

    Reads MuJoCo's site_xpos (nsite·3,), cvel (nbody·6,) [angular, linear at the root subtree
    CoM], subtree_com and xipos (nbody·3,) as flat arrays. cpar = (1.5·c, μd, μs, μv, v_t);
    ground = (x, y, z, vx, vy, vz) of the support surface (m, m/s; zeros for a still floor): the
    penetration is measured from the ground's height and the slip is the velocity relative to it.
    Writes sphere_out (S, 6) = [force N (3), point m (3)] and wrench_out (F, 6) = [force N,
    torque N·m about each foot body's CoM] in the world frame (rows of ``xfrc_applied``). The
    contact point velocity is v + ω × (p − c_root) (the body's velocity at the point).
    """
    S = site_ids.shape[0]
    F = foot_body_ids.shape[0]
    c15 = cpar[0]
    mu_d = cpar[1]
    mu_s = cpar[2]
    mu_v = cpar[3]
    v_t = cpar[4]
    gz = ground[2]
    for f in range(F):
        for c in range(6):
            wrench_out[f, c] = 0.0
    for s in range(S):
        st = 3 * site_ids[s]
        bd = 6 * body_ids[s]
        rt = 3 * root_ids[s]
        r = radii[s]
        cx = site_xpos[st]
        cy = site_xpos[st + 1]
        cz = site_xpos[st + 2] - gz
        h = r - cz
        pz = cz - (r - 0.5 * h) + gz
        wx = cvel[bd]
        wy = cvel[bd + 1]
        wz = cvel[bd + 2]
        dx = cx - subtree_com[rt]
        dy = cy - subtree_com[rt + 1]
        dz = pz - subtree_com[rt + 2]
        vx = cvel[bd + 3] + (wy * dz - wz * dy) - ground[3]
        vy = cvel[bd + 4] + (wz * dx - wx * dz) - ground[4]
        vz = cvel[bd + 5] + (wx * dy - wy * dx) - ground[5]
        fx, fy, fz, px, py, pz0 = _sphere(cx, cy, cz, vx, vy, vz, r, k[s], c15, mu_d, mu_s, mu_v, v_t)
        pz = pz0 + gz
        sphere_out[s, 0] = fx
        sphere_out[s, 1] = fy
        sphere_out[s, 2] = fz
        sphere_out[s, 3] = px
        sphere_out[s, 4] = py
        sphere_out[s, 5] = pz
        f = foot_idx[s]
        fb = 3 * foot_body_ids[f]
        rx = px - xipos[fb]
        ry = py - xipos[fb + 1]
        rz = pz - xipos[fb + 2]
        wrench_out[f, 0] += fx
        wrench_out[f, 1] += fy
        wrench_out[f, 2] += fz
        wrench_out[f, 3] += ry * fz - rz * fy
        wrench_out[f, 4] += rz * fx - rx * fz
        wrench_out[f, 5] += rx * fy - ry * fx


# ------------------------------------------------------------------------------------------------
# coordinate limit forces (limits.LimitForces.torque)
# ------------------------------------------------------------------------------------------------
@jit
def _step_up(x):
    x = _clip(x, 0.0, 1.0)
    return x * x * x * (10.0 + x * (6.0 * x - 15.0))


@jit
def limit_torques_row(qpos, qvel, q_adr, v_adr, lp, qfrc):
    """Write the limit torques (N·m) of one simulation into qfrc at v_adr.

    lp (6, n): upper, lower (rad), k_upper, k_lower (N·m/rad), damping (N·m·s/rad), transition (rad).
    """
    for i in range(q_adr.shape[0]):
        q = qpos[q_adr[i]]
        qd = qvel[v_adr[i]]
        over = q - lp[0, i]
        under = lp[1, i] - q
        s_up = _step_up(over / lp[5, i])
        s_low = _step_up(under / lp[5, i])
        qfrc[v_adr[i]] = (-lp[2, i] * _fmax(over, 0.0) * s_up
                          + lp[3, i] * _fmax(under, 0.0) * s_low
                          - lp[4, i] * qd * _fmax(s_up, s_low))


# ------------------------------------------------------------------------------------------------
# divergence
# ------------------------------------------------------------------------------------------------
@jit
def row_diverged(qpos, qvel, tendon_force, speed_limit):
    """True when one simulation's qpos, qvel or tendon forces are non-finite or |qvel| > speed_limit."""
    for c in range(qpos.shape[0]):
        if not np.isfinite(qpos[c]):
            return True
    for c in range(qvel.shape[0]):
        v = qvel[c]
        if not np.isfinite(v) or np.abs(v) > speed_limit:
            return True
    for c in range(tendon_force.shape[0]):
        if not np.isfinite(tendon_force[c]):
            return True
    return False


# ------------------------------------------------------------------------------------------------
# Eq 18
# ------------------------------------------------------------------------------------------------
@jit
def stability_increment(q, q0, period):
    """Eq 18 over one tick: Σ_n |q_n − q0_n| (joint order, summed sequentially) × period, rad·s.
    The plant node and direct-mode episodes both call it, so their J_stability agree bit for bit."""
    s = 0.0
    for c in range(q.shape[0]):
        s += np.abs(q[c] - q0[c])
    return s * period
