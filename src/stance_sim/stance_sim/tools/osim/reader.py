"""Read the parts of an OpenSim 4 .osim file that the stance model needs (bodies, joints,
coordinates, muscle paths, contact geometry, limit forces, credits). Plain XML, no OpenSim.

All vectors stay in OpenSim's frames (y up, x anterior, z right) and SI units.
"""
from __future__ import annotations

import pathlib
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from stance_sim.errors import ModelError
from .simmspline import SimmSpline


# --------------------------------------------------------------------------- functions
@dataclass(frozen=True)
class Function:
    """An OpenSim scalar function of one coordinate: 'constant', 'linear' or 'simmspline'."""

    kind: str
    params: tuple
    spline: SimmSpline | None = None

    def __call__(self, q: float | np.ndarray, deriv: int = 0):
        q = np.asarray(q, dtype=float)
        if self.kind == "constant":
            return np.full_like(q, 0.0 if deriv else self.params[0])
        if self.kind == "linear":
            slope, icpt = self.params
            return np.full_like(q, slope) if deriv else slope * q + icpt
        return self.spline(q, deriv)


def _vec(text: str | None) -> np.ndarray:
    return np.array([float(t) for t in (text or "").split()], dtype=float)


def _function(el: ET.Element, where: str) -> Function:
    if el.tag == "Constant":
        return Function("constant", (float(el.findtext("value")),))
    if el.tag == "LinearFunction":
        c = _vec(el.findtext("coefficients"))
        return Function("linear", (float(c[0]), float(c[1])))
    if el.tag == "SimmSpline":
        x, y = _vec(el.findtext("x")), _vec(el.findtext("y"))
        return Function("simmspline", (tuple(x), tuple(y)), SimmSpline(x, y))
    raise ModelError(f"{where}: unsupported OpenSim function <{el.tag}>")


def _child_function(parent: ET.Element, where: str) -> Function:
    for ch in parent:
        if ch.tag in ("Constant", "LinearFunction", "SimmSpline"):
            return _function(ch, where)
    kids = [ch.tag for ch in parent]
    raise ModelError(f"{where}: no supported function among {kids}")


# --------------------------------------------------------------------------- model parts
@dataclass(frozen=True)
class Body:
    name: str
    mass: float
    com: np.ndarray          # (3,) m, body frame
    inertia: np.ndarray      # (3,3) kg m^2 about the COM, body frame


@dataclass(frozen=True)
class OffsetFrame:
    parent: str              # body name ('ground' for ground)
    translation: np.ndarray  # (3,) m in the parent body frame
    orientation: np.ndarray  # (3,) rad, body-fixed x-y-z sequence


@dataclass(frozen=True)
class Coordinate:
    name: str
    default: float
    range: tuple[float, float]
    locked: bool


@dataclass(frozen=True)
class TransformAxis:
    name: str                # rotation1..3, translation1..3
    coordinate: str | None   # the coordinate it depends on (None: constant)
    axis: np.ndarray         # (3,) in the parent offset frame
    function: Function


@dataclass(frozen=True)
class Joint:
    name: str
    kind: str                # 'CustomJoint', 'WeldJoint', 'PinJoint'
    parent_frame: OffsetFrame
    child_frame: OffsetFrame
    coordinates: tuple[Coordinate, ...]
    axes: tuple[TransformAxis, ...]

    @property
    def parent(self) -> str:
        return self.parent_frame.parent

    @property
    def child(self) -> str:
        return self.child_frame.parent


@dataclass(frozen=True)
class PathPoint:
    name: str
    body: str
    location: np.ndarray                       # (3,) m, body frame (fixed points; moving at q=0)
    kind: str = "fixed"                        # 'fixed', 'conditional', 'moving'
    coordinate: str | None = None              # conditional / moving: the coordinate
    range: tuple[float, float] | None = None   # conditional: active range (rad)
    functions: tuple[Function, Function, Function] | None = None  # moving: x, y, z (m)

    def at(self, q: float) -> np.ndarray:
        """Location in the body frame for coordinate value ``q`` (moving points only vary)."""
        if self.kind != "moving":
            return self.location
        return np.array([float(f(q)) for f in self.functions])


