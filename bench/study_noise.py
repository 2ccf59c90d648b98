"""Sway of shipped presets against sensory-noise SD, beside the human quiet-standing bands.

Usage: .venv/bin/python bench/study_noise.py [--presets default opt_uff3p44_seed1 ...]
           [--levels 0 1e-4 ...] [--seeds 1 2 3] [--duration 60] [--window 30 60]
           [--out docs/figures/noise_sweep.json] [--figure docs/figures/noise_sweep.png]

Noise axis: sensory noise on both sensed channels with the same fractional SD σ — MT length
L + σ·L0·n and lengthening velocity L̇ + σ·V_max·n (EpisodeConfig.sensory_noise =
sensory_velocity_noise = σ), white (a new sample every 1 ms control tick), no motor noise.
Per (preset, σ, seed) one deterministic episode (no pushes) of ``--duration`` s; the measures are
taken over ``--window`` (after the initial transient) of a standing episode:

* CoM AP range and CoP AP range (max − min, mm; x anterior), CoM from the 100 Hz trajectory;
* CoP AP mean velocity (path length / time, cm/s) of the CoP averaged over 10 ms bins of the
  1 kHz trace (a 100 Hz signal, the rate of the BDS force plates);
* joint correlations hip–knee, hip–ankle, knee–ankle (Pearson r, right leg, 100 Hz) of the
  OpenSim coordinates hip_flexion (+ flexion), knee_angle (+ extension, flexion negative) and
  ankle_angle (+ dorsiflexion); r is unchanged when both angles are negated (the paper's
  q = −q_OpenSim) and changes sign when only one is (e.g. a knee-flexion-positive convention).

An episode that falls (a heel/toe contact or CoM-height failure event) before the window ends
has no sway measures; a preset is not run at levels above one where every seed fell.
Finished cells go to ``--out`` after each episode (rerun to resume). Prints a table per preset,
the σ at which each measure's seed mean meets the human mean (log-linear interpolation between
levels), and the figure path last.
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

from stance_controller.episode import EpisodeConfig, run_episodes  # noqa: E402
from stance_eval import metrics  # noqa: E402
from stance_eval.reference import human_reference  # noqa: E402
from stance_sim.physics.model import JOINT_NAMES, load_model  # noqa: E402

DEFAULT_PRESETS = ("default", "opt_uff3p44_seed1", "opt_uff6p00_seed1_g56c15")
DEFAULT_LEVELS = (0.0, 1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 3e-4, 5e-4, 7e-4, 1e-3, 1.5e-3, 2e-3, 2.5e-3, 3e-3, 5e-3,
                  1e-2)   # roughly log-spaced, denser where the presets change or fall
RECORD_EVERY = 10        # ticks of 1 ms → 100 Hz trajectory
MEASURES = ("com_ap_range_mm", "cop_ap_range_mm", "cop_ap_mean_velocity_cm_s", "hip-knee", "hip-ankle",
            "knee-ankle")


def human_bands() -> dict[str, tuple[float, float, str]]:
    """(mean, SD, label) of the human reference for each measure, from stance_eval's compilation."""
    ref = human_reference()

    def ms(i):
        v = ref[i]["value"]
        return float(v["mean"]), float(v.get("sd") or 0.0)

    return {
        "com_ap_range_mm": ms("warnica2014_com_ap_range") + ("Warnica 2014",),
        "cop_ap_range_mm": ms("warnica2014_cop_ap_range") + ("Warnica 2014",),
        "cop_ap_mean_velocity_cm_s": ms("bds2016_cop_mean_speed_young_eo_firm") + ("BDS, planar",),
        "hip-knee": ms("gunther2009_hip_knee_correlation") + ("Günther 2009",),
        "hip-ankle": ms("gunther2009_hip_ankle_correlation") + ("Günther 2009",),
    }


