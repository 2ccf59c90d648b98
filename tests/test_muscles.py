"""Millard muscles: static equilibrium (T3), dynamics (T4), stiffness (T5), robustness, OpenSim 4.6."""
from __future__ import annotations

import numpy as np
import pytest

from stance_sim.physics import curves
from stance_sim.physics.activation import activation_step
from stance_sim.errors import ModelError
from stance_sim.physics.muscles import MillardMuscles, MuscleParams

TEST_MUSCLE = dict(F0=1000.0, l_o=0.1, l_s=0.2, alpha_o=0.1, vmax=10.0)

# T3 (OpenSim 4.6): L, a, l_M, F_T
T3 = [(0.28, 0.01, 0.080191, 8.6555), (0.28, 0.20, 0.077722, 168.7363), (0.28, 0.50, 0.075262, 410.5816),
      (0.28, 1.00, 0.072375, 791.8929), (0.30, 0.01, 0.100036, 9.9501), (0.30, 0.20, 0.097208, 198.8691),
      (0.30, 0.50, 0.094414, 493.1628), (0.30, 1.00, 0.091036, 959.7103), (0.32, 0.01, 0.119138, 53.8337),
      (0.32, 0.20, 0.116995, 209.2201), (0.32, 0.50, 0.114460, 476.6013), (0.32, 1.00, 0.110926, 961.3576)]

T4_T = [0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.31, 0.32, 0.35, 0.4, 0.5, 0.6]
T4_D1_COMPLIANT = [79.25, 168.17, 327.86, 630.97, 847.38, 947.80, 958.60, 824.42, 589.72, 276.34, 111.06, 31.81, 15.63]
T4_D1_LM = [0.098812, 0.097597, 0.095871, 0.093366, 0.091832, 0.091121, 0.091044, 0.091995, 0.093663,
            0.096364, 0.098347, 0.099606, 0.099914]
T4_D1_RIGID = [292.42, 440.45, 616.92, 844.61, 955.41, 991.89, 994.80, 652.18, 470.10, 228.40, 97.99, 30.43, 15.37]
T4_D2_T = [0.02, 0.05, 0.1, 0.2]
T4_D2 = {(+0.05, "compliant"): [569.38, 586.20, 587.83, 590.76], (+0.05, "rigid"): [588.42, 590.32, 592.79, 578.52],
         (-0.05, "compliant"): [417.37, 381.83, 367.49, 351.05], (-0.05, "rigid"): [379.54, 379.45, 378.30, 364.43]}


def params(n: int = 1, **kw) -> MuscleParams:
    d = {**TEST_MUSCLE, **kw}
    return MuscleParams.from_arrays(*(np.full(n, d[k]) for k in ("F0", "l_o", "l_s", "alpha_o", "vmax")))


def excitation_d1(t: float) -> float:
    return 1.0 if t < 0.3 - 1e-12 else 0.01


def run_d1(tendon: str, dt: float, n_sims: int = 1):
    m = MillardMuscles(params(), n_sims, dt, tendon=tendon)
    L = np.full((n_sims, 1), 0.30)
    a = np.full((n_sims, 1), 0.01)
    m.equilibrate(L, a)
    out = {}
    for k in range(int(round(0.6 / dt))):
        a = activation_step(a, excitation_d1(k * dt), dt)
        F = m.step(L, np.zeros_like(L), a)
        out[round((k + 1) * dt, 9)] = (F[:, 0].copy(), m.fiber_length[:, 0].copy())
    return out


