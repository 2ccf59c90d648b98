"""One neural-controller parameter set, validated once, with named converters to every shape it takes.

:class:`ControllerParams` holds every field of the delayed neural controller (SI units): the 35
feed-forward excitations per left/right pair (u_ff, dimensionless), the 18 group gains
(``GAIN_NAMES``), the delays ``tau_fb`` / ``tau_trans`` and ``control_period`` (s), the objective
posture (rad, ``JOINT_NAMES``), the proprioceptive noise, the vestibular and visual channels and the
three optional pathways (force feedback, integral, command filter; off by default, and off gives
exactly the controller without them). Building one validates it: a bad value raises
:class:`stance_sim.errors.PresetError` naming the field (``gains.kp_hip_ext: …``).

Field names are the controller node's flat ROS parameter names (``u_ff.<pair>``,
``gains.<name>``, ``objective_posture.<joint>``, ``tau_fb``, ``noise_seed``, ``vestibular.delay``,
``force_feedback.gains.kf_hip_ext``, ``integral.limit``, ``command_filter.tau``, …). Converters::

    p = from_preset(doc, pair_names)        # YAML document → params (errors name the file's fields)
    doc = to_preset(p, base=doc)             # params → YAML document (base: the plant's sections)
    p = from_ros(values, pair_names); to_ros(p)        # the node's flat parameter dict
    spec_fields, config_fields = to_episode(p, model)  # EpisodeSpec row + EpisodeConfig fields

(the optimizer's row/header and graph-job converters live with their layouts, in
``stance_optimizer.kernels`` and ``stance_optimizer.graph_backend``).
"""
from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from stance_sim.schema.contract import (CHANNEL_DELAYS, CHANNEL_NAMES, CHANNEL_SIGNALS, FORCE_GAIN_NAMES, GAIN_GROUPS,
                                 GAIN_NAMES, INTEGRAL_GAIN_NAMES, PATHWAY_NAMES)
from stance_sim.errors import PresetError
from stance_sim.schema.param_checks import (JOINT_NAMES, N_PAIRS, _delay, _mapping, check_at_least, check_named,
                                     check_named_or_zero,
                                     check_period, check_seed, validate_channel, validate_gains, validate_posture,
                                     validate_uff)

#: default sensory (tau_fb), transmission (tau_trans) and force-feedback delay (s)
DEFAULT_DELAY = 0.04
#: default control period (s)
DEFAULT_CONTROL_PERIOD = 0.001
#: default bound on the integral term |I| (activation units)
DEFAULT_INTEGRAL_LIMIT = 0.2
#: default time constant of the command filter (s; 0 = none)
DEFAULT_COMMAND_TAU = 0.0


def _zeros(names: Sequence[str]) -> dict[str, float]:
    return {n: 0.0 for n in names}


def _set(obj: Any, name: str, value: Any) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class ChannelParams:
    """A vestibular or visual channel: sensory delay (s), 18 signed gains, noise SD per signal."""

    name: str
    delay: float | None = None
    gains: Mapping[str, float] = field(default_factory=lambda: _zeros(GAIN_NAMES))
    noise: Mapping[str, float] | None = None

    def __post_init__(self) -> None:
        if self.name not in CHANNEL_NAMES:
            raise PresetError(f"channel: {self.name!r} is not one of {CHANNEL_NAMES}")
        sec = {"delay": self.delay, "gains": self.gains, "noise": self.noise}
        out = validate_channel(self.name, {k: v for k, v in sec.items() if v is not None})
        for k, v in out.items():
            _set(self, k, v)

    @property
    def active(self) -> bool:
        """True when a gain is non-zero (an inactive channel is not sensed)."""
        return any(v != 0.0 for v in self.gains.values())

    def section(self) -> dict[str, Any]:
        """The preset section (``delay``, ``gains``, ``noise``)."""
        return {"delay": self.delay, "gains": dict(self.gains), "noise": dict(self.noise)}


@dataclass(frozen=True)
class ForceFeedbackParams:
    """Golgi tendon-organ feedback: its sensory delay (s) and 9 signed group gains kf."""

    delay: float = DEFAULT_DELAY
    gains: Mapping[str, float] = field(default_factory=lambda: _zeros(FORCE_GAIN_NAMES))

    def __post_init__(self) -> None:
        _set(self, "delay", _delay(self.delay, "force_feedback.delay", None))
        _set(self, "gains", check_named_or_zero(self.gains, FORCE_GAIN_NAMES, "force_feedback.gains"))

    @property
    def active(self) -> bool:
        return any(v != 0.0 for v in self.gains.values())

    def section(self) -> dict[str, Any]:
        return {"delay": self.delay, "gains": dict(self.gains)}


