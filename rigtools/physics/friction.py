"""Friction: the one Stribeck law and the one stick rule of the package.

Torques (or forces) against speeds, SI units; a positive speed gets a positive
friction torque, the torque the drive must supply (paper Section IV.A,
Figs. 4-6; Armstrong-Helouvry 1991, Olsson et al. 1998).

* The law (:func:`friction_torque`): the direction-dependent exponential Stribeck
  curve ``T_f(v) = sign(v) [Tc + (Ts - Tc) exp(-(|v|/vs)^delta)] + c v`` with the
  positive parameters of a :class:`Friction` for v > 0 and the negative ones for
  v < 0, zero at rest, times an optional factor along the stroke
  (:class:`FrictionAlongStroke`) and plus an optional offset.  Coulomb + viscous
  (``Ts = Tc``) and the symmetric curve (:func:`symmetric_friction`) are special
  cases of it.  The exponent is ``delta = 2`` (Gaussian, as in LuGre): the curve
  leaves the static level with zero slope, and ``vs`` is the speed at which the
  hump has fallen to 1/e.
* The level (:func:`stribeck_level`): ``Tc + (Ts - Tc) exp(-(|v|/vs)^delta)``, the
  magnitude of the sliding friction without its viscous part.  It is the one
  formula; :func:`friction_torque` and every simulation's per-sample loop call it
  (a loop passes ``exp=math.exp`` to run it on Python floats).
* The stick rule (:func:`stick_rule`, Karnopp's): a body at rest stays at rest
  while the friction can supply the torque that would keep it there, up to the
  static level; otherwise it breaks away against the level.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DELTA", "Friction", "FrictionAlongStroke", "stribeck_level", "friction_torque", "stribeck_torque",
           "coulomb_viscous_torque", "symmetric_friction", "stick_rule"]

#: The Stribeck exponent of the book (Gaussian, as in Armstrong-Helouvry 1991 and LuGre).
DELTA = 2.0


@dataclass(frozen=True)
class Friction:
    """Direction-dependent Stribeck friction, in N m against rad/s (or N against m/s).

    Parameters
    ----------
    Tc_pos_Nm, Ts_pos_Nm, c_pos_Nms : float
        Coulomb level, static level and viscous slope for positive speeds.
    Tc_neg_Nm, Ts_neg_Nm, c_neg_Nms : float
        The same for negative speeds (levels as magnitudes).
    vs_rad_per_s : float
        The Stribeck speed, common to both directions.

    The defaults are the x axis's of the book's platform (Chapter 10).
    """

    Tc_pos_Nm: float = 0.060
    Ts_pos_Nm: float = 0.100
    c_pos_Nms: float = 1.5e-3
    Tc_neg_Nm: float = 0.045
    Ts_neg_Nm: float = 0.075
    c_neg_Nms: float = 1.2e-3
    vs_rad_per_s: float = 4.0

    @property
    def symmetric(self) -> "Friction":
        """The mean of both directions, in both."""
        tc = 0.5 * (self.Tc_pos_Nm + self.Tc_neg_Nm)
        ts = 0.5 * (self.Ts_pos_Nm + self.Ts_neg_Nm)
        c = 0.5 * (self.c_pos_Nms + self.c_neg_Nms)
        return Friction(tc, ts, c, tc, ts, c, self.vs_rad_per_s)

    def direction(self, positive: bool) -> tuple[float, float, float]:
        """``(Tc, Ts, c)`` of one direction.

        Parameters
        ----------
        positive : bool
            True for the positive direction.

        Returns
        -------
        tuple of float
        """
        if positive:
            return self.Tc_pos_Nm, self.Ts_pos_Nm, self.c_pos_Nms
        return self.Tc_neg_Nm, self.Ts_neg_Nm, self.c_neg_Nms


@dataclass(frozen=True)
class FrictionAlongStroke:
    """A factor ``1 + a1 x + a2 x^2`` on the friction law, x the travel from the stroke's centre [m].

    Parameters
    ----------
    a1_per_m, a2_per_m2 : float
        The factor's coefficients.
    se_a1_per_m, se_a2_per_m2 : float
        Their standard errors where identified (zero when set by hand).
    """

    a1_per_m: float = 0.0
    a2_per_m2: float = 0.0
    se_a1_per_m: float = 0.0
    se_a2_per_m2: float = 0.0

    def factor(self, x):
        """The factor at positions ``x`` [m].

        Parameters
        ----------
        x : array_like
            Travel from the stroke's centre [m].

        Returns
        -------
        ndarray
        """
        x = np.asarray(x, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ValueError("FrictionAlongStroke.factor: the positions x must be finite")
        return 1.0 + self.a1_per_m * x + self.a2_per_m2 * x * x


def _speeds(v, caller: str) -> np.ndarray:
    w = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(w)):
        raise ValueError(f"{caller}: the speeds must be finite")
    return w


def _check_delta(delta, caller):
    if not (np.ndim(delta) == 0 and np.isfinite(delta) and delta > 0):
        raise ValueError(f"{caller}: the Stribeck exponent delta must be a positive number, got {delta!r}")


def stribeck_level(speed, Tc, Ts, vs, delta: float = DELTA, exp=np.exp):
    """The sliding friction's magnitude without its viscous part, ``Tc + (Ts - Tc) exp(-(|v|/vs)^delta)``.

    Parameters
    ----------
    speed : float or ndarray
        Speed (its magnitude is used).
    Tc, Ts : float or ndarray
        Coulomb and static levels.
    vs : float
        Stribeck speed (positive).
    delta : float
        Stribeck exponent.
    exp : callable
        The exponential to use: ``numpy.exp`` (arrays, the default) or ``math.exp``
        (a per-sample loop on Python floats).

    Returns
    -------
    float or ndarray
    """
    return Tc + (Ts - Tc) * exp(-((abs(speed) / vs) ** delta))


def friction_torque(v, friction: Friction, *, delta: float = DELTA, offset_Nm: float = 0.0, x=None,
                    along_stroke: FrictionAlongStroke | None = None):
    """The direction-dependent Stribeck torque at speed ``v``.

    Parameters
    ----------
    v : array_like
        Speed [rad/s].
    friction : Friction
        The law's parameters.
    delta : float
        Stribeck exponent.
    offset_Nm : float
        A torque added to every value (a sensor offset, an unbalanced load).
    x : array_like, optional
        Position [m], needed with ``along_stroke``.
    along_stroke : FrictionAlongStroke, optional
        A factor on the law along the stroke.

    Returns
    -------
    ndarray
        ``sign(v) [Tc + (Ts - Tc) exp(-(|v|/vs)^delta)] + c v`` (direction's
        parameters), times the factor, plus the offset; zero (plus the offset) at rest.
    """
    w = _speeds(v, "friction_torque")
    _check_delta(delta, "friction_torque")
    if not friction.vs_rad_per_s > 0:
        raise ValueError(f"friction_torque: vs_rad_per_s must be positive, got {friction.vs_rad_per_s!r}")
    pos = w >= 0
    tc = np.where(pos, friction.Tc_pos_Nm, friction.Tc_neg_Nm)
    ts = np.where(pos, friction.Ts_pos_Nm, friction.Ts_neg_Nm)
    c = np.where(pos, friction.c_pos_Nms, friction.c_neg_Nms)
    t = np.sign(w) * stribeck_level(w, tc, ts, friction.vs_rad_per_s, delta) + c * w
    if along_stroke is not None:
        if x is None:
            raise ValueError("friction_torque: along_stroke needs the position x [m]")
        t = t * along_stroke.factor(x)
    return t + offset_Nm


def symmetric_friction(Tc_Nm: float, c_Nms: float, Ts_Nm: float | None = None,
                       vs_rad_per_s: float = 4.0) -> Friction:
    """A :class:`Friction` with the same parameters in both directions.

    Parameters
    ----------
    Tc_Nm, c_Nms : float
        Coulomb level and viscous slope.
    Ts_Nm : float, optional
        Static level (default ``Tc_Nm``: Coulomb + viscous).
    vs_rad_per_s : float
        Stribeck speed.

    Returns
    -------
    Friction
    """
    ts = Tc_Nm if Ts_Nm is None else Ts_Nm
    return Friction(Tc_Nm, ts, c_Nms, Tc_Nm, ts, c_Nms, vs_rad_per_s)


def stribeck_torque(v, Tc_Nm: float, Ts_Nm: float, vs_rad_per_s: float, c_Nms: float, delta: float = DELTA):
    """The symmetric Stribeck law ``sign(v) [Tc + (Ts - Tc) exp(-(|v|/vs)^delta)] + c v``.

    Parameters
    ----------
    v : array_like
        Speed [rad/s].
    Tc_Nm, Ts_Nm : float
        Coulomb and static levels.
    vs_rad_per_s : float
        Stribeck speed (positive).
    c_Nms : float
        Viscous slope.
    delta : float
        Stribeck exponent.

    Returns
    -------
    ndarray
    """
    if not vs_rad_per_s > 0:
        raise ValueError(f"stribeck_torque: vs_rad_per_s must be positive, got {vs_rad_per_s!r}")
    return friction_torque(v, symmetric_friction(Tc_Nm, c_Nms, Ts_Nm, vs_rad_per_s), delta=delta)


def coulomb_viscous_torque(v, Tc_Nm: float, c_Nms: float):
    """Symmetric Coulomb + viscous friction ``Tc sign(v) + c v``.

    Parameters
    ----------
    v : array_like
        Speed [rad/s].
    Tc_Nm : float
        Coulomb level.
    c_Nms : float
        Viscous slope.

    Returns
    -------
    ndarray
    """
    w = _speeds(v, "coulomb_viscous_torque")
    return Tc_Nm * np.sign(w) + c_Nms * w


def stick_rule(demand, static_level):
    """Karnopp's stick rule for a body at rest.

    Parameters
    ----------
    demand : float or ndarray
        The torque the friction would have to supply to keep the body at rest
        (the net of every other torque on it).
    static_level : float or ndarray
        The largest torque the friction can supply at rest (non-negative).

    Returns
    -------
    holds : bool or ndarray
        True where the body stays at rest (``|demand| <= static_level``).
    torque : float or ndarray
        The friction torque: ``demand`` where it holds, else ``static_level`` with
        the sign of ``demand`` (the body breaks away against it).
    """
    if isinstance(demand, float) and isinstance(static_level, float):  # per-sample loops: no numpy call
        if abs(demand) <= static_level:
            return True, demand
        return False, math.copysign(static_level, demand)
    if np.ndim(demand) == 0 and np.ndim(static_level) == 0:
        d, s = float(demand), float(static_level)
        if abs(d) <= s:
            return True, d
        return False, math.copysign(s, d)
    d = np.asarray(demand, float)
    s = np.asarray(static_level, float)
    holds = np.abs(d) <= s
    return holds, np.where(holds, d, np.copysign(s, d))
