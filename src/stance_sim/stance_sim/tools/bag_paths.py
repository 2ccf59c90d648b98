"""Where a rosbag2 recording is on disk: the one rule the evaluator and the renderer share.

A bag is a directory with ``metadata.yaml``, or (a bag never closed) a directory holding only its
storage files (``*.mcap``, ``*.db3``), or a bare storage file; a run folder holding exactly one bag
names that bag::

    from stance_sim.tools.bag_paths import find_bag
    bag = find_bag("runs/demo")          # runs/demo/bag (its only bag), or BagPathError naming the folder
"""
from __future__ import annotations

import pathlib

from stance_sim.errors import UserInputError

#: suffixes of rosbag2 storage files (MCAP and sqlite3)
STORAGE_SUFFIXES = (".mcap", ".db3")


class BagPathError(UserInputError):
    """No bag at a path, or several (the message names the path)."""


def storage_files(bag_dir: str | pathlib.Path) -> list[pathlib.Path]:
    """The storage files (*.mcap, *.db3) directly in a bag directory, sorted by name."""
    return sorted(p for p in pathlib.Path(bag_dir).iterdir() if p.suffix in STORAGE_SUFFIXES and p.is_file())


def is_bag_dir(p: str | pathlib.Path) -> bool:
    """A rosbag2 directory: metadata.yaml, or (a bag never closed) storage files only."""
    p = pathlib.Path(p)
    return p.is_dir() and ((p / "metadata.yaml").exists() or bool(storage_files(p)))


def find_bag(path: str | pathlib.Path) -> pathlib.Path:
    """The bag at ``path`` (a bag directory, a bare .mcap/.db3 file, or a bag never closed: a
    directory with its storage file but no metadata.yaml) or the single bag directly inside it
    (a run directory); BagPathError otherwise."""
    p = pathlib.Path(path)
    if p.is_file() and p.suffix in STORAGE_SUFFIXES:
        return p
    if not p.exists():
        raise BagPathError(f"{p}: no such file or directory")
    if is_bag_dir(p):
        return p
    if p.is_dir():
        bags = sorted(d for d in p.iterdir() if is_bag_dir(d))
        if len(bags) == 1:
            return bags[0]
        if len(bags) > 1:
            raise BagPathError(f"{p}: holds several bags ({', '.join(b.name for b in bags)}); name one")
    raise BagPathError(f"{p}: not a rosbag2 bag (no metadata.yaml, .mcap or .db3) and no bag inside it")