# ------------------------------------------------------------------------------------------
def test_params_derived_and_validation():
    p = MuscleParams.from_arrays([1000, 500], [0.1, 0.2], [0.2, 0.3], [0.1, 0.0], 10)
    np.testing.assert_allclose(p.h, [0.1 * np.sin(0.1), 0.0])
    np.testing.assert_allclose(p.l_min, [0.04441, 0.08882])
    assert p.vmax.shape == (2,) and p.n_muscles == 2
    big = MuscleParams.from_arrays(1.0, 0.1, 0.1, 1.4)   # pennation bound dominates l_min
    assert big.l_min[0] == pytest.approx(0.1 * np.sin(1.4) / np.sin(np.arccos(0.1)))
    with pytest.raises(ModelError, match="l_o"):
        MuscleParams.from_arrays([1, 2], [0.1, -0.1], 0.2, 0.0)
    with pytest.raises(ModelError, match="l_s"):
        MuscleParams.from_arrays([1, 2], 0.1, [0.2, 0.2, 0.2], 0.0)
    with pytest.raises(ModelError, match="alpha_o"):
        MuscleParams.from_arrays(1, 0.1, 0.2, 1.5)
    with pytest.raises(ModelError, match="beta"):
        MuscleParams.from_arrays(1, 0.1, 0.2, 0.0, beta=0.0)
    with pytest.raises(ModelError, match="F0"):
        MuscleParams.from_arrays([np.nan], 0.1, 0.2, 0.0)


def test_bad_inputs():
    p = params(3)
    with pytest.raises(ModelError, match="tendon"):
        MillardMuscles(p, 2, 5e-4, tendon="elastic")
    with pytest.raises(ModelError, match="dt"):
        MillardMuscles(p, 2, 0.0)
    m = MillardMuscles(p, 2, 5e-4)
    with pytest.raises(ModelError, match="L must have shape"):
        m.equilibrate(np.zeros((2, 4)), 0.1)
    with pytest.raises(ModelError, match="a must have shape"):
        m.step(np.full((2, 3), 0.3), np.zeros((2, 3)), np.zeros((5, 3)))


@pytest.mark.parametrize("tendon", ["compliant"])
def test_t3_static_equilibrium(tendon):
    m = MillardMuscles(params(), len(T3), 5e-4, tendon=tendon)
    L = np.array([r[0] for r in T3])[:, None]
    a = np.array([r[1] for r in T3])[:, None]
    F = m.equilibrate(L, a)
    np.testing.assert_allclose(m.fiber_length[:, 0], [r[2] for r in T3], rtol=1e-5)
    np.testing.assert_allclose(F[:, 0], [r[3] for r in T3], rtol=1e-5)
    # equilibrium: fibre force along the tendon equals the tendon force; state is at rest
    np.testing.assert_allclose(m.fiber_force_along_tendon(L, a), F, rtol=1e-9, atol=1e-6)
    assert np.all(m.fiber_velocity == 0) and np.all(m.fiber_length_prev == m.fiber_length)
    np.testing.assert_allclose(np.sin(m.pennation) * m.fiber_length, 0.1 * np.sin(0.1), rtol=1e-12)


def test_rigid_static_closed_form():
    m = MillardMuscles(params(), 3, 5e-4, tendon="rigid")
    L = np.array([[0.28], [0.30], [0.32]])
    F = m.equilibrate(L, 0.5)
    h = 0.1 * np.sin(0.1)
    lm = np.sqrt((L - 0.2) ** 2 + h * h)
    cos = (L - 0.2) / lm
    ref = 1000 * (0.5 * curves.active_force_length(lm / 0.1) + curves.fiber_force_length(lm / 0.1)) * cos
    np.testing.assert_allclose(F, ref, rtol=1e-12)
    np.testing.assert_allclose(m.fiber_length, lm, rtol=1e-12)


def test_t4_d1_compliant():
    out = run_d1("compliant", 5e-4)
    F = np.array([out[t][0][0] for t in T4_T])
    lm = np.array([out[t][1][0] for t in T4_T])
    late = np.array(T4_T) >= 0.01
    assert np.max(np.abs(F[late] / np.array(T4_D1_COMPLIANT)[late] - 1)) < 0.01
    assert np.max(np.abs(lm / np.array(T4_D1_LM) - 1)) < 0.002


def test_t4_d1_rigid():
    out = run_d1("rigid", 5e-4)
    F = np.array([out[t][0][0] for t in T4_T])
    late = np.array(T4_T) >= 0.01
    assert np.max(np.abs(F[late] / np.array(T4_D1_RIGID)[late] - 1)) < 0.01


