"""Proprioceptive against multisensory standers: sway under sensory noise beside the human data.

Usage: MPLBACKEND=Agg .venv/bin/python bench/study_multisensory.py
           [--presets opt_joint_l1p2_seed1 PATH.yaml ...] [--levels 0 3e-5 1e-4 3e-4 1e-3]
           [--seeds 1 2 3] [--duration 60] [--window 30 60]
           [--out docs/figures/multisensory_sway.json] [--figure docs/figures/multisensory_sway.png]

Per (preset, σ, seed) one deterministic 60-s episode. Noise, white (a new sample every 1 ms tick):

* proprioceptive: σ on L/L0 and on L̇/V_max (EpisodeConfig.sensory_noise = sensory_velocity_noise
  = σ), as in bench/study_noise.py;
* vestibular and visual (only for a preset with those channels): ten times the proprioceptive
  noise, as van der Kooij & Peterka (2011) found for graviceptive against proprioceptive noise,
  each expressed as the equivalent ankle rotation. σ on the soleus length is σ·L0/r ≈ 6σ rad
  (L0/r ≈ 0.30 m / 0.05 m) and σ·V_max on its velocity ≈ 10σ rad/s (V_max/r ≈ 0.5 / 0.05 per s),
  so pitch SD = 60σ rad and pitch-rate SD = 100σ rad/s; at the head (1.6 m above the ankle)
  position SD = 96σ m and velocity SD = 160σ m/s.

Measures over ``--window`` (study_noise.episode_measures): CoM and CoP AP range (mm), CoP AP
mean velocity (cm/s, 10 ms bins), hip–knee / hip–ankle / knee–ankle r (right leg, OpenSim signs).
Finished cells go to ``--out`` after each episode (rerun to resume). Prints a table and the
figure path last.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from study_common import REPO, Checkpoint, preset_spec  # noqa: E402
from study_noise import MEASURES, RECORD_EVERY, episode_measures, human_bands, key  # noqa: E402
from study_noise import summarise as noise_summarise  # noqa: E402

from stance_controller.channels import Channels  # noqa: E402
from stance_controller.episode import EpisodeConfig, run_episodes  # noqa: E402
from stance_sim.physics.model import load_model  # noqa: E402

DEFAULT_PRESETS = ("opt_joint_l1p2_seed1",)
DEFAULT_LEVELS = (0.0, 3e-5, 1e-4, 3e-4, 1e-3)
#: channel noise SD per unit proprioceptive σ (see the module docstring)
CHANNEL_NOISE_PER_SIGMA = {"vestibular_noise": 60.0, "vestibular_rate_noise": 100.0, "visual_noise": 96.0,
                           "visual_velocity_noise": 160.0}


def config(preset, level: float, seed: int, args) -> EpisodeConfig:
    """The episode of one cell: the preset's delays and channels, noise at σ = ``level``."""
    ch = Channels.from_preset(preset)
    fields = ch.config_fields()
    vest, vis = ch.active
    for k, per in CHANNEL_NOISE_PER_SIGMA.items():
        on = vest if k.startswith("vestibular") else vis
        fields[k] = per * level if on else 0.0
    return EpisodeConfig(duration=args.duration, tau_fb=preset.tau_fb, tau_trans=preset.tau_trans, seed=seed,
                         sensory_noise=level, sensory_velocity_noise=level, record_every=RECORD_EVERY, **fields)


def run_cell(model, name: str, level: float, seed: int, args) -> dict:
    spec, preset = preset_spec(model, name, 1)
    cfg = config(preset, level, seed, args)
    r = run_episodes(model, spec, cfg, nthread=1, trace=True)
    cell = {"t_fail": float(r.t_fail[0]), "fail_reason": r.fail_reason[0], "fell": bool(r.t_fail[0] < args.duration),
            "u_ff_norm": float(r.uff_norm[0]), "channels": [n for n, a in zip(("vestibular", "visual"),
                                                                              Channels.from_preset(preset).active) if a]}
    if r.t_fail[0] >= args.window[1]:
        tr = r.trajectory
        cell.update(episode_measures(tr["t"], tr["com"][:, 0, 0], tr["q"][:, 0, :], r.extra["trace"][0, :, 1],
                                     tuple(args.window), cfg.control_period))
    return cell


