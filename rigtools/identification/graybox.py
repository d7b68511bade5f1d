"""Gray-box identification: a prediction-error fit of a parameterised continuous-time model.

The model structure is the thesis's Section 4.3.2 (the ``idgrey`` structure of
Ljung's System Identification Toolbox): a continuous-time state-space model
whose matrices are functions of a parameter vector theta,

    dx/dt = A(theta) x + B(theta) u + w,      y = C(theta) x + D(theta) u + v,
    x(0) = x0(theta),                                                  (4.26, 4.27)

sampled with a zero-order hold on the input (4.8)-(4.10).  Two forms of the
predictor are fitted by minimising the sum of squared prediction errors
(4.17)-(4.18) with :func:`scipy.optimize.least_squares`:

``form="oe"`` (output error, Example 4.1)
    the process noise w is taken to be zero; the prediction is the simulation
    of the sampled model from the input and x0(theta).
``form="innovations"`` (Example 4.2)
    w is white with intensity R1(theta), v white with known variance R2 per
    sample; the predictor is the stationary Kalman filter of the sampled model,

        xhat[n+1] = Phi xhat[n] + Gamma u[n] + K (y[n] - C xhat[n] - D u[n]),

    with the gain K(theta) from the Riccati equation of the sampled model (the
    sampled counterpart of (4.14)-(4.15); the process-noise covariance over one
    sample comes from R1 by Van Loan's method).

Both predictors are linear time-invariant filters of (u, y), so they are run
with :func:`scipy.signal.lfilter`: 10^5 samples take milliseconds.  The
parameter covariance is sigma^2 (J^T J)^-1 from the Jacobian J of the
prediction errors at the optimum, with sigma^2 the residual variance (Ljung
1999, Sec. 9.3); it presumes white prediction errors, which the
innovations form aims for and the output-error form does not (check with
:func:`rigtools.diagnosis.statistics.whiteness`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import control as ct
import numpy as np
from scipy import linalg, signal, stats
from scipy.optimize import least_squares

from rigtools.fit import fit_percent as _fit_percent

__all__ = ["IdentificationError", "GrayBoxModel", "GrayBoxFit", "fit_graybox", "sampled_noise_covariance",
           "sampled_kalman_gain", "continuous_kalman_gain"]

_FORMS = ("oe", "innovations")


class IdentificationError(ValueError):
    """The data cannot identify the model's parameters; the message says which and why."""


@dataclass(frozen=True)
class GrayBoxModel:
    """A continuous-time state-space model parameterised by ``theta`` (thesis Sec. 4.3.2).

    Parameters
    ----------
    matrices : callable ``theta -> (A, B, C, D)``, continuous time; one output (C has one
        row), any number of inputs.
    names : the names of the entries of theta, in order.
    initial_state : callable ``theta -> x0`` (default: the zero state), as (4.26c).
    process_noise : callable ``theta -> R1``, the intensity of the white process noise w
        on the states (4.27d); needed for ``form="innovations"``.
    positive : names of parameters fitted on a log scale (noise intensities, say), which
        keeps them positive; their confidence intervals are then asymmetric.
    """

    matrices: Callable
    names: tuple[str, ...]
    initial_state: Callable | None = None
    process_noise: Callable | None = None
    positive: tuple[str, ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "positive", tuple(self.positive))
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"GrayBoxModel: duplicate parameter names in {self.names}")
        unknown = [p for p in self.positive if p not in self.names]
        if unknown:
            raise ValueError(f"GrayBoxModel: positive names {unknown} are not parameters {self.names}")

    def continuous(self, theta):
        """(A, B, C, D) as 2-D float arrays, checked for consistent shapes."""
        a, b, c, d = (np.atleast_2d(np.asarray(m, dtype=float)) for m in self.matrices(np.asarray(theta, float)))
        n = a.shape[0]
        if a.shape != (n, n) or b.shape[0] != n or c.shape != (1, n) or d.shape != (1, b.shape[1]):
            raise ValueError(f"GrayBoxModel: inconsistent matrices A{a.shape}, B{b.shape}, C{c.shape}, "
                             f"D{d.shape} (one output, C of shape (1, {n}))")
        return a, b, c, d

    def x0(self, theta, n: int):
        if self.initial_state is None:
            return np.zeros(n)
        x0 = np.asarray(self.initial_state(np.asarray(theta, float)), dtype=float).ravel()
        if x0.size != n:
            raise ValueError(f"GrayBoxModel: initial_state gives {x0.size} values for {n} states")
        return x0

    def sampled(self, theta, dt: float):
        """The zero-order-hold sampled model (4.8)-(4.9): (Phi, Gamma, C, D)."""
        a, b, c, d = self.continuous(theta)
        phi, gamma, c, d, _ = signal.cont2discrete((a, b, c, d), dt, method="zoh")
        return phi, gamma, c, d


