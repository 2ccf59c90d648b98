"""Hunt–Crossley sphere–ground contact with Simbody's friction law (paper Eq 1–2), vectorised.

World frame (MuJoCo, z-up): x anterior, y left, z up; the ground is the plane z = 0 with
outward normal n = +z. SI units: m, m/s, N, N·m.

Normal force per sphere (Simbody ``HuntCrossleyForce`` as OpenSim 4.6 evaluates it, ``law='opensim'``):

    F_n = (4/3)·sqrt(R)·E_eff·h^1.5·(1 + 1.5·c·ḣ),   E_eff = E / 2^1.5

with h the penetration (m, > 0 in contact), ḣ its rate (m/s, > 0 while penetrating), R the
sphere radius (the half-space has infinite radius, so R_eff = R), E the plane-strain modulus (Pa)
given to *both* surfaces and c the dissipation (s/m). The paper's "E = 1e8 N/m^1.5" is this modulus
(ToyLandingModel's ``stiffness``). ``law='literal'`` instead evaluates paper Eq 2 as printed,
F_n = E·h^1.5·(1 + 1.5·c·ḣ) with E in N/m^1.5 — 12–17× stiffer at the foot radii (0.03–0.015 m).

No force for h ≤ 0, and F_n is clamped at 0 (no suction: F_n would turn negative for
ḣ < −1/(1.5·c) = −1.33 m/s). Simbody quirk, *not* reproduced: inside one HuntCrossleyForce element
Simbody returns from its contact loop at the first contact with F_n ≤ 0, silently dropping the
element's remaining contacts for that evaluation (only during fast separation). This module applies
the intended per-contact clamp instead.

Friction (Sherman et al. 2011, Simbody), no stiction:

    μ(v_s) = min(v_s/v_t, 1)·[μd + 2(μs − μd)/(1 + (v_s/v_t)²)] + μv·v_s
    F_f = −μ(v_s)·F_n·v_tan/v_s = −F_n·g(v_s)·v_tan,
    g(v_s) = [μd + 2(μs − μd)/(1 + (v_s/v_t)²)] / max(v_s, v_t) + μv     (= μ/v_s, finite at v_s = 0)

Geometry: h = R − c_z, contact point p = c − (R − h/2)·n (midway through the overlap), the slip
velocity is the tangential part of the sphere body's velocity at p (ground at rest).

This module is the readable reference; the plant's compiled tick runs the same arithmetic per
simulation (:func:`stance_sim.physics.kernels.contact_row`). A moving support surface (ground position
and velocity) shifts the penetration and makes the slip the velocity relative to the ground.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from stance_sim.errors import ModelError
from .vec import cross

LAWS = ("opensim", "literal")


@dataclass(frozen=True)
class ContactParams:
    """Contact material and friction parameters (defaults: ToyLandingModel / paper values).

    E: modulus in Pa for ``law='opensim'`` (same for sphere and ground), or the literal
       stiffness in N/m^1.5 for ``law='literal'``.
    dissipation: Hunt–Crossley c in s/m.
    mu_s, mu_d: static and dynamic friction coefficients (–); mu_v: viscous friction in s/m.
    v_t: transition velocity in m/s.
    """

    E: float = 1e8
    dissipation: float = 0.5
    mu_s: float = 0.9
    mu_d: float = 0.9
    mu_v: float = 0.6
    v_t: float = 0.1
    law: str = "opensim"

    def __post_init__(self) -> None:
        for name in ("E", "dissipation", "mu_s", "mu_d", "mu_v", "v_t"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
                raise ModelError(f"ContactParams.{name} must be a number, got {value!r}")
            if not math.isfinite(float(value)):
                raise ModelError(f"ContactParams.{name} must be finite, got {value!r}")
        if self.E <= 0:
            raise ModelError(f"ContactParams.E must be > 0, got {self.E!r}")
        if self.v_t <= 0:
            raise ModelError(f"ContactParams.v_t must be > 0 m/s, got {self.v_t!r}")
        for name in ("dissipation", "mu_s", "mu_d", "mu_v"):
            if getattr(self, name) < 0:
                raise ModelError(f"ContactParams.{name} must be ≥ 0, got {getattr(self, name)!r}")
        if self.law not in LAWS:
            raise ModelError(f"ContactParams.law must be one of {LAWS}, got {self.law!r}")


def stiffness(radius: np.ndarray | float, params: ContactParams) -> np.ndarray:
    """Hertz stiffness k in N/m^1.5 such that the elastic force is k·h^1.5, per radius (m)."""
    r = np.asarray(radius, dtype=float)
    if params.law == "literal":
        return np.full_like(r, float(params.E))
    e_eff = params.E / 2.0**1.5
    return (4.0 / 3.0) * np.sqrt(np.maximum(r, 0.0)) * e_eff


def normal_force(h: np.ndarray | float, hdot: np.ndarray | float, radius: np.ndarray | float,
                 params: ContactParams) -> np.ndarray:
    """Normal force F_n ≥ 0 in N for penetration h (m), penetration rate ḣ (m/s), sphere radius (m).

    Arguments broadcast together. Zero where h ≤ 0 and where the dissipative factor would make
    the force negative (no suction).
    """
    h = np.asarray(h, dtype=float)
    hdot = np.asarray(hdot, dtype=float)
    hp = np.maximum(h, 0.0)  # pre-clip: no NaN from h^1.5 in the unused branch
    f = stiffness(radius, params) * (hp * np.sqrt(hp)) * (1.0 + 1.5 * params.dissipation * hdot)
    return np.where(h > 0.0, np.maximum(f, 0.0), 0.0)


def friction_coefficient(slip: np.ndarray | float, params: ContactParams) -> np.ndarray:
    """Simbody's μ(v_s) (dimensionless) for slip speed v_s ≥ 0 in m/s."""
    vs = np.abs(np.asarray(slip, dtype=float))
    x = vs / params.v_t
    return np.minimum(x, 1.0) * (params.mu_d + 2.0 * (params.mu_s - params.mu_d) / (1.0 + x * x)) \
        + params.mu_v * vs


