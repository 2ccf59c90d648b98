"""Pipeline plumbing: failure-sphere choice through the kernel header, u_ff-search config, posture weights."""
from __future__ import annotations

import numpy as np
import pytest

from stance_optimizer import kernels as K

SPHERES = ("sphere_heel_r", "sphere_met1_r", "sphere_met5_r", "sphere_toe_r",
           "sphere_heel_l", "sphere_met1_l", "sphere_met5_l", "sphere_toe_l")


def test_failure_sphere_code_roundtrip():
    assert K.sphere_mask(None) == -1.0 and K.mask_spheres(-1.0, SPHERES) is None
    assert K.sphere_mask(()) == 0.0 and K.mask_spheres(0.0, SPHERES) == ()
    names = ("sphere_toe_l", "sphere_heel_r")
    code = K.sphere_mask(names, SPHERES)
    assert code == float(1 | 1 << 7)
    assert set(K.mask_spheres(code, SPHERES)) == set(names)
    with pytest.raises(ValueError, match="failure_spheres"):
        K.sphere_mask(("sphere_nose",), SPHERES)
    with pytest.raises(ValueError, match="sphere_names"):
        K.sphere_mask(("sphere_toe_l",))


def test_header_carries_failure_spheres():
    episode = pytest.importorskip("stance_controller.episode")
    for fs, code in ((None, -1.0), ((), 0.0)):
        cfg = episode.EpisodeConfig(duration=1.0, failure_spheres=fs)
        h = K.pack_episode_header(cfg)
        assert h.shape == (K.EPISODE_H,) and h[10] == code
        kw, ms = K.unpack_episode_header(h)
        assert kw["failure_spheres_code"] == code and ms == "gait2392"
    for lf in (None, False, True):
        kw, _ = K.unpack_episode_header(K.pack_episode_header(episode.EpisodeConfig(duration=1.0, limit_forces=lf)))
        assert kw["limit_forces"] is lf


def test_uff_config_uses_the_com_criterion_only():
    pytest.importorskip("stance_controller.episode")
    from stance_optimizer import uff_search as U
    cfg = U.uff_config(2.0, (0.5, 1.0))
    assert cfg.failure_spheres == () and cfg.tau_fb == 0.0 and cfg.tau_trans == 0.0
    assert U.uff_config(2.0, (0.5, 1.0), failure_spheres=None).failure_spheres is None


def test_posture_weights_are_validated():
    from stance_optimizer.posture import optimise_posture
    with pytest.raises(ValueError, match="w_static"):
        optimise_posture(object(), w_static=-1.0)
    with pytest.raises(ValueError, match="not both 0"):
        optimise_posture(object(), w_static=0.0, w_omega=0.0)


def test_kernel_applies_failure_spheres_from_header():
    """Zero initial activation: the foot rocks within milliseconds, which only the sphere events see."""
    episode = pytest.importorskip("stance_controller.episode")
    from stance_sim.physics.model import load_model
    from stance_optimizer import uff_search as U
    from stance_optimizer.evaluators import DirectBackend, EpisodeEvaluator
    model = load_model()
    spec = U.make_uff_spec(np.array([[1.0, 0.1]]), model.posture_vector(), model.groups)
    res = {}
    for fs in (None, ()):
        cfg = episode.EpisodeConfig(duration=0.05, tau_fb=0.0, tau_trans=0.0, failure_spheres=fs)
        res[fs] = EpisodeEvaluator(DirectBackend(nthread=1), cfg)(spec)
    assert res[None].fail_reason[0].endswith("_off") and res[None].t_fail[0] < 0.05
    assert res[()].fail_reason[0] == "" and res[()].t_fail[0] == 0.05


def test_cli_uff_explicit_values_and_posture_file(tmp_path):
    """`stance-optimize uff --p-values/--d-values --posture-file`: grid, posture copy, candidates."""
    import json
    pytest.importorskip("stance_controller.episode")
    from stance_sim.physics.model import load_model
    from stance_optimizer import uff_search as U
    from stance_optimizer.cli import main
    q = load_model().posture_vector()
    pf = tmp_path / "objective.json"
    pf.write_text(json.dumps({"q_rad_opensim": q.tolist()}))
    run = tmp_path / "run"
    assert main(["uff", "--out", str(run), "--posture-file", str(pf), "--p-values", "3", "7",
                 "--d-values", "0.5", "--uff-duration", "0.04", "--window", "0.01", "0.04",
                 "--nthread", "1", "--quiet"]) == 0
    np.testing.assert_allclose(json.loads((run / "posture.json").read_text())["q_rad_opensim"], q)
    cands = U.load_candidates(run)
    assert [(c.P, c.D) for c in cands] == [(3.0, 0.5), (7.0, 0.5)]
    for c in cands:  # 40 ms at zero delay: nothing falls yet, u_ff is the window's mean activation
        assert c.stood and c.fail_reason == "" and np.all((c.u_ff >= 0.01) & (c.u_ff <= 1.0))
    with pytest.raises(SystemExit):
        main(["uff", "--out", str(run), "--posture-file", str(pf), "--p-values", "-1", "--quiet"])
