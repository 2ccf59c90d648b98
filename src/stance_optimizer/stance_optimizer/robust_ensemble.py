"""The ensemble of a robust design: its conditions, their EpisodeConfigs and the cost aggregation.

A condition is one episode configuration a candidate must stand: muscle strength s (every F0 × s),
an extra loop delay (s, added to the seed preset's τ_trans; the channels share τ_trans, so it acts
on them too) and a noise seed (None: every noise source off). A noisy condition takes the noise of
the ensemble's :class:`NoiseProfile` (sensory, motor and channel SDs, white or low-passed).

Per condition c the shortfall is s_c = (T − T_fail)/T ∈ [0, 1]; the candidate's survival cost
aggregates the C shortfalls: ``mean+worst`` = 0.5·mean + 0.5·max, ``cvar:α`` = the mean of the
worst ⌈α·C⌉ of them (α ∈ (0, 1]).
"""
from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from stance_sim.schema.contract import CHANNEL_DELAYS
from stance_sim.schema.controller_params import DEFAULT_DELAY


@dataclasses.dataclass(frozen=True)
class Condition:
    """One ensemble cell: F0 × ``strength``, τ_trans + ``extra_delay`` (s), noise ``seed`` (None: off)."""

    strength: float = 1.0
    extra_delay: float = 0.0
    seed: int | None = None

    def __post_init__(self) -> None:
        if not (self.strength > 0 and math.isfinite(self.strength)):
            raise ValueError(f"condition strength must be > 0 (factor on F0), got {self.strength}")
        if not (self.extra_delay >= 0 and math.isfinite(self.extra_delay)):
            raise ValueError(f"condition extra delay must be >= 0 s, got {self.extra_delay}")
        if self.seed is not None and (isinstance(self.seed, bool) or int(self.seed) < 0):
            raise ValueError(f"condition noise seed must be an integer >= 0 or None, got {self.seed!r}")

    @property
    def key(self) -> str:
        """A stable name: ``F0.90_d10ms`` (noise-free) or ``F0.90_d10ms_s1`` (noise seed 1)."""
        base = f"F{self.strength:.2f}_d{1e3 * self.extra_delay:g}ms"
        return base if self.seed is None else f"{base}_s{self.seed}"

    @property
    def nominal(self) -> bool:
        """Full strength, no extra delay, no noise: the design point."""
        return self.strength == 1.0 and self.extra_delay == 0.0 and self.seed is None


def parse_condition(text: str) -> Condition:
    """``'0.8:20'`` → Condition(0.8, 0.020) (strength : extra delay in ms); ``'0.8:20:3'`` adds noise seed 3."""
    parts = str(text).split(":")
    if len(parts) not in (2, 3):
        raise ValueError(f"condition {text!r}: expected STRENGTH:EXTRA_DELAY_MS[:NOISE_SEED], e.g. 0.8:20")
    try:
        s, d = float(parts[0]), float(parts[1])
        seed = int(parts[2]) if len(parts) == 3 else None
    except ValueError:
        raise ValueError(f"condition {text!r}: expected numbers STRENGTH:EXTRA_DELAY_MS[:NOISE_SEED]") from None
    return Condition(s, round(d / 1e3, 6), seed)


def product_conditions(strengths: Sequence[float], extra_delays_ms: Sequence[float],
                       seeds: int = 0) -> tuple[Condition, ...]:
    """Every strength × extra delay (ms) cell, noise-free (``seeds`` = 0) or with noise seeds 1 … seeds."""
    if int(seeds) < 0:
        raise ValueError(f"seeds must be >= 0 (0 = noise-free), got {seeds}")
    seed_list: list[int | None] = [None] if int(seeds) == 0 else list(range(1, int(seeds) + 1))
    return tuple(Condition(float(s), round(float(d) / 1e3, 6), k)
                 for s, d, k in itertools.product(strengths, extra_delays_ms, seed_list))


#: the five corners of the F0 × {1.0, 0.9, 0.8} × τ_trans + {0, 10, 20} ms square (short stages)
CORNERS = tuple(parse_condition(c) for c in ("1.0:0", "0.8:0", "1.0:20", "0.8:20", "0.9:10"))
#: all nine cells of that square (the last stage and the validation)
NINE_CELLS = product_conditions((1.0, 0.9, 0.8), (0.0, 10.0, 20.0))


