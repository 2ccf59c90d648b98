"""Plant acceptance: sensing consistency, failure events, divergence isolation, determinism,
batch = single runs, and the feet (statics, creep, a 2 cm drop) through the plant.

World frame: x anterior, y left, z up; SI units. Every test runs in a few seconds.
"""
from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from stance_sim.physics.activation import activation_step
from stance_sim.physics.contact import ContactParams, flat_penetration, penetration_for_load
from stance_sim.physics.curves import tendon_force_length
from stance_sim.physics.model import JOINT_NAMES, load_model
from stance_sim.physics.muscles import MillardMuscles
from stance_sim.physics.plant import COM_FAIL_HEIGHT, Plant, PlantOptions

G = 9.80665
FIELDS = ("mt_length", "mt_velocity", "fiber_length", "fiber_velocity", "tendon_force", "activation",
          "q", "qdot", "pelvis", "pelvis_vel", "com", "com_vel", "cop", "grf", "sphere_force")



#: These tests exercise the skeleton, muscles and contact; the coordinate limit forces (on by
#: default, knees and lumbar) are checked on their own in tests/test_limits.py.
MECHANICS = {"limit_forces": False}

@pytest.fixture(scope="module")
def model():
    return load_model()


@pytest.fixture(scope="module")
def q0(model):
    return model.posture_vector()


def _held_model(model, q7, tmp_dir, stiffness: float = 2e4, damping: float = 300.0):
    """Test-only rigid posture: a copy of the model whose 7 hinges carry stiff springs about
    ``q7`` (rad) and damping (implicit in MuJoCo's Euler integrator). Written to ``tmp_dir``."""
    spec = mujoco.MjSpec.from_file(str(model.xml_path))
    for name, q in zip(JOINT_NAMES, q7):
        j = spec.joint(name)
        j.stiffness = [stiffness, 0.0, 0.0]  # mujoco 4: polynomial stiffness coefficients
        j.springref = float(q)
        j.damping = [damping, 0.0, 0.0]
    path = tmp_dir / "held.xml"
    path.write_text(spec.to_xml())
    return dataclasses.replace(model, xml_path=path)


def _run(plant: Plant, u: np.ndarray, n: int) -> list:
    return [plant.step(u) for _ in range(n)]


def _stack(seq: list, name: str) -> np.ndarray:
    return np.stack([getattr(s, name) for s in seq])


def _moving_excitation(B: int = 1) -> np.ndarray:
    """Constant excitations that make the model move visibly within 0.1 s (rows differ)."""
    rng = np.random.default_rng(3)
    return np.clip(0.05 + 0.25 * rng.random((B, 70)), 0.01, 1.0)


