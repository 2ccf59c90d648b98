"""Controller core: gain groups (Eq 11–14), the delayed PD controller (Eq 5, 9–10)."""
from __future__ import annotations

import numpy as np
import pytest

from stance_controller.gains import GAIN_NAMES, GROUPS, expand_gains, gains_to_array, pd_pattern
from stance_controller.neural import NeuralController, expand_pairs
from stance_sim.errors import PresetError


# ---------------------------------------------------------------- gains
def test_gain_names():
    assert len(GROUPS) == 9 and len(GAIN_NAMES) == 18 and len(set(GAIN_NAMES)) == 18
    assert GAIN_NAMES[:4] == ("kp_lumbar_ext", "kd_lumbar_ext", "kp_lumbar_flex", "kd_lumbar_flex")
    assert GAIN_NAMES[-2:] == ("kp_biarticular", "kd_biarticular")


def test_pd_pattern_eq12_14():
    g = pd_pattern(1.3, 0.7)
    assert set(g) == set(GAIN_NAMES)
    for joint in ("lumbar", "hip", "knee", "ankle"):
        assert g[f"kp_{joint}_ext"] == 1.3 and g[f"kd_{joint}_ext"] == 0.7
        assert g[f"kp_{joint}_flex"] == pytest.approx(0.65) and g[f"kd_{joint}_flex"] == pytest.approx(0.35)
    assert g["kp_biarticular"] == pytest.approx(0.26) and g["kd_biarticular"] == pytest.approx(0.14)
    # batched P, D
    gb = gains_to_array(pd_pattern(np.array([1.0, 2.0]), np.array([0.5, 0.1])))
    assert gb.shape == (2, 18)
    assert np.allclose(gb[1], gains_to_array(pd_pattern(2.0, 0.1))[0])


def test_expand_gains_to_muscles():
    groups = [GROUPS[i % 9] for i in range(70)]
    rng = np.random.default_rng(0)
    arr = rng.uniform(0, 1, (3, 18))
    kp, kd = expand_gains(arr, groups)
    assert kp.shape == kd.shape == (3, 70)
    for m, g in enumerate(groups):
        assert np.array_equal(kp[:, m], arr[:, GAIN_NAMES.index(f"kp_{g}")])
        assert np.array_equal(kd[:, m], arr[:, GAIN_NAMES.index(f"kd_{g}")])
    # dict input of scalars gives B = 1 and the same numbers as the array path
    d = dict(zip(GAIN_NAMES, arr[1]))
    kp1, kd1 = expand_gains(d, groups)
    assert kp1.shape == (1, 70) and np.array_equal(kp1[0], kp[1]) and np.array_equal(kd1[0], kd[1])
    with pytest.raises(PresetError, match="unknown muscle group"):
        expand_gains(arr, groups[:-1] + ["neck_ext"])
    with pytest.raises(PresetError, match="missing"):
        expand_gains({k: 0.1 for k in GAIN_NAMES[:-1]}, groups)
    with pytest.raises(PresetError, match="non-finite"):
        expand_gains(np.full(18, np.nan), groups)


def test_expand_pairs():
    pair_index = np.repeat(np.arange(35), 2)[::-1].copy()
    vals = np.arange(70.0).reshape(2, 35)
    u = expand_pairs(vals, pair_index)
    assert u.shape == (2, 70)
    assert np.array_equal(u[:, 0], vals[:, 34]) and np.array_equal(u[:, 69], vals[:, 0])
    with pytest.raises(ValueError, match="pair_index"):
        expand_pairs(vals, np.array([35]))


# ---------------------------------------------------------------- NeuralController
def _controller(B=2, M=5, tau_fb=0.04, tau_trans=0.04, period=0.001, seed=1):
    rng = np.random.default_rng(seed)
    L0 = rng.uniform(0.1, 0.5, (B, M))
    ctrl = NeuralController(
        n_sims=B, n_muscles=M, period=period, tau_fb=tau_fb, tau_trans=tau_trans,
        u_ff=rng.uniform(0.01, 0.2, (B, M)), kp=rng.uniform(0, 2, (B, M)), kd=rng.uniform(0, 2, (B, M)),
        L0=L0, v_max=rng.uniform(0.5, 3.0, M),
    )
    return ctrl, L0, rng


def test_controller_formula_without_delay():
    ctrl, L0, rng = _controller(tau_fb=0.0, tau_trans=0.0)
    L = L0 * rng.uniform(0.95, 1.05, L0.shape)
    Ld = rng.normal(0, 0.1, L0.shape)
    ctrl.reset(L0)
    u = ctrl.step(L, Ld)
    expected = np.clip(ctrl.u_ff + ctrl.kp * (L - L0) / L0 + ctrl.kd * Ld / ctrl.v_max, 0.01, 1.0)
    assert np.allclose(u, expected, rtol=1e-14, atol=0)


@pytest.mark.parametrize("tau_fb,tau_trans,period", [(0.04, 0.04, 0.001), (0.04, 0.04, 0.0005),
                                                     (0.003, 0.0, 0.001), (0.0, 0.002, 0.001)])
