"""Time the fibre update of B = 1, 20, 441 simulations × 70 muscles: the numpy reference
(MillardMuscles.step, compliant and rigid) and the compiled row kernel the plant runs
(kernels.muscle_row_compliant_ws, one call per simulation, one scratch for all calls).

Usage: .venv/bin/python bench/bench_muscles.py [--steps N] [--sizes 1 20 441]
Prints µs per step for the whole batch and per simulation-step of the compiled kernel; last, the
numpy/compiled ratio of the compliant update.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from stance_sim.physics import kernels
from stance_sim.physics.muscles import A_FORCE_MIN, MillardMuscles, MuscleParams


def toy_like_params(m: int = 70, seed: int = 0) -> MuscleParams:
    """70 muscles spanning the model's ranges (l_o 0.02-0.52 m, l_s/l_o 0.2-12, α_o 0-0.4 rad)."""
    rng = np.random.default_rng(seed)
    l_o = rng.uniform(0.02, 0.52, m)
    l_s = l_o * np.exp(rng.uniform(np.log(0.2), np.log(12.0), m))
    return MuscleParams.from_arrays(rng.uniform(100, 3000, m), l_o, l_s, rng.uniform(0, 0.4, m), 10.0)


def time_step(p: MuscleParams, B: int, tendon: str, steps: int, dt: float = 5e-4) -> tuple[float, float]:
    """Median-of-3 µs per step over ``steps`` steps of a quiet-stance-like excitation; extra-iteration share."""
    m = MillardMuscles(p, B, dt, tendon=tendon)
    rng = np.random.default_rng(1)
    L0 = (p.l_s * 1.02 + p.l_o * np.cos(p.alpha_o)) * (1 + 0.02 * rng.standard_normal((B, p.n_muscles)))
    a0 = rng.uniform(0.01, 0.3, (B, p.n_muscles))
    m.equilibrate(L0, a0)
    phase = rng.uniform(0, 2 * np.pi, (B, p.n_muscles))
    Ls = [L0 * (1 + 0.003 * np.sin(2 * np.pi * 1.5 * k * dt + phase)) for k in range(steps)]
    Ldot = np.zeros_like(L0)
    acts = [np.clip(a0 + 0.05 * np.sin(2 * np.pi * 2 * k * dt + phase), 0.01, 1) for k in range(steps)]
    runs = []
    extra = 0
    for _ in range(3):
        t0 = time.perf_counter()
        for k in range(steps):
            m.step(Ls[k], Ldot, acts[k])
            extra += m.n_extra_last
        runs.append((time.perf_counter() - t0) / steps * 1e6)
    return float(np.median(runs)), extra / (3 * steps * B * p.n_muscles)


def time_kernel(p: MuscleParams, B: int, steps: int, dt: float = 5e-4) -> float:
    """Median-of-3 µs per batch step of the compiled compliant row kernel, same inputs as time_step."""
    m = MillardMuscles(p, B, dt)
    rng = np.random.default_rng(1)
    L0 = (p.l_s * 1.02 + p.l_o * np.cos(p.alpha_o)) * (1 + 0.02 * rng.standard_normal((B, p.n_muscles)))
    a0 = rng.uniform(0.01, 0.3, (B, p.n_muscles))
    m.equilibrate(L0, a0)
    phase = rng.uniform(0, 2 * np.pi, (B, p.n_muscles))
    Ls = [np.ascontiguousarray(L0 * (1 + 0.003 * np.sin(2 * np.pi * 1.5 * k * dt + phase))) for k in range(steps)]
    acts = [np.ascontiguousarray(np.clip(a0 + 0.05 * np.sin(2 * np.pi * 2 * k * dt + phase), 0.01, 1)) for k in range(steps)]
    x, xp, xpp = m.fiber_length.copy(), m.fiber_length.copy(), m.fiber_length.copy()
    ft, v = np.empty_like(x), np.empty_like(x)
    args = (m._const, m._tab, m._tab_par, m._beta, 1.0 / dt, A_FORCE_MIN, m.tol, m.newton_iters, m.max_extra_iters)
    ws = kernels.muscle_workspace(m._const)   # one scratch for all steps, as the plant's tick does
    kernels.muscle_row_compliant_ws(Ls[0][0], acts[0][0], xp[0], xpp[0], *args, (x[0], ft[0], v[0]), ws)
    runs = []
    for _ in range(3):
        t0 = time.perf_counter()
        for k in range(steps):
            for b in range(B):
                kernels.muscle_row_compliant_ws(Ls[k][b], acts[k][b], xp[b], xpp[b], *args, (x[b], ft[b], v[b]), ws)
            xpp, xp, x = xp, x, xpp
        runs.append((time.perf_counter() - t0) / steps * 1e6)
    return float(np.median(runs))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 20, 441])
    args = ap.parse_args(argv)
    p = toy_like_params()
    print(f"70 muscles, dt 0.5 ms, {args.steps} steps × 3 (median); numpy = MillardMuscles.step, "
          f"compiled = kernels.muscle_row_compliant per simulation (the plant's)")
    print(f"{'B':>5} {'numpy compl. µs':>16} {'numpy rigid µs':>15} {'extra share':>12} {'compiled µs':>12} "
          f"{'per sim-step':>13}")
    ratios = []
    for B in args.sizes:
        tc, extra = time_step(p, B, "compliant", args.steps)
        tr, _ = time_step(p, B, "rigid", args.steps)
        tk = time_kernel(p, B, args.steps)
        ratios.append(tc / tk)
        print(f"{B:>5} {tc:>16.1f} {tr:>15.1f} {extra:>12.2e} {tk:>12.1f} {tk / B:>13.2f}")
    print("numpy/compiled time ratio (compliant): " + ", ".join(f"B={B}: {r:.1f}" for B, r in zip(args.sizes, ratios)))


if __name__ == "__main__":
    main()
