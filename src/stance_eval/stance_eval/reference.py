"""Human reference data and the paper's published values shipped with stance_eval (no rclpy)."""
from __future__ import annotations

import pathlib
from functools import lru_cache

import yaml

DATA = pathlib.Path(__file__).resolve().parent / "data"
HUMAN_REFERENCE = DATA / "human_reference.yaml"
PAPER_TABLES = DATA / "paper_tables.yaml"


@lru_cache(maxsize=4)
def _load(path: str) -> dict:
    with open(path, encoding="utf-8") as f:
        return yaml.safe_load(f)


def human_reference(path: str | pathlib.Path | None = None) -> dict[str, dict]:
    """Human quiet-standing entries keyed by id (each with value, units, source, quote, …)."""
    doc = _load(str(path or HUMAN_REFERENCE))
    return {m["id"]: m for m in doc["metrics"]}


def paper_tables(path: str | pathlib.Path | None = None) -> dict:
    """Jiang 2016 Tables 3–5 as transcribed in data/paper_tables.yaml (keyed per ||u_ff||)."""
    return _load(str(path or PAPER_TABLES))