def test_step_shows_up_after_total_delay(tau_fb, tau_trans, period):
    ctrl, L0, _ = _controller(tau_fb=tau_fb, tau_trans=tau_trans, period=period)
    n = ctrl.total_delay_ticks
    assert n == round((tau_fb + tau_trans) / period)
    L_init = L0 * 1.01
    ctrl.reset(L_init)
    u_rest = ctrl.initial_excitation(L_init)
    k_step = 7
    L_step = L0 * 1.03
    outs = []
    for k in range(k_step + n + 5):
        L = L_init if k < k_step else L_step
        outs.append(ctrl.step(L, np.zeros_like(L)))
    u_new = ctrl.excitation_for_future(L_step, np.zeros_like(L_step))
    assert not np.allclose(u_new, u_rest)
    for k, u in enumerate(outs):
        assert np.array_equal(u, u_rest if k < k_step + n else u_new), (k, n)


def test_future_path_bit_identical_to_step_path():
    ctrl, L0, rng = _controller(B=3, M=70)
    ctrl.reset(L0)
    n = ctrl.total_delay_ticks
    pending: dict[int, np.ndarray] = {}
    for k in range(3 * n + 10):
        L = L0 * (1.0 + 0.02 * np.sin(0.1 * k + rng.normal(0, 1, L0.shape)))
        Ld = rng.normal(0, 0.2, L0.shape)
        pending[k + n] = ctrl.excitation_for_future(L, Ld)
        u = ctrl.step(L, Ld)
        expected = pending.pop(k) if k >= n else ctrl.initial_excitation(L0)
        assert np.array_equal(u, expected), k


def test_controller_clips_to_activation_bounds_and_validates():
    ctrl, L0, _ = _controller(tau_fb=0.0, tau_trans=0.0)
    ctrl.reset(L0)
    low = ctrl.step(L0 * 0.5, np.zeros_like(L0) - 5.0)    # PD far below 0
    high = ctrl.step(L0 * 1.5, np.zeros_like(L0) + 5.0)   # PD far above 1
    assert low.min() == 0.01 and high.max() == 1.0         # clipped to [a_min, 1]
    assert (low == 0.01).any() and (high == 1.0).any()
    with pytest.raises(ValueError, match="tau|divide"):
        _controller(tau_fb=0.04, period=0.0003)
    with pytest.raises(ValueError, match="L0"):
        NeuralController(1, 3, 0.001, 0.0, 0.0, 0.1, 1.0, 1.0, np.array([0.1, 0.0, 0.2]), np.ones(3))
    with pytest.raises(ValueError, match="v_max"):
        NeuralController(1, 3, 0.001, 0.0, 0.0, 0.1, 1.0, 1.0, 0.1, np.ones(4))
    with pytest.raises(RuntimeError, match="reset"):
        NeuralController(1, 3, 0.001, 0.0, 0.0, 0.1, 1.0, 1.0, 0.1, np.ones(3)).step(np.ones((1, 3)),
                                                                                    np.ones((1, 3)))
    with pytest.raises(ValueError, match="shape"):
        ctrl.step(np.ones((2, 4)), np.ones((2, 4)))


def test_gain_change_acts_on_sensing_not_on_excitations_in_flight():
    ctrl, L0, _ = _controller(B=1, M=3, tau_fb=0.002, tau_trans=0.003)
    ctrl.reset(L0)
    L = L0 * 1.05
    for _ in range(10):
        before = ctrl.step(L, np.zeros_like(L))
    ctrl.set_params(kp=ctrl.kp * 2.0)
    outs = [ctrl.step(L, np.zeros_like(L)) for _ in range(5)]
    for k in range(ctrl.n_trans):
        assert np.array_equal(outs[k], before)      # already in the transmission line
    assert not np.allclose(outs[ctrl.n_trans], before)


def test_ticks_helper():
    from stance_sim.physics.timing import ticks
    assert [ticks(0.04, p) for p in (0.001, 0.0005, 0.00025)] == [40, 80, 160]
    assert ticks(0.0, 0.001) == 0 and ticks(60.0, 0.0005) == 120000 and ticks(0.3, 0.1) == 3
    for args, msg in [((0.04, 0.0003), "does not divide"), ((0.04, 0.0), "period"),
                      ((-0.01, 0.001), "duration"), ((float("nan"), 0.001), "duration"),
                      ((0.04, float("inf")), "period"), (("x", 0.001), "numbers")]:
        with pytest.raises(ValueError, match=msg):
            ticks(*args)
    # 1e-9 relative: a rounding-level mismatch passes, a 1e-7 one does not
    assert ticks(0.04 * (1 + 1e-12), 0.001) == 40
    with pytest.raises(ValueError):
        ticks(0.04 * (1 + 1e-7), 0.001)


def test_cores_do_not_import_rclpy():
    import subprocess
    import sys
    code = ("import sys; import stance_controller.schedule, stance_controller.gains, stance_controller.neural, "
            "stance_sim.schema.preset, stance_sim.physics.contact, stance_sim.physics.timing; "
            "print('rclpy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60,
                         env={**__import__("os").environ, "PYTHONPATH": ":".join(sys.path)})
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"
