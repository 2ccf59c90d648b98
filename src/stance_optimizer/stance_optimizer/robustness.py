"""Survival maps: how long a preset stands when its muscles weaken and its loop slows down.

A grid of direct-mode episodes of one preset: every muscle's F0 × ``strength`` against an
``extra_delay`` (s) added to the preset's transmission delay τ_trans (the loop delay
τ_fb + τ_trans grows by exactly that; τ_fb, the sensing-side delay, is left as the preset has
it), optionally against a noise level: a factor on a noise profile (``noise_profile='options'``:
sensory noise of SD ``sensory_noise`` on both sensed channels, × L0 on L and × V_max on L̇, as in
bench/study_noise.py, motor noise of SD ``motor_noise`` on the excitation, off by default;
``'preset'``: the preset's own ``noise:`` section), each noisy cell run once per noise seed of
``seeds``. Every episode runs the preset's whole controller: its channels (vestibular, visual)
and pathways (force feedback, integral, command filter) as ``preset_episode`` gives them. Each
episode gives T_fail (s; = the duration when it stood) and its failure reason; a cell survives
when every seed stood. A standing episode of 20 s or more also gets the human sway measures
(:mod:`stance_optimizer.robustness_sway`).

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

from . import robustness_sway as RS
from .checkpoint import save_json_atomic

#: Default axes: F0 × 1.0 … 0.6 and +0 … +60 ms in 10 ms steps (includes +0, +20, +40, +60).
DEFAULT_STRENGTHS = (1.0, 0.9, 0.8, 0.7, 0.6)
DEFAULT_EXTRA_DELAYS = (0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06)


class RobustnessError(UserInputError):
    """A grid that cannot run or resume (names the file or the setting)."""


#: Where the noise profile comes from: the grid's own options, or the preset's noise section.
NOISE_PROFILES = ("options", "preset")


def _seed_list(seeds: Any) -> tuple[int, ...]:
    """Noise seeds of a grid: an int N → (1, …, N); a sequence → its seeds (distinct, >= 0)."""
    from stance_sim.physics.noise import check_seed
    if isinstance(seeds, (int, np.integer)) and not isinstance(seeds, bool):
        if seeds < 1:
            raise RobustnessError(f"seeds: a count must be >= 1, got {seeds!r}")
        return tuple(range(1, int(seeds) + 1))
    try:
        vals = tuple(seeds)
    except TypeError:
        raise RobustnessError(f"seeds: expected a count or a list of integer seeds, got {seeds!r}") from None
    if not vals or any(isinstance(v, bool) or not isinstance(v, (int, np.integer)) for v in vals):
        raise RobustnessError(f"seeds: expected one or more integer seeds, got {seeds!r}")
    if len(set(vals)) != len(vals):
        raise RobustnessError(f"seeds: repeated values {vals}")
    try:
        return tuple(check_seed(int(v)) for v in vals)
    except ValueError as exc:
        raise RobustnessError(f"seeds: {exc}") from None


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
    #: noise seeds of every noisy cell: an int N (seeds 1 … N) or the seeds themselves; a
    #: noise-free cell runs once (seed None)
    seeds: int | tuple[int, ...] = 1
    #: 'options': the profile above; 'preset': the preset's noise section (sensory_noise,
    #: sensory_velocity_noise, motor_noise, motor_noise_mode, noise_cutoff_hz), × the level
    noise_profile: str = "options"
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
        object.__setattr__(self, "seeds", _seed_list(self.seeds))
        if self.noise_profile not in NOISE_PROFILES:
            raise RobustnessError(f"noise_profile must be one of {NOISE_PROFILES}, got {self.noise_profile!r}")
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
        seeds: list[int | None] = [None] if n == 0 else list(grid.seeds)
        for s in grid.strengths:
            for d in grid.extra_delays:
                out += [Episode(s, d, n, seed) for seed in seeds]
    return out


def file_sha256(path: str | os.PathLike) -> str:
    return hashlib.sha256(pathlib.Path(path).read_bytes()).hexdigest()


def preset_setup(model: Any, preset_path: str | os.PathLike):
    """(EpisodeSpec of one row, Preset, EpisodeConfig fields of its channels and pathways):
    ``preset_episode`` of the preset file (posture, u_ff as initial activation too, gains,
    channel and pathway gains; the channels' delays and noise, the force delay, integral limit
    and command-filter τ)."""
    from stance_controller.episode import preset_episode
    from stance_sim.schema.preset import load_preset
    p = load_preset(preset_path, pair_names=list(model.pair_names))
    if not p.complete:
        raise RobustnessError(f"preset {preset_path}: needs u_ff, gains and postures (a full preset)")
    spec, fields = preset_episode(model, p)
    return spec, p, fields


def preset_spec(model: Any, preset_path: str | os.PathLike):
    """(EpisodeSpec of one row, Preset): :func:`preset_setup` without the config fields."""
    spec, p, _ = preset_setup(model, preset_path)
    return spec, p


#: The noise profile's SDs (scaled by the noise level; the mode and cut-off are not).
_PROFILE_SDS = ("sensory_noise", "sensory_velocity_noise", "motor_noise")
#: The preset_episode config fields that are channel noise SDs (scaled by the grid's noise level).
_CHANNEL_NOISE = ("vestibular_noise", "vestibular_rate_noise", "visual_noise", "visual_velocity_noise")


def noise_profile(grid: GridSpec, preset: Any) -> dict[str, Any]:
    """The noise at level 1 (EpisodeConfig noise fields): the grid's options, or the preset's
    ``noise:`` section (RobustnessError naming the file when it has none)."""
    if grid.noise_profile == "preset":
        if preset.noise is None:
            raise RobustnessError(f"preset {grid.preset}: has no noise section (noise_profile 'preset', "
                                  "--noise preset); give noise levels and --sensory-noise/--motor-noise instead")
        n = preset.noise
        return {k: n[k] for k in ("sensory_noise", "sensory_velocity_noise", "motor_noise", "motor_noise_mode",
                                  "noise_cutoff_hz")}
    return {"sensory_noise": grid.sensory_noise, "sensory_velocity_noise": grid.sensory_noise,
            "motor_noise": grid.motor_noise, "motor_noise_mode": "additive", "noise_cutoff_hz": grid.noise_cutoff_hz}


def _preset_fields(preset: Any) -> dict[str, Any]:
    """preset_episode's EpisodeConfig fields of ``preset`` without a model (channels, pathways)."""
    from stance_controller.channels import Channels
    ch = Channels.from_preset(preset).config_fields()
    force, integral, filt = (preset.pathway(name) for name in ("force_feedback", "integral", "command_filter"))
    return dict(ch, force_delay=force["delay"], integral_limit=integral["limit"], command_tau=filt["tau"])


