"""Activation dynamics (Eq 3-4): T2 table (OpenSim 4.6), clamping, stability."""
from __future__ import annotations

import numpy as np
import pytest

from stance_sim.physics.activation import activation_derivative, activation_step

T2_T = [0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.31, 0.32, 0.35, 0.4, 0.5, 0.6]
T2_A = [0.293865, 0.442627, 0.619982, 0.848800, 0.960151, 0.996818, 0.999739, 0.655420, 0.472431,
        0.229532, 0.098471, 0.030576, 0.015442]


def run_t2(dt: float, n: int = 1) -> dict[float, np.ndarray]:
    a = np.full(n, 0.01)
    out = {}
    for k in range(int(round(0.6 / dt))):
        u = 1.0 if k * dt < 0.3 - 1e-12 else 0.01
        a = activation_step(a, np.full(n, u), dt)
        out[round((k + 1) * dt, 9)] = a
    return out


@pytest.mark.parametrize("dt", [0.00025, 0.0005])
def test_t2_table(dt):
    out = run_t2(dt, n=3)
    got = np.array([out[t] for t in T2_T])
    assert got.shape == (13, 3)
    assert np.max(np.abs(got - np.array(T2_A)[:, None])) < 1e-3


def test_t2_second_order():
    err = [max(abs(float(run_t2(dt)[t][0]) - r) for t, r in zip(T2_T, T2_A)) for dt in (0.001, 0.0005, 0.00025)]
    assert err[0] / err[1] > 3.0 and err[1] / err[2] > 3.0, err


def test_derivative_values():
    # activating: δ = t_act (0.5 + 1.5 a); deactivating: t_dact / (0.5 + 1.5 a)
    assert activation_derivative(0.5, 1.0) == pytest.approx(0.5 / (0.02 * 1.25))
    assert activation_derivative(0.5, 0.2) == pytest.approx(-0.3 / (0.04 / 1.25))
    # clipping of u and a to [0.01, 1] (OpenSim 3.x): no wind-up below 0.01, no growth above 1
    assert activation_derivative(0.01, 0.0) == pytest.approx(0.0)
    assert activation_derivative(0.01, -3.0) == pytest.approx(0.0)
    assert activation_derivative(0.5, 1.5) == pytest.approx(activation_derivative(0.5, 1.0))
    assert activation_derivative(0.0, 1.0) == pytest.approx(0.99 / (0.02 * (0.5 + 0.015)))


def test_step_bounds_and_monotone():
    rng = np.random.default_rng(1)
    a = rng.uniform(-0.5, 1.5, (20, 70))
    u = rng.uniform(-0.5, 1.5, (20, 70))
    for dt in (1e-4, 5e-4, 1e-3, 0.05, 10.0):
        an = activation_step(a, u, dt)
        assert an.shape == (20, 70)
        assert np.all((an >= 0.01) & (an <= 1.0))
        ac, uc = np.clip(a, 0.01, 1), np.clip(u, 0.01, 1)
        # moves towards u, never past it
        assert np.all((an - ac) * (uc - ac) >= -1e-15)
        assert np.all((an - uc) * (ac - uc) >= -1e-15)
    np.testing.assert_allclose(activation_step(a, u, 10.0), np.clip(u, 0.01, 1), atol=1e-12)


def _rk4_reference(a0, u, dt, n=1000):
    a = a0.copy()
    h = dt / n
    for _ in range(n):
        k1 = activation_derivative(a, u)
        k2 = activation_derivative(a + 0.5 * h * k1, u)
        k3 = activation_derivative(a + 0.5 * h * k2, u)
        k4 = activation_derivative(a + h * k3, u)
        a = a + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return a


def test_step_matches_fine_integration():
    """One step vs RK4 with 1000 sub-steps: small local error, local order > 2 (a second-order scheme)."""
    a0 = np.array([0.01, 0.3, 0.9, 0.6])
    u = np.array([1.0, 0.05, 0.2, 0.9])
    e1 = np.abs(activation_step(a0, u, 1e-3) - _rk4_reference(a0, u, 1e-3))
    e05 = np.abs(activation_step(a0, u, 5e-4) - _rk4_reference(a0, u, 5e-4))
    assert np.max(e05) < 2.5e-4
    assert np.all(e1 / e05 > 5.0), e1 / e05  # Euler-like (first-order) schemes give 4


def test_bad_arguments():
    with pytest.raises(ValueError, match="dt"):
        activation_step(0.1, 0.2, 0.0)
    with pytest.raises(ValueError, match="t_act"):
        activation_step(0.1, 0.2, 1e-3, t_act=-1)
    with pytest.raises(ValueError, match="a_min"):
        activation_derivative(0.1, 0.2, a_min=1.5)
