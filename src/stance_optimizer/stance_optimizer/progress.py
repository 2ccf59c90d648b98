"""Progress of long stages (generation, best J, episodes/s, ETA): terminal lines, and an
optional observer that gets each update as data (the stance-optimizer node publishes it and
stops a run through it)."""
from __future__ import annotations

import sys
import time
from typing import Any, Callable, TextIO

#: Called with each update: label, unit, total, episodes_per_s, eta_s (s; NaN unknown), elapsed_s,
#: and the stage's own fields (e.g. "best J", "gen J", "best T_fail").
Observer = Callable[[dict[str, Any]], None]


class StopRequested(Exception):
    """Raised by an observer to end a run after the update of a finished unit: the optimizer loops
    checkpoint a generation before reporting it, so the run resumes from there (``--resume``)."""


def format_eta(seconds: float) -> str:
    """Format a duration in seconds as H:MM:SS ('?' when unknown)."""
    if seconds != seconds or seconds < 0 or seconds == float("inf"):
        return "?"
    s = int(round(seconds))
    return f"{s // 3600}:{(s % 3600) // 60:02d}:{s % 60:02d}"


class Progress:
    """Print one line per unit of work with throughput and ETA.

    ``total`` is the number of units expected (generations, chunks); ``episodes`` passed to
    :meth:`update` count simulated episodes for the episodes-per-second figure (wall clock).
    """

    def __init__(self, label: str, total: int | None, stream: TextIO | None = None,
                 enabled: bool = True, observer: Observer | None = None) -> None:
        self.observer = observer
        self.label = label
        self.total = total
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.done_units = 0
        self.done_episodes = 0

    def update(self, unit: int, episodes: int, **fields: float | str) -> str:
        """Record that unit number ``unit`` (1-based) finished after ``episodes`` more episodes."""
        self.done_units += 1
        self.done_episodes += episodes
        elapsed = time.perf_counter() - self.t0
        eps = self.done_episodes / elapsed if elapsed > 0 else float("nan")
        if self.total:
            remaining = max(self.total - unit, 0)
            eta = elapsed / self.done_units * remaining
        else:
            eta = float("nan")
        parts = [f"{self.label} {unit}" + (f"/{self.total}" if self.total else "")]
        for k, v in fields.items():
            parts.append(f"{k} {v:.6g}" if isinstance(v, float) else f"{k} {v}")
        parts.append(f"{eps:.2f} episodes/s")
        parts.append(f"ETA {format_eta(eta)}")
        line = " | ".join(parts)
        if self.enabled:
            print(line, file=self.stream, flush=True)
        if self.observer is not None:
            self.observer({"label": self.label, "unit": unit, "total": self.total, "episodes_per_s": eps,
                           "eta_s": eta, "elapsed_s": elapsed, **fields})
        return line
