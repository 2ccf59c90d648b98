"""``stance-optimize robustness PRESET``: the survival map of a preset (direct mode, local threads).

Runs the grid of :mod:`stance_optimizer.robustness` (F0 × 1.0 … 0.6 against +0 … +60 ms on
τ_trans, optionally noise levels and seeds) with the preset's whole controller (channels and
pathways) and writes into ``--out``::

    robustness_<preset>.json              grid, every episode, per-cell summary, sway, wall time
    robustness_<preset>.md                the tables (markdown) with the command
    robustness_<preset>.png               the heat map (median T_fail per cell)
    robustness_<preset>_sway.png          the six human sway measures against strength and delay
                                          (episodes of 20 s or more with a standing cell)
    robustness_<preset>.checkpoint.json   finished episodes, rewritten after each one

``--resume`` continues a killed run from its checkpoint (the same grid and preset file only).

Example::

    stance-optimize robustness default --duration 60 --out runs/robustness --threads 2
"""
from __future__ import annotations

import argparse
import datetime as _dt
import pathlib
import shlex
import subprocess
import sys
import time

from . import robustness_sway as RS
from .progress import format_eta
from .robustness import (DEFAULT_EXTRA_DELAYS, DEFAULT_STRENGTHS, GridSpec, RobustnessError, heat_map,
                         markdown_table, run_grid, save_json_atomic)


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="stance-optimize robustness", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("preset", help="preset file, or the name of a shipped preset (default, opt_uff3p44_seed1, …)")
    ap.add_argument("--out", default="runs/robustness", help="output folder (default runs/robustness)")
    ap.add_argument("--duration", type=float, default=60.0, help="episode length, s")
    ap.add_argument("--strengths", type=float, nargs="+", default=DEFAULT_STRENGTHS,
                    help="factors on every muscle's F0 (default 1.0 0.9 0.8 0.7 0.6)")
    ap.add_argument("--extra-delays-ms", type=float, nargs="+", default=[1e3 * d for d in DEFAULT_EXTRA_DELAYS],
                    help="added to the preset's τ_trans, ms, multiples of the 1 ms control period "
                         "(default 0 10 … 60)")
    ap.add_argument("--noise", nargs="+", default=["0"], metavar="LEVEL",
                    help="noise levels: factors on the profile --sensory-noise / --motor-noise (default 0 = off); "
                         "'preset' first: the profile is the preset's own noise section (levels after it, default 1)")
    ap.add_argument("--sensory-noise", type=float, default=None,
                    help="sensory noise SD at level 1 on L (× L0) and on L̇ (× V_max) (default 1e-4)")
    ap.add_argument("--motor-noise", type=float, default=None,
                    help="motor noise SD on the excitation at level 1 (additive; default 0 = none)")
    ap.add_argument("--seeds", type=int, nargs="+", default=None,
                    help="noise seeds of every noisy cell: one value N = seeds 1 … N, several = those seeds "
                         "(default 1; with --noise preset: the preset's own seed)")
    ap.add_argument("--noise-cutoff-hz", type=float, default=None, help="low-pass of the noise (0 = white, the default)")
    ap.add_argument("--threads", type=int, default=2, help="episodes run at once (one thread each)")
    ap.add_argument("--model", default=None, help="model card (default models/stance70.yaml)")
    ap.add_argument("--resume", action="store_true", help="continue from the output folder's checkpoint")
    ap.add_argument("--quiet", action="store_true")
    return ap


def shown_path(path: pathlib.Path) -> str:
    """``path`` relative to the working folder when it lies inside it (no machine paths in the
    results of a run from the repository root), else absolute."""
    p = path.resolve()
    try:
        return str(p.relative_to(pathlib.Path.cwd().resolve()))
    except ValueError:
        return str(p)


def _source_revision() -> str | None:
    """'<commit>' or '<commit>+modified' of the source tree (None outside a git checkout)."""
    here = pathlib.Path(__file__).resolve().parent
    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=10)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", "../.."], cwd=here,
                               capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    if rev.returncode != 0:
        return None
    return rev.stdout.strip() + ("+modified" if dirty.stdout.strip() else "")


