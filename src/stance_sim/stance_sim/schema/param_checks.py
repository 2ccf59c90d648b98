"""Field checks of controller parameters: each returns the value as a float (or mapping of floats)
or raises :class:`stance_sim.errors.PresetError` naming the field (``gains.kp_hip_ext: …``).

One definition per check, used by :mod:`stance_sim.schema.controller_params` (the parameter set) and
:mod:`stance_sim.schema.preset` (the YAML file around it). Units: s, rad, dimensionless gains/excitations.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from stance_sim.schema.contract import CHANNEL_DELAYS, CHANNEL_SIGNALS, GAIN_NAMES
from stance_sim.errors import PresetError
from stance_sim.physics.timing import ticks

#: Joint coordinates of a posture, in ``stance_sim.physics.model.JOINT_NAMES`` order (paper q1..q7).
JOINT_NAMES: tuple[str, ...] = (
    "lumbar_extension", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
    "hip_flexion_l", "knee_angle_l", "ankle_angle_l",
)
#: left/right muscle pairs of the model (one u_ff value each)
N_PAIRS = 35
#: the optional noise section: its keys and defaults (units: fractions of L0 and V_max for the
#: sensory channels, excitation units for the motor channel, Hz; docs in models/presets/SCHEMA.md)
NOISE_DEFAULTS = {"seed": 0, "sensory_noise": 0.0, "sensory_velocity_noise": 0.0, "motor_noise": 0.0,
                  "motor_noise_mode": "additive", "noise_cutoff_hz": 0.0}


def _number(value: Any, where: str) -> float:
    """A finite float from an int/float (bools and strings are refused, with a YAML hint)."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        hint = ""
        if isinstance(value, str):
            try:
                float(value)
                hint = " (YAML 1.1 reads exponents without a dot, e.g. 4e-2, as text: write 4.0e-2)"
            except ValueError:
                pass
        raise PresetError(f"{where}: expected a number, got {value!r}{hint}")
    v = float(value)
    if not math.isfinite(v):
        raise PresetError(f"{where}: value must be finite, got {value!r}")
    return v


def _mapping(value: Any, where: str) -> Mapping:
    if not isinstance(value, Mapping):
        raise PresetError(f"{where}: expected a mapping, got {type(value).__name__}")
    return value


def _named_values(mapping: Any, names: Sequence[str] | None, count: int, where: str) -> dict[str, float]:
    m = _mapping(mapping, where)
    bad_keys = [k for k in m if not isinstance(k, str)]
    if bad_keys:
        raise PresetError(f"{where}: names must be strings, got {bad_keys!r}")
    if names is not None:
        unknown = [k for k in m if k not in names]
        missing = [n for n in names if n not in m]
        if unknown:
            raise PresetError(f"{where}: unknown names {unknown}")
        if missing:
            raise PresetError(f"{where}: missing names {missing}")
    if len(m) != count:
        raise PresetError(f"{where}: expected {count} values, got {len(m)}")
    order = list(names) if names is not None else list(m)
    return {k: _number(m[k], f"{where}.{k}") for k in order}


def validate_gains(mapping: Mapping[str, Any]) -> dict[str, float]:
    """The 18 feedback gains as floats in GAIN_NAMES order; PresetError on wrong names/values."""
    return _named_values(mapping, GAIN_NAMES, len(GAIN_NAMES), "gains")


def validate_uff(mapping: Mapping[str, Any], pair_names: Sequence[str] | None = None) -> dict[str, float]:
    """The 35 u_ff values (excitations in [0, 1]) as floats, in ``pair_names`` order when given.

    ``pair_names`` is the model's ``StanceModel.pair_names``; without it only count and values
    are checked.
    """
    if pair_names is not None and len(pair_names) != N_PAIRS:
        raise PresetError(f"u_ff: the model gives {len(pair_names)} pair names, expected {N_PAIRS}")
    out = _named_values(mapping, pair_names, N_PAIRS, "u_ff")
    for k, v in out.items():
        if not 0.0 <= v <= 1.0:
            raise PresetError(f"u_ff.{k}: an excitation must lie in [0, 1], got {v!r}")
    return out


def _delay(value: Any, where: str, period: float | None) -> float:
    """A delay in s: finite, ≥ 0 and, when ``period`` (s) is given, a multiple of it."""
    v = _number(value, where)
    if v < 0:
        raise PresetError(f"{where}: a delay must be ≥ 0 s, got {v!r}")
    if period is not None:
        try:
            ticks(v, period)
        except ValueError as exc:
            raise PresetError(f"{where}: {v!r} s is not a multiple of the control period "
                              f"{period!r} s ({exc})") from None
    return v


def validate_delays(tau_fb: Any, tau_trans: Any, period: float | None = None) -> tuple[float, float]:
    """(tau_fb, tau_trans) in s; each finite, ≥ 0 and, when ``period`` (s) is given, a multiple of it."""
    return _delay(tau_fb, "delays.tau_fb", period), _delay(tau_trans, "delays.tau_trans", period)


