"""Joint design (beyond the paper): CMA-ES over the 35 u_ff pair values and the 18 gains together.

The paper fixes u_ff from a zero-delay (P, D) grid (Eq 12–15) and then designs the 18 gains for
it under the 120 ms loop (Eq 16–18). Here both move at once, under the same 40 + 40 ms delays.

Search vector x (53,) = [z (35 pairs, model ``pair_names`` order), y (18, ``GAIN_NAMES`` order)]:

* u_ff, ``logit`` (default): c_p = sigmoid(logit(c_seed,p) + z_p), always in (0, 1); near 0 a
  step in z is a relative step in c (like the gains' log), near 1 it saturates.
  ``bounded``: c_p = c_seed,p + z_p with CMA-ES bounds [0, 1].
* gains: g = max(g_seed, 1e-3)·exp(y) (the gain stage's ``log`` parametrisation).
* vestibular/visual channel gains (``channels``, :mod:`stance_controller.channels`; signed):
  g = g_seed + CHANNEL_SCALE·w for the searched (channel, signal, group) entries (``channel_groups``,
  default all nine groups), so x = [z, y, w]; the channels' delays and noise are
  ``channel_fields`` (EpisodeConfig fields, e.g. from the seed preset).
* x0 = 0 is the seed controller (any stander, e.g. a preset); ``sigma_uff`` scales σ on z.

Cost (minimised), Σc² = ‖u_ff‖ = Σ c_m² over the 70 muscles (``stance_controller.episode.uff_norm``):

    J = 5e5·J_fail + 50·J_stability  (Eq 16–18 with the paper's clamp)  + w_effort·Σc²
        [+ w_emg·Σ_m dev_m²]

where dev_m is the EMG deviation (Jiang Table 3 sign; 0 inside the range or where a bound is
unknown) of the mean activation of measured muscle m over the second half of the episode
(``JointProblem.emg_*``, e.g. from :mod:`stance_optimizer.emg_ranges`).

Held norm (``hold_norm = S``): every candidate's u_ff is scaled onto Σc² = S (pairs that would
pass 1 are held at 1 and the rest rescaled), so the search explores the pattern of u_ff at a fixed
co-contraction level; the effort term is then replaced by w_anchor·ln(Σc²_raw / S)², which only
keeps the flat radial direction of z from drifting.

Curriculum: ``stages`` = (duration s, generations, σ0) each; stage k is its own checkpointed
:func:`stance_optimizer.cma_loop.run_cma` (``joint_<label>_stage<k>.pkl``) starting from the best
x of stage k−1 (lowest J among the candidates that held the whole episode, else the lowest J).
The best candidates of the last stage (its Pareto front of Σc² vs J_stability, then the lowest J)
are validated over longer episodes (default 60 and 120 s; ``joint_<label>_validation.pkl``).
A killed run resumed with ``resume=True`` repeats at most the generation in progress and ends
bit-identical to an uninterrupted one; ``wall_budget_s`` stops cleanly after a generation so a
long search can be cut into pieces that each fit a time slot.

Example::

    prob = JointProblem.from_preset(load_preset("models/presets/opt_uff3p44_seed1.yaml"), model)
    settings = JointSettings(stages=(Stage(5.0, 30, 0.3), Stage(20.0, 10, 0.15)), w_effort=10.0)
    res = run_joint(prob, lambda cfg: EpisodeEvaluator(DirectBackend(), cfg), settings, "runs/joint")
    res.candidates[0]["u_ff_norm"], res.candidates[0]["validation"]["120"]["t_fail"]
"""
from __future__ import annotations

import dataclasses
import math
import pathlib
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from stance_controller.episode import CLAMP, W_FAIL, W_STABILITY, episode_cost

from . import checkpoint as ckpt
from .cma_loop import (CmaResult, CmaSettings, Evaluation, GenerationRecord, WallBudget, WallBudgetReached,
                       by_cost, candidate_rows, check_stage, distinct_x, run_cma)
