"""Identification of the friction law from the paper's tests (rigtools.identification.friction)."""
import math

import numpy as np
import pytest

from rigtools.physics.friction import (Friction, FrictionAlongStroke, coulomb_viscous_torque, friction_torque,
                                       stribeck_torque, symmetric_friction)
from rigtools.rigs.platform import AXES, axis

X = AXES["x"].friction
DATA = "data/platform"


def _cv_table(f, rng=None, noise=0.0, speeds=(0.5, 1, 2, 3, 4, 6, 8, 12, 20, 30, 50, 80, 120, 150)):
    s = np.array(speeds, float)
    v = np.concatenate([-s[::-1], s])
    t = friction_torque(v, f)
    if rng is not None:
        t = t + noise * rng.standard_normal(v.size)
    return v, t

from rigtools.identification.friction import (breakaway_torque, direction_difference, fit_along_stroke,
                                              fit_stribeck, fit_viscous, low_speed_excess)
from rigtools.virtual_rig.platform_friction import FrictionTestRig, Misalignment


def _quiet(**changes):
    return FrictionTestRig(misalignment=Misalignment(gain=0.0), run_to_run=0.0, torque_noise_Nm=0.0,
                           cogging_Nm=0.0, ripple_fraction=0.0, **changes)


def test_fit_viscous_recovers_each_direction_exactly_on_its_line():
    v, t = _cv_table(X)
    fit = fit_viscous(v, t, v_min_rad_per_s=30.0)
    assert fit.positive.Tc_Nm == pytest.approx(X.Tc_pos_Nm, abs=1e-9)
    assert fit.positive.c_Nms == pytest.approx(X.c_pos_Nms, rel=1e-9)
    assert fit.negative.Tc_Nm == pytest.approx(X.Tc_neg_Nm, abs=1e-9)
    assert fit.negative.c_Nms == pytest.approx(X.c_neg_Nms, rel=1e-9)
    assert fit.c_mean_Nms == pytest.approx(0.5 * (X.c_pos_Nms + X.c_neg_Nms), rel=1e-9)


def test_fit_viscous_standard_errors_match_the_scatter_of_repeats():
    rng = np.random.default_rng(4)
    est = []
    for _ in range(400):
        v, t = _cv_table(X, rng, 2e-3)
        est.append(fit_viscous(v, t).positive.c_Nms)
    v, t = _cv_table(X, np.random.default_rng(5), 2e-3)
    se = fit_viscous(v, t).positive.se_c_Nms
    assert np.std(est) == pytest.approx(se, rel=0.25)
    assert np.mean(est) == pytest.approx(X.c_pos_Nms, abs=3 * se / np.sqrt(400) + 1e-7)


def test_fit_viscous_refuses_too_few_speeds():
    with pytest.raises(ValueError, match="3 at least"):
        fit_viscous([30.0, 40.0, -30.0, -40.0, -50.0], [0.1, 0.11, -0.1, -0.11, -0.12])
    with pytest.raises(ValueError, match="beyond the Stribeck region"):
        fit_viscous([1.0, 2.0, 3.0], [0.1, 0.1, 0.1])
    with pytest.raises(ValueError, match="speeds but"):
        fit_viscous([30.0, 40.0], [0.1])


def test_fit_stribeck_recovers_the_planted_law_with_breakaways():
    v, t = _cv_table(X)
    b = np.array([X.Ts_pos_Nm] * 3 + [-X.Ts_neg_Nm] * 3)
    fit = fit_stribeck(v, t, b, weights="equal")
    for name in ("Tc_pos_Nm", "Ts_pos_Nm", "c_pos_Nms", "Tc_neg_Nm", "Ts_neg_Nm", "c_neg_Nms", "vs_rad_per_s"):
        assert getattr(fit.friction, name) == pytest.approx(getattr(X, name), rel=1e-5), name


def test_fit_stribeck_errors_cover_the_truth_on_noisy_data():
    rng = np.random.default_rng(11)
    v, t = _cv_table(X, rng, 1.5e-3)
    b = np.concatenate([X.Ts_pos_Nm + 3e-3 * rng.standard_normal(4), -X.Ts_neg_Nm + 3e-3 * rng.standard_normal(4)])
    fit = fit_stribeck(v, t, b)
    for name, se in fit.std_errors.items():
        assert se > 0
        assert abs(getattr(fit.friction, name) - getattr(X, name)) < 4 * se, name
    curve, lo, hi = fit.band(np.array([-20.0, -2.0, 2.0, 20.0]))
    assert np.all(lo < curve) and np.all(curve < hi)