@pytest.mark.parametrize("tendon", ["compliant", "rigid"])
def test_t4_d2_ramps(tendon):
    dt = 5e-4
    m = MillardMuscles(params(), 2, dt, tendon=tendon)
    v = np.array([[0.05], [-0.05]])
    a = np.full((2, 1), 0.5)
    m.equilibrate(np.full((2, 1), 0.30), a)
    out = {}
    for k in range(int(round(0.2 / dt))):
        t = (k + 1) * dt
        out[round(t, 9)] = m.step(0.30 + v * t, v, a)[:, 0].copy()
    got = np.array([out[t] for t in T4_D2_T])
    ref = np.array([T4_D2[(+0.05, tendon)], T4_D2[(-0.05, tendon)]]).T
    assert np.max(np.abs(got / ref - 1)) < 0.01


def test_fiber_velocity_is_backward_euler():
    dt = 5e-4
    m = MillardMuscles(params(4), 3, dt)
    rng = np.random.default_rng(3)
    L = 0.30 + 0.01 * rng.standard_normal((3, 4))
    m.equilibrate(L, 0.2)
    for k in range(50):
        prev = m.fiber_length.copy()
        a = rng.uniform(0, 1, (3, 4))
        Lk = L + 0.02 * np.sin(40 * k * dt + np.arange(4))
        F = m.step(Lk, np.zeros_like(Lk), a)
        np.testing.assert_allclose(m.fiber_velocity, (m.fiber_length - prev) / dt, rtol=1e-12, atol=1e-12)
        np.testing.assert_array_equal(m.fiber_length_prev, prev)
        # the backward-Euler equilibrium holds at the new state
        np.testing.assert_allclose(m.fiber_force_along_tendon(Lk, a), F, atol=1e-7 * 1000)


def test_batch_rows_independent():
    """A batch of different sims equals the same sims run one at a time (no cross-talk)."""
    dt = 5e-4
    p = params(2, l_s=0.15)
    rng = np.random.default_rng(4)
    L0 = 0.26 + 0.02 * rng.random((5, 2))
    acts = rng.random((40, 5, 2))
    mb = MillardMuscles(p, 5, dt)
    mb.equilibrate(L0, acts[0])
    singles = [MillardMuscles(p, 1, dt) for _ in range(5)]
    for i, s in enumerate(singles):
        s.equilibrate(L0[i:i + 1], acts[0][i:i + 1])
    for k in range(40):
        Lk = L0 + 0.001 * k * (np.arange(5)[:, None] - 2)
        Fb = mb.step(Lk, 0 * Lk, acts[k])
        for i, s in enumerate(singles):
            # equal up to the solver tolerance (1e-8·F0): iteration counts may differ per batch
            np.testing.assert_allclose(s.step(Lk[i:i + 1], 0 * Lk[i:i + 1], acts[k][i:i + 1]), Fb[i:i + 1],
                                       rtol=0, atol=2e-8 * 1000)


# ------------------------------------------------------------------------------------------
# T5: stiff short-tendon muscles; the implicit scheme is stable where explicit Euler is not
T5 = {"sartorius": (dict(F0=156.0, l_o=0.52, l_s=0.1, alpha_o=0.0), 0.784, 0.682679, 22.9371),
      "erector_spinae": (dict(F0=2500.0, l_o=0.12, l_s=0.03, alpha_o=0.0), 0.1884, 0.157995, 378.4313)}


def _explicit_euler_force(p: MuscleParams, L: float, lm0: float, dt: float, n: int) -> float:
    """OpenSim-style explicit fibre integration: solve the damped equilibrium for v̂, l_M += dt·v."""
    lo, ls, F0 = float(p.l_o[0]), float(p.l_s[0]), float(p.F0[0])
    lm = lm0
    for _ in range(n):
        ft = curves.tendon_force_length((L - lm) / ls)
        fl = curves.active_force_length(lm / lo)
        fpe = curves.fiber_force_length(lm / lo)
        a_, b_ = -50.0, 50.0   # r(v̂) is increasing: bisection
        for _ in range(80):
            v = 0.5 * (a_ + b_)
            r = 0.01 * fl * curves.force_velocity(v) + fpe + 0.1 * v - ft
            a_, b_ = (a_, v) if r > 0 else (v, b_)
        lm = lm + dt * v * lo * 10.0
        if not np.isfinite(lm) or lm <= 0:
            return float("nan")
    return float(F0 * curves.tendon_force_length((L - lm) / ls))


