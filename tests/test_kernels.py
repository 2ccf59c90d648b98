"""Compiled kernels (numba) against the numpy reference: muscles, activation, contact, limits, the plant.

Agreement targets: tendon force within 1e-9 relative or 1e-9·F0 absolute per step and along a
plant trajectory; contact forces within 1e-12 relative. Also: determinism (same bits on every
run), the backend switch and the fallback to numpy when numba cannot be imported.
"""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from stance_sim.physics import kernels
from stance_sim.physics.activation import activation_step
from stance_sim.physics.contact import ContactParams, PlantContact, stiffness
from stance_sim.errors import ModelError
from stance_sim.physics.limits import LimitForces
from stance_sim.physics.muscles import A_FORCE_MIN, MillardMuscles, MuscleParams
from stance_sim.physics.plant import select_backend

needs_numba = pytest.mark.skipif(not kernels.NUMBA_AVAILABLE, reason="numba not importable")


def random_params(m: int = 70, seed: int = 0) -> MuscleParams:
    """Muscles spanning the model's ranges (l_o 0.02–0.52 m, l_s/l_o 0.2–12, α_o 0–0.4 rad)."""
    rng = np.random.default_rng(seed)
    l_o = rng.uniform(0.02, 0.52, m)
    l_s = l_o * np.exp(rng.uniform(np.log(0.2), np.log(12.0), m))
    return MuscleParams.from_arrays(rng.uniform(100, 3000, m), l_o, l_s, rng.uniform(0, 0.4, m), 10.0)


def assert_force_close(a: np.ndarray, b: np.ndarray, F0: np.ndarray, what: str = "") -> None:
    """|a − b| ≤ max(1e-9·|b|, 1e-9·F0) elementwise (NaN must match NaN)."""
    assert np.array_equal(np.isnan(a), np.isnan(b)), what
    ok = np.isnan(b) | (np.abs(a - b) <= np.maximum(1e-9 * np.abs(b), 1e-9 * F0))
    assert ok.all(), f"{what}: max |Δ| = {np.nanmax(np.abs(a - b))}"


# ------------------------------------------------------------------------------------------
# backend switch
# ------------------------------------------------------------------------------------------
def test_select_backend(monkeypatch):
    monkeypatch.delenv("STANCE_BACKEND", raising=False)
    assert select_backend() == ("numba" if kernels.NUMBA_AVAILABLE else "numpy")
    assert select_backend("numpy") == "numpy"
    monkeypatch.setenv("STANCE_BACKEND", "numpy")
    assert select_backend() == "numpy"
    monkeypatch.setenv("STANCE_BACKEND", "fortran")
    with pytest.raises(ModelError, match="STANCE_BACKEND"):
        select_backend()
    with pytest.raises(ModelError, match="backend"):
        select_backend("cuda")


def test_fallback_when_numba_unavailable(monkeypatch):
    """Without numba: default numpy, STANCE_BACKEND=numba warns and falls back, explicit numba raises."""
    monkeypatch.setattr(kernels, "NUMBA_AVAILABLE", False)
    monkeypatch.delenv("STANCE_BACKEND", raising=False)
    assert select_backend() == "numpy"
    with pytest.raises(ModelError, match="numba"):
        select_backend("numba")
    monkeypatch.setenv("STANCE_BACKEND", "numba")
    with pytest.warns(RuntimeWarning, match="numba"):
        assert select_backend() == "numpy"


def test_import_without_numba_subprocess():
    """A process where `import numba` fails still imports the cores and steps the reference plant."""
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import numpy as np\n"
        "from stance_sim.physics import kernels\n"
        "from stance_sim.physics.model import load_model\n"
        "from stance_sim.physics.plant import Plant\n"
        "assert not kernels.NUMBA_AVAILABLE\n"
        "m = load_model(); p = Plant(m, 2)\n"
        "assert p.backend == 'numpy'\n"
        "p.reset(m.posture_vector(), 0.05)\n"
        "s = p.step(np.full((2, 70), 0.05))\n"
        "assert np.isfinite(s.tendon_force).all() and s.tendon_force.max() > 0\n"
        "print('ok')\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "STANCE_BACKEND"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