def sampled_noise_covariance(a, r1, dt: float):
    """Covariance of the state noise accumulated over one sample, int_0^T e^{As} R1 e^{A's} ds.

    Van Loan's method: one matrix exponential of [[-A, R1], [0, A']] T.

    Parameters
    ----------
    a : array_like
        The continuous A.
    r1 : array_like
        The process-noise intensity R1.
    dt : float
        The sample period [s].

    Returns
    -------
    ndarray
    """
    a = np.atleast_2d(np.asarray(a, float))
    r1 = np.atleast_2d(np.asarray(r1, float))
    n = a.shape[0]
    m = np.zeros((2 * n, 2 * n))
    m[:n, :n], m[:n, n:], m[n:, n:] = -a, r1, a.T
    e = linalg.expm(m * dt)
    phi = e[n:, n:].T
    q = phi @ e[:n, n:]
    return 0.5 * (q + q.T)


def sampled_kalman_gain(a, c, r1, r2: float, dt: float) -> np.ndarray:
    """The one-step predictor gain of the sampled model (what the innovations form uses).

    The state noise over a sample is Q = int_0^T e^{As} R1 e^{A's} ds
    (:func:`sampled_noise_covariance`); with Phi = e^{AT} and the variance R2 of a
    sample's measurement noise, K = Phi P C' (C P C' + R2)^-1 with P from the discrete
    Riccati equation (python-control's ``dlqe``).

    Parameters
    ----------
    a : array_like
        The continuous A.
    c : array_like
        The output matrix.
    r1 : array_like
        R1.
    r2 : float
        R2, per sample.
    dt : float

    Returns
    -------
    ndarray
    """
    a = np.atleast_2d(np.asarray(a, float))
    c = np.atleast_2d(np.asarray(c, float))
    n = a.shape[0]
    phi = signal.cont2discrete((a, np.zeros((n, 1)), c, np.zeros((c.shape[0], 1))), dt, method="zoh")[0]
    q = sampled_noise_covariance(a, r1, dt)
    gain, _, _ = ct.dlqe(phi, np.eye(n), c, q, np.array([[float(r2)]]))
    return np.asarray(gain).reshape(n)


def continuous_kalman_gain(a, c, r1, r2: float, dt: float):
    """The thesis's route: K of (4.14)-(4.15) for the continuous model, then (4.9).

    The measurement noise of variance R2 per sample is white noise of intensity R2 T;
    K = P C' (R2 T)^-1 with P from the continuous Riccati equation (python-control's
    ``lqe``), and the gain of the sampled model K~ = int_0^T e^{At} dt K (4.9).
    Returns ``(K, K~)``.

    Parameters
    ----------
    a : array_like
        The continuous A.
    c : array_like
        The output matrix.
    r1 : array_like
        R1.
    r2 : float
        R2, per sample.
    dt : float

    Returns
    -------
    K, K_tilde : ndarray
    """
    a = np.atleast_2d(np.asarray(a, float))
    c = np.atleast_2d(np.asarray(c, float))
    n = a.shape[0]
    gain, _, _ = ct.lqe(a, np.eye(n), c, np.atleast_2d(np.asarray(r1, float)), np.array([[float(r2) * dt]]))
    gain = np.asarray(gain).reshape(n, 1)
    # K~ is the input matrix of the zero-order-hold sampling of (A, K)
    sampled = signal.cont2discrete((a, gain, c, np.zeros((c.shape[0], 1))), dt, method="zoh")[1]
    return gain.ravel(), sampled.ravel()