@pytest.mark.parametrize("name", sorted(T5))
def test_t5_stiff_muscles_implicit_stable(name):
    kw, L, lm_ref, F_ref = T5[name]
    p = params(**kw)
    for dt in (5e-4, 1e-3):
        m = MillardMuscles(p, 1, dt)
        L2 = np.full((1, 1), L)
        F = m.equilibrate(L2, 0.01)
        assert m.fiber_length[0, 0] == pytest.approx(lm_ref, rel=1e-5)
        assert F[0, 0] == pytest.approx(F_ref, rel=1e-5)
        m.fiber_length *= 1.002
        m.fiber_length_prev[...] = m.fiber_length
        forces = [m.step(L2, np.zeros((1, 1)), 0.01)[0, 0] for _ in range(int(round(0.1 / dt)))]
        assert np.all(np.isfinite(forces))
        assert forces[-1] == pytest.approx(F_ref, rel=1e-3)
        # monotone return, no oscillation (L-stable)
        dev = np.array(forces) - F_ref
        assert np.all(np.diff(np.abs(dev)) <= 1e-9)
    # explicit Euler at 0.5 ms does not return to the equilibrium force (diverges or settles wrong)
    Fe = _explicit_euler_force(p, L, lm_ref * 1.002, 5e-4, 200)
    assert not (abs(Fe - F_ref) < 0.01 * F_ref)


# ------------------------------------------------------------------------------------------
def _edge_setup(tendon):
    p = MuscleParams.from_arrays([1000, 156, 2500, 300], [0.1, 0.52, 0.12, 0.05], [0.2, 0.1, 0.03, 0.3],
                                 [0.1, 0.0, 0.0, 0.4], 10)
    return p, MillardMuscles(p, 6, 5e-4, tendon=tendon)


@pytest.mark.parametrize("tendon", ["compliant", "rigid"])
def test_nan_free_edge_cases(tendon):
    p, m = _edge_setup(tendon)
    Lnom = np.asarray(p.l_s + p.l_o * np.cos(p.alpha_o))
    scale = np.array([1.0, 0.2, 0.6, 1.0, 1.6, 3.0])[:, None]   # slack ... fibre at bounds ... overstretched
    L = Lnom * scale
    a = np.array([0.0, 0.0, 0.01, 1.0, 0.5, 1.0])[:, None] * np.ones(4)
    F = m.equilibrate(L, a)
    assert np.all(np.isfinite(F)) and np.all(F >= 0)
    assert np.all(m.fiber_length >= p.l_min * (1 - 1e-12))
    # very short paths: slack tendon, fibre at its floor, tiny force
    if tendon == "rigid":
        np.testing.assert_allclose(m.fiber_length[1], p.l_min, rtol=1e-12)
    assert np.all(F[1] < 1e-6 * p.F0)
    # a = 0 uses the 0.01 floor
    F0a = F.copy()
    F01 = m.equilibrate(L, np.maximum(a, 0.01))
    np.testing.assert_allclose(F0a, F01, rtol=1e-12)
    rng = np.random.default_rng(5)
    for k in range(200):
        jump = rng.choice([-1.0, 1.0], size=L.shape) * rng.uniform(0, 0.05, L.shape)   # up to ±100 m/s
        Lk = np.maximum(L + jump, 1e-3)
        Ldot = jump / 5e-4
        F = m.step(Lk, Ldot, rng.uniform(-0.2, 1.2, L.shape))
        for arr in (F, m.fiber_length, m.fiber_velocity, m.pennation):
            assert np.all(np.isfinite(arr)), k
        assert np.all(F >= 0)
        assert np.all(m.fiber_length >= p.l_min * (1 - 1e-12))
        assert np.all(m.pennation <= np.arccos(0.1) + 1e-12)


