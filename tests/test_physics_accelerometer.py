"""The frame accelerometer as specified: the Butterworth magnitudes and the range."""
import numpy as np
import pytest

from rigtools.physics.accelerometer import (SENSOR_BANDWIDTH_HZ, SENSOR_RANGE_M_PER_S2, STANDARD_GRAVITY_M_PER_S2,
                                            lowpass_gain, saturate, sensor_gain)


def test_sensor_numbers():
    assert SENSOR_BANDWIDTH_HZ == 100.0
    assert SENSOR_RANGE_M_PER_S2 == pytest.approx(39.2266, abs=1e-4)  # 4 g
    assert STANDARD_GRAVITY_M_PER_S2 == 9.80665


def test_lowpass_gain_closed_forms():
    w = 2 * np.pi * np.array([0.0, 10.0, 50.0, 200.0])
    np.testing.assert_allclose(lowpass_gain(w, 50.0, 1), 1 / np.sqrt(1 + (w / (2 * np.pi) / 50.0) ** 2), rtol=1e-15)
    # -3 dB at the corner for any order, and no filter at an infinite corner
    for order in (1, 2, 4):
        assert float(lowpass_gain(2 * np.pi * 30.0, 30.0, order)) == pytest.approx(2 ** -0.5, rel=1e-15)
    np.testing.assert_array_equal(lowpass_gain(w, np.inf, 1), 1.0)


def test_sensor_gain_is_the_second_order_butterworth_at_100_hz():
    # droop at most 0.2 % below 25 Hz (thesis 3.2.5)
    assert float(sensor_gain(2 * np.pi * 25.0)) == pytest.approx(1 / np.sqrt(1 + 0.25**4), rel=1e-15)
    assert 1 - float(sensor_gain(2 * np.pi * 25.0)) < 2e-3
    assert float(sensor_gain(2 * np.pi * 100.0)) == pytest.approx(2 ** -0.5, rel=1e-15)


def test_saturate_clips_both_ways():
    np.testing.assert_array_equal(saturate([-50.0, -1.0, 0.0, 3.0, 45.0], 39.0), [-39.0, -1.0, 0.0, 3.0, 39.0])
