"""The second route of the ``shaker-stroke`` hidden-effect tests, with numpy and scipy alone.

The linkage is solved point by point with scalar root finds (the thesis's numerical
route, written here from the geometry of thesis Figs. 5.1-5.3, not taken from the
package): the rocker angle from the shank's length, the carriage's place on the rocker
from the actuator's length with the actuator ``h`` off the rocker line, the frame height
from the bar E-D, each by :func:`scipy.optimize.brentq`.  The fundamental of the frame
motion is taken by quadrature over one crank revolution, the accelerometer's low-pass
applied as a complex transfer function, noise added to the table.  Nothing from rigtools
but the record writer.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from rigtools.records import make_record

# The thesis's dimensions, Table 6.1, in mm, copied here: rocker O-A, shank C-A, bar E-D,
# eccentricity B-C, the frame guide's and the actuator's fixed joint's abscissae, the carriage
# offset b of the drawing (the one the rig software reports x with, eq. 5.30).
R_A, R_CA, R_ED, R_D = 207.0, 175.0, 175.0, 9.0
X_E, X_F, B_DRAWING = 101.0, -285.0, 45.0

CRANK_ANGLES = 48


def _rocker_angle(theta: float) -> float:
    """alpha with |C(theta) - A(alpha)| = r_CA, C on its circle about B, A at r_A along the rocker."""
    bx, by = R_A, math.sqrt(R_CA**2 - R_D**2)
    cx, cy = bx + R_D * math.cos(theta), by + R_D * math.sin(theta)

    def shank(alpha):
        return math.hypot(cx - R_A * math.cos(alpha), cy - R_A * math.sin(alpha)) - R_CA

    return brentq(shank, -0.2, 0.2, xtol=1e-15)


def _carriage_on_rocker(x_mm: float, alpha: float, h_mm: float) -> float:
    """rho, G's distance along the rocker: G = rho (cos a, sin a) + h (sin a, -cos a) is the
    actuator's length r_a = x - b_drawing - x_F (5.27 with the reported x) from F = (x_F, -h)."""
    r_a = x_mm - B_DRAWING - X_F
    ca, sa = math.cos(alpha), math.sin(alpha)

    def actuator(rho):
        gx, gy = rho * ca + h_mm * sa, rho * sa - h_mm * ca
        return math.hypot(gx - X_F, gy + h_mm) - r_a

    return brentq(actuator, r_a + X_F - 0.5 * r_a, r_a + X_F + 0.5 * r_a, xtol=1e-13)


def _frame_height(r_x: float, alpha: float) -> float:
    """y_E with E = (x_E, y_E) at r_ED from the carriage joint D = r_x (cos a, sin a), above D."""
    dx, dy = r_x * math.cos(alpha), r_x * math.sin(alpha)
    return brentq(lambda y: math.hypot(X_E - dx, y - dy) - R_ED, dy, dy + R_ED, xtol=1e-13)


def frame_height_mm(x_mm: float, theta: float, h_mm: float, b_mm: float) -> float:
    """The frame height (mm) at the reported carriage position ``x_mm`` and crank angle ``theta``,
    the actuator ``h_mm`` off the rocker line and the carriage ``b_mm`` from G along it."""
    alpha = _rocker_angle(theta)
    return _frame_height(b_mm + _carriage_on_rocker(x_mm, alpha, h_mm), alpha)


def peak_acceleration(x_mm: float, omega_rad_s: float, h_mm: float, b_mm: float, fc_Hz: float | None,
                      gain: float) -> float:
    """The fundamental's peak acceleration (m/s^2) as a sensor of ``gain`` behind a first-order
    low-pass at ``fc_Hz`` (None: none) reads it."""
    theta = 2 * np.pi * np.arange(CRANK_ANGLES) / CRANK_ANGLES
    y_m = np.array([frame_height_mm(x_mm, t, h_mm, b_mm) for t in theta]) * 1e-3
    c = 2 * np.mean(y_m * np.exp(-1j * theta))  # the fundamental by the trapezoidal rule over a period
    h_s = 1.0 if fc_Hz is None else 1.0 / (1.0 + 1j * (omega_rad_s / (2 * np.pi)) / fc_Hz)
    return abs(c * h_s) * omega_rad_s**2 * gain


def rootfind_record(x_mm, omega_rad_s, h_mm: float, b_mm: float, fc_Hz: float | None, gain: float,
                    accel_noise: float, position_noise_mm: float, rng):
    """A ``shaker-stroke`` record of the set points (x, omega) by the root-find route."""
    x = np.asarray(x_mm, float)
    w = np.asarray(omega_rad_s, float)
    a = np.array([peak_acceleration(xi, wi, h_mm, b_mm, fc_Hz, gain) for xi, wi in zip(x, w)])
    a = np.abs(a * (1 + 0.001 * rng.standard_normal(a.size)) + accel_noise * 0.05 * rng.standard_normal(a.size))
    x_read = x + position_noise_mm * rng.standard_normal(x.size)
    return make_record("shaker-stroke", {"x [mm]": np.round(x_read, 3), "omega [rad/s]": np.round(w, 3),
                                         "a [m/s^2]": np.round(a, 5)}, title="planted case, root-find route")
