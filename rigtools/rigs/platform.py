"""The platform's parameters: one coherent set, in one place.

The paper (Righettini, Strada, Riva) gives the device's limits but not its
inertias, screw lead, belt stiffness or friction levels, and some of the limits
it does give contradict each other.  Every number the book uses for the
platform is here, with the reason it was chosen; the chapters print this table
and say the same.

Choices (Part II, Chapter "The platform and its axis model"):

* **Upper base 0.4 m x 0.4 m**, not the paper's "4 m x 4 m": a 16 m^2 plate
  weighs far more than 500 N can accelerate at 45 m/s^2 (that needs an
  effective mass of 11 kg).  A 0.4 m plate with its accelerometers and the
  carriages is about 7.5 kg.
* **600 N vertical**, not "600 kN": the paper balances the weight pneumatically
  precisely so that the z motor can be "similar in size" to x and y; 600 kN is a
  typographical error for 600 N.  With 50 m/s^2 it implies 12 kg effective.
* **Screw lead 20 mm/rev, belt ratio 1:1**: with 7.5 kg moving and the rotor,
  screw and pulley inertias of a 400 W servo motor and a 16 mm screw, the
  effective mass is 11.0 kg, so 500 N gives the paper's 45 m/s^2 and 600 N
  (8 kg on z) gives 52 m/s^2 >= 50.  The maximum motor torque is F_max r.
* **Stroke +-100 mm** (the paper's 200 mm), **0-10 Hz** working band.
* **Belt and "other un-modelled stiffness"**: the paper identifies one stiffness
  from the prevalent hammer-test frequency; we put that frequency at 48 Hz for
  x (45 Hz for y, 52 Hz for z: the axes differ in belt length), above the
  regulator's 20 Hz zero and inside the band where the loop still has gain, so
  that the notch the paper adds is needed.  The belt's modal damping is 2 %.
* **Friction** (at the screw): Coulomb 0.060 N m, static 0.100 N m (19 N and
  31 N at the upper base), Stribeck velocity 4 rad/s (13 mm/s), viscous
  1.5e-3 N m s/rad in the positive direction; 0.045 N m, 0.075 N m and
  1.2e-3 N m s/rad in the negative one -- the asymmetry of the paper's Fig. 6.
  The levels are those of a preloaded 16 mm ball screw on two guides; they are
  of the order of the inertial force of the tests (7.5 kg at 4 m/s^2 = 30 N),
  which is why the paper needs its friction compensation.
* **Signal conditioning** of the accelerometers: a 0.2 Hz first-order high-pass
  (AC coupling) and a 2nd-order 60 Hz Butterworth anti-alias low-pass.
* **Controller**: pole 2 Hz, zero 20 Hz (the paper's), notch at the belt
  frequency, sampled at 1 kHz, 16-bit converters; the regulator gain is not in
  the paper: it is the one at which the virtual platform attenuates test 3's
  5 Hz by 4, the paper's result (``vibration.PAPER_MU``).
"""
from __future__ import annotations

from rigtools.physics.axis import AxisParameters
from rigtools.physics.pneumatic import ADIABATIC_EXPONENT, GRAVITY, PneumaticBalance, design_balance

__all__ = ["LIMITS", "AXES", "axis", "balance", "parameter_table", "SAMPLE_RATE_HZ", "GRAVITY",
           "ENCODER_COUNTS_PER_REV", "BALANCE_BORE_M", "BALANCE_CYLINDERS", "BALANCE_DEAD_LENGTH_M"]

SAMPLE_RATE_HZ = 1000.0
#: The motor encoders: 10000 counts a revolution (2500 lines, x4), 2 um of travel a count.
ENCODER_COUNTS_PER_REV = 10000

#: The pneumatic gravity balance of z (Chapter 9, :mod:`rigtools.physics.pneumatic`): two
#: cylinders of 32 mm bore with 10 mm of dead gas length each, on a tank sized for the
#: balance stiffness of ``AXES["z"]``.
BALANCE_BORE_M = 0.032
BALANCE_CYLINDERS = 2
BALANCE_DEAD_LENGTH_M = 0.010

