"""State feedback from an observer, designed by pole placement (thesis Section 4.5).

For a plant dx/dt = A x + B u, y = C x (4.50) the controller is

    u = -L x_hat + L_r r                                   (4.52, with x_hat for x)
    dx_hat/dt = A x_hat + B u + K (y - C x_hat)            (4.56)

The closed loop has the poles of A - BL (the controller, 4.53/4.60) and those of
A - KC (the reconstruction error, 4.58), and the reference reaches the output through
Gc(s) = C (sI - A + BL)^-1 B L_r alone (4.55): the observer is not excited by r,
because plant and observer receive the same u. L and K can place any poles if and
only if the controllability matrix (4.54) and the observability matrix (4.59) have full
rank; the functions here check that first and name the mode that cannot be moved.

The same formulas hold for a sampled plant x[k+1] = F x[k] + G u[k] (4.8), with z for s,
|z| < 1 for stability and Gc(1) = 1 for unit static gain; every function accepts a
continuous or a discrete python-control ``StateSpace``.

Where to put the poles (Glad and Ljung, quoted in the thesis's Section 4.5.3): on the
bisector of the left half-plane, the observer a bit faster than the controller, neither
faster than needed, because a fast loop amplifies measurement noise.
:func:`bisector_poles` gives such poles for a chosen bandwidth, :func:`pole_pair` any
pair by radius and angle.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

__all__ = [
    "PolePlacementError",
    "uncontrollable_modes",
    "unobservable_modes",
    "require_controllable",
    "require_observable",
    "bisector_poles",
    "pole_pair",
    "state_feedback_gain",
    "reference_gain",
    "observer_gain",
    "ObserverStateFeedback",
    "design_observer_state_feedback",
]

#: Relative tolerance of the rank tests and of the check that the placed poles are where asked.
RANK_RTOL = 1e-9
PLACEMENT_RTOL = 1e-6


class PolePlacementError(ValueError):
    """A pole-placement request that cannot be met; the message says why."""


# --- input checks ---------------------------------------------------------------------------

def _siso_matrices(plant, caller: str):
    """A, B, C of a strictly proper SISO StateSpace, as float arrays; refuse anything else."""
    if not isinstance(plant, ct.StateSpace):
        raise TypeError(f"{caller}: the plant must be a python-control StateSpace, got "
                        f"{type(plant).__name__} (use ct.ss(...) or ServoModel.state_space())")
    if plant.ninputs != 1 or plant.noutputs != 1:
        raise PolePlacementError(f"{caller}: the plant must have one input and one output, it has "
                                 f"{plant.ninputs} and {plant.noutputs}")
    if plant.nstates < 1:
        raise PolePlacementError(f"{caller}: the plant has no states to feed back")
    a, b, c, d = (np.asarray(m, dtype=float) for m in (plant.A, plant.B, plant.C, plant.D))
    for name, m in (("A", a), ("B", b), ("C", c), ("D", d)):
        if not np.all(np.isfinite(m)):
            raise PolePlacementError(f"{caller}: the plant's {name} matrix has non-finite entries")
    if np.any(d != 0.0):
        raise PolePlacementError(f"{caller}: the plant must be strictly proper (D = 0, as in 4.50); "
                                 f"its D is {d.ravel().tolist()}")
    return a, b, c


def _is_discrete(plant) -> bool:
    return bool(plant.isdtime(strict=True))


def _pole_vector(poles, n: int, discrete: bool, caller: str, what: str) -> np.ndarray:
    """The requested poles as a complex vector: n of them, finite, in conjugate pairs, stable."""
    p = np.atleast_1d(np.asarray(poles, dtype=complex))
    if p.ndim != 1:
        raise PolePlacementError(f"{caller}: give the {what} poles as a 1-D sequence, got shape {p.shape}")
    if p.size != n:
        raise PolePlacementError(f"{caller}: the plant has {n} states, so give {n} {what} poles, "
                                 f"got {p.size}")
    if not np.all(np.isfinite(p)):
        raise PolePlacementError(f"{caller}: the {what} poles must be finite, got {p.tolist()}")
    scale = max(1.0, float(np.max(np.abs(p))))
    for pole in p:
        if abs(pole.imag) > 1e-12 * scale and np.min(np.abs(p - np.conj(pole))) > 1e-9 * scale:
            raise PolePlacementError(f"{caller}: the {what} pole {pole:.6g} has no complex conjugate "
                                     "among the poles; a real gain needs conjugate pairs")
    unstable = p[np.abs(p) >= 1.0] if discrete else p[p.real >= 0.0]
    if unstable.size:
        region = "inside the unit circle" if discrete else "in the open left half-plane"
        raise PolePlacementError(f"{caller}: the {what} poles must lie {region}; "
                                 f"{np.round(unstable, 6).tolist()} do not")
    return p


def _unmovable_modes(a, m, transpose: bool) -> np.ndarray:
    """Eigenvalues lam of a with rank [a - lam I, m] < n (Popov-Belevitch-Hautus test), each as
    often as the rank falls short (a repeated eigenvalue can be partly movable)."""
    n = a.shape[0]
    scale = max(1.0, np.linalg.norm(a, 2), np.linalg.norm(m, 2))
    distinct = []
    for lam in np.linalg.eigvals(a):
        if all(abs(lam - other) > 1e-6 * scale for other in distinct):
            distinct.append(lam)
    modes = []
    for lam in distinct:
        shifted = a - lam * np.eye(n)
        block = np.vstack([shifted, m]) if transpose else np.hstack([shifted, m])
        singular = np.linalg.svd(block, compute_uv=False)
        modes += [lam] * int(np.sum(singular <= 1e-9 * scale))
    return np.array(modes, dtype=complex)


def _describe(modes) -> str:
    """Modes as short numbers: '0', '-2', '-1+2j'."""
    words = []
    for lam in modes:
        re_, im = float(np.real(lam)), float(np.imag(lam))
        re_ = 0.0 if abs(re_) < 1e-12 else re_
        words.append(f"{re_:.6g}" if abs(im) < 1e-12 else f"{re_:.6g}{im:+.6g}j")
    return ", ".join(words)


def uncontrollable_modes(plant) -> np.ndarray:
    """The eigenvalues of A that state feedback cannot move (empty if (A, B) is controllable).

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.

    Returns
    -------
    ndarray
        Complex eigenvalues, each as often as the rank falls short.
    """
    a, b, _ = _siso_matrices(plant, "uncontrollable_modes")
    return _unmovable_modes(a, b, transpose=False)


def unobservable_modes(plant) -> np.ndarray:
    """The eigenvalues of A that do not show in y (empty if (A, C) is observable).

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.

    Returns
    -------
    ndarray
        Complex eigenvalues.
    """
    a, _, c = _siso_matrices(plant, "unobservable_modes")
    return _unmovable_modes(a, c, transpose=True)


def _rank(matrix) -> int:
    s = np.linalg.svd(matrix, compute_uv=False)
    return int(np.sum(s > RANK_RTOL * s[0])) if s.size and s[0] > 0 else 0


def require_controllable(plant, caller: str = "require_controllable") -> None:
    """Refuse a plant whose controllability matrix (4.54), (B AB ... A^(n-1) B), lacks full rank.

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.
    caller : str
        The name the message starts with.

    Raises
    ------
    PolePlacementError
        Naming the modes that cannot be moved.
    """
    a, b, _ = _siso_matrices(plant, caller)
    n = a.shape[0]
    rank = _rank(ct.ctrb(a, b))
    if rank < n:
        modes = _unmovable_modes(a, b, transpose=False)
        raise PolePlacementError(
            f"{caller}: the plant is not controllable: the controllability matrix (4.54) has rank "
            f"{rank} < {n}; no state feedback moves the mode(s) at s = {_describe(modes)}")


def require_observable(plant, caller: str = "require_observable") -> None:
    """Refuse a plant whose observability matrix (4.59), (C; CA; ...; CA^(n-1)), lacks full rank.

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.
    caller : str
        The name the message starts with.

    Raises
    ------
    PolePlacementError
        Naming the modes that cannot be reconstructed.
    """
    a, _, c = _siso_matrices(plant, caller)
    n = a.shape[0]
    rank = _rank(ct.obsv(a, c))
    if rank < n:
        modes = _unmovable_modes(a, c, transpose=True)
        raise PolePlacementError(
            f"{caller}: the plant is not observable: the observability matrix (4.59) has rank "
            f"{rank} < {n}; no observer reconstructs the mode(s) at s = {_describe(modes)}")


# --- where to put the poles -----------------------------------------------------------------

def bisector_poles(bandwidth_rad_s: float, n: int = 2) -> np.ndarray:
    """Poles on the bisector of the left half-plane whose all-pole response has the given bandwidth.

    For n = 2 the pair ``w (-1 +- 1j)/sqrt(2)`` (damping 1/sqrt(2)), on the bisector of the
    third and fourth quadrants as Glad and Ljung suggest; the closed loop with these poles and
    no zeros has |Gc(jw)|^2 = 1/(1 + (w/w_b)^4), so its -3 dB bandwidth is exactly w_b. For
    other n the Butterworth pattern, the same radius at angles pi/2 + (2k - 1) pi/(2n), which
    keeps that property (and for odd n includes the real pole -w_b).

    Parameters
    ----------
    bandwidth_rad_s : float
        The closed loop's -3 dB bandwidth w_b.
    n : int
        The number of poles.

    Returns
    -------
    ndarray
        Complex poles in conjugate pairs.
    """
    w = float(bandwidth_rad_s)
    if not (np.isfinite(w) and w > 0):
        raise PolePlacementError(f"bisector_poles: bandwidth_rad_s must be positive, got {bandwidth_rad_s!r}")
    if int(n) != n or n < 1:
        raise PolePlacementError(f"bisector_poles: n must be a positive integer, got {n!r}")
    n = int(n)
    poles = []
    for k in range(1, n // 2 + 1):
        angle = np.pi / 2 + (2 * k - 1) * np.pi / (2 * n)
        pole = w * complex(np.cos(angle), np.sin(angle))
        poles += [pole, pole.conjugate()]  # exact conjugates
    if n % 2:
        poles.append(complex(-w, 0.0))
    return np.array(poles)


def pole_pair(radius_rad_s: float, angle_deg: float = 45.0) -> np.ndarray:
    """A conjugate pair at distance ``radius_rad_s`` from the origin, ``angle_deg`` from the negative real axis.

    ``angle_deg = 45`` is the bisector (damping cos 45 deg = 0.707); 0 is a double real pole
    (critical damping); the relative damping is cos(angle).

    Parameters
    ----------
    radius_rad_s : float
        The distance from the origin.
    angle_deg : float
        The angle from the negative real axis, in [0, 90).

    Returns
    -------
    ndarray
        The pair.
    """
    r, phi = float(radius_rad_s), float(angle_deg)
    if not (np.isfinite(r) and r > 0):
        raise PolePlacementError(f"pole_pair: radius_rad_s must be positive, got {radius_rad_s!r}")
    if not (np.isfinite(phi) and 0.0 <= phi < 90.0):
        raise PolePlacementError(f"pole_pair: angle_deg must be in [0, 90) for stable poles, got {angle_deg!r}")
    pole = r * complex(-np.cos(np.radians(phi)), np.sin(np.radians(phi)))
    return np.array([pole, pole.conjugate()])


# --- the gains --------------------------------------------------------------------------------

def _place(a, b, poles, caller: str, what: str) -> np.ndarray:
    """Gain g (1 x n) with eig(a - b g) = poles: ct.place, or ct.acker for repeated poles."""
    scale = max(1.0, float(np.max(np.abs(poles))))
    gaps = np.abs(poles[:, None] - poles[None, :])[~np.eye(poles.size, dtype=bool)]
    repeated = gaps.size > 0 and gaps.min() <= 1e-6 * scale
    # scipy's place_poles (behind ct.place) refuses a pole repeated more often than rank B.
    gain = np.atleast_2d(np.asarray(ct.acker(a, b, poles) if repeated else ct.place(a, b, poles),
                                    dtype=float))
    placed = np.linalg.eigvals(a - b @ gain)
    # A repeated pole is split by about sqrt(eps) in the computed eigenvalues.
    tol = (1e-4 if repeated else PLACEMENT_RTOL) * scale
    for pole in poles:
        if np.min(np.abs(placed - pole)) > tol:
            raise PolePlacementError(f"{caller}: the {what} poles could not be placed accurately "
                                     f"(asked {np.round(poles, 6).tolist()}, got {np.round(placed, 6).tolist()}); "
                                     "the problem is ill-conditioned")
    return gain


def state_feedback_gain(plant, poles) -> np.ndarray:
    """The state feedback L (1 x n) that puts the eigenvalues of A - BL at ``poles`` (4.51, 4.60-4.61).

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.
    poles : array_like
        n poles in conjugate pairs, stable.

    Returns
    -------
    ndarray, shape (1, n)
    """
    caller = "state_feedback_gain"
    a, b, _ = _siso_matrices(plant, caller)
    require_controllable(plant, caller)
    p = _pole_vector(poles, a.shape[0], _is_discrete(plant), caller, "controller")
    return _place(a, b, p, caller, "controller")


def observer_gain(plant, poles) -> np.ndarray:
    """The observer gain K (n x 1) that puts the eigenvalues of A - KC at ``poles`` (4.56-4.58).

    Placing the poles of A - KC is placing those of its transpose A^T - C^T K^T: the dual
    state-feedback problem, solvable if and only if (A, C) is observable (4.59).

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.
    poles : array_like
        n poles in conjugate pairs, stable.

    Returns
    -------
    ndarray, shape (n, 1)
    """
    caller = "observer_gain"
    a, _, c = _siso_matrices(plant, caller)
    require_observable(plant, caller)
    p = _pole_vector(poles, a.shape[0], _is_discrete(plant), caller, "observer")
    return _place(a.T, c.T, p, caller, "observer").T


def reference_gain(plant, L) -> float:
    """L_r that gives the closed loop (4.55) unit static gain: Gc(0) = 1 (Gc(1) = 1 if sampled).

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.
    L : array_like, shape (1, n)
        The state feedback.

    Returns
    -------
    float
    """
    caller = "reference_gain"
    a, b, c = _siso_matrices(plant, caller)
    gain = np.atleast_2d(np.asarray(L, dtype=float))
    if gain.shape != (1, a.shape[0]) or not np.all(np.isfinite(gain)):
        raise PolePlacementError(f"{caller}: L must be 1 x {a.shape[0]} and finite, got {np.shape(L)}")
    n = a.shape[0]
    closed = a - b @ gain
    # Static gain of C (sI - closed)^-1 B at s = 0, or of C (zI - closed)^-1 B at z = 1.
    shifted = (np.eye(n) - closed) if _is_discrete(plant) else -closed
    try:
        static = float((c @ np.linalg.solve(shifted, b))[0, 0])
    except np.linalg.LinAlgError:
        raise PolePlacementError(f"{caller}: A - BL has a pole at {'z = 1' if _is_discrete(plant) else 's = 0'}; "
                                 "the closed loop has no finite static gain") from None
    if abs(static) < 1e-12 * max(1.0, np.linalg.norm(c) * np.linalg.norm(b)):
        raise PolePlacementError(f"{caller}: the closed loop's static gain without L_r is zero (a zero of "
                                 "the plant at the origin): no L_r gives Gc(0) = 1")
    return 1.0 / static


# --- the design -------------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ObserverStateFeedback:
    """An observer-based state feedback for a SISO plant: u = -L x_hat + L_r r with (4.56).

    Attributes
    ----------
    plant : the StateSpace it was designed for (continuous, or sampled with ``dt``).
    L : (1, n) state feedback gain; Lr : reference gain (4.55); K : (n, 1) observer gain.
    controller_poles, observer_poles : the poles asked for (eigenvalues of A - BL and A - KC).
    """

    plant: ct.StateSpace
    L: np.ndarray
    Lr: float
    K: np.ndarray
    controller_poles: np.ndarray
    observer_poles: np.ndarray

    @property
    def dt(self):
        """The sample time of the plant (0 for a continuous design)."""
        return self.plant.dt

    def _matrices(self):
        return (np.asarray(self.plant.A, float), np.asarray(self.plant.B, float),
                np.asarray(self.plant.C, float))

    def controller(self) -> ct.StateSpace:
        """The controller from (r, y) to u: dx_hat = (A - BL - KC) x_hat + B L_r r + K y, u = -L x_hat + L_r r."""
        a, b, c = self._matrices()
        n = a.shape[0]
        return ct.ss(a - b @ self.L - self.K @ c, np.hstack([b * self.Lr, self.K]),
                     -self.L, np.array([[self.Lr, 0.0]]), self.dt, name="controller",
                     inputs=["r", "y"], outputs=["u"], states=[f"xhat{i + 1}" for i in range(n)])

    def closed_loop(self) -> ct.StateSpace:
        """Plant and controller in closed loop: input r, outputs (y, u), states (x, x_hat)."""
        a, b, c = self._matrices()
        n = a.shape[0]
        acl = np.block([[a, -b @ self.L], [self.K @ c, a - b @ self.L - self.K @ c]])
        bcl = np.vstack([b, b]) * self.Lr
        ccl = np.block([[c, np.zeros((1, n))], [np.zeros((1, n)), -self.L]])
        dcl = np.array([[0.0], [self.Lr]])
        names = [f"x{i + 1}" for i in range(n)] + [f"xhat{i + 1}" for i in range(n)]
        return ct.ss(acl, bcl, ccl, dcl, self.dt, name="closed loop", inputs=["r"],
                     outputs=["y", "u"], states=names)

    def reference_response(self) -> ct.StateSpace:
        """Gc = C (sI - A + BL)^-1 B L_r (4.55): the closed loop from r to y, observer poles cancelled."""
        a, b, c = self._matrices()
        return ct.ss(a - b @ self.L, b * self.Lr, c, 0.0, self.dt, name="Gc", inputs=["r"], outputs=["y"])


def design_observer_state_feedback(plant, controller_poles, observer_poles) -> ObserverStateFeedback:
    """Place the controller poles (eig A - BL) and the observer poles (eig A - KC); L_r for Gc(0) = 1.

    Refuses an uncontrollable or unobservable plant, poles not in conjugate pairs, and unstable
    poles (right half-plane, or outside the unit circle for a sampled plant).

    Parameters
    ----------
    plant : control.StateSpace
        A SISO plant, continuous or sampled.
    controller_poles, observer_poles : array_like
        n poles each.

    Returns
    -------
    ObserverStateFeedback
    """
    L = state_feedback_gain(plant, controller_poles)
    K = observer_gain(plant, observer_poles)
    Lr = reference_gain(plant, L)
    return ObserverStateFeedback(plant, L, Lr, K, np.asarray(controller_poles, dtype=complex),
                                 np.asarray(observer_poles, dtype=complex))
