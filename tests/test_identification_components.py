"""Sections 6.2 and 6.3 on records: the potentiometer's and the inverter's calibrations."""
import numpy as np
import pytest

from rigtools.identification.components import identify_inverter, identify_potentiometer
from rigtools.records import make_record
from rigtools.rigs.shaker import TABLE_6_3


def test_potentiometer_calibration_recovers_a_planted_line():
    y = np.linspace(0.0, 8.0, 9)
    rec = make_record("potentiometer", {"y_s [V]": y, "x_s [mm]": 12.1 * y + 0.64})
    fit = identify_potentiometer(rec)
    assert fit["K_s"] == pytest.approx(12.1, rel=1e-12) and fit["b_s"] == pytest.approx(0.64, abs=1e-10)


def test_inverter_calibration_recovers_table_6_3():
    u = np.arange(0.5, 4.01, 0.25)
    rec = make_record("inverter", {"u_omega [V]": u, "omega [rad/s]": TABLE_6_3.omega(u)})
    cal = identify_inverter(rec)
    assert cal.a_omega == pytest.approx(-0.090, abs=1e-12)
    assert cal.b_omega == pytest.approx(1.66, abs=1e-10)
    assert cal.omega_max == pytest.approx(TABLE_6_3.omega_max, rel=1e-12)
    assert cal.a_omega_std < 1e-9 and cal.omega_max_std < 1e-8


def test_wrong_kinds_and_single_points_are_refused():
    rec = make_record("potentiometer", {"y_s [V]": [1.0, 1.0, 1.0, 1.0], "x_s [mm]": [12.0, 13.0, 12.5, 12.2]})
    with pytest.raises(ValueError, match="single voltage"):
        identify_potentiometer(rec)
    with pytest.raises(ValueError, match="expected a 'inverter'"):
        identify_inverter(rec)
