"""Feed-forward search (paper Eq 12–15): a (P, D) grid of zero-delay episodes.

Each grid point runs one episode with the Eq 12–14 gain pattern (``gains.pd_pattern``: extensors
(P, D), flexors ×0.5, biarticular ×0.2), τ_fb = τ_trans = 0 (activation dynamics kept), initial
activations 0 (the plant clamps them to its 0.01 floor), initial posture = objective posture. A
run *stands* when no failure event fires for the whole duration; the events are the plant's:
CoM height < 0.4 m ('com_low') or a diverged state (the paper's CoM criterion; the heel/toe
unloading events of the gain design are off here: with activations starting at 0 the foot rocks
onto its heel within milliseconds, whatever the gains). u_ff = mean activation over the window (Eq 15, default 3–5 s), and the
final posture becomes the candidate's posture for the gain stage.

‖u_ff‖ is reported both ways: ``norm_sum_squares`` = Σ c_i² (the paper's definition) and
``norm_euclidean`` = sqrt(Σ c_i²); see docs/optimizer.md for which reproduces 0.06–8.02.
"""
from __future__ import annotations

import dataclasses
import json
import pathlib
from typing import Any, Callable, Sequence

import numpy as np

from . import checkpoint as ckpt
from .progress import Progress

PAPER_TARGETS = (0.06, 0.89, 2.07, 3.44, 4.00, 5.04, 6.00, 7.00, 8.02)


def grid_values(lo: float = 0.0, hi: float = 2.0, step: float = 0.1) -> np.ndarray:
    """lo, lo+step, …, hi (inclusive, rounded to 12 digits so 0.1 steps are exact decimals)."""
    if not step > 0:
        raise ValueError(f"grid step must be > 0, got {step}")
    if hi < lo:
        raise ValueError(f"grid upper bound {hi} is below lower bound {lo}")
    n = int(np.floor((hi - lo) / step + 1e-9)) + 1
    return np.round(lo + step * np.arange(n), 12)


def pd_grid(p_values: Sequence[float], d_values: Sequence[float]) -> np.ndarray:
    """(N, 2) grid points (P, D), P-major."""
    P, D = np.meshgrid(np.asarray(p_values, float), np.asarray(d_values, float), indexing="ij")
    return np.stack([P.ravel(), D.ravel()], axis=1)


@dataclasses.dataclass
class UffCandidate:
    """One grid point's outcome (posture rad, JOINT_NAMES order; u_ff (70,) dimensionless)."""

    P: float
    D: float
    stood: bool
    t_fail: float
    fail_reason: str
    u_ff: np.ndarray
    posture: np.ndarray

    @property
    def norm_sum_squares(self) -> float:
        return float(np.nansum(self.u_ff ** 2))

    @property
    def norm_euclidean(self) -> float:
        return float(np.sqrt(np.nansum(self.u_ff ** 2)))


def make_uff_spec(points: np.ndarray, objective_posture: np.ndarray, groups: Sequence[str]) -> Any:
    """EpisodeSpec for grid points (N, 2): Eq 12–14 gains, u_ff = 0, activations 0."""
    from stance_controller.episode import EpisodeSpec
    from stance_controller.gains import expand_gains, pd_pattern
    pts = np.atleast_2d(points)
    kp, kd = expand_gains(pd_pattern(pts[:, 0], pts[:, 1]), groups)
    n, m = kp.shape
    q = np.broadcast_to(np.asarray(objective_posture, float), (n, 7)).copy()
    zeros = np.zeros((n, m))
    return EpisodeSpec(initial_posture=q, objective_posture=q.copy(), initial_activation=zeros,
                       u_ff=zeros.copy(), kp=kp, kd=kd)


def uff_config(duration: float = 60.0, window: tuple[float, float] = (3.0, 5.0), **kw: Any) -> Any:
    """EpisodeConfig of the search: zero delays, activation window, stop on failure.

    The paper's criterion is the CoM only ("stands if the CoM was higher than 0.4 m"), so the
    heel/toe unloading events are off (``failure_spheres=()``) unless ``kw`` sets them.
    """
    from stance_controller.episode import EpisodeConfig
    kw.setdefault("failure_spheres", ())
    kw.setdefault("stop_on_failure", True)
    return EpisodeConfig(duration=duration, tau_fb=0.0, tau_trans=0.0, activation_window=tuple(window), **kw)


