"""The stroke calibration: which carriage position gives a wanted acceleration (thesis 5.6, 6.4).

* :func:`thesis_calibration` is the thesis's regression (5.49)/(6.14): x on
  (r_A / r_d) a / omega^2 with a scale and a bias, by linear least squares.
* :func:`setpoint_approximate` inverts (5.49): the carriage position for a
  wanted peak acceleration ``a`` at speed ``omega``.
* :func:`setpoint_extended` inverts the exact linkage with the mounting offset
  (5.26), with parameters from the diagnosis (``ax``, ``h_mm``, ``b_mm``).
* :func:`acceleration_error` measures, for a grid of wanted accelerations, the
  relative error of what a setpoint rule actually produces on a rig.
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from rigtools.identification.regression import LinearRegression, linear_regression
from rigtools.physics.accelerometer import sensor_gain
from rigtools.physics.linkage import TABLE_6_1, ShakerGeometry, fundamental_amplitude

__all__ = ["thesis_calibration", "setpoint_approximate", "setpoint_extended", "acceleration_error",
           "sensor_gain"]

def thesis_calibration(x_mm, omega_rad_s, a_m_per_s2, geometry: ShakerGeometry = TABLE_6_1) -> LinearRegression:
    """The regression of (5.49): ``x = (1 - a_x) (r_A / r_d) a / omega^2 + b_x``.

    Returns a :class:`LinearRegression` with parameters ``one_minus_ax`` and
    ``bx_mm`` (the regressor ``(r_A / r_d) 1000 a / omega^2`` is in mm).
    """
    x = np.asarray(x_mm, float)
    q = geometry.r_A / geometry.r_d * 1e3 * np.asarray(a_m_per_s2, float) / np.asarray(omega_rad_s, float) ** 2
    return linear_regression(np.column_stack([q, np.ones_like(q)]), x, ("one_minus_ax", "bx_mm"))


def setpoint_approximate(a_m_per_s2, omega_rad_s, ax: float, bx_mm: float,
                         geometry: ShakerGeometry = TABLE_6_1):
    """Carriage position (mm) for a wanted peak acceleration by (5.49)."""
    a = np.asarray(a_m_per_s2, float)
    w = np.asarray(omega_rad_s, float)
    return (1.0 - ax) * geometry.r_A / geometry.r_d * 1e3 * a / w**2 + bx_mm


def setpoint_extended(a_m_per_s2, omega_rad_s, ax: float, h_mm: float, b_mm: float,
                      geometry: ShakerGeometry = TABLE_6_1, x_max_mm: float = 110.0):
    """Carriage position (mm) for a wanted peak acceleration by the exact linkage with the offset.

    The model is the diagnosis's ``mounting-offset`` extension: the measured peak
    acceleration is ``omega^2 A(x + b - 45) / (1 - ax)`` times the specified
    sensor response, ``A`` the fundamental of (5.26).  It is solved for x above
    the position where the fundamental vanishes.
    """
    a, w = np.broadcast_arrays(np.asarray(a_m_per_s2, float), np.asarray(omega_rad_s, float))
    geo = geometry.with_(h=h_mm, b=b_mm)
    shift = b_mm - geometry.b

    def amp(x):
        return float(fundamental_amplitude(x + shift, geo)) / (1.0 - ax)

    grid = np.linspace(-20.0, x_max_mm, 261)
    amps = fundamental_amplitude(grid + shift, geo) / (1.0 - ax)
    x_low = grid[np.argmin(amps)]
    out = np.empty(a.shape)
    for idx in np.ndindex(a.shape):
        target = 1e3 * a[idx] / w[idx] ** 2 / sensor_gain(w[idx])
        if not amp(x_low) <= target <= amp(x_max_mm):
            raise ValueError(f"setpoint_extended: a = {a[idx]:.3g} m/s^2 at {w[idx]:.3g} rad/s is outside "
                             f"the stroke ({x_low:.1f}-{x_max_mm:.0f} mm)")
        out[idx] = brentq(lambda x: amp(x) - target, x_low, x_max_mm, xtol=1e-9)
    return out


def acceleration_error(produce, setpoint, x_mm, omega_rad_s):
    """Relative error (%) of the acceleration a setpoint rule produces.

    Parameters
    ----------
    produce : callable (x_mm, omega) -> peak acceleration the rig produces (the truth).
    setpoint : callable (a, omega) -> carriage position the rule commands.
    x_mm, omega_rad_s : grid on which wanted accelerations are formed as
        ``produce(x, omega)``, so that every wanted value is reachable.
    """
    x, w = np.meshgrid(np.asarray(x_mm, float), np.asarray(omega_rad_s, float), indexing="ij")
    wanted = produce(x, w)
    got = produce(setpoint(wanted, w), w)
    return 100.0 * (got / wanted - 1.0)


def effective_position_first_order(x_mm, geometry: ShakerGeometry = TABLE_6_1):
    """First-order effect of the mounting offset: the carriage position the frame 'sees'.

    To first order in the rocker angle the carriage rides back along the rocker by
    ``h alpha`` (5.25), and the bar E-D, leaning by (x_E - x) over its height,
    turns that into frame motion; the fundamental amplitude is then
    ``(r_d / r_A) x_eff`` with ``x_eff = x - h (x_E - x) / sqrt(r_ED^2 - (x_E - x)^2)``.
    """
    g = geometry
    x = np.asarray(x_mm, float)
    lean = (g.x_E - x) / np.sqrt(g.r_ED**2 - (g.x_E - x) ** 2)
    return x - g.h * lean


__all__.append("effective_position_first_order")


OPERATING_X_MM = np.linspace(10.0, 100.0, 19)
OPERATING_OMEGA_RAD_S = np.linspace(30.0, 150.0, 13)


def setpoint_errors(record, produce, x_mm=OPERATING_X_MM, omega_rad_s=OPERATING_OMEGA_RAD_S) -> dict:
    """Acceleration errors (%) of the two setpoint rules calibrated on a ``shaker-stroke`` record.

    The approximate rule is (5.49) with the thesis's regression on the record; the
    extended rule inverts the exact linkage with the mounting offset fitted by the
    diagnosis (which must name ``mounting-offset``).  ``produce(x, omega)`` is the
    rig's true peak acceleration as its accelerometer reads it.  Returns a dict with
    ``approximate`` and ``extended`` arrays (len(x), len(omega)) and the parameters used.
    """
    from rigtools.diagnosis import diagnose

    cal = thesis_calibration(record["x"], record["omega"], record["a"])
    ax, bx = 1.0 - cal["one_minus_ax"], cal["bx_mm"]
    result = diagnose(record)
    if "mounting-offset" not in result.extended_causes:
        raise ValueError(f"{record.path or 'record'}: the diagnosis finds no mounting offset, "
                         "so there is no extended setpoint rule to compare")
    p = result.extended_parameters
    return {
        "approximate": acceleration_error(produce, lambda a, w: setpoint_approximate(a, w, ax, bx), x_mm, omega_rad_s),
        "extended": acceleration_error(produce, lambda a, w: setpoint_extended(a, w, p["ax"], p["h_mm"], p["b_mm"]),
                                       x_mm, omega_rad_s),
        "approximate_parameters": {"ax": ax, "bx_mm": bx},
        "extended_parameters": dict(p),
    }


__all__ += ["setpoint_errors", "OPERATING_X_MM", "OPERATING_OMEGA_RAD_S"]
