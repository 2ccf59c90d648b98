"""Kernel rows on a dask.distributed cluster: episodes where DDS discovery cannot go.

Compute clusters run a batch scheduler (SLURM, PBS) and seldom let DDS discover across nodes;
dask.distributed needs one TCP port to its scheduler. :class:`DaskBackend` sends the same
packed rows as the ROS workers (:mod:`stance_optimizer.kernels`) as dask tasks, one chunk per
task, and returns them in row order. Each result row depends only on its own parameter row, so
the numbers are bit for bit those of direct mode for any number of workers.

A worker that dies mid-generation (node lost, job pre-empted, OOM-killed) loses only its
running tasks: the scheduler gives them to another worker (a task is given up after
``distributed.scheduler.allowed-failures`` worker deaths, default 3; an exception inside a
kernel is retried ``retries`` times and then raised here naming the chunk).

dask is an optional extra (``pip install "distributed>=2024.1"``, on SLURM/PBS also
``dask-jobqueue``), imported only when this backend is used. Example::

    # on the cluster: scheduler + workers started by dask-jobqueue (or `dask scheduler` /
    # `dask worker tcp://HOST:8786 --nthreads 1` by hand), then
    stance-optimize gains --backend dask --scheduler tcp://HOST:8786

    from stance_optimizer.dask_backend import DaskBackend
    with DaskBackend("tcp://HOST:8786") as backend:
        results, reasons = backend.run("episode", header, rows)
"""
from __future__ import annotations

import math
import uuid
from typing import Any

import numpy as np

#: Kernels built on a worker process, kept between tasks (the model is loaded once per worker).
_WORKER_KERNELS: dict[tuple, Any] = {}


def run_chunk(kernel: str, options: tuple, header: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, list[str] | None]:
    """Task body (runs on a dask worker): ``kernel`` on ``rows``; returns (results, per-row strings)."""
    from .kernels import make_kernel
    key = (kernel, options)
    if key not in _WORKER_KERNELS:
        _WORKER_KERNELS[key] = make_kernel(kernel, **dict(options))
    out = _WORKER_KERNELS[key](header, rows)
    arr, strings = out if isinstance(out, tuple) else (out, None)
    return np.asarray(arr, dtype=float), strings


def _import_distributed():
    try:
        import distributed
    except ImportError as exc:
        raise RuntimeError("--backend dask needs the optional dask extra: pip install 'distributed>=2024.1' "
                           "(and dask-jobqueue to start workers under SLURM or PBS)") from exc
    return distributed


class DaskBackend:
    """Row backend over a dask.distributed scheduler.

    scheduler: address ('tcp://host:8786'), a ``distributed.Client``, or None to start a
    LocalCluster of ``local_workers`` single-threaded worker processes on this machine.
    chunk_rows: rows per task (default: spread evenly, ceil(N / workers)).
    """

    def __init__(self, scheduler: Any = None, model_path: str | None = None, nthread: int | None = 1,
                 chunk_rows: int | None = None, retries: int = 2, local_workers: int = 2,
                 connect_timeout: float = 60.0) -> None:
        distributed = _import_distributed()
        self._cluster = None
        self._own_client = True
        if isinstance(scheduler, distributed.Client):
            self.client, self._own_client = scheduler, False
        elif scheduler is None:
            self._cluster = distributed.LocalCluster(n_workers=local_workers, threads_per_worker=1,
                                                     processes=True, dashboard_address=None)
            self.client = distributed.Client(self._cluster)
        else:
            try:
                self.client = distributed.Client(scheduler, timeout=connect_timeout)
            except (OSError, TimeoutError) as exc:
                raise RuntimeError(f"--scheduler {scheduler}: no dask scheduler answered within "
                                   f"{connect_timeout:g} s ({exc})") from exc
        self.model_path = model_path
        self.nthread = nthread
        self.chunk_rows = chunk_rows
        self.retries = int(retries)

    def _options(self, kernel: str) -> tuple:
        return (("model_path", self.model_path), ("nthread", self.nthread)) if kernel == "episode" else ()

    def workers(self) -> int:
        """Workers connected to the scheduler now."""
        return len(self.client.scheduler_info().get("workers", {}))

    def wait_for_workers(self, n: int = 1, timeout: float = 120.0) -> int:
        self.client.wait_for_workers(n, timeout=timeout)
        return self.workers()

    def run(self, kernel: str, header: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, list[str] | None]:
        """Evaluate ``rows`` (N, P) with ``kernel`` on the cluster; returns ((N, R), per-row strings)."""
        rows = np.atleast_2d(np.asarray(rows, dtype=float))
        header = np.asarray(header, dtype=float)
        n = rows.shape[0]
        size = self.chunk_rows or math.ceil(n / max(self.workers(), 1))
        bounds = [(s, min(s + size, n)) for s in range(0, n, size)]
        opts = self._options(kernel)
        token = uuid.uuid4().hex   # a fresh key per call: never a cached result of another generation
        futures = [self.client.submit(run_chunk, kernel, opts, header, rows[s:e], pure=False,
                                      retries=self.retries, key=f"stance-{kernel}-{token}-{s}-{e}")
                   for s, e in bounds]
        try:
            done = self.client.gather(futures)
        except Exception as exc:  # whatever the cluster raised, re-raised with the kernel named (chained)
            raise RuntimeError(f"dask: kernel {kernel!r} failed on the cluster: {type(exc).__name__}: {exc}") from exc
        arrs, strs = [], []
        for (s, e), (arr, st) in zip(bounds, done):
            if arr.shape[0] != e - s:
                raise RuntimeError(f"dask: chunk rows {s}:{e} came back with {arr.shape[0]} rows")
            arrs.append(arr)
            strs.append(st)
        strings = None if any(st is None for st in strs) else [x for st in strs for x in st]
        return np.concatenate(arrs, axis=0), strings

    def close(self) -> None:
        if self._own_client:
            self.client.close()
        if self._cluster is not None:
            self._cluster.close()

    def __enter__(self) -> "DaskBackend":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
