"""Vestibular and visual feedback channels of the controller, beside the paper's proprioception.

Each channel senses two signals of the plant (:mod:`stance_sim.physics.sensors`), delays them by its own
sensory delay, and drives every muscle group through its own 18 gains (the names of the
proprioceptive law, ``kp_<group>`` on the signal, ``kd_<group>`` on its rate). The drive is added
to the proprioceptive excitation before the clip, and the sum passes the common τ_trans line:

  vestibular  HAT pitch θ (rad, + forward lean) and its rate θ̇ (rad/s)      gains 1/rad, s/rad
  visual      head AP position x (m, + anterior, room frame) and velocity ẋ   gains 1/m, s/m

  drive_i = kp·(θ − θ_ref) + kd·θ̇  +  kp'·(x − x_ref) + kd'·ẋ      (gains of muscle i's group)

θ_ref and x_ref are the HAT pitch and head position at the objective posture (where L0 comes from:
``Plant.channel_references``). Zero gains leave the controller exactly the proprioceptive one.
Sensory noise per signal (SD in the signal's units; white, or low-pass with the controller's
``noise_cutoff_hz``) is keyed on (seed, tick, stream) like the proprioceptive noise.

Default delays, and where they come from:
- vestibular 50 ms: leg-muscle responses to galvanic vestibular stimulation start at ≈ 50–60 ms
  (Britton et al. 1993, Exp Brain Res 94:143; Fitzpatrick & Day 2004, J Appl Physiol 96:2301);
- visual 100 ms: postural muscle responses to a moving visual surround start at ≈ 100 ms
  (Nashner & Berthoz 1978, Brain Res 150:403).
For scale of the noise: van der Kooij & Peterka (2011, J Comput Neurosci 30:759) estimated
graviceptive noise about ten times the proprioceptive noise.

  from stance_controller.channels import Channel, Channels
  ch = Channels(vestibular=Channel(delay=0.05, gains={"kp_ankle_ext": 0.5, ...}))  # 18 names
  ch.active          # (True, False)
  ch.gain_array(model.groups)   # (4, 70): per-muscle gains, rows [vest p, vest d, vis p, vis d]
"""
from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from stance_sim.schema import contract as C
from stance_sim.errors import PresetError
from stance_sim.physics.noise import STREAM_VESTIBULAR, STREAM_VISUAL, NoiseChannel

from .gains import GAIN_NAMES, expand_gains, gains_to_array

#: the two channels, in the order of every (…, 2) / (4, M) array
CHANNEL_NAMES = C.CHANNEL_NAMES
#: the two signals of each channel and their units
SIGNALS = C.CHANNEL_SIGNALS
UNITS = {"vestibular": ("rad", "rad/s"), "visual": ("m", "m/s")}
#: units of each channel's kp and kd gains
GAIN_UNITS = {"vestibular": ("1/rad", "s/rad"), "visual": ("1/m", "s/m")}
#: sensory delay of each channel by default (s; see the module docstring for the sources)
DEFAULT_DELAYS = C.CHANNEL_DELAYS
#: noise streams (stance_sim.physics.noise) of the two channels
STREAMS = (STREAM_VESTIBULAR, STREAM_VISUAL)


@dataclass(frozen=True)
class Channel:
    """One channel: sensory delay (s), 18 group gains (GAIN_NAMES order) and the noise SD on its
    two signals (units of :data:`UNITS`)."""

    delay: float = 0.0
    gains: tuple = field(default_factory=lambda: (0.0,) * len(GAIN_NAMES))
    noise: tuple = (0.0, 0.0)

    def __post_init__(self) -> None:
        if not (np.isfinite(self.delay) and self.delay >= 0):
            raise PresetError(f"channel delay must be a finite number of seconds >= 0, got {self.delay!r}")
        g = self.gains
        arr = gains_to_array(dict(g) if isinstance(g, Mapping) else np.asarray(g, dtype=float))[0]
        object.__setattr__(self, "gains", tuple(float(v) for v in arr))
        n = tuple(float(v) for v in self.noise)
        if len(n) != 2 or not all(np.isfinite(v) and v >= 0 for v in n):
            raise PresetError(f"channel noise must be two SDs >= 0 (signal, rate), got {self.noise!r}")
        object.__setattr__(self, "noise", n)
        object.__setattr__(self, "delay", float(self.delay))

    @property
    def active(self) -> bool:
        """True when any gain is non-zero (an inactive channel is not even sensed)."""
        return any(v != 0.0 for v in self.gains)

    def gain_dict(self) -> dict[str, float]:
        return dict(zip(GAIN_NAMES, self.gains))


def _default(name: str) -> Channel:
    return Channel(delay=DEFAULT_DELAYS[name])


