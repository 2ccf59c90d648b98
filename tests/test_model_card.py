"""Model card, loader, converter determinism, posture helper and knee-coupling constraints."""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from stance_sim.errors import ModelError
from stance_sim.physics.model import GROUPS, JOINT_NAMES, load_model, model_dir


@pytest.fixture(scope="module")
def model():
    return load_model()


def test_regenerates_byte_identical(osim_paths, tmp_path):
    from stance_sim.tools.osim.cli import main
    toy, gait = osim_paths
    assert main(["--toy", str(toy), "--gait", str(gait), "--out", str(tmp_path)]) == 0
    for name in ("stance70.xml", "stance70.yaml"):
        assert (tmp_path / name).read_bytes() == (model_dir() / name).read_bytes(), f"{name} is stale: rerun stance-convert-model"


def test_card_matches_gait2392_and_toy(osim_paths, model):
    from stance_sim.tools.osim.reader import read_osim
    toy, gait = (read_osim(p) for p in osim_paths)
    for s, src in (("gait2392", gait), ("toy", toy)):
        ps = model.param_sets[s]
        for i, n in enumerate(model.muscle_names):
            m = src.muscles[n]
            assert (ps["F0"][i], ps["l_o"][i], ps["l_s"][i], ps["alpha_o"][i], ps["vmax"][i]) == \
                (m.F0, m.l_o, m.l_s, m.alpha_o, m.vmax), (s, n)
    assert model.muscle_names == tuple(toy.muscles)
    differ = {model.pair_names[model.pair_index[i]] for i in range(70)
              if any(model.param_sets["toy"][k][i] != model.param_sets["gait2392"][k][i] for k in ("F0", "l_o", "l_s"))}
    # the files differ in 10 pairs (F0 of all ten; l_o and l_s of vas_int, med_gas, soleus)
    assert differ == {"glut_med1", "glut_med2", "glut_med3", "bifemlh", "add_mag2", "tib_post", "tib_ant",
                      "vas_int", "med_gas", "soleus"}
    assert load_model(muscle_set="toy").params["F0"].sum() == pytest.approx(83782, abs=1)
    assert model.params["F0"].sum() == pytest.approx(56010, abs=1)


def test_structure(model):
    m = model.mj_model
    assert m.nu == m.ntendon == 70
    assert all(m.actuator_trntype[i] == mujoco.mjtTrn.mjTRN_TENDON and m.actuator_trnid[i, 0] == i for i in range(70))
    assert np.all(m.actuator_gear[:, 0] == 1) and not m.actuator_ctrllimited.any()
    assert m.opt.timestep == 0.0005 and m.opt.gravity[2] == pytest.approx(-9.80665)
    assert m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT
    assert not m.dof_damping.any()
    assert m.ngeom == 0 or not (m.geom_contype.any() or m.geom_conaffinity.any())
    assert len(model.pair_names) == 35 and model.pair_index.shape == (70,)
    assert set(model.groups) <= set(GROUPS) and set(model.side) == {"r", "l"}
    for k in ("F0", "l_o", "l_s", "alpha_o", "vmax"):
        assert model.params[k].shape == (70,) and np.all(np.isfinite(model.params[k]))
    # left/right mirror: same group, same parameters
    for i in range(70):
        j = [k for k in range(70) if model.pair_index[k] == model.pair_index[i] and k != i][0]
        assert model.groups[i] == model.groups[j] and model.side[i] != model.side[j]
    sp = model.spheres
    assert sp.pos.shape == (8, 3) and sp.radius.shape == (8,)
    assert sp.names[0] == "sphere_heel_r" and set(sp.body_ids[:4]) == {model.foot_body_ids[0]}


def test_groups_by_anatomy(model):
    g = dict(zip(model.muscle_names, model.groups))
    assert g["soleus_r"] == "ankle_ext" and g["tib_ant_r"] == "ankle_flex"
    assert g["vas_int_r"] == "knee_ext" and g["bifemsh_r"] == "knee_flex"
    assert g["glut_max2_r"] == "hip_ext" and g["iliacus_r"] == "hip_flex"
    assert g["ercspn_r"] == "lumbar_ext" and g["extobl_r"] == "lumbar_flex"
    assert g["med_gas_r"] == g["rect_fem_r"] == g["bifemlh_r"] == "biarticular"


def test_bad_inputs(model, tmp_path):
    with pytest.raises(ModelError, match="muscle_set"):
        load_model(muscle_set="nope")
    with pytest.raises(ModelError, match="not found"):
        load_model(tmp_path / "missing.yaml")
    with pytest.raises(ModelError, match="q7"):
        model.set_posture(mujoco.MjData(model.mj_model), np.zeros(6))


