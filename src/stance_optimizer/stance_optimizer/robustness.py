"""Survival maps: how long a preset stands when its muscles weaken and its loop slows down.

A grid of direct-mode episodes of one preset: every muscle's F0 × ``strength`` against an
``extra_delay`` (s) added to the preset's transmission delay τ_trans (the loop delay
τ_fb + τ_trans grows by exactly that; τ_fb, the sensing-side delay, is left as the preset has
it), optionally against a noise level: a factor on a noise profile (sensory noise of SD
``sensory_noise`` on both sensed channels, × L0 on L and × V_max on L̇, as in
bench/study_noise.py; motor noise of SD ``motor_noise`` on the excitation, off by default), with
``seeds`` noise seeds per noisy cell. Each episode gives
T_fail (s; = the duration when it stood) and its failure reason.

The cell at strength 1.0, +0 s and no noise is exactly ``run_episodes`` of the preset with its
own delays (same config, same numbers bit for bit). Episodes run one per call on a pool of
threads (the compiled episode releases the GIL), each thread with its own model, so the numbers
do not depend on the thread count. Finished episodes are checkpointed to a JSON file (atomic
replace) after each one; a rerun with ``resume=True`` skips them.

Example::

    from stance_optimizer.robustness import GridSpec, run_grid, markdown_table
    grid = GridSpec(preset="models/presets/default.yaml", duration=60.0)
    result = run_grid(grid, "runs/robustness/default.checkpoint.json", threads=2)
    print(markdown_table(result))
"""
from __future__ import annotations

import concurrent.futures
import dataclasses
import hashlib
import json
import os
import pathlib
import threading
import time
from typing import Any, Callable

import numpy as np

from stance_sim.errors import UserInputError

from .checkpoint import save_json_atomic

#: Default axes: F0 × 1.0 … 0.6 and +0 … +60 ms in 10 ms steps (includes +0, +20, +40, +60).
DEFAULT_STRENGTHS = (1.0, 0.9, 0.8, 0.7, 0.6)
DEFAULT_EXTRA_DELAYS = (0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06)


class RobustnessError(UserInputError):
    """A grid that cannot run or resume (names the file or the setting)."""


@dataclasses.dataclass(frozen=True)
class GridSpec:
    """What the survival map runs (SI units: s, Hz; strength is a factor on every F0)."""

    preset: str
    duration: float = 60.0
    strengths: tuple[float, ...] = DEFAULT_STRENGTHS
    extra_delays: tuple[float, ...] = DEFAULT_EXTRA_DELAYS
    #: factors on the noise profile below (0 = no noise)
    noise_levels: tuple[float, ...] = (0.0,)
    #: noise profile at level 1: sensory SD on L (fraction of L0) and on L̇ (fraction of V_max),
    #: motor SD on the excitation (additive, excitation units)
    sensory_noise: float = 1e-4
    motor_noise: float = 0.0
    #: noise seeds per noisy cell (1 … seeds); a noise-free cell runs once (seed None)
    seeds: int = 1
    noise_cutoff_hz: float = 0.0
    model: str | None = None
    muscle_set: str = "gait2392"

    def __post_init__(self) -> None:
        for name in ("strengths", "extra_delays", "noise_levels"):
            vals = tuple(float(v) for v in getattr(self, name))
            if not vals:
                raise RobustnessError(f"{name}: give at least one value")
            if len(set(vals)) != len(vals):
                raise RobustnessError(f"{name}: repeated values {vals}")
            object.__setattr__(self, name, vals)
        if not all(s > 0 and np.isfinite(s) for s in self.strengths):
            raise RobustnessError(f"strengths must be positive factors on F0, got {self.strengths}")
        if not all(d >= 0 and np.isfinite(d) for d in self.extra_delays):
            raise RobustnessError(f"extra_delays must be >= 0 s, got {self.extra_delays}")
        if not all(n >= 0 and np.isfinite(n) for n in self.noise_levels):
            raise RobustnessError(f"noise_levels must be >= 0, got {self.noise_levels}")
        for name in ("sensory_noise", "motor_noise", "noise_cutoff_hz"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v >= 0):
                raise RobustnessError(f"{name} must be a finite number >= 0, got {v!r}")
        if not (isinstance(self.seeds, int) and self.seeds >= 1):
            raise RobustnessError(f"seeds must be an integer >= 1, got {self.seeds!r}")
        if not (self.duration > 0 and np.isfinite(self.duration)):
            raise RobustnessError(f"duration must be a positive number of seconds, got {self.duration}")

    def to_dict(self) -> dict[str, Any]:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in dataclasses.asdict(self).items()}


