"""The pneumatic gravity balance of the z axis: air cylinders on a pressurised tank.

The paper (Section II) carries the weight of the z axis's moving part with
"pneumatic actuators connected to a pressurized tank", so that the z motor can
be the size of the x and y motors.  It gives no numbers; this module derives
the balance and sizes it for the residual stiffness the parameter set asks for
(``axis('z').balance_stiffness_N_per_m``).

Single-acting cylinders of total piston area ``A`` hold the moving mass ``M``
on the gas below their pistons; the gas fills the cylinders, the lines and the
tank, total volume ``V`` at mid-stroke (``x = 0``, travel ``x`` upward).  The
other side of each piston is open to the atmosphere ``p_a``.  Then

    (p - p_a) A = M g                                         (B1, balance)

fixes the absolute pressure ``p`` at mid-stroke.  A polytropic change of the
gas, ``p V^n = const``, with ``V(x) = V + A x``, gives the pressure and the
force over the stroke,

    p(x) = p (V / (V + A x))^n,   F(x) = (p(x) - p_a) A,      (B2)

and, differentiating at ``x = 0`` (``dp/dV = -n p / V``, ``dV/dx = A``), the
stiffness the balance adds to the axis,

    k = -dF/dx = n p A^2 / V.                                  (B3)

The residual force, what the motor must supply besides accelerating the axis,
is ``F(x) - M g = -k x + (n + 1) k A x^2 / (2 V) + ...``: a soft spring about
mid-stroke, stiffer at the bottom than at the top.  A vibration cycle at
1-10 Hz is too fast for the gas to exchange heat with the walls, ``n = 1.4``
(adiabatic, air); a slow trim move lets it, ``n -> 1`` (isothermal).  The tank
is sized with the adiabatic exponent, for the vibration the axis isolates.

(B1)-(B3) number this module's equations; the chapter "The platform and its
axis model" derives them as axis-balance and axis-pneumatic-stiffness.

The book's choices (stated in the chapter, kept with the platform's parameter
set in :mod:`rigtools.rigs.platform`, which passes them to :func:`design_balance`):
two cylinders of 32 mm bore (an ISO 15552 size), one on each side of the z
screw so that the balance puts no moment on the guides, sharing one tank; a
dead length of 10 mm of gas column below each piston at the bottom of the
stroke (end cap, port, fittings).  Several cylinders on one tank act as one of
their summed area.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from rigtools.physics.axis import AxisParameters

__all__ = ["GRAVITY", "ATMOSPHERIC_PRESSURE_PA", "ADIABATIC_EXPONENT", "ISOTHERMAL_EXPONENT",
           "PneumaticBalance", "balance_pressure_Pa", "polytropic_stiffness_N_per_m", "design_balance"]

#: Standard gravity [m/s^2], as the book rounds it.
GRAVITY = 9.81
#: Standard atmospheric pressure [Pa].
ATMOSPHERIC_PRESSURE_PA = 101_325.0
ADIABATIC_EXPONENT = 1.4    # air, fast cycles: no heat exchanged
ISOTHERMAL_EXPONENT = 1.0   # slow moves: the walls keep the temperature


def _positive(value, name: str, caller: str) -> float:
    if np.ndim(value) != 0 or not np.isfinite(value) or value <= 0:
        raise ValueError(f"{caller}: {name} must be one finite positive number, got {value!r}")
    return float(value)


def balance_pressure_Pa(mass_kg: float, area_m2: float, p_atm_Pa: float = ATMOSPHERIC_PRESSURE_PA,
                        g: float = GRAVITY) -> float:
    """The absolute pressure that holds ``mass_kg`` on pistons of total area ``area_m2``, (B1).

    Parameters
    ----------
    mass_kg : float
        The balanced mass.
    area_m2 : float
        The summed piston area.
    p_atm_Pa : float
        The atmospheric pressure on the pistons' other side.
    g : float
        Gravity [m/s^2].

    Returns
    -------
    float
        ``p_atm + M g / A`` [Pa].
    """
    caller = "balance_pressure_Pa"
    m = _positive(mass_kg, "mass_kg", caller)
    a = _positive(area_m2, "area_m2", caller)
    return _positive(p_atm_Pa, "p_atm_Pa", caller) + m * _positive(g, "g", caller) / a


def polytropic_stiffness_N_per_m(p_abs_Pa: float, area_m2: float, volume_m3: float,
                                 n: float = ADIABATIC_EXPONENT) -> float:
    """k = n p A^2 / V of a gas volume under a piston, (B3).

    Parameters
    ----------
    p_abs_Pa : float
        Absolute pressure of the gas.
    area_m2 : float
        Piston area.
    volume_m3 : float
        Gas volume.
    n : float
        Polytropic exponent, in [1, 5/3].

    Returns
    -------
    float
        The stiffness [N/m].
    """
    caller = "polytropic_stiffness_N_per_m"
    p = _positive(p_abs_Pa, "p_abs_Pa", caller)
    a = _positive(area_m2, "area_m2", caller)
    v = _positive(volume_m3, "volume_m3", caller)
    if not 1.0 <= n <= 5.0 / 3.0:
        raise ValueError(f"{caller}: the polytropic exponent n = {n!r} lies outside [1, 5/3] "
                         "(isothermal to adiabatic monatomic gas)")
    return n * p * a * a / v


@dataclass(frozen=True)
class PneumaticBalance:
    """Cylinders on a tank holding ``mass_kg`` at mid-stroke, (B1)-(B3).

    Parameters
    ----------
    mass_kg : float
        The balanced moving mass.
    area_m2 : float
        The summed piston area A.
    gas_volume_m3 : float
        The gas volume V at mid-stroke (tank, lines and cylinders).
    cylinder_volume_m3 : float
        The cylinders' share of V at mid-stroke.
    stroke_m : float
        The travel either side of mid-stroke.
    n : float
        The polytropic exponent the stiffness is quoted for.
    p_atm_Pa : float
        The atmospheric pressure.
    """

    mass_kg: float
    area_m2: float
    gas_volume_m3: float
    cylinder_volume_m3: float
    stroke_m: float
    n: float = ADIABATIC_EXPONENT
    p_atm_Pa: float = ATMOSPHERIC_PRESSURE_PA

    def __post_init__(self):
        caller = "PneumaticBalance"
        for name in ("mass_kg", "area_m2", "gas_volume_m3", "cylinder_volume_m3", "stroke_m", "p_atm_Pa"):
            _positive(getattr(self, name), name, caller)
        if self.cylinder_volume_m3 > self.gas_volume_m3:
            raise ValueError(f"{caller}: the cylinders' gas ({1e3 * self.cylinder_volume_m3:.3g} L) "
                             f"exceeds the whole gas volume ({1e3 * self.gas_volume_m3:.3g} L)")
        if self.area_m2 * self.stroke_m >= self.gas_volume_m3:
            raise ValueError(f"{caller}: the pistons would sweep all the gas at the bottom of the stroke")

    @property
    def weight_N(self) -> float:
        return self.mass_kg * GRAVITY

    @property
    def pressure_abs_Pa(self) -> float:
        """Absolute pressure at mid-stroke, (B1)."""
        return self.p_atm_Pa + self.weight_N / self.area_m2

    @property
    def pressure_gauge_Pa(self) -> float:
        return self.weight_N / self.area_m2

    @property
    def tank_volume_m3(self) -> float:
        """The tank and its lines: V less the cylinders' gas at mid-stroke."""
        return self.gas_volume_m3 - self.cylinder_volume_m3

    def stiffness_N_per_m(self, n: float | None = None) -> float:
        """k = n p A^2 / V at mid-stroke, (B3); ``n`` defaults to the balance's own."""
        return polytropic_stiffness_N_per_m(self.pressure_abs_Pa, self.area_m2, self.gas_volume_m3,
                                            self.n if n is None else n)

    def _travel(self, x_m, caller: str) -> np.ndarray:
        x = np.asarray(x_m, dtype=float)
        if not np.all(np.isfinite(x)):
            raise ValueError(f"{caller}: the travel x_m must be finite")
        if np.any(self.gas_volume_m3 + self.area_m2 * x <= 0):
            raise ValueError(f"{caller}: a travel of {x.min():.3g} m leaves no gas under the pistons")
        return x

    def pressure_Pa(self, x_m, n: float | None = None) -> np.ndarray:
        """Absolute pressure at travel ``x_m`` (up positive) after a polytropic change, (B2)."""
        x = self._travel(x_m, "PneumaticBalance.pressure_Pa")
        n = self.n if n is None else n
        return self.pressure_abs_Pa * (self.gas_volume_m3 / (self.gas_volume_m3 + self.area_m2 * x)) ** n

    def force_N(self, x_m, n: float | None = None) -> np.ndarray:
        """Upward gas force on the moving part at travel ``x_m``, (B2)."""
        return (self.pressure_Pa(x_m, n) - self.p_atm_Pa) * self.area_m2

    def residual_force_N(self, x_m, n: float | None = None) -> np.ndarray:
        """Gas force less weight at travel ``x_m``: zero at mid-stroke, ~ -k x about it."""
        return self.force_N(x_m, n) - self.weight_N


