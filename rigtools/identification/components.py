"""Calibration of the shaker's components on a record (thesis Sections 6.2 and 6.3).

* :func:`identify_potentiometer`: the ruler stroke regressed on the potentiometer voltage,
  K_s and b_s of (5.32) with standard errors;
* :func:`identify_inverter`: the frame frequency regressed on the inverter's control
  signal; a_omega from K_omega of (5.42), b_omega and the bandwidth omega_max (5.44).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigtools.identification.regression import LinearRegression, linear_regression
from rigtools.physics.components import FrequencyInverter
from rigtools.records import Record
from rigtools.rigs.shaker import TABLE_6_3

__all__ = ["identify_potentiometer", "identify_inverter", "InverterCalibration"]


def _check_kind(record: Record, kind: str):
    if record.experiment != kind:
        raise ValueError(f"{record.path or 'record'}: expected a '{kind}' record, got '{record.experiment}'")


def identify_potentiometer(record: Record) -> LinearRegression:
    """Section 6.2: regress the ruler stroke x_s on the voltage y_s.

    Parameters
    ----------
    record : Record
        A ``potentiometer`` record (``y_s [V]``, ``x_s [mm]``).

    Returns
    -------
    LinearRegression
        Parameters ``K_s`` (mm/V) and ``b_s`` (mm).
    """
    _check_kind(record, "potentiometer")
    y_s, x_s = record["y_s"], record["x_s"]
    if np.ptp(y_s) == 0:
        raise ValueError(f"{record.path or 'record'}: a single voltage cannot identify K_s and b_s")
    return linear_regression(np.column_stack([y_s, np.ones_like(y_s)]), x_s, ("K_s", "b_s"))


@dataclass(frozen=True)
class InverterCalibration:
    """Section 6.3 on a record: a_omega, b_omega with standard errors, and omega_max.

    Parameters
    ----------
    regression : LinearRegression
        omega on u_omega, parameters ``slope`` and ``b_omega``.
    K_omega : float
        The nominal K_omega of (5.42), rad/(s V).
    u_max_V : float
        The largest control signal.
    """

    regression: LinearRegression
    K_omega: float
    u_max_V: float

    @property
    def a_omega(self) -> float:
        """The scale error a_omega = 1 - slope / K_omega (6.10)."""
        return 1 - self.regression["slope"] / self.K_omega

    @property
    def a_omega_std(self) -> float:
        """Standard error of a_omega."""
        return self.regression.std_error("slope") / self.K_omega

    @property
    def b_omega(self) -> float:
        """The bias b_omega, rad/s."""
        return self.regression["b_omega"]

    @property
    def b_omega_std(self) -> float:
        """Standard error of b_omega."""
        return self.regression.std_error("b_omega")

    @property
    def omega_max(self) -> float:
        """The bandwidth (5.44): omega at the largest control signal."""
        return self.regression["slope"] * self.u_max_V + self.b_omega

    @property
    def omega_max_std(self) -> float:
        """Standard error of omega_max."""
        v = np.array([self.u_max_V, 1.0])
        return float(np.sqrt(v @ self.regression.covariance @ v))


def identify_inverter(record: Record, inverter: FrequencyInverter = TABLE_6_3) -> InverterCalibration:
    """Section 6.3: regress the frame frequency on the control signal; a_omega from K_omega (6.10).

    Parameters
    ----------
    record : Record
        An ``inverter`` record (``u_omega [V]``, ``omega [rad/s]``).
    inverter : FrequencyInverter
        The nominal motor and inverter (for K_omega and u_max).

    Returns
    -------
    InverterCalibration
    """
    _check_kind(record, "inverter")
    u, w = record["u_omega"], record["omega"]
    if np.ptp(u) == 0:
        raise ValueError(f"{record.path or 'record'}: a single control signal cannot identify a_omega and b_omega")
    reg = linear_regression(np.column_stack([u, np.ones_like(u)]), w, ("slope", "b_omega"))
    return InverterCalibration(reg, inverter.K_omega, inverter.u_max_V)
