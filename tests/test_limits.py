"""Coordinate limit forces: the plant's implementation against OpenSim's CoordinateLimitForce."""
import math

import numpy as np
import pytest

from conftest import require_opensim
from stance_sim.physics.limits import LimitForces, step_up
from stance_sim.physics.model import load_model


def test_step_up_is_simbody_quintic():
    x = np.linspace(-0.5, 1.5, 201)
    y = step_up(x)
    assert (y[x <= 0] == 0).all() and (y[x >= 1] == 1).all()
    inside = (x > 0) & (x < 1)
    t = x[inside]
    np.testing.assert_allclose(y[inside], 10 * t**3 - 15 * t**4 + 6 * t**5, rtol=1e-14)
    assert np.all(np.diff(y) >= 0)


def test_card_enables_knee_and_lumbar_limits():
    lim = LimitForces.from_card(load_model().card["limit_forces"])
    assert set(lim.coordinates) == {"knee_angle_r", "knee_angle_l", "lumbar_extension"}


def test_limit_torque_matches_opensim(osim_paths):
    osim = require_opensim()
    toy, _ = osim_paths
    card = load_model().card["limit_forces"]
    lim = LimitForces.from_card(card)
    m = osim.Model(str(toy))
    s = m.initSystem()
    cs = m.getCoordinateSet()
    for k, name in enumerate(lim.names):
        f = osim.CoordinateLimitForce.safeDownCast(m.getForceSet().get(name))
        c = cs.get(lim.coordinates[k])
        c.setLocked(s, False)
        qs = np.radians(np.concatenate([np.linspace(-130, 40, 69), [-5.0, -4.0, -1.0, 25.0, 30.0, -35.0, -40.0]]))
        for q in qs:
            for v in (-2.0, 0.0, 0.7):
                c.setValue(s, float(q), False)
                c.setSpeedValue(s, v)
                m.realizeVelocity(s)
                ref = f.calcLimitForce(s)
                qq = np.zeros((1, len(lim)))
                vv = np.zeros((1, len(lim)))
                qq[0, :] = 0.5 * (lim.upper + lim.lower)
                qq[0, k], vv[0, k] = q, v
                got = lim.torque(qq, vv)[0, k]
                assert got == pytest.approx(ref, rel=1e-9, abs=1e-9), (name, math.degrees(q), v, got, ref)


def test_plant_applies_limit_torques():
    """The plant writes exactly LimitForces.torque of the current state on the limited joints."""
    import mujoco

    from stance_sim.physics.plant import Plant

    model = load_model()
    q = model.posture_vector()
    q[2] = q[5] = np.radians(2.0)   # knees 2° hyperextended: deep inside the limit's transition
    p = Plant(model, 1, control_period=0.0005, freeze_failed=False)   # one physics step per tick
    assert p.limits.coordinates
    p.reset(q, 0.05)
    for _ in range(20):
        p.step(np.full((1, 70), 0.05))
    qpos, qvel = p.data[0].qpos.copy(), p.data[0].qvel.copy()   # the state the next step's forces see
    p.step(np.full((1, 70), 0.05))
    qfrc = p.data[0].qfrc_applied
    mjm = p.mj_model
    jid = [mujoco.mj_name2id(mjm, mujoco.mjtObj.mjOBJ_JOINT, c) for c in p.limits.coordinates]
    expect = p.limits.torque(qpos[mjm.jnt_qposadr[jid]][None], qvel[mjm.jnt_dofadr[jid]][None])[0]
    np.testing.assert_array_equal(qfrc[mjm.jnt_dofadr[jid]], expect)
    knee = [k for k, c in enumerate(p.limits.coordinates) if c.startswith("knee")]
    assert (expect[knee] < -20.0).all()   # pushes the knees into flexion
    off = Plant(model, 1, limit_forces=False)
    assert not off.limits.coordinates