# ------------------------------------------------------------------------------------------
# muscles
# ------------------------------------------------------------------------------------------
class RowMuscles:
    """The compiled muscle row kernel stepping B rows, with MillardMuscles' state attributes."""

    def __init__(self, ref: MillardMuscles):
        self.ref = ref
        self.n_extra_last = 0

    def equilibrate(self, L, a):
        B, M = L.shape
        self.fiber_length = np.empty((B, M))
        self.tendon_force = np.empty((B, M))
        a = np.broadcast_to(np.asarray(a, dtype=float), (B, M))
        r = self.ref
        for b in range(B):
            kernels.muscle_equilibrium_row(np.ascontiguousarray(L[b]), np.ascontiguousarray(a[b]), r._const,
                                           r._tab, r._tab_par, A_FORCE_MIN, r.tol, r.max_extra_iters,
                                           self.fiber_length[b], self.tendon_force[b])
        self.fiber_length_prev = self.fiber_length.copy()
        self.fiber_velocity = np.zeros((B, M))

    def step(self, L, Ldot, a):
        B, M = L.shape
        a = np.broadcast_to(np.asarray(a, dtype=float), (B, M))
        r = self.ref
        x = np.empty((B, M))
        v = np.empty((B, M))
        self.n_extra_last = 0
        for b in range(B):
            args = (np.ascontiguousarray(L[b]), np.ascontiguousarray(a[b]))
            if r.tendon == "compliant":
                self.n_extra_last += kernels.muscle_row_compliant(
                    *args, self.fiber_length[b], self.fiber_length_prev[b], r._const, r._tab, r._tab_par, r._beta,
                    1.0 / r.dt, A_FORCE_MIN, r.tol, r.newton_iters, r.max_extra_iters, (x[b], self.tendon_force[b], v[b]))
            else:
                kernels.muscle_row_rigid(args[0], np.ascontiguousarray(Ldot[b]), args[1], r._const, r._tab, r._tab_par,
                                         r._beta, A_FORCE_MIN, x[b], self.tendon_force[b], v[b])
        self.fiber_length_prev = self.fiber_length
        self.fiber_length = x
        self.fiber_velocity = v
        return self.tendon_force


def _muscle_pair(p: MuscleParams, B: int, L0, a0, **kw):
    ref = MillardMuscles(p, B, 5e-4, **kw)
    pair = {"numpy": ref, "numba": RowMuscles(MillardMuscles(p, B, 5e-4, **kw))}
    for m in pair.values():
        m.equilibrate(L0, a0)
    return pair


@needs_numba
def test_muscle_equilibrium_kernel_matches_numpy():
    p = random_params()
    rng = np.random.default_rng(4)
    L0 = (p.l_s * 1.02 + p.l_o * np.cos(p.alpha_o)) * (1 + 0.03 * rng.standard_normal((6, p.n_muscles)))
    L0[0, :5] = p.l_min[:5] * 0.5
    ms = _muscle_pair(p, 6, L0, rng.uniform(0.01, 0.5, (6, p.n_muscles)))
    assert_force_close(ms["numba"].tendon_force, ms["numpy"].tendon_force, p.F0, "equilibrium")
    np.testing.assert_allclose(ms["numba"].fiber_length, ms["numpy"].fiber_length, rtol=1e-12, atol=0)