#: The paper's stated limits (Section VI), as printed and as the book reads them.
LIMITS = {
    "upper base": ("4 m x 4 m", "0.4 m x 0.4 m"),
    "maximum stroke": ("200 mm", "200 mm (+-100 mm)"),
    "maximum force, horizontal": ("500 N", "500 N"),
    "maximum force, vertical": ("600 kN", "600 N"),
    "maximum acceleration, horizontal": ("45 m/s^2", "45 m/s^2"),
    "maximum acceleration, vertical": ("50 m/s^2", "50 m/s^2"),
    "frequency range": ("0-10 Hz", "0-10 Hz"),
}

AXES = {
    "x": AxisParameters("x", moving_mass_kg=7.5, belt_frequency_Hz=48.0),
    "y": AxisParameters("y", moving_mass_kg=7.5, belt_frequency_Hz=45.0),
    "z": AxisParameters("z", moving_mass_kg=8.0, belt_frequency_Hz=52.0, force_max_N=600.0,
                        balance_stiffness_N_per_m=400.0),
}


def axis(name: str) -> AxisParameters:
    """The parameters of one axis of the platform.

    Parameters
    ----------
    name : str
        ``'x'``, ``'y'`` or ``'z'``.

    Returns
    -------
    AxisParameters
    """
    try:
        return AXES[name]
    except KeyError:
        raise ValueError(f"axis: unknown axis {name!r}; the platform has 'x', 'y' and 'z'") from None


def balance(name: str = "z", n: float = ADIABATIC_EXPONENT) -> PneumaticBalance:
    """The pneumatic gravity balance of axis ``name``, sized with the book's cylinders.

    :func:`rigtools.physics.pneumatic.design_balance` with ``BALANCE_BORE_M``,
    ``BALANCE_CYLINDERS`` and ``BALANCE_DEAD_LENGTH_M``.

    Parameters
    ----------
    name : str
        The axis (only ``'z'`` carries its weight on a balance).
    n : float
        The polytropic exponent the tank is sized with.

    Returns
    -------
    PneumaticBalance
    """
    return design_balance(axis(name), BALANCE_BORE_M, BALANCE_CYLINDERS, BALANCE_DEAD_LENGTH_M, n)


def parameter_table() -> list[tuple[str, str, str, str]]:
    """The platform's parameter set as printable rows.

    Returns
    -------
    list of tuple of str
        ``(quantity with unit, x, y, z)`` rows, rounded for printing.
    """
    rows = []

    def row(label, fn, fmt):
        rows.append((label,) + tuple(fmt.format(fn(AXES[a])) for a in "xyz"))

    row("moving mass [kg]", lambda p: p.moving_mass_kg, "{:.1f}")
    row("screw lead [mm]", lambda p: 1e3 * p.lead_m, "{:.0f}")
    row("J* on screw [1e-5 kg m^2]", lambda p: 1e5 * p.J_star_kgm2, "{:.2f}")
    row("J_m* on motor [1e-5 kg m^2]", lambda p: 1e5 * p.J_motor_star_kgm2, "{:.2f}")
    row("effective mass [kg]", lambda p: p.effective_mass_kg, "{:.2f}")
    row("belt frequency [Hz]", lambda p: p.belt_frequency_Hz, "{:.0f}")
    row("belt stiffness k_t [N m/rad]", lambda p: p.k_belt_Nm_per_rad, "{:.1f}")
    row("viscous c [1e-3 N m s/rad]", lambda p: 1e3 * p.c_Nms, "{:.2f}")
    row("max force [N]", lambda p: p.force_max_N, "{:.0f}")
    row("max torque [N m]", lambda p: p.torque_max_Nm, "{:.2f}")
    row("max acceleration [m/s^2]", lambda p: p.acceleration_max_m_per_s2, "{:.1f}")
    row("stroke [mm]", lambda p: 2e3 * p.stroke_m, "{:.0f}")
    return rows
