"""The controller's delay schedule: which sample of each pathway the excitation acting at tick k uses.

Every sensory pathway registers its own delay n_p = τ_p / period (ticks, ``stance_sim.physics.timing.ticks``):

  proprioceptive  MT length L (m) and lengthening velocity L̇ (m/s) of every muscle    τ_fb
  vestibular      HAT pitch θ (rad) and its rate θ̇ (rad/s)                           vestibular delay
  visual          head AP position x (m, + anterior) and velocity ẋ (m/s)            visual delay
  force           tendon force F_T (N) of every muscle                                force-feedback delay

then the computed excitation passes the common transmission delay n_trans = τ_trans / period. One rule
for all of them (:meth:`DelaySchedule.source_tick`):

    the excitation acting at tick k is computed at tick m = k − n_trans, from the sample of
    pathway p sensed at tick m − n_p (a tick before 0: the pathway's pre-fill value, sensed at t = 0
    with zero rate).

Where the delays are held. In direct mode (``stream=False``) the controller holds all of them in ring
buffers. Streamed (the controller node), the sensing of tick k is answered at once with the
excitation computed at m = k + d, d = the shortest sensory delay in use, stamped to act at
m + n_trans: the node publishes ``lead`` = n_trans + d ticks ahead, the plant's input buffer holds
the stamps, and the rings hold only n_p − d of each pathway.

Compiled form (:class:`Lines`, a namedtuple of arrays, one per controller of B simulations; line
ids :data:`PROPRIOCEPTIVE` … :data:`TRANSMISSION`):

    ticks  (P,) int64      ticks line p holds (0: pass-through, nothing stored)
    width  (P,) int64      floats per sample of line p (proprioceptive: L then L̇, 2M; force and
                           transmission: M; vestibular, visual: 2 = value, rate)
    offset (P,) int64      where line p starts in a row of ``buf``
    head   (B, P) int64    the slot the next exchange of line p reads, then overwrites
    buf    (B, N) float64  line p's slot s of simulation b: buf[b, offset[p] + s·width[p] : … + width[p]]
                           (max(ticks[p], 1) slots)

:func:`line_exchange` is the only way a sample goes in or out.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np

from stance_sim.physics.kernels import jit
from stance_sim.physics.timing import ticks as to_ticks

#: line ids, in the order of every Lines array
PROPRIOCEPTIVE, VESTIBULAR, VISUAL, FORCE, TRANSMISSION = range(5)
#: the sensory pathways, by line id
PATHWAYS = ("proprioceptive", "vestibular", "visual", "force")
N_LINES = len(PATHWAYS) + 1

Lines = namedtuple("Lines", ("ticks", "width", "offset", "head", "buf"))


@jit
def line_exchange(lines, b, p, x, out):
    """Store sample x (width[p],) in line p of simulation b and write into ``out`` the sample
    stored ``ticks[p]`` exchanges ago (ticks[p] = 0: x itself)."""
    n = lines.ticks[p]
    w = lines.width[p]
    if n == 0:
        for i in range(w):
            out[i] = x[i]
        return
    h = lines.head[b, p]
    o = lines.offset[p] + h * w
    row = lines.buf[b]
    for i in range(w):
        out[i] = row[o + i]
        row[o + i] = x[i]
    lines.head[b, p] = (h + 1) % n


@jit
def line_fill(lines, b, p, x):
    """Every pending sample of line p of simulation b becomes x (width[p],) (the pre-fill)."""
    w = lines.width[p]
    row = lines.buf[b]
    for s in range(max(lines.ticks[p], 1)):
        o = lines.offset[p] + s * w
        for i in range(w):
            row[o + i] = x[i]
    lines.head[b, p] = 0


class DelaySchedule:
    """The delays of one controller (see the module docstring): each pathway registers its own,
    in s; ``lead`` and the compiled :class:`Lines` follow from them.

        sch = DelaySchedule(period=0.001, tau_trans=DEFAULT_DELAY)   # stance_sim.schema.controller_params
        sch.register("proprioceptive", DEFAULT_DELAY)
        sch.register("vestibular", 0.05, used=False)     # registered, no gains: not sensed
        sch.lead                                         # 80 ticks
        sch.lines(n_sims=1, n_muscles=70, stream=True)   # rings of n_p − d ticks, no τ_trans ring
    """

    def __init__(self, period: float, tau_trans: float) -> None:
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"DelaySchedule: period must be a positive number of seconds, got {period!r}")
        self.period = float(period)
        self.n_trans = self._ticks("tau_trans", tau_trans)
        self._ticks_of: dict[str, int] = {}
        self._used: dict[str, bool] = {}

    def _ticks(self, name: str, delay: float) -> int:
        if isinstance(delay, bool) or not (np.isfinite(delay) and delay >= 0):
            raise ValueError(f"{name}: delay must be a finite number of seconds >= 0, got {delay!r}")
        return to_ticks(float(delay), self.period) if delay > 0 else 0

    def register(self, pathway: str, delay: float, used: bool = True) -> "DelaySchedule":
        """Give ``pathway`` (one of :data:`PATHWAYS`) its sensory delay (s, a multiple of the
        period); ``used`` False: registered but not sensed (no gains), so it sets no lead."""
        if pathway not in PATHWAYS:
            raise ValueError(f"DelaySchedule: unknown pathway {pathway!r} (known: {PATHWAYS})")
        self._ticks_of[pathway] = self._ticks(f"{pathway} delay", delay)
        self._used[pathway] = bool(used)
        return self

    def ticks(self, pathway: str) -> int:
        """n_p of a registered pathway (0 for one never registered)."""
        return self._ticks_of.get(pathway, 0)

    def used(self, pathway: str) -> bool:
        return self._used.get(pathway, False)

    @property
    def sensory_lead(self) -> int:
        """d: the shortest sensory delay (ticks) of the pathways in use."""
        used = [n for p, n in self._ticks_of.items() if self._used[p]]
        if not used:
            raise ValueError("DelaySchedule: no pathway in use (register 'proprioceptive')")
        return min(used)

    @property
    def lead(self) -> int:
        """Ticks between a sensing and the earliest excitation it can decide: n_trans + d."""
        return self.n_trans + self.sensory_lead

    @property
    def total_ticks(self) -> int:
        """n_fb + n_trans: from a proprioceptive sensing to the excitation computed from it acting."""
        return self.ticks("proprioceptive") + self.n_trans

    def source_tick(self, pathway: str, k: int) -> int:
        """The rule: the tick whose sample of ``pathway`` the excitation acting at tick k uses
        (negative: the pre-fill value)."""
        return int(k) - self.n_trans - self.ticks(pathway)

    def held_ticks(self, line: int, stream: bool = False) -> int:
        """Ticks line ``line`` (a line id) holds in direct mode or streamed."""
        if line == TRANSMISSION:
            return 0 if stream else self.n_trans
        p = PATHWAYS[line]
        if not self.used(p):
            return 0
        return self.ticks(p) - (self.sensory_lead if stream else 0)

    def lines(self, n_sims: int, n_muscles: int, stream: bool = False) -> Lines:
        """Fresh compiled :class:`Lines` (zero-filled: pre-fill them) for B simulations of M muscles."""
        M = int(n_muscles)
        width = np.array([2 * M, 2, 2, M, M], dtype=np.int64)
        held = np.array([self.held_ticks(p, stream) for p in range(N_LINES)], dtype=np.int64)
        size = np.maximum(held, 1) * width
        offset = np.concatenate([[0], np.cumsum(size)[:-1]]).astype(np.int64)
        return Lines(held, width, offset, np.zeros((int(n_sims), N_LINES), dtype=np.int64),
                     np.zeros((int(n_sims), int(size.sum()))))
