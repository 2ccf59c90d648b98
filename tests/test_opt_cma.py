"""CMA-ES loop with an injected analytic evaluator: convergence, seeding, checkpoint/resume after kill -9."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from stance_optimizer import checkpoint
from stance_optimizer.cma_loop import CmaSettings, Evaluation, run_cma

TARGET = np.array([0.3, -0.2, 0.5, 0.1, -0.4])


def rosen_shift(X: np.ndarray) -> Evaluation:
    """Shifted ellipsoid with a known minimum 0 at TARGET; info mimics the episode fields."""
    d = X - TARGET
    j = np.sum((np.arange(1, X.shape[1] + 1) * d) ** 2, axis=1)
    return Evaluation(j, {"t_fail": 5.0 / (1.0 + j)})


def _same_history(a, b) -> None:
    assert len(a) == len(b)
    for ra, rb in zip(a, b):
        assert ra.generation == rb.generation
        np.testing.assert_array_equal(ra.x, rb.x)
        np.testing.assert_array_equal(ra.j, rb.j)


def test_converges_to_known_minimum():
    res = run_cma(rosen_shift, np.zeros(5), CmaSettings(popsize=10, sigma0=0.3, max_iter=400, seed=3))
    assert res.best_j < 1e-8
    np.testing.assert_allclose(res.best_x, TARGET, atol=1e-4)
    assert res.evaluations == 10 * res.generations
    assert "tolfun" in res.stop or "tolx" in res.stop or "tolfunhist" in res.stop or "tolstagnation" in res.stop


def test_seed_reproducible_and_isolated_from_global_rng():
    s = CmaSettings(popsize=8, sigma0=0.2, max_iter=15, seed=11)
    a = run_cma(rosen_shift, np.zeros(5), s)

    def noisy_neighbour(X):  # draws from the global RNG between ask and tell
        np.random.rand(100)
        return rosen_shift(X)
    b = run_cma(noisy_neighbour, np.zeros(5), s)
    _same_history(a.history, b.history)
    c = run_cma(rosen_shift, np.zeros(5), CmaSettings(popsize=8, sigma0=0.2, max_iter=15, seed=12))
    assert not np.array_equal(a.history[0].x, c.history[0].x)


def test_bad_settings_name_the_field():
    with pytest.raises(ValueError, match="sigma0"):
        run_cma(rosen_shift, np.zeros(5), CmaSettings(sigma0=0.0))
    with pytest.raises(ValueError, match="seed"):
        run_cma(rosen_shift, np.zeros(5), CmaSettings(seed=0))
    with pytest.raises(ValueError, match="non-finite"):
        run_cma(lambda X: np.full(X.shape[0], np.nan), np.zeros(5), CmaSettings(popsize=4, max_iter=2))


def test_resume_rejects_other_settings(tmp_path):
    path = tmp_path / "cma.pkl"
    run_cma(rosen_shift, np.zeros(5), CmaSettings(popsize=6, sigma0=0.2, max_iter=3, seed=5), path)
    with pytest.raises(ValueError, match="popsize"):
        run_cma(rosen_shift, np.zeros(5), CmaSettings(popsize=7, sigma0=0.2, max_iter=6, seed=5), path, resume=True)


CHILD = r"""
import sys, time, numpy as np
sys.path.insert(0, {testdir!r})
from test_opt_cma import rosen_shift
from stance_optimizer.cma_loop import CmaSettings, run_cma
def slow(X):
    time.sleep(0.15)
    return rosen_shift(X)
run_cma(slow, np.zeros(5), CmaSettings(popsize=8, sigma0=0.2, max_iter=30, seed=7), {path!r})
"""


def test_kill9_and_resume_is_bit_identical(tmp_path):
    settings = CmaSettings(popsize=8, sigma0=0.2, max_iter=30, seed=7)
    reference = run_cma(rosen_shift, np.zeros(5), settings)
    path = str(tmp_path / "cma.pkl")
    code = CHILD.format(testdir=os.path.dirname(__file__), path=path)
    proc = subprocess.Popen([sys.executable, "-c", code])
    k = 0
    try:
        t_end = time.monotonic() + 60
        while time.monotonic() < t_end:
            if os.path.exists(path):
                k = len(checkpoint.load(path)["history"])
                if k >= 4:
                    break
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
    finally:
        if proc.poll() is None:
            proc.kill()
    saved = len(checkpoint.load(path)["history"])
    assert 4 <= saved < 30, "the child should have been killed mid-run"
    resumed = run_cma(rosen_shift, np.zeros(5), settings, path, resume=True)
    assert resumed.resumed_from == saved
    _same_history(resumed.history, reference.history)
    assert resumed.best_j == reference.best_j
    np.testing.assert_array_equal(resumed.best_x, reference.best_x)
