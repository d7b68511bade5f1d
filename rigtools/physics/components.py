"""The shaker's components as the thesis models them (Sections 5.3 and 5.5) and their calibration.

* :class:`Potentiometer`: the actuator's built-in potentiometer, x_s = K_s y_s + b_s (5.32),
  and the carriage position x = b + x_F + x_s + x_0 (5.30).
* :class:`FrequencyInverter`: motor and inverter, omega = (1 - a_omega) K_omega u_omega + b_omega
  (5.43) with K_omega = r K_i K_v (5.42) from the motor's 1375 rpm at 50 Hz, the
  inverter's 5 Hz/V and 2 pi / 60 rad/(s rpm).
* :func:`identify_potentiometer`, :func:`identify_inverter`: the linear regressions of
  Sections 6.2 and 6.3 on a record, with standard errors.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigtools.identification.regression import LinearRegression, linear_regression
from rigtools.records import Record
from rigtools.physics.linkage import TABLE_6_1, ShakerGeometry

__all__ = ["Potentiometer", "FrequencyInverter", "TABLE_6_2", "TABLE_6_3", "identify_potentiometer",
           "identify_inverter", "InverterCalibration"]


@dataclass(frozen=True)
class Potentiometer:
    """x_s = K_s y_s + b_s (5.32); Table 6.2: K_s = 12.1 mm/V, b_s = 0.64 mm."""

    K_s_mm_per_V: float = 12.1
    b_s_mm: float = 0.64

    def stroke(self, y_s_V):
        """Actuator stroke x_s in mm for the potentiometer voltage y_s."""
        return self.K_s_mm_per_V * np.asarray(y_s_V, float) + self.b_s_mm

    def voltage(self, x_s_mm):
        """Potentiometer voltage for a stroke x_s (the inverse of :meth:`stroke`)."""
        return (np.asarray(x_s_mm, float) - self.b_s_mm) / self.K_s_mm_per_V

    def carriage_position(self, y_s_V, geometry: ShakerGeometry = TABLE_6_1):
        """Carriage position x (5.30) in mm from the potentiometer voltage."""
        return geometry.carriage_position(self.stroke(y_s_V))


@dataclass(frozen=True)
class FrequencyInverter:
    """Motor on the frequency inverter: omega = (1 - a_omega) K_omega u_omega + b_omega (5.43).

    Attributes: motor speed per supply frequency r (1375 rpm at 50 Hz, 3.2.1), the
    inverter's K_i (5 Hz/V, 6.9), the scale and bias errors of Table 6.3, and the
    maximum control signal (10 V).
    """

    r_rpm_per_Hz: float = 1375.0 / 50.0
    K_i_Hz_per_V: float = 5.0
    a_omega: float = -0.090
    b_omega_rad_s: float = 1.66
    u_max_V: float = 10.0

    @property
    def K_omega(self) -> float:
        """K_omega = r K_i K_v (5.42) in rad/(s V); K_v = 2 pi / 60 rad/(s rpm) (5.39)."""
        return self.r_rpm_per_Hz * self.K_i_Hz_per_V * 2 * np.pi / 60.0

    def omega(self, u_omega_V):
        """Frame angular frequency (rad/s) for the control signal u_omega (5.43)."""
        return (1.0 - self.a_omega) * self.K_omega * np.asarray(u_omega_V, float) + self.b_omega_rad_s

    @property
    def omega_max(self) -> float:
        """The shaker's bandwidth (5.44): omega at the largest control signal."""
        return float(self.omega(self.u_max_V))

    def control_signal(self, omega_rad_s):
        """The control signal that gives a wanted frame frequency (the inverse of (5.43))."""
        return (np.asarray(omega_rad_s, float) - self.b_omega_rad_s) / ((1.0 - self.a_omega) * self.K_omega)


TABLE_6_2 = Potentiometer()
"""The thesis's potentiometer calibration, Table 6.2."""
TABLE_6_3 = FrequencyInverter()
"""The thesis's frequency model, Table 6.3 (and K_i = 5 Hz/V)."""


def _check_kind(record: Record, kind: str):
    if record.experiment != kind:
        raise ValueError(f"{record.path or 'record'}: expected a '{kind}' record, got '{record.experiment}'")


def identify_potentiometer(record: Record) -> LinearRegression:
    """Section 6.2: regress the ruler stroke x_s on the voltage y_s; parameters ``K_s``, ``b_s``."""
    _check_kind(record, "potentiometer")
    y_s, x_s = record["y_s"], record["x_s"]
    if np.ptp(y_s) == 0:
        raise ValueError(f"{record.path or 'record'}: a single voltage cannot identify K_s and b_s")
    return linear_regression(np.column_stack([y_s, np.ones_like(y_s)]), x_s, ("K_s", "b_s"))


@dataclass(frozen=True)
class InverterCalibration:
    """Section 6.3 on a record: a_omega, b_omega with standard errors, and omega_max."""

    regression: LinearRegression
    K_omega: float
    u_max_V: float

    @property
    def a_omega(self) -> float:
        return 1.0 - self.regression["slope"] / self.K_omega

    @property
    def a_omega_std(self) -> float:
        return self.regression.std_error("slope") / self.K_omega

    @property
    def b_omega(self) -> float:
        return self.regression["b_omega"]

    @property
    def b_omega_std(self) -> float:
        return self.regression.std_error("b_omega")

    @property
    def omega_max(self) -> float:
        return self.regression["slope"] * self.u_max_V + self.b_omega

    @property
    def omega_max_std(self) -> float:
        v = np.array([self.u_max_V, 1.0])
        return float(np.sqrt(v @ self.regression.covariance @ v))


def identify_inverter(record: Record, inverter: FrequencyInverter = TABLE_6_3) -> InverterCalibration:
    """Section 6.3: regress the frame frequency on the control signal; a_omega from K_omega (6.10)."""
    _check_kind(record, "inverter")
    u, w = record["u_omega"], record["omega"]
    if np.ptp(u) == 0:
        raise ValueError(f"{record.path or 'record'}: a single control signal cannot identify a_omega and b_omega")
    reg = linear_regression(np.column_stack([u, np.ones_like(u)]), w, ("slope", "b_omega"))
    return InverterCalibration(reg, inverter.K_omega, inverter.u_max_V)