def _noise_args(args: argparse.Namespace, preset) -> dict:
    """GridSpec noise fields of the command line (UserInputError naming the option)."""
    words = list(args.noise)
    profile = "options"
    if words and words[0] == "preset":
        profile, words = "preset", words[1:] or ["1"]
        given = [o for o, v in (("--sensory-noise", args.sensory_noise), ("--motor-noise", args.motor_noise),
                                ("--noise-cutoff-hz", args.noise_cutoff_hz)) if v is not None]
        if given:
            raise RobustnessError(f"{', '.join(given)}: not with --noise preset (the preset's noise section sets it)")
    try:
        levels = tuple(float(w) for w in words)
    except ValueError:
        raise RobustnessError(f"--noise: expected numbers, or 'preset' then numbers, got {args.noise}") from None
    if args.seeds is None:
        seeds = 1
        if profile == "preset":
            from stance_sim.schema.preset import load_preset
            noise = load_preset(preset).noise
            seeds = (noise["seed"],) if noise is not None else 1
    else:
        seeds = args.seeds[0] if len(args.seeds) == 1 else tuple(args.seeds)
    return dict(noise_levels=levels, noise_profile=profile, seeds=seeds,
                sensory_noise=1e-4 if args.sensory_noise is None else args.sensory_noise,
                motor_noise=0.0 if args.motor_noise is None else args.motor_noise,
                noise_cutoff_hz=0.0 if args.noise_cutoff_hz is None else args.noise_cutoff_hz)


def main(argv: list[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    from stance_sim.schema.preset import PresetError, resolve_preset
    try:
        preset = resolve_preset(args.preset)
    except PresetError as exc:
        raise SystemExit(f"stance-optimize robustness: {exc}") from None
    delays = tuple(round(ms * 1e-3, 6) for ms in args.extra_delays_ms)
    try:
        grid = GridSpec(preset=shown_path(preset), duration=args.duration, strengths=tuple(args.strengths),
                        extra_delays=delays, model=args.model, **_noise_args(args, preset))
    except RobustnessError as exc:
        raise SystemExit(f"stance-optimize robustness: {exc}") from None
    out = pathlib.Path(args.out)
    stem = f"robustness_{preset.stem}"
    t0 = time.perf_counter()

    ran = [0]  # episodes finished by this process (the ETA's rate; resumed ones are not counted)

    def progress(done: int, total: int, rec: dict) -> None:
        ran[0] += 1
        if args.quiet:
            return
        eta = (time.perf_counter() - t0) / ran[0] * (total - done)
        what = "stands" if rec["t_fail_s"] >= grid.duration else f"{rec['t_fail_s']:.3f} s {rec['fail_reason']}"
        print(f"robustness {done}/{total} | F0 × {rec['strength']:g}, +{1e3 * rec['extra_delay_s']:.0f} ms"
              + (f", noise × {rec['noise']:g} seed {rec['seed']}" if rec["noise"] else "")
              + f": {what} | {rec['wall_s']:.1f} s wall | ETA {format_eta(eta)}", file=sys.stderr, flush=True)

    try:
        result = run_grid(grid, out / f"{stem}.checkpoint.json", threads=args.threads, resume=args.resume,
                          on_episode=progress)
    except RobustnessError as exc:
        raise SystemExit(f"stance-optimize robustness: {exc}") from None
    # the grid's command: a resumed run gives the same file, so --resume is left out
    given = argv if argv is not None else sys.argv[2:]
    command = "stance-optimize robustness " + " ".join(shlex.quote(a) for a in given if a != "--resume")
    result["command"] = command
    result["date"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    result["source"] = _source_revision()
    fig = heat_map(result, out / f"{stem}.png")
    result["figure"] = fig.name
    table = markdown_table(result)
    result["table_markdown"] = table
    sway_md = _sway_outputs(result, out / f"{stem}_sway.png")
    save_json_atomic(out / f"{stem}.json", result)
    (out / f"{stem}.md").write_text(f"# Survival map: `{preset.name}`\n\n```\n{command}\n```\n\n{table}\n"
                                    f"Wall time {result['wall_s']:.1f} s. ![survival map]({fig.name})\n" + sway_md)
    print(table)
    print(f"wrote {out / stem}.json, .md, .png{', _sway.png' if result.get('sway_figure') else ''}; "
          f"wall {result['wall_s']:.1f} s")
    return 0


def _sway_outputs(result: dict, fig_path: pathlib.Path) -> str:
    """Add the sway table, trend summary and figure name to ``result`` (episodes of 20 s or more);
    returns their markdown ('' without a sway window)."""
    if "sway_window" not in result:
        return ""
    result["sway_table_markdown"] = RS.sway_table(result)
    result["sway_summary_markdown"] = RS.trends_summary(result["sway_trends"])
    md = f"\n## Sway against human data\n\n{result['sway_table_markdown']}\n{result['sway_summary_markdown']}"
    fig = RS.sway_figure(result, fig_path)
    if fig is not None:
        result["sway_figure"] = fig.name
        md += f"\n![sway against strength and delay]({fig.name})\n"
    return md


if __name__ == "__main__":
    sys.exit(main())