@dataclass(frozen=True)
class Muscle:
    name: str
    kind: str
    F0: float
    l_o: float
    l_s: float
    alpha_o: float
    vmax: float
    path: tuple[PathPoint, ...]


@dataclass(frozen=True)
class ContactSphere:
    name: str
    body: str
    location: np.ndarray
    radius: float


@dataclass(frozen=True)
class LimitForce:
    name: str
    coordinate: str
    params: dict


@dataclass
class OsimModel:
    path: pathlib.Path
    name: str
    gravity: np.ndarray
    credits: str
    publications: str
    bodies: dict[str, Body] = field(default_factory=dict)
    joints: dict[str, Joint] = field(default_factory=dict)
    muscles: dict[str, Muscle] = field(default_factory=dict)     # file order
    spheres: dict[str, ContactSphere] = field(default_factory=dict)
    limit_forces: dict[str, LimitForce] = field(default_factory=dict)
    other_forces: list[tuple[str, str]] = field(default_factory=list)  # (tag, name)

    def coordinates(self) -> dict[str, Coordinate]:
        return {c.name: c for j in self.joints.values() for c in j.coordinates}

    def joint_of_child(self, body: str) -> Joint:
        for j in self.joints.values():
            if j.child == body:
                return j
        raise ModelError(f"{self.path.name}: no joint has child body '{body}'")


# --------------------------------------------------------------------------- parsing
_MUSCLE_TAGS = ("Thelen2003Muscle", "Millard2012EquilibriumMuscle", "Millard2012AccelerationMuscle",
                "DeGrooteFregly2016Muscle", "Schutte1993Muscle_Deprecated", "Delp1990Muscle_Deprecated")


def _body_name(path: str) -> str:
    """'/bodyset/femur_r' or 'femur_r' or '/ground' → 'femur_r' / 'ground'."""
    return path.strip().rstrip("/").split("/")[-1]


def _inertia(v: np.ndarray) -> np.ndarray:
    ixx, iyy, izz, ixy, ixz, iyz = v
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def read_osim(path: str | pathlib.Path) -> OsimModel:
    """Parse ``path``. Tags such as ``HuntCrossleyForce::ContactParameters`` are renamed
    before parsing because ':' is not legal in an XML element name."""
    path = pathlib.Path(path)
    if not path.exists():
        raise ModelError(f"OpenSim model not found: {path}")
    text = path.read_text(encoding="utf-8")
    text = re.sub(r"<(/?)(\w+)::(\w+)", r"<\1\2__\3", text)
    try:
        root = ET.fromstring(text.encode("utf-8"))
    except ET.ParseError as exc:
        raise ModelError(f"{path.name}: XML parse error: {exc}") from exc
    model_el = root.find("Model")
    if model_el is None:
        raise ModelError(f"{path.name}: no <Model> element")
    m = OsimModel(path=path, name=model_el.get("name", path.stem),
                  gravity=_vec(model_el.findtext("gravity")),
                  credits=" ".join((model_el.findtext("credits") or "").split()),
                  publications=" ".join((model_el.findtext("publications") or "").split()))
    for b in model_el.iter("Body"):
        m.bodies[b.get("name")] = Body(b.get("name"), float(b.findtext("mass")),
                                       _vec(b.findtext("mass_center")),
                                       _inertia(_vec(b.findtext("inertia"))))
    js = model_el.find("JointSet")
    for jel in (js.find("objects") if js is not None else []):
        m.joints[jel.get("name")] = _joint(jel, path.name)
    fs = model_el.find("ForceSet")
    for fel in (fs.find("objects") if fs is not None else []):
        name = fel.get("name")
        if fel.tag in _MUSCLE_TAGS:
            m.muscles[name] = _muscle(fel, path.name)
        elif fel.tag == "CoordinateLimitForce":
            params = {k: float(fel.findtext(k)) for k in
                      ("upper_stiffness", "upper_limit", "lower_stiffness", "lower_limit",
                       "damping", "transition")}
            m.limit_forces[name] = LimitForce(name, fel.findtext("coordinate").strip(), params)
        else:
            m.other_forces.append((fel.tag, name))
    cg = model_el.find("ContactGeometrySet")
    for cel in (cg.find("objects") if cg is not None else []):
        if cel.tag == "ContactSphere":
            m.spheres[cel.get("name")] = ContactSphere(
                cel.get("name"), _body_name(cel.findtext("socket_frame")),
                _vec(cel.findtext("location")), float(cel.findtext("radius")))
    return m


