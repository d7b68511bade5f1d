"""Fits of the carriage servo (thesis 6.5): the static velocity, the dead zone and the gray-box k and tau.

* the static-velocity analysis of 6.5.1: constant-command holds
  (:func:`command_holds`), their velocities by linear regression
  (:func:`static_velocities`), and the dead zone v = k (u - sign(u) u0) by one
  regression over both directions (:func:`fit_dead_zone`);
* the gray-box structures of the thesis's Examples 4.1 and 4.2
  (:data:`SERVO_OUTPUT_ERROR`, :data:`SERVO_INNOVATIONS`) and their fit
  :func:`identify_servo`, which returns k and tau of (5.37) with standard errors;
* the output-error fit of the servo with its non-ideal blocks
  (:func:`rigtools.physics.servo.simulate_servo`) by variable projection,
  :class:`ServoProjection`, which the ``servo`` diagnosis kind runs.

The model is :class:`rigtools.physics.servo.ServoModel`; the book's nominal servo,
which starts the fits, is :data:`rigtools.rigs.servo.SERVO_NOMINAL`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from rigtools.identification.graybox import GrayBoxFit, GrayBoxModel, IdentificationError, fit_graybox
from rigtools.identification.regression import linear_regression
from rigtools.identification.search import ParameterSpace, multistart_least_squares
from rigtools.physics.servo import ServoModel, dead_zone, simulate_servo
from rigtools.rigs.servo import SERVO_NOMINAL

__all__ = ["command_holds", "StaticVelocity", "static_velocities", "DeadZoneFit", "fit_dead_zone",
           "SERVO_OUTPUT_ERROR", "SERVO_INNOVATIONS", "measurement_noise_variance", "ServoIdentification",
           "identify_servo", "projected_parameters", "ServoProjection"]

#: The median absolute deviation of Gaussian noise, in standard deviations.
_MAD_PER_SIGMA = 0.6745


def _vector(values, name: str, caller: str, min_size: int = 2) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"{caller}: {name} must be one-dimensional, got shape {array.shape}")
    if array.size < min_size:
        raise ValueError(f"{caller}: {name} has {array.size} values, at least {min_size} are needed")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{caller}: {name} contains NaN or infinite values")
    return array


def _time_series(time, u, x, caller: str):
    t = _vector(time, "time", caller, 3)
    u = _vector(u, "u", caller, 3)
    x = _vector(x, "x", caller, 3)
    if not (t.size == u.size == x.size):
        raise ValueError(f"{caller}: time, u and x have {t.size}, {u.size} and {x.size} values")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError(f"{caller}: time must increase strictly")
    return t, u, x


# --- the static velocity (thesis 6.5.1) -------------------------------------------------------

def command_holds(u, min_samples: int = 2) -> list[tuple[int, int]]:
    """Runs of a constant command.

    Parameters
    ----------
    u : array_like
        The command [V].
    min_samples : int
        The shortest run counted.

    Returns
    -------
    list of (int, int)
        ``(start, stop)`` index pairs (stop exclusive) of at least ``min_samples``
        equal consecutive values of ``u``.
    """
    u = _vector(u, "u", "command_holds", 1)
    edges = np.flatnonzero(np.diff(u) != 0) + 1
    starts = np.r_[0, edges]
    stops = np.r_[edges, u.size]
    return [(int(a), int(b)) for a, b in zip(starts, stops) if b - a >= min_samples]


@dataclass(frozen=True)
class StaticVelocity:
    """Static velocities of constant-command holds (thesis 6.5.1).

    Attributes
    ----------
    u_V : ndarray
        The command of each hold.
    v_mm_per_s : ndarray
        Its velocity after the lag has settled.
    std_errors_mm_per_s : ndarray
        The velocity's standard error.
    holds : tuple of (int, int)
        The holds' index ranges.
    """

    u_V: np.ndarray
    v_mm_per_s: np.ndarray
    std_errors_mm_per_s: np.ndarray
    holds: tuple[tuple[int, int], ...]


def static_velocities(time, u, x, settle_s: float = 0.5, min_fit_s: float = 0.3) -> StaticVelocity:
    """The velocity of each hold of a constant command, after the lag has settled (6.5.1).

    For every run of constant u the first ``settle_s`` (several time constants) are
    dropped and the slope of x over the rest is estimated by linear regression
    (4.28)-(4.36) with its standard error; holds with less than ``min_fit_s`` left are
    skipped.

    Parameters
    ----------
    time, u, x : array_like
        The record: time [s], command [V], carriage position [mm].
    settle_s, min_fit_s : float
        The part of each hold dropped, and the least left to fit [s].

    Returns
    -------
    StaticVelocity
    """
    caller = "static_velocities"
    t, u, x = _time_series(time, u, x, caller)
    dt = float(np.median(np.diff(t)))
    skip = int(round(settle_s / dt))
    need = max(3, int(round(min_fit_s / dt)))
    levels, slopes, errors, holds = [], [], [], []
    for a, b in command_holds(u, skip + need):
        # the regression (4.36) of x on (t - mean t, 1): the columns are orthogonal, so the
        # slope and its standard error have closed forms
        tt, xx = t[a + skip:b], x[a + skip:b]
        tc = tt - tt.mean()
        sxx = float(tc @ tc)
        slope = float(tc @ (xx - xx.mean())) / sxx
        resid = xx - xx.mean() - slope * tc
        levels.append(u[a])
        slopes.append(slope)
        errors.append(float(np.sqrt((resid @ resid) / (tt.size - 2) / sxx)))
        holds.append((a, b))
    if len(levels) < 2:
        raise ValueError(f"{caller}: the record holds {len(levels)} constant command(s) long enough "
                         f"({settle_s + min_fit_s:g} s); at least two are needed")
    return StaticVelocity(np.array(levels), np.array(slopes), np.array(errors), tuple(holds))


@dataclass(frozen=True)
class DeadZoneFit:
    """The static velocity beyond the dead zone, v = k (u - sign(u) u0) (6.5.1).

    Attributes
    ----------
    k_mm_per_Vs, u0_V : float
        Slope and dead zone from one regression over both directions.
    k_std, u0_std : float
        Their standard errors.
    moving : ndarray of bool
        The holds used.
    sides : dict
        (k, u0) of each direction (``"positive"``, ``"negative"``) fitted alone, None
        where a direction has fewer than two moving holds.
    fit_percent : float
        The regression's fit (4.19).
    """

    k_mm_per_Vs: float
    u0_V: float
    k_std: float
    u0_std: float
    moving: np.ndarray
    sides: dict
    fit_percent: float

    def velocity(self, u) -> np.ndarray:
        """The static velocity of the fitted dead-zone model.

        Parameters
        ----------
        u : array_like
            Commands [V].

        Returns
        -------
        ndarray
            v [mm/s].
        """
        return self.k_mm_per_Vs * dead_zone(u, self.u0_V)


def fit_dead_zone(u_V, v_mm_per_s, moving_mm_per_s: float | None = None, moving_fraction: float = 0.1) -> DeadZoneFit:
    """Dead zone and slope by linear regression on the moving holds (6.5.1).

    The model v = k u - (k u0) sign(u) is linear in (k, k u0): phi = (u, -sign(u)).  u0
    and its standard error follow from the ratio of the two coefficients (delta method).

    Parameters
    ----------
    u_V, v_mm_per_s : array_like
        Commands and static velocities of the holds.
    moving_mm_per_s : float, optional
        A hold counts as moving when |v| exceeds this (default: ``moving_fraction`` of
        the largest |v|), which leaves out the creep near the breakaway.
    moving_fraction : float
        See ``moving_mm_per_s``.

    Returns
    -------
    DeadZoneFit
    """
    caller = "fit_dead_zone"
    u = _vector(u_V, "u_V", caller, 3)
    v = _vector(v_mm_per_s, "v_mm_per_s", caller, 3)
    if u.size != v.size:
        raise ValueError(f"{caller}: u_V has {u.size} values but v_mm_per_s has {v.size}")
    threshold = moving_fraction * np.max(np.abs(v)) if moving_mm_per_s is None else float(moving_mm_per_s)
    moving = (np.abs(v) > threshold) & (u != 0)
    if np.unique(u[moving]).size < 3:
        raise ValueError(f"{caller}: {int(moving.sum())} moving hold(s) at {np.unique(u[moving]).size} distinct "
                         "command(s); the slope k and the dead zone u0 need at least three")
    phi = np.column_stack([u[moving], -np.sign(u[moving])])
    reg = linear_regression(phi, v[moving], ("k", "k_u0"))
    k, c = reg.theta
    grad = np.array([-c / k**2, 1.0 / k])
    u0_std = float(np.sqrt(grad @ reg.covariance @ grad))
    sides = {}
    for name, mask in (("positive", moving & (u > 0)), ("negative", moving & (u < 0))):
        if np.unique(u[mask]).size >= 2:
            r = linear_regression(np.column_stack([u[mask], np.ones(mask.sum())]), v[mask], ("k", "c"))
            ks, cs = r.theta  # v = ks (u - u0) beyond +u0, v = ks (u + u0) beyond -u0
            sides[name] = (float(ks), float(-cs / ks if name == "positive" else cs / ks))
        else:
            sides[name] = None
    return DeadZoneFit(float(k), float(c / k), reg.std_error("k"), u0_std, moving, sides, reg.fit_percent)


# --- gray-box identification (thesis Examples 4.1 and 4.2, Section 6.5.2) -------------------------

def _servo_matrices(theta):
    return (np.array([[0.0, 1.0], [0.0, theta[0]]]), np.array([[0.0], [theta[1]]]),
            np.array([[1.0, 0.0]]), np.array([[0.0]]))


#: Example 4.1 (4.26): theta1 = -1/tau, theta2 = k/tau, theta3 = x(0); no process noise.
SERVO_OUTPUT_ERROR = GrayBoxModel(_servo_matrices, ("theta1", "theta2", "theta3"),
                                  initial_state=lambda th: [th[2], 0.0])
#: Example 4.2 (4.27): as 4.1 with process noise of intensity R1 = diag(theta4, theta5) on (x, v).
SERVO_INNOVATIONS = GrayBoxModel(_servo_matrices, ("theta1", "theta2", "theta3", "theta4", "theta5"),
                                 initial_state=lambda th: [th[2], 0.0],
                                 process_noise=lambda th: np.diag([th[3], th[4]]),
                                 positive=("theta4", "theta5"))


def measurement_noise_variance(x) -> float:
    """An estimate of the white measurement-noise variance of a smooth position record.

    The second difference of white noise has variance 6 sigma^2; the median absolute
    deviation keeps the few samples where the carriage accelerates from counting.

    Parameters
    ----------
    x : array_like
        The carriage position [mm], at least 10 samples.

    Returns
    -------
    float
        sigma^2 [mm^2].
    """
    x = _vector(x, "x", "measurement_noise_variance", 10)
    d2 = np.diff(x, 2)
    mad = np.median(np.abs(d2 - np.median(d2))) / _MAD_PER_SIGMA
    return float(max(mad, 1e-12) ** 2 / 6.0)


@dataclass(frozen=True)
class ServoIdentification:
    """k and tau of (5.37) from a gray-box fit, with their standard errors (delta method).

    Attributes
    ----------
    fit : GrayBoxFit
        The fit of theta.
    k_mm_per_Vs, tau_s : float
        The estimates.
    k_std, tau_std : float
        Their standard errors.
    covariance : ndarray
        The covariance of (k, tau).
    input_dead_zone_V : float
        The dead zone the command was passed through before the fit.
    """

    fit: GrayBoxFit
    k_mm_per_Vs: float
    tau_s: float
    k_std: float
    tau_std: float
    covariance: np.ndarray
    input_dead_zone_V: float = 0.0

    @property
    def model(self) -> ServoModel:
        """The identified servo."""
        return ServoModel(self.k_mm_per_Vs, self.tau_s)

    def confidence_intervals(self, level: float = 0.95) -> dict[str, tuple[float, float]]:
        """Intervals for k and tau from Student's t with N - p degrees of freedom.

        Parameters
        ----------
        level : float
            The confidence level, in (0, 1).

        Returns
        -------
        dict
            ``{"k_mm_per_Vs": (lo, hi), "tau_s": (lo, hi)}``.
        """
        if not 0.0 < level < 1.0:
            raise ValueError(f"confidence_intervals: level must lie in (0, 1), got {level!r}")
        dof = max(self.fit.residual.size - self.fit.theta.size, 1)
        t = float(stats.t.ppf(0.5 + level / 2.0, dof))
        return {"k_mm_per_Vs": (self.k_mm_per_Vs - t * self.k_std, self.k_mm_per_Vs + t * self.k_std),
                "tau_s": (self.tau_s - t * self.tau_std, self.tau_s + t * self.tau_std)}


def identify_servo(u, x, dt: float, form: str = "oe", measurement_noise_mm2: float | None = None,
                   input_dead_zone_V: float = 0.0, theta0=None) -> ServoIdentification:
    """Gray-box prediction-error fit of k and tau (thesis 6.5.2) from a servo record.

    Parameters
    ----------
    u, x : array_like
        The command [V] and the carriage position [mm] at the DAQ samples.
    dt : float
        The sample period [s].
    form : str
        ``"oe"`` (Example 4.1, simulation errors) or ``"innovations"`` (Example 4.2,
        one-step prediction errors of the Kalman predictor).
    measurement_noise_mm2 : float, optional
        R2 for the innovations form (default: :func:`measurement_noise_variance` of x).
    input_dead_zone_V : float
        If positive, the model is driven by ``dead_zone(u, input_dead_zone_V)``, the
        command after a dead zone known from the static test.
    theta0 : sequence, optional
        A start for theta (default: the nominal servo; the innovations form starts from
        the output-error estimate).

    Returns
    -------
    ServoIdentification
    """
    caller = "identify_servo"
    u = _vector(u, "u", caller, 20)
    x = _vector(x, "x", caller, 20)
    if u.size != x.size:
        raise ValueError(f"{caller}: u has {u.size} values but x has {x.size}")
    if np.ptp(u) == 0:
        raise IdentificationError(f"{caller}: the command u is constant ({u[0]:g} V): the record cannot "
                                  "identify the time constant tau (theta1) nor, with it, the gain k (theta2)")
    w = dead_zone(u, input_dead_zone_V) if input_dead_zone_V > 0 else u
    if np.ptp(w) == 0:
        raise IdentificationError(f"{caller}: the command stays inside the dead zone of {input_dead_zone_V:g} V: "
                                  "k and tau cannot be identified")
    if np.ptp(x) < 10 * np.sqrt(measurement_noise_variance(x)) + 1e-9:
        raise IdentificationError(f"{caller}: the carriage does not move (x spans {np.ptp(x):.3g} mm): "
                                  "k (theta2) cannot be identified")
    if theta0 is None:
        theta0 = [-1.0 / SERVO_NOMINAL.tau_s, SERVO_NOMINAL.k_mm_per_Vs / SERVO_NOMINAL.tau_s, float(x[0])]
    bounds = ([-1.0 / (0.2 * dt), -np.inf, -np.inf], [-1.0 / 100.0, np.inf, np.inf])
    if form == "oe":
        fit = fit_graybox(SERVO_OUTPUT_ERROR, w, x, dt, theta0, form="oe", bounds=bounds)
    elif form == "innovations":
        start = list(theta0)
        if len(start) == 3:
            oe = fit_graybox(SERVO_OUTPUT_ERROR, w, x, dt, start, form="oe", bounds=bounds)
            r2 = measurement_noise_variance(x) if measurement_noise_mm2 is None else measurement_noise_mm2
            start = list(oe.theta) + [r2, r2 * 1e4]
        r2 = measurement_noise_variance(x) if measurement_noise_mm2 is None else float(measurement_noise_mm2)
        fit = fit_graybox(SERVO_INNOVATIONS, w, x, dt, start, form="innovations", measurement_noise=r2,
                          bounds=(bounds[0] + [0.0, 0.0], bounds[1] + [np.inf, np.inf]))
    else:
        raise ValueError(f"{caller}: form must be 'oe' or 'innovations', got {form!r}")
    th1, th2 = fit.theta[0], fit.theta[1]
    k, tau = -th2 / th1, -1.0 / th1
    jac = np.array([[th2 / th1**2, -1.0 / th1], [1.0 / th1**2, 0.0]])  # d(k, tau)/d(theta1, theta2)
    cov = jac @ fit.covariance[:2, :2] @ jac.T
    return ServoIdentification(fit, float(k), float(tau), float(np.sqrt(cov[0, 0])), float(np.sqrt(cov[1, 1])),
                               cov, float(input_dead_zone_V))


# --- the servo with its non-ideal blocks, by variable projection --------------------------------

#: The parameters of :func:`rigtools.physics.servo.simulate_servo`'s model, nominal first.
_NOMINAL_NAMES = ("k_mm_per_Vs", "tau_s", "x0_mm", "v0_mm_per_s")


def projected_parameters(names) -> tuple[str, ...]:
    """The parameters :class:`ServoProjection` solves by linear least squares inside each evaluation.

    The simulation is linear in the start position x0; once the friction and the speed
    limit are written as commands (u0 in V, vmax / k in V) and the start velocity as
    v0 / k, homogeneous in the gain k (without friction also linear in v0).  Backlash
    breaks the homogeneity: then only x0 is projected.

    Parameters
    ----------
    names : iterable of str
        The model's parameters (``k_mm_per_Vs``, ``tau_s``, ``x0_mm``, ``v0_mm_per_s`` and
        the blocks' keywords of ``simulate_servo``: ``u0_V``, ``width_mm``, ...).

    Returns
    -------
    tuple of str
    """
    names = set(names)
    if "width_mm" in names:
        return ("x0_mm",)
    return ("k_mm_per_Vs", "x0_mm") + (() if "u0_V" in names else ("v0_mm_per_s",))


class ServoProjection:
    """The output-error fit of the servo model with non-ideal blocks on a record, by variable projection.

    The bounded search runs over ``space`` (tau and the blocks' parameters, with
    ``vmax_mm_per_s`` and ``v0_mm_per_s`` per unit gain where k is projected) through
    :func:`~rigtools.identification.search.multistart_least_squares`; the parameters of
    :func:`projected_parameters` are solved inside every evaluation (Golub and Pereyra;
    Ljung 1999, Sec. 10.1).

    Parameters
    ----------
    u, y : ndarray
        The command [V] and the carriage position [mm] of the part fitted.
    dt : float
        The sample period [s].
    space : ParameterSpace
        The searched parameters (every model parameter but the projected ones).
    penalty : float
        A gain of the wrong sign gives the residual ``penalty (std(y) + 1)`` everywhere.
    margin : float
        Starts are pulled this far (relative to the bounds' span) inside the bounds.
    """

    def __init__(self, u, y, dt: float, space: ParameterSpace, penalty: float = 10.0, margin: float = 1e-6):
        self.u, self.y, self.dt, self.m = np.asarray(u, float), np.asarray(y, float), float(dt), len(y)
        self.space, self.penalty, self.margin = space, float(penalty), float(margin)
        self.nl = list(space.names)
        self.lin = projected_parameters(self.nl)
        self.homogeneous = "k_mm_per_Vs" in self.lin
        self.linear = "v0_mm_per_s" in self.lin
        self.lower = space.to_internal({p.name: p.lower for p in space.parameters})
        self.upper = space.to_internal({p.name: p.upper for p in space.parameters})

    def start(self, params) -> np.ndarray:
        """The search vector for full parameters (missing ones at their no-effect values).

        Parameters
        ----------
        params : mapping
            Parameters by name, in their own units.

        Returns
        -------
        ndarray
            In the search's coordinates, inside the bounds.
        """
        k = params.get("k_mm_per_Vs", 1)
        z = []
        for p in self.space.parameters:
            v = params.get(p.name, p.no_effect if p.no_effect is not None else 0)
            if self.homogeneous and p.name in ("vmax_mm_per_s", "v0_mm_per_s"):
                v = v / k
            z.append(v)
        span = self.upper - self.lower
        return np.clip(np.array(z, dtype=float), self.lower + self.margin * span, self.upper - self.margin * span)

    def evaluate(self, z):
        """Residual and full parameters at a search vector.

        Parameters
        ----------
        z : array_like
            The searched parameters, in the space's order.

        Returns
        -------
        residual : ndarray
            y minus the model.
        params : dict
            Every parameter of the model, in its own units.
        """
        p = dict(zip(self.nl, z))
        tau = p["tau_s"]
        v0 = 0 if self.linear else p.get("v0_mm_per_s", 0)
        vmax = p.get("vmax_mm_per_s")
        blocks = {n: v for n, v in p.items() if n not in _NOMINAL_NAMES}
        unit = simulate_servo(self.u, self.dt, 1 if self.homogeneous else p["k_mm_per_Vs"], tau, 0, v0, **blocks)
        y = self.y
        params = dict(p)
        if not self.homogeneous:
            params["x0_mm"] = x0 = float(np.mean(y - unit))
            return y - unit - x0, params
        cols = [unit, np.ones(self.m)]
        if self.linear:
            cols.append(simulate_servo(np.zeros(self.m), self.dt, 1, tau, 0, 1))  # the free response to v0
        gram = np.array([[a @ b for b in cols] for a in cols])
        rhs = np.array([a @ y for a in cols])
        try:
            coef = np.linalg.solve(gram, rhs)
        except np.linalg.LinAlgError:
            coef = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)[0]
        k = float(coef[0])
        residual = y - sum(c * col for c, col in zip(coef, cols))
        params["k_mm_per_Vs"], params["x0_mm"] = k, float(coef[1])
        params["v0_mm_per_s"] = float(coef[2]) if self.linear else v0 * k
        if vmax is not None:
            params["vmax_mm_per_s"] = vmax * k
        if k <= 0:  # a gain of the wrong sign
            residual = np.full_like(y, self.penalty * (np.std(y) + 1))
        return residual, params

    def cost(self, z) -> float:
        """The sum of squared residuals at a search vector.

        Parameters
        ----------
        z : array_like

        Returns
        -------
        float
        """
        r = self.evaluate(z)[0]
        return float(r @ r)

    def solve(self, starts, max_nfev: int, tolerance: float) -> np.ndarray:
        """The bounded search from the given starts; the lowest cost wins.

        Parameters
        ----------
        starts : iterable of array_like
            Search vectors (:meth:`start`).
        max_nfev : int
            Evaluations per start.
        tolerance : float
            ``ftol`` and ``xtol`` of ``scipy.optimize.least_squares``.

        Returns
        -------
        ndarray
            The best search vector.
        """
        result = multistart_least_squares(lambda values: self.evaluate(self.space.to_internal(values))[0],
                                          self.space, [self.space.from_internal(z) for z in starts],
                                          max_nfev=max_nfev, ftol=tolerance, xtol=tolerance)
        return result.internal