@dataclass(frozen=True)
class IntegralParams:
    """Slow integral of the delayed length error: 9 signed group gains ki (1/s) and |I| ≤ limit."""

    gains: Mapping[str, float] = field(default_factory=lambda: _zeros(INTEGRAL_GAIN_NAMES))
    limit: float = DEFAULT_INTEGRAL_LIMIT

    def __post_init__(self) -> None:
        _set(self, "gains", check_named_or_zero(self.gains, INTEGRAL_GAIN_NAMES, "integral.gains"))
        _set(self, "limit", check_at_least(self.limit, "integral.limit", 0.0, strict=True))

    @property
    def active(self) -> bool:
        return any(v != 0.0 for v in self.gains.values())

    def section(self) -> dict[str, Any]:
        return {"gains": dict(self.gains), "limit": self.limit}


@dataclass(frozen=True)
class CommandFilterParams:
    """First-order low-pass on the computed excitation: time constant tau (s; 0 = none)."""

    tau: float = DEFAULT_COMMAND_TAU

    def __post_init__(self) -> None:
        _set(self, "tau", check_at_least(self.tau, "command_filter.tau", 0.0))

    @property
    def active(self) -> bool:
        return self.tau != 0.0

    def section(self) -> dict[str, Any]:
        return {"tau": self.tau}


@dataclass(frozen=True)
class ControllerParams:
    """Every parameter of the neural controller, validated on construction (see the module docstring).

    ``u_ff`` maps the model's 35 pair names to excitations in [0, 1] (None: a gains-only set,
    which cannot drive a controller); names are checked against a model by the converters that
    take ``pair_names``."""

    u_ff: Mapping[str, float] | None
    gains: Mapping[str, float]
    objective_posture: Mapping[str, float]
    tau_fb: float = DEFAULT_DELAY
    tau_trans: float = DEFAULT_DELAY
    control_period: float = DEFAULT_CONTROL_PERIOD
    #: SD of the sensed MT length (fraction of L0) and velocity (fraction of V_max)
    sensory_noise: float = 0.0
    sensory_velocity_noise: float = 0.0
    #: low-pass cut-off of every noise channel (Hz; 0 = white)
    noise_cutoff_hz: float = 0.0
    noise_seed: int = 0
    vestibular: ChannelParams = field(default_factory=lambda: ChannelParams("vestibular"))
    visual: ChannelParams = field(default_factory=lambda: ChannelParams("visual"))
    force_feedback: ForceFeedbackParams = field(default_factory=ForceFeedbackParams)
    integral: IntegralParams = field(default_factory=IntegralParams)
    command_filter: CommandFilterParams = field(default_factory=CommandFilterParams)

    def __post_init__(self) -> None:
        per = check_period(self.control_period)
        _set(self, "control_period", per)
        if self.u_ff is not None:
            _set(self, "u_ff", validate_uff(self.u_ff))
        _set(self, "gains", validate_gains(self.gains))
        _set(self, "objective_posture", validate_posture(self.objective_posture, "objective_posture"))
        for name in ("tau_fb", "tau_trans"):
            _set(self, name, _delay(getattr(self, name), name, per))
        for name in ("sensory_noise", "sensory_velocity_noise", "noise_cutoff_hz"):
            _set(self, name, check_at_least(getattr(self, name), name, 0.0))
        _set(self, "noise_seed", check_seed(self.noise_seed, "noise_seed"))
        for name, kind in (("vestibular", ChannelParams), ("visual", ChannelParams),
                           ("force_feedback", ForceFeedbackParams), ("integral", IntegralParams),
                           ("command_filter", CommandFilterParams)):
            if not isinstance(getattr(self, name), kind):
                raise PresetError(f"{name}: expected a {kind.__name__}, got {type(getattr(self, name)).__name__}")
        for name in CHANNEL_NAMES:
            ch = getattr(self, name)
            if ch.name != name:
                raise PresetError(f"{name}: holds the {ch.name!r} channel")
            _delay(ch.delay, f"{name}.delay", per)
        _delay(self.force_feedback.delay, "force_feedback.delay", per)

    @property
    def complete(self) -> bool:
        """True when the set can drive the controller (it has u_ff)."""
        return self.u_ff is not None

    @property
    def channels(self) -> tuple[ChannelParams, ChannelParams]:
        """(vestibular, visual)."""
        return self.vestibular, self.visual

    def replace(self, **changes: Any) -> "ControllerParams":
        """A copy with ``changes`` (validated again)."""
        return replace(self, **changes)

    def gains_array(self) -> np.ndarray:
        """(18,) gains in GAIN_NAMES order."""
        return np.array([self.gains[n] for n in GAIN_NAMES])

    def u_ff_array(self, pair_names: Sequence[str]) -> np.ndarray:
        """(35,) u_ff in the model's pair order."""
        return np.array([self.require_u_ff()[n] for n in validate_uff(self.require_u_ff(), pair_names)])

    def posture_array(self) -> np.ndarray:
        """(7,) objective posture in rad, JOINT_NAMES order."""
        return np.array([self.objective_posture[j] for j in JOINT_NAMES])

    def require_u_ff(self) -> Mapping[str, float]:
        if self.u_ff is None:
            raise PresetError("u_ff: this parameter set is gains-only and cannot drive the controller")
        return self.u_ff