def _filter_outputs(f, inputs, c, feedthrough, x0, sequences):
    """Output of x[n+1] = F x[n] + sum_j g_j s_j[n], y[n] = C x[n] + sum_j d_j s_j[n], x[0] = x0,
    computed with lfilter (one transfer function per input and one for the initial state)."""
    n_samples = sequences[0].size
    den = np.real(np.poly(f))
    out = np.zeros(n_samples)
    for g, d, s in zip(inputs, feedthrough, sequences):
        num, _ = signal.ss2tf(f, g.reshape(-1, 1), c, np.array([[d]]))
        out += signal.lfilter(num[0], den, s)
    if np.any(x0):
        # C F^n x0 is the impulse response of (F, F x0, C, C x0)
        num, _ = signal.ss2tf(f, (f @ x0).reshape(-1, 1), c, (c @ x0).reshape(1, 1))
        impulse = np.zeros(n_samples)
        impulse[0] = 1.0
        out += signal.lfilter(num[0], den, impulse)
    return out


@dataclass(frozen=True)
class GrayBoxFit:
    """The result of :func:`fit_graybox`.

    Attributes
    ----------
    model, form, dt : what was fitted, how, and the sample period [s].
    names, theta : parameter names and estimates.
    covariance : sigma^2 (J^T J)^-1 in the parameters themselves (delta method for the
        log-scale ones).
    sigma : rms prediction error, N / (N - p) corrected.
    residual : the prediction errors at the estimate (one-step for ``"innovations"``).
    y_prediction, y_simulation : the model's one-step prediction and its simulation from the
        input alone (equal for ``"oe"``).
    kalman_gain : K(theta) of the sampled predictor, or None for ``"oe"``.
    fit_percent_prediction, fit_percent_simulation : the fit (4.19) of either, on the data fitted.
    at_limit : log-scale parameters (noise intensities) the fit drove so low that the prediction no
        longer depends on them: estimates of "none", without standard error or interval (nan).
    """

    model: GrayBoxModel
    form: str
    dt: float
    names: tuple[str, ...]
    theta: np.ndarray
    covariance: np.ndarray
    sigma: float
    residual: np.ndarray
    y_prediction: np.ndarray
    y_simulation: np.ndarray
    kalman_gain: np.ndarray | None
    fit_percent_prediction: float
    fit_percent_simulation: float
    n_evaluations: int = 0
    _internal_cov: np.ndarray | None = field(default=None, repr=False)
    at_limit: tuple[str, ...] = ()

    @property
    def parameters(self) -> dict[str, float]:
        return {n: float(t) for n, t in zip(self.names, self.theta)}

    @property
    def std_errors(self) -> dict[str, float]:
        return {n: float(s) for n, s in zip(self.names, np.sqrt(np.diag(self.covariance)))}

    @property
    def fit_percent(self) -> float:
        """The fit (4.19) of the predictor that was fitted (prediction; = simulation for "oe")."""
        return self.fit_percent_prediction

    def confidence_intervals(self, level: float = 0.95) -> dict[str, tuple[float, float]]:
        """Two-sided intervals from Student's t with N - p degrees of freedom; log-scale
        parameters get theirs on the log scale, mapped back."""
        if not 0.0 < level < 1.0:
            raise ValueError(f"confidence_intervals: level must lie in (0, 1), got {level!r}")
        dof = max(self.residual.size - self.theta.size, 1)
        t = float(stats.t.ppf(0.5 + level / 2.0, dof))
        se_internal = np.sqrt(np.diag(self._internal_cov))
        out = {}
        for i, name in enumerate(self.names):
            if name in self.model.positive:
                lo, hi = np.log(self.theta[i]) - t * se_internal[i], np.log(self.theta[i]) + t * se_internal[i]
                out[name] = (float(np.exp(np.clip(lo, -700.0, 700.0))), float(np.exp(np.clip(hi, -700.0, 700.0))))
            else:
                out[name] = (float(self.theta[i] - t * se_internal[i]), float(self.theta[i] + t * se_internal[i]))
        return out

    def table(self, level: float = 0.95, digits: int = 4) -> str:
        ci = self.confidence_intervals(level)
        se = self.std_errors
        rows = [f"{n:>8s} = {self.parameters[n]:.{digits}g}   at its lower limit: no influence on the prediction"
                if n in self.at_limit else
                f"{n:>8s} = {self.parameters[n]:.{digits}g}   +- {se[n]:.2g}   "
                f"{100 * level:g} % CI [{ci[n][0]:.{digits}g}, {ci[n][1]:.{digits}g}]" for n in self.names]
        rows.append(f"{'fit':>8s} = {self.fit_percent_prediction:.2f} % (prediction), "
                    f"{self.fit_percent_simulation:.2f} % (simulation)")
        return "\n".join(rows)