from .gain_design import LOG_FLOOR
from .progress import Observer, Progress, StopRequested

N_PAIRS, N_GAINS = 35, 18
N_X = N_PAIRS + N_GAINS
#: the two channels' 36 group gains: vestibular then visual, GAIN_NAMES order each
N_CHANNEL_GAINS = 2 * N_GAINS
#: search-unit scale of a channel gain: vestibular kp 1/rad, kd s/rad; visual kp 1/m, kd s/m. Sized
#: on the proprioceptive drive of a standing design (opt_joint_l1p2: kp_ankle_ext 57 on the soleus,
#: r/L0 ≈ 0.17 /rad, is ≈ 10 excitation per rad of ankle rotation; the head moves ≈ 1.6 m per rad)
CHANNEL_SCALE = {("vestibular", "kp"): 10.0, ("vestibular", "kd"): 1.0, ("visual", "kp"): 5.0, ("visual", "kd"): 1.0}
#: smallest / largest seed u_ff in the logit parametrisation (logit(0) would be −inf)
LOGIT_EPS = 1e-3
VALIDATION_VERSION = 1


@dataclasses.dataclass(frozen=True)
class Stage:
    """One curriculum stage: episode ``duration`` (s), CMA-ES ``generations``, ``sigma0`` (search units)."""

    duration: float
    generations: int
    sigma0: float

    def __post_init__(self) -> None:
        check_stage(self.duration, self.generations, self.sigma0)


@dataclasses.dataclass(frozen=True)
class JointSettings:
    """Everything that defines a joint-design run besides the problem (SI units)."""

    stages: tuple[Stage, ...] = (Stage(5.0, 30, 0.3), Stage(20.0, 10, 0.15))
    popsize: int = 20
    seed: int = 1
    uff_param: str = "logit"
    sigma_uff: float = 1.0        # σ on the u_ff coordinates relative to the gains'
    w_effort: float = 0.0         # weight of Σc² in J (ignored when hold_norm is set)
    hold_norm: float | None = None
    w_anchor: float = 1.0
    w_emg: float = 0.0            # weight of Σ dev² of the EMG-range deviations (JointProblem.emg_*)
    validate: tuple[float, ...] = (60.0, 120.0)
    validate_top: int = 4
    #: channels whose gains are searched ('vestibular', 'visual'), over these muscle groups (() = all)
    channels: tuple[str, ...] = ()
    channel_groups: tuple[str, ...] = ()
    #: EpisodeConfig fields of the channels (delays s, noise SDs), as (name, value) pairs
    channel_fields: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        from stance_sim.schema.contract import CHANNEL_NAMES, GAIN_GROUPS
        bad = [c for c in self.channels if c not in CHANNEL_NAMES]
        if bad:
            raise ValueError(f"channels: unknown {bad} (known: {list(CHANNEL_NAMES)})")
        bad = [g for g in self.channel_groups if g not in GAIN_GROUPS]
        if bad:
            raise ValueError(f"channel_groups: unknown {bad} (known: {list(GAIN_GROUPS)})")
        if not self.stages:
            raise ValueError("at least one curriculum stage is needed")
        if self.uff_param not in ("logit", "bounded"):
            raise ValueError(f"uff_param must be 'logit' or 'bounded', got {self.uff_param!r}")
        if not self.sigma_uff > 0:
            raise ValueError(f"sigma_uff must be > 0, got {self.sigma_uff}")
        if not (self.w_effort >= 0 and math.isfinite(self.w_effort)):
            raise ValueError(f"w_effort must be a finite number >= 0, got {self.w_effort}")
        if not (self.w_emg >= 0 and math.isfinite(self.w_emg)):
            raise ValueError(f"w_emg must be a finite number >= 0, got {self.w_emg}")
        if self.hold_norm is not None and not self.hold_norm > 0:
            raise ValueError(f"hold_norm must be > 0 (Σc² over the muscles), got {self.hold_norm}")
        if any(not (d > 0 and math.isfinite(d)) for d in self.validate):
            raise ValueError(f"validation durations must be positive seconds, got {self.validate}")
        if int(self.validate_top) < 1:
            raise ValueError(f"validate_top must be >= 1, got {self.validate_top}")


