"""Real episodes at toy scale: u_ff search on a 2×2 grid, direct mode vs packed rows, posture statics."""
from __future__ import annotations

import numpy as np
import pytest

episode = pytest.importorskip("stance_controller.episode")
from stance_sim.physics.model import load_model  # noqa: E402

from stance_optimizer import uff_search as U  # noqa: E402
from stance_optimizer.evaluators import DirectBackend, EpisodeEvaluator  # noqa: E402
from stance_optimizer.posture import PostureAnalyzer, full_posture  # noqa: E402


@pytest.fixture(scope="module")
def model():
    return load_model()


def test_posture_statics_symmetric_and_balanced(model):
    an = PostureAnalyzer(model)
    s = an.analyse(full_posture(np.radians([-5.0, 5.0, 2.0])))
    assert s.pelvis_residual < 1e-6
    np.testing.assert_allclose(s.joint_torque[[1, 2, 3]], s.joint_torque[[4, 5, 6]], rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(s.contact_force[:4], s.contact_force[4:], rtol=1e-6, atol=1e-6)
    mass = model.mj_model.body_mass[1:].sum()
    assert s.contact_force[:, 1].sum() == pytest.approx(mass * 9.81, rel=2e-3)
    assert s.contact_force[:, 0].sum() == pytest.approx(0.0, abs=1e-6)  # no net horizontal load
    assert s.j_static == pytest.approx((s.com_x - s.bos_x) ** 2 + (s.cop_x - s.bos_x) ** 2)


def test_uff_search_2x2_real_episodes(model, tmp_path):
    q = full_posture(np.radians([-5.0, 5.0, 2.0]))
    ev = EpisodeEvaluator(DirectBackend(nthread=1), U.uff_config(duration=0.3, window=(0.1, 0.3)))
    pts = U.pd_grid([0.5, 1.0], [0.0, 0.2])
    cands = U.run_uff_search(pts, q, model.groups, ev, 0.3, run_dir=tmp_path, chunk=2, progress=False)
    assert len(cands) == 4 and ev.episodes == 4
    for c in cands:
        assert c.t_fail <= 0.3 and c.posture.shape == (7,)
        if c.stood:
            assert np.all((c.u_ff >= 0.0) & (c.u_ff <= 1.0))
    # the rows are independent of the batch split: one-by-one equals the chunked run
    single = EpisodeEvaluator(DirectBackend(nthread=1), U.uff_config(duration=0.3, window=(0.1, 0.3)))
    r = single(U.make_uff_spec(pts[3:4], q, model.groups))
    assert r.t_fail[0] == cands[3].t_fail
    np.testing.assert_array_equal(r.final_posture[0], cands[3].posture)


def test_posture_statics_cop_under_com_and_ankle_moment(model):
    """Whole-body statics: CoP = CoM_x; the ankle torque equals the moment of the foot's loads."""
    import mujoco
    an = PostureAnalyzer(model)
    q = full_posture(np.radians([-5.0, 5.0, 3.0]))
    s = an.analyse(q)
    assert s.cop_x == pytest.approx(s.com_x, abs=1e-9)
    assert np.all(s.contact_force[:, 1] >= 0.0)
    m = model.mj_model
    d = mujoco.MjData(m)
    model.set_posture(d, q)
    mujoco.mj_forward(m, d)
    foot = int(model.foot_body_ids[0])
    jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "ankle_angle_r")
    anchor, axis = d.xanchor[jid], d.xaxis[jid]
    g = float(np.linalg.norm(m.opt.gravity))
    w_half = 0.5 * float(m.body_mass[1:].sum()) * g
    sp = model.spheres
    sel = np.asarray(sp.body_ids) == foot
    pts = d.site_xpos[np.asarray(sp.site_ids)[sel]]
    load_at = np.array([s.com_x, pts[:, 1].mean(), (pts[:, 2] - np.asarray(sp.radius)[sel]).mean()])
    # moment about the ankle axis of the ground load (at x = CoM_x) and of the foot's weight
    moment = float(axis @ (np.cross(load_at - anchor, [0.0, 0.0, w_half])
                           + np.cross(d.xipos[foot] - anchor, [0.0, 0.0, -float(m.body_mass[foot]) * g])))
    assert abs(s.joint_torque[3]) == pytest.approx(abs(moment), rel=1e-6, abs=1e-6)
    assert abs(moment) > 1.0  # the posture is not trivially balanced at the ankle


def test_posture_outside_support_is_rejected(model):
    an = PostureAnalyzer(model)
    ok = an.analyse(full_posture(np.radians([-5.0, 5.0, 3.0])))
    bad = an.analyse(full_posture(np.radians([-5.0, 5.0, 25.0])))  # CoM far in front of the toes
    assert ok.pelvis_residual < 1e-6
    assert bad.com_x > bad.contact_x.max()
    assert bad.pelvis_residual > 0.01 and bad.j_pos() > 1e3 * ok.j_pos()