def episode_config(grid: GridSpec, preset: Any, ep: Episode, fields: dict[str, Any] | None = None):
    """EpisodeConfig of one grid episode: the preset's delays with ``ep.extra_delay`` on τ_trans,
    its channel and pathway ``fields`` (``preset_episode``'s; None: read from ``preset``), and
    the noise profile × ``ep.noise`` with seed ``ep.seed`` (no noise at level 0)."""
    from stance_controller.episode import EpisodeConfig
    prof = noise_profile(grid, preset) if ep.noise > 0 else {}
    noise = {k: (v * ep.noise if k in _PROFILE_SDS else v) for k, v in prof.items()}  # SDs × level
    if ep.noise > 0:
        noise["seed"] = ep.seed
    # round to the microsecond so 0.04 + 0.02 is the 60-tick delay it names, not 0.060000000000000005
    tau_trans = round(float(preset.tau_trans) + ep.extra_delay, 6)
    # vestibular/visual channels share τ_trans (the extra delay acts on them too); their noise
    # is the preset's scaled by the grid's noise level (none at level 0)
    ch = dict(_preset_fields(preset) if fields is None else fields)
    for k in _CHANNEL_NOISE:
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
            from stance_sim.physics.model import load_model
            self._local.model = load_model(self.grid.model, muscle_set=self.grid.muscle_set)
            self._local.spec, self._local.preset, self._local.fields = preset_setup(self._local.model,
                                                                                    self.grid.preset)
        return self._local.model, self._local.spec, self._local.preset, self._local.fields

    def __call__(self, ep: Episode) -> dict[str, Any]:
        from stance_controller.episode import run_episodes
        model, spec, preset, fields = self._model()
        cfg = episode_config(self.grid, preset, ep, fields)
        window = RS.sway_window(self.grid.duration)
        t0 = time.perf_counter()
        r = run_episodes(model, spec, cfg, nthread=1, trace=window is not None)
        rec = {"strength": ep.strength, "extra_delay_s": ep.extra_delay, "noise": ep.noise, "seed": ep.seed,
               "tau_fb_s": cfg.tau_fb, "tau_trans_s": cfg.tau_trans,
               "t_fail_s": float(r.t_fail[0]), "fail_reason": str(r.fail_reason[0] or ""),
               "j_stability": float(r.j_stability[0])}
        if window is not None and rec["t_fail_s"] >= self.grid.duration:
            rec["sway"] = RS.episode_sway(r.extra["trace"][0], cfg.control_period, window)
        rec["wall_s"] = time.perf_counter() - t0
        return rec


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
    if grid.noise_profile == "preset":
        from stance_sim.schema.preset import load_preset
        noise_profile(grid, load_preset(grid.preset))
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