@dataclasses.dataclass
class JointProblem:
    """The fixed part of the design: posture (rad, JOINT_NAMES), muscle groups/pairs, seed controller."""

    posture: np.ndarray          # (7,) initial = objective posture
    groups: Sequence[str]        # (70,) muscle group names (StanceModel.groups)
    pair_index: np.ndarray       # (70,) pair of each muscle (StanceModel.pair_index)
    seed_uff: np.ndarray         # (35,) u_ff per pair, in [0, 1]
    seed_gains: np.ndarray       # (18,) >= 0
    label: str = "joint"
    #: measured muscles for the EMG term: model muscle index (K,), low and high bounds (K,), nan = unknown
    emg_index: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0, dtype=int))
    emg_low: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    emg_high: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(0))
    #: (36,) vestibular then visual group gains of the seed controller (zeros: proprioception only)
    seed_channel_gains: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros(N_CHANNEL_GAINS))

    def __post_init__(self) -> None:
        self.seed_channel_gains = np.asarray(self.seed_channel_gains, dtype=float).ravel()
        if self.seed_channel_gains.shape != (N_CHANNEL_GAINS,) or not np.all(np.isfinite(self.seed_channel_gains)):
            raise ValueError(f"seed_channel_gains must be {N_CHANNEL_GAINS} finite values")
        self.posture = np.asarray(self.posture, dtype=float).ravel()
        self.pair_index = np.asarray(self.pair_index, dtype=int).ravel()
        self.seed_uff = np.asarray(self.seed_uff, dtype=float).ravel()
        self.seed_gains = np.asarray(self.seed_gains, dtype=float).ravel()
        if self.posture.shape != (7,):
            raise ValueError(f"posture must have 7 angles (rad), got shape {self.posture.shape}")
        if self.seed_uff.shape != (N_PAIRS,) or np.any(~np.isfinite(self.seed_uff)) \
                or np.any((self.seed_uff < 0) | (self.seed_uff > 1)):
            raise ValueError(f"seed_uff must be {N_PAIRS} values in [0, 1], got shape {self.seed_uff.shape}")
        if self.seed_gains.shape != (N_GAINS,) or np.any(~np.isfinite(self.seed_gains)) or np.any(self.seed_gains < 0):
            raise ValueError(f"seed_gains must be {N_GAINS} finite values >= 0, got shape {self.seed_gains.shape}")
        if len(self.groups) != self.pair_index.size:
            raise ValueError(f"{len(self.groups)} muscle groups for {self.pair_index.size} muscles")
        if self.pair_index.min() < 0 or self.pair_index.max() >= N_PAIRS:
            raise ValueError(f"pair_index must lie in [0, {N_PAIRS})")

    @classmethod
    def from_preset(cls, preset: Any, model: Any, label: str = "joint",
                    emg_ranges: dict[str, tuple[float | None, float | None]] | None = None) -> "JointProblem":
        """Seed from a full controller preset (its u_ff, gains and objective posture); ``emg_ranges``
        (measured muscle → (low, high), :func:`emg_ranges.load_emg_ranges`) sets the EMG term's muscles
        (right side)."""
        idx, lo, hi = [], [], []
        if emg_ranges:
            from .emg_ranges import MODEL_MUSCLE
            names = list(model.muscle_names)
            for m, (a, b) in emg_ranges.items():
                if a is None and b is None:
                    continue
                idx.append(names.index(f"{MODEL_MUSCLE[m]}_r"))
                lo.append(np.nan if a is None else a)
                hi.append(np.nan if b is None else b)
        from stance_controller.channels import Channels
        return cls(posture=preset.posture_array("objective"), groups=model.groups, pair_index=model.pair_index,
                   seed_uff=preset.u_ff_array(model.pair_names), seed_gains=preset.gains_array(), label=label,
                   emg_index=np.array(idx, dtype=int), emg_low=np.array(lo, float), emg_high=np.array(hi, float),
                   seed_channel_gains=Channels.from_preset(preset).group_gains())

    def emg_sq_deviation(self, mean_activation: np.ndarray) -> np.ndarray:
        """Σ dev² (B,) over the EMG muscles of mean activations (B, 70); nan activations count as 0."""
        a = np.atleast_2d(np.asarray(mean_activation, dtype=float))[:, self.emg_index]
        with np.errstate(invalid="ignore"):
            dev = np.where(a < self.emg_low, a - self.emg_low, np.where(a > self.emg_high, a - self.emg_high, 0.0))
        return np.nansum(dev * dev, axis=1)

    @property
    def muscles_per_pair(self) -> np.ndarray:
        return np.bincount(self.pair_index, minlength=N_PAIRS).astype(float)