@dataclasses.dataclass(frozen=True)
class Episode:
    """One episode of the grid: a cell (strength, extra delay s, noise SD) and a noise seed."""

    strength: float
    extra_delay: float
    noise: float
    seed: int | None

    @property
    def key(self) -> str:
        return (f"F{self.strength:.4f}_d{1e3 * self.extra_delay:.1f}ms_n{self.noise:g}"
                f"_s{'-' if self.seed is None else self.seed}")


def episodes(grid: GridSpec) -> list[Episode]:
    """Every episode of the grid, noise-major, then strength, then delay, then seed."""
    out = []
    for n in grid.noise_levels:
        seeds: list[int | None] = [None] if n == 0 else list(range(1, grid.seeds + 1))
        for s in grid.strengths:
            for d in grid.extra_delays:
                out += [Episode(s, d, n, seed) for seed in seeds]
    return out


def file_sha256(path: str | os.PathLike) -> str:
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def preset_spec(model: Any, preset_path: str | os.PathLike):
    """(EpisodeSpec of one row, Preset): the preset's posture, u_ff (as initial activation too) and gains."""
    from stance_controller.episode import preset_episode
    from stance_controller.preset import load_preset
    p = load_preset(preset_path, pair_names=list(model.pair_names))
    if not p.complete:
        raise RobustnessError(f"preset {preset_path}: needs u_ff, gains and postures (a full preset)")
    spec, _ = preset_episode(model, p)
    return spec, p


def episode_config(grid: GridSpec, preset: Any, ep: Episode):
    """EpisodeConfig of one grid episode: the preset's delays with ``ep.extra_delay`` on τ_trans."""
    from stance_controller.episode import EpisodeConfig
    sd = ep.noise * grid.sensory_noise
    noise = dict(sensory_noise=sd, sensory_velocity_noise=sd, motor_noise=ep.noise * grid.motor_noise,
                 noise_cutoff_hz=grid.noise_cutoff_hz, seed=ep.seed) if ep.noise > 0 else {}
    # round to the microsecond so 0.04 + 0.02 is the 60-tick delay it names, not 0.060000000000000005
    tau_trans = round(float(preset.tau_trans) + ep.extra_delay, 6)
    # vestibular/visual channels: the preset's delays (they share τ_trans, so the extra delay acts
    # on them too) and its channel noise scaled by the grid's noise level (none at level 0)
    from stance_controller.channels import Channels
    ch = Channels.from_preset(preset).config_fields()
    for k in ("vestibular_noise", "vestibular_rate_noise", "visual_noise", "visual_velocity_noise"):
        ch[k] = ep.noise * ch[k]
    return EpisodeConfig(duration=grid.duration, tau_fb=preset.tau_fb, tau_trans=tau_trans,
                         strength=ep.strength, **noise, **ch)


def _identity(grid: GridSpec) -> dict[str, Any]:
    """What a checkpoint must match to be resumed: the grid and the preset file's bytes."""
    return {"grid": grid.to_dict(), "preset_sha256": file_sha256(grid.preset)}


def load_checkpoint(path: str | os.PathLike, grid: GridSpec) -> dict[str, dict]:
    """Finished episodes (key → record) of a checkpoint written for this very grid."""
    path = pathlib.Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise RobustnessError(f"checkpoint {path}: unreadable ({exc})") from None
    want = _identity(grid)
    for k, v in want.items():
        if doc.get(k) != v:
            raise RobustnessError(f"checkpoint {path}: written for another {k} ({doc.get(k)!r}, now {v!r}); "
                                  f"use another output folder or delete it")
    return dict(doc.get("episodes", {}))