@dataclass(frozen=True)
class Channels:
    """The vestibular and visual channels of one controller (defaults: zero gains, default delays)."""

    vestibular: Channel = field(default_factory=lambda: _default("vestibular"))
    visual: Channel = field(default_factory=lambda: _default("visual"))

    def __iter__(self):
        return iter((self.vestibular, self.visual))

    @property
    def active(self) -> tuple[bool, bool]:
        return self.vestibular.active, self.visual.active

    @property
    def any_active(self) -> bool:
        return any(self.active)

    @property
    def delays(self) -> tuple[float, float]:
        return self.vestibular.delay, self.visual.delay

    def group_gains(self) -> np.ndarray:
        """(36,): vestibular then visual group gains (GAIN_NAMES order each)."""
        return np.concatenate([np.asarray(self.vestibular.gains), np.asarray(self.visual.gains)])

    def gain_array(self, groups) -> np.ndarray:
        """(4, M) per-muscle gains [vest p, vest d, vis p, vis d] for the model's muscle ``groups``."""
        return expand_channel_gains(self.group_gains()[None, :], groups)[0]

    @classmethod
    def from_sections(cls, sections: Mapping[str, Mapping]) -> "Channels":
        """The channels of validated preset sections (``stance_sim.schema.preset.validate_channel``),
        one per name of CHANNEL_NAMES."""
        return cls(**{name: Channel(delay=c["delay"], gains=c["gains"], noise=tuple(c["noise"][s] for s in SIGNALS[name]))
                      for name, c in ((n, sections[n]) for n in CHANNEL_NAMES)})

    @classmethod
    def from_preset(cls, preset) -> "Channels":
        """The channels of a :class:`stance_sim.schema.preset.Preset` (absent sections: zero gains)."""
        return cls.from_sections({name: preset.channel(name) for name in CHANNEL_NAMES})

    def sections(self) -> dict[str, dict]:
        """The preset sections (``vestibular``, ``visual``) of the channels (inactive ones too)."""
        return {name: {"delay": ch.delay, "gains": ch.gain_dict(), "noise": dict(zip(SIGNALS[name], ch.noise))}
                for name, ch in zip(CHANNEL_NAMES, self)}

    def config_fields(self) -> dict[str, float]:
        """The :class:`stance_controller.episode.EpisodeConfig` fields of the channels' delays and noise."""
        v, s = self.vestibular, self.visual
        return {"vestibular_delay": v.delay, "visual_delay": s.delay, "vestibular_noise": v.noise[0],
                "vestibular_rate_noise": v.noise[1], "visual_noise": s.noise[0], "visual_velocity_noise": s.noise[1]}

    def noise_channels(self, cutoff_hz: float = 0.0) -> tuple:
        """((NoiseChannel θ, NoiseChannel θ̇), (NoiseChannel x, NoiseChannel ẋ))."""
        return tuple(tuple(NoiseChannel(sd, cutoff_hz) for sd in ch.noise) for ch in self)


def expand_channel_gains(group_gains: np.ndarray, groups) -> np.ndarray:
    """(B, 4, M) per-muscle channel gains from (B, 36) group gains (vestibular 18, visual 18, each
    in GAIN_NAMES order) and the model's per-muscle group names (M,)."""
    g = np.atleast_2d(np.asarray(group_gains, dtype=float))
    n = len(GAIN_NAMES)
    if g.shape[1] != 2 * n:
        raise PresetError(f"channel gains: expected (B, {2 * n}) (vestibular then visual), got {g.shape}")
    vp, vd = expand_gains(g[:, :n], groups)
    sp, sd = expand_gains(g[:, n:], groups)
    return np.ascontiguousarray(np.stack([vp, vd, sp, sd], axis=1))


def channel_use(gains: np.ndarray) -> np.ndarray:
    """(B, 2) int flags: which rows of per-muscle channel gains (B, 4, M) use the vestibular
    (rows 0–1) and the visual (rows 2–3) channel at all."""
    g = np.asarray(gains)
    return np.ascontiguousarray(np.stack([(g[:, 0:2] != 0).any(axis=(1, 2)), (g[:, 2:4] != 0).any(axis=(1, 2))],
                                         axis=1).astype(np.int64))


def noise_parameters(noise: tuple, period: float) -> np.ndarray:
    """(2, 4) [sd_p, sd_d, a, b] per channel for compiled code, from
    ((NoiseChannel, NoiseChannel) vestibular, (…) visual); both signals share the low-pass."""
    out = np.zeros((2, 4))
    for c, (p, d) in enumerate(noise):
        a, b = p.filter_coefficients(period)
        out[c] = (p.sd, d.sd, a, b)
    return out


def channel_inputs(sensing) -> np.ndarray:
    """(B, 4) channel inputs (θ rad, θ̇ rad/s, x m, ẋ m/s) of a :class:`stance_sim.physics.plant.Sensing`:
    :func:`stance_sim.physics.sensors.vestibular_inputs` of its IMU row and the head's AP position and
    velocity — the numbers direct-mode episodes compute inside their compiled loop."""
    from stance_sim.physics.sensors import vestibular_inputs

    q = np.ascontiguousarray(sensing.imu_orientation, dtype=float)
    w = np.ascontiguousarray(sensing.imu_angular_velocity, dtype=float)
    out = np.empty((q.shape[0], 4))
    for b in range(q.shape[0]):
        out[b, 0], out[b, 1] = vestibular_inputs(q[b], w[b])
    out[:, 2] = sensing.head_position[:, 0]
    out[:, 3] = sensing.head_velocity[:, 0]
    return out
