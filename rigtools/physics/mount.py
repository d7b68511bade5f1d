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

__all__ = [
    "G",
    "LinearMount",
    "RollDamperMount",
    "BOOK_MOUNT",
    "MountResponse",
    "transmissibility",
    "transmissibility_db",
    "dynamic_mass_ratio",
    "harmonic_balance",
    "equivalent_damping_ratio",
    "backbone_frequency",
    "stick_level",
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
    and the damper; ``static_deflection_m`` is ``g / w_n^2``.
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
        return self.mass_kg * self.omega_n**2

    @property
    def damping_Ns_per_m(self) -> float:
        return 2 * self.zeta * self.omega_n * self.mass_kg

    @property
    def static_deflection_m(self) -> float:
        return G / self.omega_n**2

    def transfer_function(self) -> ct.TransferFunction:
        """Base to top acceleration, ``T(s)`` of (M2), as a python-control transfer function."""
        wn = self.omega_n
        return ct.tf([2 * self.zeta * wn, wn**2], [1.0, 2 * self.zeta * wn, wn**2],
                     name="mount", inputs="base", outputs="top")

    def transmissibility(self, f_Hz):
        """|T| of (M2) at the frequencies ``f_Hz``."""
        return transmissibility(f_Hz, self.fn_Hz, self.zeta)


@dataclass(frozen=True)
class RollDamperMount(LinearMount):
    """A linear mount whose damper is a roll damper: dry friction ``mu_m_per_s2`` = F / m on top of ``zeta``."""

    mu_m_per_s2: float = 0.4

    def __post_init__(self):
        super().__post_init__()
        if not (np.isfinite(self.mu_m_per_s2) and self.mu_m_per_s2 >= 0):
            raise ValueError(f"mu_m_per_s2 must be a non-negative number, got {self.mu_m_per_s2!r}")

    @property
    def friction_force_N(self) -> float:
        return self.mu_m_per_s2 * self.mass_kg

    def response(self, f_Hz, base_m_per_s2) -> "MountResponse":
        """First-harmonic response (M3) at base acceleration amplitudes ``base_m_per_s2``."""
        return harmonic_balance(f_Hz, base_m_per_s2, self.fn_Hz, self.zeta, mu_m_per_s2=self.mu_m_per_s2)


#: The mount the book assumes (the thesis gives no numbers): a 20 kg gimbal on springs
#: tuned to 8 Hz, so that it isolates above 11 Hz, below the helicopter's vibrations up
#: to 40 Hz (thesis Fig. 1.1), with a viscous part of zeta = 0.05 and a roll damper
#: whose friction is 8 N (0.4 m/s^2 per kg of payload, 0.04 g).
BOOK_MOUNT = RollDamperMount(fn_Hz=8.0, zeta=0.05, mass_kg=20.0, mu_m_per_s2=0.4)


def _frequencies(f_Hz, name="f_Hz"):
    f = np.asarray(f_Hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise ValueError(f"{name} must be positive and finite")
    return f


def transmissibility(f_Hz, fn_Hz, zeta):
    """Transmissibility |T| of the linear base-excited spring-damper, eq. (M2).

    ``zeta`` enters squared, so a negative value gives the same |T| (an iterate of an
    unconstrained fit may wander there).
    """
    f = _frequencies(f_Hz)
    r = f / _positive(fn_Hz, "fn_Hz")
    two_zr = 2.0 * float(zeta) * r
    return np.sqrt((1.0 + two_zr**2) / ((1.0 - r * r) ** 2 + two_zr**2))


def transmissibility_db(f_Hz, fn_Hz, zeta):
    """``20 log10 |T|`` of (M2), dB."""
    return 20.0 * np.log10(transmissibility(f_Hz, fn_Hz, zeta))


def dynamic_mass_ratio(f_Hz, f2_Hz, mass_ratio, zeta2):
    """``D(jw)``: the payload's dynamic mass over its static mass with a second mode (complex).

    ``mass_ratio`` is ``m2 / m`` of the mass on the second mode's spring, ``f2_Hz`` the
    natural frequency of that mass on its spring with the top plate held still.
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
    relative_m : amplitude Z of the relative motion z = x - y, m (0 where stuck).
    transmissibility : top over base acceleration amplitude.
    stuck : True where (M3) has no positive root: the payload rides with the base.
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
    f_Hz, base_m_per_s2 : excitation frequency and base acceleration amplitude (broadcast).
    fn_Hz, zeta : the linear mount (M2).
    mu_m_per_s2 : dry friction of the roll damper per payload mass (>= 0).
    k3_per_m2s2 : cubic stiffness per payload mass (>= 0, stiffening).
    second_mode : optional ``(f2_Hz, mass_ratio, zeta2)``, see :func:`dynamic_mass_ratio`.

    Notes
    -----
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
    lin2 = alpha**2 + e**2
    if beta == 0.0:
        disc = lin2 * da**2 - alpha**2 * q * q
        z = (-e * q + np.sqrt(np.maximum(disc, 0.0))) / lin2
        z = np.where(da > q, z, 0.0)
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
    stuck = z <= 0.0
    kappa = wn**2 + beta * z * z
    top = np.sqrt((kappa * z) ** 2 + (2 * zeta * wn * w * z + q) ** 2) / np.abs(d)
    t = np.where(stuck, 1.0, top / amp)
    shape = f.shape
    return MountResponse(z.reshape(shape), t.reshape(shape), stuck.reshape(shape))


def equivalent_damping_ratio(f_Hz, relative_m, fn_Hz, zeta, mu_m_per_s2):
    """Damping ratio of the dashpot equivalent to viscous plus dry friction at amplitude Z.

    ``zeta_eq = zeta + c_eq / (2 m w_n)`` with ``c_eq / m = 4 mu / (pi w Z)``, the
    describing function of Coulomb friction: it falls as the amplitude grows.
    """
    w = 2 * np.pi * _frequencies(f_Hz)
    z = np.asarray(relative_m, dtype=float)
    wn = 2 * np.pi * _positive(fn_Hz, "fn_Hz")
    with np.errstate(divide="ignore"):
        return zeta + 4.0 * mu_m_per_s2 / (np.pi * w * z) / (2 * wn)


def backbone_frequency(relative_m, fn_Hz, k3_per_m2s2):
    """Free-vibration frequency of the stiffening mount at amplitude Z, Hz: ``f_n sqrt(1 + 3 k3 Z^2 / (4 w_n^2))``."""
    wn = 2 * np.pi * _positive(fn_Hz, "fn_Hz")
    z = np.asarray(relative_m, dtype=float)
    return fn_Hz * np.sqrt(1.0 + 0.75 * k3_per_m2s2 * z * z / wn**2)


def stick_level(mu_m_per_s2):
    """Base acceleration amplitudes below which the roll damper sticks, m/s^2.

    Returns ``(exact, describing_function)``: the payload sticks for certain below
    ``mu`` (the base cannot drag it against the friction) and, by the describing
    function, below ``4 mu / pi``; in between it sticks and slips.
    """
    mu = float(mu_m_per_s2)
    return mu, 4.0 * mu / np.pi