def test_fit_stribeck_refusals():
    v, t = _cv_table(X)
    with pytest.raises(ValueError, match="zero speed"):
        fit_stribeck(np.append(v, 0.0), np.append(t, 0.0))
    with pytest.raises(ValueError, match="negative direction"):
        fit_stribeck(v[v > 0], t[v > 0])
    with pytest.raises(ValueError, match="too few"):
        fit_stribeck(v[::4], t[::4])
    fast = np.abs(v) >= 30
    with pytest.raises(ValueError, match="vs_rad_per_s cannot be identified"):
        fit_stribeck(np.concatenate([v[fast], v[fast] * 1.1]), np.concatenate([t[fast], friction_torque(v[fast] * 1.1, X)]),
                       [X.Ts_pos_Nm, X.Ts_pos_Nm, -X.Ts_neg_Nm, -X.Ts_neg_Nm])


def test_fit_along_stroke_recovers_the_factor():
    x = np.repeat(np.linspace(-0.08, 0.08, 7), 2)
    sign = np.tile([1.0, -1.0], 7)
    truth = FrictionAlongStroke(0.4, 6.0)
    t = sign * np.where(sign > 0, X.Ts_pos_Nm, X.Ts_neg_Nm) * truth.factor(x)
    fit = fit_along_stroke(x, t * (1 + 1e-4 * np.random.default_rng(2).standard_normal(x.size)))
    assert fit.a1_per_m == pytest.approx(0.4, abs=0.02)
    assert fit.a2_per_m2 == pytest.approx(6.0, abs=0.5)
    assert fit.se_a1_per_m > 0
    with pytest.raises(ValueError, match="4 positions"):
        fit_along_stroke([0.0, 0.0, 0.01], [0.1, -0.1, 0.1])


def _synthetic_ramp(t_break=0.5, ramp=0.2, creep=0.17, n=900, h=1e-3):
    t = np.arange(n) * h
    torque = ramp * t
    angle = creep * t + np.where(t > t_break, 400.0 * (t - t_break) ** 2, 0.0)
    return t, torque, angle


def test_breakaway_reads_the_torque_where_motion_begins():
    t, q, a = _synthetic_ramp()
    b = breakaway_torque(t, q, a)
    assert b.direction == 1
    assert b.torque_Nm == pytest.approx(0.2 * 0.5, abs=0.004)
    b = breakaway_torque(t, -q, -a)
    assert b.direction == -1 and b.torque_Nm == pytest.approx(-0.1, abs=0.004)


def test_breakaway_refusals():
    t, q, a = _synthetic_ramp(t_break=2.0)
    with pytest.raises(ValueError, match="did not move"):
        breakaway_torque(t, q, a)
    with pytest.raises(ValueError, match="not at rest"):
        breakaway_torque(t, q, 5.0 * t)
    with pytest.raises(ValueError, match="differ in length"):
        breakaway_torque(t, q[:-1], a)
    with pytest.raises(ValueError, match="non-finite"):
        breakaway_torque(t, np.where(t > 0.3, np.nan, q), a)
    with pytest.raises(ValueError, match="increase"):
        breakaway_torque(t[::-1], q, a)


def test_direction_difference_of_an_offset_and_of_a_slope():
    v, t = _cv_table(symmetric_friction(0.05, 1e-3))
    d = direction_difference(v, t + 0.01)
    np.testing.assert_allclose(d[:, 1], 0.02, atol=1e-12)                    # 2 T0 at every speed
    np.testing.assert_allclose(d[:, 0], np.unique(np.abs(v)))
    f = Friction(0.05, 0.05, 1.5e-3, 0.05, 0.05, 1e-3, 4.0)
    v, t = _cv_table(f)
    d = direction_difference(v, t)
    np.testing.assert_allclose(d[:, 1], 0.5e-3 * d[:, 0], rtol=1e-9)         # (c+ - c-) |v|
    d = direction_difference(np.array([1.0, 1.02, -1.01, 5.0]), np.array([1.0, 3.0, -1.0, 2.0]))
    np.testing.assert_allclose(d, [[(1.0 + 1.02 + 1.01) / 3, 1.0]])          # one speed within 3 %


def test_low_speed_excess_is_the_hump_above_the_fast_line():
    f = symmetric_friction(0.05, 1e-3, Ts_Nm=0.09, vs_rad_per_s=4.0)
    v, t = _cv_table(f)
    v_low, excess = low_speed_excess(v, t)
    assert v_low == 0.5
    # the faster half (|v| >= 8 rad/s) holds what is left of the hump, exp(-4) of it at most
    assert excess == pytest.approx(0.04 * math.exp(-(0.5 / 4.0) ** 2), rel=1e-4)
