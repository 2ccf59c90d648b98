"""Atomic checkpoint files: pickle to a temporary file in the same folder, then os.replace."""
from __future__ import annotations

import os
import pathlib
import pickle
import tempfile
from typing import Any


def save_atomic(path: str | os.PathLike, obj: Any) -> None:
    """Pickle ``obj`` to ``path`` so that a reader (or a crash) only ever sees the old or the new file."""
    path = pathlib.Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump(obj, fh, protocol=pickle.HIGHEST_PROTOCOL)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def load(path: str | os.PathLike) -> Any:
    """Load a checkpoint written by :func:`save_atomic`."""
    with open(path, "rb") as fh:
        return pickle.load(fh)