def _offset_frames(jel: ET.Element) -> dict[str, OffsetFrame]:
    out = {}
    frames = jel.find("frames")
    for f in (frames if frames is not None else []):
        out[f.get("name")] = OffsetFrame(_body_name(f.findtext("socket_parent")),
                                         _vec(f.findtext("translation")),
                                         _vec(f.findtext("orientation")))
    return out


def _resolve_frame(name: str, scoped: dict[str, OffsetFrame]) -> OffsetFrame:
    # Offset-frame names are scoped to their joint: look in this joint's <frames> first.
    key = name.strip()
    if key in scoped:
        return scoped[key]
    return OffsetFrame(_body_name(key), np.zeros(3), np.zeros(3))


def _joint(jel: ET.Element, where: str) -> Joint:
    name = jel.get("name")
    scoped = _offset_frames(jel)
    pf = _resolve_frame(jel.findtext("socket_parent_frame"), scoped)
    cf = _resolve_frame(jel.findtext("socket_child_frame"), scoped)
    coords = []
    ce = jel.find("coordinates")
    for c in (ce if ce is not None else []):
        rng = _vec(c.findtext("range"))
        coords.append(Coordinate(c.get("name"), float(c.findtext("default_value") or 0.0),
                                 (float(rng[0]), float(rng[1])),
                                 (c.findtext("locked") or "false").strip() == "true"))
    axes = []
    st = jel.find("SpatialTransform")
    if jel.tag == "CustomJoint":
        for ta in st:
            cname = (ta.findtext("coordinates") or "").strip() or None
            axes.append(TransformAxis(ta.get("name"), cname, _vec(ta.findtext("axis")),
                                      _child_function(ta, f"{where}: joint {name} {ta.get('name')}")))
    elif jel.tag == "PinJoint":
        axes.append(TransformAxis("rotation1", coords[0].name, np.array([0.0, 0.0, 1.0]),
                                  Function("linear", (1.0, 0.0))))
    elif jel.tag != "WeldJoint":
        raise ModelError(f"{where}: joint {name}: unsupported joint type {jel.tag}")
    return Joint(name, jel.tag, pf, cf, tuple(coords), tuple(axes))


def _muscle(fel: ET.Element, where: str) -> Muscle:
    name = fel.get("name")
    pts = []
    pps = fel.find("GeometryPath/PathPointSet/objects")
    if pps is None:
        raise ModelError(f"{where}: muscle {name} has no PathPointSet")
    for p in pps:
        body = _body_name(p.findtext("socket_parent_frame"))
        if p.tag == "PathPoint":
            pts.append(PathPoint(p.get("name"), body, _vec(p.findtext("location"))))
        elif p.tag == "ConditionalPathPoint":
            rng = _vec(p.findtext("range"))
            pts.append(PathPoint(p.get("name"), body, _vec(p.findtext("location")), "conditional",
                                 _body_name(p.findtext("socket_coordinate")), (float(rng[0]), float(rng[1]))))
        elif p.tag == "MovingPathPoint":
            fns = tuple(_child_function(p.find(f"{a}_location"), f"{where}: {p.get('name')} {a}")
                        for a in "xyz")
            coords = {_body_name(p.findtext(f"socket_{a}_coordinate") or "") for a in "xyz"}
            coords.discard("")
            if len(coords) != 1:
                raise ModelError(f"{where}: {p.get('name')}: moving point must depend on one coordinate")
            coord = coords.pop()
            pts.append(PathPoint(p.get("name"), body, np.array([float(f(0.0)) for f in fns]),
                                 "moving", coord, None, fns))
        else:
            raise ModelError(f"{where}: muscle {name}: unsupported path point <{p.tag}>")

    def num(tag: str) -> float:
        v = fel.findtext(tag)
        if v is None:
            raise ModelError(f"{where}: muscle {name}: missing <{tag}>")
        return float(v)

    return Muscle(name, fel.tag, num("max_isometric_force"), num("optimal_fiber_length"),
                  num("tendon_slack_length"), num("pennation_angle_at_optimal"),
                  num("max_contraction_velocity"), tuple(pts))
