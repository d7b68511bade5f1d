"""The thesis's stroke calibration (5.49): planted scale and bias recovered exactly and with noise."""
import numpy as np
import pytest

from rigtools.identification.stroke import thesis_calibration
from rigtools.rigs.shaker import TABLE_6_1


def _table(ax, bx, noise=0.0, seed=0):
    rng = np.random.default_rng(seed)
    x = np.repeat(np.linspace(10.0, 100.0, 10), 4)
    w = np.tile([40.0, 70.0, 100.0, 130.0], 10)
    # (5.49) solved for a: a = (x - bx) (r_d / r_A) omega^2 / (1 - ax), in m/s^2
    a = (x - bx) * TABLE_6_1.r_d / TABLE_6_1.r_A * 1e-3 * w**2 / (1 - ax)
    return x + noise * rng.standard_normal(x.size), w, a


def test_noise_free_calibration_is_exact():
    x, w, a = _table(-0.05, 1.5)
    cal = thesis_calibration(x, w, a)
    assert cal["one_minus_ax"] == pytest.approx(1.05, rel=1e-12)
    assert cal["bx_mm"] == pytest.approx(1.5, abs=1e-10)


def test_noisy_calibration_within_its_standard_errors():
    x, w, a = _table(0.02, -3.0, noise=0.2, seed=4)
    cal = thesis_calibration(x, w, a)
    assert abs(cal["one_minus_ax"] - 0.98) < 4 * cal.std_error("one_minus_ax")
    assert abs(cal["bx_mm"] + 3.0) < 4 * cal.std_error("bx_mm")
