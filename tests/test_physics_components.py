"""The shaker's components: the potentiometer (5.32), the carriage position (5.30), the inverter (5.43)."""
import numpy as np
import pytest

from rigtools.physics.components import FrequencyInverter, Potentiometer
from rigtools.rigs.shaker import TABLE_6_1

POT = Potentiometer(K_s_mm_per_V=10.0, b_s_mm=1.0)
INV = FrequencyInverter(r_rpm_per_Hz=30.0, K_i_Hz_per_V=4.0, a_omega=0.1, b_omega_rad_s=2.0, u_max_V=8.0)


def test_potentiometer_is_5_32_and_inverts():
    np.testing.assert_array_equal(POT.stroke([0.0, 2.0, 9.0]), [1.0, 21.0, 91.0])
    np.testing.assert_allclose(POT.voltage(POT.stroke([0.3, 4.4])), [0.3, 4.4], rtol=1e-15)
    # x = b + x_F + x_s + x0 = 5 + x_s for Table 6.1 (5.30)
    assert POT.carriage_position(2.0, TABLE_6_1) == pytest.approx(26.0, abs=1e-12)


def test_inverter_is_5_42_and_5_43():
    # K_omega = r K_i 2 pi / 60 = 30 * 4 * 2 pi / 60 = 4 pi rad/(s V)
    assert INV.K_omega == pytest.approx(4 * np.pi, rel=1e-15)
    assert float(INV.omega(1.0)) == pytest.approx(0.9 * 4 * np.pi + 2.0, rel=1e-15)
    assert INV.omega_max == pytest.approx(0.9 * 4 * np.pi * 8.0 + 2.0, rel=1e-15)
    np.testing.assert_allclose(INV.control_signal(INV.omega([0.5, 3.0])), [0.5, 3.0], rtol=1e-14)


def test_components_have_no_defaults():
    with pytest.raises(TypeError):
        Potentiometer()
    with pytest.raises(TypeError):
        FrequencyInverter()
