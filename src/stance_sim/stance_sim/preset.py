"""Controller presets: YAML load / validate / save (schema in models/presets/SCHEMA.md).

A preset holds everything the controller needs besides the model: delays (s), initial and
objective postures (rad, OpenSim coordinate names and signs, ``stance_sim.model.JOINT_NAMES``),
the 35 feed-forward excitations (one per left/right muscle pair, dimensionless), the 18 feedback
gains (``gains.GAIN_NAMES``, dimensionless) and provenance. ``kind: gains_only`` presets carry no
u_ff (e.g. gains published without their u_ff); they cannot drive a controller on their own.

The ``validate_*`` functions raise :class:`stance_sim.errors.PresetError` naming the field and are
meant for ROS parameter callbacks as well as for files. The module lives in stance_sim so that the
plant (initial posture and activation) and the controllers read presets with one loader;
``stance_controller.preset`` re-exports it. A preset is named by a path or, for the shipped ones,
by its name in models/presets (:func:`resolve_preset`: ``default`` is models/presets/default.yaml)::

    from stance_sim.preset import load_preset, resolve_preset
    p = load_preset(resolve_preset("default"))
    p.posture_array("initial"), p.u_ff["soleus"], p.gains["kp_ankle_ext"]
"""
from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from stance_sim.contract import (CHANNEL_DELAYS, CHANNEL_NAMES, CHANNEL_SIGNALS, DEFAULT_PRESET, FORCE_GAIN_NAMES,
                                 GAIN_NAMES, INTEGRAL_GAIN_NAMES, MODELS, MUSCLE_SETS, PATHWAY_NAMES, PRESET_KINDS)
from stance_sim.errors import PresetError
from stance_sim.timing import ticks

#: Joint coordinates of a posture, in ``stance_sim.model.JOINT_NAMES`` order (paper q1..q7).
JOINT_NAMES: tuple[str, ...] = (
    "lumbar_extension", "hip_flexion_r", "knee_angle_r", "ankle_angle_r",
    "hip_flexion_l", "knee_angle_l", "ankle_angle_l",
)
N_PAIRS = 35
KINDS = PRESET_KINDS
TOP_KEYS = ("name", "kind", "model", "muscle_set", "delays", "posture", "u_ff", "gains", "noise", "vestibular",
            "visual") + PATHWAY_NAMES + ("provenance",)
#: defaults of the optional pathway sections (all off; docs in models/presets/SCHEMA.md)
FORCE_DELAY, INTEGRAL_LIMIT, COMMAND_TAU = 0.04, 0.2, 0.0
#: the optional noise section: its keys and defaults (units: fractions of L0 and V_max for the
#: sensory channels, excitation units for the motor channel, Hz; docs in models/presets/SCHEMA.md)
NOISE_DEFAULTS = {"seed": 0, "sensory_noise": 0.0, "sensory_velocity_noise": 0.0, "motor_noise": 0.0,
                  "motor_noise_mode": "additive", "noise_cutoff_hz": 0.0}
_NAME_RE = re.compile(r"^[A-Za-z0-9_.\-]+$")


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


