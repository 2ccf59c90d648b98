"""The plant's vestibular and visual signals: HAT orientation and rate, the head point's motion.

Frames (SI units): world x anterior, y left, z up; the ground is z = 0 and the base of support is
centred at x = 0 (``StanceModel.set_posture``), so world x is the room's AP axis. The IMU frame
``head`` is fixed to the HAT (head–arms–trunk, MuJoCo body ``torso``) at the head point
:data:`HEAD_POINT` with the HAT's axes: x anterior, y left, z up when the body is upright (all
coordinates zero). Per simulation and control tick the plant reports (:class:`stance_sim.physics.plant.Sensing`,
the ``stance/imu`` and ``stance/head_*`` topics), as one row of :data:`WIDTH` doubles:

  imu_orientation (4)         w, x, y, z: the HAT frame's rotation in the world (MuJoCo ``xquat``)
  imu_angular_velocity (3)    rad/s in the HAT frame: Rᵀ·ω_world
  imu_linear_acceleration (3) m/s² in the HAT frame: the specific force Rᵀ·(a − g) of the head point
                              (REP 145: +9.81 along z when upright at rest); a is the head point's
                              mean acceleration over the tick that just ended (its velocity change
                              divided by the control period), 0 at a reset
  head_position (3)           m, world (room) frame
  head_velocity (3)           m/s, world frame

The controller's vestibular inputs come from the IMU values through :func:`vestibular_inputs`:
HAT pitch θ = atan2(R₀₂, R₂₂) (rad, + = forward lean: the HAT's z axis tilted anterior; 0 upright)
and its rate θ̇ = (R·ω_HAT)_y (rad/s); the visual inputs are the head's AP position and velocity,
``head_position[0]`` and ``head_velocity[0]``. Direct-mode episodes and the controller node call
the same compiled function on the same doubles, so they agree bit for bit::

  from stance_sim.physics import sensors
  row = plant.sensing.imu_orientation[0], plant.sensing.imu_angular_velocity[0]
  pitch, rate = sensors.vestibular_inputs(*row)          # rad, rad/s

Head point: 0.65 m above the lumbar joint along the HAT's z axis, i.e. at ear height
(≈ 1.68 m upright = 0.935 H for the generic gait2392 subject, H = 1.80 m; the midpoint of the
chin, 0.870 H, and the vertex, 1.000 H, of Winter's segment proportions, Biomechanics and Motor
Control of Human Movement, 4th ed., 2009, Fig. 4.1): where the vestibular organs and the eyes are.
"""
from __future__ import annotations

import math

import numpy as np

from . import mjc
from .kernels import jit

#: MuJoCo body carrying the IMU (the HAT segment)
HAT_BODY = "torso"
#: head point (m) in the HAT frame: origin of the IMU frame and the visual signal
HEAD_POINT = (0.0, 0.0, 0.65)
#: IMU frame name (``header.frame_id`` of the Imu messages)
IMU_FRAME = "head"
#: doubles per simulation in a channel row, and where each quantity sits
WIDTH = 16
SLICES = {"imu_orientation": slice(0, 4), "imu_angular_velocity": slice(4, 7),
          "imu_linear_acceleration": slice(7, 10), "head_position": slice(10, 13),
          "head_velocity": slice(13, 16)}
_O_VEL = 13


def sensor_spec(mj_model) -> tuple[np.ndarray, np.ndarray]:
    """(int64 [hat body id, its root body id, nbody], float64 [head point (3) m, gravity (3) m/s²])."""
    import mujoco

    hat = mujoco.mj_name2id(mj_model, mujoco.mjtObj.mjOBJ_BODY, HAT_BODY)
    if hat < 0:
        raise ValueError(f"the model has no body {HAT_BODY!r} (the HAT) to carry the IMU")
    ints = np.array([hat, int(mj_model.body_rootid[hat]), mj_model.nbody], dtype=np.int64)
    return ints, np.concatenate([np.asarray(HEAD_POINT, dtype=float), np.asarray(mj_model.opt.gravity, dtype=float)])


