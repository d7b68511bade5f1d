"""The one Stribeck law and the stick rule (rigtools.physics.friction), against closed forms."""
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

from rigtools.physics.friction import DELTA, stick_rule, stribeck_level  # noqa: E402


def test_coulomb_viscous_closed_form():
    v = np.array([-10.0, -1.0, 0.0, 2.0, 100.0])
    np.testing.assert_allclose(coulomb_viscous_torque(v, 0.05, 1e-3), [-0.06, -0.051, 0.0, 0.052, 0.15])


def test_stribeck_law_limits_and_the_value_at_vs():
    tc, ts, vs, c = 0.06, 0.1, 4.0, 1.5e-3
    assert stribeck_torque(1e-9, tc, ts, vs, c) == pytest.approx(ts, abs=1e-9)
    assert stribeck_torque(-1e-9, tc, ts, vs, c) == pytest.approx(-ts, abs=1e-9)
    assert stribeck_torque(vs, tc, ts, vs, c) == pytest.approx(tc + (ts - tc) / math.e + c * vs, rel=1e-12)
    assert stribeck_torque(vs, tc, ts, vs, c, delta=1.0) == pytest.approx(tc + (ts - tc) / math.e + c * vs)
    assert stribeck_torque(200.0, tc, ts, vs, c) == pytest.approx(tc + 200 * c, rel=1e-12)
    v = np.linspace(0.1, 50, 20)
    np.testing.assert_allclose(stribeck_torque(-v, tc, ts, vs, c), -stribeck_torque(v, tc, ts, vs, c))
    with pytest.raises(ValueError, match="vs_rad_per_s"):
        stribeck_torque(1.0, tc, ts, 0.0, c)
    with pytest.raises(ValueError, match="delta"):
        stribeck_torque(1.0, tc, ts, vs, c, delta=-1)


def test_direction_dependent_law_uses_each_direction_and_adds_the_offset():
    assert friction_torque(1e-9, X) == pytest.approx(X.Ts_pos_Nm)
    assert friction_torque(-1e-9, X) == pytest.approx(-X.Ts_neg_Nm)
    assert friction_torque(100.0, X) == pytest.approx(X.Tc_pos_Nm + 100 * X.c_pos_Nms, rel=1e-9)
    assert friction_torque(-100.0, X) == pytest.approx(-X.Tc_neg_Nm - 100 * X.c_neg_Nms, rel=1e-9)
    assert friction_torque(0.0, X, offset_Nm=0.01) == pytest.approx(0.01)
    along = FrictionAlongStroke(a1_per_m=1.0, a2_per_m2=10.0)
    assert friction_torque(50.0, X, x=0.05, along_stroke=along) == pytest.approx(
        1.075 * friction_torque(50.0, X))
    with pytest.raises(ValueError, match="position"):
        friction_torque(1.0, X, along_stroke=along)
    with pytest.raises(ValueError, match="finite"):
        friction_torque([1.0, np.nan], X)


def test_symmetric_friction_is_coulomb_viscous_without_hump():
    f = symmetric_friction(0.05, 1e-3)
    v = np.array([-30.0, -0.5, 0.5, 30.0])
    np.testing.assert_allclose(friction_torque(v, f), coulomb_viscous_torque(v, 0.05, 1e-3))


def test_stribeck_level_is_the_one_formula():
    v = np.array([-8.0, -4.0, 0.0, 1.0, 4.0, 40.0])
    np.testing.assert_allclose(stribeck_level(v, 0.06, 0.1, 4.0), 0.06 + 0.04 * np.exp(-(v / 4.0) ** 2), rtol=1e-15)
    assert stribeck_level(4.0, 0.06, 0.1, 4.0, exp=math.exp) == pytest.approx(0.06 + 0.04 / math.e, rel=1e-15)
    assert isinstance(stribeck_level(4.0, 0.06, 0.1, 4.0, exp=math.exp), float)
    assert stribeck_level(2.0, 0.0, 1.0, 2.0, delta=1.0) == pytest.approx(math.exp(-1.0))
    assert DELTA == 2.0


def test_stick_rule_holds_within_the_static_level_and_breaks_away_against_it():
    assert stick_rule(0.05, 0.1) == (True, 0.05)
    assert stick_rule(-0.1, 0.1) == (True, -0.1)                  # at the level it still holds
    assert stick_rule(0.3, 0.1) == (False, 0.1)
    assert stick_rule(-0.3, 0.1) == (False, -0.1)
    holds, torque = stick_rule(np.array([0.05, -0.3, 0.2]), np.array([0.1, 0.1, 0.25]))
    np.testing.assert_array_equal(holds, [True, False, True])
    np.testing.assert_allclose(torque, [0.05, -0.1, 0.2])
