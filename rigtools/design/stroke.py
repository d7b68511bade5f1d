"""The stroke set-point rule: which carriage position gives a wanted acceleration (thesis 5.6, 6.4).

* :func:`setpoint_approximate` inverts (5.49): the carriage position for a
  wanted peak acceleration ``a`` at speed ``omega``.
* :func:`setpoint_extended` inverts the exact linkage with the mounting offset
  (5.26), with parameters from the diagnosis (``ax``, ``h_mm``, ``b_mm``).
* :func:`acceleration_error` measures, for a grid of wanted accelerations, the
  relative error of what a setpoint rule actually produces on a rig.
* :func:`setpoint_errors` compares the two rules calibrated on one record: the
  thesis's regression (:func:`rigtools.identification.stroke.thesis_calibration`)
  and the diagnosis's extended model, whose parameters the caller passes.
* :func:`effective_position_first_order`: the first-order effect of the mounting offset.
"""
from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.optimize import brentq

from rigtools.identification.stroke import thesis_calibration
from rigtools.physics.accelerometer import sensor_gain
from rigtools.physics.linkage import ShakerGeometry, fundamental_amplitude
from rigtools.rigs.shaker import TABLE_6_1

__all__ = ["setpoint_approximate", "setpoint_extended", "acceleration_error", "effective_position_first_order",
           "setpoint_errors", "OPERATING_X_MM", "OPERATING_OMEGA_RAD_S"]

_MM_PER_M = 1e3
#: where :func:`setpoint_extended` looks for the minimum of the fundamental: from this carriage
#: position (mm) to its ``x_max_mm``, on this many points
_SEARCH_FROM_MM = -20.0
_SEARCH_POINTS = 261
_XTOL_MM = 1e-9

#: The operating range the set-point rules are judged on: carriage positions (mm) and speeds (rad/s).
OPERATING_X_MM = np.linspace(10.0, 100.0, 19)
OPERATING_OMEGA_RAD_S = np.linspace(30.0, 150.0, 13)
_EXTENDED = ("ax", "h_mm", "b_mm")


def setpoint_approximate(a_m_per_s2, omega_rad_s, ax: float, bx_mm: float,
                         geometry: ShakerGeometry = TABLE_6_1):
    """Carriage position for a wanted peak acceleration by (5.49).

    Parameters
    ----------
    a_m_per_s2 : array_like
        Wanted peak acceleration at the fundamental.
    omega_rad_s : array_like
        Speed.
    ax, bx_mm : float
        The calibration's scale and bias (5.49).
    geometry : ShakerGeometry
        The linkage (its r_A and r_d).

    Returns
    -------
    ndarray
        Carriage position in mm.
    """
    a = np.asarray(a_m_per_s2, float)
    w = np.asarray(omega_rad_s, float)
    return (1 - ax) * geometry.r_A / geometry.r_d * _MM_PER_M * a / w**2 + bx_mm


def setpoint_extended(a_m_per_s2, omega_rad_s, ax: float, h_mm: float, b_mm: float,
                      geometry: ShakerGeometry = TABLE_6_1, x_max_mm: float = 110.0):
    """Carriage position for a wanted peak acceleration by the exact linkage with the offset.

    The model is the diagnosis's ``mounting-offset`` extension: the measured peak
    acceleration is ``omega^2 A(x + b - 45) / (1 - ax)`` times the specified
    sensor response, ``A`` the fundamental of (5.26).  It is solved for x above
    the position where the fundamental vanishes.

    Parameters
    ----------
    a_m_per_s2 : array_like
        Wanted peak acceleration at the fundamental.
    omega_rad_s : array_like
        Speed (broadcast against ``a_m_per_s2``).
    ax, h_mm, b_mm : float
        The extended model's scale, actuator offset and carriage offset.
    geometry : ShakerGeometry
        The drawing's linkage (its b is the one the rig reports x with).
    x_max_mm : float
        The end of the stroke searched.

    Returns
    -------
    ndarray
        Carriage position in mm.
    """
    a, w = np.broadcast_arrays(np.asarray(a_m_per_s2, float), np.asarray(omega_rad_s, float))
    geo = geometry.with_(h=h_mm, b=b_mm)
    shift = b_mm - geometry.b

    def amp(x):
        return float(fundamental_amplitude(x + shift, geo)) / (1 - ax)

    grid = np.linspace(_SEARCH_FROM_MM, x_max_mm, _SEARCH_POINTS)
    amps = fundamental_amplitude(grid + shift, geo) / (1 - ax)
    x_low = grid[np.argmin(amps)]
    out = np.empty(a.shape)
    for idx in np.ndindex(a.shape):
        target = _MM_PER_M * a[idx] / w[idx] ** 2 / sensor_gain(w[idx])
        if not amp(x_low) <= target <= amp(x_max_mm):
            raise ValueError(f"setpoint_extended: a = {a[idx]:.3g} m/s^2 at {w[idx]:.3g} rad/s is outside "
                             f"the stroke ({x_low:.1f}-{x_max_mm:.0f} mm)")
        out[idx] = brentq(lambda x: amp(x) - target, x_low, x_max_mm, xtol=_XTOL_MM)
    return out


