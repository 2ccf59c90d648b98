"""Where the optimizer's episodes run: one registry of backends (name → factory), shared by
``stance-optimize`` (cli.py) and the ``stance-optimizer`` node (optimizer_node.py).

A factory takes :class:`BackendOptions` and returns a context manager that yields an object
with ``run(kernel, header, rows)`` (stance_optimizer.evaluators' backend protocol) and cleans up
(workers, graphs, clusters) on exit. Every backend returns the same numbers for the same episodes
(the bit-for-bit tests of direct mode, workers, graphs and dask).
"""
from __future__ import annotations

import contextlib
import dataclasses
from typing import Any, Callable, ContextManager, Iterator

from stance_sim.errors import UserInputError


@dataclasses.dataclass(frozen=True)
class BackendOptions:
    """What the backends need; field names are the option names of ``stance-optimize``.

    workers: local worker processes (``ros``) or dask workers of a local cluster (``dask``);
    worker_timeout: s before a silent worker request is re-sent; scheduler: dask address;
    graphs / graph_controller / graph_controller_node: the ``graph`` backend's local graphs;
    nthread: threads of the batched plant; model: model card path (None = the shipped one).
    """

    workers: int = 0
    worker_timeout: float = 600.0
    scheduler: str | None = None
    graphs: int = 2
    graph_controller: str = "neural"
    graph_controller_node: str = "stance_controller"
    nthread: int | None = None
    model: str | None = None
    muscle_set: str = "gait2392"

    @classmethod
    def from_args(cls, args: Any) -> "BackendOptions":
        """The options of a parsed ``stance-optimize`` namespace (or any object with those attributes)."""
        return cls(**{f.name: getattr(args, f.name, f.default) for f in dataclasses.fields(cls)})


BackendFactory = Callable[[BackendOptions], ContextManager[Any]]


@contextlib.contextmanager
def _direct(opts: BackendOptions) -> Iterator[Any]:
    from .evaluators import DirectBackend
    yield DirectBackend(model_path=opts.model, nthread=opts.nthread)


@contextlib.contextmanager
def _ros(opts: BackendOptions) -> Iterator[Any]:
    """``opts.workers`` local worker processes plus every ``stance_worker_*`` already on the domain
    (0: only those; waits for one)."""
    from .evaluators import PoolBackend
    from .pool import LocalWorkers, WorkerPool
    if opts.workers < 0:
        raise UserInputError(f"workers: must be >= 0, got {opts.workers}")
    with LocalWorkers(opts.workers, kernels="episode", nthread=opts.nthread or 1, model_path=opts.model), \
            WorkerPool(timeout=opts.worker_timeout) as pool:
        pool.wait_for_workers(max(opts.workers, 1), timeout=120)
        yield PoolBackend(pool)


@contextlib.contextmanager
def _dask(opts: BackendOptions) -> Iterator[Any]:
    from .dask_backend import DaskBackend
    try:
        backend = DaskBackend(opts.scheduler, model_path=opts.model, nthread=opts.nthread or 1,
                              local_workers=max(opts.workers, 1))
    except RuntimeError as exc:  # dask.distributed missing, or the scheduler unreachable
        raise UserInputError(f"backend dask: {exc}") from None
    with backend:
        backend.wait_for_workers(1, timeout=120)
        yield backend


@contextlib.contextmanager
def _graph(opts: BackendOptions) -> Iterator[Any]:
    from stance_sim.physics.model import load_model
    from .graph_backend import GraphBackend, LocalGraphs
    if opts.graphs < 1:
        raise UserInputError(f"graphs: must be >= 1, got {opts.graphs}")
    model = load_model(opts.model, muscle_set=opts.muscle_set)
    params = {"muscle_set": opts.muscle_set} if opts.graph_controller == "neural" else {}
    plant = {"muscle_set": opts.muscle_set, **({"model": opts.model} if opts.model else {})}
    with LocalGraphs(opts.graphs, opts.graph_controller, plant_params=plant, controller_params=params) as graphs, \
            GraphBackend(graphs.namespaces, model, controller=opts.graph_controller_node,
                         alive=graphs.check) as backend:
        yield backend


#: name → factory; 'auto' (see :func:`resolve`) is not a backend of its own.
BACKENDS: dict[str, BackendFactory] = {"direct": _direct, "ros": _ros, "dask": _dask, "graph": _graph}
#: the names ``--backend`` / the node's ``backend`` parameter accept.
CHOICES = ("auto", *BACKENDS)


def resolve(name: str, opts: BackendOptions) -> str:
    """The backend a name means: 'auto' is 'ros' with workers > 0, else 'direct'; UserInputError
    for an unknown name or a scheduler given to another backend than dask."""
    if name not in CHOICES:
        raise UserInputError(f"backend: must be one of {', '.join(repr(c) for c in CHOICES)}, got {name!r}")
    kind = name if name != "auto" else ("ros" if opts.workers > 0 else "direct")
    if opts.scheduler and kind != "dask":
        raise UserInputError(f"scheduler: is for backend 'dask', not {kind!r}")
    return kind


def open_backend(name: str, opts: BackendOptions) -> ContextManager[Any]:
    """The context manager of backend ``name`` (or 'auto') with ``opts``."""
    return BACKENDS[resolve(name, opts)](opts)
