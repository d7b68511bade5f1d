"""The 2-DOF torsional model of one axis (paper eq. 1-10) in state space.

One axis is a ball screw (rotation theta, inertia J*, which includes the moving
mass reflected through the lead, M r^2) driven through a belt (torsional
stiffness k_t) by a motor (theta_m, J_m*).  Eq. (8),

    M_i Theta'' + C_i Theta' + K_i Theta = F_i,   Theta = [theta, theta_m],
    M_i = diag(J*, J_m*),  K_i = k_t [[1, -1], [-1, 1]],  F_i = [T_d, T_m],

with the viscous coefficient c of the screw (Fig. 5) in C_i and, added here
because the paper's C_i has none and a real belt is damped, the belt's own
damping c_b in the same pattern as K_i.  The state of eq. (10) is
v = [theta', theta_m', theta, theta_m].

The lower base's acceleration a_b enters as the disturbance torque on the
screw, T_d = -M r a_b: the moving mass is carried by the screw, and its
inertial force in the lower base's frame is -M a_b.  The upper base's travel
relative to the lower base is x = r theta, its absolute acceleration
a_top = a_b + r theta''.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import control as ct
import numpy as np
from scipy import signal

from rigtools.physics.friction import Friction

__all__ = ["AxisParameters", "matrices", "axis_state_space", "base_excited_plant", "rigid_plant", "belt_modes",
           "open_loop_transmissibility", "screw_over_motor", "screw_over_motor_filter"]

#: Up to this share of the Nyquist frequency the Tustin discretisation of
#: :func:`screw_over_motor_filter` is prewarped at the filter's pole.
PREWARP_LIMIT = 0.95


@dataclass(frozen=True)
class AxisParameters:
    """One axis: the two-inertia model of eq. (5) and its limits.

    Rotations are of the ball screw (theta) and of the motor (theta_m); the
    screw converts theta to the upper base's travel x = r theta relative to the
    lower base, r = lead / 2 pi.  The platform's three axes are
    :data:`rigtools.rigs.platform.AXES`.

    Parameters
    ----------
    name : str
        The axis's name (``"x"``).
    moving_mass_kg : float
        The mass the screw carries (upper base, carriages).
    lead_m : float
        The screw's lead per revolution.
    J_screw_kgm2, J_motor_kgm2 : float
        Inertias of the screw with its pulley and of the motor's rotor with its pulley.
    belt_frequency_Hz : float
        The free-free belt mode (motor torque-free); it sets the belt stiffness.
    belt_damping : float
        The belt mode's damping ratio.
    c_Nms : float
        The viscous coefficient at the screw [N m s/rad].
    force_max_N : float
        The largest force of the drive at the upper base.
    stroke_m : float
        The travel either side of the centre.
    friction : Friction
        The friction at the screw (:class:`rigtools.physics.friction.Friction`).
    balance_stiffness_N_per_m : float
        The residual stiffness of a pneumatic gravity balance (z), 0 if none.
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
        """The screw's travel per radian, lead / 2 pi."""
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
        """The whole inertia on the screw axis, J* + J_m*."""
        return self.J_star_kgm2 + self.J_motor_star_kgm2

    @property
    def effective_mass_kg(self) -> float:
        """The whole inertia as a mass at the upper base, J_tot / r^2."""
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
        """The largest motor torque, F_max r."""
        return self.force_max_N * self.r_m_per_rad

    @property
    def acceleration_max_m_per_s2(self) -> float:
        """The largest acceleration of the upper base, F_max / m_eff."""
        return self.force_max_N / self.effective_mass_kg

    def with_(self, **changes) -> "AxisParameters":
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            Field names and their new values.

        Returns
        -------
        AxisParameters
        """
        return replace(self, **changes)


def matrices(p: AxisParameters):
    """M_i, C_i, K_i of eq. (5) for axis ``p`` (C_i with the belt damping).

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    M, C, K : ndarray
        2 x 2 inertia, damping and stiffness matrices on ``[theta, theta_m]``.
    """
    M = np.diag([p.J_star_kgm2, p.J_motor_star_kgm2])
    cb, k = p.c_belt_Nms_per_rad, p.k_belt_Nm_per_rad
    C = np.array([[p.c_Nms + cb, -cb], [-cb, cb]])
    K = np.array([[k, -k], [-k, k]])
    return M, C, K


def axis_state_space(p: AxisParameters) -> ct.StateSpace:
    """Eq. (10) in state space.

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    control.StateSpace
        Inputs [T_m, T_d] (N m), states [theta', theta_m', theta, theta_m], outputs
        [theta (rad), theta_m (rad), theta' (rad/s), theta'' (rad/s^2)].
    """
    M, C, K = matrices(p)
    Mi = np.linalg.inv(M)
    A = np.block([[-Mi @ C, -Mi @ K], [np.eye(2), np.zeros((2, 2))]])
    B = np.array([[0.0, 1.0], [1.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    B[:2] = Mi @ np.array([[0.0, 1.0], [1.0, 0.0]])
    Cy = np.vstack([[0, 0, 1, 0], [0, 0, 0, 1], [1, 0, 0, 0], A[0]])
    D = np.vstack([[0, 0], [0, 0], [0, 0], B[0]])
    return ct.ss(A, B, Cy, D, inputs=["T_m", "T_d"], outputs=["theta", "theta_m", "omega", "alpha"],
                 states=["omega", "omega_m", "theta", "theta_m"], name=f"axis_{p.name}")


def base_excited_plant(p: AxisParameters) -> ct.StateSpace:
    """The axis between its lower and upper base, with the balance of z as a spring if any.

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    control.StateSpace
        Inputs [T_m (N m), a_b (m/s^2)], outputs [a_top (m/s^2), x (m, relative travel),
        v (m/s, relative), and the same travel and speed read at the motor (its encoder),
        x_m = r theta_m and v_m].
    """
    r = p.r_m_per_rad
    sys = axis_state_space(p)
    A, B, C, D = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
    if p.balance_stiffness_N_per_m:
        # spring force -k_pn x on the mass -> torque -k_pn r^2 theta on the screw
        kpn = p.balance_stiffness_N_per_m * r ** 2
        A = A.copy()
        A[0, 2] -= kpn / p.J_star_kgm2
    Bm, Bd = B[:, [0]], B[:, [1]]
    Bab = -p.moving_mass_kg * r * Bd          # T_d = -M r a_b
    Bn = np.hstack([Bm, Bab])
    a_row = np.concatenate([r * A[0], [r * Bn[0, 0], r * Bn[0, 1] + 1.0]])
    Cn = np.vstack([a_row[:4], [0, 0, r, 0], [r, 0, 0, 0], [0, 0, 0, r], [0, r, 0, 0]])
    Dn = np.vstack([a_row[4:], [0, 0], [0, 0], [0, 0], [0, 0]])
    return ct.ss(A, Bn, Cn, Dn, inputs=["T_m", "a_b"], outputs=["a_top", "x", "v", "x_m", "v_m"],
                 states=["omega", "omega_m", "theta", "theta_m"], name=f"platform_{p.name}")


def rigid_plant(p: AxisParameters) -> ct.StateSpace:
    """The belt taken as rigid: one inertia J* + J_m* on the screw.

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    control.StateSpace
        The inputs and outputs of :func:`base_excited_plant`.
    """
    r, J = p.r_m_per_rad, p.J_total_kgm2
    c = p.c_Nms
    kpn = p.balance_stiffness_N_per_m * r ** 2
    A = np.array([[-c / J, -kpn / J], [1.0, 0.0]])
    B = np.array([[1 / J, -p.moving_mass_kg * r / J], [0.0, 0.0]])
    C = np.vstack([r * A[0], [0, r], [r, 0], [0, r], [r, 0]])
    D = np.vstack([r * B[0] + np.array([0.0, 1.0]), [0, 0], [0, 0], [0, 0], [0, 0]])
    return ct.ss(A, B, C, D, inputs=["T_m", "a_b"], outputs=["a_top", "x", "v", "x_m", "v_m"],
                 states=["omega", "theta"], name=f"rigid_{p.name}")


def belt_modes(p: AxisParameters) -> dict[str, float]:
    """Natural frequencies of the belt.

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    dict
        ``free_Hz``: the free-free belt mode (motor torque-free); ``antiresonance_Hz``: its
        anti-resonance seen at the screw (motor side alone on the belt); ``locked_motor_Hz``:
        the locked-motor mode (screw side alone on the belt).
    """
    k = p.k_belt_Nm_per_rad
    Js, Jm = p.J_star_kgm2, p.J_motor_star_kgm2
    tau = 2 * math.pi
    return {"free_Hz": math.sqrt(k * (1 / Js + 1 / Jm)) / tau,
            "antiresonance_Hz": math.sqrt(k / Jm) / tau,
            "locked_motor_Hz": math.sqrt(k / Js) / tau}


def open_loop_transmissibility(p: AxisParameters) -> ct.TransferFunction:
    """The open-loop transmissibility a_top / a_b with the motor torque-free (drive disabled).

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    control.TransferFunction
    """
    return ct.tf(base_excited_plant(p)[0, 1])


def screw_over_motor(free_Hz: float, screw_ratio: float, zeta: float, c_per_M: float = 0.0):
    """G(s) = x / x_m: the screw side's travel over the motor's, eq. (8) seen from the motor.

    With the axis's whole inertia as a mass M at the upper base, the screw side (screw and moving
    mass) a share rho of it, the belt's stiffness k = w0^2 rho (1 - rho) M for the free-free mode
    w0, its damping c_b = 2 zeta w0 rho (1 - rho) M and the viscous coefficient c on the screw side,

        G(s) = (c_b s + k) / (rho M s^2 + (c + c_b) s + k),

    whose pole sqrt(k / (rho M)) = w0 sqrt(1 - rho) is the locked-motor mode of :func:`belt_modes`.
    Coefficients are per unit of M.

    Parameters
    ----------
    free_Hz : float
        The free-free belt mode.
    screw_ratio : float
        rho, the screw side's share of the inertia (0 < rho < 1).
    zeta : float
        The belt mode's damping ratio.
    c_per_M : float
        The viscous coefficient over the whole mass [1/s].

    Returns
    -------
    num, den : ndarray
        G's numerator and denominator in descending powers of s.
    """
    if not (free_Hz > 0 and 0 < screw_ratio < 1 and zeta >= 0):
        raise ValueError(f"screw_over_motor: need free_Hz > 0, 0 < screw_ratio < 1 and zeta >= 0, got "
                         f"{free_Hz!r}, {screw_ratio!r}, {zeta!r}")
    w0 = 2 * math.pi * free_Hz
    rho = screw_ratio
    k = w0 ** 2 * rho * (1.0 - rho)
    cb = 2.0 * zeta * w0 * rho * (1.0 - rho)
    return np.array([cb, k]), np.array([rho, c_per_M + cb, k])


def screw_over_motor_filter(free_Hz: float, screw_ratio: float, zeta: float, c_per_M: float, fs: float):
    """G(z): :func:`screw_over_motor` by Tustin, prewarped at G's pole (:func:`scipy.signal.bilinear`).

    Parameters
    ----------
    free_Hz, screw_ratio, zeta, c_per_M : float
        As :func:`screw_over_motor`.
    fs : float
        The sample rate [Hz].

    Returns
    -------
    b, a : ndarray
        The filter for :func:`scipy.signal.lfilter`.
    """
    num, den = screw_over_motor(free_Hz, screw_ratio, zeta, c_per_M)
    wl = math.sqrt(num[1] / den[0])
    K = wl / math.tan(wl / (2 * fs)) if wl < PREWARP_LIMIT * math.pi * fs else 2 * fs
    return signal.bilinear(num, den, fs=K / 2)
