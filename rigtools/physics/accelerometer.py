"""The frame accelerometer as specified (thesis 3.2.5): CXL04LP3, +-4 g, DC-100 Hz."""
from __future__ import annotations

import numpy as np

__all__ = ["SENSOR_BANDWIDTH_HZ", "SENSOR_RANGE_M_PER_S2", "sensor_gain"]

#: The CXL04LP3 reads DC-100 Hz, taken as a second-order Butterworth response with its
#: corner at 100 Hz (its droop is at most 0.2 % below 25 Hz).
SENSOR_BANDWIDTH_HZ = 100.0
#: The sensor's range, +-4 g.
SENSOR_RANGE_M_PER_S2 = 4 * 9.80665


def sensor_gain(omega):
    """Magnitude of the specified accelerometer response at angular frequency ``omega`` (rad/s)."""
    f = np.asarray(omega, float) / (2 * np.pi)
    return 1.0 / np.sqrt(1.0 + (f / SENSOR_BANDWIDTH_HZ) ** 4)