def _as_input(u, n_expected=None):
    u = np.asarray(u, dtype=float)
    if u.ndim == 1:
        u = u[:, None]
    if u.ndim != 2:
        raise ValueError(f"fit_graybox: u must be 1-D or (N, inputs), got shape {u.shape}")
    if n_expected is not None and u.shape[0] != n_expected:
        raise ValueError(f"fit_graybox: u has {u.shape[0]} samples but y has {n_expected}")
    return u


def _predict(model: GrayBoxModel, theta, u, y, dt, form, r2):
    """Prediction, simulation and Kalman gain of the model at ``theta``."""
    phi, gamma, c, d = model.sampled(theta, dt)
    n = phi.shape[0]
    x0 = model.x0(theta, n)
    sequences = [u[:, j] for j in range(u.shape[1])]
    simulation = _filter_outputs(phi, [gamma[:, j] for j in range(u.shape[1])], c, d[0], x0, sequences)
    if form == "oe":
        return simulation, simulation, None
    a = model.continuous(theta)[0]
    q = sampled_noise_covariance(a, model.process_noise(np.asarray(theta, float)), dt)
    if not np.all(np.isfinite(q)):
        raise ValueError("the sampled process-noise covariance is not finite")
    gain, _, _ = ct.dlqe(phi, np.eye(n), c, q, np.array([[r2]]))
    gain = np.asarray(gain).reshape(n)  # = sampled_kalman_gain(a, c, R1, r2, dt)
    f = phi - np.outer(gain, c[0])
    inputs = [gamma[:, j] - gain * d[0, j] for j in range(u.shape[1])] + [gain]
    prediction = _filter_outputs(f, inputs, c, list(d[0]) + [0.0], x0, sequences + [y])
    return prediction, simulation, gain


