"""The pneumatic balance of z (rigtools.physics.pneumatic) against closed forms (B1)-(B3)."""
import math

import numpy as np
import pytest

from rigtools.physics import pneumatic as pn
from rigtools.rigs.platform import (BALANCE_BORE_M, BALANCE_CYLINDERS, BALANCE_DEAD_LENGTH_M, GRAVITY, axis,
                                    balance)

BOOK = (BALANCE_BORE_M, BALANCE_CYLINDERS, BALANCE_DEAD_LENGTH_M)


def test_balance_pressure_carries_the_weight():
    b = balance()
    assert b.pressure_gauge_Pa * b.area_m2 == pytest.approx(8.0 * GRAVITY, rel=1e-12)
    assert b.area_m2 == pytest.approx(2 * math.pi * 0.032**2 / 4, rel=1e-12)
    assert b.pressure_gauge_Pa == pytest.approx(48_791.0, rel=1e-4)
    assert pn.balance_pressure_Pa(8.0, b.area_m2) == pytest.approx(b.pressure_abs_Pa, rel=1e-12)
    assert b.residual_force_N(0.0) == pytest.approx(0.0, abs=1e-9)


def test_balance_is_sized_for_the_parameter_sets_stiffness():
    p = axis("z")
    b = balance()
    assert b.stiffness_N_per_m() == pytest.approx(p.balance_stiffness_N_per_m, rel=1e-12)
    assert b.gas_volume_m3 == pytest.approx(1.4 * b.pressure_abs_Pa * b.area_m2**2 / 400.0, rel=1e-12)
    assert b.tank_volume_m3 == pytest.approx(b.gas_volume_m3 - b.area_m2 * (0.100 + 0.010), rel=1e-12)
    assert 0.5e-3 < b.tank_volume_m3 < 5e-3  # a tank of a few litres
    assert b.stiffness_N_per_m(pn.ISOTHERMAL_EXPONENT) == pytest.approx(400.0 / 1.4, rel=1e-12)


@pytest.mark.parametrize("n", [1.0, 1.4])
def test_stiffness_is_the_slope_of_the_polytropic_force(n):
    b = balance()
    h = 1e-6
    slope = (b.force_N(h, n) - b.force_N(-h, n)) / (2 * h)
    assert -slope == pytest.approx(b.stiffness_N_per_m(n), rel=1e-7)
    # second order: F - M g = -k x + (n + 1) k A x^2 / (2 V)
    x = 2e-3
    k, A, V = b.stiffness_N_per_m(n), b.area_m2, b.gas_volume_m3
    quadratic = b.residual_force_N(x, n) + k * x
    assert quadratic == pytest.approx((n + 1) * k * A * x * x / (2 * V), rel=0.02)
    # exact ends of the stroke: p (V / (V + A x))^n
    s = b.stroke_m
    for xe in (-s, s):
        expect = (b.pressure_abs_Pa * (V / (V + A * xe)) ** n - b.p_atm_Pa) * A - b.weight_N
        assert b.residual_force_N(xe, n) == pytest.approx(expect, rel=1e-12)
    assert b.residual_force_N(-s, n) > k * s > -b.residual_force_N(s, n)  # stiffer at the bottom


def test_polytropic_stiffness_closed_form():
    assert pn.polytropic_stiffness_N_per_m(2e5, 1e-3, 1e-3, 1.4) == pytest.approx(1.4 * 2e5 * 1e-6 / 1e-3)


def test_balance_refusals():
    with pytest.raises(ValueError, match="no pneumatic balance"):
        pn.design_balance(axis("x"), *BOOK)
    with pytest.raises(ValueError, match="bore_m must be one finite positive number"):
        pn.design_balance(axis("z"), float("nan"), BALANCE_CYLINDERS, BALANCE_DEAD_LENGTH_M)
    with pytest.raises(ValueError, match="needs a larger bore"):
        pn.design_balance(axis("z").with_(balance_stiffness_N_per_m=1e5), *BOOK)
    with pytest.raises(ValueError, match="cylinders must be a positive integer"):
        pn.design_balance(axis("z"), BALANCE_BORE_M, 0, BALANCE_DEAD_LENGTH_M)
    with pytest.raises(ValueError, match="outside"):
        pn.polytropic_stiffness_N_per_m(2e5, 1e-3, 1e-3, n=0.5)
    b = balance()
    with pytest.raises(ValueError, match="no gas under the pistons"):
        b.force_N(-b.gas_volume_m3 / b.area_m2 - 0.01)
    with pytest.raises(ValueError, match="finite"):
        b.residual_force_N(np.array([0.0, np.nan]))
