"""Compiled kernels (numba) against the numpy reference: muscles, activation, contact, the plant.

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

from stance_sim import kernels
from stance_sim.activation import activation_step, activation_step_rows
from stance_sim.contact import ContactParams, PlantContact, foot_wrenches, sphere_forces
from stance_sim.errors import ModelError
from stance_sim.muscles import MillardMuscles, MuscleParams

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
    assert kernels.select_backend() == ("numba" if kernels.NUMBA_AVAILABLE else "numpy")
    assert kernels.select_backend("numpy") == "numpy"
    monkeypatch.setenv("STANCE_BACKEND", "numpy")
    assert kernels.select_backend() == "numpy"
    assert MillardMuscles(random_params(3), 1).backend == "numpy"
    monkeypatch.setenv("STANCE_BACKEND", "fortran")
    with pytest.raises(ModelError, match="STANCE_BACKEND"):
        kernels.select_backend()
    with pytest.raises(ModelError, match="backend"):
        kernels.select_backend("cuda")


def test_fallback_when_numba_unavailable(monkeypatch):
    """Without numba: default numpy, STANCE_BACKEND=numba warns and falls back, explicit numba raises."""
    monkeypatch.setattr(kernels, "NUMBA_AVAILABLE", False)
    monkeypatch.delenv("STANCE_BACKEND", raising=False)
    assert kernels.select_backend() == "numpy"
    m = MillardMuscles(random_params(3), 2)
    assert m.backend == "numpy"
    with pytest.raises(ModelError, match="numba"):
        MillardMuscles(random_params(3), 2, backend="numba")
    monkeypatch.setenv("STANCE_BACKEND", "numba")
    with pytest.warns(RuntimeWarning, match="numba"):
        assert kernels.select_backend() == "numpy"


def test_import_without_numba_subprocess():
    """A process where `import numba` fails still imports the cores and steps muscles with numpy."""
    code = (
        "import sys; sys.modules['numba'] = None\n"
        "import numpy as np\n"
        "from stance_sim import kernels\n"
        "from stance_sim.muscles import MillardMuscles, MuscleParams\n"
        "assert not kernels.NUMBA_AVAILABLE\n"
        "m = MillardMuscles(MuscleParams.from_arrays([1000.0], [0.1], [0.2], [0.1]), 2)\n"
        "assert m.backend == 'numpy'\n"
        "m.equilibrate(np.full((2, 1), 0.3), 0.2)\n"
        "F = m.step(np.full((2, 1), 0.3), np.zeros((2, 1)), 0.5)\n"
        "assert np.isfinite(F).all() and F[0, 0] > 0\n"
        "print('ok')\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "STANCE_BACKEND"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


# ------------------------------------------------------------------------------------------
# muscles
# ------------------------------------------------------------------------------------------
def _muscle_pair(p: MuscleParams, B: int, L0, a0):
    pair = {be: MillardMuscles(p, B, 5e-4, backend=be) for be in ("numpy", "numba")}
    for m in pair.values():
        m.equilibrate(L0, a0)
    return pair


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
        np.testing.assert_allclose(ms["numba"].pennation, ms["numpy"].pennation, rtol=1e-12, atol=1e-15)
        assert ms["numba"].n_extra_last == ms["numpy"].n_extra_last
        extra += ms["numpy"].n_extra_last
        floor += int((ms["numpy"].fiber_length == p.l_min).sum())
    assert extra > 50, "the safeguarded iterations were not exercised"
    assert floor > 0, "no fibre was clamped at the floor"
    assert np.array_equal(ms["numba"].fiber_length == p.l_min, ms["numpy"].fiber_length == p.l_min)


@needs_numba
def test_muscle_kernel_edge_inputs_and_policy():
    """NaN inputs propagate like numpy; fewer fixed iterations (more bracketed work) still agree."""
    p = random_params(20, seed=5)
    B = 4
    L0 = np.broadcast_to(p.l_s * 1.03 + p.l_o, (B, 20)).copy()
    for iters in (0, 1, 3):
        ms = {be: MillardMuscles(p, B, 5e-4, backend=be, newton_iters=iters) for be in ("numpy", "numba")}
        for m in ms.values():
            m.equilibrate(L0, 0.1)
        L = L0 * 1.01
        L[1, 3] = np.nan
        with np.errstate(invalid="ignore"):
            F = {be: m.step(L, 0 * L, 0.8).copy() for be, m in ms.items()}
        assert np.isnan(F["numba"][1, 3]) and np.isnan(F["numpy"][1, 3])
        assert_force_close(F["numba"], F["numpy"], p.F0, f"newton_iters={iters}")
        assert ms["numba"].n_extra_last == ms["numpy"].n_extra_last


# ------------------------------------------------------------------------------------------
# activation
# ------------------------------------------------------------------------------------------
@needs_numba
def test_activation_kernel_matches_numpy():
    rng = np.random.default_rng(2)
    a = rng.uniform(-0.1, 1.1, (30, 70))
    u = rng.uniform(-0.1, 1.1, (30, 70))
    ref = activation_step(a, u, 5e-4, backend="numpy")
    out = activation_step(a, u, 5e-4, backend="numba")
    np.testing.assert_allclose(out, ref, rtol=1e-14, atol=0)
    running = rng.random(30) < 0.6
    rows = activation_step_rows(a, u, 5e-4, running, backend="numba")
    ref_rows = activation_step_rows(a, u, 5e-4, running, backend="numpy")
    np.testing.assert_allclose(rows, ref_rows, rtol=1e-14, atol=0)
    assert np.array_equal(rows[~running], a[~running])
    assert np.isscalar(activation_step(0.2, 0.5, 5e-4)) or np.ndim(activation_step(0.2, 0.5, 5e-4)) == 0


# ------------------------------------------------------------------------------------------
# contact
# ------------------------------------------------------------------------------------------
def _contact_inputs(B: int, S: int, seed: int):
    rng = np.random.default_rng(seed)
    radii = rng.uniform(0.015, 0.03, S)
    centers = rng.normal(0.0, 0.2, (B, S, 3))
    centers[..., 2] = radii - rng.uniform(-0.002, 0.004, (B, S))    # in and out of contact
    vel = rng.normal(0.0, 0.3, (B, S, 3))
    vel[0, :, 2] = 2.0          # fast separation: no suction
    vel[1, :, :2] = 0.0         # zero slip
    return centers, vel, radii


@needs_numba
@pytest.mark.parametrize("law", ["opensim", "literal"])
def test_contact_kernels_match_numpy(law):
    params = ContactParams(law=law, mu_s=1.1)
    centers, vel, radii = _contact_inputs(16, 8, 4)
    f_np, p_np = sphere_forces(centers, vel, radii, params, backend="numpy")
    f_nb, p_nb = sphere_forces(centers, vel, radii, params, backend="numba")
    assert (f_np[..., 2] > 0).any() and (f_np[..., 2] == 0).any()
    np.testing.assert_allclose(f_nb, f_np, rtol=1e-12, atol=0)
    np.testing.assert_allclose(p_nb, p_np, rtol=1e-12, atol=0)
    idx = np.array([0, 0, 0, 0, 1, 1, 1, 1])
    com = np.random.default_rng(5).normal(0, 0.2, (16, 2, 3))
    w_np = foot_wrenches(f_np, p_np, com, idx, backend="numpy")
    w_nb = foot_wrenches(f_np, p_np, com, idx, backend="numba")
    scale = np.abs(f_np).max() * (np.abs(p_np).max() + np.abs(com).max())
    np.testing.assert_allclose(w_nb, w_np, rtol=1e-12, atol=1e-14 * scale)


@needs_numba
def test_plant_contact_fused_matches_numpy():
    """Fused contact from MuJoCo-shaped fields (sites, cvel about the root subtree CoM, xipos)."""
    rng = np.random.default_rng(8)
    B, nsite, nbody = 10, 12, 5
    sites = np.array([2, 3, 4, 5, 8, 9, 10, 11])
    bodies = np.array([2, 2, 2, 2, 4, 4, 4, 4])
    roots = np.ones(8, dtype=int)
    radii = rng.uniform(0.015, 0.03, 8)
    site_xpos = rng.normal(0, 0.2, (B, nsite, 3))
    site_xpos[:, sites, 2] = radii - rng.uniform(-0.002, 0.004, (B, 8))
    cvel = rng.normal(0, 0.5, (B, nbody, 6))
    subtree_com = rng.normal(0, 0.3, (B, nbody, 3))
    xipos = rng.normal(0, 0.3, (B, nbody, 3))
    idx = np.array([0, 0, 0, 0, 1, 1, 1, 1])
    out = {be: PlantContact(sites, bodies, roots, radii, idx, [2, 4], ContactParams(), backend=be)(
        site_xpos, cvel, subtree_com, xipos) for be in ("numpy", "numba")}
    (f0, p0, w0), (f1, p1, w1) = out["numpy"], out["numba"]
    assert (f0[..., 2] > 0).any()
    np.testing.assert_allclose(f1, f0, rtol=1e-12, atol=1e-12 * np.abs(f0).max())
    np.testing.assert_allclose(p1, p0, rtol=1e-12, atol=0)
    np.testing.assert_allclose(w1, w0, rtol=1e-12, atol=1e-12 * np.abs(w0).max())
    with pytest.raises(ModelError, match="radii"):
        PlantContact(sites, bodies, roots, radii[:3], idx, [2, 4], ContactParams())


# ------------------------------------------------------------------------------------------
# plant trajectory
# ------------------------------------------------------------------------------------------
def _plant_run(backend: str, ticks: int = 1000, B: int = 3):
    from stance_sim.model import load_model
    from stance_sim.plant import Plant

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
        for name in ("tendon_force", "fiber_length", "sphere_force", "q", "qdot", "com", "grf"):
            assert np.array_equal(getattr(g, name), getattr(g2, name), equal_nan=True), name
        moved = max(moved, np.abs(r.q - ref[0].q).max())
    assert moved > 1e-3, "the trajectory does not move: the comparison would be vacuous"


@needs_numba
def test_diverged_rows_kernel_matches_numpy_rule():
    rng = np.random.default_rng(9)
    B = 12
    qpos = rng.normal(0, 1, (B, 22))[:, ::2]          # strided like MuJoCo's bound rows
    qvel = rng.normal(0, 50, (B, 10))
    tf = rng.uniform(0, 1000, (B, 70))
    qpos[1, 3] = np.nan
    qvel[2, 0] = np.inf
    qvel[3, 5] = -250.0
    tf[4, 60] = np.nan
    ids = np.array([0, 1, 2, 3, 4, 5, 7, 11])
    ref = ~(np.isfinite(qpos[ids]).all(axis=1) & np.isfinite(qvel[ids]).all(axis=1))
    ref |= np.abs(qvel[ids]).max(axis=1) > 200.0
    ref |= ~np.isfinite(tf[ids]).all(axis=1)
    out = np.empty(ids.size, dtype=bool)
    kernels.diverged_rows(qpos, qvel, tf, ids, 200.0, out)
    assert np.array_equal(out, ref) and out[1:5].all() and not out[0]
