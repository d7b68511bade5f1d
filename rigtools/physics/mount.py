"""The linear mount: a payload on four springs and a roll damper, excited through its base.

The gimbal hangs from the helicopter (here: from the shaker table) in a mount of
four springs of total stiffness ``k`` and a roll damper (thesis abstract and
Section 1.2).  With the payload of mass ``m`` moving ``x`` and the base ``y``,
the relative motion ``z = x - y`` obeys

    z'' + 2 zeta w_n z' + w_n^2 z + k3 z^3 + mu sign(z') = -y''            (M1)

per unit payload mass, with ``w_n^2 = k / m``, ``2 zeta w_n = c / m`` (a
viscous part: the dashpot, the air and the springs' own losses), ``k3`` a
cubic stiffening of the springs and ``mu = F / m`` the dry friction of the
roll damper.  The accelerometers read the base, ``y''``, and the top of the
mount, ``x''``; the record holds their amplitudes at the shaker's frequency.

Linear mount (``k3 = mu = 0``): the transmissibility from base to top
acceleration is the base-excitation transfer function

    T(s) = (2 zeta w_n s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2),
    |T| = sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2)),  r = f / f_n.   (M2)

Nonlinear mount, first harmonic (describing function, harmonic balance): with
``z = Z sin(w t + phi)`` the friction's fundamental is that of a dashpot of
``c_eq / m = 4 mu / (pi w Z)`` and the cubic spring's that of a spring of
``w_n^2 + (3/4) k3 Z^2``, so

    Z^2 (w_n^2 + (3/4) k3 Z^2 - w^2)^2 + (2 zeta w_n w Z + 4 mu / pi)^2 = A^2  (M3)

for a base acceleration amplitude ``A``.  Without a positive root the mount
sticks: the payload rides with the base and ``|T| = 1`` (the describing
function puts the bound at ``A = 4 mu / pi``; exactly, the payload cannot
stick above ``A = mu``).  The top amplitude is
``|x''| = sqrt(kappa^2 Z^2 + (2 zeta w_n w Z + 4 mu / pi)^2)`` with
``kappa = w_n^2 + (3/4) k3 Z^2``.

A second mode: a mass ``m2 = rho m`` (the camera ball on its own isolators, a
rocking mode seen along the vertical) hangs on the top plate through a spring
and damper of natural frequency ``f2`` and damping ratio ``zeta2``.  It makes
the payload's dynamic mass ``m D(jw)``,
``D = (1 - rho) + rho (w2^2 + 2j zeta2 w2 w) / (w2^2 - w^2 + 2j zeta2 w2 w)``,
so that ``w^2`` in (M2)/(M3) becomes ``w^2 D``; ``f_n`` and ``zeta`` keep
their meaning for the whole payload on the springs (``D -> 1`` as ``f2 -> inf``).

(M1)-(M3) number this module's equations; the thesis's Chapter 9 survives only as
headings, and the book's chapter "The linear mount" derives them as mount-eom,
mount-transmissibility and mount-hb.  SI inside; frequencies in Hz at the edges, as
the record has them.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from rigtools.physics.friction import stick_rule

__all__ = [
    "G",
    "LinearMount",
    "RollDamperMount",
    "MountResponse",
    "transmissibility",
    "transmissibility_db",
    "dynamic_mass_ratio",
    "harmonic_balance",
    "equivalent_damping_ratio",
    "backbone_frequency",
    "stick_level",
    "smooth_friction",
    "restoring_acceleration",
    "second_mode_acceleration",
]

#: Standard gravity, m/s^2.
G = 9.80665


def _positive(value, name):
    value = float(value)
    if not (np.isfinite(value) and value > 0):
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return value


@dataclass(frozen=True)
class LinearMount:
    """A payload of ``mass_kg`` on springs and a dashpot: natural frequency ``fn_Hz``, damping ``zeta``.

    ``stiffness_N_per_m`` and ``damping_Ns_per_m`` are the totals of the four springs
    and the damper; ``static_deflection_m`` is ``g / w_n^2``.  The book's mount is
    :data:`rigtools.rigs.mount.BOOK_MOUNT`.

    Parameters
    ----------
    fn_Hz : float
        Natural frequency of the payload on the springs, Hz (positive).
    zeta : float
        Damping ratio of the viscous part (non-negative).
    mass_kg : float
        The payload's mass, kg (positive).
    """

    fn_Hz: float = 8.0
    zeta: float = 0.05
    mass_kg: float = 20.0

    def __post_init__(self):
        _positive(self.fn_Hz, "fn_Hz")
        _positive(self.mass_kg, "mass_kg")
        if not (np.isfinite(self.zeta) and self.zeta >= 0):
            raise ValueError(f"zeta must be a non-negative number, got {self.zeta!r}")

    @property
    def omega_n(self) -> float:
        """Natural frequency in rad/s."""
        return 2 * np.pi * self.fn_Hz

    @property
    def stiffness_N_per_m(self) -> float:
        """Total stiffness of the springs, ``m w_n^2``, N/m."""
        return self.mass_kg * self.omega_n**2

    @property
    def damping_Ns_per_m(self) -> float:
        """Viscous damping coefficient, ``2 zeta w_n m``, N s/m."""
        return 2 * self.zeta * self.omega_n * self.mass_kg

    @property
    def static_deflection_m(self) -> float:
        """Deflection of the springs under the payload's weight, ``g / w_n^2``, m."""
        return G / self.omega_n**2

    def transfer_function(self) -> ct.TransferFunction:
        """Base to top acceleration, ``T(s)`` of (M2), as a python-control transfer function.

        Returns
        -------
        control.TransferFunction
            ``(2 zeta w_n s + w_n^2) / (s^2 + 2 zeta w_n s + w_n^2)``, input ``base``, output ``top``.
        """
        wn = self.omega_n
        return ct.tf([2 * self.zeta * wn, wn**2], [1.0, 2 * self.zeta * wn, wn**2],
                     name="mount", inputs="base", outputs="top")

    def transmissibility(self, f_Hz):
        """|T| of (M2) at the frequencies ``f_Hz``.

        Parameters
        ----------
        f_Hz : array_like
            Frequencies, Hz (positive).

        Returns
        -------
        ndarray
        """
        return transmissibility(f_Hz, self.fn_Hz, self.zeta)


