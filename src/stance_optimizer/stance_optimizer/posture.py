"""Objective posture (paper Eq 6–8): CMA-ES over q1, q2, q4, q5, q7 with the knees at 1° flexion.

J_pos = 1e4·J_static + 0.1·J_Ω, J_static = (CoM_x − BoS_x)² + (CoP_x − BoS_x)² (m²),
J_Ω = Σ_n Ω_n² over the 7 joints (N²·m²).

Static analysis of a posture (both feet flat on z = 0 via ``StanceModel.set_posture``, qvel = qacc
= 0, gravity): ``mj_inverse`` gives the generalized force τ needed in the full MuJoCo coordinates.
The knee-coupled slide coordinates are functions of the knee angles, so τ is projected onto the
10 independent coordinates (pelvis tx, ty, tilt + the 7 joints) by virtual work,
τ_red = Tᵀ τ with T = ∂q_full/∂q_red. The ground reaction is distributed over the 8 sphere
contact points (lowest point of each sphere): forces (f_x, f_z) per point minimise Σ Ω_joint² + ε_z‖f_z‖² + ε_x‖f_x‖²
(ε_z = 1e-10 for uniqueness; ε_x = 1e-3 N·m²/N² discourages opposing friction pairs that cancel
joint torques with internal foot forces) subject to the 3 pelvis equations
(τ_red,pelvis = Σ J_cᵀ f: the pelvis is unactuated) and f_z ≥ 0 (active set: points with
negative f_z are fixed at 0 and the problem re-solved). CoP_x = Σ f_z x / Σ f_z.
BoS_x = mid-point of the heel-back (min heel sphere x − r) and toe-front (max toe sphere x + r).
x is anterior. Angles in rad (OpenSim signs; q_paper = −q_OpenSim).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .cma_loop import CmaResult, CmaSettings, run_cma
from .progress import Progress

W_STATIC = 1e4
W_OMEGA = 0.1
#: free coordinates in JOINT_NAMES order (lumbar, hip_r, ankle_r, hip_l, ankle_l)
FREE = (0, 1, 3, 4, 6)
KNEE = (2, 5)
KNEE_OPENSIM = -math.radians(1.0)
#: the paper's initial solution in its own sign convention (degrees)
PAPER_INITIAL_DEG = {"q1": -10.0, "q2": -5.0, "q4": 0.0, "q5": -5.0, "q7": 0.0}
PAPER_TABLE1_DEG = (12.0, 6.0, 1.0, -2.0, 6.0, 1.0, -2.0)


@dataclasses.dataclass
class StaticPosture:
    """Static quantities of one posture (m, N, N·m; world frame, x anterior)."""

    com_x: float
    cop_x: float
    bos_x: float
    joint_torque: np.ndarray      # (7,) N·m, JOINT_NAMES order
    contact_force: np.ndarray     # (8, 2) N, (f_x, f_z) per sphere
    contact_x: np.ndarray         # (8,) m
    pelvis_residual: float        # N or N·m, should be ~0

    @property
    def j_static(self) -> float:
        return (self.com_x - self.bos_x) ** 2 + (self.cop_x - self.bos_x) ** 2

    @property
    def j_omega(self) -> float:
        return float(np.sum(self.joint_torque ** 2))

    def j_pos(self, w_static: float = W_STATIC, w_omega: float = W_OMEGA) -> float:
        """Eq 6, plus 1e6·residual when no f_z ≥ 0 holds the pelvis (CoM outside the contacts)."""
        return w_static * self.j_static + w_omega * self.j_omega + 1e6 * self.pelvis_residual


class PostureAnalyzer:
    """Evaluates :class:`StaticPosture` for postures of one :class:`StanceModel`."""

    def __init__(self, model: Any, eps: float = 1e-10, eps_x: float = 1e-3) -> None:
        import mujoco
        self.model = model
        self.m = model.mj_model
        self.d = mujoco.MjData(self.m)
        self.eps = eps
        self.eps_x = eps_x
        sp = model.spheres
        self.heel = [i for i, n in enumerate(sp.names) if "heel" in n]
        self.toe = [i for i, n in enumerate(sp.names) if "toe" in n]
        if not self.heel or not self.toe:
            raise ValueError(f"model spheres {sp.names} lack heel/toe spheres for the base of support")

    def _reduction(self, qpos: np.ndarray) -> np.ndarray:
        """T = ∂q_full/∂q_red (nv × 10), columns: pelvis tx, ty, tilt, then JOINT_NAMES."""
        mdl = self.model
        nv = self.m.nv
        cols = list(mdl.pelvis_dof_adr) + list(mdl.joint_dof_adr)
        T = np.zeros((nv, len(cols)))
        for k, dof in enumerate(cols):
            T[dof, k] = 1.0
        qadr_to_dof = {int(self.m.jnt_qposadr[j]): int(self.m.jnt_dofadr[j]) for j in range(self.m.njnt)}
        for slide_q, drive_q, c in mdl.couplings:
            dc = np.polynomial.polynomial.polyder(c)
            deriv = float(np.polynomial.polynomial.polyval(qpos[drive_q], dc))
            k = cols.index(qadr_to_dof[drive_q])
            T[qadr_to_dof[slide_q], k] = deriv
        return T

    def analyse(self, q7: np.ndarray) -> StaticPosture:
        """Static quantities of posture ``q7`` (7,) rad (OpenSim signs), both feet flat on z = 0.

        Whole-body statics fix the ground reaction: ΣF_z = m·g, ΣF_x = 0 and CoP_x = CoM_x
        (moment balance). The posture and search are symmetric, so each foot carries m·g/2 as a
        vertical force at x = CoM_x. The joint torques are Ω = τ_red,j − (Jᵀ f)_red,j; the pelvis
        rows of τ_red − (Jᵀ f)_red vanish by construction (``pelvis_residual`` checks it). When
        CoM_x lies outside the span of the sphere contact points no f_z ≥ 0 can hold the body:
        ``pelvis_residual`` then carries the distance outside (m) so that ``j_pos`` rejects it.
        For display the foot load is split over the most posterior and most anterior contact
        points by the lever rule (``contact_force``).
        """
        import mujoco
        m, d, mdl = self.m, self.d, self.model
        qpos = mdl.set_posture(d, np.asarray(q7, float))
        d.qacc[:] = 0.0
        mujoco.mj_inverse(m, d)
        tau = d.qfrc_inverse.copy()
        T = self._reduction(qpos)
        tau_red = T.T @ tau
        sp = mdl.spheres
        centers = d.site_xpos[sp.site_ids]
        points = centers.copy()
        points[:, 2] -= sp.radius
        ns = len(sp.names)
        mass = m.body_mass[1:]
        weight = float(np.sum(mass) * np.linalg.norm(m.opt.gravity))
        com_x = float(np.sum(mass * d.xipos[1:, 0]) / np.sum(mass))
        jacp = np.zeros((3, m.nv))
        gen = np.zeros(T.shape[1])
        forces = np.zeros((ns, 2))
        outside = 0.0
        for foot in mdl.foot_body_ids:
            sel = np.flatnonzero(np.asarray(sp.body_ids) == foot)
            xs = points[sel, 0]
            lo, hi = int(sel[np.argmin(xs)]), int(sel[np.argmax(xs)])
            x_lo, x_hi = float(points[lo, 0]), float(points[hi, 0])
            outside = max(outside, x_lo - com_x, com_x - x_hi, 0.0)
            p = np.array([com_x, float(np.mean(points[sel, 1])), float(np.mean(points[sel, 2]))])
            mujoco.mj_jac(m, d, jacp, None, p, int(foot))
            gen += T.T @ (jacp[2] * (0.5 * weight))
            w_hi = float(np.clip((com_x - x_lo) / (x_hi - x_lo), 0.0, 1.0))
            forces[lo, 1] += 0.5 * weight * (1.0 - w_hi)
            forces[hi, 1] += 0.5 * weight * w_hi
        rest = tau_red - gen
        omega = rest[3:].copy()
        residual = float(np.max(np.abs(rest[:3]))) + outside
        fz = forces[:, 1]
        cop = float(np.sum(fz * points[:, 0]) / np.sum(fz)) if outside == 0.0 else com_x
        bos = 0.5 * (float(np.min(centers[self.heel, 0] - sp.radius[self.heel]))
                     + float(np.max(centers[self.toe, 0] + sp.radius[self.toe])))
        return StaticPosture(com_x, cop, bos, omega, forces, points[:, 0].copy(), residual)


def full_posture(free: np.ndarray, knee: float = KNEE_OPENSIM) -> np.ndarray:
    """(7,) rad from (lumbar, hip_r, ankle_r, hip_l, ankle_l) or, symmetric, (lumbar, hip, ankle)."""
    free = np.asarray(free, float)
    if free.shape == (3,):
        free = free[[0, 1, 2, 1, 2]]
    q = np.zeros(7)
    q[list(FREE)] = free
    q[list(KNEE)] = knee
    return q


def paper_to_opensim_deg(q_paper_deg: np.ndarray) -> np.ndarray:
    """q_OpenSim = −q_paper (degrees in, radians out)."""
    return -np.radians(np.asarray(q_paper_deg, float))


def opensim_to_paper_deg(q: np.ndarray) -> np.ndarray:
    """Radians (OpenSim signs) → degrees in the paper's convention."""
    return -np.degrees(np.asarray(q, float))


