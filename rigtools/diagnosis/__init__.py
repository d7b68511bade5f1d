"""Diagnosis: name what a model gets wrong on measured data, extend it, measure the gain."""
from rigtools.diagnosis.engine import Diagnosis, Finding, NotIdentifiable, run_diagnosis
from rigtools.diagnosis.kinds import KINDS
from rigtools.diagnosis.statistics import fit_percent, improvement_test, kfold_indices, structure_test, whiteness

__all__ = ["diagnose", "catalogue", "Diagnosis", "Finding", "NotIdentifiable", "KINDS",
           "fit_percent", "whiteness", "kfold_indices", "improvement_test", "structure_test"]


def diagnose(record, **options) -> Diagnosis:
    """Diagnose a record (a :class:`rigtools.records.Record` or a path to one)."""
    from rigtools.records import Record, load_record

    if not isinstance(record, Record):
        record = load_record(record)
    if record.experiment not in KINDS:
        raise NotIdentifiable(f"{record.path or 'record'}: the diagnosis has no catalogue for experiment "
                              f"'{record.experiment}' yet (it knows: {', '.join(sorted(KINDS))})")
    return run_diagnosis(KINDS[record.experiment], record, **options)


def catalogue() -> dict:
    """Kinds and their causes: ``{kind: {"nominal": [...], "causes": {id: [params]}}}``."""
    return {name: {"nominal": list(kind.nominal_parameters),
                   "causes": {c.id: list(c.parameters) for c in kind.causes.values()}}
            for name, kind in KINDS.items()}