def sigmoid(z: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * np.asarray(z, dtype=float)))


def logit(c: np.ndarray) -> np.ndarray:
    c = np.clip(np.asarray(c, dtype=float), LOGIT_EPS, 1.0 - LOGIT_EPS)
    return np.log(c) - np.log1p(-c)


def logit_uff(seed_uff: np.ndarray, z: np.ndarray) -> np.ndarray:
    """(λ, 35) u_ff of the ``logit`` parametrisation: sigmoid(logit(seed) + z), always in (0, 1)."""
    return sigmoid(logit(seed_uff)[None, :] + np.atleast_2d(z))


def hold_sum_squares(u: np.ndarray, weights: np.ndarray, target: float) -> np.ndarray:
    """Scale each row of ``u`` (λ, 35) so that Σ weights·u² = ``target``, values capped at 1.

    Pairs that reach 1 are held there and the others rescaled until the sum is met (water
    filling). ``weights`` (35,) = muscles per pair, so the sum is Σc² over the muscles.
    """
    u = np.atleast_2d(np.asarray(u, dtype=float))
    w = np.asarray(weights, dtype=float)
    if target >= w.sum():
        raise ValueError(f"Σc² = {target} is not reachable with excitations <= 1 (at most {w.sum()})")
    out = np.empty_like(u)
    for i, row in enumerate(u):
        if not np.any(row > 0):
            raise ValueError("cannot scale an all-zero u_ff onto a held Σc²")
        capped = np.zeros(row.shape, dtype=bool)
        while True:
            free = ~capped
            s = math.sqrt((target - w[capped].sum()) / float(np.sum(w[free] * row[free] ** 2)))
            new = free & (s * row > 1.0)
            if not new.any():
                break
            capped |= new
        out[i] = np.where(capped, 1.0, s * row)
    return out


