"""``stance-optimize posture|uff|gains|all|joint``: the variable-design pipeline from the command line.
``stance-optimize robustness PRESET``: a preset's survival map (see robustness_cli.py).
``stance-optimize robust``: the robust design over an ensemble of conditions (see robust_cli.py).

--workers N starts N local episode-worker processes and spreads episodes over every worker on
the ROS domain (0 = direct mode in this process). --backend dask --scheduler ADDRESS sends the
episodes to dask.distributed workers instead (optional extra; for batch-scheduled clusters where
DDS discovery does not reach). --resume continues from the run folder's
checkpoints. Defaults are the paper's values.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import pathlib
import sys
from typing import Any

import numpy as np

from stance_sim.schema.contract import MUSCLE_SETS
from stance_sim.schema.controller_params import DEFAULT_DELAY
from stance_sim.errors import UserInputError

from .backends import CHOICES as BACKEND_CHOICES
from .cma_loop import CmaSettings
from .progress import Observer


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="stance-optimize", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("stage", choices=("posture", "uff", "gains", "all", "joint"))
    ap.add_argument("--out", default=None, help="run folder (default runs/<date>-<stage>)")
    ap.add_argument("--resume", action="store_true", help="continue from the run folder's checkpoints")
    ap.add_argument("--seed", type=int, default=1, help="CMA-ES seed (positive)")
    backend_arguments(ap)
    ap.add_argument("--quiet", action="store_true")
    g = ap.add_argument_group("posture")
    g.add_argument("--w-static", type=float, default=1e4, help="Eq 6 weight of J_static, 1/m² (paper 1e4)")
    g.add_argument("--w-omega", type=float, default=0.1, help="Eq 6 weight of J_Ω, 1/(N·m)² (paper 0.1)")
    g = ap.add_argument_group("uff")
    g.add_argument("--grid", type=float, nargs=3, default=(0.0, 2.0, 0.1), metavar=("LO", "HI", "STEP"))
    g.add_argument("--p-values", type=float, nargs="+", default=None,
                   help="explicit P values (overrides --grid for P), e.g. a log-spaced widened grid")
    g.add_argument("--d-values", type=float, nargs="+", default=None,
                   help="explicit D values (overrides --grid for D)")
    g.add_argument("--uff-duration", type=float, default=60.0)
    g.add_argument("--window", type=float, nargs=2, default=(3.0, 5.0))
    g.add_argument("--chunk", type=int, default=21)
    g.add_argument("--norm", choices=("sum_squares", "euclidean"), default="sum_squares")
    g.add_argument("--targets", type=float, nargs="+", default=None)
    g = ap.add_argument_group("gains")
    g.add_argument("--param", choices=("log", "absolute"), default="log")
    g.add_argument("--sigma", type=float, default=None, help="default 0.05 (log) / 0.005 (absolute)")
    g.add_argument("--seed-scale", type=float, default=1.0,
                   help="factor on the seed gains pd_pattern(P, D) of the u_ff candidate (> 0)")
    g.add_argument("--popsize", type=int, default=20)
    g.add_argument("--max-iter", type=int, default=750)
    g.add_argument("--duration", type=float, default=5.0)
    g.add_argument("--validate", type=float, default=60.0, help="s of the final validation episode (0 = skip)")
    g.add_argument("--posture-file", default=None, help="objective posture JSON (default: run folder's)")
    g.add_argument("--preset-dir", default="models/presets")
    _joint_arguments(ap)
    return ap


def backend_arguments(ap: argparse.ArgumentParser) -> None:
    """Where episodes run (--workers, --backend, --scheduler, --graphs …) and the model; shared by
    the stages and ``stance-optimize robust``."""
    ap.add_argument("--workers", type=int, default=0, help="local worker processes (0 = direct mode)")
    ap.add_argument("--worker-timeout", type=float, default=600.0, help="s before a silent request is re-sent")
    ap.add_argument("--backend", choices=BACKEND_CHOICES, default="auto",
                    help="where episodes run: auto = ros with --workers > 0, else direct; dask = "
                         "dask.distributed workers at --scheduler (optional extra); graph = live node "
                         "graphs driven through parameter and Trigger services (--graphs N)")
    ap.add_argument("--scheduler", default=None,
                    help="dask scheduler address (tcp://HOST:8786); without it --backend dask starts a "
                         "local cluster of max(--workers, 1) worker processes")
    ap.add_argument("--graphs", type=int, default=2,
                    help="--backend graph: local graphs (plant + controller processes, one namespace each)")
    ap.add_argument("--graph-controller", default="neural",
                    help="--backend graph: 'neural', or the command of your own controller node that "
                         "keeps the contract (docs/own-controller.md)")
    ap.add_argument("--graph-controller-node", default="stance_controller",
                    help="--backend graph: the controller's node name (its parameter services)")
    ap.add_argument("--nthread", type=int, default=None, help="threads of the batched plant")
    ap.add_argument("--model", default=None, help="model card (default models/stance70.yaml)")
    ap.add_argument("--muscle-set", default="gait2392", choices=MUSCLE_SETS)


def _joint_arguments(ap: argparse.ArgumentParser) -> None:
    g = ap.add_argument_group("joint (u_ff and gains together; also uses --popsize --seed --preset-dir)")
    g.add_argument("--seed-preset", default="models/presets/opt_uff3p44_seed1.yaml",
                   help="full preset whose u_ff, gains and posture seed the search (x0)")
    g.add_argument("--label", default=None, help="names the run's files (default from --w-effort / --hold-norm)")
    g.add_argument("--stages", type=float, nargs="+", default=(5.0, 20.0), metavar="S",
                   help="curriculum episode durations, s")
    g.add_argument("--stage-generations", type=int, nargs="+", default=(30, 10), metavar="N",
                   help="generations per stage (one value: every stage)")
    g.add_argument("--stage-sigmas", type=float, nargs="+", default=(0.3, 0.15), metavar="SIGMA",
                   help="σ0 per stage in the search units (log gains, logit u_ff; one value: every stage)")
    g.add_argument("--sigma-uff", type=float, default=1.0, help="σ on the u_ff coordinates relative to the gains'")
    g.add_argument("--uff-param", choices=("logit", "bounded"), default="logit")
    g.add_argument("--w-effort", type=float, default=0.0, help="weight of Σc² (70 muscles) added to Eq 16")
    g.add_argument("--hold-norm", type=float, default=None,
                   help="hold Σc² at this value (u_ff scaled onto it) instead of weighting it")
    g.add_argument("--w-emg", type=float, default=0.0,
                   help="weight of Σ dev² of the EMG-range deviations (second-half mean activations)")
    g.add_argument("--validate-durations", type=float, nargs="*", default=(60.0, 120.0),
                   help="s of the validation episodes of the best candidates")
    g.add_argument("--validate-top", type=int, default=4, help="candidates validated")
    g.add_argument("--wall-budget", type=float, default=None,
                   help="minutes; stop after the generation that passes it (continue with --resume)")
    g.add_argument("--emg-ranges", default=None, help="EMG range YAML (default: the shipped stance_sim/schema/data/emg_ranges.yaml)")
    g.add_argument("--preset-name", default=None, help="default opt_joint_<label>_seed<seed>")
    g.add_argument("--no-preset", action="store_true", help="write no preset")
    g.add_argument("--channels", nargs="*", choices=("vestibular", "visual"), default=(),
                   help="also search these channels' gains (signed; stance_controller.channels)")
    g.add_argument("--channel-groups", nargs="*", default=(), metavar="GROUP",
                   help="muscle groups whose channel gains are searched (default: all nine)")
    g.add_argument("--vestibular-delay", type=float, default=None,
                   help="s; vestibular sensory delay (default: the seed preset's, else 0.05)")
    g.add_argument("--visual-delay", type=float, default=None,
                   help="s; visual sensory delay (default: the seed preset's, else 0.10)")
    g.add_argument("--report", action="store_true",
                   help="only merge the run folder's joint_*_candidates.json into joint_pareto.md")


def _backend(args: argparse.Namespace):
    """The backend of the parsed options (the registry in backends.py)."""
    from .backends import BackendOptions, open_backend
    return open_backend(args.backend, BackendOptions.from_args(args))


def stage_posture(args: argparse.Namespace, run: pathlib.Path, model: Any) -> np.ndarray:
    from .posture import PAPER_TABLE1_DEG, optimise_posture, opensim_to_paper_deg
    q, st, res = optimise_posture(model, CmaSettings(popsize=10, sigma0=math.radians(2.0), max_iter=300,
                                                     seed=args.seed), run / "posture.pkl", args.resume,
                                  not args.quiet, w_static=args.w_static, w_omega=args.w_omega)
    deg = opensim_to_paper_deg(q)
    doc = {"q_rad_opensim": q.tolist(), "q_deg_paper": deg.tolist(), "table1_deg_paper": list(PAPER_TABLE1_DEG),
           "com_x": st.com_x, "cop_x": st.cop_x, "bos_x": st.bos_x, "j_static": st.j_static,
           "j_omega": st.j_omega, "joint_torque": st.joint_torque.tolist(), "generations": res.generations,
           "w_static": args.w_static, "w_omega": args.w_omega, "j_pos": st.j_pos(args.w_static, args.w_omega)}
    (run / "posture.json").write_text(json.dumps(doc, indent=1))
    print(f"CoM_x {st.com_x:.4f} m, CoP_x {st.cop_x:.4f} m, BoS_x {st.bos_x:.4f} m, J_static {st.j_static:.3g} m², "
          f"J_Ω {st.j_omega:.4g} N²m²")
    print("q (deg, paper convention) vs Table 1:")
    for i in range(7):
        print(f"  q{i + 1}: {deg[i]:7.2f}   paper {PAPER_TABLE1_DEG[i]:6.1f}")
    return q


def _posture(args: argparse.Namespace, run: pathlib.Path) -> np.ndarray:
    path = pathlib.Path(args.posture_file) if args.posture_file else run / "posture.json"
    if not path.exists():
        raise SystemExit(f"stance-optimize: no objective posture at {path}; run the 'posture' stage first")
    text = path.read_text()
    if path != run / "posture.json" and not (run / "posture.json").exists():
        (run / "posture.json").write_text(text)  # the run folder records the posture it used
    return np.asarray(json.loads(text)["q_rad_opensim"], float)


def stage_uff(args: argparse.Namespace, run: pathlib.Path, model: Any, backend: Any) -> None:
    from . import uff_search as U
    from .evaluators import EpisodeEvaluator
    q = _posture(args, run)
    vals = U.grid_values(*args.grid)
    p_vals = np.asarray(args.p_values, float) if args.p_values else vals
    d_vals = np.asarray(args.d_values, float) if args.d_values else vals
    if np.any(p_vals < 0) or np.any(d_vals < 0):
        raise SystemExit("stance-optimize: --p-values/--d-values must be >= 0")
    ev = EpisodeEvaluator(backend, U.uff_config(args.uff_duration, tuple(args.window)), args.muscle_set)
    cands = U.run_uff_search(U.pd_grid(p_vals, d_vals), q, model.groups, ev, args.uff_duration, run, args.chunk,
                             args.resume, not args.quiet)
    print(f"{sum(c.stood for c in cands)} of {len(cands)} (P, D) points stood {args.uff_duration} s")


def stage_gains(args: argparse.Namespace, run: pathlib.Path, model: Any, backend: Any,
                observer: Observer | None = None) -> None:
    from stance_controller.episode import EpisodeConfig
    from stance_controller.gains import gains_to_array, pd_pattern
    from . import gain_design as G
    from . import uff_search as U
    from .evaluators import EpisodeEvaluator
    cands = U.load_candidates(run)
    sel = U.select_candidates(cands, args.targets or U.PAPER_TARGETS, args.norm)
    if not sel:
        print("no standing u_ff candidate: nothing to design (see uff_candidates.json)")
        return
    sigma = args.sigma if args.sigma is not None else (0.05 if args.param == "log" else 0.005)
    if not args.seed_scale > 0:
        raise SystemExit(f"stance-optimize: --seed-scale must be > 0, got {args.seed_scale}")
    ev = EpisodeEvaluator(backend, EpisodeConfig(duration=args.duration), args.muscle_set)
    for target, c in sel:
        label = f"{target:.2f}".replace(".", "p")
        prob = G.GainProblem(c.u_ff, c.posture, model.groups, args.seed_scale * gains_to_array(pd_pattern(c.P, c.D))[0], label)
        res, gains = G.design_gains(prob, ev, CmaSettings(args.popsize, sigma, args.max_iter, args.seed),
                                    args.param, run, args.resume, not args.quiet, observer=observer)
        extra: dict[str, Any] = {"u_ff_target": target, "P": c.P, "D": c.D, "parametrisation": args.param,
                                 "sigma0": sigma, "seed_scale": args.seed_scale, "episode_duration": args.duration,
                                 "u_ff_norm_reading": args.norm}
        if args.validate > 0:
            val = EpisodeEvaluator(backend, EpisodeConfig(duration=args.validate), args.muscle_set)(
                G.make_spec(prob, gains[None, :]))
            extra.update(validation_duration=args.validate, validation_t_fail=float(val.t_fail[0]),
                         validation_fail_reason=val.fail_reason[0])
        name = f"opt_uff{label}_seed{args.seed}"
        G.write_preset(pathlib.Path(args.preset_dir) / f"{name}.yaml", name, model, prob, gains, res,
                       DEFAULT_DELAY, DEFAULT_DELAY, args.seed, extra)
        print(f"u_ff {target}: J {res.best_j:.6g}, T_fail {G.best_t_fail(res):.3f} s, "
              f"{res.generations} generations -> {name}.yaml")


def stage_defaults(stage: str) -> argparse.Namespace:
    """The options of ``stance-optimize STAGE`` with every default (what the node starts from)."""
    return _parser().parse_args([stage])


def option_actions() -> list[argparse.Action]:
    """The parser's options (not the stage, not --help): one node parameter each (optimizer_node)."""
    return [a for a in _parser()._actions if a.option_strings and a.dest != "help"]


