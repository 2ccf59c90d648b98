"""Millard default curves: construction (control points), landmarks, OpenSim 4.6 agreement."""
from __future__ import annotations

import numpy as np
import pytest

from stance_sim.physics import curves

# (curve, segment) -> (X0..X5, Y0..Y5), the design note's control-point table
CONTROL_POINTS = {
    ("T", 0): ([1, 1.001856061, 1.001856061, 1.009094697, 1.009094697, 1.014477273],
               [0, 0, 0, 0.08333333, 0.08333333, 0.16666667]),
    ("T", 1): ([1.014477273, 1.019859848, 1.019859848, 1.031181818, 1.031181818, 1.037121212],
               [0.16666667, 0.25, 0.25, 0.5, 0.5, 0.66666667]),
    ("PE", 0): ([1, 1.01225, 1.01225, 1.02275, 1.02275, 1.035], [0, 0, 0, 0.00105, 0.00105, 0.0035]),
    ("PE", 1): ([1.035, 1.273018817, 1.273018817, 1.472518817, 1.472518817, 1.7],
                [0.0035, 0.05110376, 0.05110376, 0.35005376, 0.35005376, 1]),
    ("L", 0): ([0.4441, 0.469831, 0.469831, 0.484126, 0.484126, 0.58705],
               [0, 0, 0, 0.0405224, 0.0405224, 0.405224]),
    ("L", 1): ([0.58705, 0.6817072487, 0.6817072487, 0.7070022487, 0.7070022487, 0.84],
               [0.405224, 0.74063314, 0.74063314, 0.79063314, 0.79063314, 0.905224]),
    ("L", 2): ([0.84, 0.939, 0.939, 0.955, 0.955, 1], [0.905224, 0.9905224, 0.9905224, 1, 1, 1]),
    ("L", 3): ([1, 1.0675, 1.0675, 1.110615, 1.110615, 1.43115], [1, 1, 1, 0.95, 0.95, 0.5]),
    ("L", 4): ([1.43115, 1.751685, 1.751685, 1.7898, 1.7898, 1.8123], [0.5, 0.05, 0.05, 0, 0, 0]),
    ("V", 0): ([-1, -0.971, -0.971, -0.929, -0.929, -0.9], [0, 0, 0, 0.00525, 0.00525, 0.0125]),
    ("V", 1): ([-0.9, -0.4711052632, -0.4711052632, -0.0931052632, -0.0931052632, 0],
               [0.0125, 0.11972368, 0.11972368, 0.53447368, 0.53447368, 1]),
    ("V", 2): ([0, 0.0435360825, 0.0435360825, 0.2055360825, 0.2055360825, 0.9],
               [1, 1.21768041, 1.21768041, 1.28833041, 1.28833041, 1.3925]),
    ("V", 3): ([0.9, 0.941, 0.941, 0.959, 0.959, 1], [1.3925, 1.39865, 1.39865, 1.4, 1.4, 1.4]),
}

TABLES = {"T": curves.tendon_curve, "PE": curves.fiber_curve, "L": curves.active_curve,
          "V": curves.velocity_curve}


@pytest.mark.parametrize("key", sorted(CONTROL_POINTS))
def test_control_points(key):
    name, seg = key
    bez = TABLES[name]().curve
    X, Y = CONTROL_POINTS[key]
    assert bez.X.shape[1] == 6
    np.testing.assert_allclose(bez.X[seg], X, atol=1e-8)
    np.testing.assert_allclose(bez.Y[seg], Y, atol=1e-8)


def test_segment_counts():
    assert [len(TABLES[k]().curve.X) for k in ("T", "PE", "L", "V")] == [2, 2, 5, 4]


# §2.5 landmarks (values as printed: 5-7 significant digits)
LANDMARKS = {
    "T": ([1.0, 1.010, 1.020, 1.033, 1.0371212, 1.040, 1.049, 1.060],
          [0, 0.0996783, 0.2609360, 0.5537585, 0.6666667, 0.7474490, 1.0, 1.30867]),
    "PE": ([1.0, 1.1, 1.2, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8],
           [0, 0.01704, 0.04969, 0.12611, 0.26289, 0.46026, 0.7170695, 1.0, 1.28571]),
    "L": ([0.4441, 0.5, 0.6, 0.7, 0.75, 0.8, 0.9, 1.0, 1.1, 1.2, 1.25, 1.3, 1.4, 1.5, 1.6, 1.7, 1.8123],
          [0, 0.09853, 0.45110, 0.76702, 0.82604, 0.87068, 0.95676, 1, 0.95738, 0.82368, 0.75402,
           0.68403, 0.54373, 0.40334, 0.26303, 0.12316, 0]),
    "V": ([-1, -0.9, -0.75, -0.5, -0.25, -0.1, 0, 0.1, 0.25, 0.5, 0.75, 1],
          [0, 0.0125, 0.05152, 0.1580856, 0.38733, 0.62521, 1, 1.22515, 1.28321, 1.3311316, 1.36995, 1.4]),
}


@pytest.mark.parametrize("name", sorted(LANDMARKS))
def test_landmarks(name):
    x, y = LANDMARKS[name]
    got = TABLES[name]().value(np.array(x))
    # printed to 5 decimals at worst: half a unit in the last printed digit
    np.testing.assert_allclose(got, y, atol=6e-6)