def _g(slip: np.ndarray, params: ContactParams) -> np.ndarray:
    """μ(v_s)/v_s in s/m, finite at v_s = 0."""
    x = slip / params.v_t
    return (params.mu_d + 2.0 * (params.mu_s - params.mu_d) / (1.0 + x * x)) \
        / np.maximum(slip, params.v_t) + params.mu_v


def friction_force(v_tangent: np.ndarray, Fn: np.ndarray | float, params: ContactParams) -> np.ndarray:
    """Friction force (…,3) in N opposing the tangential slip velocity ``v_tangent`` (…,3) m/s.

    ``v_tangent`` must already be tangent to the ground (its normal component is not removed
    here); ``Fn`` (…) is the normal force in N. No friction where Fn ≤ 0.
    """
    vt = np.asarray(v_tangent, dtype=float)
    if vt.shape[-1:] != (3,):
        raise ModelError(f"friction_force: v_tangent must have a last axis of 3, got shape {vt.shape}")
    fn = np.maximum(np.asarray(Fn, dtype=float), 0.0)
    slip = np.sqrt(np.einsum("...k,...k->...", vt, vt))
    return -(fn * _g(slip, params))[..., None] * vt


def contact_geometry(centers: np.ndarray, radii: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Penetration h (B,S) m and contact point p (B,S,3) world for sphere centres (B,S,3), radii (S,).

    h = R − c_z (positive in contact), p = c − (R − h/2)·n with n = +z, i.e. p_z = −h/2.
    Use p to evaluate the sphere body's velocity for :func:`sphere_forces`.
    """
    c = np.asarray(centers, dtype=float)
    r = np.asarray(radii, dtype=float)
    if c.ndim != 3 or c.shape[-1] != 3:
        raise ModelError(f"centers must have shape (B,S,3), got {c.shape}")
    if r.shape != (c.shape[1],):
        raise ModelError(f"radii must have shape (S,) = ({c.shape[1]},), got {r.shape}")
    h = r - c[..., 2]
    point = c.copy()
    point[..., 2] = c[..., 2] - (r - 0.5 * h)
    return h, point


def sphere_forces(centers: np.ndarray, point_velocity: np.ndarray, radii: np.ndarray,
                  params: ContactParams) -> tuple[np.ndarray, np.ndarray]:
    """Ground reaction on each sphere: force (B,S,3) N and its application point (B,S,3) m.

    centers: sphere centres (B,S,3), world frame. point_velocity: velocity (B,S,3) m/s of the
    sphere's body at the contact point (see :func:`contact_geometry`; the centre velocity is a
    close approximation when the body rotates slowly). radii: (S,) m. Spheres out of contact get a
    zero force; their point is still p = c − (R − h/2)·n.
    """
    h, point = contact_geometry(centers, radii)
    v = np.asarray(point_velocity, dtype=float)
    if v.shape != point.shape:
        raise ModelError(f"point_velocity must have shape {point.shape}, got {v.shape}")
    hdot = -v[..., 2]
    fn = normal_force(h, hdot, np.asarray(radii, dtype=float)[None, :], params)
    v_tan = v.copy()
    v_tan[..., 2] = 0.0
    force = friction_force(v_tan, fn, params)
    force[..., 2] += fn
    return force, point


def foot_wrenches(force: np.ndarray, point: np.ndarray, body_com: np.ndarray,
                  sphere_foot_index: np.ndarray) -> np.ndarray:
    """Per-foot wrench (B,F,6) = [force (3) N, torque (3) N·m about the foot body's CoM], world frame.

    force, point: (B,S,3) from :func:`sphere_forces`; body_com: (B,F,3) world CoM of each foot body
    (F = 2: right, left); sphere_foot_index: (S,) ints in [0, F), the foot each sphere belongs to.
    The layout matches MuJoCo's ``xfrc_applied`` rows of the foot bodies.
    """
    f = np.asarray(force, dtype=float)
    p = np.asarray(point, dtype=float)
    com = np.asarray(body_com, dtype=float)
    idx = np.asarray(sphere_foot_index)
    if f.shape != p.shape or f.ndim != 3 or f.shape[-1] != 3:
        raise ModelError(f"force and point must both have shape (B,S,3), got {f.shape} and {p.shape}")
    if com.ndim != 3 or com.shape[0] != f.shape[0] or com.shape[-1] != 3:
        raise ModelError(f"body_com must have shape (B,F,3) with B = {f.shape[0]}, got {com.shape}")
    if idx.shape != (f.shape[1],) or not np.issubdtype(idx.dtype, np.integer):
        raise ModelError(f"sphere_foot_index must be an int array of shape ({f.shape[1]},), got "
                         f"{idx.dtype} {idx.shape}")
    n_feet = com.shape[1]
    if idx.size and (idx.min() < 0 or idx.max() >= n_feet):
        raise ModelError(f"sphere_foot_index values must lie in [0, {n_feet}), got {idx.tolist()}")
    r = p - com[:, idx, :]
    fw = np.empty(f.shape[:2] + (6,))
    fw[..., :3] = f
    fw[..., 3:] = cross(r, f)
    onehot = (idx[:, None] == np.arange(n_feet)[None, :]).astype(float)  # (S,F)
    return np.matmul(fw.transpose(0, 2, 1), onehot).transpose(0, 2, 1)  # (B,F,6)


class PlantContact:
    """Contact of the plant's spheres from MuJoCo's fields (numpy reference of kernels.contact_row).

    sites, bodies, roots: (S,) MuJoCo site id of each sphere centre, body id of its body and that
    body's root body (whose subtree CoM is cvel's reference point); radii (S,) m; foot_index (S,)
    ints into foot_bodies (F,) (body ids of the feet: right, left). :meth:`__call__` returns the
    sphere forces and contact points (B,S,3) and the foot wrenches (B,F,6) (force N, torque N·m
    about each foot body's CoM, world frame), equal to :func:`sphere_forces` with the body point
    velocity v + ω × (p − c_root) followed by :func:`foot_wrenches`.
    """

    def __init__(self, sites, bodies, roots, radii, foot_index, foot_bodies, params: ContactParams):
        self.sites = np.ascontiguousarray(sites, dtype=np.int64)
        self.bodies = np.ascontiguousarray(bodies, dtype=np.int64)
        self.roots = np.ascontiguousarray(roots, dtype=np.int64)
        self.radii = np.ascontiguousarray(radii, dtype=float)
        self.foot_index = np.ascontiguousarray(foot_index, dtype=np.int64)
        self.foot_bodies = np.ascontiguousarray(foot_bodies, dtype=np.int64)
        S = self.sites.size
        for name in ("bodies", "roots", "radii", "foot_index"):
            if getattr(self, name).shape != (S,):
                raise ModelError(f"PlantContact.{name} must have shape ({S},), got {getattr(self, name).shape}")
        if S and (self.foot_index.min() < 0 or self.foot_index.max() >= self.foot_bodies.size):
            raise ModelError(f"PlantContact.foot_index values must lie in [0, {self.foot_bodies.size})")
        self.params = params

    def __call__(self, site_xpos, cvel, subtree_com, xipos, ground=None):
        """Forces (B,S,3) N, points (B,S,3) m, foot wrenches (B,F,6) from MuJoCo's (B,·,·) fields.

        ``ground`` (6,): support surface position (x, y, z) m and velocity m/s (None: still floor)."""
        g = np.zeros(6) if ground is None else np.asarray(ground, dtype=float)
        centers = site_xpos[:, self.sites, :].copy()
        centers[..., 2] -= g[2]
        _, pt = contact_geometry(centers, self.radii)
        pt[..., 2] += g[2]
        cv = cvel[:, self.bodies, :]
        vel = cv[..., 3:] + cross(cv[..., :3], pt - subtree_com[:, self.roots, :]) - g[3:]
        force, point = sphere_forces(centers, vel, self.radii, self.params)
        point[..., 2] += g[2]
        wrench = foot_wrenches(force, point, xipos[:, self.foot_bodies, :], self.foot_index)
        return force, point, wrench


def penetration_for_load(load: np.ndarray | float, radii: np.ndarray | float,
                         params: ContactParams) -> np.ndarray:
    """Static penetration h (m) at which a sphere of radius R (m) carries ``load`` (N), ḣ = 0.

    Closed form h = (load/k)^(2/3); arguments broadcast. Negative loads give h = 0.
    """
    w = np.maximum(np.asarray(load, dtype=float), 0.0)
    return (w / stiffness(radii, params)) ** (2.0 / 3.0)


def flat_penetration(weight: float, radii: np.ndarray, params: ContactParams,
                     tol: float = 1e-15, max_iter: int = 200) -> float:
    """Common static penetration h (m) of spheres (S,) pressed equally deep to carry ``weight`` (N).

    Solves Σ_i F_n(h, 0, R_i) = weight by bisection on ``normal_force`` (a rigid flat foot set on
    the ground carries its weight with equal depths, load shared by stiffness).
    """
    r = np.asarray(radii, dtype=float)
    if weight <= 0:
        return 0.0
    lo, hi = 0.0, 1e-3
    while np.sum(normal_force(hi, 0.0, r, params)) < weight:
        hi *= 2.0
        if hi > 1.0:
            raise ModelError(f"flat_penetration: weight {weight} N cannot be carried within 1 m of penetration")
    for _ in range(max_iter):
        mid = 0.5 * (lo + hi)
        if np.sum(normal_force(mid, 0.0, r, params)) < weight:
            lo = mid
        else:
            hi = mid
        if hi - lo <= tol:
            break
    return 0.5 * (lo + hi)
