"""The friction compensation torque of the platform axes (paper Section V.B, Chapter 13)."""
from __future__ import annotations

import math

import numpy as np

from rigtools.physics.friction import DELTA, Friction, FrictionAlongStroke, friction_torque, stribeck_level

__all__ = ["DEAD_BAND_RAD_PER_S", "V_BAND_RAD_PER_S", "compensation_torque"]


#: The compensation's band near zero speed (:func:`compensation_torque`): nothing below the dead
#: band, then a linear ramp over ``V_BAND_RAD_PER_S`` to the full torque.  0.25 rad/s is 0.8 mm/s of
#: travel, a quarter of a 10000-count encoder's count per 1 ms sample: the filtered encoder speed
#: the controller uses resolves it, and at 0.5 rad/s the Gaussian hump (vs = 4 rad/s) is at 98 %
#: of the static level.
DEAD_BAND_RAD_PER_S = 0.25
#: The ramp's width above the dead band [rad/s].
V_BAND_RAD_PER_S = 0.25


def compensation_torque(v, friction: Friction, x=None, *, v_band_rad_per_s: float = V_BAND_RAD_PER_S,
                        dead_band_rad_per_s: float = DEAD_BAND_RAD_PER_S,
                        along_stroke: FrictionAlongStroke | None = None, delta: float = DELTA,
                        share: float = 1.0):
    """The friction-compensating motor torque [N m] at screw speed ``v`` [rad/s] (paper Section V.B).

    ``share g(|v|) T_f(v)``, with T_f the identified direction-dependent Stribeck friction
    (:func:`friction_torque`) and the near-zero factor

        g = 0 for |v| <= d,   g = (|v| - d) / v_band for d < |v| < d + v_band,   g = 1 beyond,

    ``d = dead_band_rad_per_s``.  Near zero the choice is explicit (Chapter 10): a compensation
    that jumps by Ts_pos + Ts_neg as a noisy, filtered encoder speed crosses zero chatters at
    the controller's 1 kHz; a ramp through zero (``d = 0``) is continuous but, at standstill,
    a negative damping of slope Ts / v_band (0.1 N m s/rad for 1 rad/s, some 70 times the
    viscous coefficient), which the encoder's noise can drive into a limit cycle of the belt
    mode; the default is therefore a dead band (no compensation below 0.25 rad/s, where the
    axis may stick, at 0.8 mm/s) and a ramp to the full torque at 0.5 rad/s, the choice of
    Chapter 13.  ``x`` [m] with ``along_stroke`` scales it by the friction's variation along the
    stroke.

    Vectorised; a scalar speed (and position) gives a float, cheaply enough for a 1 kHz loop
    (the level is :func:`rigtools.physics.friction.stribeck_level` on floats).

    Parameters
    ----------
    v : float or array_like
        Screw speed [rad/s] (the filtered encoder speed in a controller).
    friction : Friction
        The identified friction law.
    x : float or array_like, optional
        Position along the stroke [m], needed with ``along_stroke``.
    v_band_rad_per_s : float
        Width of the ramp above the dead band (positive).
    dead_band_rad_per_s : float
        Speeds up to this get no compensation (non-negative).
    along_stroke : FrictionAlongStroke, optional
        The friction's factor along the stroke.
    delta : float
        Stribeck exponent.
    share : float
        The share of the law compensated.

    Returns
    -------
    float or ndarray
        The compensation torque [N m]: a float for a scalar speed (and position).
    """
    if not v_band_rad_per_s > 0:
        raise ValueError(f"compensation_torque: v_band_rad_per_s must be positive, got {v_band_rad_per_s!r}")
    if not dead_band_rad_per_s >= 0:
        raise ValueError(f"compensation_torque: dead_band_rad_per_s must not be negative, got "
                         f"{dead_band_rad_per_s!r}")
    if along_stroke is not None and x is None:
        raise ValueError("compensation_torque: along_stroke needs the position x [m]")
    if np.ndim(v) == 0 and (x is None or np.ndim(x) == 0):
        w = float(v)
        if not math.isfinite(w):
            raise ValueError("compensation_torque: the speed must be finite")
        a = abs(w)
        if a <= dead_band_rad_per_s:
            return 0.0
        f = friction
        tc, ts, c = ((f.Tc_pos_Nm, f.Ts_pos_Nm, f.c_pos_Nms) if w > 0 else (f.Tc_neg_Nm, f.Ts_neg_Nm, f.c_neg_Nms))
        level = stribeck_level(a, tc, ts, f.vs_rad_per_s, delta, exp=math.exp) + c * a
        t = math.copysign(level, w) * min((a - dead_band_rad_per_s) / v_band_rad_per_s, 1.0)
        if along_stroke is not None:
            xx = float(x)
            t *= 1.0 + along_stroke.a1_per_m * xx + along_stroke.a2_per_m2 * xx * xx
        return share * t
    w = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(w)):
        raise ValueError("compensation_torque: the speeds must be finite")
    g = np.clip((np.abs(w) - dead_band_rad_per_s) / v_band_rad_per_s, 0.0, 1.0)
    t = g * friction_torque(w, friction, delta=delta)
    if along_stroke is not None:
        t = t * along_stroke.factor(np.broadcast_to(np.asarray(x, float), np.shape(t)))
    return share * t