def test_landmark_slopes():
    assert curves.tendon_curve().slope(1.049) == pytest.approx(1.375 / 0.049, rel=1e-9)
    assert curves.tendon_curve().slope(1.2) == pytest.approx(1.375 / 0.049, rel=1e-12)
    assert curves.fiber_curve().slope(1.7) == pytest.approx(2 / 0.7, rel=1e-9)
    assert curves.velocity_curve().slope(0.0) == pytest.approx(5.0, rel=1e-6)
    assert curves.velocity_curve().slope(np.array([-1.0, 1.0])) == pytest.approx([0, 0], abs=1e-9)
    xs = np.linspace(0.4, 1.9, 20001)
    dl = curves.active_curve().slope(xs)
    assert np.max(np.abs(dl)) == pytest.approx(3.5434, abs=1e-3)
    assert xs[np.argmax(np.abs(dl))] == pytest.approx(0.587, abs=2e-3)


def test_extrapolation_rules():
    fT, fPE, fL, fV = (TABLES[k]() for k in ("T", "PE", "L", "V"))
    k = 1.375 / 0.049
    x_toe = 1.0371212121212122
    np.testing.assert_allclose(fT.value([0.5, 0.99, 1.0]), 0.0, atol=1e-15)
    np.testing.assert_allclose(fT.value([1.1, 1.5]), 2 / 3 + k * (np.array([1.1, 1.5]) - x_toe), rtol=1e-10)
    np.testing.assert_allclose(fPE.value([0.3, 0.99]), 0.0, atol=1e-15)
    np.testing.assert_allclose(fPE.value([2.0, 3.0]), 1.0 + (np.array([2.0, 3.0]) - 1.7) * 2 / 0.7, rtol=1e-10)
    np.testing.assert_allclose(fL.value_slope([0.1, 0.44, 1.82, 5.0]), 0.0, atol=1e-13)
    np.testing.assert_allclose(fV.value([-5.0, -1.01]), 0.0, atol=1e-15)
    np.testing.assert_allclose(fV.value([1.01, 50.0]), 1.4, atol=1e-12)


def test_shapes_and_nan():
    x = np.full((3, 4, 5), 1.02)
    y, dy = curves.tendon_curve().value_slope(x)
    assert y.shape == dy.shape == (3, 4, 5)
    assert np.ndim(curves.force_velocity(0.3)) == 0
    with np.errstate(invalid="ignore"):
        assert np.isnan(curves.active_force_length(np.array([np.nan, 1.0]))[0])


def test_table_matches_bezier():
    """Hermite tables vs the exact Bézier solve between the nodes."""
    for key, tab in TABLES.items():
        t = tab()
        x = np.linspace(t.x_min - 0.05, t.x_max + 0.05, 7777)
        y, dy = t.value_slope(x)
        ye, dye = t.curve.exact(x)
        assert np.max(np.abs(y - ye)) < 1e-10, key
        assert np.max(np.abs(dy - dye)) < 1e-6, key


def test_force_velocity_inverse():
    v = np.linspace(-0.99, 0.99, 101)
    np.testing.assert_allclose(curves.force_velocity_inverse(curves.force_velocity(v)), v, atol=1e-5)
    assert curves.force_velocity_inverse(np.array([-1.0, 2.0])) == pytest.approx([-1, 1])


def test_tendon_strain_parameter():
    t = curves.tendon_curve(0.033)
    assert t.value(1.033) == pytest.approx(1.0, abs=1e-9)
    assert t.slope(1.033) == pytest.approx(1.375 / 0.033, rel=1e-9)
    with pytest.raises(ValueError, match="strain"):
        curves.build_tendon_curve(0.0)


@pytest.mark.opensim
def test_against_opensim_curve_objects(osim):
    """Value and slope vs OpenSim 4.6's own curve objects at many points (in and beyond the domains)."""
    fal = osim.ActiveForceLengthCurve()
    fal.setMinValue(0.0)
    fv = osim.ForceVelocityCurve()
    assert fv.getConcentricSlopeAtVmax() == 0.0 and fv.getEccentricSlopeAtVmax() == 0.0
    cases = [("T", osim.TendonForceLengthCurve(), 0.98, 1.08),
             ("PE", osim.FiberForceLengthCurve(), 0.9, 1.9),
             ("L", fal, 0.3, 1.95),
             ("V", fv, -1.2, 1.2)]
    rng = np.random.default_rng(0)
    for key, oc, lo, hi in cases:
        x = np.concatenate([np.linspace(lo, hi, 1501), rng.uniform(lo, hi, 500)])
        ref = np.array([oc.calcValue(float(v)) for v in x])
        dref = np.array([oc.calcDerivative(float(v), 1) for v in x])
        y, dy = TABLES[key]().value_slope(x)
        assert np.max(np.abs(y - ref)) < 1e-9, key
        # slopes are relative to the curve's steepness (f_T reaches 28)
        assert np.max(np.abs(dy - dref)) < 1e-6 * max(1.0, np.max(np.abs(dref))), key
