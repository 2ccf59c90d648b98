"""Seeded noise keyed on (seed, tick, stream, muscle): the same numbers in any process, any order.

Every noise sample is a pure function of its key, drawn from a counter-based generator
(SplitMix64 mixing of the key, Box–Muller for the Gaussian), so direct-mode episodes, the plant
node and the controller node draw bit-identical noise for the same tick without sharing a
generator. A channel is white (``cutoff_hz = 0``) or coloured: a first-order low-pass of the
white samples, y_k = a·y_{k−1} + √(1 − a²)·w_k with a = exp(−2π·f_c·Δt), which keeps the SD of the
white noise (the filter starts stationary: y_0 = w_0).

  from stance_sim.physics.noise import NoiseChannel, noise_row
  ch = NoiseChannel(sd=0.01, cutoff_hz=5.0)          # SD in the channel's units (see its user)
  a, b = ch.filter_coefficients(period=0.001)
  state = np.zeros(70); out = np.empty(70)
  noise_row(seed, tick, STREAM_MOTOR, a, b, state, out)   # call once per tick, ticks in order

Streams: ``STREAM_LENGTH`` and ``STREAM_VELOCITY`` (sensory noise on L and L̇, the controller),
``STREAM_MOTOR`` (motor noise on the excitation, the plant), ``STREAM_VESTIBULAR`` and
``STREAM_VISUAL`` (the controller's vestibular and visual channels). Units are those of the caller.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stance_sim.errors import UserInputError
from .kernels import jit

STREAM_LENGTH, STREAM_VELOCITY, STREAM_MOTOR = 0, 1, 2
#: vestibular (HAT pitch, index 0, and pitch rate, 1) and visual (head AP position 0, velocity 1)
STREAM_VESTIBULAR, STREAM_VISUAL = 3, 4
#: motor noise modes: additive (u + sd·n) or scaled by the signal (u·(1 + sd·n))
MOTOR_MODES = ("additive", "multiplicative")

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_TWO53 = 1.0 / 9007199254740992.0


@jit
def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@jit
def _uniform(h):
    """(0, 1) from the top 53 bits of h."""
    return (np.float64(h >> np.uint64(11)) + 0.5) * _TWO53


@jit
def gaussian(seed, tick, stream, index):
    """N(0, 1) sample of the key (seed, tick, stream, index) (all non-negative integers)."""
    z = _mix(np.uint64(seed) * _GOLDEN + np.uint64(1))
    z = _mix(z ^ (np.uint64(tick) * _GOLDEN))
    z = _mix(z ^ (np.uint64(stream * 1048576 + index) * _M1))
    u1 = _uniform(z)
    u2 = _uniform(_mix(z ^ _GOLDEN))
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@jit
def noise_row(seed, tick, stream, a, b, state, out):
    """One tick of a channel for indices 0…len(out)−1: coloured by (a, b) through ``state``
    (updated in place), unit SD; written to ``out``. Tick 0 starts the filter stationary."""
    for i in range(out.shape[0]):
        w = gaussian(seed, tick, stream, i)
        if tick == 0:
            state[i] = w
        else:
            state[i] = a * state[i] + b * w
        out[i] = state[i]


@dataclass(frozen=True)
class NoiseChannel:
    """One noise channel: SD (in the units its user states) and low-pass cut-off (Hz, 0 = white)."""

    sd: float = 0.0
    cutoff_hz: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.sd) and self.sd >= 0.0):
            raise UserInputError(f"noise SD must be a finite number >= 0, got {self.sd!r}")
        if not (math.isfinite(self.cutoff_hz) and self.cutoff_hz >= 0.0):
            raise UserInputError(f"noise cut-off must be a finite frequency >= 0 Hz (0 = white), got {self.cutoff_hz!r}")

    @property
    def active(self) -> bool:
        return self.sd > 0.0

    def filter_coefficients(self, period: float) -> tuple[float, float]:
        """(a, b) of the low-pass at ``period`` s per sample; (0, 1) for white noise."""
        if self.cutoff_hz <= 0.0:
            return 0.0, 1.0
        a = math.exp(-2.0 * math.pi * self.cutoff_hz * period)
        return a, math.sqrt(1.0 - a * a)

    def packed(self, period: float) -> np.ndarray:
        """[sd, a, b] for compiled code."""
        a, b = self.filter_coefficients(period)
        return np.array([self.sd, a, b])


def check_seed(seed) -> int:
    """A noise seed as a non-negative int below 2^63 (ValueError otherwise)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 2 ** 63:
        raise UserInputError(f"noise seed must be an integer in [0, 2^63), got {seed!r}")
    return int(seed)