@dataclass
class Preset:
    """A validated controller preset (units: s, rad, dimensionless gains/excitations)."""

    name: str
    tau_fb: float
    tau_trans: float
    initial_posture: dict[str, float]
    objective_posture: dict[str, float]
    gains: dict[str, float]
    u_ff: dict[str, float] | None = None
    kind: str = "full"
    model: str = "stance70"
    muscle_set: str = "gait2392"
    provenance: dict[str, Any] = field(default_factory=dict)
    #: the noise section (NOISE_DEFAULTS keys) or None when the preset has none (no noise)
    noise: dict[str, Any] | None = None
    #: the vestibular and visual sections ({'delay': s, 'gains': {18 names}, 'noise': {signal: SD}},
    #: see validate_channel) of the channels the preset has; absent = zero gains
    channels: dict[str, dict[str, Any]] = field(default_factory=dict)
    #: the force_feedback / integral / command_filter sections the preset has (see
    #: validate_pathway); absent = off
    pathways: dict[str, dict[str, Any]] = field(default_factory=dict)

    def pathway(self, name: str) -> dict[str, Any]:
        """The ``force_feedback``, ``integral`` or ``command_filter`` section, or its defaults (off)."""
        if name not in PATHWAY_NAMES:
            raise PresetError(f"pathway: {name!r} is not one of {PATHWAY_NAMES}")
        return self.pathways.get(name) or pathway_defaults(name)

    def channel(self, name: str) -> dict[str, Any]:
        """The ``vestibular`` or ``visual`` section, or its defaults (zero gains) when absent."""
        if name not in CHANNEL_NAMES:
            raise PresetError(f"channel: {name!r} is not one of {CHANNEL_NAMES}")
        return self.channels.get(name) or channel_defaults(name)

    @property
    def complete(self) -> bool:
        """True when the preset can drive the controller (it has u_ff)."""
        return self.u_ff is not None

    def gains_array(self) -> np.ndarray:
        """(18,) gains in GAIN_NAMES order."""
        return np.array([self.gains[n] for n in GAIN_NAMES])

    def u_ff_array(self, pair_names: Sequence[str]) -> np.ndarray:
        """(35,) u_ff in the model's pair order (expand with ``neural.expand_pairs``)."""
        if self.u_ff is None:
            raise PresetError(f"u_ff: preset {self.name!r} is kind {self.kind!r} and has no u_ff")
        validate_uff(self.u_ff, pair_names)
        return np.array([self.u_ff[n] for n in pair_names])

    def posture_array(self, which: str = "objective") -> np.ndarray:
        """(7,) posture in rad, JOINT_NAMES order; ``which`` is 'initial' or 'objective'."""
        if which not in ("initial", "objective"):
            raise ValueError(f"posture_array: which must be 'initial' or 'objective', got {which!r}")
        p = self.initial_posture if which == "initial" else self.objective_posture
        return np.array([p[n] for n in JOINT_NAMES])

    def to_dict(self) -> dict[str, Any]:
        """The YAML document (plain Python types)."""
        d: dict[str, Any] = {
            "name": self.name, "kind": self.kind, "model": self.model, "muscle_set": self.muscle_set,
            "delays": {"tau_fb": self.tau_fb, "tau_trans": self.tau_trans},
            "posture": {"initial": dict(self.initial_posture), "objective": dict(self.objective_posture)},
        }
        if self.u_ff is not None:
            d["u_ff"] = dict(self.u_ff)
        d["gains"] = dict(self.gains)
        if self.noise is not None:
            d["noise"] = dict(self.noise)
        for name in CHANNEL_NAMES:
            if name in self.channels:
                c = self.channels[name]
                d[name] = {"delay": c["delay"], "gains": dict(c["gains"]), "noise": dict(c["noise"])}
        for name in PATHWAY_NAMES:
            if name in self.pathways:
                d[name] = {k: dict(v) if isinstance(v, dict) else v for k, v in self.pathways[name].items()}
        d["provenance"] = dict(self.provenance)
        return d


def _model_pair_names() -> Sequence[str] | None:
    try:
        from stance_sim.model import load_model  # noqa: PLC0415 - optional until the model card exists
        return list(load_model().pair_names)
    except Exception as exc:  # model card or loader unavailable
        warnings.warn(f"u_ff pair names not checked against the model ({exc}); pass pair_names",
                      stacklevel=3)
        return None


