"""Real episodes at toy scale: u_ff search on a 2×2 grid, direct mode vs packed rows, posture statics."""
from __future__ import annotations

import numpy as np
import pytest

episode = pytest.importorskip("stance_controller.episode")
from stance_sim.model import load_model  # noqa: E402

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