# ----------------------------------------------------------------------------- sensing
def test_sensing_consistency(model, q0):
    p = Plant(model, 1, **MECHANICS)
    s0 = p.reset(q0, 0.05)
    u = _moving_excitation()
    seq = [s0] + _run(p, u, 80)
    T = p.control_period
    t = _stack(seq, "t")[:, 0]
    assert np.allclose(np.diff(t), T, atol=1e-12) and not seq[-1].failed[0]
    for name in FIELDS:
        assert getattr(seq[-1], name).shape[0] == 1, name
    q = _stack(seq, "q")[:, 0]
    assert np.degrees(np.abs(q[-1] - q[0])).max() > 0.5, "the excitation must move the model"

    def fd_check(pos: str, vel: str, rtol: float):
        x = _stack(seq, pos)[:, 0]
        v = _stack(seq, vel)[:, 0]
        fd = (x[2:] - x[:-2]) / (2 * T)
        # skip the first 15 ms: the release from the reset posture (weight carried, but the foot
        # pitch not balanced) rings the feet at ~130 Hz for ~12 ms, which a 2 ms central
        # difference cannot resolve
        err = np.abs(fd - v[1:-1])[15:].max()
        scale = np.abs(v[1:-1])[15:].max()
        assert err <= rtol * scale, f"{vel}: max |FD − reported| {err:.3g} vs scale {scale:.3g}"

    fd_check("com", "com_vel", 0.02)
    fd_check("mt_length", "mt_velocity", 0.02)
    fd_check("q", "qdot", 0.02)
    fd_check("fiber_length", "fiber_velocity", 0.05)

    last = seq[-1]
    # activation: the exponential-midpoint law applied over the tick's two physics steps
    a = seq[-2].activation
    for _ in range(p.substeps):
        a = activation_step(a, u, p.dt)
    np.testing.assert_allclose(last.activation, a, rtol=0, atol=1e-14)
    assert np.array_equal(last.excitation, u)
    # tendon force = F0·f_T(l_T/l_s), l_T = L − sqrt(l_M² − h²) (fixed-width pennation)
    P = model.params
    h = P["l_o"] * np.sin(P["alpha_o"])
    lT = last.mt_length[0] - np.sqrt(last.fiber_length[0] ** 2 - h ** 2)
    np.testing.assert_allclose(last.tendon_force[0], P["F0"] * tendon_force_length(lT / P["l_s"]),
                               rtol=1e-6, atol=1e-6)
    # per-foot GRF = sum of its spheres; torque about the world origin; CoP from the wrench
    f = last.sphere_force[0]
    np.testing.assert_allclose(last.grf[0, 0, :3], f[:4].sum(0), rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(last.grf[0, 1, :3], f[4:].sum(0), rtol=1e-12, atol=1e-9)
    fz = f[:, 2]
    sx = p.data[0].site_xpos[np.asarray(model.spheres.site_ids), 0]
    assert last.cop[0, 2] == 0.0
    assert abs(last.cop[0, 0] - (fz * sx).sum() / fz.sum()) < 1e-4  # friction × (z = −h/2) is sub-0.1 mm
    heel = sx[[0, 4]].min()
    toe = sx[[3, 7]].max()
    cops = _stack(seq, "cop")[:, 0, 0]
    assert ((cops > heel) & (cops < toe)).all(), (cops.min(), cops.max(), heel, toe)


def test_positions_and_velocities_same_instant(model, q0):
    """With one physics step per tick, semi-implicit Euler gives q_{k+1} = q_k + dt·q̇_{k+1}
    exactly: the reported velocities belong to the reported positions (no lag)."""
    p = Plant(model, 1, **MECHANICS, control_period=0.0005)
    seq = [p.reset(q0, 0.05)] + _run(p, _moving_excitation(), 60)
    for pos, vel in (("q", "qdot"), ("pelvis", "pelvis_vel")):
        x, v = _stack(seq, pos)[:, 0], _stack(seq, vel)[:, 0]
        np.testing.assert_allclose(np.diff(x, axis=0) / p.dt, v[1:], rtol=0, atol=1e-9 * np.abs(v).max() + 1e-9)
    # fibre velocity is the backward difference of the fibre length (backward Euler)
    lm, vm = _stack(seq, "fiber_length")[:, 0], _stack(seq, "fiber_velocity")[:, 0]
    np.testing.assert_allclose(np.diff(lm, axis=0) / p.dt, vm[1:], rtol=1e-6, atol=1e-9)


def test_reset_at_rest_and_feet_flat(model, q0):
    p = Plant(model, 2, **MECHANICS)
    post = np.stack([q0, q0 + np.radians([2, 5, -5, 3, 5, -5, 3])])  # symmetric: both feet can be flat
    s = p.reset(post, np.array([[0.02], [0.1]]) * np.ones((2, 70)))
    np.testing.assert_allclose(s.q, post, atol=1e-12)
    assert np.abs(s.qdot).max() == 0.0 and np.abs(s.com_vel).max() < 1e-12
    np.testing.assert_allclose(s.activation[:, 0], [0.02, 0.1])
    assert not s.failed.any() and np.isnan(s.fail_time).all() and s.fail_reason == ["", ""]
    # feet flat in pitch, lowered until the resting spheres carry the body weight. The ankle axis
    # is oblique (gait2392), so the sole also rolls with the ankle angle: at standing all 8 spheres
    # touch, and the depth spread within a foot stays below 0.8 mm over ±5° of ankle change.
    weight = p.mj_model.body_mass.sum() * abs(p.mj_model.opt.gravity[2])
    np.testing.assert_allclose(s.sphere_force[..., 2].sum(axis=1), weight, rtol=1e-9)
    c = np.stack([d.site_xpos for d in p.data])[:, np.asarray(model.spheres.site_ids), :]
    h = np.asarray(model.spheres.radius)[None] - c[..., 2]
    assert (0.4e-3 < h.max(axis=1)).all() and (h.max(axis=1) < 1.0e-3).all(), h
    assert (h[0] > 0).all(), h[0]
    assert (h.reshape(2, 2, 4).max(-1) - h.reshape(2, 2, 4).min(-1)).max() < 0.8e-3, h
    # muscles in equilibrium: fibre force along the tendon = tendon force
    m = MillardMuscles(p.muscle_params, 2)
    m.fiber_length, m.fiber_velocity = s.fiber_length, s.fiber_velocity
    np.testing.assert_allclose(m.fiber_force_along_tendon(s.mt_length, s.activation),
                               s.tendon_force, rtol=1e-6, atol=1e-6)
    np.testing.assert_allclose(s.mt_length, p.mt_lengths_at(post), atol=1e-9)
    # an explicit penetration puts the lowest sphere point at exactly that depth
    p.reset(post, 0.05, penetration=0.5e-3)
    c = np.stack([d.site_xpos for d in p.data])[:, np.asarray(model.spheres.site_ids), :]
    h = np.asarray(model.spheres.radius)[None] - c[..., 2]
    np.testing.assert_allclose(h.max(axis=1), 0.5e-3, atol=1e-12)


# ----------------------------------------------------------------------------- failures
def test_heel_toe_off_event(model, q0):
    p = Plant(model, 1, **MECHANICS)
    p.reset(q0, 0.05)
    u = np.full((1, 70), 0.05)
    seq = []
    for _ in range(400):
        seq.append(p.step(u))
        if seq[-1].failed[0]:
            break
    s = seq[-1]
    assert s.failed[0] and s.fail_reason[0].endswith("_off"), s.fail_reason
    fz = _stack(seq, "sphere_force")[:, 0, :, 2]
    names = [n.replace("sphere_", "") for n in p.sphere_names]
    k = names.index(s.fail_reason[0][:-4])
    ht = [i for i, n in enumerate(names) if n.startswith(("heel", "toe"))]
    assert fz[-1, k] <= 0.0
    assert (fz[:-1][:, ht] > 0).all(), "no heel/toe was unloaded before the reported event"
    assert s.fail_time[0] == pytest.approx(s.t[0]) and 0 < s.fail_time[0] < 0.4
    # a failed simulation is frozen: its state and failure time do not change
    later = _run(p, u, 5)[-1]
    for name in ("q", "com", "tendon_force", "activation"):
        assert np.array_equal(getattr(later, name), getattr(s, name)), name
    assert later.fail_time[0] == s.fail_time[0] and later.fail_reason == s.fail_reason


def test_com_low_event(model, q0):
    p = Plant(model, 1, **MECHANICS, failure_spheres=())  # only the CoM criterion
    crouch = q0 + np.radians([0, 20, -30, 15, 20, -30, 15])
    p.reset(crouch, 0.01)
    u = np.full((1, 70), 0.01)
    zs = []
    for _ in range(1500):
        s = p.step(u)
        zs.append(s.com[0, 2])
        if s.failed[0]:
            break
    assert s.fail_reason == ["com_low"], s.fail_reason
    assert zs[-1] < COM_FAIL_HEIGHT <= min(zs[:-1]), (zs[-1], min(zs[:-1]))
    assert s.fail_time[0] == pytest.approx(len(zs) * p.control_period)


def test_divergence_is_isolated(model, q0):
    B, n_before, n_after = 3, 20, 40
    u = _moving_excitation(B)
    ref = Plant(model, B, **MECHANICS)
    ref.reset(q0, 0.05)
    ref_seq = _run(ref, u, n_before + n_after)
    p = Plant(model, B, **MECHANICS)
    p.reset(q0, 0.05)
    seq = _run(p, u, n_before)
    p.data[1].qvel[3] = np.nan  # poison one simulation's state
    seq += _run(p, u, n_after)
    s = seq[-1]
    assert s.failed.tolist() == [False, True, False] and s.fail_reason[1] == "diverged"
    # detected inside the first tick after the poisoning (the plant stamps the tick's start)
    t_tick = n_before * p.control_period
    assert t_tick - 1e-12 <= s.fail_time[1] <= t_tick + p.control_period + 1e-12
    for name in FIELDS:
        a, b = _stack(seq, name)[:, [0, 2]], _stack(ref_seq, name)[:, [0, 2]]
        assert np.array_equal(a, b, equal_nan=True), f"{name} of the healthy simulations changed"


# ----------------------------------------------------------------------------- determinism
def test_reset_twice_identical(model, q0):
    p = Plant(model, 2, **MECHANICS)
    u = _moving_excitation(2)
    runs = []
    for _ in range(2):
        p.reset(q0, 0.05)
        runs.append(_run(p, u, 40))
    for name in FIELDS:
        assert np.array_equal(_stack(runs[0], name), _stack(runs[1], name), equal_nan=True), name


def test_batch_equals_single_runs(model, q0):
    B, n = 3, 60
    u = _moving_excitation(B)
    post = q0 + np.radians([[0, 0, 0, 0, 0, 0, 0], [1, 2, -2, 1, 2, -2, 1], [-1, 0, -3, 2, 0, -3, 2]])
    p = Plant(model, B, **MECHANICS)
    p.reset(post, 0.05)
    batch = _run(p, u, n)
    assert not batch[-1].failed.any(), batch[-1].fail_reason
    for i in range(B):
        single = Plant(model, 1, **MECHANICS)
        single.reset(post[i], 0.05)
        one = _run(single, u[i:i + 1], n)
        for name in FIELDS:
            assert np.array_equal(_stack(batch, name)[:, i], _stack(one, name)[:, 0], equal_nan=True), \
                f"row {i}: {name} differs between B = {B} and B = 1"


# ----------------------------------------------------------------------------- feet
def test_static_penetration_equal_share(model):
    """Each of the 8 spheres carrying 1/8 of the body weight sinks 0.50–0.63 mm."""
    W = model.total_mass * G
    r = np.asarray(model.spheres.radius)
    h = penetration_for_load(W / len(r), r, ContactParams())
    assert ((h > 0.50e-3) & (h < 0.64e-3)).all(), h
    np.testing.assert_allclose(sorted(set(np.round(h * 1e3, 3))), [0.503, 0.576, 0.634])
    hf = flat_penetration(W, r, ContactParams())
    assert 0.50e-3 < hf < 0.63e-3


@pytest.fixture(scope="module")
def held(model, q0, tmp_path_factory):
    return _held_model(model, q0, tmp_path_factory.mktemp("held"))


def _settle_held(model, q0, n: int, penetration: float | None = None, push: float = 0.0):
    """Run the held model n ticks at minimal excitation; returns the plant, the sensings and the
    mean x of the two foot bodies per tick (m). ``push``: horizontal force on the pelvis (N)."""
    p = Plant(model, 1, **MECHANICS, failure_spheres=())
    p.reset(q0, 0.01, penetration=penetration)
    p.data[0].qfrc_applied[model.pelvis_dof_adr[0]] = push
    u = np.full((1, 70), 0.01)
    seq, foot_x = [], []
    feet = list(model.foot_body_ids)
    for _ in range(n):
        seq.append(p.step(u))
        foot_x.append(p.data[0].xipos[feet, 0].mean())
    return p, seq, np.array(foot_x)


def test_held_statics(held, q0):
    """A rigid (held) body stands on its 8 spheres: weight carried, CoP between heel and toe.
    It keeps rocking slowly heel↔toe (lightly damped), so the checks average over 0.3 s."""
    p, seq, _ = _settle_held(held, q0, 1000)
    W = held.total_mass * G
    fz = _stack(seq, "grf")[:, 0, :, 2].sum(axis=1)
    assert not seq[-1].failed.any()
    assert abs(fz[-300:].mean() - W) < 5e-3 * W, fz[-300:].mean() / W
    cop = _stack(seq, "cop")[200:, 0, 0]
    c = p.data[0].site_xpos[np.asarray(held.spheres.site_ids), 0]
    assert (cop > c[[0, 4]].min()).all() and (cop < c[[3, 7]].max()).all()
    # penetrations stay within the Hertz range for a body weight shared by a few spheres
    f = _stack(seq, "sphere_force")[-300:, 0, :, 2]
    h = penetration_for_load(f, np.asarray(held.spheres.radius)[None], ContactParams())
    assert h.max() < 1.5e-3 and h.mean(axis=0)[[0, 4]].min() > 0.5e-3


def test_creep_under_one_percent_tangential_load(held, q0):
    """No stiction: a 1 % horizontal load makes the feet slip at ≈ 0.01/9.6 m/s ≈ 1 mm/s."""
    W = held.total_mass * G
    _, still, x0 = _settle_held(held, q0, 1000)
    _, pushed, x1 = _settle_held(held, q0, 1000, push=0.01 * W)

    def speed(x):  # m/s between the windows [0.2, 0.5] s and [0.7, 1.0] s
        return (x[700:].mean() - x[200:500].mean()) / 0.5

    slip = speed(x1 - x0)
    mu_slope = (2 * 0.9 - 0.9) / 0.1 + 0.6   # μ(v_s) ≈ 9.6 s/m · v_s below v_t
    assert slip == pytest.approx(0.01 / mu_slope, rel=0.3), slip
    assert abs(speed(x0)) < 1.5e-3  # unpushed drift from the rocking stays at creep level
    assert not pushed[-1].failed[0]


def test_drop_2cm_settles(held, q0):
    """Dropped from 2 cm with a rigid posture: bounded impact, no blow-up, weight carried."""
    p, seq, foot_x = _settle_held(held, q0, 1000, penetration=-0.02)
    W = held.total_mass * G
    fz = _stack(seq, "grf")[:, 0, :, 2].sum(axis=1)
    assert not seq[-1].failed[0], seq[-1].fail_reason
    assert fz[:40].max() == 0.0, "the body must start in the air"
    assert fz.max() < 25 * W  # impact on a rigid body: bounded
    assert abs(fz[-300:].mean() - W) < 2e-2 * W, fz[-300:].mean() / W
    assert np.isfinite(_stack(seq, "q")).all()
    assert abs(foot_x[-1] - foot_x[0]) < 0.02  # explicit friction stays stable at dt 0.5 ms


def test_failed_row_frozen_in_batch(model, q0):
    p = Plant(model, 2, **MECHANICS)
    p.reset(q0, 0.05)
    u = np.stack([np.full(70, 0.05), np.full(70, 0.3)])
    while not p.sensing.failed[0]:
        s = p.step(u)
        assert not s.failed[1]
    frozen = p.sensing
    later = _run(p, u, 5)[-1]
    for name in ("fiber_length", "tendon_force", "activation", "q"):
        assert np.array_equal(getattr(later, name)[0], getattr(frozen, name)[0]), name


def test_unfrozen_failure_keeps_simulating(model, q0):
    """freeze_failed=False: the first event is recorded (time, reason) and the physics goes on,
    bit-identical to the frozen run up to the event."""
    u = np.full((1, 70), 0.05)
    frozen = Plant(model, 1, **MECHANICS)
    going = Plant(model, 1, **MECHANICS, freeze_failed=False)
    a, b = frozen.reset(q0, 0.05), going.reset(q0, 0.05)
    while not a.failed[0]:
        a, b = frozen.step(u), going.step(u)
        np.testing.assert_array_equal(a.q, b.q)
    assert b.failed[0] and b.fail_time[0] == a.fail_time[0] and b.fail_reason == a.fail_reason
    later = [going.step(u) for _ in range(20)]
    assert np.abs(later[-1].q - b.q).max() > 0, "the unfrozen simulation must keep moving"
    assert later[-1].fail_time[0] == a.fail_time[0] and later[-1].fail_reason == a.fail_reason
    assert np.array_equal(frozen.step(u).q, a.q)


def test_plant_options_match_keywords(model, q0):
    """Plant(model, B, PlantOptions(...)) is the plant of the same keywords: same set-up, same steps
    bit for bit; a keyword overrides the options; an unknown keyword is a TypeError naming it."""
    kw = dict(MECHANICS, dt=0.001, tendon="rigid", freeze_failed=False, noise_seed=3)
    a = Plant(model, 2, **kw)
    b = Plant(model, 2, PlantOptions(**kw))
    assert (a.dt, a.tendon, a.freeze_failed, a.options) == (b.dt, b.tendon, b.freeze_failed, b.options)
    np.testing.assert_array_equal(a.noise_seeds, b.noise_seeds)
    u = _moving_excitation(2)
    for p in (a, b):
        p.reset(q0, activation=0.05)
    sa, sb = _run(a, u, 20)[-1], _run(b, u, 20)[-1]
    assert np.array_equal(sa.q, sb.q) and np.array_equal(sa.tendon_force, sb.tendon_force)
    assert Plant(model, 1, PlantOptions(dt=0.001), dt=0.0005).dt == 0.0005
    with pytest.raises(TypeError, match="dtt"):
        Plant(model, 1, dtt=0.001)
