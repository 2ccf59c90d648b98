"""Feedback-gain design (paper Eq 16–18): CMA-ES over the 18 group gains for one u_ff.

J = w_fail·J_fail + w_stability·J_stability with J_fail = (T_simu − T_fail)/T_fail (Eq 17) and
J_stability = Σ_n ∫|q_n(t) − q_n(0)| dt in rad·s (Eq 18), both computed by the episode runner;
each term is set to 0 when its square is below 1e-6 (the paper's clamp). Episodes start at the
candidate's stable posture (which is also the objective posture, L0) with activations = u_ff.

Parametrisations of the search vector x (18,):
* ``log`` (default): g = g_seed·exp(x), x0 = 0. σ is a relative step (σ = 0.05 ≈ 5 %), which
  works the same for gains of 0.05 and of 50 (see the design note on feasibility).
* ``absolute`` (the paper): g = x, x0 = g_seed, σ in gain units (paper: 0.005); bounded at 0.
"""
from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import pathlib
import sys
from typing import Any, Callable, Sequence

import numpy as np

from stance_controller.episode import CLAMP, W_FAIL, W_STABILITY, episode_cost

from .cma_loop import CmaResult, CmaSettings, Evaluation, run_cma
from .progress import Observer, Progress
#: smallest seed gain in the log parametrisation (a zero seed could never move)
LOG_FLOOR = 1e-3


def gain_cost(j_fail: np.ndarray, j_stability: np.ndarray, w_fail: float = W_FAIL,
              w_stability: float = W_STABILITY, clamp: float = CLAMP) -> np.ndarray:
    """Eq 16 with the paper's clamp (the episode core's ``episode_cost``)."""
    return episode_cost(j_fail, j_stability, w_fail, w_stability, clamp)


@dataclasses.dataclass(frozen=True)
class Parametrisation:
    """Map between the CMA-ES search vector x (18,) and the 18 gains (GAIN_NAMES order)."""

    mode: str
    seed_gains: np.ndarray

    def __post_init__(self) -> None:
        if self.mode not in ("log", "absolute"):
            raise ValueError(f"parametrisation must be 'log' or 'absolute', got {self.mode!r}")
        g = np.asarray(self.seed_gains, dtype=float).ravel()
        if g.shape != (18,) or not np.all(np.isfinite(g)) or np.any(g < 0):
            raise ValueError(f"seed_gains must be 18 finite non-negative gains, got shape {g.shape}")
        object.__setattr__(self, "seed_gains", g)

    @property
    def base(self) -> np.ndarray:
        return np.maximum(self.seed_gains, LOG_FLOOR)

    def x0(self) -> np.ndarray:
        return np.zeros(18) if self.mode == "log" else self.seed_gains.copy()

    def bounds(self) -> tuple[Any, Any] | None:
        return None if self.mode == "log" else (0.0, None)

    def to_gains(self, X: np.ndarray) -> np.ndarray:
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if self.mode == "log":
            return self.base[None, :] * np.exp(X)
        return np.maximum(X, 0.0)


@dataclasses.dataclass
class GainProblem:
    """One gain-design problem: a u_ff candidate and the posture it holds (rad, JOINT_NAMES order)."""

    u_ff: np.ndarray             # (70,)
    posture: np.ndarray          # (7,) initial = objective posture
    groups: Sequence[str]        # (70,) muscle group names (StanceModel.groups)
    seed_gains: np.ndarray       # (18,)
    label: str = "uff"


def expand(gains: np.ndarray, groups: Sequence[str]) -> tuple[np.ndarray, np.ndarray]:
    """(λ,18) gains → per-muscle kp, kd (λ,70) via stance_controller.gains.expand_gains."""
    from stance_controller.gains import expand_gains
    return expand_gains(np.atleast_2d(gains), groups)


def make_spec(problem: GainProblem, gains: np.ndarray) -> Any:
    """EpisodeSpec for λ gain sets of one problem."""
    from stance_controller.episode import EpisodeSpec
    g = np.atleast_2d(gains)
    lam = g.shape[0]
    kp, kd = expand(g, problem.groups)
    u = np.broadcast_to(np.asarray(problem.u_ff, dtype=float), (lam, kp.shape[1])).copy()
    q = np.broadcast_to(np.asarray(problem.posture, dtype=float), (lam, 7)).copy()
    return EpisodeSpec(initial_posture=q, objective_posture=q.copy(), initial_activation=u.copy(),
                       u_ff=u, kp=kp, kd=kd)


