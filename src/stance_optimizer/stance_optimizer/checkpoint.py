"""Atomic checkpoint files (pickle or JSON): write a temporary file in the same folder, fsync, then os.replace."""
from __future__ import annotations

import json
import os
import pathlib
import pickle
import tempfile
from typing import Any, Callable


def _write_atomic(path: str | os.PathLike, write: Callable[[Any], None], binary: bool) -> None:
    """Run ``write(fh)`` on a temporary file beside ``path``, fsync it, then os.replace: a reader
    (or a crash) only ever sees the old or the new file."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb" if binary else "w") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)  # mkstemp's 0600 would make the result private to its writer
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def save_atomic(path: str | os.PathLike, obj: Any) -> None:
    """Pickle ``obj`` to ``path`` atomically."""
    _write_atomic(path, lambda fh: pickle.dump(obj, fh, protocol=pickle.HIGHEST_PROTOCOL), binary=True)


def save_json_atomic(path: str | os.PathLike, doc: Any) -> None:
    """Write ``doc`` as JSON (indent 1) to ``path`` atomically."""
    _write_atomic(path, lambda fh: json.dump(doc, fh, indent=1), binary=False)


def load(path: str | os.PathLike) -> Any:
    """Load a checkpoint written by :func:`save_atomic`."""
    with open(path, "rb") as fh:
        return pickle.load(fh)
