"""The carriage servo's numbers: the book's nominal servo, the DAQ, the potentiometer and the LA12."""
import pytest

from rigtools.physics.servo import ServoModel
from rigtools.rigs import servo as rig


def test_the_nominal_servo_is_the_books_choice():
    assert rig.SERVO_NOMINAL == ServoModel(8.0, 0.07)
    # 80 mm/s at the DAQ's 10 V, before the actuator's own limit
    assert rig.SERVO_NOMINAL.k_mm_per_Vs * rig.U_MAX_V == pytest.approx(80.0)
    assert rig.VELOCITY_LIMIT_MM_PER_S < rig.SERVO_NOMINAL.k_mm_per_Vs * rig.U_MAX_V


def test_the_daq_and_the_potentiometer():
    assert rig.DAQ_RATE_HZ == 100.0 and rig.U_MAX_V == 10.0
    assert rig.DAQ_LSB_V == pytest.approx(20.0 / 2**16)           # 16 bits over +-10 V: 0.305 mV
    assert rig.DAQ_LSB_V * rig.POTENTIOMETER_K_S_MM_PER_V == pytest.approx(3.69e-3, rel=1e-3)  # 3.7 um a step
    # the reading at the middle of the stroke (5.30, 5.32): x = 5 mm + K_s y_s + b_s
    y_mid = (rig.STROKE_MM / 2 - rig.POTENTIOMETER_B_S_MM) / rig.POTENTIOMETER_K_S_MM_PER_V
    assert rig.POSITION_OFFSET_MM + rig.POTENTIOMETER_K_S_MM_PER_V * y_mid + rig.POTENTIOMETER_B_S_MM == 55.0
    assert 0 < y_mid < rig.U_MAX_V and rig.DEAD_ZONE_V == 0.6
