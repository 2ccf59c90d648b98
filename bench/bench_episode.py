"""Direct-mode episode throughput vs bare MuJoCo stepping and OpenSim; one CMA-ES generation's wall time.

Usage: .venv/bin/python bench/bench_episode.py [--quick] [--shared ../shared]

(a) Throughput in simulated seconds per wall second, summed over the B simulations, in one run:
    * run_episodes (controller + plant, 80 ms total delay, models/presets/default.yaml) for B = 1
      and B = 20, compliant and rigid tendons; no failure events stop it (failure_spheres = (),
      stop_on_failure = False) so every simulation runs the whole episode;
    * bare ``mj_step`` of the same MJCF at the same timestep (0.5 ms): B = 1 with one MjData,
      B = 20 with ``mujoco.batch.Batch`` (nthread = min(B, 2), stepped to the velocity stage as
      the plant does) — no numpy work; best of 3 (the episodes run once);
    * OpenSim's forward simulation (stance_sim.tools.osim_oracle, RungeKuttaMerson 1e-5) of the same
      sagittal model with constant excitations (bench/plant_vs_opensim.py HOLD_LEVELS) for 0.5 s,
      beside our plant with the same excitations (osim_oracle.run_plant).
    Ratios are printed last, with the plan's target: full loop ≥ 0.75 × bare mj_step at B = 20.
(b) One CMA-ES generation's worth of episodes: 20 × 5 s, τ_fb = τ_trans = 60 ms (120 ms loop
    delay), default.yaml's u_ff and posture, its gains perturbed by a factor U(0.8, 1.2) per gain
    and episode (seed 2016), heel/toe failure events as in the optimisation.
``--quick``: 0.5 s episodes in (a), 1 s in (b), OpenSim 0.2 s.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import subprocess
import sys
import time

import mujoco
import mujoco.batch
import numpy as np

from stance_controller.episode import EpisodeConfig, EpisodeSpec, run_episodes
from stance_controller.gains import expand_gains
from stance_controller.neural import expand_pairs
from stance_sim.schema.preset import load_preset
from stance_sim.physics.model import load_model

REPO = pathlib.Path(__file__).resolve().parents[1]
PRESET = REPO / "models" / "presets" / "default.yaml"


def preset_spec(model, B: int, rng: np.random.Generator | None = None, spread: float = 0.2):
    """EpisodeSpec of default.yaml for B rows; gains × U(1−spread, 1+spread) per gain when rng is given."""
    p = load_preset(PRESET, pair_names=list(model.pair_names))
    u = np.repeat(expand_pairs(p.u_ff_array(list(model.pair_names)), model.pair_index), B, axis=0)
    g = np.repeat(p.gains_array()[None], B, axis=0)
    if rng is not None:
        g = g * rng.uniform(1 - spread, 1 + spread, size=g.shape)
    kp, kd = expand_gains(g, model.groups)
    qi = np.repeat(p.posture_array("initial")[None], B, axis=0)
    qo = np.repeat(p.posture_array("objective")[None], B, axis=0)
    return EpisodeSpec(initial_posture=qi, objective_posture=qo, initial_activation=u.copy(), u_ff=u,
                       kp=kp, kd=kd), p


def episode_throughput(model, B: int, tendon: str, duration: float) -> tuple[float, float]:
    """(sim-s per wall-s summed over B, wall s) of run_episodes with no stopping events."""
    spec, p = preset_spec(model, B, np.random.default_rng(1))
    cfg = EpisodeConfig(duration=duration, tau_fb=p.tau_fb, tau_trans=p.tau_trans, tendon=tendon,
                        failure_spheres=(), stop_on_failure=False)
    run_episodes(model, spec.subset([0]), EpisodeConfig(duration=0.01, tendon=tendon))  # warm-up/JIT
    t0 = time.perf_counter()
    r = run_episodes(model, spec, cfg)
    wall = time.perf_counter() - t0
    # without stop_on_failure only a diverged simulation stops early (at its t_fail)
    sim = sum(float(t) if why == "diverged" else duration for t, why in zip(r.t_fail, r.fail_reason))
    fell = [why for why in r.fail_reason if why]
    if fell:
        print(f"  note ({tendon}, B={B}): failure events {fell} (recorded; only 'diverged' stops a simulation)")
    return sim / wall, wall


def bare_mujoco(model, B: int, duration: float, dt: float = 0.0005, repeats: int = 3) -> tuple[float, float]:
    """Best of ``repeats``: (sim-s per wall-s summed over B, wall s) of bare mj_step (B = 1) / Batch.step."""
    runs = [_bare_mujoco_once(model, B, duration, dt) for _ in range(repeats)]
    return max(runs)


def _bare_mujoco_once(model, B: int, duration: float, dt: float) -> tuple[float, float]:
    mjm = mujoco.MjModel.from_xml_path(str(model.xml_path))
    mjm.opt.timestep = dt
    n = int(round(duration / dt))
    d = mujoco.MjData(mjm)
    model.set_posture(d, model.posture_vector())
    if B == 1:
        mujoco.mj_forward(mjm, d)
        t0 = time.perf_counter()
        for _ in range(n):
            mujoco.mj_step(mjm, d)
        wall = time.perf_counter() - t0
    else:
        batch = mujoco.batch.Batch(mjm, B, min(B, 2), persistent=True)
        qpos = batch.bind("qpos")
        qpos[:] = d.qpos
        t0 = time.perf_counter()
        for _ in range(n):
            batch.step(stage=mujoco.mjtStage.mjSTAGE_VEL)
        wall = time.perf_counter() - t0
    return B * duration / wall, wall


def opensim_vs_plant(model, shared: pathlib.Path, duration: float) -> dict | None:
    """Wall time of OpenSim's and our plant's forward simulation with the same constant excitations."""
    toy = shared / "reference" / "opensim" / "ToyLandingModel.osim"
    if not toy.exists():
        print(f"  OpenSim skipped: {toy} not found")
        return None
    import opensim

    from stance_sim.tools import osim_oracle as O
    sys.path.insert(0, str(REPO / "bench"))
    from plant_vs_opensim import HOLD_LEVELS

    opensim.Logger.setLevelString("error")
    u = O.group_excitation(model, HOLD_LEVELS)
    posture = model.posture_vector()
    O.run_plant(model, posture, 0.05, u, 0.01)  # warm-up
    t0 = time.perf_counter()
    ours = O.run_plant(model, posture, 0.05, u, duration)
    plant_wall = time.perf_counter() - t0
    m = O.build_model(toy, model)
    O.add_constant_controller(m, u, model.muscle_names)
    s = O.init_state(m, ours["qpos"], np.full(len(model.muscle_names), 0.05), model.muscle_names)
    t0 = time.perf_counter()
    ref = O.simulate(m, s, duration)
    osim_wall = time.perf_counter() - t0
    return {"plant_wall": plant_wall, "opensim_wall": osim_wall, "opensim_steps": ref["steps"],
            "plant_rate": duration / plant_wall, "opensim_rate": duration / osim_wall}


def generation(model, duration: float) -> None:
    spec, p = preset_spec(model, 20, np.random.default_rng(2016))
    cfg = EpisodeConfig(duration=duration, tau_fb=0.06, tau_trans=0.06)
    t0 = time.perf_counter()
    r = run_episodes(model, spec, cfg)
    wall = time.perf_counter() - t0
    full = int(np.sum(r.t_fail >= duration))
    reasons = {}
    for x in r.fail_reason:
        if x:
            reasons[x] = reasons.get(x, 0) + 1
    print(f"(b) one generation: 20 × {duration:g} s, 120 ms loop delay, gains ±20 % (seed 2016): "
          f"{wall:.2f} s wall; {full}/20 ran the full {duration:g} s; "
          f"T_fail min/median {r.t_fail.min():.3f}/{np.median(r.t_fail):.3f} s; failures {reasons or 'none'}; "
          f"J min {r.j.min():.4g}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs (0.5 s episodes, 1 s generation)")
    ap.add_argument("--shared", default=str(REPO.parent / "shared"))
    a = ap.parse_args(argv)
    dur = 0.5 if a.quick else 2.0
    gen_dur = 1.0 if a.quick else 5.0
    osim_dur = 0.2 if a.quick else 0.5
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"bench_episode: {os.cpu_count()} CPUs; uptime: {load}")
    model = load_model()
    print(f"(a) throughput, simulated s per wall s summed over B (episodes {dur:g} s, dt 0.5 ms, "
          f"control 1 ms, 40+40 ms delays, MuJoCo nthread = min(B, 2))")
    rates: dict[tuple, float] = {}
    for B in (1, 20):
        rates[("mj", B)], w = bare_mujoco(model, B, dur)
        print(f"  bare mj_step        B={B:2d}: {rates[('mj', B)]:8.2f} sim-s/s  ({w:.2f} s wall)")
        for tendon in ("compliant", "rigid"):
            rates[(tendon, B)], w = episode_throughput(model, B, tendon, dur)
            print(f"  episode {tendon:9s}   B={B:2d}: {rates[(tendon, B)]:8.2f} sim-s/s  ({w:.2f} s wall)")
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"  uptime after (a): {load}")
    o = opensim_vs_plant(model, pathlib.Path(a.shared), osim_dur)
    if o:
        print(f"  constant excitations, {osim_dur:g} s, B = 1: plant {o['plant_rate']:.3f} sim-s/s "
              f"({o['plant_wall']:.2f} s), OpenSim {o['opensim_rate']:.4f} sim-s/s ({o['opensim_wall']:.2f} s, "
              f"{o['opensim_steps']} integrator steps)")
    generation(model, gen_dur)
    load = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"uptime at the end: {load}")
    print("ratios:")
    for B in (1, 20):
        for tendon in ("compliant", "rigid"):
            print(f"  episode {tendon:9s} / bare mj_step, B={B:2d}: {rates[(tendon, B)] / rates[('mj', B)]:.3f}")
    r20 = rates[("compliant", 20)] / rates[("mj", 20)]
    print(f"  target full loop ≥ 0.75 × bare mj_step at B = 20 (compliant): {r20:.3f} → "
          f"{'met' if r20 >= 0.75 else 'NOT met'}")
    if o:
        print(f"  plant / OpenSim (constant excitations, B = 1): {o['plant_rate'] / o['opensim_rate']:.1f}×")
        print(f"  episode B=20 compliant (sum over sims) / OpenSim B = 1: {rates[('compliant', 20)] / o['opensim_rate']:.1f}×")
    return 0


if __name__ == "__main__":
    sys.exit(main())
