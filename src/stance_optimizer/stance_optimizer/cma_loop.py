"""A seeded, checkpointed CMA-ES ask/tell loop around an injected batch evaluator.

The evaluator is a plain function ``evaluate(X) -> Evaluation`` with ``X`` of shape (λ, d);
the gain design passes one that runs episodes (directly or through workers), the tests pass
cheap analytic functions. pycma samples from a private ``RandomState(seed)`` (its 'randn'
option), which is pickled inside the strategy; every generation the strategy, a private copy of
the NumPy global RNG state and the history are pickled atomically, so a killed run resumed with
``resume=True`` repeats at most the generation in progress and continues bit-identically.
"""
from __future__ import annotations

import dataclasses
import math
import os
import pathlib
import time
import warnings
from typing import Any, Callable

import cma
import numpy as np

from stance_sim.errors import UserInputError

from . import checkpoint as ckpt
from .progress import Progress

CHECKPOINT_VERSION = 1


class WallBudgetReached(RuntimeError):
    """The run stopped after a generation because its wall-time budget was spent (resume to go on)."""


class WallBudget:
    """A run's wall-time budget ``budget_s`` (s; None = no limit), counted from construction."""

    def __init__(self, budget_s: float | None) -> None:
        self.budget_s = budget_s
        self.t_start = time.monotonic()

    def elapsed(self) -> float:
        """Wall time since construction, s."""
        return time.monotonic() - self.t_start

    def spent(self) -> bool:
        return self.budget_s is not None and self.elapsed() > self.budget_s

    def check(self, after: str) -> None:
        """Raise :class:`WallBudgetReached` (its message ends with ``after``) once the budget is spent."""
        if self.spent():
            raise WallBudgetReached(f"wall budget {self.budget_s:.0f} s spent after {after}")


def check_stage(duration: float, generations: int, sigma0: float) -> None:
    """Reject a curriculum stage with a non-positive or non-finite ``duration`` (s), fewer than one
    generation or a non-positive ``sigma0`` (search units), naming the field."""
    if not (duration > 0 and math.isfinite(duration)):
        raise ValueError(f"stage duration must be a positive number of seconds, got {duration}")
    if int(generations) < 1:
        raise ValueError(f"stage generations must be >= 1, got {generations}")
    if not sigma0 > 0:
        raise ValueError(f"stage sigma0 must be > 0, got {sigma0}")


@dataclasses.dataclass
class Evaluation:
    """Result of evaluating one generation: cost ``j`` (λ,) and optional per-candidate arrays."""

    j: np.ndarray
    info: dict[str, np.ndarray] = dataclasses.field(default_factory=dict)


@dataclasses.dataclass
class CmaSettings:
    """CMA-ES settings. ``sigma0`` is in the search space's units (see the parametrisation)."""

    popsize: int = 20
    sigma0: float = 0.005
    max_iter: int = 750
    seed: int = 1
    bounds: tuple[Any, Any] | None = None
    extra_options: dict[str, Any] = dataclasses.field(default_factory=dict)

    def options(self) -> dict[str, Any]:
        if self.popsize < 2:
            raise UserInputError(f"popsize must be >= 2, got {self.popsize}")
        if not self.sigma0 > 0:
            raise UserInputError(f"sigma0 must be > 0, got {self.sigma0}")
        if self.max_iter < 1:
            raise UserInputError(f"max_iter must be >= 1, got {self.max_iter}")
        if int(self.seed) <= 0:
            raise UserInputError(f"seed must be a positive integer (pycma treats 0 as 'random'), got {self.seed}")
        opts: dict[str, Any] = {"popsize": int(self.popsize), "maxiter": int(self.max_iter),
                                "seed": int(self.seed), "verbose": -9, "verb_disp": 0,
                                "verb_log": 0, "verb_filenameprefix": os.devnull}
        if self.bounds is not None:
            opts["bounds"] = list(self.bounds)
        opts.update(self.extra_options)
        return opts


@dataclasses.dataclass
class GenerationRecord:
    """One generation: candidates X (λ,d), costs j (λ,), per-candidate info, wall time (s)."""

    generation: int
    x: np.ndarray
    j: np.ndarray
    info: dict[str, np.ndarray]
    wall_s: float


@dataclasses.dataclass
class CmaResult:
    """Outcome of :func:`run_cma`. ``history`` holds every generation in order."""

    best_x: np.ndarray
    best_j: float
    generations: int
    evaluations: int
    stop: dict[str, Any]
    history: list[GenerationRecord]
    resumed_from: int


class _RngScope:
    """Run pycma calls against a private copy of NumPy's global RNG state.

    pycma samples with ``np.random`` (seeded by its 'seed' option); keeping that state in our
    hands makes the sequence independent of whatever else in the process draws random numbers
    and lets the checkpoint carry it.
    """

    def __init__(self, state: tuple | dict) -> None:
        self.state = state

    def __enter__(self) -> "_RngScope":
        self._outer = np.random.get_state()
        np.random.set_state(self.state)
        return self

    def __exit__(self, *exc: object) -> None:
        self.state = np.random.get_state()
        np.random.set_state(self._outer)


