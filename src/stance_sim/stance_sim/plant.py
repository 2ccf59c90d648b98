"""The plant: N simulations of the stance model stepped together.

MuJoCo integrates the skeleton (``mujoco.batch.Batch``, persistent, stepped to the velocity stage
so that every bound field describes the current state); numpy computes the muscle forces (Millard
2012, one spatial tendon per muscle, applied as ``ctrl = -F_T`` on a motor actuator) and the foot
contact forces (Hunt–Crossley spheres, applied as a wrench at each foot body's centre of mass
through ``xfrc_applied``).

Order of operations inside one physics step of ``dt`` (the design note's §2.8 order):
  1. read L^MT and dL^MT/dt of the 70 tendons and the sphere states at t_n;
  2. fibre update over [t_{n-1}, t_n] (backward Euler) → tendon force F_T,n;
  3. contact forces from the same state;
  4. write ctrl and xfrc_applied, MuJoCo advances t_n → t_{n+1};
  5. activation a_n → a_{n+1} with the excitation held over the control tick.

Backends: ``backend='numba'`` (default when numba imports; ``STANCE_BACKEND`` overrides) runs
steps 2, 3 and 5 as compiled kernels (:mod:`stance_sim.kernels`), with the foot wrenches computed
together with the sphere forces from the same state (the state does not change before step 4);
``'numpy'`` is the reference. Same physics, same order; the two agree to round-off.

World frame: x anterior, y left, z up; ground plane z = 0. SI units.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import mujoco.batch
import numpy as np

from . import kernels
from .activation import activation_step, activation_step_rows
from .contact import ContactParams, PlantContact, normal_force, contact_geometry, foot_wrenches, sphere_forces
from .errors import ModelError
from .limits import LimitForces
from .model import JOINT_NAMES, StanceModel
from .muscles import MillardMuscles, MuscleParams
from .timing import ticks

#: CoM height below which the model has collapsed (paper, "Variable design").
COM_FAIL_HEIGHT = 0.4
#: Joint speeds above this (rad/s) or non-finite states end an episode as 'diverged'.
DIVERGED_SPEED = 200.0
#: MillardMuscles state arrays (B, 70) that a failed (frozen) simulation keeps.
_MUSCLE_STATE = ("fiber_length", "fiber_length_prev", "fiber_velocity", "tendon_force", "pennation")


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b over the last axis (3): np.cross's arithmetic without its axis handling overhead."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    np.subtract(ay * bz, az * by, out=out[..., 0])
    np.subtract(az * bx, ax * bz, out=out[..., 1])
    np.subtract(ax * by, ay * bx, out=out[..., 2])
    return out


def _as_index(ids: np.ndarray) -> slice | np.ndarray:
    """A contiguous ascending id range as a slice (views instead of fancy-index copies), else ids."""
    ids = np.asarray(ids)
    if ids.size and np.array_equal(ids, np.arange(ids[0], ids[0] + ids.size)):
        return slice(int(ids[0]), int(ids[0]) + ids.size)
    return ids


@dataclass
class Sensing:
    """Everything the plant reports at one control tick, for B simulations (SI units, world frame)."""

    t: np.ndarray                 # (B,) s
    mt_length: np.ndarray         # (B,70) m
    mt_velocity: np.ndarray       # (B,70) m/s, lengthening positive
    fiber_length: np.ndarray      # (B,70) m
    fiber_velocity: np.ndarray    # (B,70) m/s
    tendon_force: np.ndarray      # (B,70) N
    activation: np.ndarray        # (B,70)
    excitation: np.ndarray        # (B,70) excitation applied over the tick that ended here
    q: np.ndarray                 # (B,7) rad, JOINT_NAMES order (OpenSim signs)
    qdot: np.ndarray              # (B,7) rad/s
    pelvis: np.ndarray            # (B,3) pelvis_tx m, pelvis_ty m, pelvis_tilt rad
    pelvis_vel: np.ndarray        # (B,3)
    com: np.ndarray               # (B,3) m
    com_vel: np.ndarray           # (B,3) m/s
    cop: np.ndarray               # (B,3) m, on the ground (z = 0); nan when no load
    grf: np.ndarray               # (B,2,6) [right, left] force N (3) and torque about the world origin N·m (3)
    sphere_force: np.ndarray      # (B,S,3) N, per contact sphere
    failed: np.ndarray            # (B,) bool
    fail_time: np.ndarray         # (B,) s, nan while standing
    fail_reason: list = field(default_factory=list)  # (B,) str, '' while standing

    def row(self, i: int) -> "Sensing":
        """The sensing of simulation i as a batch of one (copies)."""
        kw = {}
        for name, value in self.__dict__.items():
            if name == "fail_reason":
                kw[name] = [value[i]]
            else:
                kw[name] = np.array(value[i : i + 1], copy=True)
        return Sensing(**kw)


class Plant:
    """N simulations of the stance model, advanced one control tick at a time.

    Args:
        model: the loaded stance model.
        n_sims: number of simulations B.
        dt: physics time step in s (0.5 ms default; the contact friction damper needs ≤ ~0.9 ms).
        control_period: s between control ticks; a multiple of dt.
        tendon: 'compliant' (Millard damped equilibrium) or 'rigid'.
        contact: Hunt–Crossley and friction parameters (OpenSim form by default).
        nthread: MuJoCo batch threads (None → min(n_sims, 2); 0 → all CPUs).
        failure_spheres: names of the contact spheres whose zero normal force is a failure event
            (paper: heel or toe); None → every sphere whose name contains 'heel' or 'toe'.
        muscle_params: muscle parameters (None → the model card's).
        backend: 'numba' (compiled kernels) or 'numpy' (reference); None → ``STANCE_BACKEND`` or
            numba when importable.
        limit_forces: apply the model card's coordinate limit forces (knees, lumbar; OpenSim
            CoordinateLimitForce). None → those the card enables; False → none; True → all.
        freeze_failed: a simulation stops stepping at its first failure event (True; the batch
            then spends nothing on it) or keeps simulating with the event recorded (False). A
            diverged simulation always stops.
    """

    def __init__(
        self,
        model: StanceModel,
        n_sims: int = 1,
        dt: float = 0.0005,
        control_period: float = 0.001,
        tendon: str = "compliant",
        contact: ContactParams | None = None,
        nthread: int | None = None,
        failure_spheres: tuple[str, ...] | None = None,
        muscle_params: MuscleParams | None = None,
        backend: str | None = None,
        limit_forces: bool | None = None,
        freeze_failed: bool = True,
    ) -> None:
        if n_sims < 1:
            raise ValueError(f"n_sims must be >= 1, got {n_sims}")
        if not (dt > 0 and np.isfinite(dt)):
            raise ValueError(f"dt must be a positive number of seconds, got {dt}")
        self.model = model
        self.n_sims = int(n_sims)
        self.dt = float(dt)
        self.control_period = float(control_period)
        self.substeps = ticks(self.control_period, self.dt)
        if self.substeps < 1:
            raise ValueError("control_period must be at least one physics step")
        self.contact = contact or ContactParams()
        self.backend = kernels.select_backend(backend)
        mjm = mujoco.MjModel.from_xml_path(str(model.xml_path))
        mjm.opt.timestep = self.dt
        self.mj_model = mjm
        self._scratch = mujoco.MjData(mjm)
        nthread = min(self.n_sims, 2) if nthread is None else nthread
        self.batch = mujoco.batch.Batch(mjm, self.n_sims, nthread, persistent=True)

        self.n_muscles = len(model.muscle_names)
        self._tendon_ids = np.array(
            [mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_TENDON, n) for n in model.muscle_names]
        )
        self._actuator_ids = np.array(
            [mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_ACTUATOR, n) for n in model.muscle_names]
        )
        if (self._tendon_ids < 0).any() or (self._actuator_ids < 0).any():
            missing = [n for n, t, a in zip(model.muscle_names, self._tendon_ids, self._actuator_ids) if t < 0 or a < 0]
            raise ModelError(f"model {model.xml_path} lacks tendon/actuator for muscles {missing[:5]}")
        params = muscle_params if muscle_params is not None else MuscleParams.from_arrays(
            **model.params, names=model.muscle_names)
        self.muscles = MillardMuscles(params, self.n_sims, self.dt, tendon=tendon, backend=self.backend)
        self._tendon_cols = _as_index(self._tendon_ids)      # slice when the ids are 0..69
        self._actuator_cols = _as_index(self._actuator_ids)
        self.vmax_mps = np.asarray(params.vmax) * np.asarray(params.l_o)

        sp = model.spheres
        self._sphere_site_ids = np.asarray(sp.site_ids)
        self._sphere_body_ids = np.asarray(sp.body_ids)
        self._sphere_radius = np.asarray(sp.radius, dtype=float)
        self._sphere_foot = np.array([0 if b == model.foot_body_ids[0] else 1 for b in sp.body_ids])  # 0 right, 1 left
        self._foot_spheres = [np.flatnonzero(self._sphere_foot == f) for f in (0, 1)]
        self.sphere_names = tuple(sp.names)
        self._foot_body_ids = np.asarray(model.foot_body_ids)
        self._root_of_sphere = mjm.body_rootid[self._sphere_body_ids]
        names = failure_spheres
        if names is None:
            names = tuple(n for n in self.sphere_names if ("heel" in n or "toe" in n) and "small" not in n)
        unknown = set(names) - set(self.sphere_names)
        if unknown:
            raise ValueError(f"failure_spheres {sorted(unknown)} are not contact spheres of the model ({self.sphere_names})")
        self._fail_sphere_idx = np.array([self.sphere_names.index(n) for n in names], dtype=int)
        self._fail_labels = [self.sphere_names[k].replace("sphere_", "") + "_off" for k in self._fail_sphere_idx]
        self._plant_contact = PlantContact(self._sphere_site_ids, self._sphere_body_ids, self._root_of_sphere,
                                           self._sphere_radius, self._sphere_foot, self._foot_body_ids,
                                           self.contact, backend=self.backend)
        self._foot_wrench: np.ndarray | None = None   # (B,2,6), numba backend: from _compute_contact

        card_limits = model.card.get("limit_forces", {}) if isinstance(model.card, dict) else {}
        if limit_forces is False:
            card_limits = {}
        self.limits = LimitForces.from_card(card_limits, enabled_only=limit_forces is None)
        jids = [mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_JOINT, c) for c in self.limits.coordinates]
        if any(j < 0 for j in jids):
            raise ModelError(f"limit force coordinates {self.limits.coordinates} not all joints of {model.xml_path}")
        self._limit_q_adr = mjm.jnt_qposadr[jids] if jids else np.zeros(0, int)
        self._limit_v_adr = mjm.jnt_dofadr[jids] if jids else np.zeros(0, int)
        self._q_adr = np.asarray(model.joint_qpos_adr)
        self._v_adr = np.asarray(model.joint_dof_adr)
        self._pelvis_q_adr = np.asarray(model.pelvis_qpos_adr)
        self._pelvis_v_adr = np.asarray(model.pelvis_dof_adr)
        self._body_mass = mjm.body_mass.copy()
        self._total_mass = float(self._body_mass.sum())
        self._body_root = mjm.body_rootid.copy()

        b = self.batch
        self._qpos = b.bind("qpos")
        self._qvel = b.bind("qvel")
        self._ctrl = b.bind("ctrl")
        self._xfrc = b.bind("xfrc_applied")
        self._qfrc = b.bind("qfrc_applied")
        self._ten_length = b.bind("ten_length")
        self._ten_velocity = b.bind("ten_velocity")
        self._site_xpos = b.bind("site_xpos")
        self._xipos = b.bind("xipos")
        self._cvel = b.bind("cvel")
        self._subtree_com = b.bind("subtree_com")
        self._time = b.bind("time")

        self.time = 0.0
        self._excitation = np.full((self.n_sims, self.n_muscles), 0.01)
        self.activation = np.full((self.n_sims, self.n_muscles), 0.01)
        self.freeze_failed = bool(freeze_failed)
        self.failed = np.zeros(self.n_sims, dtype=bool)
        self.diverged = np.zeros(self.n_sims, dtype=bool)
        self.fail_time = np.full(self.n_sims, np.nan)
        self.fail_reason = [""] * self.n_sims
        self._sphere_force = np.zeros((self.n_sims, len(self.sphere_names), 3))
        self._sphere_point = np.zeros((self.n_sims, len(self.sphere_names), 3))
        self._last_sensing: Sensing | None = None
        self._reset_done = False

    # ------------------------------------------------------------------ geometry helpers
    def _posture_qpos(self, q7: np.ndarray, penetration: float) -> np.ndarray:
        """qpos with the 7 joint angles and both feet flat on the ground (rows of q7)."""
        q7 = np.atleast_2d(np.asarray(q7, dtype=float))
        out = np.empty((q7.shape[0], self.mj_model.nq))
        for i, row in enumerate(q7):
            mujoco.mj_resetData(self.mj_model, self._scratch)
            out[i] = self.model.set_posture(self._scratch, row, penetration=penetration)
        return out

    def mt_lengths_at(self, posture: np.ndarray) -> np.ndarray:
        """Musculotendon lengths (B,70) in m with the model placed in each posture (B,7) rad."""
        qpos = self._posture_qpos(posture, penetration=0.0)
        out = np.empty((qpos.shape[0], self.n_muscles))
        for i, row in enumerate(qpos):
            self._scratch.qpos[:] = row
            self._scratch.qvel[:] = 0
            mujoco.mj_fwdPosition(self.mj_model, self._scratch)
            out[i] = self._scratch.ten_length[self._tendon_ids]
        return out

    def _broadcast(self, x, shape, name: str) -> np.ndarray:
        arr = np.asarray(x, dtype=float)
        try:
            arr = np.broadcast_to(arr, shape).copy()
        except ValueError as exc:
            raise ValueError(f"{name} must broadcast to {shape}, got shape {np.shape(x)}") from exc
        if not np.isfinite(arr).all():
            raise ValueError(f"{name} contains NaN or inf")
        return arr

    # ------------------------------------------------------------------ episode control
    def reset(self, posture: np.ndarray, activation=0.01, penetration: float | None = None) -> Sensing:
        """Place every simulation at rest in ``posture`` (B,7) rad with the feet flat on the ground.

        The body is lowered until the spheres' resting normal forces sum to its weight (default), or
        so that the lowest sphere point penetrates by ``penetration`` m when given; the
        muscles start in static equilibrium at ``activation`` (B,70) (scalar allowed), and the
        failure state is cleared.
        """
        posture = self._broadcast(posture, (self.n_sims, len(JOINT_NAMES)), "posture")
        act = self._broadcast(activation, (self.n_sims, self.n_muscles), "activation")
        self.batch.reset(stage=mujoco.mjtStage.mjSTAGE_NONE)
        self._qpos[:] = self._posture_qpos(posture, 0.0 if penetration is None else penetration)
        self._qvel[:] = 0.0
        self._ctrl[:] = 0.0
        self._xfrc[:] = 0.0
        self._qfrc[:] = 0.0
        self.batch.forward(stage=mujoco.mjtStage.mjSTAGE_VEL)
        if penetration is None:
            # lower each body until its spheres, at rest, carry exactly its weight
            self._qpos[:, self._pelvis_q_adr[1]] -= self._weight_bearing_drop()
            self.batch.forward(stage=mujoco.mjtStage.mjSTAGE_VEL)
        self.time = 0.0
        self.activation = np.clip(act, 0.01, 1.0)
        self._excitation = self.activation.copy()
        self.failed[:] = False
        self.diverged[:] = False
        self.fail_time[:] = np.nan
        self.fail_reason = [""] * self.n_sims
        L = self._ten_length[:, self._tendon_ids]
        self.muscles.equilibrate(L, self.activation)
        self._compute_contact()
        self._reset_done = True
        self._last_sensing = self._sense()
        return self._last_sensing

    def _weight_bearing_drop(self) -> np.ndarray:
        """Vertical drop dz (B,) m after which the resting spheres' normal forces sum to the weight.

        The sphere heights come from the current (posed, lowest point at z = 0) state; the sum of
        Hunt–Crossley forces at zero penetration rate is monotone in dz, so bisection converges.
        """
        weight = self._total_mass * abs(self.mj_model.opt.gravity[2])
        h0 = self._sphere_radius[None, :] - self._site_xpos[:, self._sphere_site_ids, 2]  # (B,S)
        lo = np.zeros(self.n_sims)
        hi = np.full(self.n_sims, 0.01)
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            total = normal_force(h0 + mid[:, None], 0.0, self._sphere_radius[None, :], self.contact).sum(axis=1)
            heavy = total > weight
            hi = np.where(heavy, mid, hi)
            lo = np.where(heavy, lo, mid)
        return 0.5 * (lo + hi)

    def static_penetration(self) -> float:
        """Penetration (m) at which the spheres, sharing the body weight evenly, carry it."""
        weight = self._total_mass * abs(self.mj_model.opt.gravity[2])
        per = weight / len(self._sphere_radius)
        from .contact import penetration_for_load

        return float(np.mean(penetration_for_load(per, self._sphere_radius, self.contact)))

    def step(self, excitation: np.ndarray) -> Sensing:
        """Advance all running simulations by one control period with ``excitation`` (B,70) held."""
        if not self._reset_done:
            raise RuntimeError("Plant.step called before reset()")
        u = np.asarray(excitation, dtype=float)
        if u.shape != (self.n_sims, self.n_muscles):
            u = self._broadcast(u, (self.n_sims, self.n_muscles), "excitation")
        u = np.where(np.isfinite(u), u, 0.01)
        running = ~self.frozen
        self._excitation = np.where(running[:, None], u, self._excitation)
        ids = np.flatnonzero(running)
        for sub in range(self.substeps):
            if ids.size == 0:
                break
            self._apply_forces()
            if ids.size == self.n_sims:
                self.batch.step(stage=mujoco.mjtStage.mjSTAGE_VEL)
            else:
                self.batch.step(ids=ids, stage=mujoco.mjtStage.mjSTAGE_VEL)
            if self.backend == "numba":
                self.activation = activation_step_rows(self.activation, self._excitation, self.dt,
                                                       running, backend="numba")
            else:
                new_act = activation_step(self.activation, self._excitation, self.dt, backend="numpy")
                self.activation = np.where(running[:, None], new_act, self.activation)
            self._update_muscles()
            self._compute_contact()
            self._check_diverged(ids, round(self.time + (sub + 1) * self.dt, 12))
            running = ~self.frozen
            ids = np.flatnonzero(running)
        self.time = round(self.time + self.control_period, 12)
        self._check_failures(self.time)
        self._last_sensing = self._sense()
        return self._last_sensing

    # ------------------------------------------------------------------ internals
    def _update_muscles(self) -> None:
        """Fibre update (backward Euler over the last step) at the current L^MT and activation."""
        L = self._ten_length[:, self._tendon_cols]
        Ldot = self._ten_velocity[:, self._tendon_cols]
        m = self.muscles
        frozen = np.flatnonzero(self.frozen)
        if frozen.size:  # a failed row keeps its muscle state: results never depend on the batch
            saved = [getattr(m, f)[frozen].copy() for f in _MUSCLE_STATE]
        m.step(L, Ldot, self.activation)
        if frozen.size:
            for name, value in zip(_MUSCLE_STATE, saved):
                getattr(m, name)[frozen] = value

    def _apply_forces(self) -> None:
        """Write the muscle, contact and limit forces of the current state for the next MuJoCo step."""
        if len(self.limits):
            self._qfrc[:, self._limit_v_adr] = self.limits.torque(self._qpos[:, self._limit_q_adr],
                                                                  self._qvel[:, self._limit_v_adr])
        if isinstance(self._actuator_cols, slice):
            np.negative(self.muscles.tendon_force, out=self._ctrl[:, self._actuator_cols])
        else:
            self._ctrl[:, self._actuator_cols] = -self.muscles.tendon_force
        if self._foot_wrench is not None:
            wrench = self._foot_wrench    # same state: computed with the sphere forces
        else:
            com = self._xipos[:, self._foot_body_ids, :]  # (B,2,3) foot body CoM
            wrench = foot_wrenches(self._sphere_force, self._sphere_point, com, self._sphere_foot,
                                   backend="numpy")
        xfrc = self._xfrc
        xfrc[:] = 0.0
        xfrc[:, self._foot_body_ids, :] = wrench

    def _point_velocity(self, body_ids: np.ndarray, points: np.ndarray) -> np.ndarray:
        """World-frame velocity (B,S,3) of points (B,S,3) fixed to bodies (S,)."""
        cvel = self._cvel[:, body_ids, :]  # (B,S,6) [angular, linear] at the root subtree CoM
        root_com = self._subtree_com[:, self._body_root[body_ids], :]
        return cvel[..., 3:] + _cross(cvel[..., :3], points - root_com)

    def _compute_contact(self) -> None:
        if self.backend == "numba":
            self._sphere_force, self._sphere_point, self._foot_wrench = self._plant_contact(
                self._site_xpos, self._cvel, self._subtree_com, self._xipos)
            return
        centers = self._site_xpos[:, self._sphere_site_ids, :]
        _, point = contact_geometry(centers, self._sphere_radius)
        vel = self._point_velocity(self._sphere_body_ids, point)
        force, point = sphere_forces(centers, vel, self._sphere_radius, self.contact, backend="numpy")
        self._sphere_force = force
        self._sphere_point = point

    def _check_diverged(self, ids: np.ndarray, t: float) -> None:
        """End the episodes of ``ids`` whose state is non-finite or runaway, stamped at time t (s)."""
        if ids.size == 0:
            return
        if self.backend == "numba":
            bad = np.empty(ids.size, dtype=np.bool_)
            kernels.diverged_rows(self._qpos, self._qvel, self.muscles.tendon_force, ids, DIVERGED_SPEED, bad)
        else:
            every = ids.size == self.n_sims
            q = self._qpos if every else self._qpos[ids]
            v = self._qvel if every else self._qvel[ids]
            tf = self.muscles.tendon_force if every else self.muscles.tendon_force[ids]
            bad = ~(np.isfinite(q).all(axis=1) & np.isfinite(v).all(axis=1))
            bad |= np.abs(v).max(axis=1) > DIVERGED_SPEED
            bad |= ~np.isfinite(tf).all(axis=1)
        status = getattr(self.batch, "status", None)   # (nsim,) live, nonzero: MuJoCo raised in the last call
        if status is not None:
            bad |= np.asarray(status)[ids] != 0
        else:
            bad |= np.array([bool(self.batch.error(i)) for i in ids.tolist()], dtype=bool)
        for i in ids[bad].tolist():
            self._fail(i, t, "diverged")

    def _check_failures(self, t: float) -> None:
        com_low = self._subtree_com[:, 0, 2] < COM_FAIL_HEIGHT
        off = self._sphere_force[:, self._fail_sphere_idx, 2] <= 0.0   # (B, n_fail_spheres)
        new = ~self.failed & (com_low | off.any(axis=1))
        for i in np.flatnonzero(new).tolist():   # only the simulations failing at this tick
            if com_low[i]:
                self._fail(i, t, "com_low")
            else:
                self._fail(i, t, self._fail_labels[int(np.argmax(off[i]))])

    @property
    def frozen(self) -> np.ndarray:
        """(B,) bool: simulations that no longer step (failed and frozen, or diverged)."""
        return self.failed | self.diverged if self.freeze_failed else self.diverged.copy()

    def _fail(self, i: int, t: float, reason: str) -> None:
        if reason == "diverged":
            self.diverged[i] = True
        if self.failed[i]:
            return
        self.failed[i] = True
        self.fail_time[i] = t
        self.fail_reason[i] = reason

    def _com_velocity(self) -> np.ndarray:
        nb = self.mj_model.nbody
        bodies = np.arange(1, nb)
        v = self._point_velocity(bodies, self._xipos[:, 1:, :])
        m = self._body_mass[1:]
        return (v * m[None, :, None]).sum(axis=1) / self._total_mass

    def _sense(self) -> Sensing:
        B = self.n_sims
        force, point = self._sphere_force, self._sphere_point
        grf = np.zeros((B, 2, 6))
        torque = _cross(point, force)
        for foot, sel in enumerate(self._foot_spheres):
            grf[:, foot, :3] = force[:, sel, :].sum(axis=1)
            grf[:, foot, 3:] = torque[:, sel, :].sum(axis=1)
        total = grf.sum(axis=1)
        fz = total[:, 2]
        with np.errstate(invalid="ignore", divide="ignore"):
            cop = np.stack([-total[:, 4] / fz, total[:, 3] / fz, np.zeros(B)], axis=1)
        cop[fz <= 0] = np.nan
        m = self.muscles
        return Sensing(
            t=np.full(B, self.time),
            mt_length=self._ten_length[:, self._tendon_ids].copy(),
            mt_velocity=self._ten_velocity[:, self._tendon_ids].copy(),
            fiber_length=m.fiber_length.copy(),
            fiber_velocity=m.fiber_velocity.copy(),
            tendon_force=m.tendon_force.copy(),
            activation=self.activation.copy(),
            excitation=self._excitation.copy(),
            q=self._qpos[:, self._q_adr].copy(),
            qdot=self._qvel[:, self._v_adr].copy(),
            pelvis=self._qpos[:, self._pelvis_q_adr].copy(),
            pelvis_vel=self._qvel[:, self._pelvis_v_adr].copy(),
            com=self._subtree_com[:, 0, :].copy(),
            com_vel=self._com_velocity(),
            cop=cop,
            grf=grf,
            sphere_force=force.copy(),
            failed=self.failed.copy(),
            fail_time=self.fail_time.copy(),
            fail_reason=list(self.fail_reason),
        )

    @property
    def sensing(self) -> Sensing:
        """The sensing of the last reset/step."""
        if self._last_sensing is None:
            raise RuntimeError("no sensing before reset()")
        return self._last_sensing
