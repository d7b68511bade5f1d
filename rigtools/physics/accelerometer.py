"""The frame accelerometer as specified (thesis 3.2.5): CXL04LP3, +-4 g, DC-100 Hz.

* :func:`lowpass_gain`: the magnitude of a Butterworth low-pass of any order,
  the law of the sensor's own response and of any filter after it;
* :func:`sensor_gain`: the specified response, a second-order Butterworth
  with its corner at :data:`SENSOR_BANDWIDTH_HZ`;
* :func:`saturate`: the reading clipped to the sensor's range.
"""
from __future__ import annotations

import numpy as np

__all__ = ["STANDARD_GRAVITY_M_PER_S2", "SENSOR_BANDWIDTH_HZ", "SENSOR_RANGE_M_PER_S2", "lowpass_gain",
           "sensor_gain", "saturate"]

#: Standard gravity, m/s^2 (the unit g of the sensor's range).
STANDARD_GRAVITY_M_PER_S2 = 9.80665
#: The CXL04LP3 reads DC-100 Hz, taken as a second-order Butterworth response with its
#: corner at 100 Hz (its droop is at most 0.2 % below 25 Hz).
SENSOR_BANDWIDTH_HZ = 100.0
#: The sensor's range, +-4 g.
SENSOR_RANGE_M_PER_S2 = 4 * STANDARD_GRAVITY_M_PER_S2
_SENSOR_ORDER = 2


def lowpass_gain(omega, corner_hz, order: int = 1):
    """Magnitude of a Butterworth low-pass, ``1 / sqrt(1 + (f / fc)^(2 n))``.

    Parameters
    ----------
    omega : array_like
        Angular frequency in rad/s.
    corner_hz : float
        The corner frequency fc in Hz (``inf``: no filter, gain 1).
    order : int
        The order n (1 for an RC filter).

    Returns
    -------
    ndarray
        |H(j omega)|.
    """
    f = np.asarray(omega, float) / (2 * np.pi)
    return 1 / np.sqrt(1 + (f / corner_hz) ** (2 * order))


def sensor_gain(omega):
    """Magnitude of the specified accelerometer response.

    Parameters
    ----------
    omega : array_like
        Angular frequency in rad/s.

    Returns
    -------
    ndarray
        The second-order Butterworth magnitude at :data:`SENSOR_BANDWIDTH_HZ`.
    """
    return lowpass_gain(omega, SENSOR_BANDWIDTH_HZ, _SENSOR_ORDER)


def saturate(a, limit_m_per_s2):
    """The reading of a sensor whose output stops at +-``limit_m_per_s2``.

    Parameters
    ----------
    a : array_like
        The acceleration the sensor would read, m/s^2.
    limit_m_per_s2 : float
        Its range.

    Returns
    -------
    ndarray
        ``a`` clipped to the range.
    """
    return np.clip(a, -limit_m_per_s2, limit_m_per_s2)