def design_balance(p: AxisParameters, bore_m: float, cylinders: int, dead_length_m: float,
                   n: float = ADIABATIC_EXPONENT, p_atm_Pa: float = ATMOSPHERIC_PRESSURE_PA) -> PneumaticBalance:
    """Size the balance of axis ``p``: pressure by (B1), gas volume by (B3) solved for V.

    ``V = n p A^2 / k`` with ``k = p.balance_stiffness_N_per_m``.  Refuses an axis without a
    balance, and a stiffness the cylinders' own gas column cannot reach (a tank of negative
    volume).  The platform's own balance is :func:`rigtools.rigs.platform.balance`.

    Parameters
    ----------
    p : AxisParameters
        The axis (its moving mass, stroke and balance stiffness).
    bore_m : float
        The cylinders' bore.
    cylinders : int
        How many cylinders share the tank.
    dead_length_m : float
        The gas column below each piston at the bottom of the stroke.
    n : float
        The polytropic exponent the tank is sized with.
    p_atm_Pa : float
        The atmospheric pressure.

    Returns
    -------
    PneumaticBalance
    """
    caller = "design_balance"
    k = p.balance_stiffness_N_per_m
    if not k > 0:
        raise ValueError(f"{caller}: axis {p.name!r} has no pneumatic balance "
                         "(balance_stiffness_N_per_m = 0); only z carries the weight")
    d = _positive(bore_m, "bore_m", caller)
    if not (isinstance(cylinders, int) and cylinders >= 1):
        raise ValueError(f"{caller}: cylinders must be a positive integer, got {cylinders!r}")
    dead = _positive(dead_length_m, "dead_length_m", caller)
    area = cylinders * math.pi * d * d / 4
    p_abs = balance_pressure_Pa(p.moving_mass_kg, area, p_atm_Pa)
    volume = n * p_abs * area * area / k
    cylinder = area * (p.stroke_m + dead)
    if volume <= cylinder:
        k_max = polytropic_stiffness_N_per_m(p_abs, area, cylinder, n)
        raise ValueError(f"{caller}: with no tank at all, {cylinders} x {1e3 * d:g} mm cylinders are "
                         f"only {k_max:.0f} N/m stiff; a stiffness of {k:.0f} N/m needs a larger bore")
    return PneumaticBalance(p.moving_mass_kg, area, volume, cylinder, p.stroke_m, n, p_atm_Pa)