def test_clamped_fibre_at_floor():
    """A path shorter than l_Mmin + l_s: the fibre sits at l_Mmin with zero velocity, tendon slack."""
    p = params()
    m = MillardMuscles(p, 1, 5e-4)
    L = np.full((1, 1), 0.2)
    m.equilibrate(L, 1.0)
    assert m.fiber_length[0, 0] == pytest.approx(p.l_min[0], rel=1e-12)
    for _ in range(5):
        F = m.step(L, np.zeros((1, 1)), 1.0)
    assert m.fiber_length[0, 0] == pytest.approx(p.l_min[0], rel=1e-12)
    assert m.fiber_velocity[0, 0] == 0.0 and F[0, 0] == 0.0


def test_newton_fixed_iterations_suffice_mostly():
    """Warm-started Newton: the fixed 3 iterations converge for smooth motion (few extra iterations)."""
    dt = 5e-4
    p = params(70)
    m = MillardMuscles(p, 20, dt)
    L = 0.30 + 0.01 * np.random.default_rng(6).standard_normal((20, 70))
    m.equilibrate(L, 0.2)
    extra = []
    for k in range(200):
        t = k * dt
        m.step(L + 0.005 * np.sin(2 * np.pi * 2 * t), 0 * L, 0.2 + 0.1 * np.sin(2 * np.pi * 3 * t))
        extra.append(m.n_extra_last)
    assert np.mean(extra[5:]) < 0.05 * 20 * 70


# ------------------------------------------------------------------------------------------
# Live OpenSim 4.6 oracle: one Millard2012EquilibriumMuscle between ground and a slider block
def _osim_muscle(osim, F0, l_o, l_s, alpha_o, rigid=False, excitation=None, motion=None):
    """Model whose MT length is the slider coordinate x (m): locked (fixed) or prescribed x(t)."""
    osim.Logger.setLevelString("error")
    model = osim.Model()
    model.setGravity(osim.Vec3(0))
    body = osim.Body("block", 1.0, osim.Vec3(0), osim.Inertia(1e-3))
    model.addBody(body)
    joint = osim.SliderJoint("slider", model.getGround(), osim.Vec3(0), osim.Vec3(0), body, osim.Vec3(0), osim.Vec3(0))
    coord = joint.updCoordinate()
    coord.setName("x")
    coord.setRangeMin(-1.0)
    coord.setRangeMax(5.0)
    if motion is not None:
        coord.setPrescribedFunction(motion)
        coord.setDefaultIsPrescribed(True)
    model.addJoint(joint)
    mus = osim.Millard2012EquilibriumMuscle("m", F0, l_o, l_s, alpha_o)
    mus.addNewPathPoint("origin", model.updGround(), osim.Vec3(0))
    mus.addNewPathPoint("insertion", body, osim.Vec3(0))
    mus.set_fiber_damping(0.1)
    mus.set_activation_time_constant(0.02)
    mus.set_deactivation_time_constant(0.04)
    mus.set_minimum_activation(0.01)
    mus.set_max_contraction_velocity(10.0)
    mus.set_ignore_tendon_compliance(rigid)
    model.addForce(mus)
    if excitation is not None:
        ctl = osim.PrescribedController()
        ctl.addActuator(mus)
        ctl.prescribeControlForActuator("m", excitation)
        model.addController(ctl)
    return model, mus, coord


def _osim_equilibrium(osim, kw, L, a):
    model, mus, coord = _osim_muscle(osim, kw["F0"], kw["l_o"], kw["l_s"], kw["alpha_o"])
    state = model.initSystem()
    coord.setValue(state, L)
    coord.setLocked(state, True)
    mus.setActivation(state, a)
    model.equilibrateMuscles(state)
    model.realizeDynamics(state)
    return mus.getFiberLength(state), mus.getTendonForce(state)


