"""Direct-mode episode throughput against bare MuJoCo stepping, measured side by side.

Usage: .venv/bin/python bench/bench_fast_plant.py [--quick] [--sizes 1 20 100 441] [--threads 1 2]

For each batch size B and thread count, in one run and interleaved (bare, episode, bare, …):
  * bare (compiled): ``mj_step`` (as ``mj_step1`` + ``mj_step2``, which is the same computation)
    of B MjData of models/stance70.xml at dt 0.5 ms from the standing posture with zero controls,
    one compiled loop per simulation on the same thread pool the episodes use — the floor;
  * bare (Batch): ``mujoco.batch.Batch(nsim=B, nthread).step()`` of the same model;
  * episode: ``stance_controller.episode.run_episodes`` with the shipped preset (models/presets/
    default.yaml), compliant tendons, 40 + 40 ms delays, every failure event on; start-up (plant
    construction, reset, muscle equilibrium) included in its wall time.
Throughput is simulated seconds per wall second summed over the B simulations; the ratio column
divides the episode's by the faster bare figure measured in the same run (best of ``--repeats``).
Then one gain-design generation: 20 × 5 s under the paper's loop (τ_fb = τ_trans = 40 ms, plus the
20/40 ms activation dynamics: ≈ 120 ms), the preset's gains × U(0.95, 1.05) per gain (seed 2016,
so that all 20 stand the whole 5 s), heel/toe events on; and the same with U(0.8, 1.2) (some fall
and stop early), each with the paper's 750-generation protocol extrapolated.
The figure printed last is the B = 20, 2-thread ratio.
"""
from __future__ import annotations

import argparse
import concurrent.futures
import os
import pathlib
import subprocess
import sys
import time

import mujoco
import mujoco.batch
import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))

from bench_episode import preset_spec  # noqa: E402
from stance_controller.episode import EpisodeConfig, run_episodes  # noqa: E402
from stance_sim import mjc  # noqa: E402
from stance_sim.kernels import jit  # noqa: E402
from stance_sim.model import load_model  # noqa: E402


@jit
def _bare_steps(m_ptr, d_ptr, n):
    for _ in range(n):
        mjc.mj_step2(m_ptr, d_ptr)
        mjc.mj_step1(m_ptr, d_ptr)


def _uptime() -> str:
    return subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()


def bare_compiled(model, B: int, nthread: int, duration: float) -> float:
    """sim-s/s of B bare simulations stepped by one compiled loop each on nthread threads."""
    mjm = mujoco.MjModel.from_xml_path(str(model.xml_path))
    mjm.opt.timestep = 0.0005
    data = []
    for _ in range(B):
        d = mujoco.MjData(mjm)
        model.set_posture(d, model.posture_vector())
        mujoco.mj_step1(mjm, d)
        data.append(d)
    n = int(round(duration / 0.0005))
    _bare_steps(mjm._address, data[0]._address, 1)
    t0 = time.perf_counter()
    if nthread <= 1:
        for d in data:
            _bare_steps(mjm._address, d._address, n)
    else:
        with concurrent.futures.ThreadPoolExecutor(nthread) as pool:
            for f in [pool.submit(_bare_steps, mjm._address, d._address, n) for d in data]:
                f.result()
    return B * duration / (time.perf_counter() - t0)


def bare_standing(model, duration: float) -> float:
    """sim-s/s of bare MuJoCo from a standing state of the preset's episode (1 s in), its muscle,
    contact and limit forces held constant: MuJoCo's own cost in the state the episodes step."""
    from stance_sim.plant import Plant
    from stance_controller import episode_kernel

    spec, _ = preset_spec(model, 1)
    spec = spec.normalised(len(model.muscle_names))
    plant = Plant(model, 1, nthread=1)
    plant.reset(spec.initial_posture, spec.initial_activation)
    L0 = plant.mt_lengths_at(spec.objective_posture)
    episode_kernel.run_rows(plant, spec.u_ff, spec.kp, spec.kd, L0, 0.0, 40, 40, 1000, (1, 0))
    mjm, src = plant.mj_model, plant.data[0]
    d = mujoco.MjData(mjm)
    for f in ("qpos", "qvel", "ctrl", "xfrc_applied", "qfrc_applied", "qacc_warmstart"):
        getattr(d, f)[:] = getattr(src, f)
    mujoco.mj_step1(mjm, d)
    n = int(round(duration / plant.dt))
    t0 = time.perf_counter()
    _bare_steps(mjm._address, d._address, n)
    return duration / (time.perf_counter() - t0)


