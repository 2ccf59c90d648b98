"""Spread kernel rows over episode workers found on the ROS graph, with re-dispatch.

:class:`WorkerPool` owns one rclpy node. ``run(kernel, header, rows)`` splits the rows into
chunks, sends each to an idle worker, and collects the answers keyed by request id. A chunk
is sent again to another worker when its worker leaves the graph (checked every
``graph_period`` s) or does not answer within ``timeout`` s. Because each result row depends
only on its own parameter row, the output is the same for any number of workers.
:class:`LocalWorkers` starts N worker processes on this machine (the CLI's ``--workers N``).
"""
from __future__ import annotations

import dataclasses
import itertools
import math
import os
import subprocess
import sys
import time
from typing import Any

import numpy as np

from .worker_node import WORKER_PREFIX, worker_qos


class NoWorkersError(RuntimeError):
    """No episode worker answered on the ROS graph in time."""


@dataclasses.dataclass
class _Worker:
    name: str
    namespace: str
    pub: Any
    sub: Any
    busy: int | None = None  # request id in flight
    sent_at: float = 0.0
    timeouts: int = 0

    @property
    def fqn(self) -> str:
        return (self.namespace.rstrip("/") + "/" + self.name) if self.namespace != "/" else "/" + self.name


class WorkerPool:
    """Dispatcher over workers named ``stance_worker_*``.

    ``chunk_rows``: rows per request (default: spread evenly, ceil(N / n_workers)).
    ``timeout``: seconds before a silent request is re-dispatched (and its worker benched).
    """

    def __init__(self, node_name: str = "stance_optimizer", timeout: float = 300.0,
                 graph_period: float = 0.5, chunk_rows: int | None = None, prefix: str = WORKER_PREFIX,
                 context: Any = None) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        self._own_context = False
        if context is None and not rclpy.ok():
            from stance_sim.ros.ros_common import ensure_localhost_discovery
            ensure_localhost_discovery()
            rclpy.init()
            self._own_context = True
        self.node = rclpy.create_node(node_name + f"_{os.getpid()}", context=context)
        self.executor = SingleThreadedExecutor(context=context)
        self.executor.add_node(self.node)
        self.timeout = float(timeout)
        self.graph_period = float(graph_period)
        self.chunk_rows = chunk_rows
        self.prefix = prefix
        self.workers: dict[str, _Worker] = {}
        self.benched: set[str] = set()
        self._ids = itertools.count(int(time.time() * 1000) % 10**9 * 1000)
        self._inbox: dict[int, tuple[str, np.ndarray | None, list[str] | None, str]] = {}
        self.redispatched = 0
        self.log: list[str] = []

    # -- graph --------------------------------------------------------------------------
    def _graph_names(self) -> set[tuple[str, str]]:
        return {(n, ns) for n, ns in self.node.get_node_names_and_namespaces() if n.startswith(self.prefix)}

    def refresh(self) -> None:
        """Add new workers from the graph; drop the ones that left (their chunks are re-queued by run)."""
        from std_msgs.msg import Float64MultiArray
        present = self._graph_names()
        keys = {w.fqn for w in self.workers.values()}
        for name, ns in present:
            fqn = (ns.rstrip("/") + "/" + name) if ns != "/" else "/" + name
            if fqn in keys or fqn in self.benched:
                continue
            pub = self.node.create_publisher(Float64MultiArray, fqn + "/request", worker_qos())
            sub = self.node.create_subscription(Float64MultiArray, fqn + "/response",
                                                lambda m, f=fqn: self._on_response(f, m), worker_qos())
            self.workers[fqn] = _Worker(name, ns, pub, sub)
        for fqn in list(self.workers):
            w = self.workers[fqn]
            if (w.name, w.namespace) not in present:
                self._drop(fqn, "left the graph")

    def _drop(self, fqn: str, why: str) -> None:
        w = self.workers.pop(fqn)
        self.node.destroy_publisher(w.pub)
        self.node.destroy_subscription(w.sub)
        self.log.append(f"worker {fqn} {why}")
        self.node.get_logger().warning(f"worker {fqn} {why}")

    def ready_workers(self) -> list[_Worker]:
        """Workers whose request/response topics are matched both ways."""
        return [w for w in self.workers.values()
                if w.pub.get_subscription_count() > 0 and w.sub.get_publisher_count() > 0]

    def wait_for_workers(self, n: int = 1, timeout: float = 30.0) -> int:
        """Spin until at least ``n`` workers are ready; returns how many are. Raises NoWorkersError."""
        t_end = time.monotonic() + timeout
        while True:
            self.refresh()
            k = len(self.ready_workers())
            if k >= n:
                return k
            if time.monotonic() > t_end:
                raise NoWorkersError(f"{k} of {n} episode workers ('{self.prefix}*') ready after {timeout} s")
            self.executor.spin_once(timeout_sec=0.05)

    def _on_response(self, fqn: str, msg: Any) -> None:
        from . import ros_wire
        rid, res, strings, err = ros_wire.unpack_response(msg)
        self._inbox[rid] = (fqn, res, strings, err)

    # -- dispatch -----------------------------------------------------------------------
    def run(self, kernel: str, header: np.ndarray, rows: np.ndarray,
            wait_timeout: float = 60.0) -> tuple[np.ndarray, list[str] | None]:
        """Evaluate ``rows`` (N, P) with ``kernel`` on the workers; returns ((N, R), per-row strings)."""
        from . import ros_wire
        rows = np.atleast_2d(np.asarray(rows, dtype=float))
        n = rows.shape[0]
        self.wait_for_workers(1, timeout=wait_timeout)
        n_w = max(len(self.ready_workers()), 1)
        size = self.chunk_rows or math.ceil(n / n_w)
        chunks = [(s, min(s + size, n)) for s in range(0, n, size)]
        pending = list(range(len(chunks)))
        results: dict[int, tuple[np.ndarray, list[str] | None]] = {}
        inflight: dict[int, tuple[int, str]] = {}  # request id -> (chunk, worker)
        last_graph = 0.0
        idle_since = time.monotonic()
        while len(results) < len(chunks):
            now = time.monotonic()
            if now - last_graph >= self.graph_period:
                self.refresh()
                last_graph = now
                for rid, (c, fqn) in list(inflight.items()):
                    if fqn not in self.workers:
                        del inflight[rid]
                        if c not in results:
                            pending.insert(0, c)
                            self.redispatched += 1
            for rid, (c, fqn) in list(inflight.items()):
                w = self.workers.get(fqn)
                if w is not None and now - w.sent_at > self.timeout:
                    del inflight[rid]
                    w.busy = None
                    w.timeouts += 1
                    self.benched.add(fqn)
                    self._drop(fqn, f"did not answer request {rid} within {self.timeout} s")
                    if c not in results:
                        pending.insert(0, c)
                        self.redispatched += 1
            for w in self.ready_workers():
                if not pending:
                    break
                if w.busy is None:
                    c = pending.pop(0)
                    rid = next(self._ids)
                    s, e = chunks[c]
                    w.busy, w.sent_at = rid, time.monotonic()
                    inflight[rid] = (c, w.fqn)
                    w.pub.publish(ros_wire.pack_request(rid, kernel, header, rows[s:e]))
            self.executor.spin_once(timeout_sec=0.02)
            for rid in list(self._inbox):
                fqn, res, strings, err = self._inbox.pop(rid)
                w = self.workers.get(fqn)
                if w is not None and w.busy == rid:
                    w.busy = None
                if rid not in inflight:
                    continue  # late answer for a chunk already re-dispatched
                c, _ = inflight.pop(rid)
                if err:
                    raise RuntimeError(f"worker {fqn} failed on chunk {chunks[c]}: {err}")
                s, e = chunks[c]
                if res is None or res.shape[0] != e - s:
                    raise RuntimeError(f"worker {fqn} returned {None if res is None else res.shape} for {e - s} rows")
                results[c] = (res, strings)
            if inflight or not pending:
                idle_since = time.monotonic()
            elif time.monotonic() - idle_since > wait_timeout:
                raise NoWorkersError(f"no episode worker available for {wait_timeout} s with "
                                     f"{len(pending)} chunks pending")
        arr = np.concatenate([results[c][0] for c in range(len(chunks))], axis=0)
        if any(results[c][1] is None for c in range(len(chunks))):
            return arr, None
        return arr, [x for c in range(len(chunks)) for x in results[c][1]]

    def close(self) -> None:
        import rclpy
        self.executor.remove_node(self.node)
        self.node.destroy_node()
        if self._own_context and rclpy.ok():
            rclpy.shutdown()

    def __enter__(self) -> "WorkerPool":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class LocalWorkers:
    """Start ``n`` ``stance-worker`` processes on this machine (same environment, same ROS domain)."""

    def __init__(self, n: int, kernels: str = "episode,analytic", nthread: int | None = 1,
                 model_path: str | None = None, extra_args: list[list[str]] | None = None,
                 tag: str | None = None) -> None:
        self.procs: list[subprocess.Popen] = []
        tag = tag or f"local{os.getpid()}"
        for i in range(n):
            cmd = [sys.executable, "-m", "stance_optimizer.worker_node", "--suffix", f"{tag}_{i}",
                   "--kernels", kernels]
            if nthread is not None:
                cmd += ["--nthread", str(nthread)]
            if model_path:
                cmd += ["--model", model_path]
            if extra_args and i < len(extra_args):
                cmd += extra_args[i]
            self.procs.append(subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))

    def close(self, timeout: float = 5.0) -> None:
        for p in self.procs:
            if p.poll() is None:
                p.terminate()
        for p in self.procs:
            try:
                p.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()

    def __enter__(self) -> "LocalWorkers":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
