"""Optimizer throughput: the same generation of gain candidates through direct mode, the batch
workers and the graph backend, in one run.

    .venv/bin/python bench/bench_graph_backend.py [--candidates 8] [--duration 1.0] [--parallel 2]

The candidates are the shipped preset's gains scaled by factors spread over 0.5–2 (so some fall,
some stand; every backend runs exactly the same episodes). Timed: one `run("episode", …)` call
per backend after its processes are up (start-up excluded; it is printed too). Backends:
direct (this process, one batch, nthread = --parallel), workers (--parallel `stance-worker`
processes, `WorkerPool`), graph (--parallel plant + controller graphs, `GraphBackend`). The J of
every backend is checked equal to direct mode's, bit for bit. The last line prints episodes per
wall second and sim seconds per wall second of each.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]


def rows_for(model, n: int, duration: float):
    sys.path.insert(0, str(REPO / "tests"))
    from ros_util import episode_spec
    from stance_controller.episode import EpisodeConfig
    from stance_optimizer.kernels import pack_episode_header, pack_episode_rows
    from stance_sim.schema.preset import default_preset_path

    spec, p = episode_spec(model, default_preset_path())
    factors = np.geomspace(0.5, 2.0, n)
    rows = np.repeat(pack_episode_rows(spec), n, axis=0)
    rows[:, 154:294] *= factors[:, None]
    header = pack_episode_header(EpisodeConfig(duration=duration, tau_fb=p.tau_fb, tau_trans=p.tau_trans))
    return header, rows


def timed(backend, header, rows):
    from stance_optimizer.gain_design import gain_cost
    from stance_optimizer.kernels import unpack_episode_results

    t0 = time.perf_counter()
    r = unpack_episode_results(*backend.run("episode", header, rows))
    wall = time.perf_counter() - t0
    return wall, gain_cost(r.j_fail, r.j_stability), float(np.sum(r.t_fail))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--candidates", type=int, default=8)
    ap.add_argument("--duration", type=float, default=1.0, help="s of sim time per episode")
    ap.add_argument("--parallel", type=int, default=2, help="threads / workers / graphs")
    args = ap.parse_args(argv)
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(40 + os.getpid() % 50))
    from stance_optimizer.evaluators import DirectBackend, PoolBackend
    from stance_optimizer.graph_backend import GraphBackend, LocalGraphs
    from stance_optimizer.pool import LocalWorkers, WorkerPool
    from stance_sim.physics.model import load_model

    model = load_model()
    header, rows = rows_for(model, args.candidates, args.duration)
    print(f"{args.candidates} candidates × {args.duration:g} s, parallel {args.parallel}; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs", flush=True)
    res = {}
    res["direct"] = timed(DirectBackend(nthread=args.parallel), header, rows)
    print(f"direct:  {res['direct'][0]:.1f} s", flush=True)
    t0 = time.perf_counter()
    with LocalWorkers(args.parallel, kernels="episode", nthread=1), WorkerPool() as pool:
        pool.wait_for_workers(args.parallel, timeout=120)
        up = time.perf_counter() - t0
        res["workers"] = timed(PoolBackend(pool), header, rows)
    print(f"workers: {res['workers'][0]:.1f} s (start-up {up:.1f} s)", flush=True)
    t0 = time.perf_counter()
    with LocalGraphs(args.parallel) as graphs, GraphBackend(graphs.namespaces, model) as backend:
        up = time.perf_counter() - t0
        res["graph"] = timed(backend, header, rows)
    print(f"graph:   {res['graph'][0]:.1f} s (start-up {up:.1f} s)", flush=True)
    for k in ("workers", "graph"):
        same = np.array_equal(res[k][1], res["direct"][1])
        print(f"J {k} == direct (bit for bit): {same}")
    sim = res["direct"][2]
    print("throughput: " + ", ".join(
        f"{k} {args.candidates / w:.2f} episodes/s ({sim / w:.2f} sim s/s)" for k, (w, _, _) in res.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