def episode_measures(t: np.ndarray, com_x: np.ndarray, q: np.ndarray, cop_trace: np.ndarray,
                     window: tuple[float, float], period: float) -> dict:
    """Sway measures of one standing simulation over ``window`` (see module docstring).

    t (T,) s and com_x (T,) m, q (T, 7) rad at the trajectory rate; cop_trace (K+1,) m per tick.
    """
    mask, _ = metrics.window_mask(t, window, min_samples=16)
    k0, k1 = int(round(window[0] / period)), int(round(window[1] / period))
    n_bin = RECORD_EVERY
    cop = cop_trace[k0:k1 - (k1 - k0) % n_bin].reshape(-1, n_bin).mean(axis=1)
    t_cop = window[0] + (np.arange(cop.size) + 0.5) * n_bin * period
    r = metrics.joint_correlations(q[mask], list(JOINT_NAMES), side="r")
    return {"com_ap_range_mm": 1e3 * metrics.displacement_range(com_x[mask]),
            "cop_ap_range_mm": 1e3 * metrics.displacement_range(cop),
            "cop_ap_mean_velocity_cm_s": 1e2 * metrics.mean_velocity(t_cop, cop),
            "com_ap_mean_mm": 1e3 * float(np.mean(com_x[mask])),
            **r}


def run_level(model, presets: list[str], level: float, seed: int, args) -> dict[str, dict]:
    """One batch: every preset in ``presets`` at noise σ = level with one seed → cell per preset."""
    specs = [preset_spec(model, p, 1) for p in presets]
    taus = {(p.tau_fb, p.tau_trans) for _, p in specs}
    if len(taus) != 1:
        raise ValueError(f"presets {presets} have different delays {taus}; run them separately")
    tau_fb, tau_trans = taus.pop()
    spec = specs[0][0]
    for s, _ in specs[1:]:
        spec = type(spec)(**{f: np.concatenate([getattr(spec, f), getattr(s, f)])
                             for f in ("initial_posture", "objective_posture", "initial_activation", "u_ff", "kp", "kd")})
    cfg = EpisodeConfig(duration=args.duration, tau_fb=tau_fb, tau_trans=tau_trans, seed=seed,
                        sensory_noise=level, sensory_velocity_noise=level, record_every=RECORD_EVERY)
    r = run_episodes(model, spec, cfg, nthread=args.threads, trace=True)
    tr = r.trajectory
    out = {}
    for b, name in enumerate(presets):
        cell = {"t_fail": float(r.t_fail[b]), "fail_reason": r.fail_reason[b],
                "fell": bool(r.t_fail[b] < args.duration)}
        if r.t_fail[b] >= args.window[1]:
            cell.update(episode_measures(tr["t"], tr["com"][:, b, 0], tr["q"][:, b, :],
                                         r.extra["trace"][b, :, 1], tuple(args.window), cfg.control_period))
        out[name] = cell
    return out


def key(preset: str, level: float, seed: int) -> str:
    return f"{preset}|{level:g}|{seed}"


def summarise(ck: Checkpoint, presets, levels, seeds) -> dict:
    """{preset: [{level, n, n_fell, mean/SD of every measure over standing seeds}, …]}."""
    out = {}
    for p in presets:
        rows = []
        for lv in levels:
            cells = [ck[key(p, lv, s)] for s in seeds if key(p, lv, s) in ck]
            if not cells:
                continue
            row = {"level": lv, "n": len(cells), "n_fell": sum(c["fell"] for c in cells),
                   "t_fail_min": min(c["t_fail"] for c in cells)}
            for m in MEASURES:
                v = np.array([c[m] for c in cells if m in c], dtype=float)
                row[m] = (float(np.mean(v)), float(np.std(v, ddof=1)) if v.size > 1 else 0.0) if v.size else None
            rows.append(row)
        out[p] = rows
    return out


