"""Seeded sensory and motor noise, pushes, support-surface translation and muscle strength in
direct-mode episodes: bit-identical with a seed, different with another, nothing when zero.

SI units; pushes + anterior; short episodes (≤ 1 s) of the shipped preset.
"""
from __future__ import annotations

import dataclasses
import pathlib
import sys

import numpy as np
import pytest

from stance_controller.episode import EpisodeConfig, run_episodes
from stance_sim.physics import kernels
from stance_sim.physics.model import load_model
from stance_sim.physics.noise import NoiseChannel, gaussian, noise_row

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "bench"))
from bench_episode import preset_spec  # noqa: E402

needs_numba = pytest.mark.skipif(not kernels.NUMBA_AVAILABLE, reason="numba not importable")
BASE = EpisodeConfig(duration=0.6)
NOISY = dataclasses.replace(BASE, seed=11, sensory_noise=0.002, sensory_velocity_noise=0.01, motor_noise=0.02,
                            noise_cutoff_hz=8.0)


@pytest.fixture(scope="module")
def model():
    return load_model()


@pytest.fixture(scope="module")
def spec(model):
    return preset_spec(model, 2, np.random.default_rng(1))[0]


@pytest.fixture(scope="module")
def base(model, spec):
    return run_episodes(model, spec, BASE)


def test_gaussian_is_keyed_and_standard():
    w = np.array([gaussian(3, k, 1, i) for k in range(400) for i in range(70)])
    assert abs(w.mean()) < 0.02 and abs(w.std() - 1.0) < 0.02
    assert gaussian(3, 10, 1, 5) == gaussian(3, 10, 1, 5)
    assert len({gaussian(3, 10, 1, 5), gaussian(4, 10, 1, 5), gaussian(3, 11, 1, 5), gaussian(3, 10, 2, 5),
                gaussian(3, 10, 1, 6)}) == 5


def test_coloured_noise_keeps_its_sd_and_is_low_pass():
    ch = NoiseChannel(sd=1.0, cutoff_hz=5.0)
    a, b = ch.filter_coefficients(0.001)
    state, out = np.zeros(200), np.empty(200)
    ys = []
    for k in range(3000):
        noise_row(7, k, 0, a, b, state, out)
        ys.append(out.copy())
    y = np.array(ys)
    assert abs(y.std() - 1.0) < 0.1
    lag1 = np.mean([np.corrcoef(y[:-1, i], y[1:, i])[0, 1] for i in range(20)])
    assert abs(lag1 - a) < 0.02, (lag1, a)
    with pytest.raises(ValueError, match="SD"):
        NoiseChannel(sd=-1.0)


@needs_numba
def test_seeded_noise_is_bit_identical_and_another_seed_differs(model, spec, base):
    r1 = run_episodes(model, spec, NOISY)
    r2 = run_episodes(model, spec, NOISY)
    r3 = run_episodes(model, spec, dataclasses.replace(NOISY, seed=12))
    assert np.array_equal(r1.j_stability, r2.j_stability) and np.array_equal(r1.final_posture, r2.final_posture)
    assert not np.array_equal(r1.j_stability, r3.j_stability)
    assert not np.array_equal(r1.j_stability, base.j_stability)
    # the tick-by-tick path (NeuralController + Plant.step, as the graph) draws the same noise
    r4 = run_episodes(model, spec, NOISY, on_tick=lambda k, s, u: None)
    assert np.array_equal(r1.j_stability, r4.j_stability) and np.array_equal(r1.final_posture, r4.final_posture)
    # one row alone equals that row in the batch
    r5 = run_episodes(model, spec.subset([1]), NOISY)
    assert r5.j_stability[0] == r1.j_stability[1]


def test_zero_noise_and_zero_push_change_nothing(model, spec, base):
    zero = dataclasses.replace(BASE, seed=99, sensory_noise=0.0, motor_noise=0.0, noise_cutoff_hz=5.0,
                               pushes=(("torso", 0.0, 0.2, 0.1),), ground_shift=(0.1, 0.0, 0.2))
    r = run_episodes(model, spec, zero)
    assert np.array_equal(r.j_stability, base.j_stability)
    assert np.array_equal(r.final_posture, base.final_posture)