@jit
def channels_row(addr, spec_i, spec_f, period, out):
    """The channel row (:data:`WIDTH`, see module) of one MjData at its current position/velocity
    stage into ``out``. With ``period`` > 0 the acceleration is (v − v_prev)/period, v_prev being
    the head velocity already in ``out`` (the previous tick's row); ``period`` ≤ 0 gives a = 0."""
    nb = spec_i[2]
    h = spec_i[0]
    r = spec_i[1]
    xpos = mjc.f64_array(addr[mjc.F_XPOS], nb * 3)
    xmat = mjc.f64_array(addr[mjc.F_XMAT], nb * 9)
    xquat = mjc.f64_array(addr[mjc.F_XQUAT], nb * 4)
    cvel = mjc.f64_array(addr[mjc.F_CVEL], nb * 6)
    com = mjc.f64_array(addr[mjc.F_SUBTREE_COM], nb * 3)
    R = xmat[9 * h: 9 * h + 9]
    for c in range(4):
        out[c] = xquat[4 * h + c]
    w0 = cvel[6 * h]
    w1 = cvel[6 * h + 1]
    w2 = cvel[6 * h + 2]
    # body-frame angular velocity Rᵀ ω
    out[4] = R[0] * w0 + R[3] * w1 + R[6] * w2
    out[5] = R[1] * w0 + R[4] * w1 + R[7] * w2
    out[6] = R[2] * w0 + R[5] * w1 + R[8] * w2
    # head point in the world
    ox = spec_f[0]
    oy = spec_f[1]
    oz = spec_f[2]
    px = xpos[3 * h] + (R[0] * ox + R[1] * oy + R[2] * oz)
    py = xpos[3 * h + 1] + (R[3] * ox + R[4] * oy + R[5] * oz)
    pz = xpos[3 * h + 2] + (R[6] * ox + R[7] * oy + R[8] * oz)
    dx = px - com[3 * r]
    dy = py - com[3 * r + 1]
    dz = pz - com[3 * r + 2]
    vx = cvel[6 * h + 3] + (w1 * dz - w2 * dy)
    vy = cvel[6 * h + 4] + (w2 * dx - w0 * dz)
    vz = cvel[6 * h + 5] + (w0 * dy - w1 * dx)
    if period > 0.0:
        ax = (vx - out[_O_VEL]) / period
        ay = (vy - out[_O_VEL + 1]) / period
        az = (vz - out[_O_VEL + 2]) / period
    else:
        ax = 0.0
        ay = 0.0
        az = 0.0
    # specific force a − g, in the HAT frame
    fx = ax - spec_f[3]
    fy = ay - spec_f[4]
    fz = az - spec_f[5]
    out[7] = R[0] * fx + R[3] * fy + R[6] * fz
    out[8] = R[1] * fx + R[4] * fy + R[7] * fz
    out[9] = R[2] * fx + R[5] * fy + R[8] * fz
    out[10] = px
    out[11] = py
    out[12] = pz
    out[13] = vx
    out[14] = vy
    out[15] = vz


def channels_numpy(d, spec_i: np.ndarray, spec_f: np.ndarray, period: float, out: np.ndarray) -> None:
    """:func:`channels_row` written with numpy on a ``mujoco.MjData`` (the reference backend)."""
    h, r = int(spec_i[0]), int(spec_i[1])
    R = d.xmat[h].reshape(3, 3)
    w = d.cvel[h, :3]
    p = d.xpos[h] + R @ spec_f[:3]
    v = d.cvel[h, 3:] + np.cross(w, p - d.subtree_com[r])
    a = (v - out[_O_VEL:_O_VEL + 3]) / period if period > 0 else np.zeros(3)
    out[0:4] = d.xquat[h]
    out[4:7] = R.T @ w
    out[7:10] = R.T @ (a - spec_f[3:6])
    out[10:13] = p
    out[13:16] = v


@jit
def pitch_of(q):
    """HAT pitch (rad, + forward lean) from a quaternion (w, x, y, z): atan2(R₀₂, R₂₂)."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    r02 = 2.0 * (x * z + w * y)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    return math.atan2(r02, r22)


@jit
def pitch_rate_of(q, gyro):
    """HAT pitch rate (rad/s): the world-frame y component of the body rate ``gyro`` (R·ω)_y."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    r10 = 2.0 * (x * y + w * z)
    r11 = 1.0 - 2.0 * (x * x + z * z)
    r12 = 2.0 * (y * z - w * x)
    return r10 * gyro[0] + r11 * gyro[1] + r12 * gyro[2]


@jit
def vestibular_inputs(q, gyro):
    """(pitch rad, pitch rate rad/s) of the HAT from the IMU orientation (w, x, y, z) and body rate."""
    return pitch_of(q), pitch_rate_of(q, gyro)