def gain_objective(problem: GainProblem, episodes: Callable[[Any], Any], param: Parametrisation,
                   spec_builder: Callable[[GainProblem, np.ndarray], Any] = make_spec) -> Callable[[np.ndarray], Evaluation]:
    """The CMA-ES evaluator: X (λ,18) → J (Eq 16) with T_fail, J_fail, J_stability as info."""

    def evaluate(X: np.ndarray) -> Evaluation:
        gains = param.to_gains(X)
        r = episodes(spec_builder(problem, gains))
        j = gain_cost(r.j_fail, r.j_stability)
        return Evaluation(j, {"t_fail": np.asarray(r.t_fail), "j_fail": np.asarray(r.j_fail),
                              "j_stability": np.asarray(r.j_stability), "gains": gains,
                              "final_posture": np.asarray(r.final_posture)})
    return evaluate


def design_gains(problem: GainProblem, episodes: Callable[[Any], Any], settings: CmaSettings,
                 parametrisation: str = "log", run_dir: str | pathlib.Path | None = None,
                 resume: bool = False, progress: bool = True,
                 spec_builder: Callable[[GainProblem, np.ndarray], Any] = make_spec,
                 observer: Observer | None = None) -> tuple[CmaResult, np.ndarray]:
    """Run CMA-ES for one problem; checkpoint ``run_dir/gains_<label>.pkl`` every generation.

    Returns the CMA result and the best gains (18,). ``observer`` gets every generation's progress
    (after its checkpoint); a :class:`~.progress.StopRequested` it raises ends the run there.
    """
    param = Parametrisation(parametrisation, problem.seed_gains)
    if param.bounds() is not None and settings.bounds is None:
        settings = dataclasses.replace(settings, bounds=param.bounds())
    ck = pathlib.Path(run_dir) / f"gains_{problem.label}.pkl" if run_dir is not None else None
    prog = Progress(f"gains[{problem.label}] generation", settings.max_iter, enabled=progress, observer=observer)
    res = run_cma(gain_objective(problem, episodes, param, spec_builder), param.x0(), settings,
                  checkpoint_path=ck, resume=resume, progress=prog,
                  metadata={"label": problem.label, "parametrisation": parametrisation})
    return res, param.to_gains(res.best_x)[0]


def best_t_fail(res: CmaResult) -> float:
    """T_fail (s) of the best candidate found (the one with the lowest J)."""
    best = (math.inf, 0.0)
    for rec in res.history:
        i = int(np.argmin(rec.j))
        if rec.j[i] < best[0]:
            best = (float(rec.j[i]), float(rec.info["t_fail"][i]) if "t_fail" in rec.info else math.nan)
    return best[1]


def uff_pairs(u_ff: np.ndarray, pair_index: Sequence[int], n_pairs: int) -> tuple[np.ndarray, float]:
    """Per-pair u_ff (mean of left and right) and the largest left/right difference."""
    u = np.asarray(u_ff, dtype=float)
    idx = np.asarray(pair_index, dtype=int)
    out = np.zeros(n_pairs)
    diff = 0.0
    for p in range(n_pairs):
        vals = u[idx == p]
        if vals.size == 0:
            raise ValueError(f"pair {p} has no muscle in pair_index")
        out[p] = vals.mean()
        diff = max(diff, float(vals.max() - vals.min()))
    return out, diff


def write_preset(path: str | pathlib.Path, name: str, model: Any, problem: GainProblem, gains: np.ndarray,
                 res: CmaResult, tau_fb: float, tau_trans: float, seed: int, extra: dict[str, Any] | None = None,
                 channels: dict[str, dict] | None = None) -> Any:
    """Save the design as a controller preset (Table 2 analogue) with provenance; ``channels``: its
    vestibular/visual sections (``stance_controller.channels.Channels.sections``), if any."""
    from stance_controller.gains import GAIN_NAMES
    from stance_sim.schema.preset import JOINT_NAMES, Preset, save_preset
    pair_names = list(model.pair_names)
    u35, asym = uff_pairs(problem.u_ff, model.pair_index, len(pair_names))
    posture = {n: float(v) for n, v in zip(JOINT_NAMES, problem.posture)}
    prov = {"command": " ".join(["stance-optimize", *sys.argv[1:]]), "seed": int(seed), "J": float(res.best_j),
            "T_fail": best_t_fail(res), "generations": int(res.generations),
            "evaluations": int(res.evaluations), "stop": {k: str(v) for k, v in res.stop.items()},
            "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "u_ff_norm_sum_squares": float(np.sum(np.asarray(problem.u_ff) ** 2)),
            "u_ff_left_right_max_difference": asym}
    prov.update(extra or {})
    preset = Preset(name=name, tau_fb=float(tau_fb), tau_trans=float(tau_trans), initial_posture=posture,
                    objective_posture=dict(posture), gains={n: float(g) for n, g in zip(GAIN_NAMES, gains)},
                    u_ff={n: float(v) for n, v in zip(pair_names, u35)},
                    muscle_set=getattr(model, "muscle_set", "gait2392"), provenance=prov,
                    channels=dict(channels or {}))
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    save_preset(preset, path)
    return preset