@pytest.mark.parametrize("q7", [None, np.radians([0, 10, -15, 5, -5, -5, 0])])
def test_set_posture_feet_flat(model, q7):
    m = model.mj_model
    d = mujoco.MjData(m)
    q7 = model.posture_vector() if q7 is None else q7
    qpos = model.set_posture(d, q7, penetration=1e-4)
    assert np.allclose(qpos[model.joint_qpos_adr], q7)
    sp = model.spheres
    low = d.site_xpos[sp.site_ids, 2] - sp.radius
    assert low.min() == pytest.approx(-1e-4, abs=1e-12)
    if np.allclose(q7[1:4], q7[4:7]):
        # symmetric legs: every sphere touches; the oblique ankle axis rolls the sole slightly
        # (0.26 mm spread at the standing posture)
        assert np.ptp(low) < 0.5e-3
    for b in model.foot_body_ids:
        R = d.xmat[b].reshape(3, 3)
        if np.allclose(q7[1:4], q7[4:7]):
            assert abs(R[2, 0]) < 1e-9  # sole level in pitch
    ht = [i for i, n in enumerate(sp.names) if "heel" in n or "toe_" in n]
    assert abs(d.site_xpos[sp.site_ids[ht], 0].mean()) < 1e-12
    assert np.abs(d.efc_pos[: d.nefc]).max() < 1e-12  # couplings satisfied exactly


def test_couplings_hold_under_load(model):
    """From rest, body weight on the feet and the full (toy) quadriceps force on the moving
    points: over the first 5 ms the joint equalities stay within 50 µm (measured 17 µm)."""
    m = model.mj_model
    d = mujoco.MjData(m)
    model.set_posture(d, model.posture_vector())
    w = model.total_mass * 9.80665
    quads = [i for i, n in enumerate(model.muscle_names) if n.startswith(("vas_int", "rect_fem"))]
    worst = 0.0
    for _ in range(10):  # 5 ms
        mujoco.mj_step1(m, d)
        d.xfrc_applied[:] = 0
        for b in model.foot_body_ids:
            d.xfrc_applied[b, 2] = 0.5 * w
        d.ctrl[:] = 0
        d.ctrl[quads] = -model.param_sets["toy"]["F0"][quads]
        mujoco.mj_step2(m, d)
        mujoco.mj_forward(m, d)
        eq = d.efc_type[: d.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
        worst = max(worst, np.abs(d.efc_pos[: d.nefc][eq]).max())
    assert np.all(np.isfinite(d.qpos))
    print(f"max joint-equality violation {worst:.3g} m")
    assert worst < 5e-5


def test_simmspline_matches_opensim(osim):
    from stance_sim.tools.osim.simmspline import SimmSpline
    rng = np.random.default_rng(3)
    for n in (2, 3, 5, 12):
        x = np.sort(rng.uniform(-2, 2, n))
        y = rng.normal(size=n)
        ref = osim.SimmSpline()
        for a, b in zip(x, y):
            ref.addPoint(float(a), float(b))
        s = SimmSpline(x, y)
        for q in np.linspace(-2.5, 2.5, 23):
            v = osim.Vector(1, float(q))
            assert s(q) == pytest.approx(ref.calcValue(v), abs=1e-14)
            assert s(q, 1) == pytest.approx(ref.calcDerivative(osim.StdVectorInt([0]), v), abs=1e-12)


def test_paper_posture_reading(model):
    """Table 1 negated (knees mildly flexed) puts the CoM over the base of support, closer to its
    centre than the literal reading (knee hyperextended)."""
    m = model.mj_model
    d = mujoco.MjData(m)
    table1 = np.radians([12, 6, 1, -2, 6, 1, -2])  # the paper's q1..q7
    out = {}
    for name, q7 in (("negated", -table1), ("literal", table1)):
        model.set_posture(d, q7)
        sp = d.site_xpos[model.spheres.site_ids, 0]
        out[name] = (d.subtree_com[0, 0], sp.min() - 0.0, sp.max())
    assert np.allclose(model.posture_vector(), -table1)
    com, lo, hi = out["negated"]
    assert lo < com < hi
    com_l, lo_l, _ = out["literal"]
    assert com_l < lo_l  # literal reading: CoM behind the heel spheres (measured -0.121 vs -0.110 m)
    assert model.posture_vector()[2] < 0  # knee flexed in OpenSim's sign
