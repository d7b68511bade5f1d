"""The friction compensation torque (rigtools.design.compensation)."""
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

from rigtools.design.compensation import DEAD_BAND_RAD_PER_S, V_BAND_RAD_PER_S, compensation_torque


def test_compensation_is_the_law_beyond_the_band_nothing_in_the_dead_band_and_a_ramp_between():
    v = np.array([-50.0, -3.0, -0.6, 0.6, 3.0, 50.0])
    np.testing.assert_allclose(compensation_torque(v, X), friction_torque(v, X))
    d, band = DEAD_BAND_RAD_PER_S, V_BAND_RAD_PER_S
    for w in (0.0, 0.5 * d, d):
        assert compensation_torque(w, X) == 0.0 and compensation_torque(-w, X) == 0.0
    for frac in (0.25, 0.5, 0.9):
        w = d + frac * band
        assert compensation_torque(w, X) == pytest.approx(frac * friction_torque(w, X))
        assert compensation_torque(-w, X) == pytest.approx(frac * friction_torque(-w, X))
    # continuous at the edges
    for edge in (d, d + band):
        for sign in (1, -1):
            inner = compensation_torque(sign * edge * (1 - 1e-7), X)
            outer = compensation_torque(sign * edge * (1 + 1e-7), X)
            assert abs(inner - outer) < 1e-6
    # a ramp through zero when there is no dead band: (|v| / band) T_f(v)
    assert compensation_torque(-0.5, X, dead_band_rad_per_s=0.0, v_band_rad_per_s=1.0) == pytest.approx(
        0.5 * friction_torque(-0.5, X))


def test_compensation_scalar_path_matches_the_vector_path_and_is_a_float():
    along = FrictionAlongStroke(0.5, 4.0)
    v = np.linspace(-12.0, 12.0, 97)
    x = np.linspace(-0.08, 0.08, 97)
    vec = compensation_torque(v, X, x, along_stroke=along, share=0.9)
    sca = [compensation_torque(float(a), X, float(b), along_stroke=along, share=0.9) for a, b in zip(v, x)]
    assert all(type(s) is float for s in sca)
    np.testing.assert_allclose(vec, sca, rtol=1e-12, atol=1e-15)
    with pytest.raises(ValueError, match="band"):
        compensation_torque(1.0, X, v_band_rad_per_s=0.0)
    with pytest.raises(ValueError, match="dead_band"):
        compensation_torque(1.0, X, dead_band_rad_per_s=-1.0)
    with pytest.raises(ValueError, match="finite"):
        compensation_torque(float("nan"), X)
    with pytest.raises(ValueError, match="position"):
        compensation_torque(1.0, X, along_stroke=along)