@dataclass(frozen=True)
class RollDamperMount(LinearMount):
    """A linear mount whose damper is a roll damper: dry friction ``mu_m_per_s2`` = F / m on top of ``zeta``.

    Parameters
    ----------
    fn_Hz, zeta, mass_kg : float
        As :class:`LinearMount`.
    mu_m_per_s2 : float
        The roll damper's friction force per payload mass, m/s^2 (non-negative).
    """

    mu_m_per_s2: float = 0.4

    def __post_init__(self):
        super().__post_init__()
        if not (np.isfinite(self.mu_m_per_s2) and self.mu_m_per_s2 >= 0):
            raise ValueError(f"mu_m_per_s2 must be a non-negative number, got {self.mu_m_per_s2!r}")

    @property
    def friction_force_N(self) -> float:
        """The roll damper's friction force, ``mu m``, N."""
        return self.mu_m_per_s2 * self.mass_kg

    def response(self, f_Hz, base_m_per_s2) -> "MountResponse":
        """First-harmonic response (M3) at base acceleration amplitudes ``base_m_per_s2``.

        Parameters
        ----------
        f_Hz, base_m_per_s2 : array_like
            Frequencies, Hz, and base acceleration amplitudes, m/s^2 (broadcast).

        Returns
        -------
        MountResponse
        """
        return harmonic_balance(f_Hz, base_m_per_s2, self.fn_Hz, self.zeta, mu_m_per_s2=self.mu_m_per_s2)