@dataclasses.dataclass(frozen=True)
class NoiseProfile:
    """Noise SDs of a noisy condition (EpisodeConfig field names and units; 0 = off)."""

    sensory_noise: float = 0.0           # × L0 on L
    sensory_velocity_noise: float = 0.0  # × V_max on L̇
    motor_noise: float = 0.0             # excitation units
    motor_noise_mode: str = "additive"
    noise_cutoff_hz: float = 0.0         # 0 = white
    vestibular_noise: float = 0.0        # rad
    vestibular_rate_noise: float = 0.0   # rad/s
    visual_noise: float = 0.0            # m
    visual_velocity_noise: float = 0.0   # m/s

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name != "motor_noise_mode" and not (v >= 0 and math.isfinite(v)):
                raise ValueError(f"noise {f.name} must be a finite number >= 0, got {v}")

    @property
    def any(self) -> bool:
        return any(getattr(self, f.name) for f in dataclasses.fields(self)
                   if f.name not in ("motor_noise_mode", "noise_cutoff_hz"))

    def fields(self, noisy: bool) -> dict[str, Any]:
        """EpisodeConfig noise fields: these SDs (``noisy``) or all zero."""
        d = dataclasses.asdict(self)
        if not noisy:
            d = {k: (v if k == "motor_noise_mode" else 0.0) for k, v in d.items()}
        return d


@dataclasses.dataclass(frozen=True)
class Timing:
    """The seed preset's loop delays (s) and its channels' sensory delays (s)."""

    tau_fb: float = DEFAULT_DELAY
    tau_trans: float = DEFAULT_DELAY
    vestibular_delay: float = CHANNEL_DELAYS["vestibular"]
    visual_delay: float = CHANNEL_DELAYS["visual"]


def condition_config(cond: Condition, duration: float, timing: Timing, noise: NoiseProfile,
                     pathway_fields: dict[str, float] | None = None) -> Any:
    """EpisodeConfig of one condition over ``duration`` s (mean activation over the second half);
    ``pathway_fields`` the pathway EpisodeConfig fields (force_delay, integral_limit, command_tau)."""
    from stance_controller.episode import EpisodeConfig
    # rounded to the microsecond so 0.04 + 0.02 is the 60-tick delay it names
    tau_trans = round(float(timing.tau_trans) + cond.extra_delay, 6)
    return EpisodeConfig(duration=float(duration), activation_window=(0.5 * duration, float(duration)),
                         tau_fb=timing.tau_fb, tau_trans=tau_trans, strength=cond.strength,
                         seed=cond.seed, vestibular_delay=timing.vestibular_delay, visual_delay=timing.visual_delay,
                         **noise.fields(cond.seed is not None), **dict(pathway_fields or {}))


def parse_aggregate(text: str) -> tuple[str, float]:
    """``'mean+worst'`` → ('mean+worst', 0.5); ``'cvar:0.3'`` → ('cvar', 0.3)."""
    if text == "mean+worst":
        return "mean+worst", 0.5
    if text.startswith("cvar:"):
        try:
            a = float(text[5:])
        except ValueError:
            a = math.nan
        if not 0 < a <= 1:
            raise ValueError(f"aggregate {text!r}: cvar needs α in (0, 1], e.g. cvar:0.3")
        return "cvar", a
    raise ValueError(f"aggregate {text!r}: expected 'mean+worst' or 'cvar:ALPHA'")


def shortfall(t_fail: np.ndarray, duration: float) -> np.ndarray:
    """s = (T − T_fail)/T, clipped to [0, 1] (a stander gives 0)."""
    return np.clip((float(duration) - np.asarray(t_fail, dtype=float)) / float(duration), 0.0, 1.0)


def aggregate(short: np.ndarray, rule: str = "mean+worst") -> np.ndarray:
    """Survival cost (λ,) of the shortfalls (λ, C) by ``rule`` (:func:`parse_aggregate`)."""
    s = np.atleast_2d(np.asarray(short, dtype=float))
    kind, a = parse_aggregate(rule)
    if kind == "mean+worst":
        return 0.5 * s.mean(axis=1) + 0.5 * s.max(axis=1)
    k = max(1, int(math.ceil(a * s.shape[1] - 1e-9)))
    worst = -np.sort(-s, axis=1)[:, :k]
    return worst.mean(axis=1)