def bare_batch(model, B: int, nthread: int, duration: float) -> float:
    """sim-s/s of ``mujoco.batch.Batch`` stepping B simulations on nthread threads."""
    mjm = mujoco.MjModel.from_xml_path(str(model.xml_path))
    mjm.opt.timestep = 0.0005
    d = mujoco.MjData(mjm)
    model.set_posture(d, model.posture_vector())
    batch = mujoco.batch.Batch(mjm, B, nthread)
    batch.bind("qpos")[:] = d.qpos
    n = int(round(duration / 0.0005))
    batch.step()
    t0 = time.perf_counter()
    for _ in range(n):
        batch.step()
    return B * duration / (time.perf_counter() - t0)


def episodes(model, B: int, nthread: int, duration: float) -> tuple[float, int]:
    """(sim-s/s, simulations that stood the whole episode) of run_episodes with the shipped preset."""
    spec, _ = preset_spec(model, B)
    t0 = time.perf_counter()
    r = run_episodes(model, spec, EpisodeConfig(duration=duration), nthread=nthread)
    wall = time.perf_counter() - t0
    return float(r.t_fail.sum()) / wall, int((r.t_fail >= duration).sum())


def generation(model, duration: float, nthread: int, spread: float) -> dict:
    spec, _ = preset_spec(model, 20, np.random.default_rng(2016), spread=spread)
    cfg = EpisodeConfig(duration=duration, tau_fb=0.04, tau_trans=0.04)
    t0 = time.perf_counter()
    r = run_episodes(model, spec, cfg, nthread=nthread)
    wall = time.perf_counter() - t0
    return {"wall": wall, "full": int((r.t_fail >= duration).sum()), "sim": float(r.t_fail.sum()),
            "reasons": sorted({x for x in r.fail_reason if x})}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="shorter episodes (a smoke run)")
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 20, 100, 441])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args(argv)
    durations = {1: 4.0, 20: 2.0, 100: 1.0, 441: 0.5}
    scale = 0.25 if a.quick else 1.0
    model = load_model()
    print(f"bench_fast_plant: {os.cpu_count()} CPUs, mujoco {mujoco.__version__}; uptime: {_uptime()}")
    episodes(model, 1, 1, 0.01)   # load the compiled kernels
    print(f"{'B':>4} {'thr':>3} {'dur s':>6} {'bare':>8} {'Batch':>8} {'episode':>8} {'stood':>6} {'ratio':>6}"
          "   (sim-s/s summed over B; ratio = episode / max(bare, Batch))")
    ratios = {}
    for B in a.sizes:
        dur = durations.get(B, 1.0) * scale
        for nt in a.threads:
            if nt > B:
                continue
            bare, bat, epi = [], [], []
            stood = 0
            for _ in range(a.repeats):
                bare.append(bare_compiled(model, B, nt, dur))
                rate, stood = episodes(model, B, nt, dur)
                epi.append(rate)
                bat.append(bare_batch(model, B, nt, dur))
            floor = max(max(bare), max(bat))
            ratios[(B, nt)] = max(epi) / floor
            print(f"{B:>4} {nt:>3} {dur:>6.2f} {max(bare):>8.2f} {max(bat):>8.2f} {max(epi):>8.2f} "
                  f"{stood:>3}/{B:<3}{ratios[(B, nt)]:>6.3f}", flush=True)
    print(f"uptime after the table: {_uptime()}")
    st = [bare_standing(model, 2.0 * scale) for _ in range(a.repeats)]
    b1 = [bare_compiled(model, 1, 1, 2.0 * scale) for _ in range(a.repeats)]
    print(f"bare MuJoCo, 1 thread: from the standing episode state (forces held) {max(st):.2f} sim-s/s, "
          f"from the posture with zero controls {max(b1):.2f} sim-s/s (ratio {max(st) / max(b1):.3f})")
    nt = max(a.threads)
    gen_dur = 5.0 * (0.2 if a.quick else 1.0)
    for spread in (0.05, 0.2):
        g = generation(model, gen_dur, nt, spread)
        print(f"generation 20 × {gen_dur:g} s, 40 + 40 ms delays, gains ×U({1 - spread:g}, {1 + spread:g}) (seed 2016), "
              f"{nt} threads: "
              f"{g['wall']:.2f} s wall, {g['full']}/20 stood, {g['sim']:.1f} sim-s, failures {g['reasons'] or 'none'}; "
              f"750 generations ≈ {750 * g['wall'] / 60:.1f} min")
    print(f"uptime at the end: {_uptime()}")
    key = (20, 2) if (20, 2) in ratios else next(iter(ratios))
    print(f"episode / bare MuJoCo throughput, B={key[0]}, {key[1]} threads: {ratios[key]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
