"""``stance-optimize joint``: the joint u_ff + gains design from the command line (see joint_design).

Files in the run folder (label = ``--label``, default ``w<w_effort>`` or ``hold<S>``):
``joint_<label>_stage<k>.pkl`` (CMA-ES checkpoints), ``joint_<label>_validation.pkl``,
``joint_<label>_candidates.json`` (validated candidates), ``joint_<label>_pareto.md`` (table);
``joint --report`` merges every ``joint_*_candidates.json`` of the folder into ``joint_pareto.md``.
The most plausible stander of the longest validation is written as a preset to ``--preset-dir``.
"""
from __future__ import annotations

import argparse
import pathlib
from typing import Any

import numpy as np

from stance_sim.schema.controller_params import DEFAULT_DELAY


def joint_label(args: argparse.Namespace) -> str:
    """The run's label: ``--label``, else ``hold<S>`` / ``w<w_effort>`` ('.' written as 'p')."""
    if args.label:
        return args.label
    tag = f"hold{args.hold_norm:g}" if args.hold_norm is not None else f"w{args.w_effort:g}"
    return tag.replace(".", "p")


def per_stage(values: Any, n: int, name: str, command: str = "joint") -> list:
    """One value per curriculum stage: a single value repeated n times, else exactly n values
    (else SystemExit naming ``stance-optimize <command>`` and the option ``name``)."""
    vals = list(values)
    if len(vals) == 1:
        return vals * n
    if len(vals) != n:
        raise SystemExit(f"stance-optimize {command}: {name} needs 1 or {n} values (one per stage), got {len(vals)}")
    return vals


def seed_channels(args: argparse.Namespace, preset: Any) -> Any:
    """The seed preset's vestibular/visual channels with the delays of --vestibular-delay / --visual-delay."""
    import dataclasses as dc
    from stance_controller.channels import Channels
    ch = Channels.from_preset(preset)
    try:
        if getattr(args, "vestibular_delay", None) is not None:
            ch = dc.replace(ch, vestibular=dc.replace(ch.vestibular, delay=float(args.vestibular_delay)))
        if getattr(args, "visual_delay", None) is not None:
            ch = dc.replace(ch, visual=dc.replace(ch.visual, delay=float(args.visual_delay)))
    except ValueError as exc:  # a delay the channel refuses (stance_controller.channels names it)
        raise SystemExit(f"stance-optimize joint: {exc}") from None
    return ch


def settings_from_args(args: argparse.Namespace, channel_fields: dict | None = None) -> Any:
    from .joint_design import JointSettings, Stage
    n = len(args.stages)
    gens = per_stage(args.stage_generations, n, "--stage-generations")
    sigmas = per_stage(args.stage_sigmas, n, "--stage-sigmas")
    try:
        stages = tuple(Stage(float(d), int(g), float(s)) for d, g, s in zip(args.stages, gens, sigmas))
        return JointSettings(stages=stages, popsize=args.popsize, seed=args.seed, uff_param=args.uff_param,
                             sigma_uff=args.sigma_uff, w_effort=args.w_effort, hold_norm=args.hold_norm,
                             w_emg=args.w_emg,
                             validate=tuple(args.validate_durations), validate_top=args.validate_top,
                             channels=tuple(args.channels or ()), channel_groups=tuple(args.channel_groups or ()),
                             channel_fields=tuple(sorted(channel_fields.items())) if channel_fields else ())
    except ValueError as exc:
        raise SystemExit(f"stance-optimize joint: {exc}") from None