def zero_params(pair_names: Sequence[str]) -> ControllerParams:
    """Zero u_ff, zero gains, zero objective posture; every other field at its default."""
    return ControllerParams(u_ff=_zeros(pair_names), gains=_zeros(GAIN_NAMES), objective_posture=_zeros(JOINT_NAMES))


# --- YAML preset document -------------------------------------------------------------------------

#: ControllerParams field → its path in a preset document (for error messages)
_PRESET_PATHS = {"tau_fb": "delays.tau_fb", "tau_trans": "delays.tau_trans", "objective_posture": "posture.objective",
                 "sensory_noise": "noise.sensory_noise", "sensory_velocity_noise": "noise.sensory_velocity_noise",
                 "noise_cutoff_hz": "noise.noise_cutoff_hz", "noise_seed": "noise.seed"}
#: the optional pathway sections of a preset and their keys
#: each pathway section (contract.PATHWAY_NAMES order) and its keys
PATHWAY_SECTIONS: dict[str, tuple[str, ...]] = dict(zip(PATHWAY_NAMES, (("delay", "gains"), ("gains", "limit"), ("tau",))))
_PATHWAY_TYPES = {"force_feedback": ForceFeedbackParams, "integral": IntegralParams,
                  "command_filter": CommandFilterParams}


def _preset_error(exc: PresetError) -> PresetError:
    """``exc`` with its leading field renamed to the preset document's path."""
    msg = str(exc)
    for name, path in _PRESET_PATHS.items():
        if msg.startswith(name + ":") or msg.startswith(name + "."):
            return PresetError(path + msg[len(name):])
    return exc


def pathway_section(name: str, section: Any) -> Any:
    """A ForceFeedbackParams / IntegralParams / CommandFilterParams from its preset section
    (missing keys take the defaults; unknown keys are refused)."""
    m = _mapping(section, name)
    unknown = [k for k in m if k not in PATHWAY_SECTIONS[name]]
    if unknown:
        raise PresetError(f"{name}: unknown fields {unknown} (allowed: {', '.join(PATHWAY_SECTIONS[name])})")
    return _PATHWAY_TYPES[name](**{k: v for k, v in m.items() if v is not None})


def from_sections(doc: Mapping[str, Any], pair_names: Sequence[str] | None = None,
                  period: float | None = None) -> ControllerParams:
    """ControllerParams from the controller sections of a preset document whose structure is checked
    (``stance_sim.schema.preset.validate``); errors name the document's fields. ``period`` (s): the control
    period (default DEFAULT_CONTROL_PERIOD) the delays must be multiples of."""
    try:
        u_ff = validate_uff(doc["u_ff"], pair_names) if doc.get("u_ff") is not None else None
        noise = doc.get("noise") or {}
        kw: dict[str, Any] = {k: noise[k] for k in ("sensory_noise", "sensory_velocity_noise", "noise_cutoff_hz")
                              if k in noise}
        if "seed" in noise:
            kw["noise_seed"] = noise["seed"]
        for name in CHANNEL_NAMES:
            if doc.get(name) is not None:
                sec = validate_channel(name, doc[name])
                kw[name] = ChannelParams(name, **sec)
        for name in PATHWAY_SECTIONS:
            if doc.get(name) is not None:
                kw[name] = pathway_section(name, doc[name])
        return ControllerParams(u_ff=u_ff, gains=doc["gains"], objective_posture=doc["posture"]["objective"],
                                tau_fb=doc["delays"]["tau_fb"], tau_trans=doc["delays"]["tau_trans"],
                                control_period=DEFAULT_CONTROL_PERIOD if period is None else period, **kw)
    except PresetError as exc:
        raise _preset_error(exc) from None


