"""``stance-optimizer``: the optimizer as a ROS node that uses the workers already on the graph.

Same stages and options as ``stance-optimize``; episodes always go to discovered
``stance_worker_*`` nodes (start them with ``stance-worker`` anywhere on the ROS domain).
"""
from __future__ import annotations

import sys


def main(argv: list[str] | None = None) -> int:
    from . import cli
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--workers" not in argv:
        argv += ["--workers", "0", "--remote"]
    return cli.main([a for a in argv if a != "--remote"]) if "--remote" not in argv else _remote(argv)


def _remote(argv: list[str]) -> int:
    import contextlib
    from . import cli
    from .evaluators import PoolBackend
    from .pool import WorkerPool

    @contextlib.contextmanager
    def backend(args):
        with WorkerPool(timeout=args.worker_timeout) as pool:
            pool.wait_for_workers(1, timeout=120)
            yield PoolBackend(pool)
    cli._backend = backend
    return cli.main([a for a in argv if a != "--remote"][:-2] if argv[-2:] == ["0", "--remote"] else
                    [a for a in argv if a != "--remote"])


if __name__ == "__main__":
    sys.exit(main())