def validate_posture(mapping: Any, where: str = "posture") -> dict[str, float]:
    """Seven joint angles in rad (JOINT_NAMES order); |q| > π is refused (degrees by mistake?)."""
    out = _named_values(mapping, JOINT_NAMES, len(JOINT_NAMES), where)
    for k, v in out.items():
        if abs(v) > math.pi:
            raise PresetError(f"{where}.{k}: {v!r} rad is outside [−π, π] (angles are in radians)")
    return out


def channel_defaults(name: str) -> dict[str, Any]:
    """A channel section with zero gains, the default delay and no noise."""
    return {"delay": CHANNEL_DELAYS[name], "gains": {g: 0.0 for g in GAIN_NAMES},
            "noise": {s: 0.0 for s in CHANNEL_SIGNALS[name]}}


def validate_channel(name: str, section: Any, period: float | None = None) -> dict[str, Any]:
    """A ``vestibular`` or ``visual`` section: ``delay`` (s, ≥ 0, default of CHANNEL_DELAYS),
    ``gains`` (the 18 GAIN_NAMES; kp on the signal, kd on its rate; default 0) and ``noise``
    (SD per signal of CHANNEL_SIGNALS; default 0). PresetError naming a bad field."""
    m = _mapping(section, name)
    unknown = [k for k in m if k not in ("delay", "gains", "noise")]
    if unknown:
        raise PresetError(f"{name}: unknown fields {unknown} (allowed: delay, gains, noise)")
    out = channel_defaults(name)
    if m.get("delay") is not None:
        out["delay"] = _delay(m["delay"], f"{name}.delay", period)
    if m.get("gains") is not None:
        g = _named_values(m["gains"], GAIN_NAMES, len(GAIN_NAMES), f"{name}.gains")
        out["gains"] = g
    if m.get("noise") is not None:
        n = _mapping(m["noise"], f"{name}.noise")
        bad = [k for k in n if k not in CHANNEL_SIGNALS[name]]
        if bad:
            raise PresetError(f"{name}.noise: unknown signals {bad} (allowed: {list(CHANNEL_SIGNALS[name])})")
        for k, v in n.items():
            x = _number(v, f"{name}.noise.{k}")
            if x < 0:
                raise PresetError(f"{name}.noise.{k}: an SD must be ≥ 0, got {x!r}")
            out["noise"][k] = x
    return out


def validate_noise(section: Any) -> dict[str, Any]:
    """The noise section with every key of NOISE_DEFAULTS (PresetError naming a bad field)."""
    m = _mapping(section, "noise")
    unknown = [k for k in m if k not in NOISE_DEFAULTS]
    if unknown:
        raise PresetError(f"noise: unknown fields {unknown} (allowed: {list(NOISE_DEFAULTS)})")
    out = dict(NOISE_DEFAULTS)
    out.update(m)
    seed = out["seed"]
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2 ** 63:
        raise PresetError(f"noise.seed: an integer in [0, 2^63), got {seed!r}")
    for k in ("sensory_noise", "sensory_velocity_noise", "motor_noise", "noise_cutoff_hz"):
        v = _number(out[k], f"noise.{k}")
        if v < 0:
            raise PresetError(f"noise.{k}: must be ≥ 0, got {v!r}")
        out[k] = v
    if out["motor_noise_mode"] not in ("additive", "multiplicative"):
        raise PresetError(f"noise.motor_noise_mode: 'additive' or 'multiplicative', got {out['motor_noise_mode']!r}")
    return out


def check_at_least(value: Any, where: str, lo: float, *, strict: bool = False) -> float:
    """A finite float ≥ ``lo`` (> ``lo`` with ``strict``); PresetError naming ``where``."""
    v = _number(value, where)
    if v < lo or (strict and v == lo):
        raise PresetError(f"{where}: must be {'>' if strict else '>='} {lo:g}, got {v!r}")
    return v


def check_seed(value: Any, where: str) -> int:
    """A noise seed: an integer in [0, 2^63); PresetError naming ``where``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 0 <= int(value) < 2 ** 63:
        raise PresetError(f"{where}: an integer in [0, 2^63), got {value!r}")
    return int(value)


def check_period(value: Any, where: str = "control_period") -> float:
    """A control period in s: > 0 and a whole number of nanoseconds."""
    v = _number(value, where)
    ns = round(v * 1e9)
    if ns <= 0 or abs(ns - v * 1e9) > 1e-3:
        raise PresetError(f"{where}: must be a positive whole number of nanoseconds in s, got {value!r}")
    return v


def check_named(mapping: Any, names: Sequence[str], where: str) -> dict[str, float]:
    """Exactly ``names`` → finite floats, in ``names`` order (PresetError naming a bad one)."""
    return _named_values(mapping, names, len(names), where)


def check_named_or_zero(mapping: Any, names: Sequence[str], where: str) -> dict[str, float]:
    """Any of ``names`` → finite floats, in ``names`` order, a missing name 0.0 (PresetError naming
    an unknown or bad one): the optional pathways' group gains."""
    m = _mapping(mapping, where)
    unknown = [k for k in m if k not in names]
    if unknown:
        raise PresetError(f"{where}: unknown names {unknown} (allowed: {list(names)})")
    return {n: _number(m[n], f"{where}.{n}") if n in m else 0.0 for n in names}
