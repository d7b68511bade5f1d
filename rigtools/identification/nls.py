"""Nonlinear least squares, thesis Section 4.6, eqs. (4.65)-(4.89).

The problem (4.65)/(4.68) is ``min_x g(x) = 1/2 ||G(x)||^2`` for a vector of
residuals ``G(x) = (g_1(x), ..., g_m(x))`` (4.67).  A second-order Taylor
model of ``g`` about ``x_k`` (4.69) with the Hessian approximated by its
first term, ``H ~ J^T J`` (4.79), and the gradient ``J^T G`` (4.80) gives the
normal equations of the step, ``J^T G + J^T J d = 0`` (4.81):

* :func:`gauss_newton` solves ``J d = -G`` in the least-squares sense (4.82)
  and steps ``x + t d`` (4.74), ``t`` from a backtracking line search (or 1);
* :func:`levenberg_marquardt` solves ``(J^T J + lambda I) d = -J^T G`` (4.83),
  with ``lambda`` started above the smallest eigenvalue of ``J^T J`` as the
  thesis's reference proposes and adapted so that every accepted step lowers
  ``g`` (4.84) (the gain-ratio rule of Nocedal and Wright, Ch. 10).

These two are teaching implementations that record their iterates.  In
practice the book fits through :func:`fit_curve`, the curve fit of Section
4.6.1, ``g_l(x) = y_l - gamma_l(x, u_l)`` (4.88), solved by
``scipy.optimize.least_squares``, with the parameter covariance
``sigma^2 (J^T J)^-1`` at the solution; a bounded search from several starts
goes through :func:`rigtools.identification.search.multistart_least_squares`,
and :func:`curve_fit_at` gives the same summary at the point it found.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from scipy.optimize import least_squares

from rigtools.fit import fit_percent

__all__ = [
    "NLSResult",
    "CurveFit",
    "numerical_jacobian",
    "gauss_newton",
    "levenberg_marquardt",
    "fit_curve",
    "curve_fit_at",
]

#: Relative tolerance of the rank test of the column-normalised Jacobian (above the error of a
#: finite-difference Jacobian).
_RANK_RTOL = 1e-6
#: A parameter takes part in a direction the data do not see if its share exceeds this fraction.
_NULL_SHARE = 0.1


@dataclass(frozen=True)
class NLSResult:
    """Outcome of :func:`gauss_newton` or :func:`levenberg_marquardt`.

    Attributes
    ----------
    x : ndarray
        The last iterate.
    cost : float
        ``g(x) = 1/2 ||G(x)||^2`` there (4.68).
    iterations : int
        Number of steps taken.
    converged : bool
        True if a tolerance was met (not the iteration limit or a failure).
    message : str
        Why the iteration stopped.
    path : ndarray
        Iterates ``x_0, x_1, ...``, shape (iterations + 1, n).
    costs : ndarray
        ``g`` at each iterate.
    damping : ndarray
        ``lambda_k`` of each step (Levenberg-Marquardt), else the step lengths ``t``.
    """

    x: np.ndarray
    cost: float
    iterations: int
    converged: bool
    message: str
    path: np.ndarray
    costs: np.ndarray
    damping: np.ndarray


@dataclass(frozen=True)
class CurveFit:
    """A curve fit ``y = gamma(x, u) + e`` (4.85) solved by least squares.

    Attributes
    ----------
    names : tuple of str
        Parameter names.
    x : ndarray
        The estimate.
    covariance : ndarray
        ``sigma^2 (J^T J)^-1`` at the estimate (weighted residuals).
    sigma : float
        Rms of the weighted residual, ``sqrt(2 g / (m - n))``.
    residual : ndarray
        ``y - gamma(x, u)`` (4.88), unweighted.
    fit_percent : float
        The fit (4.19) on the data fitted.
    cost : float
        ``1/2 ||G||^2`` of the weighted residual.
    nfev : int
        Model evaluations.
    jacobian : ndarray
        ``J`` of the weighted residual at the estimate.
    """

    names: tuple[str, ...]
    x: np.ndarray
    covariance: np.ndarray
    sigma: float
    residual: np.ndarray
    fit_percent: float
    cost: float
    nfev: int
    jacobian: np.ndarray

    @property
    def std_errors(self) -> np.ndarray:
        """Standard errors of the parameters, the root of the covariance's diagonal."""
        return np.sqrt(np.diag(self.covariance))

    def __getitem__(self, name: str) -> float:
        return float(self.x[self.names.index(name)])

    def std_error(self, name: str) -> float:
        """The standard error of parameter ``name``.

        Parameters
        ----------
        name : str
            A parameter's name.

        Returns
        -------
        float
        """
        return float(self.std_errors[self.names.index(name)])

    @property
    def parameters(self) -> dict[str, float]:
        """The estimate by name."""
        return {n: float(v) for n, v in zip(self.names, self.x)}


