"""Pure time delay of a whole number of ticks (ring buffer), used for τ_fb and τ_trans."""
from __future__ import annotations

import numpy as np


class DelayLine:
    """Ring buffer returning, at each push, the value pushed ``n_ticks`` pushes earlier.

    Before ``n_ticks`` pushes have happened the output is ``fill`` (the history is pre-filled).
    ``n_ticks = 0`` is a pass-through: ``push(x)`` returns ``x`` itself (same object). For
    ``n_ticks > 0`` the line stores a copy of each input and returns a fresh array, so neither the
    caller's later in-place edits nor later pushes alter stored or returned values.
    Convert durations with ``stance_sim.timing.ticks(duration, period)``.
    """

    def __init__(self, n_ticks: int, shape: tuple[int, ...], fill: float | np.ndarray = 0.0,
                 dtype: type = float) -> None:
        if isinstance(n_ticks, bool) or int(n_ticks) != n_ticks or n_ticks < 0:
            raise ValueError(f"DelayLine: n_ticks must be a non-negative integer, got {n_ticks!r}")
        self.n_ticks = int(n_ticks)
        self.shape = tuple(int(s) for s in shape)
        self._buf = np.empty((self.n_ticks,) + self.shape, dtype=dtype)
        self._head = 0
        self.reset(fill)

    def reset(self, fill: float | np.ndarray = 0.0) -> None:
        """Forget the history: every pending output becomes ``fill`` (broadcast to ``shape``)."""
        f = np.asarray(fill)
        try:
            np.broadcast_to(f, self.shape)
        except ValueError:
            raise ValueError(f"DelayLine: fill of shape {f.shape} does not broadcast to {self.shape}") from None
        self._buf[...] = f
        self._head = 0

    def push(self, x: np.ndarray) -> np.ndarray:
        """Insert ``x`` (shape ``shape``) and return the value inserted ``n_ticks`` pushes ago."""
        if self.n_ticks == 0:
            if np.shape(x) != self.shape:
                raise ValueError(f"DelayLine.push: expected shape {self.shape}, got {np.shape(x)}")
            return x
        if np.shape(x) != self.shape:
            raise ValueError(f"DelayLine.push: expected shape {self.shape}, got {np.shape(x)}")
        slot = self._buf[self._head]
        out = slot.copy()
        slot[...] = x
        self._head = (self._head + 1) % self.n_ticks
        return out

    def peek(self) -> np.ndarray:
        """Copy of the value the next push will return (the oldest stored one)."""
        if self.n_ticks == 0:
            raise ValueError("DelayLine.peek: a zero-tick line stores nothing")
        return self._buf[self._head].copy()


def delay_line(duration: float, period: float, shape: tuple[int, ...],
               fill: float | np.ndarray = 0.0) -> DelayLine:
    """DelayLine of ``duration`` s at ``period`` s per push (``timing.ticks`` checks divisibility)."""
    from stance_sim.timing import ticks

    return DelayLine(ticks(duration, period), shape, fill)
