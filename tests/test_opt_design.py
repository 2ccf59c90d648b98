"""Gain design (Eq 16–18) and u_ff search (Eq 12–15) machinery with an injected episode function."""
from __future__ import annotations

import types

import numpy as np
import pytest

from stance_controller.gains import GAIN_NAMES, GROUPS, pd_pattern, gains_to_array
from stance_optimizer import gain_design as G
from stance_optimizer import uff_search as U
from stance_optimizer.cma_loop import CmaSettings

GROUPS70 = [GROUPS[i % len(GROUPS)] for i in range(70)]


def test_gain_cost_weights_and_clamp():
    j = G.gain_cost(np.array([0.0, 0.5, 9e-4, 2e-3]), np.array([9e-4, 0.2, 0.0, 1.1e-3]))
    np.testing.assert_allclose(j, [0.0, 5e5 * 0.5 + 50 * 0.2, 0.0, 5e5 * 2e-3 + 50 * 1.1e-3])


def test_parametrisations():
    seed = np.linspace(0.0, 1.7, 18)
    log = G.Parametrisation("log", seed)
    np.testing.assert_allclose(log.to_gains(log.x0())[0], np.maximum(seed, G.LOG_FLOOR))
    np.testing.assert_allclose(log.to_gains(np.full(18, np.log(2.0)))[0], 2 * np.maximum(seed, G.LOG_FLOOR))
    ab = G.Parametrisation("absolute", seed)
    np.testing.assert_array_equal(ab.to_gains(-np.ones(18))[0], np.zeros(18))
    with pytest.raises(ValueError, match="parametrisation"):
        G.Parametrisation("relative", seed)
    with pytest.raises(ValueError, match="seed_gains"):
        G.Parametrisation("log", -seed - 1)


def fake_episodes(duration=5.0):
    """Stands when the ankle-extensor kp per muscle lies near 0.3 and the hip kd near 0.05."""
    ank = GROUPS70.index("ankle_ext")
    hip = GROUPS70.index("hip_flex")
    calls = []

    def run(spec):
        kp, kd = np.atleast_2d(spec.kp), np.atleast_2d(spec.kd)
        err = ((kp[:, ank] - 0.3) / 0.1) ** 2 + ((kd[:, hip] - 0.05) / 0.05) ** 2
        t_fail = np.minimum(duration, duration / (1.0 + err) + 0.1)
        j_fail = np.where(t_fail >= duration, 0.0, (duration - t_fail) / t_fail)
        b = kp.shape[0]
        calls.append(b)
        return types.SimpleNamespace(t_fail=t_fail, j_fail=j_fail, j_stability=0.01 * err,
                                     fail_reason=["" if t >= duration else "com_low" for t in t_fail],
                                     final_posture=np.atleast_2d(spec.initial_posture),
                                     mean_activation=np.atleast_2d(spec.initial_activation))
    run.calls = calls
    return run


def test_design_gains_finds_standing_gains_and_resumes(tmp_path):
    seed = gains_to_array(pd_pattern(1.0, 0.2))[0]
    prob = G.GainProblem(u_ff=np.full(70, 0.05), posture=np.zeros(7), groups=GROUPS70, seed_gains=seed, label="t")
    s = CmaSettings(popsize=12, sigma0=0.5, max_iter=60, seed=5)
    res, gains = G.design_gains(prob, fake_episodes(), s, "log", run_dir=tmp_path, progress=False)
    assert gains.shape == (18,)
    assert gains[GAIN_NAMES.index("kp_ankle_ext")] == pytest.approx(0.3, abs=0.03)
    assert G.best_t_fail(res) == 5.0
    assert res.best_j < 1.0
    # resume of a finished run re-evaluates nothing and returns the same answer
    ep = fake_episodes()
    res2, gains2 = G.design_gains(prob, ep, s, "log", run_dir=tmp_path, resume=True, progress=False)
    assert ep.calls == [] and res2.best_j == res.best_j
    np.testing.assert_array_equal(gains2, gains)


