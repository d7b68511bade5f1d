"""One bounded multistart least-squares search over a declared parameter space.

Every nonlinear fit of the package that searches bounded parameters from
several starts goes through :func:`multistart_least_squares`: a
:class:`ParameterSpace` of :class:`Parameter` declarations (a name that
carries its unit, bounds, a log or linear scale, a start grid and the value
that means "no effect") and a residual function of the parameters by name.
The search runs ``scipy.optimize.least_squares`` (trust-region reflective)
in internal coordinates -- ``log(value)`` for a log parameter, the value
itself otherwise -- from every point of the start grid (or from the starts
given), keeps the lowest cost, and reports which parameters ended at a bound.

Typical use::

    space = ParameterSpace((Parameter("k_N_per_m", 0.0, 1e6, starts=(1e2, 1e4)),
                            Parameter("fc_Hz", 0.1, 1e3, log=True, starts=(10.0,))))
    result = multistart_least_squares(lambda p: model(p["k_N_per_m"], p["fc_Hz"]) - y, space)
    result.values["fc_Hz"], result.at_bound
"""
from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import least_squares

from rigtools import config

__all__ = ["Parameter", "ParameterSpace", "SearchResult", "multistart_least_squares"]

config.register({
    # relative distance (in internal coordinates, of the bound interval) inside which a value is "at" a bound
    "search.bound_rtol": 1e-3,
    # the start is pulled this far (relative to the interval) inside the bounds
    "search.start_margin": 1e-9,
})


@dataclass(frozen=True)
class Parameter:
    """A searched parameter.

    Parameters
    ----------
    name : str
        The name, carrying its unit (``"fc_Hz"``, ``"k_N_per_m"``).
    lower, upper : float
        Bounds of the search (``lower < upper``; a log parameter needs ``lower > 0``).
    starts : tuple of float
        The start grid of this parameter (the search tries every combination of the
        parameters' grids).  Empty: the middle of the interval (geometric for log).
    log : bool
        Search ``log(value)`` (for a frequency, a stiffness, a time constant).
    no_effect : float or None
        The value at which the parameter's cause has no effect (0 for a delay,
        ``inf`` for a cut-off frequency), None if it has none.
    negligible : (float, float) or None
        Values inside this closed interval amount to no effect (for instance
        ``(1e4, inf)`` for a cut-off frequency in Hz).
    summary : str
        What the parameter is, in a few words.
    """

    name: str
    lower: float
    upper: float
    starts: tuple[float, ...] = ()
    log: bool = False
    no_effect: float | None = None
    negligible: tuple[float, float] | None = None
    summary: str = ""

    def __post_init__(self):
        if not (self.lower < self.upper):
            raise ValueError(f"Parameter {self.name}: lower {self.lower!r} must be below upper {self.upper!r}")
        if self.log and not self.lower > 0:
            raise ValueError(f"Parameter {self.name}: a log parameter needs a positive lower bound")
        for s in self.starts:
            if not (self.lower <= s <= self.upper):
                raise ValueError(f"Parameter {self.name}: start {s!r} lies outside [{self.lower}, {self.upper}]")

    def with_(self, **changes) -> "Parameter":
        """A copy with some fields changed.

        Parameters
        ----------
        **changes
            Field names and their new values (``upper=...``, ``starts=...``).

        Returns
        -------
        Parameter
        """
        return replace(self, **changes)

    def is_negligible(self, value: float) -> bool:
        """True if ``value`` amounts to no effect.

        Parameters
        ----------
        value : float
            A fitted value of this parameter.

        Returns
        -------
        bool
        """
        if self.negligible is None:
            return self.no_effect is not None and value == self.no_effect
        lo, hi = self.negligible
        return bool(lo <= value <= hi) or not math.isfinite(value) and self.no_effect is not None \
            and math.isinf(self.no_effect) and value == self.no_effect