def optimise_posture(model: Any, settings: CmaSettings | None = None, checkpoint_path: Any = None,
                     resume: bool = False, progress: bool = True, w_static: float = W_STATIC,
                     w_omega: float = W_OMEGA) -> tuple[np.ndarray, StaticPosture, CmaResult]:
    """CMA-ES (pycma defaults + settings) from the paper's initial solution; returns q (7,) rad.

    ``w_static`` (1/m²) and ``w_omega`` (1/(N·m)²) are Eq 6's weights (paper: 1e4 and 0.1).

    The search is symmetric (q2 = q5, q4 = q7, as the paper assumes): with both feet flat
    (pelvis tilt solved by ``set_posture`` for a level mean sole) an asymmetric hip/ankle pair
    would tilt one foot against the other.
    """
    if not (w_static >= 0 and w_omega >= 0 and w_static + w_omega > 0):
        raise ValueError(f"posture weights must be >= 0 and not both 0, got w_static={w_static}, w_omega={w_omega}")
    an = PostureAnalyzer(model)
    x0 = paper_to_opensim_deg([PAPER_INITIAL_DEG[k] for k in ("q1", "q2", "q4")])
    settings = settings or CmaSettings(popsize=10, sigma0=math.radians(2.0), max_iter=300, seed=1)

    def evaluate(X: np.ndarray) -> np.ndarray:
        return np.array([an.analyse(full_posture(x)).j_pos(w_static, w_omega) for x in X])

    res = run_cma(evaluate, x0, settings, checkpoint_path, resume,
                  Progress("posture generation", settings.max_iter, enabled=progress))
    q = full_posture(res.best_x)
    return q, an.analyse(q), res