@pytest.mark.opensim
def test_static_equilibrium_vs_opensim(osim):
    """T3 landmarks, T5 muscles and random parameter sets: l_M and F_T within 1e-6 relative."""
    rng = np.random.default_rng(7)
    cases = [(TEST_MUSCLE, L, a) for L, a, _, _ in T3]
    cases += [({**kw, "vmax": 10.0}, L, 0.01) for kw, L, _, _ in T5.values()]
    for _ in range(12):
        l_o = rng.uniform(0.03, 0.4)
        l_s = l_o * rng.uniform(0.2, 10.0)
        alpha = rng.choice([0.0, rng.uniform(0.0, 0.45)])
        kw = dict(F0=rng.uniform(100, 3000), l_o=l_o, l_s=l_s, alpha_o=alpha, vmax=10.0)
        L = l_s * rng.uniform(1.0, 1.05) + l_o * np.cos(alpha) * rng.uniform(0.6, 1.5)
        cases.append((kw, L, rng.uniform(0.0, 1.0)))
    for kw, L, a in cases:
        lm_ref, F_ref = _osim_equilibrium(osim, kw, L, a)
        m = MillardMuscles(params(**kw), 1, 5e-4)
        F = m.equilibrate(np.full((1, 1), L), a)
        assert m.fiber_length[0, 0] == pytest.approx(lm_ref, rel=1e-6), (kw, L, a)
        assert F[0, 0] == pytest.approx(F_ref, rel=1e-6, abs=1e-7 * kw["F0"]), (kw, L, a)


def _osim_run(osim, model, mus, coord, times, a0, lock):
    state = model.initSystem()
    if lock is not None:
        coord.setValue(state, lock)
        coord.setLocked(state, True)
    mus.setActivation(state, a0)
    model.equilibrateMuscles(state)
    mgr = osim.Manager(model)
    mgr.setIntegratorAccuracy(1e-8)
    state.setTime(0.0)
    mgr.initialize(state)
    F = []
    for t in times:
        state = mgr.integrate(t)
        model.realizeDynamics(state)
        F.append(mus.getTendonForce(state))
    return np.array(F)


@pytest.mark.opensim
@pytest.mark.parametrize("tendon", ["compliant", "rigid"])
def test_d1_isometric_step_vs_opensim_run(osim, tendon):
    """D1 (L = 0.30 m, u 0.01 -> 1 -> 0.01) integrated by OpenSim's Manager vs the dt = 0.5 ms scheme."""
    times = [0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.31, 0.32, 0.35, 0.4]
    u = osim.PiecewiseConstantFunction()
    u.addPoint(0.0, 1.0)
    u.addPoint(0.3, 0.01)
    u.addPoint(10.0, 0.01)
    model, mus, coord = _osim_muscle(osim, 1000.0, 0.1, 0.2, 0.1, rigid=tendon == "rigid", excitation=u)
    F_ref = _osim_run(osim, model, mus, coord, times, 0.01, lock=0.30)
    table = T4_D1_COMPLIANT if tendon == "compliant" else T4_D1_RIGID
    np.testing.assert_allclose(F_ref, [table[T4_T.index(t)] for t in times], rtol=2e-4, atol=0.01)
    out = run_d1(tendon, 5e-4)
    F = np.array([out[t][0][0] for t in times])
    assert np.max(np.abs(F / F_ref - 1)) < 0.01


@pytest.mark.opensim
def test_d2_lengthening_ramp_vs_opensim_run(osim):
    """Prescribed L = 0.30 + v·t (v = ±0.05 m/s) at a = 0.5 (u = 0.5 from the a = 0.5 equilibrium)."""
    dt = 5e-4
    times = [0.02, 0.05, 0.1, 0.2]
    for v in (0.05, -0.05):
        u = osim.Constant(0.5)
        model, mus, coord = _osim_muscle(osim, 1000.0, 0.1, 0.2, 0.1, excitation=u,
                                         motion=osim.LinearFunction(v, 0.30))
        F_ref = _osim_run(osim, model, mus, coord, times, 0.5, lock=None)
        np.testing.assert_allclose(F_ref, T4_D2[(v, "compliant")], rtol=2e-4)
        m = MillardMuscles(params(), 1, dt)
        m.equilibrate(np.full((1, 1), 0.30), 0.5)
        got = {}
        for k in range(int(round(0.2 / dt))):
            t = (k + 1) * dt
            got[round(t, 9)] = m.step(np.full((1, 1), 0.30 + v * t), np.full((1, 1), v), 0.5)[0, 0]
        assert np.max(np.abs(np.array([got[t] for t in times]) / F_ref - 1)) < 0.01
