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

import math
from dataclasses import dataclass, field, replace

__all__ = ["Friction", "AxisParameters", "LIMITS", "AXES", "axis", "parameter_table",
           "SAMPLE_RATE_HZ", "GRAVITY", "ENCODER_COUNTS_PER_REV", "BALANCE_BORE_M", "BALANCE_CYLINDERS", "BALANCE_DEAD_LENGTH_M"]

GRAVITY = 9.81
SAMPLE_RATE_HZ = 1000.0
#: The motor encoders: 10000 counts a revolution (2500 lines, x4), 2 um of travel a count.
ENCODER_COUNTS_PER_REV = 10000

#: The pneumatic gravity balance of z (Chapter 9, :mod:`rigtools.platform.pneumatic`): two
#: cylinders of 32 mm bore with 10 mm of dead gas length each, on a tank sized for the
#: balance stiffness of ``AXES["z"]``.
BALANCE_BORE_M = 0.032
BALANCE_CYLINDERS = 2
BALANCE_DEAD_LENGTH_M = 0.010


@dataclass(frozen=True)
class Friction:
    """Direction-dependent Stribeck friction at the screw, in N m against rad/s.

    T_f(v) = sign(v) [Tc + (Ts - Tc) exp(-(|v|/vs)^2)] + c v, with the positive
    parameters for v > 0 and the negative ones for v < 0.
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


@dataclass(frozen=True)
class AxisParameters:
    """One axis: the two-inertia model of eq. (5) and its limits.

    Rotations are of the ball screw (theta) and of the motor (theta_m); the
    screw converts theta to the upper base's travel x = r theta relative to the
    lower base, r = lead / 2 pi.
    """

    name: str
    moving_mass_kg: float
    lead_m: float = 0.020
    J_screw_kgm2: float = 2.0e-5     # screw 16 mm x 0.45 m with its pulley
    J_motor_kgm2: float = 1.5e-5     # 400 W rotor with its pulley
    belt_frequency_Hz: float = 48.0  # prevalent hammer-test frequency
    belt_damping: float = 0.02       # its modal damping ratio
    c_Nms: float = 1.35e-3           # mean viscous coefficient at the screw (Fig. 5)
    force_max_N: float = 500.0
    stroke_m: float = 0.100          # +- from centre
    friction: Friction = field(default_factory=Friction)
    balance_stiffness_N_per_m: float = 0.0  # pneumatic gravity balance (z)

    @property
    def r_m_per_rad(self) -> float:
        return self.lead_m / (2 * math.pi)

    @property
    def J_star_kgm2(self) -> float:
        """Total inertia reflected on the screw axis, J_i* of (5)."""
        return self.J_screw_kgm2 + self.moving_mass_kg * self.r_m_per_rad ** 2

    @property
    def J_motor_star_kgm2(self) -> float:
        """Total inertia reflected on the motor axis, J_im* of (5) (1:1 belt)."""
        return self.J_motor_kgm2

    @property
    def J_total_kgm2(self) -> float:
        return self.J_star_kgm2 + self.J_motor_star_kgm2

    @property
    def effective_mass_kg(self) -> float:
        return self.J_total_kgm2 / self.r_m_per_rad ** 2

    @property
    def k_belt_Nm_per_rad(self) -> float:
        """Torsional belt stiffness k_t that puts the free-free mode at belt_frequency_Hz."""
        w = 2 * math.pi * self.belt_frequency_Hz
        return w ** 2 / (1 / self.J_star_kgm2 + 1 / self.J_motor_star_kgm2)

    @property
    def c_belt_Nms_per_rad(self) -> float:
        """Belt damping giving the modal damping ratio belt_damping."""
        w = 2 * math.pi * self.belt_frequency_Hz
        j_red = 1 / (1 / self.J_star_kgm2 + 1 / self.J_motor_star_kgm2)
        return 2 * self.belt_damping * w * j_red

    @property
    def torque_max_Nm(self) -> float:
        return self.force_max_N * self.r_m_per_rad

    @property
    def acceleration_max_m_per_s2(self) -> float:
        return self.force_max_N / self.effective_mass_kg

    def with_(self, **changes) -> "AxisParameters":
        return replace(self, **changes)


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
    """The parameters of axis ``name`` ('x', 'y' or 'z')."""
    try:
        return AXES[name]
    except KeyError:
        raise ValueError(f"axis: unknown axis {name!r}; the platform has 'x', 'y' and 'z'") from None


def parameter_table() -> list[tuple[str, str, str, str]]:
    """(quantity, x, y, z) rows with units, rounded for printing."""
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