def run_folder(args: argparse.Namespace) -> pathlib.Path:
    """The run folder of the options (created): ``--out``, else runs/<date>-<stage>."""
    run = pathlib.Path(args.out or f"runs/{_dt.date.today().isoformat()}-{args.stage}")
    run.mkdir(parents=True, exist_ok=True)
    return run


def run_stage(args: argparse.Namespace, observer: Observer | None = None) -> int:
    """Run the stage of parsed options: the whole of ``stance-optimize``, and of the node's runs.

    ``observer`` gets each generation's progress of the gains and joint stages (after its
    checkpoint); a :class:`~.progress.StopRequested` it raises stops the run there (resume with
    ``resume``). UserInputError on a bad option.
    """
    run = run_folder(args)
    from stance_sim.physics.model import load_model
    model = load_model(args.model, muscle_set=args.muscle_set)
    if args.stage == "joint":
        from .joint_cli import joint_label, report_joint, run_joint_stage
        if args.report:
            report_joint(args, run, model)
            return 0
        args.label = joint_label(args)
        with _backend(args) as backend:
            run_joint_stage(args, run, model, backend, observer=observer)
        return 0
    if args.stage in ("posture", "all"):
        stage_posture(args, run, model)
    if args.stage in ("uff", "gains", "all"):
        with _backend(args) as backend:
            if args.stage in ("uff", "all"):
                stage_uff(args, run, model, backend)
            if args.stage in ("gains", "all"):
                stage_gains(args, run, model, backend, observer=observer)
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    if argv[:1] == ["robustness"]:  # survival maps: their own options (robustness_cli.py)
        from .robustness_cli import main as robustness_main
        return robustness_main(argv[1:])
    if argv[:1] == ["robust"]:  # the robust design: its own options (robust_cli.py)
        from .robust_cli import main as robust_main
        return robust_main(argv[1:])
    args = _parser().parse_args(argv)
    try:
        return run_stage(args)
    except UserInputError as exc:
        raise SystemExit(f"stance-optimize: {exc}") from None


if __name__ == "__main__":
    sys.exit(main())