def _new_strategy(x0: np.ndarray, settings: CmaSettings) -> tuple[cma.CMAEvolutionStrategy, Any]:
    """A strategy sampling from its own RandomState(seed) (pickled with it, so resume is exact)."""
    opts = settings.options()
    opts["randn"] = np.random.RandomState(int(settings.seed)).randn
    outer = np.random.get_state()
    try:
        np.random.seed(int(settings.seed))  # for the few draws pycma makes from np.random directly
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            es = cma.CMAEvolutionStrategy(np.asarray(x0, dtype=float), settings.sigma0, opts)
        state = np.random.get_state()
    finally:
        np.random.set_state(outer)
    return es, state


def run_cma(evaluate: Callable[[np.ndarray], Evaluation | np.ndarray], x0: np.ndarray,
            settings: CmaSettings, checkpoint_path: str | os.PathLike | None = None,
            resume: bool = False, progress: Progress | None = None,
            on_generation: Callable[[GenerationRecord, cma.CMAEvolutionStrategy], None] | None = None,
            metadata: dict[str, Any] | None = None) -> CmaResult:
    """Minimise with CMA-ES; ``evaluate`` maps X (λ, d) to an :class:`Evaluation` (or bare J).

    With ``resume=True`` and an existing checkpoint, the run continues from the last completed
    generation; ``x0``/``settings`` must match the checkpointed run (checked: dimension, popsize,
    seed). ``metadata`` is stored in the checkpoint for provenance.
    """
    x0 = np.asarray(x0, dtype=float).ravel()
    history: list[GenerationRecord] = []
    path = pathlib.Path(checkpoint_path) if checkpoint_path is not None else None
    resumed_from = 0
    if resume and path is not None and path.exists():
        state = ckpt.load(path)
        if state.get("version") != CHECKPOINT_VERSION:
            raise UserInputError(f"checkpoint {path}: unsupported version {state.get('version')!r}")
        saved = state["settings"]
        for field in ("popsize", "seed", "sigma0"):
            if getattr(saved, field) != getattr(settings, field):
                raise UserInputError(f"checkpoint {path}: {field} = {getattr(saved, field)!r} but this run asks "
                                 f"for {getattr(settings, field)!r}; resume with the original settings")
        if np.asarray(state["x0"]).shape != x0.shape:
            raise UserInputError(f"checkpoint {path}: x0 has dimension {np.asarray(state['x0']).size}, this run {x0.size}")
        es, rng = state["es"], _RngScope(state["rng"])
        if settings.max_iter != saved.max_iter:
            es.opts["maxiter"] = settings.max_iter
        history = state["history"]
        resumed_from = len(history)
    else:
        es, rng_state = _new_strategy(x0, settings)
        rng = _RngScope(rng_state)

    def save() -> None:
        if path is not None:
            ckpt.save_atomic(path, {"version": CHECKPOINT_VERSION, "es": es, "rng": rng.state,
                                    "history": history, "settings": settings, "x0": x0,
                                    "metadata": metadata or {}})

    if path is not None and not history:
        save()
    while not es.stop():
        t0 = time.perf_counter()
        with rng:
            X = np.asarray(es.ask(), dtype=float)
        out = evaluate(X)
        ev = out if isinstance(out, Evaluation) else Evaluation(np.asarray(out, dtype=float))
        j = np.asarray(ev.j, dtype=float).ravel()
        if j.shape != (X.shape[0],):
            raise ValueError(f"evaluate returned j of shape {j.shape}, expected ({X.shape[0]},)")
        if not np.all(np.isfinite(j)):
            raise ValueError("evaluate returned non-finite costs; map failures to a finite penalty")
        with rng:
            es.tell(list(X), j.tolist())
        rec = GenerationRecord(len(history) + 1, X, j, {k: np.asarray(v) for k, v in ev.info.items()},
                               time.perf_counter() - t0)
        history.append(rec)
        save()
        if progress is not None:
            i = int(np.argmin(j))
            fields: dict[str, float | str] = {"best J": float(es.result.fbest), "gen J": float(j[i])}
            if "t_fail" in rec.info:
                fields["best T_fail"] = float(np.max(rec.info["t_fail"]))
            progress.update(rec.generation, X.shape[0], **fields)
        if on_generation is not None:
            on_generation(rec, es)
    res = es.result
    return CmaResult(best_x=np.asarray(res.xbest, dtype=float), best_j=float(res.fbest),
                     generations=len(history), evaluations=int(sum(r.x.shape[0] for r in history)),
                     stop=dict(es.stop()), history=history, resumed_from=resumed_from)


def candidate_rows(res: CmaResult) -> list[tuple[GenerationRecord, int]]:
    """Every candidate of a run as (generation record, row index), in evaluation order."""
    return [(rec, i) for rec in res.history for i in range(rec.x.shape[0])]


def by_cost(rows: list[tuple[GenerationRecord, int]]) -> list[tuple[GenerationRecord, int]]:
    """The rows sorted by J, ties by generation then row (a stable, seed-independent order)."""
    return sorted(rows, key=lambda r: (float(r[0].j[r[1]]), r[0].generation, r[1]))


def distinct_x(rows: list[tuple[GenerationRecord, int]], k: int | None = None) -> list[tuple[GenerationRecord, int]]:
    """The first occurrence of each distinct x (bitwise) among the rows, in their order; at most k."""
    seen: set[bytes] = set()
    out = []
    for rec, i in rows:
        key = rec.x[i].tobytes()
        if key not in seen:
            seen.add(key)
            out.append((rec, i))
        if k is not None and len(out) == k:
            break
    return out