def _vector(x0, caller: str) -> np.ndarray:
    x = np.array(x0, dtype=float).ravel()
    if x.size == 0:
        raise ValueError(f"{caller}: the start x0 is empty")
    if not np.all(np.isfinite(x)):
        raise ValueError(f"{caller}: the start x0 must be finite, got {x0!r}")
    return x


def _residual(residual, x, caller: str) -> np.ndarray:
    g = np.asarray(residual(x), dtype=float).ravel()
    if not np.all(np.isfinite(g)):
        raise ValueError(f"{caller}: the residual is not finite at x = {x!r}")
    return g


def numerical_jacobian(residual: Callable, x, step: float | None = None) -> np.ndarray:
    """Jacobian (4.77) of ``residual`` at ``x`` by central differences.

    The step of parameter ``j`` is ``step * max(1, |x_j|)``, by default the cube
    root of the machine epsilon, the step that balances truncation and rounding
    for central differences.

    Parameters
    ----------
    residual : callable
        ``G(x)``, a vector of m values.
    x : array_like
        The point, n values.
    step : float, optional
        The relative step.

    Returns
    -------
    ndarray
        ``J``, shape (m, n).
    """
    x = _vector(x, "numerical_jacobian")
    h0 = np.cbrt(np.finfo(float).eps) if step is None else float(step)
    if not h0 > 0:
        raise ValueError("numerical_jacobian: step must be positive")
    columns = []
    for j in range(x.size):
        h = h0 * max(1.0, abs(x[j]))
        up, down = x.copy(), x.copy()
        up[j] += h
        down[j] -= h
        columns.append((np.asarray(residual(up), float).ravel() - np.asarray(residual(down), float).ravel())
                       / (2 * h))
    return np.column_stack(columns)


def _trial_cost(residual, x):
    """Residual and cost at a trial point; an infinite cost where the model cannot be evaluated."""
    try:
        g = np.asarray(residual(x), float).ravel()
    except (ValueError, ArithmeticError):
        return None, np.inf
    if not np.all(np.isfinite(g)):
        return None, np.inf
    return g, 0.5 * float(g @ g)


def _jacobian(jac, residual, x):
    return numerical_jacobian(residual, x) if jac is None else np.asarray(jac(x), dtype=float)


