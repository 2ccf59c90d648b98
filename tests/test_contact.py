"""Foot contact core: OpenSim 4.6 landmarks, a live OpenSim HuntCrossleyForce oracle, static loads."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from conftest import require_opensim
from stance_sim.physics.contact import (ContactParams, contact_geometry, flat_penetration, foot_wrenches,
                                friction_coefficient, friction_force, normal_force,
                                penetration_for_load, sphere_forces, stiffness)
from stance_sim.errors import ModelError

P = ContactParams()

# muscle-and-contact.md §8 T6 (OpenSim 4.6, R = 0.03 m): h mm, ḣ m/s, slip m/s, F_n N, F_t N
T6 = [
    (0.5, 0.0, 0.0, 91.2871, 0.0),
    (1.0, 0.0, 0.0, 258.1989, 0.0),
    (2.0, 0.0, 0.0, 730.2967, 0.0),
    (0.5, 0.1, 0.0, 98.1336, 0.0),
    (0.5, -0.1, 0.0, 84.4406, 0.0),
    (0.5, 0.0, 0.01, 91.2871, 8.7636),
    (0.5, 0.0, 0.05, 91.2871, 43.8178),
    (0.5, 0.0, 0.10, 91.2871, 87.6356),
    (0.5, 0.0, 0.20, 91.2871, 93.1128),
    (0.5, 0.0, 1.00, 91.2871, 136.9306),
    (0.5, -1.5, 0.0, 0.0, 0.0),
]


def _close(ours, ref, printed_decimals=None):
    """Relative 1e-6, or half a unit of the last printed digit when the table is coarser."""
    tol = 1e-6 * abs(ref)
    if printed_decimals is not None:
        tol = max(tol, 0.5 * 10.0**-printed_decimals)
    return abs(ours - ref) <= tol + 1e-12


@pytest.mark.parametrize("h_mm,hdot,slip,fn_ref,ft_ref", T6)
def test_t6_table(h_mm, hdot, slip, fn_ref, ft_ref):
    # centre above the plane by R − h, sliding along +x (anterior), penetrating at ḣ (v_z = −ḣ)
    R = 0.03
    c = np.array([[[0.2, -0.1, R - h_mm * 1e-3]]])
    v = np.array([[[slip, 0.0, -hdot]]])
    force, point = sphere_forces(c, v, np.array([R]), P)
    fn, ft = force[0, 0, 2], -force[0, 0, 0]  # friction opposes the +x slip
    assert _close(fn, fn_ref, 4), (fn, fn_ref)
    assert _close(ft, ft_ref, 4), (ft, ft_ref)
    assert force[0, 0, 1] == 0.0
    assert point[0, 0, 2] == pytest.approx(-0.5 * h_mm * 1e-3, abs=1e-15)


def test_normal_force_no_force_out_of_contact_and_no_suction():
    h = np.array([-1e-3, 0.0, 1e-4, 1e-4, 1e-4])
    hdot = np.array([0.0, 0.0, -1.0 / (1.5 * P.dissipation) - 1e-6, 5.0, -0.5])
    f = normal_force(h, hdot, 0.02, P)
    assert np.all(np.isfinite(f))
    assert f[0] == 0.0 and f[1] == 0.0 and f[2] == 0.0
    assert f[3] > f[4] > 0.0
    # no NaN or warnings from the unused branch with negative h
    with np.errstate(all="raise"):
        normal_force(np.array([-1.0, 1e-3]), 0.0, 0.02, P)


def test_friction_finite_at_zero_slip_and_matches_mu():
    vs = np.array([0.0, 1e-9, 0.03, 0.1, 0.5, 3.0])
    vt = np.stack([vs * 0.6, vs * 0.8, 0.0 * vs], axis=-1)
    f = friction_force(vt, 100.0, P)
    assert np.all(np.isfinite(f))
    assert np.allclose(f[0], 0.0)
    mag = np.linalg.norm(f, axis=-1)
    assert np.allclose(mag[1:], 100.0 * friction_coefficient(vs[1:], P), rtol=1e-12)
    # opposite to the slip
    assert np.all(np.einsum("ij,ij->i", f[1:], vt[1:]) < 0)
    # no friction without normal force
    assert np.all(friction_force(vt, 0.0, P) == 0.0)
    assert np.all(friction_force(vt, -5.0, P) == 0.0)
    # a non-default μs ≠ μd law: μ peaks at the transition velocity at μs
    p2 = ContactParams(mu_s=1.0, mu_d=0.5, mu_v=0.0)
    assert friction_coefficient(0.1, p2) == pytest.approx(1.0)
    assert friction_coefficient(10.0, p2) == pytest.approx(0.5 + 2 * 0.5 / (1 + 100**2))


def test_literal_law_is_12_to_17_times_stiffer():
    lit = ContactParams(law="literal")
    ratios = []
    for R in (0.03, 0.02, 0.015):
        r = normal_force(5e-4, 0.05, R, lit) / normal_force(5e-4, 0.05, R, P)
        ratios.append(float(r))
    assert all(12 <= round(r) <= 17 for r in ratios), ratios
    assert ratios[0] < ratios[1] < ratios[2]
    # paper Eq 2 read literally: E·h^1.5 with E in N/m^1.5
    assert normal_force(1e-3, 0.0, 0.03, lit) == pytest.approx(1e8 * 1e-3**1.5, rel=1e-12)


def test_stiffness_constants_of_the_design_note():
    k = stiffness(np.array([0.03, 0.02, 0.015]), P)
    assert np.allclose(k, [8.1650e6, 6.6667e6, 5.7735e6], rtol=1e-4)


def test_static_penetration_8_spheres():
    weight = 75.16 * 9.80665
    # 4 spheres per foot: heel 0.03, two metatarsals 0.02 / 0.015, toe 0.02 or 0.015
    for toe in (0.02, 0.015):
        radii = np.array([0.03, 0.02, 0.015, toe] * 2)
        h = flat_penetration(weight, radii, P)
        assert np.sum(normal_force(h, 0.0, radii, P)) == pytest.approx(weight, rel=1e-9)
        assert 0.50e-3 <= h <= 0.63e-3, h
    # even share of the weight (the plant's static estimate): 0.503 / 0.576 / 0.634 mm
    h_even = penetration_for_load(weight / 8, np.array([0.03, 0.02, 0.015]), P)
    assert np.allclose(h_even, [0.503e-3, 0.576e-3, 0.634e-3], atol=0.5e-6)
    assert np.allclose(normal_force(h_even, 0.0, [0.03, 0.02, 0.015], P), weight / 8, rtol=1e-12)


def test_sphere_forces_vectorised_matches_scalar_calls():
    rng = np.random.default_rng(3)
    B, S = 4, 8
    radii = np.array([0.03, 0.02, 0.015, 0.02] * 2)
    c = rng.uniform(-0.2, 0.2, (B, S, 3))
    c[..., 2] = radii - rng.uniform(-1e-3, 2e-3, (B, S))
    v = rng.normal(0, 0.1, (B, S, 3))
    force, point = sphere_forces(c, v, radii, P)
    h, p2 = contact_geometry(c, radii)
    assert np.array_equal(point, p2)
    for b in range(B):
        for s in range(S):
            fn = normal_force(h[b, s], -v[b, s, 2], radii[s], P)
            ft = friction_force(np.array([v[b, s, 0], v[b, s, 1], 0.0]), fn, P)
            assert np.allclose(force[b, s], ft + np.array([0, 0, fn]), rtol=1e-14, atol=1e-12)
    assert np.all(force[h <= 0] == 0.0)


def test_foot_wrenches():
    rng = np.random.default_rng(5)
    B, S = 3, 8
    force = rng.normal(0, 50, (B, S, 3))
    point = rng.normal(0, 0.1, (B, S, 3))
    com = rng.normal(0, 0.1, (B, 2, 3))
    idx = np.array([0, 0, 0, 0, 1, 1, 1, 1])
    w = foot_wrenches(force, point, com, idx)
    assert w.shape == (B, 2, 6)
    for b in range(B):
        for foot in (0, 1):
            f = np.zeros(3)
            t = np.zeros(3)
            for s in np.flatnonzero(idx == foot):
                f += force[b, s]
                t += np.cross(point[b, s] - com[b, foot], force[b, s])
            assert np.allclose(w[b, foot, :3], f) and np.allclose(w[b, foot, 3:], t)
    with pytest.raises(ModelError, match="sphere_foot_index"):
        foot_wrenches(force, point, com, np.array([0, 0, 0, 0, 1, 1, 1, 2]))
    with pytest.raises(ModelError, match="body_com"):
        foot_wrenches(force, point, com[:1], idx)


def test_params_validation_names_the_field():
    with pytest.raises(ModelError, match="law"):
        ContactParams(law="hertz")
    with pytest.raises(ModelError, match="E"):
        ContactParams(E=-1.0)
    with pytest.raises(ModelError, match="v_t"):
        ContactParams(v_t=0.0)
    with pytest.raises(ModelError, match="mu_v"):
        ContactParams(mu_v=float("nan"))
    with pytest.raises(ModelError, match="radii"):
        sphere_forces(np.zeros((1, 2, 3)), np.zeros((1, 2, 3)), np.array([0.02]), P)


# ---------------------------------------------------------------- live OpenSim 4.6 oracle
def _os_to_mj(v):
    """OpenSim (x, y-up, z-right) vector to MuJoCo (x anterior, y left, z up)."""
    return np.array([v[0], -v[2], v[1]])


@functools.lru_cache(maxsize=None)
def _osim_sphere_model(radius: float):
    osim = require_opensim()
    m = osim.Model()
    m.setGravity(osim.Vec3(0, -9.80665, 0))
    body = osim.Body("ball", 1.0, osim.Vec3(0), osim.Inertia(0.01))
    m.addBody(body)
    joint = osim.FreeJoint("free", m.getGround(), body)
    m.addJoint(joint)
    sphere = osim.ContactSphere(radius, osim.Vec3(0), body, "sphere")
    floor = osim.ContactHalfSpace(osim.Vec3(0), osim.Vec3(0, 0, -math.pi / 2), m.getGround(), "floor")
    m.addContactGeometry(sphere)
    m.addContactGeometry(floor)
    hc = osim.HuntCrossleyForce()
    hc.setName("hc")
    hc.setStiffness(P.E)
    hc.setDissipation(P.dissipation)
    hc.setStaticFriction(P.mu_s)
    hc.setDynamicFriction(P.mu_d)
    hc.setViscousFriction(P.mu_v)
    hc.setTransitionVelocity(P.v_t)
    hc.addGeometry("sphere")
    hc.addGeometry("floor")
    m.addForce(hc)
    state = m.initSystem()
    return osim, m, body, joint, hc, state


# (rotation angles rad, centre height above floor − R (m, OpenSim y), coordinate speeds)
OSIM_CASES = [
    ((0.0, 0.0, 0.0), -5e-4, (0, 0, 0, 0.0, 0.0, 0.0)),
    ((0.0, 0.0, 0.0), -8e-4, (0, 0, 0, 0.03, -0.02, 0.01)),
    ((0.1, -0.2, 0.3), -6e-4, (0, 0, 0, -0.2, 0.05, 0.4)),
    ((0.0, 0.0, 0.2), -1.2e-3, (0.5, -1.0, 2.0, 0.01, -0.2, 0.0)),
    ((0.3, 0.1, -0.1), -4e-4, (3.0, 0.0, -2.0, 0.0, 0.3, -0.05)),
    ((0.0, 0.0, 0.0), -3e-4, (0, 0, 0, 0.0, 1.5, 0.0)),    # fast separation: clamped to 0
    ((0.0, 0.0, 0.0), -3e-4, (0, 0, 0, 0.0, -1.5, 0.0)),   # fast penetration
    ((0.0, 0.0, 0.0), +1e-4, (0, 0, 0, 0.1, -0.1, 0.0)),   # out of contact
]


@pytest.mark.parametrize("radius", [0.03, 0.02, 0.015])
def test_against_opensim_huntcrossley(radius):
    osim, m, body, joint, hc, s = _osim_sphere_model(radius)
    ground = m.getGround()
    for rot, gap, speeds in OSIM_CASES:
        coords = [joint.get_coordinates(i) for i in range(6)]
        values = list(rot) + [0.11, radius + gap, -0.07]
        for c, q, u in zip(coords, values, speeds):
            c.setValue(s, q, False)
            c.setSpeedValue(s, u)
        m.assemble(s)
        m.realizeDynamics(s)
        rec = hc.getRecordValues(s)
        f_os = _os_to_mj([rec.get(i) for i in range(3)])
        t_os = _os_to_mj([rec.get(i) for i in range(3, 6)])  # about the body origin = sphere centre
        centre_os = body.getPositionInGround(s)
        centre = _os_to_mj([centre_os.get(i) for i in range(3)])
        h, p = contact_geometry(centre[None, None, :], np.array([radius]))
        p_os = osim.Vec3(p[0, 0, 0], p[0, 0, 2], -p[0, 0, 1])
        p_body = ground.findStationLocationInAnotherFrame(s, p_os, body)
        v_os = body.findStationVelocityInGround(s, p_body)
        v = _os_to_mj([v_os.get(i) for i in range(3)])
        force, point = sphere_forces(centre[None, None, :], v[None, None, :], np.array([radius]), P)
        f = force[0, 0]
        torque = np.cross(point[0, 0] - centre, f)
        scale = max(np.linalg.norm(f_os), 1e-300)
        assert np.linalg.norm(f - f_os) <= 1e-6 * scale + 1e-12, (rot, gap, speeds, f, f_os)
        assert np.linalg.norm(torque - t_os) <= 1e-6 * np.linalg.norm(f_os) * radius + 1e-12, \
            (rot, gap, speeds, torque, t_os)
        if gap > 0 or speeds[4] >= 1.4:
            assert np.all(f == 0.0) and np.allclose(f_os, 0.0)
        else:
            assert f[2] > 0


def test_static_penetration_with_model_card_spheres():
    import yaml
    from conftest import REPO
    card = REPO / "models" / "stance70.yaml"
    if not card.exists():
        pytest.skip(f"model card {card} not written yet")
    doc = yaml.safe_load(card.read_text())
    radii = np.array([s["radius"] for s in doc["spheres"]], dtype=float)
    assert radii.shape == (8,)
    weight = float(doc["mass"]["total"]) * 9.80665
    h = flat_penetration(weight, radii, P)
    assert 0.50e-3 <= h <= 0.63e-3, h


def test_t6_states_against_live_opensim():
    """The T6 states recomputed by OpenSim here: ours within 1e-6 relative, and the table agrees."""
    R = 0.03
    osim, m, body, joint, hc, s = _osim_sphere_model(R)
    coords = [joint.get_coordinates(i) for i in range(6)]
    for h_mm, hdot, slip, fn_ref, ft_ref in T6:
        # OpenSim frame: y up; slide along +x, penetrate at ḣ (v_y = −ḣ)
        for c, q, u in zip(coords, [0, 0, 0, 0.0, R - h_mm * 1e-3, 0.0], [0, 0, 0, slip, -hdot, 0.0]):
            c.setValue(s, q, False)
            c.setSpeedValue(s, u)
        m.realizeDynamics(s)
        rec = hc.getRecordValues(s)
        fn_os, ft_os = rec.get(1), -rec.get(0)
        assert _close(fn_os, fn_ref, 4) and _close(ft_os, ft_ref, 4), (fn_os, ft_os, fn_ref, ft_ref)
        force, _ = sphere_forces(np.array([[[0.0, 0.0, R - h_mm * 1e-3]]]),
                                 np.array([[[slip, 0.0, -hdot]]]), np.array([R]), P)
        assert abs(force[0, 0, 2] - fn_os) <= 1e-6 * abs(fn_os) + 1e-12
        assert abs(-force[0, 0, 0] - ft_os) <= 1e-6 * abs(ft_os) + 1e-12