@dataclasses.dataclass(frozen=True)
class JointParametrisation:
    """Map between the CMA-ES vector x (53,) and the controller (u_ff (35,), gains (18,))."""

    problem: JointProblem
    uff_param: str = "logit"
    hold_norm: float | None = None
    channels: tuple[str, ...] = ()
    channel_groups: tuple[str, ...] = ()

    @property
    def channel_index(self) -> np.ndarray:
        """Entries of the (36,) channel gains that are searched, in x order."""
        from stance_sim.schema.contract import CHANNEL_NAMES, GAIN_GROUPS, GAIN_NAMES
        groups = self.channel_groups or GAIN_GROUPS
        return np.array([CHANNEL_NAMES.index(c) * N_GAINS + j for c in CHANNEL_NAMES if c in self.channels
                         for j, n in enumerate(GAIN_NAMES) if n.split("_", 1)[1] in groups], dtype=int)

    @property
    def channel_scale(self) -> np.ndarray:
        from stance_sim.schema.contract import CHANNEL_NAMES, GAIN_NAMES
        return np.array([CHANNEL_SCALE[(CHANNEL_NAMES[i // N_GAINS], GAIN_NAMES[i % N_GAINS][:2])]
                         for i in self.channel_index])

    @property
    def n_x(self) -> int:
        return N_X + self.channel_index.size

    def x0(self) -> np.ndarray:
        return np.zeros(self.n_x)

    def bounds(self) -> list[list[float]] | None:
        if self.uff_param != "bounded":
            return None
        c = self.problem.seed_uff
        n = self.channel_index.size
        return [list(-c) + [-np.inf] * (N_GAINS + n), list(1.0 - c) + [np.inf] * (N_GAINS + n)]

    def channel_gains(self, X: np.ndarray) -> np.ndarray | None:
        """(λ, 36) channel group gains of the candidates, or None when the controller has none."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        seed = self.problem.seed_channel_gains
        idx = self.channel_index
        if idx.size == 0 and not np.any(seed != 0):
            return None
        out = np.repeat(seed[None, :], X.shape[0], axis=0)
        out[:, idx] += self.channel_scale[None, :] * X[:, N_X:]
        return out

    def raw_uff(self, X: np.ndarray) -> np.ndarray:
        """(λ, 35) u_ff before the held-norm projection."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        z = X[:, :N_PAIRS]
        if self.uff_param == "logit":
            return logit_uff(self.problem.seed_uff, z)
        return np.clip(self.problem.seed_uff[None, :] + z, 0.0, 1.0)

    def to_controller(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(u_ff (λ,35), gains (λ,18), raw Σc² (λ,)) of the candidates X (λ, 53)."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        if X.shape[1] != self.n_x:
            raise ValueError(f"joint search vectors have {self.n_x} entries, got {X.shape[1]}")
        u = self.raw_uff(X)
        w = self.problem.muscles_per_pair
        raw = (u * u * w[None, :]).sum(axis=1)
        if self.hold_norm is not None:
            u = hold_sum_squares(u, w, self.hold_norm)
        gains = np.maximum(self.problem.seed_gains, LOG_FLOOR)[None, :] * np.exp(X[:, N_PAIRS:N_X])
        return u, gains, raw


def make_joint_spec(problem: JointProblem, u_ff: np.ndarray, gains: np.ndarray,
                    channel_gains: np.ndarray | None = None) -> Any:
    """EpisodeSpec for λ candidates: activations start at u_ff, posture = objective posture;
    ``channel_gains`` (λ, 36) the vestibular/visual group gains (None: none)."""
    from stance_controller.episode import EpisodeSpec
    from stance_controller.gains import expand_gains
    from stance_controller.neural import expand_pairs
    u70 = expand_pairs(np.atleast_2d(u_ff), problem.pair_index)
    kp, kd = expand_gains(np.atleast_2d(gains), problem.groups)
    q = np.broadcast_to(problem.posture, (u70.shape[0], 7)).copy()
    return EpisodeSpec(initial_posture=q, objective_posture=q.copy(), initial_activation=u70.copy(),
                       u_ff=u70, kp=kp, kd=kd,
                       channel_gains=None if channel_gains is None else np.atleast_2d(channel_gains))


def episode_config(duration: float, channel_fields: Sequence[tuple[str, float]] = ()) -> Any:
    """EpisodeConfig of the joint stages and validations: 40 + 40 ms, the plant's failure events,
    mean activation over the second half (the EMG columns); ``channel_fields`` the channels'
    delays and noise (EpisodeConfig field, value)."""
    from stance_controller.episode import EpisodeConfig
    return EpisodeConfig(duration=float(duration), activation_window=(0.5 * duration, float(duration)),
                         **dict(channel_fields))


def joint_cost(j_fail: np.ndarray, j_stability: np.ndarray, u_norm: np.ndarray, raw_norm: np.ndarray,
               settings: JointSettings, emg_sq: np.ndarray | float = 0.0) -> np.ndarray:
    """J = Eq 16 (paper weights and clamp) + the effort term (or the held norm's anchor) + w_emg·Σdev²."""
    j = episode_cost(j_fail, j_stability, W_FAIL, W_STABILITY, CLAMP)
    if settings.w_emg:
        j = j + settings.w_emg * np.asarray(emg_sq)
    if settings.hold_norm is not None:
        return j + settings.w_anchor * np.log(np.asarray(raw_norm) / settings.hold_norm) ** 2
    return j + settings.w_effort * np.asarray(u_norm)


def joint_objective(problem: JointProblem, episodes: Callable[[Any], Any], param: JointParametrisation,
                    settings: JointSettings) -> Callable[[np.ndarray], Evaluation]:
    """The CMA-ES evaluator: X (λ, 53) → J with the episode terms, Σc² and the controller as info."""
    from stance_controller.episode import uff_norm
    from stance_controller.neural import expand_pairs

    def evaluate(X: np.ndarray) -> Evaluation:
        u, gains, raw = param.to_controller(X)
        cg = param.channel_gains(X)
        r = episodes(make_joint_spec(problem, u, gains, cg))
        norm = uff_norm(expand_pairs(u, problem.pair_index))
        emg_sq = problem.emg_sq_deviation(r.mean_activation) if settings.w_emg else 0.0
        j = joint_cost(r.j_fail, r.j_stability, norm, raw, settings, emg_sq)
        return Evaluation(j, {"t_fail": np.asarray(r.t_fail), "j_fail": np.asarray(r.j_fail),
                              "j_stability": np.asarray(r.j_stability), "u_ff_norm": norm,
                              "raw_norm": raw, "u_ff": u, "gains": gains,
                              "mean_activation": np.asarray(r.mean_activation),
                              "fail_reason": np.asarray(list(r.fail_reason), dtype=str),
                              "final_posture": np.asarray(r.final_posture),
                              **({} if cg is None else {"channel_gains": cg})})
    return evaluate


def holders(res: CmaResult, duration: float) -> list[tuple[GenerationRecord, int]]:
    """Candidates of a stage that held the whole episode, lowest J first (first occurrence of an x)."""
    return distinct_x(by_cost([(rec, i) for rec, i in candidate_rows(res) if rec.info["t_fail"][i] >= duration]))


def stage_start(res: CmaResult, duration: float) -> np.ndarray:
    """x0 of the next stage: the lowest-J holder of this one, else its lowest J overall."""
    h = holders(res, duration)
    if h:
        rec, i = h[0]
        return rec.x[i].copy()
    rec, i = by_cost(candidate_rows(res))[0]
    return rec.x[i].copy()


def pareto_front(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of the points not dominated when minimising both ``a`` and ``b``, sorted by ``a``.

    Values are compared at 9 decimals (a held Σc² differs from its target only by rounding).
    """
    a, b = np.round(np.asarray(a, dtype=float), 9), np.round(np.asarray(b, dtype=float), 9)
    order = np.lexsort((b, a))
    front, best_b = [], math.inf
    for k in order:
        if b[k] < best_b:
            front.append(int(k))
            best_b = b[k]
    return np.array(front, dtype=int)


def pick_for_validation(res: CmaResult, duration: float, k: int) -> list[tuple[GenerationRecord, int]]:
    """Up to k candidates of the last stage: its Pareto front (Σc², J_stability) among the holders
    (the lowest-J members if the front is longer), then the lowest-J holders; the lowest-J
    candidates when nothing held."""
    h = holders(res, duration)
    if not h:
        return by_cost(candidate_rows(res))[:k]
    norm = np.array([rec.info["u_ff_norm"][i] for rec, i in h])
    stab = np.array([rec.info["j_stability"][i] for rec, i in h])
    front = sorted(pareto_front(norm, stab).tolist())[:k]  # h is J-sorted: lowest-J members first
    chosen = front + [i for i in range(len(h)) if i not in front][:k - len(front)]
    return [h[i] for i in chosen]


@dataclasses.dataclass
class JointResult:
    """Stage results (run_cma's), the validated candidates (dicts, see :func:`candidate_record`)."""

    stages: list[CmaResult]
    candidates: list[dict[str, Any]]
    complete: bool
    wall_s: float


def _validate(problem: JointProblem, make_episodes: Callable[[Any], Callable[[Any], Any]],
              picks: list[tuple[GenerationRecord, int]], durations: Sequence[float],
              path: pathlib.Path | None, resume: bool, progress: bool,
              channel_fields: Sequence[tuple[str, float]] = ()) -> dict[str, dict[str, Any]]:
    """Run the picked controllers over each validation duration; cached per duration in ``path``."""
    u = np.array([rec.info["u_ff"][i] for rec, i in picks])
    g = np.array([rec.info["gains"][i] for rec, i in picks])
    cg = np.array([rec.info["channel_gains"][i] for rec, i in picks]) if "channel_gains" in picks[0][0].info else None
    done: dict[str, dict[str, Any]] = {}
    if resume and path is not None and path.exists():
        state = ckpt.load(path)
        same_channels = (cg is None and state.get("channel_gains") is None) or \
            (cg is not None and state.get("channel_gains") is not None and np.array_equal(state["channel_gains"], cg))
        if state.get("version") == VALIDATION_VERSION and np.array_equal(state["u_ff"], u) \
                and np.array_equal(state["gains"], g) and same_channels:
            done = state["done"]
    for d in durations:
        key = f"{d:g}"
        if key in done:
            continue
        t0 = time.perf_counter()
        r = make_episodes(episode_config(d, channel_fields))(make_joint_spec(problem, u, g, cg))
        done[key] = {"t_fail": np.asarray(r.t_fail, float), "fail_reason": [str(x) for x in r.fail_reason],
                     "j_stability": np.asarray(r.j_stability, float),
                     "mean_activation": np.asarray(r.mean_activation, float), "wall_s": time.perf_counter() - t0}
        if path is not None:
            ckpt.save_atomic(path, {"version": VALIDATION_VERSION, "u_ff": u, "gains": g, "channel_gains": cg,
                                    "done": done})
        if progress:
            stood = int(np.sum(done[key]["t_fail"] >= d))
            print(f"joint[{problem.label}] validation {key} s: {stood}/{len(picks)} stood, "
                  f"T_fail {np.round(done[key]['t_fail'], 2).tolist()}, wall {done[key]['wall_s']:.0f} s", flush=True)
    return done


def candidate_record(rec: GenerationRecord, i: int, stage: int, duration: float,
                     validation: dict[str, dict[str, Any]], k: int) -> dict[str, Any]:
    """A validated candidate as plain data: where it came from, its controller and its episodes."""
    out: dict[str, Any] = {
        "stage": stage, "generation": rec.generation, "row": i, "stage_duration": duration,
        "J": float(rec.j[i]), "t_fail": float(rec.info["t_fail"][i]),
        "j_stability": float(rec.info["j_stability"][i]), "u_ff_norm": float(rec.info["u_ff_norm"][i]),
        "u_ff": [float(v) for v in rec.info["u_ff"][i]], "gains": [float(v) for v in rec.info["gains"][i]],
        "mean_activation": [float(v) for v in rec.info["mean_activation"][i]], "validation": {}}
    if "channel_gains" in rec.info:
        out["channel_gains"] = [float(v) for v in rec.info["channel_gains"][i]]
    for key, v in validation.items():
        out["validation"][key] = {"t_fail": float(v["t_fail"][k]), "fail_reason": v["fail_reason"][k],
                                  "j_stability": float(v["j_stability"][k]),
                                  "mean_activation": [float(x) for x in v["mean_activation"][k]]}
    return out


def stage_path(run_dir: pathlib.Path, label: str, k: int) -> pathlib.Path:
    return run_dir / f"joint_{label}_stage{k}.pkl"


def run_joint(problem: JointProblem, make_episodes: Callable[[Any], Callable[[Any], Any]],
              settings: JointSettings, run_dir: str | pathlib.Path | None = None, resume: bool = False,
              progress: bool = True, wall_budget_s: float | None = None,
              observer: Observer | None = None) -> JointResult:
    """Run the curriculum and the validation; ``make_episodes(EpisodeConfig)`` gives the episode runner.

    With ``wall_budget_s`` the run stops after the first generation (or validation batch) that
    ends past the budget and returns ``complete=False``; ``resume=True`` continues from there.
    ``observer`` gets every generation's progress (after its checkpoint); a
    :class:`~.progress.StopRequested` it raises stops the run the same way.
    """
    budget = WallBudget(wall_budget_s)
    run = pathlib.Path(run_dir) if run_dir is not None else None
    param = JointParametrisation(problem, settings.uff_param, settings.hold_norm, tuple(settings.channels),
                                 tuple(settings.channel_groups))
    stds = [settings.sigma_uff] * N_PAIRS + [1.0] * N_GAINS + [1.0] * param.channel_index.size

    def on_generation(rec: GenerationRecord, es: Any) -> None:
        if progress:
            i = int(np.argmin(rec.j))
            print(f"joint[{problem.label}]   gen {rec.generation}: lowest J {rec.j[i]:.6g} (Σc² "
                  f"{rec.info['u_ff_norm'][i]:.3f}, T_fail {rec.info['t_fail'][i]:.2f} s), "
                  f"{int(np.sum(rec.info['t_fail'] >= duration))}/{len(rec.j)} held, {rec.wall_s:.1f} s", flush=True)
        budget.check(f"generation {rec.generation}")

    results: list[CmaResult] = []
    x0 = param.x0()
    try:
        for k, st in enumerate(settings.stages):
            duration = st.duration
            cma_settings = CmaSettings(popsize=settings.popsize, sigma0=st.sigma0, max_iter=int(st.generations),
                                       seed=settings.seed, bounds=param.bounds(), extra_options={"CMA_stds": stds})
            prog = Progress(f"joint[{problem.label}] stage {k + 1}/{len(settings.stages)} ({duration:g} s) generation",
                            int(st.generations), enabled=progress, observer=observer)
            res = run_cma(joint_objective(problem, make_episodes(episode_config(duration, settings.channel_fields)),
                                          param, settings), x0,
                          cma_settings, checkpoint_path=stage_path(run, problem.label, k) if run else None,
                          resume=resume, progress=prog, on_generation=on_generation,
                          metadata={"label": problem.label, "stage": k, "duration": duration})
            results.append(res)
            x0 = stage_start(res, duration)
            if k + 1 < len(settings.stages):
                budget.check(f"stage {k + 1}")
        last, duration = results[-1], settings.stages[-1].duration
        picks = pick_for_validation(last, duration, int(settings.validate_top))
        vpath = run / f"joint_{problem.label}_validation.pkl" if run else None
        validation = _validate(problem, make_episodes, picks, settings.validate, vpath, resume, progress,
                               settings.channel_fields)
    except (WallBudgetReached, StopRequested) as exc:
        if progress:
            print(f"joint[{problem.label}]: {exc}; continue with --resume", flush=True)
        return JointResult(results, [], False, budget.elapsed())
    cands = [candidate_record(rec, i, len(results) - 1, duration, validation, k) for k, (rec, i) in enumerate(picks)]
    return JointResult(results, cands, True, budget.elapsed())

