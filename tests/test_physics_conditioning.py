"""The accelerometers' conditioning (rigtools.physics.conditioning): AC coupling times a Butterworth low-pass."""
import math

import numpy as np
import pytest

from rigtools.physics.conditioning import Conditioning, conditioning


def test_corners_and_passband():
    c = Conditioning()
    H = conditioning(c)
    assert abs(H(2j * math.pi * c.highpass_Hz)) == pytest.approx(1 / math.sqrt(2), rel=1e-3)  # first-order HP
    assert abs(H(2j * math.pi * c.lowpass_Hz)) == pytest.approx(1 / math.sqrt(2), rel=1e-3)  # Butterworth -3 dB
    assert abs(H(2j * math.pi * 5.0)) == pytest.approx(1.0, abs=1e-3)


def test_orders_and_switches():
    c = Conditioning(highpass_Hz=0.0, lowpass_Hz=100.0, lowpass_order=4)
    H = c.tf()
    assert np.asarray(H.den[0][0]).size == 5
    assert abs(H(0)) == pytest.approx(1.0)
    assert abs(H(2j * math.pi * 1000.0)) == pytest.approx((100.0 / 1000.0) ** 4, rel=0.01)   # 80 dB/decade
    none = conditioning(Conditioning(highpass_Hz=0.0, lowpass_Hz=0.0))
    assert abs(none(2j * math.pi * 7.0)) == pytest.approx(1.0)
