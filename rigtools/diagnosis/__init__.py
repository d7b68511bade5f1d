"""Diagnosis: name what a model gets wrong on measured data, extend it, measure the gain.

:func:`diagnose` reads a record's kind, fits the kind's nominal model (the chapter's
model, from :mod:`rigtools.physics`), tries each cause of the kind's declared catalogue
(:mod:`rigtools.diagnosis.catalogue`) and keeps those whose held-out gain is significant
(:mod:`rigtools.diagnosis.engine`); :func:`catalogue` lists the kinds and their causes.
"""
from rigtools.diagnosis.engine import Diagnosis, Finding, NotIdentifiable, run_diagnosis
from rigtools.diagnosis.kinds import KINDS
from rigtools.diagnosis.statistics import fit_percent, improvement_test, kfold_indices, structure_test, whiteness
from rigtools.records import Record, load_record

__all__ = ["diagnose", "catalogue", "Diagnosis", "Finding", "NotIdentifiable", "KINDS",
           "fit_percent", "whiteness", "kfold_indices", "improvement_test", "structure_test"]


def diagnose(record, **options) -> Diagnosis:
    """Diagnose a record: what its kind's nominal model gets wrong, the causes, the gain.

    Parameters
    ----------
    record : Record or path
        A loaded record, or the path of a record file (loaded and validated).
    **options
        ``alpha``, ``min_reduction``, ``max_causes`` of :func:`rigtools.diagnosis.engine.run_diagnosis`.

    Returns
    -------
    Diagnosis
        The nominal fit, the findings, the extended model and what remains unexplained.

    Raises
    ------
    NotIdentifiable
        If the kind has no catalogue or the record cannot identify the nominal model.
    """
    if not isinstance(record, Record):
        record = load_record(record)
    if record.experiment not in KINDS:
        raise NotIdentifiable(f"{record.path or 'record'}: the diagnosis has no catalogue for experiment "
                              f"'{record.experiment}' yet (it knows: {', '.join(sorted(KINDS))})")
    return run_diagnosis(KINDS[record.experiment], record, **options)


def catalogue() -> dict:
    """The kinds and their causes, as the contract names them (DESIGN section 5).

    Returns
    -------
    dict
        ``{kind: {"nominal": [parameter, ...], "causes": {cause id: [parameter, ...]}}}``.
    """
    return {name: {"nominal": list(kind.nominal_parameters),
                   "causes": {c.id: list(c.names) for c in kind.causes.values()}}
            for name, kind in KINDS.items()}
