"""The virtual calibration experiments of Sections 6.2 and 6.3 recover the tables they were made from."""
import pytest

from rigtools.identification.components import identify_inverter, identify_potentiometer
from rigtools.rigs.shaker import TABLE_6_2, TABLE_6_3
from rigtools.virtual_rig.components import inverter_experiment, potentiometer_calibration


def test_potentiometer_calibration_recovers_table_6_2():
    rec = potentiometer_calibration(seed=3)
    assert rec.experiment == "potentiometer" and len(rec) == 11
    fit = identify_potentiometer(rec)
    assert abs(fit["K_s"] - TABLE_6_2.K_s_mm_per_V) < 4 * fit.std_error("K_s")
    assert abs(fit["b_s"] - TABLE_6_2.b_s_mm) < 4 * fit.std_error("b_s")


def test_inverter_experiment_recovers_table_6_3():
    rec = inverter_experiment([0.5, 1.5, 2.5, 3.5, 4.0], seed=2)
    assert rec.experiment == "inverter"
    cal = identify_inverter(rec)
    assert cal.a_omega == pytest.approx(TABLE_6_3.a_omega, abs=4 * cal.a_omega_std + 0.01)