def crossing(rows: list[dict], measure: str, target: float) -> float | None:
    """Lowest σ > 0 where the seed mean of ``measure`` crosses ``target`` (log-linear interp)."""
    pts = [(r["level"], r[measure][0]) for r in rows if r[measure] is not None and r["level"] > 0]
    for (l0, v0), (l1, v1) in zip(pts, pts[1:]):
        if (v0 - target) * (v1 - target) <= 0 and v0 != v1:
            f = (target - v0) / (v1 - v0)
            return float(10 ** (np.log10(l0) + f * (np.log10(l1) - np.log10(l0))))
    return None


def print_tables(summary: dict, bands: dict, duration: float) -> dict:
    found = {}
    for p, rows in summary.items():
        print(f"\n### {p}\n")
        print("| σ | fell / seeds (first t_fail s) | CoM AP range mm | CoP AP range mm | CoP AP mean vel cm/s "
              "| hip–knee r | hip–ankle r | knee–ankle r |")
        print("|---|---|---|---|---|---|---|---|")
        for r in rows:
            cells = []
            for m in MEASURES:
                v = r[m]
                nd = 3 if m in ("hip-knee", "hip-ankle", "knee-ankle", "cop_ap_mean_velocity_cm_s") else 2
                cells.append("—" if v is None else f"{v[0]:.{nd}f} ± {v[1]:.{nd}f}")
            tf = f" ({r['t_fail_min']:.2f})" if r["n_fell"] else ""
            print(f"| {r['level']:g} | {r['n_fell']} / {r['n']}{tf} | " + " | ".join(cells) + " |")
        fall = next((r["level"] for r in rows if r["n_fell"]), None)
        found[p] = {m: crossing(rows, m, bands[m][0]) for m in bands}
        inside = {m: [r["level"] for r in rows if r[m] is not None and abs(r[m][0] - bands[m][0]) <= bands[m][1]]
                  for m in bands}
        found[p]["first_fall_level"] = fall
        print(f"\n{p}: σ where the seed mean meets the human mean: "
              + ", ".join(f"{m} {('%.2g' % v) if v else 'not reached'}" for m, v in found[p].items()
                          if m != "first_fall_level")
              + f"; first σ with a fall within {duration:g} s: {fall if fall is not None else 'none'}")
        print(f"{p}: levels whose seed mean lies within the human mean ± SD: "
              + ", ".join(f"{m} {[f'{v:g}' for v in inside[m]] or 'none'}" for m in bands))
    return found


