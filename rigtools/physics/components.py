"""The shaker's components as the thesis models them (Sections 5.3 and 5.5).

* :class:`Potentiometer`: the actuator's built-in potentiometer, x_s = K_s y_s + b_s (5.32),
  and the carriage position x = b + x_F + x_s + x_0 (5.30).
* :class:`FrequencyInverter`: motor and inverter, omega = (1 - a_omega) K_omega u_omega + b_omega
  (5.43) with K_omega = r K_i K_v (5.42).
(The crank angle of a motor whose speed ripples is
:func:`rigtools.physics.linkage.crank_angle`.)

The thesis's values (Tables 6.2 and 6.3) are in :mod:`rigtools.rigs.shaker`; the
calibrations of Sections 6.2 and 6.3 in :mod:`rigtools.identification.components`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rigtools.physics.linkage import ShakerGeometry

__all__ = ["Potentiometer", "FrequencyInverter"]

#: seconds per minute, for K_v = 2 pi / 60 rad/(s rpm) of (5.39).
_S_PER_MIN = 60


@dataclass(frozen=True)
class Potentiometer:
    """x_s = K_s y_s + b_s (5.32).

    Parameters
    ----------
    K_s_mm_per_V : float
        Stroke per volt.
    b_s_mm : float
        Stroke at 0 V.
    """

    K_s_mm_per_V: float
    b_s_mm: float

    def stroke(self, y_s_V):
        """Actuator stroke for a potentiometer voltage.

        Parameters
        ----------
        y_s_V : array_like
            Voltage y_s.

        Returns
        -------
        ndarray
            x_s in mm.
        """
        return self.K_s_mm_per_V * np.asarray(y_s_V, float) + self.b_s_mm

    def voltage(self, x_s_mm):
        """Potentiometer voltage for a stroke (the inverse of :meth:`stroke`).

        Parameters
        ----------
        x_s_mm : array_like
            Stroke in mm.

        Returns
        -------
        ndarray
            y_s in V.
        """
        return (np.asarray(x_s_mm, float) - self.b_s_mm) / self.K_s_mm_per_V

    def carriage_position(self, y_s_V, geometry: ShakerGeometry):
        """Carriage position x (5.30) from the potentiometer voltage.

        Parameters
        ----------
        y_s_V : array_like
            Voltage y_s.
        geometry : ShakerGeometry
            The linkage (its b, x_F and x_0).

        Returns
        -------
        ndarray
            x in mm.
        """
        return geometry.carriage_position(self.stroke(y_s_V))


@dataclass(frozen=True)
class FrequencyInverter:
    """Motor on the frequency inverter: omega = (1 - a_omega) K_omega u_omega + b_omega (5.43).

    Parameters
    ----------
    r_rpm_per_Hz : float
        Motor speed per supply frequency r.
    K_i_Hz_per_V : float
        The inverter's supply frequency per control volt.
    a_omega : float
        Scale error of (5.43).
    b_omega_rad_s : float
        Bias of (5.43).
    u_max_V : float
        The largest control signal.
    """

    r_rpm_per_Hz: float
    K_i_Hz_per_V: float
    a_omega: float
    b_omega_rad_s: float
    u_max_V: float

    @property
    def K_omega(self) -> float:
        """K_omega = r K_i K_v (5.42) in rad/(s V); K_v = 2 pi / 60 rad/(s rpm) (5.39)."""
        return self.r_rpm_per_Hz * self.K_i_Hz_per_V * 2 * np.pi / _S_PER_MIN

    def omega(self, u_omega_V):
        """Frame angular frequency for a control signal (5.43).

        Parameters
        ----------
        u_omega_V : array_like
            Control signal in V.

        Returns
        -------
        ndarray
            omega in rad/s.
        """
        return (1 - self.a_omega) * self.K_omega * np.asarray(u_omega_V, float) + self.b_omega_rad_s

    @property
    def omega_max(self) -> float:
        """The shaker's bandwidth (5.44): omega at the largest control signal."""
        return float(self.omega(self.u_max_V))

    def control_signal(self, omega_rad_s):
        """The control signal that gives a wanted frame frequency (the inverse of (5.43)).

        Parameters
        ----------
        omega_rad_s : array_like
            Wanted frame frequency.

        Returns
        -------
        ndarray
            u_omega in V.
        """
        return (np.asarray(omega_rad_s, float) - self.b_omega_rad_s) / ((1 - self.a_omega) * self.K_omega)