def run_uff_search(points: np.ndarray, objective_posture: np.ndarray, groups: Sequence[str],
                   episodes: Callable[[Any], Any], duration: float, run_dir: str | pathlib.Path | None = None,
                   chunk: int = 21, resume: bool = False, progress: bool = True,
                   spec_builder: Callable[..., Any] = make_uff_spec) -> list[UffCandidate]:
    """Run every grid point in chunks of ``chunk`` episodes; checkpoint completed chunks.

    ``episodes(spec) -> EpisodeRows/EpisodeResult`` (the configured evaluator). Results are
    written to ``run_dir/uff_candidates.npz`` and ``.json`` at the end.
    """
    points = np.atleast_2d(np.asarray(points, float))
    if chunk < 1:
        raise ValueError(f"chunk must be >= 1, got {chunk}")
    ck = pathlib.Path(run_dir) / "uff_search.pkl" if run_dir is not None else None
    done: dict[int, dict[str, Any]] = {}
    if resume and ck is not None and ck.exists():
        state = ckpt.load(ck)
        if not np.array_equal(state["points"], points) or state["chunk"] != chunk:
            raise ValueError(f"checkpoint {ck} was made for another grid or chunk size; use a new --out")
        done = state["done"]
    starts = list(range(0, len(points), chunk))
    prog = Progress("uff chunk", len(starts), enabled=progress)
    for c, s in enumerate(starts):
        if c in done:
            continue
        r = episodes(spec_builder(points[s:s + chunk], objective_posture, groups))
        done[c] = {"t_fail": np.asarray(r.t_fail, float), "fail_reason": list(r.fail_reason),
                   "mean_activation": np.asarray(r.mean_activation, float),
                   "final_posture": np.asarray(r.final_posture, float)}
        if ck is not None:
            ckpt.save_atomic(ck, {"points": points, "chunk": chunk, "done": done})
        stood = int(np.sum(done[c]["t_fail"] >= duration))
        prog.update(c + 1, len(done[c]["t_fail"]), stood=f"{stood}/{len(done[c]['t_fail'])}")
    cands: list[UffCandidate] = []
    for c, s in enumerate(starts):
        d = done[c]
        for k in range(len(d["t_fail"])):
            t = float(d["t_fail"][k])
            cands.append(UffCandidate(float(points[s + k, 0]), float(points[s + k, 1]),
                                      stood=bool(t >= duration and not d["fail_reason"][k]), t_fail=t,
                                      fail_reason=d["fail_reason"][k], u_ff=d["mean_activation"][k].copy(),
                                      posture=d["final_posture"][k].copy()))
    if run_dir is not None:
        save_candidates(pathlib.Path(run_dir), cands)
    return cands


def save_candidates(run_dir: pathlib.Path, cands: list[UffCandidate]) -> None:
    """Write uff_candidates.npz (arrays) and uff_candidates.json (a readable table)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    np.savez(run_dir / "uff_candidates.npz",
             P=np.array([c.P for c in cands]), D=np.array([c.D for c in cands]),
             stood=np.array([c.stood for c in cands]), t_fail=np.array([c.t_fail for c in cands]),
             fail_reason=np.array([c.fail_reason for c in cands], dtype=str),
             norm_sum_squares=np.array([c.norm_sum_squares for c in cands]),
             norm_euclidean=np.array([c.norm_euclidean for c in cands]),
             u_ff=np.array([c.u_ff for c in cands]), posture=np.array([c.posture for c in cands]))
    table = [{"P": c.P, "D": c.D, "stood": c.stood, "t_fail": c.t_fail, "fail_reason": c.fail_reason,
              "norm_sum_squares": c.norm_sum_squares, "norm_euclidean": c.norm_euclidean,
              "u_ff": [float(x) for x in c.u_ff], "posture": [float(x) for x in c.posture]} for c in cands]
    tmp = run_dir / "uff_candidates.json.tmp"
    tmp.write_text(json.dumps(table, indent=1))
    tmp.replace(run_dir / "uff_candidates.json")


def load_candidates(run_dir: str | pathlib.Path) -> list[UffCandidate]:
    """Read the candidates written by :func:`save_candidates`."""
    z = np.load(pathlib.Path(run_dir) / "uff_candidates.npz")
    return [UffCandidate(float(z["P"][i]), float(z["D"][i]), bool(z["stood"][i]), float(z["t_fail"][i]),
                         str(z["fail_reason"][i]), z["u_ff"][i].copy(), z["posture"][i].copy())
            for i in range(len(z["P"]))]


def select_candidates(cands: list[UffCandidate], targets: Sequence[float] = PAPER_TARGETS,
                      norm: str = "sum_squares") -> list[tuple[float, UffCandidate]]:
    """For each target ‖u_ff‖, the standing candidate nearest to it (no candidate used twice).

    Returns (target, candidate) pairs; targets with no standing candidate left are skipped.
    """
    if norm not in ("sum_squares", "euclidean"):
        raise ValueError(f"norm must be 'sum_squares' or 'euclidean', got {norm!r}")
    stood = [c for c in cands if c.stood and np.all(np.isfinite(c.u_ff))]
    used: set[int] = set()
    out = []
    for t in targets:
        best, best_d = None, np.inf
        for i, c in enumerate(stood):
            v = c.norm_sum_squares if norm == "sum_squares" else c.norm_euclidean
            if i not in used and abs(v - t) < best_d:
                best, best_d = i, abs(v - t)
        if best is not None:
            used.add(best)
            out.append((float(t), stood[best]))
    return out