def fit_graybox(model: GrayBoxModel, u, y, dt: float, theta0, form: str = "oe",
                measurement_noise: float | None = None, bounds=None) -> GrayBoxFit:
    """Prediction-error estimate (4.18) of the parameters of ``model`` from input ``u`` and output ``y``.

    Parameters
    ----------
    model : the parameterised structure.
    u : input samples, (N,) or (N, inputs), held between samples (zero-order hold).
    y : output samples (N,), in the units of the model's output.
    dt : the sample period [s].
    theta0 : the starting point, one value per name.
    form : ``"oe"`` (Example 4.1) or ``"innovations"`` (Example 4.2).
    measurement_noise : the known variance R2 of the output noise per sample (output units
        squared); required for ``"innovations"``.
    bounds : optional ``(lower, upper)`` sequences (natural units; ignored for log-scale
        parameters, which are positive).

    Raises
    ------
    ValueError
        On inputs of the wrong shape, non-finite data, too few samples, a constant output.
    IdentificationError
        When the data cannot identify every parameter (constant input, or a Jacobian
        without full rank at the estimate): the message names the parameters.
    """
    if form not in _FORMS:
        raise ValueError(f"fit_graybox: form must be one of {_FORMS}, got {form!r}")
    y = np.asarray(y, dtype=float)
    if y.ndim != 1:
        raise ValueError(f"fit_graybox: y must be one-dimensional, got shape {y.shape}")
    u = _as_input(u, y.size)
    names = model.names
    theta0 = np.asarray(theta0, dtype=float).ravel()
    p = len(names)
    if theta0.size != p:
        raise ValueError(f"fit_graybox: theta0 has {theta0.size} values for the {p} parameters {names}")
    if not (np.isfinite(dt) and dt > 0):
        raise ValueError(f"fit_graybox: dt must be a positive number of seconds, got {dt!r}")
    for label, arr in (("u", u), ("y", y), ("theta0", theta0)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"fit_graybox: {label} contains NaN or infinite values")
    if y.size < max(20, 10 * p):
        raise ValueError(f"fit_graybox: {y.size} samples are too few to identify {p} parameters "
                         f"(at least {max(20, 10 * p)})")
    if np.ptp(y) == 0:
        raise ValueError("fit_graybox: the output y is constant; there is nothing to identify")
    if np.all(u == 0):
        raise IdentificationError(f"fit_graybox: the input u is zero throughout; the record cannot identify "
                                  f"how the model responds to it ({', '.join(names)})")
    if form == "innovations":
        if model.process_noise is None:
            raise ValueError("fit_graybox: form='innovations' needs a model with process_noise (R1)")
        if measurement_noise is None or not (np.isfinite(measurement_noise) and measurement_noise > 0):
            raise ValueError("fit_graybox: form='innovations' needs the known measurement-noise variance R2 > 0, "
                             f"got {measurement_noise!r}")
    log = np.array([n in model.positive for n in names])
    if np.any(theta0[log] <= 0):
        raise ValueError(f"fit_graybox: the log-scale parameters {[n for n, l in zip(names, log) if l]} "
                         "need positive starting values")
    # log-scale parameters stay within e^-60..e^60 of their start, which keeps exp() finite
    z_log = np.log(np.where(log, theta0, 1.0))
    lower = np.where(log, z_log - 60.0, -np.inf)
    upper = np.where(log, z_log + 60.0, np.inf)
    if bounds is not None:
        lower = np.where(log, lower, np.asarray(bounds[0], float))
        upper = np.where(log, upper, np.asarray(bounds[1], float))
    to_theta = lambda z: np.where(log, np.exp(np.where(log, z, 0.0)), z)  # noqa: E731
    z0 = np.where(log, np.log(np.where(log, theta0, 1.0)), theta0)
    span = np.where(np.isfinite(upper - lower), upper - lower, 1.0)
    z0 = np.clip(z0, lower + 1e-9 * span, upper - 1e-9 * span)
    r2 = None if measurement_noise is None else float(measurement_noise)
    count = [0]

    penalty = np.full(y.size, 1e6 * (np.std(y) + 1.0))

    def residual(z):
        count[0] += 1
        try:
            pred, _, _ = _predict(model, to_theta(z), u, y, dt, form, r2)
        except (ValueError, np.linalg.LinAlgError, ct.ControlArgument):
            return penalty  # a Riccati equation without a stabilising solution
        e = y - pred
        return e if np.all(np.isfinite(e)) else penalty

    res = least_squares(residual, z0, bounds=(lower, upper), x_scale="jac", method="trf",
                        xtol=1e-10, ftol=1e-10, gtol=1e-10, max_nfev=200 * (p + 1))
    theta = to_theta(res.x)
    jac = res.jac
    # rank: singular values of the column-normalised Jacobian
    norms = np.linalg.norm(jac, axis=0)
    # a noise intensity (log scale) driven to where it no longer matters is an estimate of
    # "none": it is reported at its limit, without a standard error; any other parameter
    # the prediction does not depend on is not identified
    vanished = norms <= 1e-9 * max(float(norms.max()), 1e-300)
    lost = [n for n, v, l in zip(names, vanished, log) if v and not l]
    if lost:
        raise IdentificationError(f"fit_graybox: the record cannot identify {', '.join(lost)}: "
                                  "the prediction does not depend on them")
    keep = ~vanished
    scaled = jac[:, keep] / norms[keep]
    _, sv, vt = np.linalg.svd(scaled, full_matrices=False)
    if sv[-1] < 1e-7 * sv[0]:
        kept = [n for n, k in zip(names, keep) if k]
        involved = [n for n, w in zip(kept, np.abs(vt[-1])) if w > 0.3]
        raise IdentificationError(f"fit_graybox: the record cannot identify {', '.join(involved)} "
                                  f"separately (the Jacobian is rank deficient, condition {sv[0] / sv[-1]:.1e})")
    n = y.size
    e = res.fun
    sigma2 = float(e @ e) / (n - int(keep.sum()))
    cov_internal = np.full((p, p), np.nan)
    cov_internal[np.ix_(keep, keep)] = (sigma2 * np.linalg.inv(scaled.T @ scaled)
                                        / np.outer(norms[keep], norms[keep]))
    deriv = np.where(log, theta, 1.0)  # d theta / d z
    cov = cov_internal * np.outer(deriv, deriv)
    pred, sim, gain = _predict(model, theta, u, y, dt, form, r2)
    return GrayBoxFit(model, form, float(dt), names, theta, cov, float(np.sqrt(sigma2)), y - pred, pred, sim,
                      gain, _fit_percent(y, pred), _fit_percent(y, sim), count[0], cov_internal,
                      tuple(n for n, v in zip(names, vanished) if v))