def draw(summary: dict, bands: dict, levels, path: pathlib.Path, args) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pos = [lv for lv in levels if lv > 0]
    x0 = min(pos) / 3 if pos else 1e-6          # where σ = 0 is drawn
    panels = [("com_ap_range_mm", "CoM AP range (mm)", True), ("cop_ap_range_mm", "CoP AP range (mm)", True),
              ("cop_ap_mean_velocity_cm_s", "CoP AP mean velocity (cm/s)", True),
              ("hip-ankle", "hip–ankle r", False), ("hip-knee", "hip–knee r", False),
              ("knee-ankle", "knee–ankle r", False)]
    fig, axes = plt.subplots(2, 3, figsize=(13, 8))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    decades = [10.0 ** k for k in range(int(np.floor(np.log10(min(pos or [1e-5])))), int(np.ceil(np.log10(max(pos or [1e-2])))) + 1)]
    for ax, (m, label, logy) in zip(axes.flat, panels):
        title = "human: none"
        if m in bands:
            mu, sd, src = bands[m]
            ax.axhspan(mu - sd, mu + sd, color="0.85", zorder=0)
            ax.axhline(mu, color="0.55", lw=1, zorder=0)
            title = f"human: {src}, mean ± SD (grey)"
        if m == "knee-ankle":
            for mu in (0.88, -0.87):
                ax.axhline(mu, color="0.55", lw=1, ls="--", zorder=0)
            title = "human: Günther 2009, in-phase 0.88 / anti-phase −0.87 (dashed)"
        for c, (p, rows) in zip(colours, summary.items()):
            xs = [r["level"] if r["level"] > 0 else x0 for r in rows if r[m] is not None]
            ys = np.array([r[m] for r in rows if r[m] is not None])
            if len(xs):
                ax.errorbar(xs, ys[:, 0], yerr=ys[:, 1], marker="o", ms=4, capsize=2, color=c, label=p)
            falls = [r["level"] for r in rows if r["n_fell"] == r["n"] and r["level"] > 0]
            if falls:
                ax.axvline(min(falls), color=c, ls=":", lw=1.2)
        ax.set_xscale("log")
        ax.set_xticks([x0] + decades, ["σ = 0"] + [f"$10^{{{int(np.log10(d))}}}$" for d in decades])
        ax.minorticks_off()
        if logy:
            ax.set_yscale("log")
        else:
            ax.set_ylim(-1.05, 1.05)
        ax.set_xlabel("sensory noise SD σ")
        ax.set_ylabel(label)
        ax.set_title(title, fontsize=8)
        ax.grid(alpha=0.3)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8)
    fig.suptitle(f"Sway vs white sensory noise on L (σ·L0) and L̇ (σ·V_max): {args.duration:g} s episodes, window "
                 f"{args.window[0]:g}–{args.window[1]:g} s, seeds {args.seeds}; mean ± SD over the seeds that stood; "
                 "dotted: first σ at which every seed fell", fontsize=9)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--presets", nargs="+", default=list(DEFAULT_PRESETS))
    ap.add_argument("--levels", nargs="+", type=float, default=list(DEFAULT_LEVELS),
                    help="sensory noise SDs σ, ascending (fraction of L0 and of V_max)")
    ap.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3])
    ap.add_argument("--duration", type=float, default=60.0, help="episode length (s)")
    ap.add_argument("--window", nargs=2, type=float, default=[30.0, 60.0], help="analysis window (s; Jiang 2016 Table 4: 30–60 s)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default=str(REPO / "docs" / "figures" / "noise_sweep.json"))
    ap.add_argument("--figure", default=str(REPO / "docs" / "figures" / "noise_sweep.png"))
    args = ap.parse_args(argv)
    levels = sorted(set(args.levels))
    if levels[0] < 0:
        ap.error("--levels must be >= 0")
    if not (0 <= args.window[0] < args.window[1] <= args.duration):
        ap.error("--window must lie inside the episode")
    meta = {"duration": args.duration, "window": list(args.window), "noise": "sensory L and Ldot, same SD, white",
            "record_every": RECORD_EVERY}
    ck = Checkpoint(args.out, meta)
    model = load_model()
    t_start = time.perf_counter()
    live = list(args.presets)
    for lv in levels:
        for seed in (args.seeds[:1] if lv == 0 else args.seeds):      # σ = 0: every seed is the same run
            todo = [p for p in live if key(p, lv, seed) not in ck]
            if todo:
                t0 = time.perf_counter()
                cells = run_level(model, todo, lv, seed, args)
                for p, c in cells.items():
                    ck.put(key(p, lv, seed), c)
                print(f"σ={lv:g} seed={seed}: " + "; ".join(
                    f"{p} " + (f"fell {c['t_fail']:.2f} s ({c['fail_reason']})" if c["fell"] else
                               f"CoM {c['com_ap_range_mm']:.2f} mm, CoP {c['cop_ap_range_mm']:.2f} mm, "
                               f"hip–ankle {c['hip-ankle']:.2f}") for p, c in cells.items())
                      + f"  [{time.perf_counter() - t0:.1f} s wall]", flush=True)
        live = [p for p in live if not all(ck[key(p, lv, s)]["fell"] for s in args.seeds if key(p, lv, s) in ck)]
        if not live:
            break
    bands = human_bands()
    summary = summarise(ck, args.presets, levels, args.seeds)
    print_tables(summary, bands, args.duration)
    print(f"\nwall {time.perf_counter() - t_start:.0f} s this run; load {os.getloadavg()[0]:.1f}")
    draw(summary, bands, levels, pathlib.Path(args.figure), args)
    print(f"figure: {args.figure}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
