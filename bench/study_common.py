"""Shared pieces of the sway studies (bench/study_noise.py, bench/study_push.py).

* :func:`preset_spec` — an EpisodeSpec of B identical rows from any models/presets/*.yaml, and the
  EpisodeConfig delays it was designed with;
* :class:`Checkpoint` — a small JSON file of finished cells keyed by a string, written after every
  cell (atomic replace), so an interrupted study resumes where it stopped.

SI units; x anterior. Example::

    from study_common import preset_spec
    spec, preset = preset_spec(model, "models/presets/default.yaml", 4)
"""
from __future__ import annotations

import json
import os
import pathlib

import numpy as np

from stance_controller.episode import preset_episode
from stance_sim.schema.preset import load_preset

REPO = pathlib.Path(__file__).resolve().parents[1]
PRESETS = REPO / "models" / "presets"


def preset_path(name: str) -> pathlib.Path:
    """A preset file from a name ('default', 'default.yaml') or a path; raises FileNotFoundError."""
    p = pathlib.Path(name)
    if not p.exists():
        p = PRESETS / (name if name.endswith(".yaml") else name + ".yaml")
    if not p.exists():
        raise FileNotFoundError(f"preset {name!r}: no such file (looked in {PRESETS})")
    return p


def preset_spec(model, name: str, B: int):
    """(EpisodeSpec of B identical rows, loaded preset) of a kind-full preset."""
    p = load_preset(preset_path(name), pair_names=list(model.pair_names))
    spec, _ = preset_episode(model, p, B)
    return spec, p


class Checkpoint:
    """Finished cells of a study in a JSON file: {"meta": {...}, "cells": {key: result}}.

    A file whose meta differs from the study's (other durations, windows…) raises ValueError
    naming the file, so results of different settings are never mixed.
    """

    def __init__(self, path: str | os.PathLike, meta: dict):
        self.path = pathlib.Path(path)
        self.meta = meta
        self.cells: dict = {}
        if self.path.exists():
            data = json.loads(self.path.read_text())
            if data.get("meta") != meta:
                raise ValueError(f"{self.path}: written with other settings {data.get('meta')} "
                                 f"(this run: {meta}); use another --out or delete it")
            self.cells = data.get("cells", {})

    def __contains__(self, key: str) -> bool:
        return key in self.cells

    def __getitem__(self, key: str):
        return self.cells[key]

    def put(self, key: str, value) -> None:
        """Store one finished cell and write the file (temporary file + rename)."""
        self.cells[key] = value
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(self.path.suffix + ".tmp")
        tmp.write_text(json.dumps({"meta": self.meta, "cells": self.cells}, sort_keys=True, separators=(",", ":")))
        os.replace(tmp, self.path)