@dataclass(frozen=True)
class ParameterSpace:
    """An ordered set of :class:`Parameter` s: the space a search runs over.

    Parameters
    ----------
    parameters : tuple of Parameter
        The parameters, in the order of the internal vector.
    """

    parameters: tuple[Parameter, ...]

    def __post_init__(self):
        names = [p.name for p in self.parameters]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"ParameterSpace: parameters named twice: {sorted(dup)}")

    @property
    def names(self) -> tuple[str, ...]:
        """The parameters' names, in order."""
        return tuple(p.name for p in self.parameters)

    def __len__(self) -> int:
        return len(self.parameters)

    def __add__(self, other: "ParameterSpace") -> "ParameterSpace":
        return ParameterSpace(self.parameters + tuple(other.parameters))

    def __getitem__(self, name: str) -> Parameter:
        for p in self.parameters:
            if p.name == name:
                return p
        raise KeyError(f"ParameterSpace: no parameter {name!r} (it has {', '.join(self.names)})")

    def replace(self, name: str, **changes) -> "ParameterSpace":
        """The space with parameter ``name``'s fields changed.

        Parameters
        ----------
        name : str
            The parameter to change.
        **changes
            Its new field values.

        Returns
        -------
        ParameterSpace
        """
        self[name]  # refuses an unknown name
        return ParameterSpace(tuple(p.with_(**changes) if p.name == name else p for p in self.parameters))

    def _bounds_internal(self):
        lo = np.array([math.log(p.lower) if p.log else p.lower for p in self.parameters], float)
        hi = np.array([math.log(p.upper) if p.log else p.upper for p in self.parameters], float)
        return lo, hi

    def to_internal(self, values: Mapping[str, float] | Sequence[float]) -> np.ndarray:
        """Internal coordinates (log where declared) of parameter values.

        Parameters
        ----------
        values : mapping or sequence
            Values by name, or a vector in the space's order.

        Returns
        -------
        ndarray
        """
        v = [values[n] for n in self.names] if isinstance(values, Mapping) else list(values)
        if len(v) != len(self):
            raise ValueError(f"ParameterSpace: {len(v)} values for {len(self)} parameters")
        return np.array([math.log(x) if p.log else x for p, x in zip(self.parameters, v)], float)

    def from_internal(self, z) -> dict[str, float]:
        """Parameter values by name from internal coordinates.

        Parameters
        ----------
        z : array_like
            A vector in internal coordinates.

        Returns
        -------
        dict
        """
        return {p.name: float(math.exp(x) if p.log else x) for p, x in zip(self.parameters, np.asarray(z, float))}

    def start_grid(self) -> list[dict[str, float]]:
        """Every combination of the parameters' start grids.

        Returns
        -------
        list of dict
            Starts by name (a parameter without a grid starts mid-interval).
        """
        grids = []
        for p in self.parameters:
            if p.starts:
                grids.append(p.starts)
            elif p.log:
                grids.append((math.sqrt(p.lower * p.upper),))
            else:
                lo = p.lower if math.isfinite(p.lower) else -1.0
                hi = p.upper if math.isfinite(p.upper) else 1.0
                grids.append((0.5 * (lo + hi),))
        return [dict(zip(self.names, combo)) for combo in itertools.product(*grids)]

    def at_bound(self, values: Mapping[str, float], rtol: float | None = None) -> tuple[str, ...]:
        """Names of the parameters whose value lies at (within ``rtol`` of) a bound.

        Parameters
        ----------
        values : mapping
            Values by name.
        rtol : float, optional
            Tolerance relative to the bound interval in internal coordinates
            (default ``config.defaults["search.bound_rtol"]``).

        Returns
        -------
        tuple of str
        """
        rtol = config.get("search.bound_rtol", rtol)
        lo, hi = self._bounds_internal()
        z = self.to_internal(values)
        out = []
        for p, zi, a, b in zip(self.parameters, z, lo, hi):
            width = (b - a) if math.isfinite(b - a) else max(1.0, abs(zi))
            if (math.isfinite(a) and zi - a <= rtol * width) or (math.isfinite(b) and b - zi <= rtol * width):
                out.append(p.name)
        return tuple(out)


@dataclass(frozen=True)
class SearchResult:
    """The outcome of :func:`multistart_least_squares`.

    Attributes
    ----------
    values : dict
        The best parameters by name.
    cost : float
        ``1/2 ||r||^2`` there.
    residual : ndarray
        The residual there.
    at_bound : tuple of str
        Parameters that ended at a search bound.
    starts_tried : int
        Number of starts searched from.
    nfev : int
        Residual evaluations over all starts.
    space : ParameterSpace
        The space searched.
    internal : ndarray
        The best point in internal coordinates.
    """

    values: dict[str, float]
    cost: float
    residual: np.ndarray
    at_bound: tuple[str, ...]
    starts_tried: int
    nfev: int
    space: ParameterSpace
    internal: np.ndarray = field(repr=False, default=None)

    def vector(self) -> np.ndarray:
        """The best values as a vector in the space's order.

        Returns
        -------
        ndarray
        """
        return np.array([self.values[n] for n in self.space.names], float)


def multistart_least_squares(residual: Callable[[dict[str, float]], np.ndarray], space: ParameterSpace,
                             starts: Iterable[Mapping[str, float]] | None = None, *,
                             max_nfev: int | None = None, x_scale="jac", **options) -> SearchResult:
    """Bounded least squares over ``space`` from several starts; the lowest cost wins.

    Parameters
    ----------
    residual : callable
        ``residual(values) -> ndarray``, ``values`` a dict of the parameters by name.
        A residual that is not finite at a point makes that start fail there
        (``least_squares`` is told the cost is infinite by a large residual).
    space : ParameterSpace
        The parameters, their bounds, scales and start grid.
    starts : iterable of mapping, optional
        Starts by name; default :meth:`ParameterSpace.start_grid`.  Starts are pulled
        inside the bounds.
    max_nfev : int, optional
        Evaluation limit per start.
    x_scale : str or array_like
        Passed to ``least_squares`` (default ``"jac"``).
    **options
        Further keywords of ``scipy.optimize.least_squares`` (``ftol``, ``diff_step``, ...).

    Returns
    -------
    SearchResult
    """
    if len(space) == 0:
        r = np.asarray(residual({}), float).ravel()
        return SearchResult({}, 0.5 * float(r @ r), r, (), 0, 1, space, np.zeros(0))
    lo, hi = space._bounds_internal()
    margin = config.get("search.start_margin") * np.where(np.isfinite(hi - lo), hi - lo, 1.0)
    starts = list(space.start_grid() if starts is None else starts)
    if not starts:
        raise ValueError("multistart_least_squares: no start to search from")

    def fun(z):
        r = np.asarray(residual(space.from_internal(z)), float).ravel()
        return r

    best, nfev = None, 0
    for s in starts:
        z0 = np.clip(space.to_internal(s), lo + margin, hi - margin)
        res = least_squares(fun, z0, bounds=(lo, hi), x_scale=x_scale, method="trf", max_nfev=max_nfev,
                            **options)
        nfev += int(res.nfev)
        if best is None or res.cost < best.cost:
            best = res
    values = space.from_internal(best.x)
    return SearchResult(values, float(best.cost), np.asarray(best.fun, float), space.at_bound(values),
                        len(starts), nfev, space, np.asarray(best.x, float))
