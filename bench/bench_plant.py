"""Time Plant.step for B = 1, 20, 441 simulations with the numpy and the numba backend in one run.

Usage: .venv/bin/python bench/bench_plant.py [--sizes 1 20 441] [--ticks N] [--repeats 3] [--no-compile]

For each B and backend: a plant is reset to the model's default posture (heel/toe failure events
off, so every simulation keeps running) and stepped for ``ticks`` control ticks (2 physics steps
each) at a constant excitation. Printed per physics step (wall time, best of ``repeats``): total,
MuJoCo (``Batch.step``), muscles (fibre update), contact (sphere forces, point velocities, foot
wrenches, force write-back) and the rest (activation, failure checks, Python glue); the CPU time
of this process per physics step (robust to other load on the machine); the throughput in
simulated seconds per wall second, summed over the B simulations. Then the kernel compile time
(fresh cache and on-disk cache, each in a new process), and last the numpy/numba time ratio.
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from stance_sim.model import load_model
from stance_sim.plant import Plant

DEFAULT_TICKS = {1: 400, 20: 200, 441: 30}


class _TimedBatch:
    """Forwards to a mujoco.batch.Batch, accumulating the wall time of ``step``."""

    def __init__(self, batch, acc: dict):
        self._batch = batch
        self._acc = acc

    def step(self, *args, **kwargs):
        t0 = time.perf_counter()
        self._batch.step(*args, **kwargs)
        self._acc["mujoco"] += time.perf_counter() - t0

    def __getattr__(self, name):
        return getattr(self._batch, name)


def _timed(fn, acc: dict, key: str):
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        acc[key] += time.perf_counter() - t0
        return out
    return wrapper


def measure(model, B: int, backend: str, ticks: int, repeats: int) -> dict:
    """Best-of-``repeats`` split (s per physics step) and throughput for one plant."""
    plant = Plant(model, n_sims=B, backend=backend, failure_spheres=())
    acc = {"mujoco": 0.0, "muscles": 0.0, "contact": 0.0}
    plant.batch = _TimedBatch(plant.batch, acc)
    plant._update_muscles = _timed(plant._update_muscles, acc, "muscles")
    plant._compute_contact = _timed(plant._compute_contact, acc, "contact")
    plant._apply_forces = _timed(plant._apply_forces, acc, "contact")
    q = model.posture_vector()
    u = np.full((B, plant.n_muscles), 0.05)
    best = None
    for _ in range(repeats):
        plant.reset(q, 0.05)
        plant.step(u)   # first tick outside the timing (compiles the kernels on a first call)
        for k in acc:
            acc[k] = 0.0
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(ticks):
            plant.step(u)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        n = ticks * plant.substeps
        row = {"total": wall / n, "cpu": cpu / n, **{k: v / n for k, v in acc.items()},
               "running": int((~plant.failed).sum()),
               "throughput": B * ticks * plant.control_period / wall}
        row["rest"] = row["total"] - row["mujoco"] - row["muscles"] - row["contact"]
        if best is None or row["total"] < best["total"]:
            best = row
    return best


_COMPILE_SNIPPET = """
import time, numpy as np
t0 = time.perf_counter()
from stance_sim.model import load_model
from stance_sim.plant import Plant
m = load_model(); p = Plant(m, n_sims=2, backend='numba'); t1 = time.perf_counter()
p.reset(m.posture_vector(), 0.05); p.step(np.full((2, p.n_muscles), 0.05)); t2 = time.perf_counter()
m0 = load_model(); q = Plant(m0, n_sims=2, backend='numpy'); q.reset(m0.posture_vector(), 0.05)
t3 = time.perf_counter(); q.step(np.full((2, q.n_muscles), 0.05)); t4 = time.perf_counter()
print((t2 - t1) - (t4 - t3))
"""


def compile_times() -> tuple[float, float]:
    """Seconds the first numba reset+step costs beyond numpy's: fresh cache, then on-disk cache."""
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        env.pop("STANCE_BACKEND", None)
        for _ in range(2):
            res = subprocess.run([sys.executable, "-c", _COMPILE_SNIPPET], env=env, capture_output=True,
                                 text=True, check=True)
            out.append(float(res.stdout.strip().splitlines()[-1]))
    return out[0], out[1]


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 20, 441])
    ap.add_argument("--ticks", type=int, default=None, help="control ticks per repeat (default per B)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--no-compile", action="store_true", help="skip the compile-time measurement")
    args = ap.parse_args(argv)
    model = load_model()
    print(f"Plant.step, {os.cpu_count()} CPUs, MuJoCo nthread = min(B, 2), dt 0.5 ms, 2 physics steps per tick;"
          f" times per physics step (wall, best of {args.repeats}) in µs")
    print(f"{'B':>4} {'backend':>7} {'ticks':>5} {'total':>9} {'mujoco':>9} {'muscles':>9} {'contact':>9} "
          f"{'rest':>8} {'cpu':>9} {'sim-s/s':>8} {'running':>7}")
    ratios = []
    for B in args.sizes:
        ticks = args.ticks or DEFAULT_TICKS.get(B, max(20, 4000 // B))
        rows = {}
        for backend in ("numpy", "numba"):
            r = measure(model, B, backend, ticks, args.repeats)
            rows[backend] = r
            us = {k: r[k] * 1e6 for k in ("total", "mujoco", "muscles", "contact", "rest", "cpu")}
            print(f"{B:>4} {backend:>7} {ticks:>5} {us['total']:>9.1f} {us['mujoco']:>9.1f} {us['muscles']:>9.1f} "
                  f"{us['contact']:>9.1f} {us['rest']:>8.1f} {us['cpu']:>9.1f} {r['throughput']:>8.2f} "
                  f"{r['running']:>4}/{B}")
        ratios.append((B, rows["numpy"]["total"] / rows["numba"]["total"],
                       (rows["numpy"]["total"] - rows["numpy"]["mujoco"])
                       / (rows["numba"]["total"] - rows["numba"]["mujoco"])))
    if not args.no_compile:
        cold, warm = compile_times()
        print(f"numba first-call cost (reset + one tick, beyond numpy): {cold:.1f} s with an empty cache, "
              f"{warm:.2f} s from the on-disk cache")
    print("numpy/numba time ratio per physics step (total | non-MuJoCo part): "
          + ", ".join(f"B={B}: {t:.2f} | {o:.1f}" for B, t, o in ratios))


if __name__ == "__main__":
    main()