def _frequencies(f_Hz, name="f_Hz"):
    f = np.asarray(f_Hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError(f"{name} must be positive and finite")
    return f


def transmissibility(f_Hz, fn_Hz, zeta):
    """Transmissibility |T| of the linear base-excited spring-damper, eq. (M2).

    ``zeta`` enters squared, so a negative value gives the same |T| (an iterate of an
    unconstrained fit may wander there).

    Parameters
    ----------
    f_Hz : array_like
        Frequencies, Hz (positive).
    fn_Hz : float
        Natural frequency, Hz (positive).
    zeta : float
        Damping ratio.

    Returns
    -------
    ndarray
        ``sqrt((1 + (2 zeta r)^2) / ((1 - r^2)^2 + (2 zeta r)^2))``, ``r = f / f_n``.
    """
    f = _frequencies(f_Hz)
    r = f / _positive(fn_Hz, "fn_Hz")
    two_zr = 2.0 * float(zeta) * r
    return np.sqrt((1.0 + two_zr**2) / ((1.0 - r * r) ** 2 + two_zr**2))


def transmissibility_db(f_Hz, fn_Hz, zeta):
    """``20 log10 |T|`` of (M2), dB.

    Parameters
    ----------
    f_Hz, fn_Hz, zeta
        As :func:`transmissibility`.

    Returns
    -------
    ndarray
    """
    return 20.0 * np.log10(transmissibility(f_Hz, fn_Hz, zeta))


def dynamic_mass_ratio(f_Hz, f2_Hz, mass_ratio, zeta2):
    """``D(jw)``: the payload's dynamic mass over its static mass with a second mode (complex).

    ``mass_ratio`` is ``m2 / m`` of the mass on the second mode's spring, ``f2_Hz`` the
    natural frequency of that mass on its spring with the top plate held still.

    Parameters
    ----------
    f_Hz : array_like
        Frequencies, Hz (positive).
    f2_Hz : float
        The second mode's natural frequency, Hz (positive).
    mass_ratio : float
        ``rho = m2 / m``, in [0, 1).
    zeta2 : float
        The second mode's damping ratio.

    Returns
    -------
    ndarray of complex
        ``D = (1 - rho) + rho (w2^2 + 2j zeta2 w2 w) / (w2^2 - w^2 + 2j zeta2 w2 w)``.
    """
    w = 2 * np.pi * _frequencies(f_Hz)
    w2 = 2 * np.pi * _positive(f2_Hz, "f2_Hz")
    rho = float(mass_ratio)
    if not 0 <= rho < 1:
        raise ValueError(f"mass_ratio must lie in [0, 1), got {mass_ratio!r}")
    num = w2**2 + 2j * zeta2 * w2 * w
    return (1.0 - rho) + rho * num / (num - w * w)


@dataclass(frozen=True)
class MountResponse:
    """First-harmonic steady state of the mount at each (frequency, base level).

    Attributes
    ----------
    relative_m : ndarray
        Amplitude Z of the relative motion z = x - y, m (0 where stuck).
    transmissibility : ndarray
        Top over base acceleration amplitude.
    stuck : ndarray of bool
        True where (M3) has no positive root: the payload rides with the base.
    """

    relative_m: np.ndarray
    transmissibility: np.ndarray
    stuck: np.ndarray


def _largest_positive_root(coeffs):
    """Largest real positive root of each row of polynomial coefficients (highest first); nan if none."""
    c = np.asarray(coeffs, dtype=float)
    lead = c[:, 0:1]
    norm = c[:, 1:] / lead
    deg = norm.shape[1]
    comp = np.zeros((c.shape[0], deg, deg))
    comp[:, 0, :] = -norm
    comp[:, np.arange(1, deg), np.arange(deg - 1)] = 1.0
    roots = np.linalg.eigvals(comp)
    real = np.abs(roots.imag) <= 1e-6 * np.maximum(np.abs(roots), 1e-12)
    candidates = np.where(real & (roots.real > 0), roots.real, -np.inf)
    best = candidates.max(axis=1)
    return np.where(np.isfinite(best), best, np.nan)


def harmonic_balance(f_Hz, base_m_per_s2, fn_Hz, zeta, mu_m_per_s2=0.0, k3_per_m2s2=0.0,
                     second_mode=None) -> MountResponse:
    """First-harmonic response of the mount (M1) to base acceleration amplitudes, eq. (M3).

    Parameters
    ----------
    f_Hz, base_m_per_s2 : array_like
        Excitation frequency, Hz, and base acceleration amplitude, m/s^2 (broadcast).
    fn_Hz, zeta : float
        The linear mount (M2).
    mu_m_per_s2 : float
        Dry friction of the roll damper per payload mass (>= 0).
    k3_per_m2s2 : float
        Cubic stiffness per payload mass (>= 0, stiffening).
    second_mode : tuple, optional
        ``(f2_Hz, mass_ratio, zeta2)``, see :func:`dynamic_mass_ratio`.

    Returns
    -------
    MountResponse
        Of the broadcast shape of ``f_Hz`` and ``base_m_per_s2``.

    Notes
    -----
    The mount sticks where the stick rule (:func:`rigtools.physics.friction.stick_rule`)
    holds at the fundamental: the base's demand ``|D| A`` against the friction's first
    harmonic ``4 mu / pi``; then (M3) has no positive root.
    With stiffening, (M3) can have three positive roots near resonance (the jump of a
    hardening spring).  The largest is returned: the branch a slow upward sweep
    follows, the protocol of the book's mount experiment.
    """
    f, a = np.broadcast_arrays(_frequencies(f_Hz), np.asarray(base_m_per_s2, dtype=float))
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        raise ValueError("base_m_per_s2 must be positive and finite")
    mu, k3 = float(mu_m_per_s2), float(k3_per_m2s2)
    if mu < 0 or k3 < 0:
        raise ValueError("mu_m_per_s2 and k3_per_m2s2 must be non-negative")
    w = 2 * np.pi * f.ravel()
    amp = a.ravel()
    wn = 2 * np.pi * _positive(fn_Hz, "fn_Hz")
    if second_mode is None:
        d = np.ones_like(w, dtype=complex)
    else:
        d = dynamic_mass_ratio(f.ravel(), *second_mode)
    alpha = wn**2 - w * w * d.real
    e = 2 * zeta * wn * w - w * w * d.imag
    q = 4.0 * mu / np.pi
    beta = 0.75 * k3
    da = np.abs(d) * amp
    # the describing function's stick rule: the friction's fundamental holds the base's demand
    holds, _ = stick_rule(da, q)
    lin2 = alpha**2 + e**2
    if beta == 0.0:
        disc = lin2 * da**2 - alpha**2 * q * q
        z = (-e * q + np.sqrt(np.maximum(disc, 0.0))) / lin2
        z = np.where(holds, 0.0, z)
    else:
        # scale Z by the linear amplitude s so that the companion matrix is well conditioned
        s = da / np.sqrt(lin2)
        coeffs = np.column_stack([
            beta**2 * s**4 / lin2, np.zeros_like(s), 2 * alpha * beta * s**2 / lin2, np.zeros_like(s),
            np.ones_like(s), 2 * e * q / (np.sqrt(lin2) * da), (q * q - da**2) / da**2])
        v = _largest_positive_root(coeffs)
        z = np.where(np.isnan(v), 0.0, v * s)
        # one Newton step on (M3) itself polishes the eigenvalue to full precision
        kap = alpha + beta * z * z
        p = z * z * kap**2 + (e * z + q) ** 2 - da**2
        dp = 2 * z * kap**2 + 4 * beta * z**3 * kap + 2 * e * (e * z + q)
        z = np.where(z > 0, z - p / np.where(dp != 0, dp, 1.0), 0.0)
        z = np.maximum(z, 0.0)
    stuck = holds | (z <= 0.0)
    kappa = wn**2 + beta * z * z
    top = np.sqrt((kappa * z) ** 2 + (2 * zeta * wn * w * z + q) ** 2) / np.abs(d)
    t = np.where(stuck, 1.0, top / amp)
    shape = f.shape
    return MountResponse(z.reshape(shape), t.reshape(shape), stuck.reshape(shape))


def equivalent_damping_ratio(f_Hz, relative_m, fn_Hz, zeta, mu_m_per_s2):
    """Damping ratio of the dashpot equivalent to viscous plus dry friction at amplitude Z.

    ``zeta_eq = zeta + c_eq / (2 m w_n)`` with ``c_eq / m = 4 mu / (pi w Z)``, the
    describing function of Coulomb friction: it falls as the amplitude grows.

    Parameters
    ----------
    f_Hz : array_like
        Frequencies, Hz.
    relative_m : array_like
        Amplitudes Z of the relative motion, m.
    fn_Hz, zeta : float
        The linear mount.
    mu_m_per_s2 : float
        Dry friction per payload mass, m/s^2.

    Returns
    -------
    ndarray
        ``zeta_eq`` (infinite where Z = 0).
    """
    w = 2 * np.pi * _frequencies(f_Hz)
    z = np.asarray(relative_m, dtype=float)
    wn = 2 * np.pi * _positive(fn_Hz, "fn_Hz")
    with np.errstate(divide="ignore"):
        return zeta + 4.0 * mu_m_per_s2 / (np.pi * w * z) / (2 * wn)


def backbone_frequency(relative_m, fn_Hz, k3_per_m2s2):
    """Free-vibration frequency of the stiffening mount at amplitude Z, Hz: ``f_n sqrt(1 + 3 k3 Z^2 / (4 w_n^2))``.

    Parameters
    ----------
    relative_m : array_like
        Amplitudes Z of the relative motion, m.
    fn_Hz : float
        Natural frequency at small amplitude, Hz.
    k3_per_m2s2 : float
        Cubic stiffness per payload mass, 1/(m^2 s^2).

    Returns
    -------
    ndarray
        The backbone's frequency, Hz.
    """
    wn = 2 * np.pi * _positive(fn_Hz, "fn_Hz")
    z = np.asarray(relative_m, dtype=float)
    return fn_Hz * np.sqrt(1.0 + 0.75 * k3_per_m2s2 * z * z / wn**2)


def stick_level(mu_m_per_s2):
    """Base acceleration amplitudes below which the roll damper sticks, m/s^2.

    The payload sticks for certain below ``mu`` (the base cannot drag it against the
    friction: the stick rule holds for a base acceleration up to the friction per unit
    mass) and, by the describing function, below ``4 mu / pi``; in between it sticks
    and slips.

    Parameters
    ----------
    mu_m_per_s2 : float
        Dry friction per payload mass, m/s^2.

    Returns
    -------
    exact, describing_function : float
        ``mu`` and ``4 mu / pi``, m/s^2.
    """
    mu = float(mu_m_per_s2)
    return mu, 4.0 * mu / np.pi


def smooth_friction(v_m_per_s, mu_m_per_s2, friction_velocity_m_per_s):
    """The roll damper's friction per payload mass, smoothed: ``mu tanh(v / v_s)``.

    The sign function of (M1) made continuous over speeds of the order of ``v_s``, so
    that an ODE solver can integrate it: the mount then sticks, creeps and slips as
    the integration decides, not as the describing function says.

    Parameters
    ----------
    v_m_per_s : array_like
        Relative speed ``z'`` of the payload over the base, m/s.
    mu_m_per_s2 : float
        Dry friction per payload mass, m/s^2.
    friction_velocity_m_per_s : float
        The smoothing speed ``v_s``, m/s (positive).

    Returns
    -------
    ndarray
        Friction acceleration, m/s^2, the sign of ``v``.
    """
    return mu_m_per_s2 * np.tanh(v_m_per_s / friction_velocity_m_per_s)


def restoring_acceleration(z_m, v_m_per_s, fn_Hz, zeta, k3_per_m2s2=0.0, mu_m_per_s2=0.0,
                           friction_velocity_m_per_s=5e-4):
    """The mount's force on the payload per unit mass, the left side of (M1) without ``z''``.

    ``F(z, z') = w_n^2 z + 2 zeta w_n z' + k3 z^3 + mu tanh(z' / v_s)``, with the
    friction of :func:`smooth_friction`; the payload's acceleration is ``-F`` (plus the
    second mode's reaction, :func:`second_mode_acceleration`).

    Parameters
    ----------
    z_m, v_m_per_s : array_like
        Relative displacement ``z = x - y``, m, and speed ``z'``, m/s.
    fn_Hz, zeta : float
        The linear mount.
    k3_per_m2s2 : float
        Cubic stiffness per payload mass, 1/(m^2 s^2).
    mu_m_per_s2 : float
        Dry friction per payload mass, m/s^2.
    friction_velocity_m_per_s : float
        The friction's smoothing speed, m/s.

    Returns
    -------
    ndarray
        ``F``, m/s^2.
    """
    wn = 2 * np.pi * fn_Hz
    return (wn * wn * z_m + 2 * zeta * wn * v_m_per_s + k3_per_m2s2 * z_m**3
            + smooth_friction(v_m_per_s, mu_m_per_s2, friction_velocity_m_per_s))


def second_mode_acceleration(w_m, u_m_per_s, f2_Hz, zeta2):
    """The second mode's spring and damper force per unit of its own mass: ``w2^2 w + 2 zeta2 w2 w'``.

    Parameters
    ----------
    w_m, u_m_per_s : array_like
        Displacement ``w = x2 - x1`` of the second mass over the top plate, m, and its speed, m/s.
    f2_Hz : float
        The second mode's natural frequency, Hz.
    zeta2 : float
        Its damping ratio.

    Returns
    -------
    ndarray
        ``F2``, m/s^2; the second mass accelerates by ``-F2`` relative to the top plate's
        acceleration, which it pulls by ``rho F2 / (1 - rho)``.
    """
    w2 = 2 * np.pi * f2_Hz
    return w2 * w2 * w_m + 2 * zeta2 * w2 * u_m_per_s