def validate(doc: Any, pair_names: Sequence[str] | None = None, period: float | None = None) -> Preset:
    """A :class:`Preset` from a parsed YAML document; PresetError naming the first bad field.

    pair_names: the model's 35 pair names (u_ff keys are checked against them when given).
    period: control period in s; when given, the delays must be multiples of it.
    """
    d = _mapping(doc, "preset")
    unknown = [k for k in d if k not in TOP_KEYS]
    if unknown:
        raise PresetError(f"preset: unknown fields {unknown} (allowed: {TOP_KEYS})")
    kind = d.get("kind", "full")
    if kind not in KINDS:
        raise PresetError(f"kind: must be one of {KINDS}, got {kind!r}")
    required = ["name", "model", "muscle_set", "delays", "posture", "gains"] + (["u_ff"] if kind == "full" else [])
    missing = [k for k in required if d.get(k) is None]
    if missing:
        raise PresetError(f"preset: missing fields {missing}")
    name = d["name"]
    if not isinstance(name, str) or not _NAME_RE.match(name):
        raise PresetError(f"name: expected letters, digits, '_', '.', '-', got {name!r}")
    if d["model"] not in MODELS:
        raise PresetError(f"model: must be one of {MODELS}, got {d['model']!r}")
    if d["muscle_set"] not in MUSCLE_SETS:
        raise PresetError(f"muscle_set: must be one of {MUSCLE_SETS}, got {d['muscle_set']!r}")
    delays = _mapping(d["delays"], "delays")
    extra = [k for k in delays if k not in ("tau_fb", "tau_trans")]
    if extra or "tau_fb" not in delays or "tau_trans" not in delays:
        raise PresetError(f"delays: expected exactly tau_fb and tau_trans, got {list(delays)}")
    tau_fb, tau_trans = validate_delays(delays["tau_fb"], delays["tau_trans"], period)
    posture = _mapping(d["posture"], "posture")
    if sorted(posture) != ["initial", "objective"]:
        raise PresetError(f"posture: expected exactly initial and objective, got {list(posture)}")
    initial = validate_posture(posture["initial"], "posture.initial")
    objective = validate_posture(posture["objective"], "posture.objective")
    u_ff = None
    if kind == "full":
        u_ff = validate_uff(d["u_ff"], pair_names)
    elif d.get("u_ff") is not None:
        raise PresetError("u_ff: a gains_only preset must not carry u_ff (use kind: full)")
    gains = validate_gains(d["gains"])
    prov = d.get("provenance") or {}
    prov = dict(_mapping(prov, "provenance"))
    noise = validate_noise(d["noise"]) if d.get("noise") is not None else None
    channels = {c: validate_channel(c, d[c], period) for c in CHANNEL_NAMES if d.get(c) is not None}
    pathways = {c: validate_pathway(c, d[c], period) for c in PATHWAY_NAMES if d.get(c) is not None}
    return Preset(name=name, kind=kind, model=d["model"], muscle_set=d["muscle_set"], tau_fb=tau_fb,
                  tau_trans=tau_trans, initial_posture=initial, objective_posture=objective,
                  u_ff=u_ff, gains=gains, provenance=prov, noise=noise, channels=channels, pathways=pathways)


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


def pathway_defaults(name: str) -> dict[str, Any]:
    """A pathway section with its defaults (off): zero gains, FORCE_DELAY, INTEGRAL_LIMIT, COMMAND_TAU."""
    if name == "force_feedback":
        return {"delay": FORCE_DELAY, "gains": {g: 0.0 for g in FORCE_GAIN_NAMES}}
    if name == "integral":
        return {"gains": {g: 0.0 for g in INTEGRAL_GAIN_NAMES}, "limit": INTEGRAL_LIMIT}
    if name == "command_filter":
        return {"tau": COMMAND_TAU}
    raise PresetError(f"pathway: {name!r} is not one of {PATHWAY_NAMES}")


def _group_gains(value: Any, names: Sequence[str], where: str) -> dict[str, float]:
    """Any of the 9 group gain ``names`` (signed, finite); missing ones are 0."""
    m = _mapping(value, where)
    unknown = [k for k in m if k not in names]
    if unknown:
        raise PresetError(f"{where}: unknown names {unknown} (allowed: {list(names)})")
    return {g: _number(m[g], f"{where}.{g}") if g in m else 0.0 for g in names}