def gauss_newton(residual: Callable, x0, jac: Callable | None = None, max_iterations: int = 50,
                 xtol: float = 1e-10, ftol: float = 1e-12, line_search: bool = True) -> NLSResult:
    """Gauss-Newton iteration (4.81)-(4.82) for ``min 1/2 ||residual(x)||^2``.

    Parameters
    ----------
    residual : callable
        ``G(x)``, a vector of m residuals (4.67).
    x0 : array_like
        Start.
    jac : callable, optional
        ``J(x)`` (m, n); numerical (central differences) if None, as the thesis does.
    max_iterations : int
        The most steps.
    xtol, ftol : float
        Stop when the step, or the relative decrease of the cost, falls below these.
    line_search : bool
        Halve the step length ``t`` (4.74) until ``g`` falls (Armijo);
        with False the full step ``t = 1`` is always taken.

    Returns
    -------
    NLSResult

    Notes
    -----
    Where ``J^T J`` is singular the least-squares step of (4.82) is the minimum-norm
    one; the method then still fails to make progress, which
    :func:`levenberg_marquardt` remedies.
    """
    x = _vector(x0, "gauss_newton")
    g_vec = _residual(residual, x, "gauss_newton")
    cost = 0.5 * float(g_vec @ g_vec)
    path, costs, steps = [x.copy()], [cost], []
    message, converged = "iteration limit reached", False
    for _ in range(int(max_iterations)):
        jmat = _jacobian(jac, residual, x)
        d, *_ = np.linalg.lstsq(jmat, -g_vec, rcond=None)  # (4.82)
        slope = float((jmat.T @ g_vec) @ d)                 # directional derivative of g
        t = 1.0
        while True:
            x_new = x + t * d
            g_new, cost_new = _trial_cost(residual, x_new)
            if not line_search or cost_new <= cost + 1e-4 * t * slope or t < 1e-10:
                break
            t *= 0.5
        if not np.isfinite(cost_new):
            message = "the next iterate leaves the region where the model can be evaluated"
            break
        if line_search and cost_new > cost:
            message = "no step along the Gauss-Newton direction lowers the cost"
            break
        dx = x_new - x
        x, g_vec, old, cost = x_new, g_new, cost, cost_new
        path.append(x.copy())
        costs.append(cost)
        steps.append(t)
        if np.linalg.norm(dx) <= xtol * (np.linalg.norm(x) + xtol):
            message, converged = "step below xtol", True
            break
        if 0.0 <= old - cost <= ftol * max(old, 1e-300):
            message, converged = "relative decrease of the cost below ftol", True
            break
    return NLSResult(x, cost, len(steps), converged, message, np.array(path), np.array(costs),
                     np.array(steps))


def levenberg_marquardt(residual: Callable, x0, jac: Callable | None = None, lambda0: float | None = None,
                        max_iterations: int = 200, xtol: float = 1e-10, ftol: float = 1e-12,
                        gtol: float = 1e-12, scaling: str = "identity") -> NLSResult:
    """Levenberg-Marquardt iteration (4.83) for ``min 1/2 ||residual(x)||^2``.

    Parameters
    ----------
    residual, x0, jac
        As for :func:`gauss_newton`.
    lambda0 : float, optional
        The first damping; by default ``max(|smallest eigenvalue of J^T J|,
        1e-3 max diag(J^T J))`` at ``x0``, i.e. above the smallest eigenvalue as the
        thesis proposes (Lundgren et al.), and not vanishing when that is zero.
    max_iterations : int
        The most steps tried.
    xtol, ftol, gtol : float
        Stop when the step, the relative decrease of the cost or the gradient falls below these.
    scaling : str
        ``"identity"`` for ``lambda I`` as in (4.83), or ``"marquardt"`` for
        ``lambda diag(J^T J)``, which makes the step independent of parameter units.

    Returns
    -------
    NLSResult

    Notes
    -----
    A step is accepted only if it lowers ``g`` (4.84).  The damping follows the gain
    ratio ``rho`` (actual over predicted decrease): after an accepted step
    ``lambda *= max(1/3, 1 - (2 rho - 1)^3)``, after a rejected one ``lambda *= nu``
    and ``nu *= 2`` (Nocedal and Wright 2006, Sec. 10.3; Madsen, Nielsen and
    Tingleff).  ``lambda -> 0`` is the Gauss-Newton step; large ``lambda`` a short
    step along the steepest descent ``-J^T G``.
    """
    if scaling not in ("identity", "marquardt"):
        raise ValueError(f"levenberg_marquardt: scaling must be 'identity' or 'marquardt', got {scaling!r}")
    x = _vector(x0, "levenberg_marquardt")
    g_vec = _residual(residual, x, "levenberg_marquardt")
    cost = 0.5 * float(g_vec @ g_vec)
    jmat = _jacobian(jac, residual, x)
    hess = jmat.T @ jmat                       # the approximation (4.79)
    grad = jmat.T @ g_vec                      # (4.80)
    if lambda0 is None:
        lam = max(abs(float(np.linalg.eigvalsh(hess)[0])), 1e-3 * float(np.max(np.diag(hess))), 1e-12)
    else:
        lam = float(lambda0)
        if not lam > 0:
            raise ValueError("levenberg_marquardt: lambda0 must be positive")
    nu = 2.0
    path, costs, lams = [x.copy()], [cost], []
    message, converged = "iteration limit reached", False
    iterations = 0
    while iterations < int(max_iterations):
        if np.max(np.abs(grad)) <= gtol:
            message, converged = "gradient below gtol", True
            break
        scale = np.eye(x.size) if scaling == "identity" else np.diag(np.maximum(np.diag(hess), 1e-300))
        d = np.linalg.solve(hess + lam * scale, -grad)   # (4.83)
        if np.linalg.norm(d) <= xtol * (np.linalg.norm(x) + xtol):
            message, converged = "step below xtol", True
            break
        x_new = x + d
        g_new, cost_new = _trial_cost(residual, x_new)
        predicted = -(grad @ d) - 0.5 * d @ hess @ d   # decrease of the quadratic model
        rho = (cost - cost_new) / predicted if predicted > 0 else -1.0
        iterations += 1
        lams.append(lam)
        if rho > 0 and cost_new < cost:                # (4.84)
            old = cost
            x, g_vec, cost = x_new, g_new, cost_new
            jmat = _jacobian(jac, residual, x)
            hess, grad = jmat.T @ jmat, jmat.T @ g_vec
            lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
            nu = 2.0
            path.append(x.copy())
            costs.append(cost)
            if old - cost <= ftol * max(old, 1e-300):
                message, converged = "relative decrease of the cost below ftol", True
                break
        else:
            lam *= nu
            nu *= 2.0
            if lam > 1e16:
                message = "the damping grew without bound: no step lowers the cost"
                break
    return NLSResult(x, cost, iterations, converged, message, np.array(path), np.array(costs),
                     np.array(lams))