@needs_numba
def test_muscle_kernel_matches_numpy_random_inputs():
    """Smooth motion plus length jumps and activation steps (the bracketed path is exercised)."""
    p = random_params()
    B, M = 12, p.n_muscles
    rng = np.random.default_rng(3)
    L0 = (p.l_s * 1.02 + p.l_o * np.cos(p.alpha_o)) * (1 + 0.03 * rng.standard_normal((B, M)))
    L0[0, :5] = p.l_min[:5] * 0.5                   # slack tendons, fibre clamped at the floor
    a0 = rng.uniform(0.01, 0.5, (B, M))
    ms = _muscle_pair(p, B, L0, a0)
    phase = rng.uniform(0, 2 * np.pi, (B, M))
    extra = floor = 0
    for k in range(120):
        L = L0 * (1 + 0.01 * np.sin(2 * np.pi * 3 * k * 5e-4 + phase))
        if k % 20 == 5:
            L = L * (1 + 0.03 * rng.standard_normal((B, M)))    # violent jumps → extra iterations
        a = np.clip(a0 + (0.6 if (k // 30) % 2 else 0.0) + 0.05 * rng.standard_normal((B, M)), -0.1, 1.2)
        F = {be: m.step(L, np.zeros_like(L), a).copy() for be, m in ms.items()}
        assert_force_close(F["numba"], F["numpy"], p.F0, f"step {k}")
        np.testing.assert_allclose(ms["numba"].fiber_length, ms["numpy"].fiber_length, rtol=1e-9, atol=0)
        np.testing.assert_allclose(ms["numba"].fiber_velocity, ms["numpy"].fiber_velocity, rtol=1e-6, atol=1e-9)
        assert ms["numba"].n_extra_last == ms["numpy"].n_extra_last
        extra += ms["numpy"].n_extra_last
        floor += int((ms["numpy"].fiber_length == p.l_min).sum())
    assert extra > 50, "the safeguarded iterations were not exercised"
    assert floor > 0, "no fibre was clamped at the floor"
    assert np.array_equal(ms["numba"].fiber_length == p.l_min, ms["numpy"].fiber_length == p.l_min)


@needs_numba
def test_muscle_kernel_edge_inputs_and_policy():
    """NaN inputs propagate like numpy; other fixed-iteration counts (more bracketed work) still agree;
    the rigid tendon's closed form agrees."""
    p = random_params(20, seed=5)
    B = 4
    L0 = np.broadcast_to(p.l_s * 1.03 + p.l_o, (B, 20)).copy()
    for iters in (0, 1, 3):
        ms = _muscle_pair(p, B, L0, 0.1, newton_iters=iters)
        L = L0 * 1.01
        L[1, 3] = np.nan
        with np.errstate(invalid="ignore"):
            F = {be: m.step(L, 0 * L, 0.8).copy() for be, m in ms.items()}
        assert np.isnan(F["numba"][1, 3]) and np.isnan(F["numpy"][1, 3])
        assert_force_close(F["numba"], F["numpy"], p.F0, f"newton_iters={iters}")
        assert ms["numba"].n_extra_last == ms["numpy"].n_extra_last
    ms = _muscle_pair(p, B, L0, 0.1, tendon="rigid")
    rng = np.random.default_rng(1)
    for k in range(5):
        L = L0 * (1 + 0.02 * rng.standard_normal(L0.shape))
        Ld = 0.3 * rng.standard_normal(L0.shape)
        F = {be: m.step(L, Ld, 0.3).copy() for be, m in ms.items()}
        assert_force_close(F["numba"], F["numpy"], p.F0, f"rigid step {k}")
        np.testing.assert_allclose(ms["numba"].fiber_velocity, ms["numpy"].fiber_velocity, rtol=1e-12, atol=1e-15)


# ------------------------------------------------------------------------------------------
# activation, limit forces, divergence
# ------------------------------------------------------------------------------------------
@needs_numba
def test_activation_kernel_matches_numpy():
    rng = np.random.default_rng(2)
    a = rng.uniform(-0.1, 1.1, (30, 70))
    u = rng.uniform(-0.1, 1.1, (30, 70))
    ref = activation_step(a, u, 5e-4)
    out = np.empty_like(a)
    for b in range(30):
        kernels.activation_row(a[b], u[b], 5e-4, 0.02, 0.04, 0.01, out[b])
    np.testing.assert_allclose(out, ref, rtol=1e-14, atol=0)
    inplace = a.copy()
    kernels.activation_row(inplace[0], u[0], 5e-4, 0.02, 0.04, 0.01, inplace[0])
    assert np.array_equal(inplace[0], out[0])
    assert np.ndim(activation_step(0.2, 0.5, 5e-4)) == 0


def _libm_is_glibc_fma() -> bool:
    import platform
    try:
        flags = open("/proc/cpuinfo").read().split()
    except OSError:
        return False
    return platform.machine() == "x86_64" and platform.libc_ver()[0] == "glibc" and "fma" in flags


@needs_numba
def test_activation_kernel_exp_is_libm_exp():
    """The activation kernel's vectorisable exp against libm's (math.exp): bit for bit on glibc
    x86-64 with FMA (the same algorithm and roundings), within an ulp elsewhere; and the kernel
    against its scalar libm form (_act1) entry by entry."""
    import math
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-0.06, -0.002, 100_000), rng.uniform(-2.0, 2.0, 50_000),
                        rng.uniform(-745.0, 710.0, 20_000),
                        [0.0, -0.0, 2.0 ** -60, -(2.0 ** -54), 511.9, 512.0, -512.0, 709.8, -745.2,
                         np.inf, -np.inf, np.nan]])
    got = np.empty_like(x)
    kernels.exp_row(x, got)
    ref = np.array([math.exp(v) if v < 709.8 else np.inf for v in x])
    ref[np.isnan(x)] = np.nan
    assert np.array_equal(np.isnan(got), np.isnan(ref))
    ok = ~np.isnan(ref)
    ulp = np.abs(got[ok].view(np.int64) - ref[ok].view(np.int64))
    assert ulp.max() <= (0 if _libm_is_glibc_fma() else 1), ulp.max()
    a = rng.uniform(-0.1, 1.1, (20, 70))
    u = rng.uniform(-0.1, 1.1, (20, 70))
    out = np.empty_like(a)
    for b in range(20):
        kernels.activation_row(a[b], u[b], 5e-4, 0.02, 0.04, 0.01, out[b])
    scalar = np.array([[kernels._act1(a[b, j], u[b, j], 5e-4, 0.02, 0.04, 0.01) for j in range(70)]
                       for b in range(20)])
    if _libm_is_glibc_fma():
        assert np.array_equal(out, scalar)
    else:
        np.testing.assert_allclose(out, scalar, rtol=1e-15, atol=0)