def validate_pathway(name: str, section: Any, period: float | None = None) -> dict[str, Any]:
    """A ``force_feedback`` (``delay`` s ≥ 0, a multiple of ``period`` when given; ``gains`` kf_*),
    ``integral`` (``gains`` ki_* 1/s; ``limit`` > 0) or ``command_filter`` (``tau`` s ≥ 0) section,
    with the defaults of :func:`pathway_defaults` for missing keys; PresetError naming a bad field."""
    m = _mapping(section, name)
    out = pathway_defaults(name)
    unknown = [k for k in m if k not in out]
    if unknown:
        raise PresetError(f"{name}: unknown fields {unknown} (allowed: {', '.join(out)})")
    if m.get("delay") is not None:
        out["delay"] = _delay(m["delay"], f"{name}.delay", period)
    if m.get("gains") is not None:
        out["gains"] = _group_gains(m["gains"], list(out["gains"]), f"{name}.gains")
    if m.get("limit") is not None:
        out["limit"] = _number(m["limit"], f"{name}.limit")
        if out["limit"] <= 0:
            raise PresetError(f"{name}.limit: must be > 0 (activation units), got {out['limit']!r}")
    if m.get("tau") is not None:
        out["tau"] = _number(m["tau"], f"{name}.tau")
        if out["tau"] < 0:
            raise PresetError(f"{name}.tau: a time constant must be ≥ 0 s, got {out['tau']!r}")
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


def load_preset(path: str | Path, pair_names: Sequence[str] | None = None,
                period: float | None = None) -> Preset:
    """Read and validate a preset YAML file.

    pair_names: the model's pair names; when None they are taken from ``stance_sim.model.load_model()``
    if that loads (otherwise a warning says that only the u_ff count and values were checked).
    period: control period (s) the delays must divide, when given.
    """
    p = Path(path)
    try:
        doc = yaml.safe_load(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise PresetError(f"preset file {p}: cannot read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise PresetError(f"preset file {p}: not UTF-8 text (byte {exc.start}); is it a preset YAML?") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        what = getattr(exc, "problem", None) or type(exc).__name__
        raise PresetError(f"preset file {p}: invalid YAML{where}: {what}") from None
    if pair_names is None and isinstance(doc, Mapping) and doc.get("u_ff") is not None:
        pair_names = _model_pair_names()
    try:
        return validate(doc, pair_names=pair_names, period=period)
    except PresetError as exc:
        raise PresetError(f"preset file {p}: {exc}") from None


def save_preset(preset: Preset, path: str | Path) -> None:
    """Validate and write ``preset`` as YAML (floats written exactly: a load gives equal values)."""
    doc = preset.to_dict()
    validate(doc)  # refuse to write what could not be read back
    Path(path).write_text(yaml.safe_dump(doc, sort_keys=False, default_flow_style=False))


def presets_dir() -> Path:
    """The shipped presets' folder (models/presets beside the model card, see stance_sim.model.model_dir)."""
    from stance_sim.model import model_dir

    return Path(model_dir()) / "presets"


def resolve_preset(value: str | Path) -> Path:
    """A preset file from a path, or from the name of a shipped preset (``default`` →
    models/presets/default.yaml); PresetError naming the value when neither exists."""
    p = Path(value)
    if p.is_file():
        return p
    name = str(value)
    if name and "/" not in name and not name.endswith((".yaml", ".yml")):
        try:
            shipped = presets_dir() / f"{name}.yaml"
        except Exception as exc:  # no model folder at all
            raise PresetError(f"preset: {name!r} is not a file and the shipped presets are not found ({exc})") from None
        if shipped.is_file():
            return shipped
        names = sorted(q.stem for q in presets_dir().glob("*.yaml"))
        raise PresetError(f"preset: {name!r} is neither a file nor a shipped preset ({', '.join(names)})")
    raise PresetError(f"preset: file {name!r} not found")


def default_preset_path() -> Path:
    """The preset a node runs when given none: models/presets/default.yaml."""
    return resolve_preset(DEFAULT_PRESET)


def initial_state(preset: Preset, pair_names: Sequence[str], pair_index: Sequence[int]
                  ) -> tuple[np.ndarray, np.ndarray | None]:
    """(initial posture (7,) rad, initial activation (70,) or None for a gains-only preset): the
    preset's initial posture and its u_ff per muscle, as the optimizer's episodes start."""
    posture = preset.posture_array("initial")
    if not preset.complete:
        return posture, None
    return posture, preset.u_ff_array(pair_names)[np.asarray(pair_index)]
