"""The eccentric-axis shaker's parameter sets: the thesis's tables, each number once.

* :data:`TABLE_6_1`: the linkage's dimensions (Table 6.1; x0 = 245 mm from the LA12
  manual, Section 6.2), a :class:`~rigtools.physics.linkage.ShakerGeometry`;
* :data:`TABLE_6_2`: the potentiometer's calibration (Table 6.2), a
  :class:`~rigtools.physics.components.Potentiometer`;
* :data:`TABLE_6_3`: the motor on its inverter (Table 6.3; the motor's 1375 rpm at
  50 Hz, Section 3.2.1, and the inverter's 5 Hz/V, Section 6.3; a 10 V control signal),
  a :class:`~rigtools.physics.components.FrequencyInverter`;
* :data:`REPORTED_B_MM`: the carriage offset b of the drawing, which the rig software
  uses in (5.30) whatever the true b is.
"""
from __future__ import annotations

from rigtools.physics.components import FrequencyInverter, Potentiometer
from rigtools.physics.linkage import ShakerGeometry

__all__ = ["TABLE_6_1", "TABLE_6_2", "TABLE_6_3", "REPORTED_B_MM"]

TABLE_6_1 = ShakerGeometry(r_A=207.0, r_CA=175.0, r_ED=175.0, r_d=9.0, x_E=101.0, x_F=-285.0, b=45.0, h=17.0,
                           x0=245.0)
"""The thesis's dimensions in mm, Table 6.1 (and x0 = 245 mm, Section 6.2)."""

TABLE_6_2 = Potentiometer(K_s_mm_per_V=12.1, b_s_mm=0.64)
"""The thesis's potentiometer calibration, Table 6.2."""

TABLE_6_3 = FrequencyInverter(r_rpm_per_Hz=1375.0 / 50.0, K_i_Hz_per_V=5.0, a_omega=-0.090, b_omega_rad_s=1.66,
                              u_max_V=10.0)
"""The thesis's frequency model, Table 6.3 (and K_i = 5 Hz/V)."""

REPORTED_B_MM = TABLE_6_1.b
"""The carriage offset b (mm) the rig software uses in (5.30): the drawing's."""