@needs_numba
def test_limit_torque_kernel_matches_numpy():
    card = {f"lim{i}": {"coordinate": f"c{i}", "enabled": True, "upper_limit": 0.1 * i, "lower_limit": -0.2,
                        "upper_stiffness": 50.0 + i, "lower_stiffness": 30.0, "damping": 0.5 + i,
                        "transition": 0.05} for i in range(3)}
    lim = LimitForces.from_card(card)
    rng = np.random.default_rng(6)
    qpos = rng.uniform(-0.5, 0.6, 9)
    qvel = rng.normal(0, 2, 9)
    q_adr = np.array([1, 4, 7])
    v_adr = np.array([0, 3, 8])
    qfrc = np.zeros(9)
    lp = np.stack([lim.upper, lim.lower, lim.k_upper, lim.k_lower, lim.damping, lim.transition])
    kernels.limit_torques_row(qpos, qvel, q_adr, v_adr, lp, qfrc)
    ref = lim.torque(qpos[q_adr][None], qvel[v_adr][None])[0]
    np.testing.assert_allclose(qfrc[v_adr], ref, rtol=1e-14, atol=1e-14)
    assert np.count_nonzero(qfrc) <= 3 and np.abs(ref).max() > 0


@needs_numba
def test_divergence_kernel_matches_numpy_rule():
    rng = np.random.default_rng(9)
    for case in range(6):
        qpos = rng.normal(0, 1, 22)
        qvel = rng.normal(0, 50, 22)
        tf = rng.uniform(0, 1000, 70)
        if case == 1:
            qpos[3] = np.nan
        elif case == 2:
            qvel[0] = np.inf
        elif case == 3:
            qvel[5] = -250.0
        elif case == 4:
            tf[60] = np.nan
        ref = not (np.isfinite(qpos).all() and np.isfinite(qvel).all()) or np.abs(qvel).max() > 200.0 \
            or not np.isfinite(tf).all()
        assert kernels.row_diverged(qpos, qvel, tf, 200.0) == ref, case