def from_preset(doc: Any, pair_names: Sequence[str] | None = None, period: float | None = None) -> ControllerParams:
    """ControllerParams of a parsed preset YAML document (the whole document is checked, as a file is)."""
    from stance_sim.schema.preset import validate  # noqa: PLC0415 - the file module builds on this one

    return validate(doc, pair_names=pair_names, period=period).params


def to_preset(params: ControllerParams, base: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The preset document of ``params``; the sections it does not hold (name, kind, model, muscle
    set, initial posture, motor noise, provenance) come from ``base`` (default: a preset named
    ``controller`` starting at the objective posture). Optional sections are written when ``base``
    has them or they differ from their defaults."""
    base = dict(base or {})
    post = dict(params.objective_posture)
    initial = dict((base.get("posture") or {}).get("initial") or post)
    doc: dict[str, Any] = {"name": base.get("name", "controller"), "kind": "full" if params.complete else "gains_only",
                           "model": base.get("model", "stance70"), "muscle_set": base.get("muscle_set", "gait2392"),
                           "delays": {"tau_fb": params.tau_fb, "tau_trans": params.tau_trans},
                           "posture": {"initial": initial, "objective": post}}
    if params.complete:
        doc["u_ff"] = dict(params.u_ff)
    doc["gains"] = dict(params.gains)
    ours = {"seed": params.noise_seed, "sensory_noise": params.sensory_noise,
            "sensory_velocity_noise": params.sensory_velocity_noise, "noise_cutoff_hz": params.noise_cutoff_hz}
    if base.get("noise") is not None or any(v != 0 for v in ours.values()):
        doc["noise"] = {**dict(base.get("noise") or {}), **ours}
    for ch in params.channels:
        if base.get(ch.name) is not None or ch.section() != ChannelParams(ch.name).section():
            doc[ch.name] = ch.section()
    for name, kind in _PATHWAY_TYPES.items():
        sec = getattr(params, name)
        if base.get(name) is not None or sec != kind():
            doc[name] = sec.section()
    doc["provenance"] = dict(base.get("provenance") or {})
    return doc


# --- the controller node's flat ROS parameters ----------------------------------------------------

_SCALARS = ("tau_fb", "tau_trans", "control_period", "sensory_noise", "sensory_velocity_noise", "noise_cutoff_hz",
            "noise_seed")


def to_ros(params: ControllerParams) -> dict[str, float | int]:
    """The controller node's parameters (flat name → float; ``noise_seed`` an int)."""
    out: dict[str, float | int] = {f"u_ff.{k}": v for k, v in params.require_u_ff().items()}
    out.update({f"gains.{k}": v for k, v in params.gains.items()})
    out.update({f"objective_posture.{k}": v for k, v in params.objective_posture.items()})
    out.update({k: getattr(params, k) for k in _SCALARS})
    for ch in params.channels:
        out[f"{ch.name}.delay"] = ch.delay
        out.update({f"{ch.name}.gains.{g}": v for g, v in ch.gains.items()})
        out.update({f"{ch.name}.noise.{s}": v for s, v in ch.noise.items()})
    ff, it = params.force_feedback, params.integral
    out["force_feedback.delay"] = ff.delay
    out.update({f"force_feedback.gains.{g}": v for g, v in ff.gains.items()})
    out.update({f"integral.gains.{g}": v for g, v in it.gains.items()})
    out["integral.limit"] = it.limit
    out["command_filter.tau"] = params.command_filter.tau
    return out


def ros_names(pair_names: Sequence[str]) -> tuple[str, ...]:
    """Every parameter name :func:`to_ros` gives for a model with these pair names."""
    return tuple(to_ros(zero_params(pair_names)))


def _group(values: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    return {k[len(prefix):]: v for k, v in values.items() if k.startswith(prefix)}


def from_ros(values: Mapping[str, Any], pair_names: Sequence[str] | None = None) -> ControllerParams:
    """ControllerParams from the node's flat parameters (u_ff, gains and objective posture required;
    absent optional ones take their defaults; an unknown name is refused)."""
    known = set(ros_names(list(_group(values, "u_ff.")) if pair_names is None else pair_names))
    unknown = [k for k in values if k not in known]
    if unknown:
        raise PresetError(f"{unknown[0]}: unknown controller parameter" + (f" (and {len(unknown) - 1} more)"
                                                                          if len(unknown) > 1 else ""))
    kw: dict[str, Any] = {k: values[k] for k in _SCALARS if k in values}
    for name in CHANNEL_NAMES:
        kw[name] = ChannelParams(name, delay=values.get(f"{name}.delay", CHANNEL_DELAYS[name]),
                                 gains={g: values.get(f"{name}.gains.{g}", 0.0) for g in GAIN_NAMES},
                                 noise={s: values.get(f"{name}.noise.{s}", 0.0) for s in CHANNEL_SIGNALS[name]})
    kw["force_feedback"] = ForceFeedbackParams(
        delay=values.get("force_feedback.delay", DEFAULT_DELAY),
        gains={g: values.get(f"force_feedback.gains.{g}", 0.0) for g in FORCE_GAIN_NAMES})
    kw["integral"] = IntegralParams(gains={g: values.get(f"integral.gains.{g}", 0.0) for g in INTEGRAL_GAIN_NAMES},
                                    limit=values.get("integral.limit", DEFAULT_INTEGRAL_LIMIT))
    kw["command_filter"] = CommandFilterParams(tau=values.get("command_filter.tau", DEFAULT_COMMAND_TAU))
    return ControllerParams(u_ff=validate_uff(_group(values, "u_ff."), pair_names), gains=_group(values, "gains."),
                            objective_posture=_group(values, "objective_posture."), **kw)


# --- direct-mode episodes -------------------------------------------------------------------------


def per_muscle(group_values: np.ndarray, groups: Sequence[str]) -> np.ndarray:
    """(…, M) per-muscle values from (…, 9) group values (GAIN_GROUPS order) and each muscle's group."""
    gi = np.array([GAIN_GROUPS.index(g) for g in groups], dtype=int)
    return np.asarray(group_values, dtype=float)[..., gi]


def to_episode(params: ControllerParams, model: Any) -> tuple[dict[str, Any], dict[str, Any]]:
    """(the controller's EpisodeSpec fields of one row, its EpisodeConfig fields) for ``model``
    (a ``StanceModel``: pair_names, pair_index, groups). Spec arrays are 1-D: u_ff, kp, kd (M,),
    objective_posture (7,), channel_gains (36,), force_gains, integral_gains (M,); an inactive
    channel pair or pathway gives None."""
    u = params.u_ff_array(list(model.pair_names))[np.asarray(model.pair_index)]
    g = params.gains_array()
    ff, it = params.force_feedback, params.integral
    spec = {"objective_posture": params.posture_array(), "u_ff": u,
            "kp": per_muscle(g[0::2], model.groups), "kd": per_muscle(g[1::2], model.groups),
            "channel_gains": (np.array([v for ch in params.channels for v in ch.gains.values()])
                              if any(ch.active for ch in params.channels) else None),
            "force_gains": per_muscle([ff.gains[n] for n in FORCE_GAIN_NAMES], model.groups) if ff.active else None,
            "integral_gains": (per_muscle([it.gains[n] for n in INTEGRAL_GAIN_NAMES], model.groups)
                               if it.active else None)}
    return spec, episode_config_fields(params)


def episode_config_fields(params: ControllerParams) -> dict[str, Any]:
    """The controller's EpisodeConfig fields (delays s, noise, channel delays and noise, pathways)."""
    ff, it = params.force_feedback, params.integral
    v, s = params.vestibular, params.visual
    return {"control_period": params.control_period, "tau_fb": params.tau_fb, "tau_trans": params.tau_trans,
              "seed": params.noise_seed, "sensory_noise": params.sensory_noise,
              "sensory_velocity_noise": params.sensory_velocity_noise, "noise_cutoff_hz": params.noise_cutoff_hz,
              "vestibular_delay": v.delay, "visual_delay": s.delay, "vestibular_noise": v.noise["pitch"],
              "vestibular_rate_noise": v.noise["pitch_rate"], "visual_noise": s.noise["head_position"],
              "visual_velocity_noise": s.noise["head_velocity"], "force_delay": ff.delay,
              "integral_limit": it.limit, "command_tau": params.command_filter.tau}


__all__ = ["DEFAULT_DELAY", "DEFAULT_CONTROL_PERIOD", "DEFAULT_INTEGRAL_LIMIT", "DEFAULT_COMMAND_TAU", "N_PAIRS",
           "ChannelParams", "ForceFeedbackParams", "IntegralParams", "CommandFilterParams", "ControllerParams",
           "PATHWAY_SECTIONS", "zero_params", "from_sections", "from_preset", "to_preset", "to_ros", "from_ros",
           "ros_names", "per_muscle", "to_episode", "episode_config_fields"]