def test_gain_spec_shapes_and_start_state():
    seed = gains_to_array(pd_pattern(1.0, 0.2))[0]
    u = np.linspace(0.01, 0.2, 70)
    prob = G.GainProblem(u_ff=u, posture=np.arange(7) * 0.01, groups=GROUPS70, seed_gains=seed)
    spec = G.make_spec(prob, np.stack([seed, 2 * seed]))
    assert spec.kp.shape == (2, 70)
    np.testing.assert_array_equal(spec.initial_activation[1], u)
    np.testing.assert_array_equal(spec.objective_posture, spec.initial_posture)
    np.testing.assert_allclose(spec.kp[1], 2 * spec.kp[0])
    ext = [i for i, g in enumerate(GROUPS70) if g == "hip_ext"][0]
    flex = [i for i, g in enumerate(GROUPS70) if g == "hip_flex"][0]
    assert spec.kp[0, ext] == 1.0 and spec.kp[0, flex] == 0.5


def test_grid_values():
    g = U.grid_values()
    assert len(g) == 21 and g[0] == 0.0 and g[-1] == 2.0 and g[3] == 0.3
    assert len(U.pd_grid(g, g)) == 441
    with pytest.raises(ValueError, match="step"):
        U.grid_values(step=0)


def fake_uff_episodes(duration):
    """Stands iff P ≥ 0.5; mean activation grows with P (so the norm orders with P)."""
    def run(spec):
        kp = np.atleast_2d(spec.kp)
        P = kp.max(axis=1)
        stood = P >= 0.5
        t = np.where(stood, duration, 0.2 + P)
        act = 0.01 + 0.1 * P[:, None] * np.ones((1, 70))
        return types.SimpleNamespace(t_fail=t, fail_reason=["" if s else "com_low" for s in stood],
                                     mean_activation=act, final_posture=np.atleast_2d(spec.initial_posture) + 0.01,
                                     j_fail=np.zeros(len(t)), j_stability=np.zeros(len(t)))
    return run


def test_uff_search_chunks_checkpoint_resume_and_select(tmp_path):
    pts = U.pd_grid(U.grid_values(0, 1.0, 0.25), U.grid_values(0, 0.5, 0.5))
    q = np.full(7, 0.02)
    cands = U.run_uff_search(pts, q, GROUPS70, fake_uff_episodes(2.0), 2.0, run_dir=tmp_path, chunk=3,
                             progress=False)
    assert len(cands) == 10
    assert [c.stood for c in cands] == [bool(p >= 0.5) for p in pts[:, 0]]
    c = cands[-1]
    assert c.norm_sum_squares == pytest.approx(70 * (0.01 + 0.1 * c.P) ** 2)
    assert c.norm_euclidean == pytest.approx(np.sqrt(c.norm_sum_squares))
    np.testing.assert_allclose(c.posture, q + 0.01)
    back = U.load_candidates(tmp_path)
    assert [b.P for b in back] == [c.P for c in cands] and back[3].fail_reason == cands[3].fail_reason
    # a resume with every chunk done runs no episode
    def boom(spec):
        raise AssertionError("resume re-ran a finished chunk")
    again = U.run_uff_search(pts, q, GROUPS70, boom, 2.0, run_dir=tmp_path, chunk=3, resume=True, progress=False)
    assert [a.t_fail for a in again] == [c.t_fail for c in cands]
    with pytest.raises(ValueError, match="another grid"):
        U.run_uff_search(pts[:4], q, GROUPS70, boom, 2.0, run_dir=tmp_path, chunk=3, resume=True, progress=False)
    sel = U.select_candidates(cands, targets=(0.3, 0.3, 100.0))
    norms = [s[1].norm_sum_squares for s in sel]
    assert len(sel) == 3 and len({id(s[1]) for s in sel}) == 3
    assert all(s[1].stood for s in sel)
    assert norms[2] == max(c.norm_sum_squares for c in cands if c.stood)


def test_uff_spec_uses_eq12_14_pattern():
    spec = U.make_uff_spec(np.array([[1.0, 0.4]]), np.zeros(7), GROUPS70)
    kp, kd = spec.kp[0], spec.kd[0]
    for i, g in enumerate(GROUPS70):
        s = 0.2 if g == "biarticular" else 1.0 if g.endswith("_ext") else 0.5
        assert kp[i] == pytest.approx(s * 1.0) and kd[i] == pytest.approx(s * 0.4)
    assert np.all(spec.u_ff == 0) and np.all(spec.initial_activation == 0)