# ------------------------------------------------------------------------------------------
# contact
# ------------------------------------------------------------------------------------------
@needs_numba
@pytest.mark.parametrize("law,moving", [("opensim", False), ("literal", False), ("opensim", True)])
def test_contact_kernel_matches_numpy(law, moving):
    """Contact from MuJoCo-shaped fields (sites, cvel about the root subtree CoM, xipos), on a
    still floor and on a translating support surface."""
    rng = np.random.default_rng(8)
    params = ContactParams(law=law, mu_s=1.1)
    B, nsite, nbody = 10, 12, 5
    sites = np.array([2, 3, 4, 5, 8, 9, 10, 11])
    bodies = np.array([2, 2, 2, 2, 4, 4, 4, 4])
    roots = np.ones(8, dtype=np.int64)
    radii = rng.uniform(0.015, 0.03, 8)
    ground = np.array([0.01, 0.0, 0.0, 0.2, 0.0, 0.0]) if moving else np.zeros(6)
    site_xpos = rng.normal(0, 0.2, (B, nsite, 3))
    site_xpos[:, sites, 2] = radii - rng.uniform(-0.002, 0.004, (B, 8))
    cvel = rng.normal(0, 0.5, (B, nbody, 6))
    cvel[0, :, 5] = 3.0          # fast separation: no suction
    subtree_com = rng.normal(0, 0.3, (B, nbody, 3))
    xipos = rng.normal(0, 0.3, (B, nbody, 3))
    idx = np.array([0, 0, 0, 0, 1, 1, 1, 1])
    foot_bodies = np.array([2, 4])
    f0, p0, w0 = PlantContact(sites, bodies, roots, radii, idx, foot_bodies, params)(
        site_xpos, cvel, subtree_com, xipos, ground=ground)
    k = np.ascontiguousarray(stiffness(radii, params))
    cpar = np.array([1.5 * params.dissipation, params.mu_d, params.mu_s, params.mu_v, params.v_t])
    sph = np.empty((B, 8, 6))
    wr = np.empty((B, 2, 6))
    for b in range(B):
        kernels.contact_row(site_xpos[b].ravel(), cvel[b].ravel(), subtree_com[b].ravel(), xipos[b].ravel(),
                            sites, bodies, roots, radii, k, cpar, idx, foot_bodies, ground, sph[b], wr[b])
    assert (f0[..., 2] > 0).any() and (f0[..., 2] == 0).any()
    np.testing.assert_allclose(sph[..., :3], f0, rtol=1e-12, atol=1e-12 * np.abs(f0).max())
    np.testing.assert_allclose(sph[..., 3:], p0, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(wr, w0, rtol=1e-12, atol=1e-12 * np.abs(w0).max())
    with pytest.raises(ModelError, match="radii"):
        PlantContact(sites, bodies, roots, radii[:3], idx, foot_bodies, ContactParams())


# ------------------------------------------------------------------------------------------
# plant trajectory
# ------------------------------------------------------------------------------------------
def _plant_run(backend: str, ticks: int = 1000, B: int = 3):
    from stance_sim.physics.model import load_model
    from stance_sim.physics.plant import Plant

    model = load_model()
    plant = Plant(model, n_sims=B, backend=backend, failure_spheres=())
    assert plant.backend == backend
    rng = np.random.default_rng(11)
    q0 = model.posture_vector() + 0.01 * rng.standard_normal((B, 7))
    plant.reset(q0, 0.05)
    u0 = 0.05 + 0.02 * rng.random((B, plant.n_muscles))
    out = []
    for k in range(ticks):
        u = np.clip(u0 + 0.03 * np.sin(2 * np.pi * k / 300 + np.arange(plant.n_muscles)), 0, 1)
        s = plant.step(u)
        if k % 50 == 49 or k == ticks - 1:
            out.append(s)
    return plant, out


@needs_numba
def test_plant_trajectory_numba_matches_numpy_and_is_deterministic():
    """2000 physics steps (1000 control ticks) of B = 3 plants, both backends from the same start."""
    p_np, ref = _plant_run("numpy")
    p_nb, got = _plant_run("numba")
    _, again = _plant_run("numba")
    F0 = np.asarray(p_np.muscles.params.F0)
    moved = 0.0
    for r, g, g2 in zip(ref, got, again):
        assert_force_close(g.tendon_force, r.tendon_force, F0, f"t={r.t[0]}")
        np.testing.assert_allclose(g.sphere_force, r.sphere_force, rtol=1e-9, atol=1e-9 * np.abs(r.sphere_force).max())
        np.testing.assert_allclose(g.q, r.q, rtol=0, atol=1e-10)
        np.testing.assert_allclose(g.activation, r.activation, rtol=1e-12, atol=0)
        assert list(g.fail_reason) == list(r.fail_reason)
        np.testing.assert_array_equal(g.fail_time, r.fail_time)
        for name in ("com", "com_vel", "cop", "grf", "mt_length", "mt_velocity", "fiber_velocity"):
            np.testing.assert_allclose(getattr(g, name), getattr(r, name), rtol=1e-6,
                                       atol=1e-9 * max(1.0, np.nanmax(np.abs(getattr(r, name)))), err_msg=name)
        for name in ("tendon_force", "fiber_length", "sphere_force", "q", "qdot", "com", "com_vel", "cop", "grf"):
            assert np.array_equal(getattr(g, name), getattr(g2, name), equal_nan=True), name
        moved = max(moved, np.abs(r.q - ref[0].q).max())
    assert moved > 1e-3, "the trajectory does not move: the comparison would be vacuous"
