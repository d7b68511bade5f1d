"""The shaker's parameter sets: the thesis's Tables 6.1-6.3, and the carriage position (5.30)."""
import numpy as np
import pytest

from rigtools.physics.linkage import actuator_length
from rigtools.rigs.shaker import REPORTED_B_MM, TABLE_6_1, TABLE_6_2, TABLE_6_3


def test_table_6_1_values():
    g = TABLE_6_1
    assert (g.r_A, g.r_CA, g.r_ED, g.r_d, g.x_E, g.x_F, g.b, g.h) == (207, 175, 175, 9, 101, -285, 45, 17)
    assert g.x0 == 245  # LA12 manual, Section 6.2
    assert REPORTED_B_MM == 45.0


def test_carriage_position_is_5_30():
    # x = b + x_F + x_s + x0 = 45 - 285 + x_s + 245 = 5 + x_s
    g = TABLE_6_1
    assert g.carriage_position(0.0) == 5.0
    assert g.carriage_position(100.0) == 105.0
    xs = np.array([0.0, 12.5, 37.0, 100.0])
    np.testing.assert_array_equal(g.carriage_position(xs), 5.0 + xs)
    # and (5.27) read backwards: the actuator length is r_a = x_s + x0 (5.29)
    np.testing.assert_allclose(actuator_length(g.carriage_position(xs), g), xs + g.x0, rtol=0, atol=1e-12)


def test_table_6_2_values():
    assert (TABLE_6_2.K_s_mm_per_V, TABLE_6_2.b_s_mm) == (12.1, 0.64)
    # 0 V: the stroke b_s; the carriage at 5 + b_s mm (5.30)
    assert TABLE_6_2.carriage_position(0.0, TABLE_6_1) == pytest.approx(5.64, abs=1e-12)


def test_table_6_3_values():
    inv = TABLE_6_3
    assert (inv.a_omega, inv.b_omega_rad_s, inv.K_i_Hz_per_V, inv.u_max_V) == (-0.090, 1.66, 5.0, 10.0)
    # K_omega = r K_i K_v = 27.5 rpm/Hz * 5 Hz/V * 2 pi / 60 = 14.40 rad/(s V) (5.42)
    assert inv.K_omega == pytest.approx(1375 / 50 * 5 * 2 * np.pi / 60, rel=1e-15)
    assert inv.K_omega == pytest.approx(14.399, abs=1e-3)
    # the bandwidth (5.44): 1.09 * 14.40 * 10 + 1.66 = 158.6 rad/s
    assert inv.omega_max == pytest.approx(1.09 * inv.K_omega * 10 + 1.66, rel=1e-12)