def _cell(grid: GridSpec, rs: list[dict], s: float, d: float, n: float) -> dict[str, Any]:
    """Summary of one cell's episodes ``rs``: survival over its seeds, T_fail and reason per seed,
    and (with measures) the sway means over the seeds that stood."""
    t = np.array([r["t_fail_s"] for r in rs])
    reasons = [r["fail_reason"] for r in rs if r["fail_reason"]]
    stood = int(np.sum(t >= grid.duration))
    cell = {"strength": s, "extra_delay_s": d, "noise": n, "episodes": len(rs), "stood": stood,
            "survives": stood == len(rs), "t_fail_median_s": float(np.median(t)), "t_fail_min_s": float(t.min()),
            "fail_reasons": sorted(set(reasons), key=reasons.index),
            "per_seed": [{"seed": r["seed"], "t_fail_s": r["t_fail_s"], "fail_reason": r["fail_reason"]} for r in rs]}
    sw = RS.cell_sway(rs)
    if sw is not None:
        cell["sway"] = sw
    return cell


def result_document(grid: GridSpec, records: list[dict], wall_s: float) -> dict[str, Any]:
    """The grid, its noise profile, its episodes in grid order, each cell's summary and, for
    episodes of 20 s or more, the sway window, the human table and the sway trends."""
    from stance_sim.schema.preset import load_preset
    cells = []
    for n in grid.noise_levels:
        for s in grid.strengths:
            for d in grid.extra_delays:
                rs = [r for r in records if r["strength"] == s and r["extra_delay_s"] == d and r["noise"] == n]
                cells.append(_cell(grid, rs, s, d, n))
    doc = {"grid": grid.to_dict(), "preset_sha256": file_sha256(grid.preset), "wall_s": wall_s,
           "noise_profile": noise_profile(grid, load_preset(grid.preset)), "cells": cells, "episodes": records}
    window = RS.sway_window(grid.duration)
    if window is not None:
        doc.update(sway_window=window, sway_human=RS.human_block())
        doc["sway_trends"] = RS.sway_trends(doc)
    return doc


def _cell_text(c: dict, duration: float) -> str:
    if c["episodes"] == 1:
        return f"stands {duration:g} s" if c["stood"] else f"{c['t_fail_median_s']:.3g} s {c['fail_reasons'][0]}"
    text = f"{c['stood']}/{c['episodes']} stand"
    if c["stood"] < c["episodes"]:
        text += f"; median {c['t_fail_median_s']:.3g} s ({', '.join(c['fail_reasons'])})"
    return text


def _noise_text(n: float, g: dict, prof: dict | None) -> str:
    """'noise × n (…SDs…, white|… Hz low-pass), k seeds per cell (…)' of a table's heading."""
    if prof is None:  # a result written before the profile was recorded
        prof = {"sensory_noise": g["sensory_noise"], "sensory_velocity_noise": g["sensory_noise"],
                "motor_noise": g["motor_noise"], "motor_noise_mode": "additive", "noise_cutoff_hz": g["noise_cutoff_hz"]}
    sl, sv = n * prof["sensory_noise"], n * prof["sensory_velocity_noise"]
    sens = (f"sensory SD {sl:g}·L0 on L and ·V_max on L̇" if sl == sv
            else f"sensory SD {sl:g}·L0 on L, {sv:g}·V_max on L̇")
    mode = "" if prof["motor_noise_mode"] == "additive" else f" {prof['motor_noise_mode']}"
    cut = f", {prof['noise_cutoff_hz']:g} Hz low-pass" if prof["noise_cutoff_hz"] else ", white"
    src = ", the preset's noise section" if g.get("noise_profile") == "preset" else ""
    seeds = g["seeds"] if isinstance(g["seeds"], int) else len(g["seeds"])
    names = "" if isinstance(g["seeds"], int) else f" ({', '.join(str(v) for v in g['seeds'])})"
    return f"noise × {n:g} ({sens}, motor SD {n * prof['motor_noise']:g}{mode}{cut}{src}), {seeds} seeds per cell{names}"


def markdown_table(result: dict) -> str:
    """One markdown table per noise level: rows strength (× F0), columns extra loop delay (ms)."""
    g = result["grid"]
    out = []
    for n in g["noise_levels"]:
        cells = [c for c in result["cells"] if c["noise"] == n]
        head = "noise off" if n == 0 else _noise_text(n, g, result.get("noise_profile"))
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