def test_large_push_falls_with_reason_and_time(model, spec, base):
    back = run_episodes(model, spec, dataclasses.replace(BASE, pushes=(("torso", -300.0, 0.2, 0.2),)))
    fwd = run_episodes(model, spec, dataclasses.replace(BASE, pushes=(("torso", 300.0, 0.2, 0.2),)))
    for r in (back, fwd):
        assert (r.t_fail > 0.2).all() and (r.t_fail < BASE.duration).all(), r.t_fail
    # pushed backwards the body tips back onto its heels (toes lift); forwards, the heels lift
    assert all(reason.startswith("toe_") for reason in back.fail_reason), back.fail_reason
    assert all(reason.startswith("heel_") for reason in fwd.fail_reason), fwd.fail_reason
    assert (base.t_fail == BASE.duration).all()


def test_small_push_and_ground_shift_move_the_com_and_recover(model, spec, base):
    cfg = dataclasses.replace(BASE, duration=1.0)
    quiet = run_episodes(model, spec.subset([0]), cfg, trace=True).extra["trace"][0]
    pushed = run_episodes(model, spec.subset([0]), dataclasses.replace(cfg, pushes=(("pelvis", 20.0, 0.2, 0.1),)),
                          trace=True)
    tr = pushed.extra["trace"][0]
    assert pushed.t_fail[0] == cfg.duration
    np.testing.assert_array_equal(tr[:200], quiet[:200])         # nothing before the push starts
    assert np.abs(tr[:, 0] - quiet[:, 0]).max() > 1e-4             # the CoM moved forward
    shifted = run_episodes(model, spec.subset([0]), dataclasses.replace(cfg, ground_shift=(0.2, 0.01, 0.3)),
                           trace=True).extra["trace"][0]
    assert np.nanmax(np.abs(shifted[:, 1] - quiet[:, 1])) > 1e-3   # the CoP follows the moving floor


def test_reference_plant_agrees_with_noise_and_push(model, spec):
    cfg = dataclasses.replace(NOISY, duration=0.05, pushes=(("torso", 50.0, 0.01, 0.02),))
    fast = run_episodes(model, spec.subset([0]), cfg)
    ref = run_episodes(model, spec.subset([0]), cfg, backend="numpy")
    np.testing.assert_allclose(fast.final_posture, ref.final_posture, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.j_stability, ref.j_stability, rtol=1e-7)


def test_weaker_muscles_change_the_run_and_bad_options_are_rejected(model, spec, base):
    weak = run_episodes(model, spec.subset([0]), dataclasses.replace(BASE, strength=0.8))
    assert weak.j_stability[0] != base.j_stability[0]
    for bad in ({"strength": 0.0}, {"motor_noise": -0.1}, {"motor_noise_mode": "both"}, {"seed": -1},
                {"pushes": (("torso", 1.0, -1.0, 0.1),)}, {"ground_shift": (0.0, 0.01, 0.0)}):
        with pytest.raises(ValueError):
            dataclasses.replace(BASE, **bad)
    with pytest.raises(ValueError, match="no body"):
        run_episodes(model, spec.subset([0]), dataclasses.replace(BASE, pushes=(("head", 1.0, 0.1, 0.1),)))


@needs_numba
def test_per_row_seeds_equal_separate_runs(model, spec):
    """seeds=(11, 12) in one batch gives each row the run it gets alone with that seed."""
    both = run_episodes(model, spec, NOISY, seeds=[11, 12])
    one = run_episodes(model, spec.subset([0]), dataclasses.replace(NOISY, seed=11))
    two = run_episodes(model, spec.subset([1]), dataclasses.replace(NOISY, seed=12))
    assert both.j_stability[0] == one.j_stability[0] and both.j_stability[1] == two.j_stability[0]
    ticks = run_episodes(model, spec, NOISY, seeds=[11, 12], on_tick=lambda k, s, u: None)
    assert np.array_equal(both.j_stability, ticks.j_stability)
