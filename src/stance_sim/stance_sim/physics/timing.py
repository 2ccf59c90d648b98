"""Conversion of durations (s) to whole numbers of ticks of a fixed period (s)."""
from __future__ import annotations

import math

#: Relative tolerance on ``duration / period`` being an integer.
RELATIVE_TOLERANCE = 1e-9


def ticks(duration: float, period: float) -> int:
    """Return ``duration / period`` as an int, checking that the period divides the duration.

    Both arguments are in seconds. ``duration`` must be finite and ≥ 0, ``period`` finite and
    > 0, and ``|duration − n·period| ≤ 1e-9·max(duration, period)`` for the returned ``n``;
    otherwise ``ValueError`` explains which condition failed. Use this for every delay/period
    conversion so that, e.g., a 40 ms delay at a 0.3 ms period is refused instead of rounded.
    """
    try:
        d = float(duration)
        p = float(period)
    except (TypeError, ValueError):
        raise ValueError(f"ticks: duration and period must be numbers, got duration={duration!r}, "
                         f"period={period!r}") from None
    if not math.isfinite(p) or p <= 0.0:
        raise ValueError(f"ticks: period must be a finite positive number of seconds, got {period!r}")
    if not math.isfinite(d) or d < 0.0:
        raise ValueError(f"ticks: duration must be a finite non-negative number of seconds, got {duration!r}")
    n = round(d / p)
    if abs(d - n * p) > RELATIVE_TOLERANCE * max(d, p):
        raise ValueError(f"ticks: period {p!r} s does not divide duration {d!r} s "
                         f"(ratio {d / p!r} is not an integer within {RELATIVE_TOLERANCE:g} relative)")
    return int(n)


def tick_time(k: int, period: float) -> float:
    """Sim time (s) of control tick k: k·period rounded to 1e-12 s (what ``Plant.time`` holds)."""
    return round(k * period, 12)


def window_ticks(window: tuple[float, float] | None, n_ticks: int, period: float) -> tuple[int, int]:
    """Ticks k (of the state after tick k − 1) inside the Eq 15 window: t1 < t_k ≤ t2 (+1e-12 s),
    as direct-mode episodes and the plant node both count them. Returns (k0, k1), empty (1, 0)
    without a window."""
    if window is None:
        return 1, 0
    t1, t2 = window
    k0 = max(1, math.floor(t1 / period) - 1)
    while k0 <= n_ticks and not t1 < tick_time(k0, period):
        k0 += 1
    k1 = min(n_ticks, math.ceil(t2 / period) + 1)
    while k1 >= k0 and not tick_time(k1, period) <= t2 + 1e-12:
        k1 -= 1
    return k0, k1
