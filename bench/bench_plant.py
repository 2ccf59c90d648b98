"""Time Plant.step (one control tick of every simulation, the node's path) for the compiled and
the numpy reference backend in one run.

Usage: .venv/bin/python bench/bench_plant.py [--sizes 1 20 441] [--ticks N] [--repeats 3]

For each B and backend: a plant is reset to the model's default posture (heel/toe failure events
off, so every simulation keeps running) and stepped for ``ticks`` control ticks (2 physics steps
each) at a constant excitation. Printed per physics step: wall time (best of ``repeats``) and this
process's CPU time (robust to other load), and the throughput in simulated seconds per wall
second summed over the B simulations; then the first-call cost of the compiled kernels (a fresh
cache and the on-disk cache, each in a new process); last, the numpy/numba time ratio per step.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from stance_sim.physics.model import load_model
from stance_sim.physics.plant import Plant

DEFAULT_TICKS = {1: 400, 20: 100, 441: 10}


def measure(model, B: int, backend: str, ticks: int, repeats: int) -> dict:
    plant = Plant(model, n_sims=B, backend=backend, failure_spheres=())
    u = np.full((B, plant.n_muscles), 0.05)
    q = model.posture_vector()
    best = best_cpu = float("inf")
    for _ in range(repeats):
        plant.reset(q, 0.05)
        plant.step(u)   # first tick outside the timing (loads the compiled kernels)
        t0, c0 = time.perf_counter(), time.process_time()
        for _ in range(ticks):
            plant.step(u)
        best = min(best, time.perf_counter() - t0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    n = ticks * plant.substeps
    plant.close()
    return {"wall": best / n * 1e6, "cpu": best_cpu / n * 1e6, "throughput": B * ticks * plant.control_period / best,
            "running": int((~plant.failed).sum())}


def first_call_cost(fresh: bool) -> float:
    code = ("import time, numpy as np; t0 = time.perf_counter();"
            "from stance_sim.physics.model import load_model; from stance_sim.physics.plant import Plant;"
            "m = load_model(); p = Plant(m, 2, backend='numba'); p.reset(m.posture_vector(), 0.05);"
            "p.step(np.full((2, 70), 0.05)); print(time.perf_counter() - t0)")
    env = dict(os.environ)
    if fresh:
        env["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="stance-numba-")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 20, 441])
    ap.add_argument("--ticks", type=int, default=None)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args(argv)
    model = load_model()
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"bench_plant: {os.cpu_count()} CPUs; uptime: {load}")
    print(f"{'B':>4} {'backend':>8} {'ticks':>6} {'µs/step':>9} {'cpu µs':>9} {'sim-s/s':>8} running")
    res = {}
    for B in a.sizes:
        ticks = a.ticks or DEFAULT_TICKS.get(B, 50)
        for backend in ("numpy", "numba"):
            r = res[(B, backend)] = measure(model, B, backend, ticks if backend == "numba" else max(ticks // 4, 5),
                                            a.repeats)
            print(f"{B:>4} {backend:>8} {ticks:>6} {r['wall']:>9.1f} {r['cpu']:>9.1f} {r['throughput']:>8.2f} "
                  f"{r['running']}/{B}", flush=True)
    print(f"first call of the compiled plant (reset + one tick, new process): "
          f"{first_call_cost(True):.1f} s with an empty cache, {first_call_cost(False):.2f} s from the on-disk cache")
    print("numpy/numba time ratio per physics step: " + ", ".join(
        f"B={B}: {res[(B, 'numpy')]['wall'] / res[(B, 'numba')]['wall']:.1f}" for B in a.sizes))
    return 0


if __name__ == "__main__":
    sys.exit(main())
