"""Episode workers over ROS: 1 vs 2 workers vs direct mode give identical results; a worker
that leaves (or goes silent) mid-generation gets its rows re-dispatched."""
from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

from stance_optimizer import kernels as K
from stance_optimizer.cma_loop import CmaSettings, Evaluation, run_cma
from stance_optimizer.evaluators import DirectBackend, PoolBackend

pytestmark = pytest.mark.ros
rclpy = pytest.importorskip("rclpy")
from stance_optimizer.pool import LocalWorkers, WorkerPool  # noqa: E402
from stance_optimizer import ros_wire  # noqa: E402


def cma_over(backend, header=np.array([0.0])):
    def evaluate(X):
        res, _ = backend.run("analytic", header, X)
        return Evaluation(res[:, 0], {"x0": res[:, 2]})
    return run_cma(evaluate, np.zeros(6), CmaSettings(popsize=10, sigma0=0.3, max_iter=8, seed=4))


def test_wire_round_trip_exact():
    rows = np.random.default_rng(1).normal(size=(3, 5)) * 1e-300
    rid, kernel, header, back = ros_wire.unpack_request(ros_wire.pack_request(2**52 + 7, "episode",
                                                                           np.array([5.0, np.nan]), rows))
    assert rid == 2**52 + 7 and kernel == "episode"
    np.testing.assert_array_equal(back, rows)
    assert header[0] == 5.0 and np.isnan(header[1])
    rid, res, strings, err = ros_wire.unpack_response(ros_wire.pack_response(9, rows, strings=["", "com_low", "x;y"]))
    assert (rid, strings, err) == (9, ["", "com_low", "x;y"], "")
    np.testing.assert_array_equal(res, rows)
    rid, res, strings, err = ros_wire.unpack_response(ros_wire.pack_response(9, None, error="boom"))
    assert res is None and "boom" in err


def test_one_vs_two_workers_vs_direct_identical(ros_domain):
    direct = cma_over(DirectBackend())
    with LocalWorkers(2, kernels="analytic") as lw, WorkerPool(timeout=20) as pool:
        pool.wait_for_workers(2, timeout=30)
        two = cma_over(PoolBackend(pool))
        lw.procs[1].terminate()
        lw.procs[1].wait(10)
        t_end = time.monotonic() + 30
        while len(pool.workers) > 1 and time.monotonic() < t_end:
            pool.refresh()
            pool.executor.spin_once(timeout_sec=0.1)
        assert len(pool.workers) == 1
        one = cma_over(PoolBackend(pool))
    for a, b, c in zip(direct.history, two.history, one.history):
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.x, c.x)
        np.testing.assert_array_equal(a.j, b.j)
        np.testing.assert_array_equal(a.j, c.j)
    assert len(direct.history) == len(two.history) == len(one.history) == 8


def test_worker_leaving_mid_generation_is_redispatched(ros_domain):
    rows = np.random.default_rng(2).normal(size=(12, 4))
    header = np.array([0.3])  # each request takes 0.3 s
    expected = K.analytic_kernel(np.array([0.0]), rows)
    with LocalWorkers(2, kernels="analytic", extra_args=[[], ["--exit-after", "0"]]), \
            WorkerPool(timeout=30, graph_period=0.2, chunk_rows=3) as pool:
        pool.wait_for_workers(2, timeout=30)
        out, _ = pool.run("analytic", header, rows)
        assert pool.redispatched >= 1
        assert any("left the graph" in line for line in pool.log)
    np.testing.assert_array_equal(out, expected)


def test_silent_worker_times_out_and_is_redispatched(ros_domain):
    rows = np.random.default_rng(3).normal(size=(8, 4))
    expected = K.analytic_kernel(np.array([0.0]), rows)
    with LocalWorkers(2, kernels="analytic") as lw, WorkerPool(timeout=5.0, chunk_rows=4) as pool:
        pool.wait_for_workers(2, timeout=30)
        os.kill(lw.procs[0].pid, signal.SIGSTOP)  # alive on the graph, but never answers
        try:
            t0 = time.monotonic()
            out, _ = pool.run("analytic", np.array([0.0]), rows)
            assert time.monotonic() - t0 < 15
        finally:
            os.kill(lw.procs[0].pid, signal.SIGKILL)
        assert pool.redispatched >= 1
        assert any("did not answer" in line for line in pool.log)
    np.testing.assert_array_equal(out, expected)


def test_kernel_error_is_reported(ros_domain):
    with LocalWorkers(1, kernels="analytic"), WorkerPool(timeout=20) as pool:
        pool.wait_for_workers(1, timeout=30)
        with pytest.raises(RuntimeError, match="not offered"):
            pool.run("episode", np.zeros(10), np.zeros((1, K.EPISODE_P)))