class _Runner:
    """Runs grid episodes on threads, one model per thread (loaded on first use)."""

    def __init__(self, grid: GridSpec) -> None:
        self.grid = grid
        self._local = threading.local()

    def _model(self):
        if not hasattr(self._local, "model"):
            from stance_sim.model import load_model
            self._local.model = load_model(self.grid.model, muscle_set=self.grid.muscle_set)
            self._local.spec, self._local.preset = preset_spec(self._local.model, self.grid.preset)
        return self._local.model, self._local.spec, self._local.preset

    def __call__(self, ep: Episode) -> dict[str, Any]:
        from stance_controller.episode import run_episodes
        model, spec, preset = self._model()
        cfg = episode_config(self.grid, preset, ep)
        t0 = time.perf_counter()
        r = run_episodes(model, spec, cfg, nthread=1)
        return {"strength": ep.strength, "extra_delay_s": ep.extra_delay, "noise": ep.noise, "seed": ep.seed,
                "tau_fb_s": cfg.tau_fb, "tau_trans_s": cfg.tau_trans,
                "t_fail_s": float(r.t_fail[0]), "fail_reason": str(r.fail_reason[0] or ""),
                "j_stability": float(r.j_stability[0]), "wall_s": time.perf_counter() - t0}


def run_grid(grid: GridSpec, checkpoint: str | os.PathLike, threads: int = 2, resume: bool = False,
             on_episode: Callable[[int, int, dict], None] | None = None) -> dict[str, Any]:
    """Run (or finish) the grid; returns the result document (see :func:`result_document`).

    ``checkpoint``: JSON file rewritten after every finished episode. An existing one is an error
    unless ``resume`` (then its finished episodes are kept, if it was written for this grid and
    preset file). ``on_episode(done, total, record)`` is called after each episode.
    """
    if not pathlib.Path(grid.preset).is_file():
        raise RobustnessError(f"preset {grid.preset}: file not found")
    if threads < 1:
        raise RobustnessError(f"threads must be >= 1, got {threads}")
    path = pathlib.Path(checkpoint)
    done: dict[str, dict] = {}
    if path.exists():
        if not resume:
            raise RobustnessError(f"checkpoint {path} exists: pass resume to continue it, or delete it")
        done = load_checkpoint(path, grid)
    todo_all = episodes(grid)
    keys = {ep.key for ep in todo_all}
    done = {k: v for k, v in done.items() if k in keys}
    todo = [ep for ep in todo_all if ep.key not in done]
    ident = _identity(grid)
    t_start = time.perf_counter()
    wall_before = float(_wall_of(path) if path.exists() and resume else 0.0)

    def save() -> None:
        save_json_atomic(path, {**ident, "wall_s": wall_before + time.perf_counter() - t_start,
                                "episodes": done})

    save()
    runner = _Runner(grid)
    with concurrent.futures.ThreadPoolExecutor(threads, thread_name_prefix="stance-robustness") as pool:
        futures = {pool.submit(runner, ep): ep for ep in todo}
        for fut in concurrent.futures.as_completed(futures):
            ep = futures[fut]
            done[ep.key] = fut.result()
            save()
            if on_episode is not None:
                on_episode(len(done), len(todo_all), done[ep.key])
    wall = wall_before + time.perf_counter() - t_start
    return result_document(grid, [done[ep.key] for ep in todo_all], wall)


def _wall_of(path: pathlib.Path) -> float:
    try:
        return float(json.loads(path.read_text()).get("wall_s", 0.0))
    except (OSError, ValueError):
        return 0.0


def result_document(grid: GridSpec, records: list[dict], wall_s: float) -> dict[str, Any]:
    """The grid, its episodes in grid order, and each cell's summary."""
    cells = []
    for n in grid.noise_levels:
        for s in grid.strengths:
            for d in grid.extra_delays:
                rs = [r for r in records if r["strength"] == s and r["extra_delay_s"] == d and r["noise"] == n]
                t = np.array([r["t_fail_s"] for r in rs])
                reasons = [r["fail_reason"] for r in rs if r["fail_reason"]]
                cells.append({"strength": s, "extra_delay_s": d, "noise": n, "episodes": len(rs),
                              "stood": int(np.sum(t >= grid.duration)), "t_fail_median_s": float(np.median(t)),
                              "t_fail_min_s": float(t.min()),
                              "fail_reasons": sorted(set(reasons), key=reasons.index)})
    return {"grid": grid.to_dict(), "preset_sha256": file_sha256(grid.preset), "wall_s": wall_s,
            "cells": cells, "episodes": records}


def _cell_text(c: dict, duration: float) -> str:
    if c["episodes"] == 1:
        return f"stands {duration:g} s" if c["stood"] else f"{c['t_fail_median_s']:.3g} s {c['fail_reasons'][0]}"
    text = f"{c['stood']}/{c['episodes']} stand"
    if c["stood"] < c["episodes"]:
        text += f"; median {c['t_fail_median_s']:.3g} s ({', '.join(c['fail_reasons'])})"
    return text