def run_joint_stage(args: argparse.Namespace, run: pathlib.Path, model: Any, backend: Any,
                    observer: Any = None) -> None:
    """The joint design of parsed options into ``run``; ``observer``: see joint_design.run_joint."""
    from stance_sim.schema.preset import load_preset
    from stance_sim.errors import PresetError
    from . import joint_design as JD
    from . import joint_report as JR
    from .emg_ranges import load_emg_ranges
    from .evaluators import EpisodeEvaluator
    ranges = load_emg_ranges(args.emg_ranges)
    try:
        preset = load_preset(args.seed_preset, pair_names=model.pair_names)
    except PresetError as exc:
        raise SystemExit(f"stance-optimize joint: {exc}") from None
    channels = seed_channels(args, preset)
    settings = settings_from_args(args, channels.config_fields())
    if not settings.validate:
        raise SystemExit("stance-optimize joint: give at least one --validate-durations value")
    if not preset.complete:
        raise SystemExit(f"stance-optimize joint: seed preset {args.seed_preset} has no u_ff (kind {preset.kind})")
    problem = JD.JointProblem.from_preset(preset, model, label=args.label, emg_ranges=ranges)
    res = JD.run_joint(problem, lambda cfg: EpisodeEvaluator(backend, cfg, args.muscle_set), settings, run,
                       args.resume, not args.quiet,
                       None if args.wall_budget is None else 60.0 * args.wall_budget, observer=observer)
    if not res.complete:
        print(f"stopped after {res.wall_s / 60:.1f} min; rerun the same command with --resume")
        return
    stage_walls = [float(sum(r.wall_s for r in s.history)) for s in res.stages]
    meta = {"label": args.label, "seed_preset": str(args.seed_preset), "seed": args.seed, "popsize": args.popsize,
            "stages": [[s.duration, s.generations, s.sigma0] for s in settings.stages],
            "uff_param": settings.uff_param, "sigma_uff": settings.sigma_uff, "w_effort": settings.w_effort,
            "hold_norm": settings.hold_norm, "w_emg": settings.w_emg, "validate": list(settings.validate),
            "channels": list(settings.channels), "channel_groups": list(settings.channel_groups),
            "channel_fields": dict(settings.channel_fields),
            "stage_wall_s": stage_walls, "stage_holders": [
                int(sum(int(np.sum(r.info["t_fail"] >= st.duration)) for r in s.history))
                for s, st in zip(res.stages, settings.stages)]}
    JR.save_candidates(run / f"joint_{args.label}_candidates.json", res.candidates, meta)
    table = JR.pareto_table([{**c, "label": args.label} for c in res.candidates], model.muscle_names, ranges)
    (run / f"joint_{args.label}_pareto.md").write_text(table)
    for k, (s, st) in enumerate(zip(res.stages, settings.stages)):
        print(f"stage {k + 1} ({st.duration:g} s): {s.generations} generations, {meta['stage_holders'][k]} "
              f"candidates held, best J {s.best_j:.6g}, wall {stage_walls[k] / 60:.1f} min")
    print(table)
    best = JR.most_plausible(res.candidates, model.muscle_names, ranges)
    if best is None:
        print(f"no candidate stood the {max(settings.validate):g} s validation: no preset written")
        return
    if args.no_preset:
        return
    name = args.preset_name or f"opt_joint_{args.label}_seed{args.seed}"
    path = write_joint_preset(pathlib.Path(args.preset_dir) / f"{name}.yaml", name, model, problem, best, res,
                              meta, ranges, args.seed, channels)
    print(f"most plausible stander: Σc² {best['u_ff_norm']:.3f} -> {path}")


def write_joint_preset(path: pathlib.Path, name: str, model: Any, problem: Any, cand: dict[str, Any], res: Any,
                       meta: dict[str, Any], ranges: dict, seed: int, channels: Any = None) -> pathlib.Path:
    """The candidate as a controller preset with its provenance (search settings, validations, EMG);
    ``channels`` (the search's Channels: delays and noise) gets the candidate's channel gains."""
    from stance_controller.neural import expand_pairs
    from .gain_design import GainProblem, write_preset
    from .joint_report import measured_summary
    u70 = expand_pairs(np.asarray(cand["u_ff"]), problem.pair_index)[0]
    gp = GainProblem(u70, problem.posture, problem.groups, np.asarray(cand["gains"]), problem.label)
    longest = max(cand["validation"], key=float)
    extra = {"design": "joint u_ff + gains (stance_optimizer.joint_design)", **meta,
             "J": cand["J"], "T_fail": cand["t_fail"], "candidate": {k: cand[k] for k in
                                                                   ("stage", "generation", "row", "stage_duration")},
             "stage_j_stability": cand["j_stability"],
             "validation": {k: {"t_fail": v["t_fail"], "fail_reason": v["fail_reason"],
                                "j_stability": v["j_stability"]} for k, v in cand["validation"].items()},
             "emg": {"window": f"mean activation over the second half of the {longest} s validation, right side",
                     "muscles": measured_summary(np.asarray(cand["validation"][longest]["mean_activation"]),
                                                 model.muscle_names, ranges)}}
    sections = None
    if cand.get("channel_gains") is not None and channels is not None:
        import dataclasses as dc
        g = np.asarray(cand["channel_gains"])
        ch = dc.replace(channels, vestibular=dc.replace(channels.vestibular, gains=tuple(g[:18])),
                        visual=dc.replace(channels.visual, gains=tuple(g[18:])))
        sections = {k: v for k, v in ch.sections().items() if getattr(ch, k).active}
    write_preset(path, name, model, gp, np.asarray(cand["gains"]), res.stages[-1], DEFAULT_DELAY, DEFAULT_DELAY, seed, extra,
                 channels=sections)
    return path


def report_joint(args: argparse.Namespace, run: pathlib.Path, model: Any) -> None:
    from . import joint_report as JR
    from .emg_ranges import load_emg_ranges
    files = sorted(run.glob("joint_*_candidates.json"))
    if not files:
        raise SystemExit(f"stance-optimize joint --report: no joint_*_candidates.json in {run}")
    table = JR.pareto_table(JR.load_candidates(files), model.muscle_names, load_emg_ranges(args.emg_ranges))
    (run / "joint_pareto.md").write_text(table)
    print(table)
