"""The carriage servo's numbers: the book's nominal servo, the DAQ and the LA12 (thesis 3.2, 5.4, 6.5).

The thesis's identified values (its Section 6.5) are not in the source text; the
book's choice, :data:`SERVO_NOMINAL`, is k = 8.0 mm/(V s) and tau = 0.07 s (an LA12
on a 24 V servo: 80 mm/s at 10 V before the actuator's own limit), sampled by the
PCI-6221 at 100 Hz with its +-10 V analogue output.  The dead zone of 0.6 V and the
speed limit of 40 mm/s are the book's choices for the virtual servo; the
potentiometer's calibration is Table 6.2, the position offset (5.30).
"""
from __future__ import annotations

from rigtools.physics.servo import ServoModel

__all__ = ["SERVO_NOMINAL", "DAQ_RATE_HZ", "U_MAX_V", "DAQ_LSB_V", "DEAD_ZONE_V", "VELOCITY_LIMIT_MM_PER_S",
           "STROKE_MM", "POSITION_OFFSET_MM", "POTENTIOMETER_K_S_MM_PER_V", "POTENTIOMETER_B_S_MM"]

#: The book's nominal servo (5.37): k = 8.0 mm/(V s), tau = 0.07 s.
SERVO_NOMINAL = ServoModel(k_mm_per_Vs=8.0, tau_s=0.07)
#: Sampling rate of the carriage servo loop on the PCI-6221 [Hz] (the book's choice).
DAQ_RATE_HZ = 100.0
#: The analogue output range of the DAQ card, +-10 V.
U_MAX_V = 10.0
#: One step of the DAQ's 16 bits over +-10 V [V].
DAQ_LSB_V = 2 * U_MAX_V / 65536
#: The virtual servo's dead zone (the book's choice, thesis 6.5.1) [V].
DEAD_ZONE_V = 0.6
#: The virtual servo's speed limit at the supply rails [mm/s].
VELOCITY_LIMIT_MM_PER_S = 40.0
#: The LA12's stroke (thesis 3.2.3) [mm].
STROKE_MM = 100.0
#: x = 5 mm + x_s: the carriage position of (5.30) with the book's b + x_F + x_0 [mm].
POSITION_OFFSET_MM = 5.0
#: The potentiometer's calibration x_s = K_s y_s + b_s (5.32, Table 6.2): K_s [mm/V] ...
POTENTIOMETER_K_S_MM_PER_V = 12.1
#: ... and b_s [mm].
POTENTIOMETER_B_S_MM = 0.64
