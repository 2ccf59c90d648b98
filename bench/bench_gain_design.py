"""Wall time of one CMA-ES gain-design generation (λ episodes of 5 s, τ_fb = τ_trans = 40 ms).

Usage: .venv/bin/python bench/bench_gain_design.py [--candidates RUN_DIR] [--index I]
           [--posture-file posture.json] [--P 50 --D 5] [--popsize 20] [--duration 5]
           [--generations 1] [--nthread 2] [--seed 1]

The problem: u_ff and posture of candidate ``--index`` of ``RUN_DIR/uff_candidates.npz`` (the
u_ff search output; ``--index -1`` = the longest-standing one) or, without candidates, a uniform
u_ff of 0.05 at the posture of ``--posture-file`` (default: the model card's); seed gains from
the Eq 12–14 pattern with (P, D). The generation runs through the real path (``design_gains`` →
``EpisodeEvaluator`` → ``DirectBackend`` → ``run_episodes``), so episodes that fail stop early
exactly as in an optimisation.

Printed: wall and CPU time per generation, the split over MuJoCo (``Batch.step``), muscles
(fibre update), contact (sphere forces + foot wrenches + force write-back), controller
(``NeuralController.step``) and the rest (activation, failure checks, episode bookkeeping), the
episodes' T_fail, the cost per physics step, and the extrapolation to 750 generations both for
the measured failure pattern and for the worst case where every episode runs the full duration.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np


def _timed(cls, name: str, acc: dict, key: str) -> None:
    fn = getattr(cls, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        acc[key] += time.perf_counter() - t0
        return out
    setattr(cls, name, wrapper)


class _TimedBatch:
    """Forwards to a mujoco.batch.Batch, accumulating the wall time of ``step``."""

    def __init__(self, batch, acc: dict, steps: list) -> None:
        self._batch, self._acc, self._steps = batch, acc, steps

    def step(self, *args, **kwargs):
        t0 = time.perf_counter()
        self._batch.step(*args, **kwargs)
        self._acc["mujoco"] += time.perf_counter() - t0
        self._steps[0] += 1

    def __getattr__(self, name):
        return getattr(self._batch, name)


def instrument(acc: dict, steps: list) -> None:
    """Wrap the plant's and controller's stages with wall-time accumulators (this process only)."""
    import stance_sim.plant as SP
    from stance_controller import neural
    _timed(SP.Plant, "_update_muscles", acc, "muscles")
    _timed(SP.Plant, "_compute_contact", acc, "contact")
    _timed(SP.Plant, "_apply_forces", acc, "contact")
    _timed(neural.NeuralController, "step", acc, "controller")
    init = SP.Plant.__init__

    def patched(self, *args, **kwargs):
        init(self, *args, **kwargs)
        self.batch = _TimedBatch(self.batch, acc, steps)
    SP.Plant.__init__ = patched


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--candidates", default=None, help="run folder with uff_candidates.npz")
    ap.add_argument("--index", type=int, default=-1)
    ap.add_argument("--posture-file", default=None)
    ap.add_argument("--P", type=float, default=50.0)
    ap.add_argument("--D", type=float, default=5.0)
    ap.add_argument("--popsize", type=int, default=20)
    ap.add_argument("--duration", type=float, default=5.0)
    ap.add_argument("--generations", type=int, default=1)
    ap.add_argument("--nthread", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sigma", type=float, default=0.05)
    args = ap.parse_args()

    from stance_controller.episode import EpisodeConfig
    from stance_controller.gains import gains_to_array, pd_pattern
    from stance_sim.model import load_model
    from stance_sim.plant import Plant  # noqa: F401  (instrumented below)
    from stance_optimizer import gain_design as G
    from stance_optimizer import uff_search as U
    from stance_optimizer.cma_loop import CmaSettings
    from stance_optimizer.evaluators import DirectBackend, EpisodeEvaluator

    model = load_model()
    P, D = args.P, args.D
    if args.candidates:
        cands = U.load_candidates(args.candidates)
        i = int(np.argmax([c.t_fail for c in cands])) if args.index < 0 else args.index
        c = cands[i]
        if not np.all(np.isfinite(c.u_ff)):
            raise SystemExit(f"candidate {i} (P={c.P}, D={c.D}) has no u_ff (it fell before the window)")
        u_ff, posture, P, D = c.u_ff, c.posture, c.P, c.D
        source = f"{args.candidates} #{i} (P={c.P}, D={c.D}, stood={c.stood}, t_fail={c.t_fail:.2f} s)"
    else:
        posture = (np.asarray(json.loads(pathlib.Path(args.posture_file).read_text())["q_rad_opensim"])
                   if args.posture_file else model.posture_vector())
        u_ff = np.full(len(model.muscle_names), 0.05)
        source = f"uniform u_ff 0.05, posture {args.posture_file or 'model card'}"
    seed_gains = gains_to_array(pd_pattern(P, D))[0]
    prob = G.GainProblem(u_ff, posture, model.groups, seed_gains, "bench")

    acc = {"mujoco": 0.0, "muscles": 0.0, "contact": 0.0, "controller": 0.0}
    steps = [0]
    instrument(acc, steps)
    ev = EpisodeEvaluator(DirectBackend(nthread=args.nthread),
                          EpisodeConfig(duration=args.duration, tau_fb=0.04, tau_trans=0.04))
    settings = CmaSettings(args.popsize, args.sigma, args.generations, args.seed)
    # warm-up (numba compilation, model load) outside the timed region
    G.design_gains(prob, EpisodeEvaluator(DirectBackend(nthread=args.nthread),
                                          EpisodeConfig(duration=0.01, tau_fb=0.0, tau_trans=0.0)),
                   CmaSettings(2, args.sigma, 1, args.seed), "log", None, False, False)
    for k in acc:
        acc[k] = 0.0
    steps[0] = 0
    w0, c0 = time.perf_counter(), time.process_time()
    res, _ = G.design_gains(prob, ev, settings, "log", None, False, False)
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    gens = res.generations
    t_fail = np.concatenate([rec.info["t_fail"] for rec in res.history])
    per_gen = wall / gens
    n_steps_full = int(round(args.duration / 0.0005))
    per_step = wall / max(steps[0], 1)
    rest = wall - sum(acc.values())
    print(f"problem: {source}; seed gains P={P}, D={D}; λ={args.popsize}, {args.duration} s episodes, "
          f"τ_fb=τ_trans=40 ms, nthread={args.nthread}")
    print(f"{gens} generation(s): wall {wall:.2f} s ({per_gen:.2f} s/generation), CPU {cpu:.2f} s")
    print(f"batched physics steps {steps[0]} ({per_step * 1e3:.2f} ms each for ≤{args.popsize} running sims)")
    for k in ("mujoco", "muscles", "contact", "controller"):
        print(f"  {k:10s} {acc[k]:7.2f} s  {100 * acc[k] / wall:5.1f} %")
    print(f"  {'rest':10s} {rest:7.2f} s  {100 * rest / wall:5.1f} %")
    print(f"T_fail: min {t_fail.min():.2f} s, median {np.median(t_fail):.2f} s, max {t_fail.max():.2f} s, "
          f"{int(np.sum(t_fail >= args.duration))}/{t_fail.size} ran the full {args.duration} s")
    full = per_step * n_steps_full
    print(f"750 generations: {750 * per_gen / 60:.1f} min at this failure pattern; "
          f"{750 * full / 60:.1f} min if every episode runs {args.duration} s "
          f"({full:.1f} s/generation; target ≤ 15 min)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
