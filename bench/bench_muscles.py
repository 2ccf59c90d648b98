"""Time MillardMuscles.step for B = 1, 20, 441 simulations × 70 muscles, compliant vs rigid.

Usage: .venv/bin/python bench/bench_muscles.py [--steps N] [--sizes 1 20 441]
Prints µs per step (one call of ``step`` for the whole batch) and, last, the compliant/rigid ratio.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from stance_sim.muscles import MillardMuscles, MuscleParams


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


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 20, 441])
    args = ap.parse_args(argv)
    p = toy_like_params()
    print(f"MillardMuscles.step, 70 muscles, dt 0.5 ms, {args.steps} steps × 3 (median)")
    print(f"{'B':>5} {'compliant µs':>13} {'rigid µs':>10} {'ratio':>7} {'extra-iter share':>17}")
    ratios = []
    for B in args.sizes:
        tc, extra = time_step(p, B, "compliant", args.steps)
        tr, _ = time_step(p, B, "rigid", args.steps)
        ratios.append(tc / tr)
        print(f"{B:>5} {tc:>13.1f} {tr:>10.1f} {tc / tr:>7.2f} {extra:>17.2e}")
    print("compliant/rigid time ratio: " + ", ".join(f"B={B}: {r:.2f}" for B, r in zip(args.sizes, ratios)))


if __name__ == "__main__":
    main()
