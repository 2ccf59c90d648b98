"""Where kernel rows run: in this process (direct mode) or on ROS episode workers.

Both backends take the same packed float rows (:mod:`stance_optimizer.kernels`), so a seed gives
the same numbers in direct mode and with any number of workers. :class:`EpisodeEvaluator` is the
episode-level front end used by the u_ff search and the gain design.
"""
from __future__ import annotations

from typing import Any, Callable, Protocol

import numpy as np

from .kernels import (EpisodeRows, make_kernel, pack_episode_header, pack_episode_rows,
                      unpack_episode_results)


class RowBackend(Protocol):
    def run(self, kernel: str, header: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, list[str] | None]: ...


class DirectBackend:
    """Runs kernels in this process; ``chunk_rows`` splits big batches (0 = all rows at once)."""

    def __init__(self, kernels: dict[str, Callable] | None = None, model_path: str | None = None,
                 nthread: int | None = None, chunk_rows: int = 0) -> None:
        self.kernels = dict(kernels or {})
        self.model_path = model_path
        self.nthread = nthread
        self.chunk_rows = int(chunk_rows)

    def _kernel(self, name: str) -> Callable:
        if name not in self.kernels:
            kw = {"model_path": self.model_path, "nthread": self.nthread} if name == "episode" else {}
            self.kernels[name] = make_kernel(name, **kw)
        return self.kernels[name]

    def run(self, kernel: str, header: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, list[str] | None]:
        k = self._kernel(kernel)
        rows = np.atleast_2d(np.asarray(rows, dtype=float))
        size = self.chunk_rows or rows.shape[0]
        arrs, strs = [], []
        for s in range(0, rows.shape[0], size):
            out = k(header, rows[s:s + size])
            arr, st = out if isinstance(out, tuple) else (out, None)
            arrs.append(np.asarray(arr, dtype=float))
            strs.append(st)
        strings = None if any(s is None for s in strs) else [x for s in strs for x in s]
        return np.concatenate(arrs, axis=0), strings


class PoolBackend:
    """Runs kernels on the workers of a :class:`stance_optimizer.pool.WorkerPool`."""

    def __init__(self, pool: Any) -> None:
        self.pool = pool

    def run(self, kernel: str, header: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, list[str] | None]:
        return self.pool.run(kernel, header, rows)


class EpisodeEvaluator:
    """``evaluate(spec) -> EpisodeRows`` for a fixed EpisodeConfig, through any backend.

    Counts the episodes it ran (``episodes``) for throughput reports. ``sway_window`` (t1, t2) s
    asks for the sway block (``EpisodeRows.sway``, :mod:`stance_optimizer.trace_measures`),
    computed where the episodes run.
    """

    def __init__(self, backend: RowBackend, config: Any, muscle_set: str = "gait2392",
                 sway_window: tuple[float, float] | None = None) -> None:
        self.backend = backend
        self.config = config
        self.header = pack_episode_header(config, muscle_set, sway_window=sway_window)
        self.episodes = 0

    def __call__(self, spec: Any) -> EpisodeRows:
        rows = pack_episode_rows(spec)
        arr, reasons = self.backend.run("episode", self.header, rows)
        self.episodes += rows.shape[0]
        return unpack_episode_results(arr, reasons)
