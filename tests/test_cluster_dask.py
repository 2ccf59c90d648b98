"""`--backend dask`: kernel rows on dask.distributed workers (a LocalCluster of 2 worker
processes here) give the same numbers as direct mode, bit for bit, and a worker killed
mid-generation costs only a re-run of its chunk."""
from __future__ import annotations

import os
import signal
import threading
import time

import numpy as np
import pytest

distributed = pytest.importorskip("distributed", reason="the optional dask extra is not installed "
                                  "(pip install 'distributed>=2024.1')")

from stance_optimizer import kernels as K  # noqa: E402
from stance_optimizer.cma_loop import CmaSettings, Evaluation, run_cma  # noqa: E402
from stance_optimizer.dask_backend import DaskBackend  # noqa: E402
from stance_optimizer.evaluators import DirectBackend, EpisodeEvaluator  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    c = distributed.Client(cluster)
    c.wait_for_workers(2, timeout=60)
    yield c
    c.close()
    cluster.close()


def _episode_case():
    from ros_util import REPO, episode_spec, model
    from stance_controller.episode import EpisodeConfig
    mdl = model()
    spec, p = episode_spec(mdl, REPO / "models" / "presets" / "default.yaml")
    rows = np.repeat(K.pack_episode_rows(spec), 5, axis=0)
    rows[:, 154:224] *= np.array([[0.2], [0.9], [1.0], [1.1], [3.0]])   # kp scaled per row
    return rows, EpisodeConfig(duration=0.1, tau_fb=p.tau_fb, tau_trans=p.tau_trans, activation_window=(0.05, 0.1))


def test_episodes_on_dask_equal_direct_mode(client):
    rows, cfg = _episode_case()
    header = K.pack_episode_header(cfg)
    direct, d_reasons = DirectBackend(nthread=1).run("episode", header, rows)
    with DaskBackend(client, nthread=1, chunk_rows=2) as backend:   # 3 tasks over 2 workers
        remote, r_reasons = backend.run("episode", header, rows)
        ev = EpisodeEvaluator(backend, cfg)
    assert remote.shape == (5, K.EPISODE_R)
    np.testing.assert_array_equal(remote, direct)
    assert r_reasons == d_reasons
    assert ev.header.tobytes() == header.tobytes()


def _cma(backend):
    def evaluate(X):
        res, _ = backend.run("analytic", np.array([0.0]), X)
        return Evaluation(res[:, 0], {"x0": res[:, 2]})
    return run_cma(evaluate, np.zeros(6), CmaSettings(popsize=10, sigma0=0.3, max_iter=5, seed=4))


def test_cma_generations_on_dask_equal_direct(client):
    direct = _cma(DirectBackend())
    with DaskBackend(client) as backend:
        remote = _cma(backend)
    assert len(direct.history) == len(remote.history) == 5
    for a, b in zip(direct.history, remote.history):
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.j, b.j)


def test_worker_killed_mid_generation_is_survived(client):
    rows = np.random.default_rng(5).normal(size=(16, 4))
    header = np.array([1.0])   # every chunk sleeps 1 s: the kill lands while chunks run
    expected = K.analytic_kernel(np.array([0.0]), rows)
    pids = client.run(os.getpid)                      # worker address → pid
    victim = sorted(pids.values())[0]
    out = {}

    def generation():
        with DaskBackend(client, chunk_rows=2) as backend:   # 8 chunks over 2 workers: ~4 s
            out["res"] = backend.run("analytic", header, rows)

    th = threading.Thread(target=generation)
    th.start()
    time.sleep(1.5)
    os.kill(victim, signal.SIGKILL)
    th.join(timeout=90)
    assert not th.is_alive(), "the generation did not finish after a worker was killed"
    res, _ = out["res"]
    np.testing.assert_array_equal(res, expected)
    # the nanny restarts the killed worker; the cluster is whole again for later generations
    client.wait_for_workers(2, timeout=60)
    assert victim not in client.run(os.getpid).values()


def test_robust_design_on_dask_equals_direct_mode(client, tmp_path):
    """A tiny robust design (noise-free and noisy cells, the limit-cycle term: the sway block
    travels) on dask workers gives the direct-mode candidates bit for bit."""
    import json
    from stance_sim.schema.preset import load_preset, resolve_preset
    from stance_sim.physics.model import load_model
    from stance_optimizer.robust_design import RobustSettings, RobustStage, run_robust
    from stance_optimizer.robust_ensemble import Condition, NoiseProfile
    from stance_optimizer.robust_param import RobustParametrisation, RobustSeed
    mdl = load_model()
    preset = load_preset(resolve_preset("default"), pair_names=list(mdl.pair_names))
    param = RobustParametrisation(RobustSeed.from_preset(preset, mdl, NoiseProfile(sensory_noise=1e-4)))
    conds = (Condition(1.0, 0.0, None), Condition(0.9, 0.01, 2))
    settings = RobustSettings(stages=(RobustStage(0.2, 1, 0.2, conds),), popsize=4, validate_duration=0.3,
                              validate_conditions=conds, validate_top=1)

    def runner(backend):
        return lambda cfg, window=None: EpisodeEvaluator(backend, cfg, sway_window=window)
    direct = run_robust(param, runner(DirectBackend(nthread=1)), settings, tmp_path / "d", progress=False)
    with DaskBackend(client, nthread=1, chunk_rows=2) as backend:
        remote = run_robust(param, runner(backend), settings, tmp_path / "r", progress=False)
    np.testing.assert_array_equal(direct.stages[0].history[0].j, remote.stages[0].history[0].j)
    np.testing.assert_array_equal(direct.stages[0].history[0].info["sway"], remote.stages[0].history[0].info["sway"])
    assert json.dumps(direct.candidates) == json.dumps(remote.candidates)