def fit_curve(model: Callable, u, y, x0, names: Sequence[str] | None = None, bounds=None,
              weights=None, x_scale="jac", require_identifiable: bool = True, **options) -> CurveFit:
    """Curve fit of Section 4.6.1: ``min 1/2 sum_l (w_l (y_l - gamma(x, u_l)))^2`` (4.88)-(4.89).

    Parameters
    ----------
    model : callable
        ``gamma(x, u)``, returning one prediction per measurement.
    u : array_like or dict
        The input data (4.87), passed to ``model`` unchanged.
    y : array_like
        The measurements (4.86), 1-D.
    x0 : array_like
        Start.
    names : sequence of str, optional
        The parameters' names (they appear in the messages).
    bounds : tuple, optional
        ``(lower, upper)`` as for ``scipy.optimize.least_squares``.
    weights : array_like, optional
        Positive weight of each measurement (1 / its standard deviation).
    x_scale : str or array_like
        Passed to ``least_squares``.
    require_identifiable : bool
        Refuse a solution at which ``J`` has not full column rank, naming the parameters
        the data cannot identify.
    **options
        Passed to ``scipy.optimize.least_squares`` (e.g. ``method``, ``loss``).

    Returns
    -------
    CurveFit

    Raises
    ------
    ValueError
        On non-finite or mis-shaped data, fewer measurements than parameters, or
        (``require_identifiable``) parameters the data cannot identify.
    """
    caller = "fit_curve"
    x0 = _vector(x0, caller)
    y, names, w = _checked(caller, y, x0.size, names, weights)

    def weighted(x):
        pred = np.asarray(model(x, u), dtype=float)
        if pred.shape != y.shape:
            raise ValueError(f"{caller}: the model returned shape {pred.shape} for {y.size} measurements")
        return w * (y - pred)

    kwargs = dict(x_scale=x_scale, **options)
    if bounds is not None:
        kwargs["bounds"] = bounds
    res = least_squares(weighted, x0, **kwargs)
    jmat = res.jac
    if require_identifiable:
        _refuse_unidentifiable(caller, jmat, names)
    return _summary(names, res.x, res.fun, w, y, jmat, float(res.cost), int(res.nfev))


