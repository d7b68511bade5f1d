"""Kinematics of the eccentric-axis shaker (thesis Sections 5.1-5.2).

Joints as in thesis Fig. 5.1: the rocker turns about the fixed joint O; the shank
C-A joins the eccentric crank pin C (radius ``r_d`` about the fixed axis B) to
the rocker at A; the carriage D slides along the rocker at distance ``r_x``
from O and drives the frame joint E, which is guided vertically at ``x_E``;
the linear actuator of length ``r_a`` runs from the fixed joint F to the
carriage joint G.

All lengths are in millimetres here, as in Table 6.1; angles in radians.
Every function is vectorised: crank angle ``theta`` (= omega t) and carriage
position ``x`` broadcast against each other.  The dimensions are a
:class:`ShakerGeometry`; the thesis's (Table 6.1) is
:data:`rigtools.rigs.shaker.TABLE_6_1`, and every function takes the geometry
as an argument.

Three models are provided:

* the exact linkage with the actuator on the rocker line, eqs. (5.8a-c),
* the exact linkage with the actuator mounted off the rocker line by ``h``
  and ``b`` (Fig. 5.3), eqs. (5.21-5.27),
* the approximate solution, eq. (5.20): ``s = A(x) sin(theta)``,
  ``A(x) = x r_d / r_A``.

The rocker angle (5.8a) and the carriage distance (5.8b)/(5.26b) have closed
forms (a circle-circle intersection and a quadratic); the thesis solves them
numerically.  :func:`rocker_angle_rootfind` keeps the numerical route for
comparison and for the benchmark.

The crank turned by a motor whose speed ripples about its set speed is
:func:`crank_angle`; the frame's acceleration under it,
:func:`harmonic_acceleration`, is the second time derivative of each harmonic of
the frame motion, and :func:`frame_acceleration_basis` stacks them (with an
offset) as the columns of a linear fit in time.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

__all__ = [
    "ShakerGeometry",
    "rocker_angle",
    "carriage_distance",
    "actuator_length",
    "frame_position_exact",
    "frame_position_mounted",
    "frame_displacement_approximate",
    "displacement_amplitude",
    "fundamental_amplitude",
    "harmonic_amplitudes",
    "rocker_angle_rootfind",
    "frame_position_rootfind",
    "crank_angle",
    "harmonic_acceleration",
    "frame_acceleration_basis",
]


@dataclass(frozen=True)
class ShakerGeometry:
    """Dimensions of the shaker linkage in mm (the thesis's are Table 6.1,
    :data:`rigtools.rigs.shaker.TABLE_6_1`).

    Parameters
    ----------
    r_A : float
        Distance O-A along the rocker.
    r_CA : float
        Length of the shank C-A.
    r_ED : float
        Length of the bar E-D from the carriage to the frame.
    r_d : float
        Eccentricity of the crank (radius of C about B).
    x_E : float
        Horizontal position of the frame guide (joint E).
    x_F : float
        Horizontal position of the fixed actuator joint F.
    b : float
        Carriage offset D-G along the rocker.
    h : float
        Offset of the actuator line from the rocker line (Fig. 5.3).
    x0 : float
        Retracted length of the actuator, eq. (5.29) (LA12 manual).
    """

    r_A: float
    r_CA: float
    r_ED: float
    r_d: float
    x_E: float
    x_F: float
    b: float
    h: float
    x0: float

    def __post_init__(self):
        for name in ("r_A", "r_CA", "r_ED", "r_d", "x0"):
            value = getattr(self, name)
            if not np.isfinite(value) or value <= 0:
                raise ValueError(f"ShakerGeometry.{name} must be a positive length in mm, got {value!r}")
        for name in ("x_E", "x_F", "b", "h"):
            if not np.isfinite(getattr(self, name)):
                raise ValueError(f"ShakerGeometry.{name} must be finite")
        if self.r_CA <= self.r_d:
            raise ValueError("ShakerGeometry: the shank r_CA must be longer than the eccentricity r_d")

    def with_(self, **changes) -> "ShakerGeometry":
        """A copy with some dimensions changed.

        Parameters
        ----------
        **changes
            Dimensions (mm) by field name.

        Returns
        -------
        ShakerGeometry
        """
        return replace(self, **changes)

    @property
    def in_line(self) -> "ShakerGeometry":
        """The same linkage with the actuator on the rocker line (h = 0)."""
        return replace(self, h=0.0)

    def carriage_position(self, stroke_mm):
        """Carriage position x (5.30) for an actuator stroke.

        Parameters
        ----------
        stroke_mm : array_like
            Actuator stroke x_s in mm.

        Returns
        -------
        ndarray
            Carriage position x = b + x_F + x_s + x_0 in mm.
        """
        return self.b + self.x_F + np.asarray(stroke_mm, float) + self.x0


def rocker_angle(theta, geometry: ShakerGeometry):
    """Rocker angle alpha solving (5.8a) for crank angle ``theta``, closed form.

    The joint A lies both on the circle of radius r_A about O and on the
    circle of radius r_C/A about the crank pin C; of the two intersections
    the one with alpha = 0 at theta = 0 is taken.

    Parameters
    ----------
    theta : array_like
        Crank angle omega t in rad.
    geometry : ShakerGeometry
        The linkage's dimensions.

    Returns
    -------
    ndarray
        Rocker angle alpha in rad.
    """
    g = geometry
    theta = np.asarray(theta, dtype=float)
    s = np.sqrt(g.r_CA**2 - g.r_d**2)
    cx = g.r_A + g.r_d * np.cos(theta)
    cy = s + g.r_d * np.sin(theta)
    d = np.hypot(cx, cy)
    phi = np.arctan2(cy, cx)
    return phi - np.arccos((g.r_A**2 + d**2 - g.r_CA**2) / (2.0 * g.r_A * d))


def actuator_length(x, geometry: ShakerGeometry):
    """Actuator length r_a for carriage position x, from (5.27): x = b + x_F + r_a.

    Parameters
    ----------
    x : array_like
        Carriage position in mm.
    geometry : ShakerGeometry
        The linkage's dimensions.

    Returns
    -------
    ndarray
        r_a in mm.
    """
    return np.asarray(x, dtype=float) - geometry.b - geometry.x_F


def carriage_distance(x, alpha, geometry: ShakerGeometry):
    """Distance r_x from O to the carriage joint D at rocker angle ``alpha``.

    Solves the actuator constraint |r_G - r_F| = r_a with the actuator offset
    ``h`` (5.25-5.26c) in closed form.  With G at (rho, -h) in rocker
    coordinates and F at (x_F, -h), the constraint is the quadratic
    rho^2 + 2 rho (h sin a - x_F cos a) + c0 = 0; r_x = b + rho.  For h = 0
    this is (5.6) with r_D/G = b.

    Parameters
    ----------
    x : array_like
        Carriage position (5.27) in mm.
    alpha : array_like
        Rocker angle in rad.
    geometry : ShakerGeometry
        The linkage's dimensions.

    Returns
    -------
    ndarray
        r_x in mm.
    """
    g = geometry
    alpha = np.asarray(alpha, dtype=float)
    ra = actuator_length(x, g)
    sa, ca = np.sin(alpha), np.cos(alpha)
    p = g.h * sa - g.x_F * ca
    c0 = (g.h * sa - g.x_F) ** 2 + g.h**2 * (1.0 - ca) ** 2 - ra**2
    disc = p**2 - c0
    if np.any(disc < 0):
        raise ValueError("carriage_distance: the actuator cannot reach the rocker for some x (check x and the geometry)")
    return g.b - p + np.sqrt(disc)


def _frame_y(rx, alpha, g: ShakerGeometry):
    """Frame joint height y_E from (5.8c)/(5.26d)."""
    arg = g.r_ED**2 - (g.x_E - rx * np.cos(alpha)) ** 2
    if np.any(arg < 0):
        raise ValueError("frame position: the bar E-D cannot reach the frame guide for some x (x too far from x_E)")
    return rx * np.sin(alpha) + np.sqrt(arg)


def frame_position_exact(x, theta, geometry: ShakerGeometry):
    """Frame height y_E in mm from the exact linkage (5.8), actuator in line (h = 0).

    Parameters
    ----------
    x : array_like
        Carriage position in mm.
    theta : array_like
        Crank angle in rad (broadcast against ``x``).
    geometry : ShakerGeometry
        The linkage's dimensions (its ``h`` is ignored).

    Returns
    -------
    ndarray
        y_E in mm.
    """
    g = geometry.in_line
    alpha = rocker_angle(theta, g)
    rx = carriage_distance(x, alpha, g)
    return _frame_y(rx, alpha, g)


def frame_position_mounted(x, theta, geometry: ShakerGeometry):
    """Frame height y_E in mm with the actuator mounting offset (5.26a-d).

    Parameters
    ----------
    x : array_like
        Carriage position in mm.
    theta : array_like
        Crank angle in rad (broadcast against ``x``).
    geometry : ShakerGeometry
        The linkage's dimensions, with the offset ``h`` and carriage offset ``b``.

    Returns
    -------
    ndarray
        y_E in mm.
    """
    alpha = rocker_angle(theta, geometry)
    rx = carriage_distance(x, alpha, geometry)
    return _frame_y(rx, alpha, geometry)


def displacement_amplitude(x, geometry: ShakerGeometry):
    """Displacement amplitude A(x) = x r_d / r_A of the approximate solution (5.20).

    Parameters
    ----------
    x : array_like
        Carriage position in mm.
    geometry : ShakerGeometry
        The linkage's dimensions.

    Returns
    -------
    ndarray
        A(x) in mm.
    """
    return np.asarray(x, dtype=float) * geometry.r_d / geometry.r_A


def frame_displacement_approximate(x, theta, geometry: ShakerGeometry):
    """Frame displacement s = A(x) sin(theta) of the approximate solution (5.20).

    Parameters
    ----------
    x : array_like
        Carriage position in mm.
    theta : array_like
        Crank angle in rad.
    geometry : ShakerGeometry
        The linkage's dimensions.

    Returns
    -------
    ndarray
        s in mm.
    """
    return displacement_amplitude(x, geometry) * np.sin(np.asarray(theta, dtype=float))


def _crank_grid(n_samples: int):
    if n_samples < 8:
        raise ValueError("n_samples must be at least 8 crank angles per revolution")
    return 2.0 * np.pi * np.arange(n_samples) / n_samples


def harmonic_amplitudes(x, geometry: ShakerGeometry, n_harmonics: int = 5,
                        n_samples: int = 128, mounted: bool = True):
    """Amplitudes (mm) of the harmonics 1..n of the frame motion over one crank revolution.

    Parameters
    ----------
    x : array_like
        Carriage positions in mm (any shape).
    geometry : ShakerGeometry
        The linkage's dimensions.
    n_harmonics : int
        Number of harmonics, below ``n_samples / 2``.
    n_samples : int
        Crank angles per revolution of the FFT (at least 8).
    mounted : bool
        Use the mounting offset (5.26) if True, else the in-line linkage (5.8).

    Returns
    -------
    ndarray
        Shape ``x.shape + (n_harmonics,)``.  The acceleration amplitude of
        harmonic k at crank speed omega is ``k**2 omega**2`` times this.
    """
    x = np.asarray(x, dtype=float)
    theta = _crank_grid(n_samples)
    model = frame_position_mounted if mounted else frame_position_exact
    y = model(x[..., None], theta, geometry)
    spec = np.fft.rfft(y, axis=-1)
    if n_harmonics >= n_samples // 2:
        raise ValueError("n_harmonics must be below n_samples / 2")
    return 2.0 * np.abs(spec[..., 1:n_harmonics + 1]) / n_samples


def fundamental_amplitude(x, geometry: ShakerGeometry, n_samples: int = 64,
                          mounted: bool = True):
    """Amplitude (mm) of the fundamental of the frame motion.

    Parameters
    ----------
    x : array_like
        Carriage positions in mm.
    geometry : ShakerGeometry
        The linkage's dimensions.
    n_samples : int
        Crank angles per revolution.
    mounted : bool
        With the mounting offset (5.26) if True, else in line (5.8).

    Returns
    -------
    ndarray
        The amplitude in mm; ``omega**2`` times it is the peak acceleration at
        the fundamental.
    """
    return harmonic_amplitudes(x, geometry, 1, n_samples, mounted)[..., 0]


def harmonic_acceleration(k: int, theta, speed_ratio=None, accel_ratio=None):
    """The two quadratures of harmonic ``k`` of the frame acceleration under a crank angle.

    A frame motion periodic in the crank angle theta has, at harmonic k with
    acceleration amplitude A_k at the constant speed omega, the displacement
    ``-A_k cos(k theta + phi_k) / (k omega)^2``; its second time derivative is

        A_k [ (theta'/omega)^2 cos(k theta + phi_k) + theta''/(k omega^2) sin(k theta + phi_k) ],

    which is the tone ``A_k cos(k omega t + phi_k)`` for theta = omega t.

    Parameters
    ----------
    k : int
        The harmonic (1 for the fundamental).
    theta : array_like
        Crank angle in rad.
    speed_ratio, accel_ratio : array_like, optional
        theta' / omega and theta'' / omega^2 (None: a constant speed, 1 and 0).

    Returns
    -------
    (ndarray, ndarray)
        The accelerations of ``cos(k theta)`` and ``sin(k theta)`` of unit
        amplitude at the constant speed (the columns of a linear fit).
    """
    ck, sk = np.cos(k * theta), np.sin(k * theta)
    if speed_ratio is None:
        return ck, sk
    m2 = speed_ratio ** 2
    q = accel_ratio
    return m2 * ck + q / k * sk, m2 * sk - q / k * ck


def crank_angle(t, omega_rad_s: float, ripple_rad_s: float | None = None, depth_cos: float = 0,
                depth_sin: float = 0):
    """Crank angle of a motor whose speed ripples: ``omega (1 + depth cos(omega_r t + psi))``.

    The angle is ``omega t + (depth omega / omega_r) sin(omega_r t + psi)``, written with
    ``depth_cos = depth cos(psi)`` and ``depth_sin = depth sin(psi)`` (in which the
    ripple is linear for a given ``omega_r``).

    Parameters
    ----------
    t : array_like
        Time in s.
    omega_rad_s : float
        The set speed omega.
    ripple_rad_s : float, optional
        The ripple's angular frequency omega_r (None: a constant speed).
    depth_cos, depth_sin : float
        The ripple's relative depth times cos and sin of its phase psi at t = 0.

    Returns
    -------
    theta : ndarray
        The crank angle in rad (0 at t = 0 without ripple).
    speed_ratio : ndarray or None
        theta' / omega (None without ripple).
    accel_ratio : ndarray or None
        theta'' / omega^2 (None without ripple).
    """
    t = np.asarray(t, float)
    if ripple_rad_s is None:
        return omega_rad_s * t, None, None
    c, s = np.cos(ripple_rad_s * t), np.sin(ripple_rad_s * t)
    d_cos = depth_cos * c - depth_sin * s          # depth cos(w_r t + psi)
    d_sin = depth_cos * s + depth_sin * c          # depth sin(w_r t + psi)
    theta = omega_rad_s * t + omega_rad_s / ripple_rad_s * d_sin
    return theta, 1 + d_cos, -(ripple_rad_s / omega_rad_s) * d_sin

def frame_acceleration_basis(t, omega_rad_s: float, n_harmonics: int, ripple=None):
    """Columns of a frame acceleration periodic in the crank angle: an offset, then the two
    quadratures of :func:`harmonic_acceleration` for each harmonic 1..n.

    Parameters
    ----------
    t : array_like
        Time in s.
    omega_rad_s : float
        The crank's set speed.
    n_harmonics : int
        The highest harmonic.
    ripple : (float, float, float), optional
        ``(ripple_rad_s, depth_cos, depth_sin)`` of :func:`crank_angle` (None: a constant speed).

    Returns
    -------
    ndarray
        Shape ``(len(t), 1 + 2 n_harmonics)``.
    """
    theta, speed, accel = crank_angle(t, omega_rad_s) if ripple is None else crank_angle(t, omega_rad_s, *ripple)
    cols = [np.ones_like(theta)]
    for k in range(1, n_harmonics + 1):
        cols += harmonic_acceleration(k, theta, speed, accel)
    return np.column_stack(cols)


# --- the numerical route of the thesis, kept for comparison and the benchmark ---------

def rocker_angle_rootfind(theta: float, geometry: ShakerGeometry) -> float:
    """Rocker angle for one crank angle by a scalar root find on (5.8a) (the thesis's route).

    Parameters
    ----------
    theta : float
        Crank angle in rad.
    geometry : ShakerGeometry
        The linkage's dimensions.

    Returns
    -------
    float
        alpha in rad.
    """
    g = geometry
    s = np.sqrt(g.r_CA**2 - g.r_d**2)

    def residual(alpha):
        return ((g.r_A + g.r_d * np.cos(theta) - g.r_A * np.cos(alpha)) ** 2
                + (s + g.r_d * np.sin(theta) - g.r_A * np.sin(alpha)) ** 2 - g.r_CA**2)

    bound = 3.0 * g.r_d / g.r_A
    return brentq(residual, -bound, bound, xtol=1e-14)


def frame_position_rootfind(x: float, theta: float, geometry: ShakerGeometry) -> float:
    """Frame height for one (x, theta) by scalar root finds on (5.26a) and on the actuator
    constraint (5.25) for the carriage distance.

    Parameters
    ----------
    x : float
        Carriage position in mm.
    theta : float
        Crank angle in rad.
    geometry : ShakerGeometry
        The linkage's dimensions.

    Returns
    -------
    float
        y_E in mm.
    """
    g = geometry
    alpha = rocker_angle_rootfind(theta, g)
    ra = float(actuator_length(x, g))
    sa, ca = np.sin(alpha), np.cos(alpha)

    def residual(rho):
        # |r_G - r_F|^2 - r_a^2 with G at (rho, -h) on the rocker, F at (x_F, -h) (5.25)
        gx = rho * ca + g.h * sa - g.x_F
        gy = rho * sa - g.h * ca + g.h
        return gx * gx + gy * gy - ra * ra

    guess = ra + g.x_F
    rho = brentq(residual, guess - 0.5 * ra, guess + 0.5 * ra, xtol=1e-13)
    rx = g.b + rho
    return float(_frame_y(rx, alpha, g))
