"""The cause catalogue as data: each cause declared once.

A :class:`Cause` is an id of the contract (DESIGN section 5), its parameters
(:class:`~rigtools.identification.search.Parameter`: a name that carries its
unit, bounds, the value that means "no effect", a start grid), what it is
physically, and an evidence sentence built from the fitted numbers.  A kind
(:mod:`rigtools.diagnosis.kinds`) is its table of causes plus a prediction
built on the physics layer; the engine reads the declarations.

The evidence template is formatted with the fields of :func:`evidence_fields`:
the fitted parameters by name (nuisance parameters included), ``reduction_pct``
(the held-out rms error's fall, %), ``p_value``, and ``r2`` -- the share of the
current residual, in %, that a cubic in each of the kind's regressors explains,
by the regressor's name (``{r2[the carriage position x]:.0f}``).
"""
from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from rigtools.identification.search import Parameter, ParameterSpace

__all__ = ["Cause", "Context", "evidence_fields"]


@dataclass(frozen=True)
class Cause:
    """A named cause of the catalogue: an extension of a kind's nominal model.

    Parameters
    ----------
    id : str
        The cause's id (part of the contract: ``"dead-zone"``).
    parameters : tuple of Parameter
        The contract's parameters, reported in a finding.
    summary : str
        What the cause is physically, in one clause.
    evidence : str or callable
        A template formatted with :func:`evidence_fields`, or a function of those
        fields returning the sentence.
    nuisance : tuple of Parameter
        Parameters searched with the cause but not part of the contract (reported
        in the extended model's parameters only).
    dof : int or None
        Parameters the cause adds for the significance test (default: contract
        and nuisance parameters together).
    """

    id: str
    parameters: tuple[Parameter, ...]
    summary: str
    evidence: str | Callable[[Mapping], str] = ""
    nuisance: tuple[Parameter, ...] = ()
    dof: int | None = None

    @property
    def names(self) -> tuple[str, ...]:
        """The contract's parameter names."""
        return tuple(p.name for p in self.parameters)

    @property
    def extra_parameters(self) -> int:
        """The number of parameters the cause adds, for the significance test."""
        return self.dof if self.dof is not None else len(self.parameters) + len(self.nuisance)

    @property
    def space(self) -> ParameterSpace:
        """The searched parameters, contract first, then nuisance."""
        return ParameterSpace(tuple(self.parameters) + tuple(self.nuisance))

    def is_negligible(self, values: Mapping[str, float]) -> bool:
        """True if any parameter with a declared negligible range lies in it.

        Parameters
        ----------
        values : mapping
            Fitted values by name.

        Returns
        -------
        bool
        """
        return any(p.negligible is not None and p.name in values and p.is_negligible(values[p.name])
                   for p in self.parameters + self.nuisance)

    def sentence(self, fields: Mapping) -> str:
        """The evidence sentence from the fitted numbers.

        Parameters
        ----------
        fields : mapping
            :func:`evidence_fields`.

        Returns
        -------
        str
        """
        if callable(self.evidence):
            return self.evidence(fields)
        if self.evidence:
            return self.evidence.format_map(fields)
        params = ", ".join(f"{n} = {fields[n]:.3g}" for n in self.names)
        return (f"{self.summary}: with {params} the held-out rms error falls by "
                f"{fields['reduction_pct']:.0f} % (one-sided p = {fields['p_value']:.1g}).")


def evidence_fields(parameters: Mapping[str, float], reduction: float, p_value: float,
                    structures=()) -> dict:
    """The fields an evidence template is formatted with.

    Parameters
    ----------
    parameters : mapping
        The fitted parameters by name.
    reduction : float
        Relative fall of the held-out rms error (0..1).
    p_value : float
        The improvement test's p-value.
    structures : iterable of Structure
        The residual tests before the cause was added.

    Returns
    -------
    dict
    """
    fields = dict(parameters)
    fields["reduction_pct"] = 100.0 * reduction
    fields["p_value"] = p_value
    fields["r2"] = {s.regressor: 100.0 * s.r_squared for s in structures}
    return fields


class Context(dict):
    """What a kind prepared from one record: its arrays by name, and a memo.

    The engine hands the same context to every call of a kind for one record and
    drops it afterwards; a kind keeps no per-record state of its own.  ``memo``
    holds what a kind computes once per set of arrays (a column of a design
    matrix); a fold's subset has a memo of its own, so nothing fitted on the
    whole record reaches the folds through it.

    Parameters
    ----------
    arrays : mapping
        The prepared arrays and numbers by name (``"y"`` is the judged output).
    record : Record, optional
        The record it was prepared from.
    """

    def __init__(self, arrays=(), record=None):
        super().__init__(arrays)
        self.record = record
        self.memo: dict = {}

    def subset(self, values: Mapping) -> "Context":
        """A context with other arrays (a fold's rows), the same record and a memo of its own.

        Parameters
        ----------
        values : mapping
            The arrays of the subset.

        Returns
        -------
        Context
        """
        return Context(values, self.record)