def summarise(ck: Checkpoint, presets, levels, seeds) -> dict:
    """study_noise.summarise, each row with the preset's Σc² and channels."""
    out = noise_summarise(ck, presets, levels, seeds)
    for p, rows in out.items():
        for r in rows:
            first = next(ck[key(p, r["level"], s)] for s in seeds if key(p, r["level"], s) in ck)
            r.update(u_ff_norm=first["u_ff_norm"], channels=first["channels"])
    return out


def print_table(summary: dict) -> None:
    print("| preset | Σc² | channels | σ | fell / seeds | CoM AP range mm | CoP AP range mm | CoP AP mean vel cm/s "
          "| hip–knee r | hip–ankle r | knee–ankle r |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for p, rows in summary.items():
        for r in rows:
            cols = []
            for m in MEASURES:
                v = r[m]
                digits = 3 if "-" in m else 2     # correlations with three decimals
                cols.append("—" if v is None else f"{v[0]:.{digits}f} ± {v[1]:.{digits}f}")
            fell = f"{r['n_fell']} / {r['n']}" + (f" (from {r['t_fail_min']:.1f} s)" if r["n_fell"] else "")
            print(f"| {p} | {r['u_ff_norm']:.2f} | {'+'.join(r['channels']) or 'proprio'} | {r['level']:g} | {fell} | "
                  + " | ".join(cols) + " |")


def draw(summary: dict, bands: dict, path: pathlib.Path) -> None:
    import matplotlib.pyplot as plt
    names = {"com_ap_range_mm": "CoM AP range (mm)", "cop_ap_range_mm": "CoP AP range (mm)",
             "cop_ap_mean_velocity_cm_s": "CoP AP mean velocity (cm/s)", "hip-ankle": "hip–ankle r"}
    fig, axes = plt.subplots(1, 4, figsize=(15, 3.6))
    for ax, (m, label) in zip(axes, names.items()):
        if m in bands:
            mu, sd, src = bands[m]
            ax.axhspan(mu - sd, mu + sd, color="0.85", label=f"human ({src})")
            ax.axhline(mu, color="0.6", lw=0.8)
        for p, rows in summary.items():
            pts = [(max(r["level"], 1e-6), *r[m]) for r in rows if r[m] is not None]
            if not pts:
                continue
            x, y, e = np.array(pts).T
            tag = "+".join(rows[0]["channels"]) or "proprio"
            ax.errorbar(x, y, yerr=e, marker="o", ms=4, capsize=2, label=f"{p} ({tag}, Σc² {rows[0]['u_ff_norm']:.2f})")
        ax.set_xscale("log")
        ax.set_xlabel("proprioceptive noise σ (σ = 0 drawn at 1e-6)")
        ax.set_title(label, fontsize=10)
    axes[0].legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--presets", nargs="+", default=list(DEFAULT_PRESETS))
    ap.add_argument("--levels", nargs="+", type=float, default=list(DEFAULT_LEVELS))
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    ap.add_argument("--duration", type=float, default=60.0)
    ap.add_argument("--window", nargs=2, type=float, default=(30.0, 60.0))
    ap.add_argument("--out", default=str(REPO / "docs" / "figures" / "multisensory_sway.json"))
    ap.add_argument("--figure", default=str(REPO / "docs" / "figures" / "multisensory_sway.png"))
    args = ap.parse_args(argv)
    model = load_model()
    meta = {"duration": args.duration, "window": list(args.window), "channel_noise_per_sigma": CHANNEL_NOISE_PER_SIGMA}
    ck = Checkpoint(args.out, meta)
    t0 = time.perf_counter()
    print(f"load {os.getloadavg()[0]:.2f}", flush=True)
    for p in args.presets:
        for lv in args.levels:
            seeds = args.seeds if lv > 0 else args.seeds[:1]
            for s in seeds:
                k = key(p, lv, s)
                if k in ck:
                    continue
                cell = run_cell(model, p, lv, s, args)
                ck.put(k, cell)
                print(f"{k}: T_fail {cell['t_fail']:.2f} s {cell['fail_reason']}  ({time.perf_counter() - t0:.0f} s)",
                      flush=True)
    levels = args.levels
    summary = summarise(ck, args.presets, levels, args.seeds)
    print_table(summary)
    draw(summary, human_bands(), pathlib.Path(args.figure))
    print(f"wall {time.perf_counter() - t0:.0f} s, load {os.getloadavg()[0]:.2f}")
    print(f"figure: {args.figure}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