def curve_fit_at(model: Callable, u, y, x, names: Sequence[str] | None = None, weights=None,
                 nfev: int = 0) -> CurveFit:
    """The summary of a curve fit at a given estimate (from a multistart search, say).

    The covariance is ``sigma^2 (J^T J)^-1`` with ``J`` the Jacobian of the weighted
    residual at ``x`` by central differences (:func:`numerical_jacobian`).

    Parameters
    ----------
    model : callable
        ``gamma(x, u)``, one prediction per measurement.
    u : array_like or dict
        The input data, passed to ``model`` unchanged.
    y : array_like
        The measurements, 1-D.
    x : array_like
        The estimate.
    names : sequence of str, optional
        The parameters' names.
    weights : array_like, optional
        Positive weight of each measurement.
    nfev : int
        Model evaluations the search took (reported).

    Returns
    -------
    CurveFit
    """
    caller = "curve_fit_at"
    x = _vector(x, caller)
    y, names, w = _checked(caller, y, x.size, names, weights)

    def weighted(theta):
        return w * (y - np.asarray(model(theta, u), dtype=float))

    g = weighted(x)
    return _summary(names, x, g, w, y, numerical_jacobian(weighted, x), 0.5 * float(g @ g), int(nfev))


def _checked(caller, y, n, names, weights):
    y = np.asarray(y, dtype=float)
    if y.ndim != 1:
        raise ValueError(f"{caller}: y must be one-dimensional, got shape {y.shape}")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"{caller}: y holds {np.count_nonzero(~np.isfinite(y))} non-finite value(s)")
    names = tuple(names) if names is not None else tuple(f"x{i + 1}" for i in range(n))
    if len(names) != n:
        raise ValueError(f"{caller}: {len(names)} names for {n} parameters")
    if y.size <= n:
        raise ValueError(f"{caller}: {y.size} measurements cannot identify {n} parameters "
                         f"({', '.join(names)}); more than {n} are needed")
    w = np.ones_like(y) if weights is None else np.asarray(weights, dtype=float)
    if w.shape != y.shape or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError(f"{caller}: weights must be {y.size} positive finite numbers")
    return y, names, w


def _refuse_unidentifiable(caller, jmat, names):
    """Refuse a Jacobian without full column rank, naming the parameters the data cannot identify."""
    n = jmat.shape[1]
    # rank of the column-normalised Jacobian: independent of the parameters' units, and with a
    # tolerance above the error of a finite-difference Jacobian
    norms = np.linalg.norm(jmat, axis=0)
    unit = jmat / np.where(norms > 0, norms, 1)
    rank = int(np.linalg.matrix_rank(unit, tol=_RANK_RTOL * max(1, np.linalg.norm(unit, 2))))
    if rank < n:
        _, _, vt = np.linalg.svd(unit)
        null = np.abs(vt[rank:])  # directions of the parameters the data do not see
        involved = [names[i] for i in range(n) if np.any(null[:, i] > _NULL_SHARE * null.max(axis=1))]
        raise ValueError(f"{caller}: the data cannot identify {', '.join(involved)} (the Jacobian at the "
                         f"solution has rank {rank} < {n})")


def _summary(names, x, weighted_residual, w, y, jmat, cost, nfev) -> CurveFit:
    m, n = y.size, len(names)
    sigma2 = 2 * cost / (m - n)
    covariance = sigma2 * np.linalg.pinv(jmat.T @ jmat)
    residual = weighted_residual / w
    try:
        fit = fit_percent(y, y - residual)
    except ValueError:
        fit = float("nan")
    return CurveFit(tuple(names), np.asarray(x, float), covariance, float(np.sqrt(sigma2)), residual, fit, cost,
                    nfev, jmat)