def acceleration_error(produce, setpoint, x_mm, omega_rad_s):
    """Relative error (%) of the acceleration a setpoint rule produces.

    Parameters
    ----------
    produce : callable
        ``produce(x_mm, omega)``: the peak acceleration the rig produces (the truth).
    setpoint : callable
        ``setpoint(a, omega)``: the carriage position the rule commands.
    x_mm, omega_rad_s : array_like
        Grid on which wanted accelerations are formed as ``produce(x, omega)``, so
        that every wanted value is reachable.

    Returns
    -------
    ndarray
        Errors in %, shape (len(x_mm), len(omega_rad_s)).
    """
    x, w = np.meshgrid(np.asarray(x_mm, float), np.asarray(omega_rad_s, float), indexing="ij")
    wanted = produce(x, w)
    got = produce(setpoint(wanted, w), w)
    return 100 * (got / wanted - 1)


def effective_position_first_order(x_mm, geometry: ShakerGeometry = TABLE_6_1):
    """First-order effect of the mounting offset: the carriage position the frame 'sees'.

    To first order in the rocker angle the carriage rides back along the rocker by
    ``h alpha`` (5.25), and the bar E-D, leaning by (x_E - x) over its height,
    turns that into frame motion; the fundamental amplitude is then
    ``(r_d / r_A) x_eff`` with ``x_eff = x - h (x_E - x) / sqrt(r_ED^2 - (x_E - x)^2)``.

    Parameters
    ----------
    x_mm : array_like
        Carriage position in mm.
    geometry : ShakerGeometry
        The linkage with its offset h.

    Returns
    -------
    ndarray
        x_eff in mm.
    """
    g = geometry
    x = np.asarray(x_mm, float)
    lean = (g.x_E - x) / np.sqrt(g.r_ED**2 - (g.x_E - x) ** 2)
    return x - g.h * lean


def setpoint_errors(record, produce, extended_parameters: Mapping[str, float], x_mm=OPERATING_X_MM,
                    omega_rad_s=OPERATING_OMEGA_RAD_S) -> dict:
    """Acceleration errors (%) of the two setpoint rules calibrated on a ``shaker-stroke`` record.

    The approximate rule is (5.49) with the thesis's regression on the record; the
    extended rule inverts the exact linkage with the mounting offset the diagnosis
    fitted on it (``diagnose(record).extended_parameters``, which must hold ``ax``,
    ``h_mm`` and ``b_mm``: the diagnosis named ``mounting-offset``).

    Parameters
    ----------
    record : Record
        A ``shaker-stroke`` record.
    produce : callable
        ``produce(x, omega)``: the rig's true peak acceleration as its accelerometer reads it.
    extended_parameters : mapping
        The diagnosis's extended parameters.
    x_mm, omega_rad_s : array_like
        The operating grid.

    Returns
    -------
    dict
        ``approximate`` and ``extended`` arrays (len(x), len(omega)) of errors in %,
        and the parameters used (``approximate_parameters``, ``extended_parameters``).
    """
    missing = [k for k in _EXTENDED if k not in extended_parameters]
    if missing:
        raise ValueError(f"{record.path or 'record'}: the extended parameters lack {', '.join(missing)}: the "
                         "diagnosis finds no mounting offset, so there is no extended setpoint rule to compare")
    cal = thesis_calibration(record["x"], record["omega"], record["a"])
    ax, bx = 1 - cal["one_minus_ax"], cal["bx_mm"]
    p = extended_parameters
    return {
        "approximate": acceleration_error(produce, lambda a, w: setpoint_approximate(a, w, ax, bx), x_mm, omega_rad_s),
        "extended": acceleration_error(produce, lambda a, w: setpoint_extended(a, w, p["ax"], p["h_mm"], p["b_mm"]),
                                       x_mm, omega_rad_s),
        "approximate_parameters": {"ax": ax, "bx_mm": bx},
        "extended_parameters": dict(p),
    }