def markdown_table(result: dict) -> str:
    """One markdown table per noise level: rows strength (× F0), columns extra loop delay (ms)."""
    g = result["grid"]
    out = []
    for n in g["noise_levels"]:
        cells = [c for c in result["cells"] if c["noise"] == n]
        head = "noise off" if n == 0 else (
            f"noise × {n:g} (sensory SD {n * g['sensory_noise']:g}·L0 on L and ·V_max on L̇, "
            f"motor SD {n * g['motor_noise']:g}"
            + (f", {g['noise_cutoff_hz']:g} Hz low-pass" if g["noise_cutoff_hz"] else ", white")
            + f"), {g['seeds']} seeds per cell")
        out += [f"{head}; T_fail of a {g['duration']:g} s episode (reason):", "",
                "| F0 × | " + " | ".join(f"+{1e3 * d:.0f} ms" for d in g["extra_delays"]) + " |",
                "|---|" + "---|" * len(g["extra_delays"])]
        for s in g["strengths"]:
            row = [c for c in cells if c["strength"] == s]
            out.append(f"| {s:.2f} | " + " | ".join(_cell_text(c, g["duration"]) for c in row) + " |")
        out.append("")
    return "\n".join(out)


_SHORT = {"heel": "heel", "toe": "toe", "com": "CoM", "diverged": "div"}


def _short_reason(reason: str) -> str:
    """'heel_r_off' → 'heel r', 'com_low' → 'CoM low' (figure annotations)."""
    parts = reason.split("_")
    return " ".join([_SHORT.get(parts[0], parts[0])] + [p for p in parts[1:] if p != "off"])


def heat_map(result: dict, path: str | os.PathLike, title: str | None = None) -> pathlib.Path:
    """PNG heat map of the median T_fail per cell (log colour scale, one panel per noise level),
    each cell annotated with T_fail and the failure event (or 'stands'; k/n standing with seeds)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    g = result["grid"]
    dur = g["duration"]
    levels, S, D = g["noise_levels"], g["strengths"], g["extra_delays"]
    ncol = min(2, len(levels))
    nrow = -(-len(levels) // ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(1.0 + 1.25 * len(D) * ncol, (1.2 + 0.7 * len(S)) * nrow),
                             squeeze=False)
    for ax in axes.flat[len(levels):]:
        ax.set_visible(False)
    from matplotlib.colors import LogNorm
    im = None
    t_low = min(c["t_fail_median_s"] for c in result["cells"])
    norm = LogNorm(vmin=min(t_low, dur) / 1.5, vmax=dur)  # log: a fall at 1 s and at 3 s look different
    for ax, n in zip(axes.flat, levels):
        cells = {(c["strength"], c["extra_delay_s"]): c for c in result["cells"] if c["noise"] == n}
        T = np.array([[cells[(s, d)]["t_fail_median_s"] for d in D] for s in S])
        im = ax.imshow(T, norm=norm, cmap="viridis", aspect="auto")
        for i, s in enumerate(S):
            for j, d in enumerate(D):
                c = cells[(s, d)]
                if c["episodes"] > 1:
                    txt = f"{c['stood']}/{c['episodes']}\n{c['t_fail_median_s']:.3g} s"
                elif c["stood"]:
                    txt = "stands"
                else:
                    txt = f"{c['t_fail_median_s']:.3g} s\n{_short_reason(c['fail_reasons'][0])}"
                ax.text(j, i, txt, ha="center", va="center", fontsize=7,
                        color="black" if norm(T[i, j]) > 0.6 else "white")
        ax.set_xticks(range(len(D)), [f"+{1e3 * d:.0f}" for d in D])
        ax.set_yticks(range(len(S)), [f"{s:.2f}" for s in S])
        ax.set_xlabel("extra loop delay on τ_trans (ms)")
        ax.set_ylabel("muscle strength (F0 ×)")
        ax.set_title("noise off" if n == 0 else f"noise × {n:g}", fontsize=9)
    cb = fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.9)
    cb.set_label(f"T_fail (s, log scale; {dur:g} = stands)")
    title = title or f"Survival map: {pathlib.Path(g['preset']).stem}, {dur:g} s episodes"
    if len(levels) == 1:
        axes[0][0].set_title(title + ("" if levels[0] == 0 else f", noise × {levels[0]:g}"), fontsize=9)
    else:
        fig.suptitle(title, fontsize=10)
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
