"""The diagnosis: what the nominal model gets wrong, which named cause explains it, and the gain.

The engine is general; each experiment kind (:mod:`rigtools.diagnosis.kinds`)
supplies its nominal model (built on :mod:`rigtools.physics`), its catalogue of
causes declared as data (:class:`~rigtools.diagnosis.catalogue.Cause`: named
extensions of the nominal model with their parameters, bounds and evidence), how
a model is validated on data it was not fitted to, and the regressors its
residual is examined against.  The engine prepares the record once into a
:class:`~rigtools.diagnosis.catalogue.Context` and hands it to every call; the
decision's numbers are named defaults (``config.defaults["diagnosis.*"]``).

Procedure (DESIGN section 5):

1. fit the nominal model and judge it on held-out data with the fit of (4.19);
2. fit every cause of the catalogue that the record can identify, each as an
   extension of the current model, judged on the same held-out data;
3. keep the cause with the largest validated gain if its improvement is
   significant (one-sided paired test on held-out errors, ``alpha``) and
   large enough to matter (``min_reduction`` of the held-out rms error);
4. repeat for a second and a third cause while significant; then drop any
   kept cause that the others make redundant, so the simplest set is reported;
   a finding's gain is what the final model's held-out fit loses without that
   cause, findings are ordered by it, and a finding's fit is that of the
   nominal model with the causes up to it in that order;
5. examine the final residual against the kind's regressors; structure that
   remains is reported as ``unexplained``.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from rigtools import config
from rigtools.records import Record
from rigtools.diagnosis.catalogue import Cause, Context, evidence_fields
from rigtools.diagnosis.statistics import (Improvement, Structure, effective_samples, fit_percent, improvement_test,
                         kfold_indices, structure_test)

__all__ = [
    "NotIdentifiable",
    "FittedModel",
    "Validated",
    "ExperimentKind",
    "TableKind",
    "TimeSeriesKind",
    "Finding",
    "Diagnosis",
    "run_diagnosis",
    "metadata_number",
]

config.register({
    # the significance level of a finding
    "diagnosis.alpha": 1e-3,
    # the smallest relative fall of the held-out rms error a finding must bring
    "diagnosis.min_reduction": 0.05,
    # residual structure is reported as unexplained below this p-value and above this R^2
    "diagnosis.structure_alpha": 1e-4,
    "diagnosis.structure_min_r2": 0.10,
    # the most causes one extended model holds
    "diagnosis.max_causes": 3,
})
ALPHA = config.defaults["diagnosis.alpha"]
MIN_REDUCTION = config.defaults["diagnosis.min_reduction"]


class NotIdentifiable(ValueError):
    """The record cannot identify the parameters a model needs; the message says which and why."""


def metadata_number(record: Record, key: str, default: float) -> float:
    """A positive number from the record's metadata ``key`` (``default`` if absent); refuses others.

    Parameters
    ----------
    record : Record
        The record.
    key : str
        The metadata key.
    default : float
        The value when the key is absent.

    Returns
    -------
    float

    Raises
    ------
    NotIdentifiable
        If the value is not a positive finite number.
    """
    text = record.metadata.get(key)
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (np.isfinite(value) and value > 0):
        raise NotIdentifiable(f"{record.path or 'record'}: metadata {key} {text!r} is not a positive number")
    return value


@dataclass
class FittedModel:
    """A model of a kind with a set of causes, fitted: all parameters by name and a predictor.

    Attributes
    ----------
    causes : tuple of str
        The causes the nominal model is extended by.
    parameters : dict
        Every fitted parameter by name (nominal, causes', nuisance).
    predict : callable
        ``predict(ctx) -> ndarray``: the model's output on prepared arrays.
    theta : ndarray or None
        The kind's internal parameter vector, a start for refits.
    """

    causes: tuple[str, ...]
    parameters: dict[str, float]
    predict: object  # callable(data) -> predicted output
    theta: np.ndarray | None = None  # internal parameter vector, a start for refits

    def cause_parameters(self, info) -> dict[str, float]:
        return {p: self.parameters[p] for p in info.names}


@dataclass(frozen=True)
class Validated:
    """Held-out measured and predicted outputs of one model.

    Attributes
    ----------
    y, y_hat : ndarray
        Measured and predicted output on the held-out data.
    error : ndarray
        ``y - y_hat``.
    fit_percent : float
        The fit (4.19) of ``y_hat`` to ``y``.
    """

    y: np.ndarray
    y_hat: np.ndarray

    @property
    def error(self) -> np.ndarray:
        return self.y - self.y_hat

    @property
    def fit_percent(self) -> float:
        return fit_percent(self.y, self.y_hat)


class ExperimentKind(ABC):
    """An experiment kind of the catalogue: nominal model, causes and validation.

    A kind is its table of causes (:class:`~rigtools.diagnosis.catalogue.Cause`) and a
    prediction built on the physics layer; the engine (:func:`run_diagnosis`) prepares the
    record once into a :class:`~rigtools.diagnosis.catalogue.Context` and hands it to every
    call, so a kind keeps no per-record state.

    Attributes
    ----------
    name : str
        The experiment kind (the record's ``experiment``).
    nominal_parameters : tuple of str
        The nominal model's parameters (names carry units).
    causes : dict
        The catalogue: cause id to :class:`~rigtools.diagnosis.catalogue.Cause`.
    exclusive : tuple of frozenset
        Causes that cannot be combined in one model.
    correlated : bool
        Held-out errors are correlated in time (the tests count effective samples).
    output, abscissa : str
        Labels with units of the judged output and of a table's first column.
    """

    name: str = ""
    nominal_parameters: tuple[str, ...] = ()
    causes: dict[str, Cause] = {}
    # causes that cannot be combined in one model (frozensets of ids)
    exclusive: tuple[frozenset, ...] = ()
    # held-out errors are correlated in time (time series): the tests count effective samples
    correlated: bool = False
    # the judged output and the first column of a table, with their units, for figures
    output: str = "output [-]"
    abscissa: str = "first column [-]"

    @abstractmethod
    def prepare(self, record: Record):
        """Arrays the models need, from a validated record; raise NotIdentifiable if the
        record cannot identify the nominal model."""

    @abstractmethod
    def fit(self, causes: tuple[str, ...], data, part=None, start=None) -> FittedModel:
        """Fit the nominal model extended by ``causes`` on ``part`` of the data (all if None),
        from ``start`` (a fitted model's ``theta``) if given."""

    @abstractmethod
    def validate(self, causes: tuple[str, ...], data) -> Validated:
        """Held-out prediction of the model with ``causes``: the same split for every model."""

    @abstractmethod
    def regressors(self, data) -> dict[str, np.ndarray]:
        """Quantities the held-out residual is examined against (aligned with ``validate``)."""

    def not_identifiable(self, cause: str, data) -> str | None:
        """Why the record cannot identify ``cause`` (None if it can)."""
        return None

    def no_effect(self, cause: str, fitted: FittedModel, ctx=None) -> bool:
        """True if the fitted cause parameters amount to no effect at all (the declared
        negligible ranges of :class:`~rigtools.diagnosis.catalogue.Cause`)."""
        return self.causes[cause].is_negligible(fitted.parameters)

    def evidence(self, cause: str, fitted: FittedModel, before: list[Structure], gain: Improvement,
                 ctx=None) -> str:
        """The evidence sentence of ``cause``: the declaration's template with the fitted numbers."""
        return self.causes[cause].sentence(evidence_fields(fitted.parameters, gain.reduction, gain.p_value, before))

    def combinable(self, causes: tuple[str, ...]) -> bool:
        s = set(causes)
        return not any(len(s & ex) > 1 for ex in self.exclusive)


class TableKind(ExperimentKind):
    """A kind whose rows are independent set points: k-fold cross-validation.

    Attributes
    ----------
    folds : int
        The number of folds (at most half the rows).
    """

    folds: int = 5

    @staticmethod
    def subset(data: dict, rows):
        if rows is None:
            return data
        values = {k: (v[rows] if isinstance(v, np.ndarray) and v.shape[:1] == data["y"].shape[:1] else v)
                  for k, v in data.items()}
        return data.subset(values) if isinstance(data, Context) else values

    def validate(self, causes, data) -> Validated:
        n = data["y"].size
        k = min(self.folds, n // 2)
        y_hat = np.empty(n)
        full = self.fit(causes, data)
        for train, test in kfold_indices(n, k, seed=0):
            model = self.fit(causes, data, part=train, start=full.theta)
            y_hat[test] = model.predict(self.subset(data, test))
        return Validated(data["y"], y_hat)


class TimeSeriesKind(ExperimentKind):
    """A kind whose record is one time series.

    Attributes
    ----------
    holdout_fraction : float
        The share of the record, at its end, that models are judged on.

    A model is fitted on the first part of the record (``part`` = the indices of
    :meth:`split`'s first part) and judged by simulation from the input over the
    whole record, on the last part only (DESIGN section 5), unless the kind
    says otherwise.  Held-out errors are correlated in time, so the tests count
    effective samples.  :meth:`regressors` must return arrays aligned with the
    held-out part (use :meth:`held_out`).
    """

    correlated = True
    holdout_fraction: float = 1.0 / 3.0

    def split(self, n: int):
        k = int(round(n * (1.0 - self.holdout_fraction)))
        if k < 2 or n - k < 2:
            raise NotIdentifiable(f"a record of {n} samples is too short to hold out its last part")
        return np.arange(k), np.arange(k, n)

    def held_out(self, data) -> np.ndarray:
        return self.split(data["y"].size)[1]

    def validate(self, causes, data) -> Validated:
        train, test = self.split(data["y"].size)
        model = self.fit(causes, data, part=train)
        y_hat = np.asarray(model.predict(data), dtype=float)
        return Validated(data["y"][test], y_hat[test])


def _fmt(v: float) -> str:
    if v == 0 or not math.isfinite(v):
        return f"{v:g}"
    return f"{v:.3g}" if abs(v) < 1e4 else f"{v:.4g}"


def _round(v: float, digits: int = 4) -> float:
    """Round to ``digits`` significant digits for printing and JSON."""
    if v == 0 or not math.isfinite(v):
        return float(v)
    return float(round(v, digits - 1 - int(math.floor(math.log10(abs(v))))))


@dataclass
class Finding:
    """One named cause of a diagnosis.

    Attributes
    ----------
    cause : str
        The cause's id.
    parameters : dict
        Its contract parameters as fitted in the extended model.
    fit_percent : float
        Held-out fit of the nominal model with the causes up to this one.
    gain_points : float
        The held-out gain this cause adds (see :func:`run_diagnosis`).
    evidence : str
        One sentence built from the fitted numbers.
    p_value, reduction : float
        The improvement test's p-value and relative fall of the held-out rms error.
    """

    cause: str
    parameters: dict[str, float]
    fit_percent: float
    gain_points: float
    evidence: str
    p_value: float = 1.0
    reduction: float = 0.0

    def to_json(self) -> dict:
        return {"cause": self.cause,
                "parameters": {k: _round(v) for k, v in self.parameters.items()},
                "fit_percent": round(self.fit_percent, 2),
                "gain_points": round(self.gain_points, 2),
                "evidence": self.evidence}


@dataclass
class Diagnosis:
    """The result: nominal fit, findings ordered by gain, the extended model, what remains.

    Attributes
    ----------
    record, experiment : str
        The record's path and kind.
    nominal_parameters : dict
        The nominal model's parameters.
    nominal_fit_percent, extended_fit_percent : float
        Held-out fits (4.19) of the nominal and the extended model.
    findings : list of Finding
        The causes named.
    extended_causes : list of str
        The extended model's causes.
    extended_parameters : dict
        All its parameters.
    unexplained : bool
        The final residual still shows structure no cause explains (``structure`` says what).
    notes : list of str
        Causes not tried and why, causes dropped.
    nominal_model, extended_model : FittedModel
        The fitted models.
    nominal_validation, extended_validation : Validated
        Their held-out predictions.
    data : Context
        The arrays the models saw.
    """

    record: str
    experiment: str
    nominal_parameters: dict[str, float]
    nominal_fit_percent: float
    findings: list[Finding]          # ordered by gain (what the final fit loses without the cause)
    extended_causes: list[str]
    extended_parameters: dict[str, float]
    extended_fit_percent: float
    unexplained: bool
    structure: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    nominal_model: FittedModel | None = None
    extended_model: FittedModel | None = None
    nominal_validation: Validated | None = None
    extended_validation: Validated | None = None
    data: dict | None = None  # the arrays the models saw (for figures)
    output_label: str = "output [-]"
    abscissa_label: str = "first column [-]"

    def plot(self, axes=None, **kwargs):
        """Draw the held-out output, the nominal and extended models and their residuals.

        Calls :func:`rigtools.figures.diagnosis.plot_diagnosis`.

        Parameters
        ----------
        axes : sequence of two Axes, optional
            Where to draw; default a new figure.
        **kwargs
            Passed on (``show_nominal``).

        Returns
        -------
        PlotHandle
        """
        # matplotlib is an optional, heavy dependency of the diagnosis: imported when drawn
        from rigtools.figures.diagnosis import plot_diagnosis
        return plot_diagnosis(self, axes, **kwargs)

    @property
    def record_x(self):
        """The first regressor of the record (``x`` for tables such as shaker-stroke)."""
        return self.data["x"] if self.data and "x" in self.data else None

    @property
    def record_y(self):
        """The output the fit is judged on."""
        return self.data["y"] if self.data else None

    @property
    def causes(self) -> list[str]:
        return [f.cause for f in self.findings]

    def to_json(self) -> dict:
        return {
            "record": self.record,
            "experiment": self.experiment,
            "nominal": {"parameters": {k: _round(v) for k, v in self.nominal_parameters.items()},
                        "fit_percent": round(self.nominal_fit_percent, 2)},
            "findings": [f.to_json() for f in self.findings],
            "extended": {"causes": list(self.extended_causes),
                         "fit_percent": round(self.extended_fit_percent, 2),
                         "parameters": {k: _round(v) for k, v in self.extended_parameters.items()}},
            "unexplained": bool(self.unexplained),
            "structure": list(self.structure),
            "notes": list(self.notes),
        }

    def report(self) -> str:
        """A readable report."""
        lines = [f"record      {self.record}", f"experiment  {self.experiment}",
                 "nominal     " + ", ".join(f"{k} = {_fmt(v)}" for k, v in self.nominal_parameters.items())
                 + f"   fit {self.nominal_fit_percent:.2f} % (held out)"]
        if not self.findings:
            lines.append("findings    none: the nominal model explains the data")
        for i, f in enumerate(self.findings, 1):
            params = ", ".join(f"{k} = {_fmt(v)}" for k, v in f.parameters.items())
            lines.append(f"finding {i}   {f.cause} ({params})   fit {f.fit_percent:.2f} %  "
                         f"gain {f.gain_points:+.2f} points")
            lines.append(f"            {f.evidence}")
        if self.findings:
            lines.append(f"extended    {' + '.join(self.extended_causes)}   fit {self.extended_fit_percent:.2f} %")
        if self.unexplained:
            lines.append("unexplained yes: " + "; ".join(self.structure))
        for note in self.notes:
            lines.append(f"note        {note}")
        return "\n".join(lines)


def _structures(kind: ExperimentKind, data, validated: Validated) -> list[Structure]:
    n_eff = effective_samples(validated.error) if kind.correlated else None
    return [structure_test(validated.error, z, name, n_effective=n_eff) for name, z in kind.regressors(data).items()]


def run_diagnosis(kind: ExperimentKind, record: Record, alpha: float | None = None,
                  min_reduction: float | None = None, max_causes: int | None = None) -> Diagnosis:
    """Diagnose ``record`` with the catalogue of ``kind`` (see the module docstring).

    Parameters
    ----------
    kind : ExperimentKind
        The kind of the record.
    record : Record
        A loaded record.
    alpha, min_reduction, max_causes : optional
        The decision's level, the smallest relative fall of the held-out rms error and
        the largest number of causes (defaults ``config.defaults["diagnosis.*"]``).

    Returns
    -------
    Diagnosis
    """
    alpha = config.get("diagnosis.alpha", alpha)
    min_reduction = config.get("diagnosis.min_reduction", min_reduction)
    max_causes = config.get("diagnosis.max_causes", max_causes)
    data = kind.prepare(record)
    if not isinstance(data, Context):
        data = Context(data, record)
    notes: list[str] = []
    testable = []
    for cause in kind.causes:
        reason = kind.not_identifiable(cause, data)
        if reason:
            notes.append(f"{cause} not tested: {reason}")
        else:
            testable.append(cause)

    nominal = kind.fit((), data)
    current_val = kind.validate((), data)
    nominal_fit = current_val.fit_percent
    current: tuple[str, ...] = ()
    current_model = nominal
    findings: list[Finding] = []
    cache: dict[tuple, tuple[FittedModel, Validated]] = {(): (nominal, current_val)}

    def evaluate(causes):
        key = tuple(sorted(causes))
        if key not in cache:
            cache[key] = (kind.fit(causes, data), kind.validate(causes, data))
        return cache[key]

    while len(current) < max_causes:
        before = _structures(kind, data, current_val)
        best = None
        for cause in testable:
            if cause in current or not kind.combinable(current + (cause,)):
                continue
            try:
                model, val = evaluate(current + (cause,))
            except NotIdentifiable as exc:
                notes.append(f"{cause} not tested with {list(current) or 'the nominal model'}: {exc}")
                continue
            if kind.no_effect(cause, model, data):
                continue
            gain = improvement_test(current_val.error, val.error, kind.causes[cause].extra_parameters,
                                    kind.correlated)
            if not gain.significant(alpha, min_reduction):
                continue
            if best is None or val.fit_percent > best[2].fit_percent:
                best = (cause, model, val, gain)
        if best is None:
            break
        cause, model, val, gain = best
        findings.append(Finding(cause, model.cause_parameters(kind.causes[cause]), val.fit_percent,
                                val.fit_percent - current_val.fit_percent,
                                kind.evidence(cause, model, before, gain, data), gain.p_value, gain.reduction))
        current = current + (cause,)
        current_model, current_val = model, val

    # the simplest set: drop a kept cause the others make redundant
    changed = True
    while changed and len(current) > 1:
        changed = False
        for cause in current:
            rest = tuple(c for c in current if c != cause)
            model, val = evaluate(rest)
            loss = improvement_test(val.error, current_val.error, kind.causes[cause].extra_parameters,
                                    kind.correlated)
            if not loss.significant(alpha, min_reduction):
                notes.append(f"{cause} dropped: the other causes explain what it did")
                current, current_model, current_val = rest, model, val
                findings = [f for f in findings if f.cause != cause]
                changed = True
                break
    if findings:
        # gain of a kept cause: what the held-out fit of the final model loses without it
        # (for one cause, the gain over the nominal model); findings are ordered by it, and
        # each finding's fit is that of the nominal model with the causes up to it
        by_cause = {f.cause: f for f in findings}
        final_fit = current_val.fit_percent
        marginal = {c: final_fit - evaluate(tuple(d for d in current if d != c))[1].fit_percent for c in current}
        ordered = sorted(current, key=lambda c: -marginal[c])
        findings = []
        for i, cause in enumerate(ordered):
            f = by_cause[cause]
            f.parameters = current_model.cause_parameters(kind.causes[cause])
            f.gain_points = marginal[cause]
            f.fit_percent = evaluate(tuple(ordered[: i + 1]))[1].fit_percent
            findings.append(f)

    remaining = [s for s in _structures(kind, data, current_val)
                 if s.p_value < config.get("diagnosis.structure_alpha")
                 and s.r_squared >= config.get("diagnosis.structure_min_r2")]
    structure = [f"the residual still follows {s.regressor} (a degree-{s.degree} polynomial explains "
                 f"{100 * s.r_squared:.0f} % of it, p = {s.p_value:.1g})" for s in remaining]
    return Diagnosis(
        record=record.path or "<record>", experiment=kind.name,
        nominal_parameters={p: nominal.parameters[p] for p in kind.nominal_parameters},
        nominal_fit_percent=nominal_fit, findings=findings, extended_causes=list(current),
        extended_parameters=dict(current_model.parameters), extended_fit_percent=current_val.fit_percent,
        unexplained=bool(remaining), structure=structure, notes=notes,
        nominal_model=nominal, extended_model=current_model,
        nominal_validation=cache[()][1], extended_validation=current_val, data=data,
        output_label=kind.output, abscissa_label=kind.abscissa)
