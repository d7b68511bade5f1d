"""rigtools: models, identification, control and diagnosis for the two rigs of the book.

The public API::

    import rigtools
    record = rigtools.load_record("data/servo/steps.csv")   # read and validate a record
    result = rigtools.diagnose(record)                        # what the model gets wrong, and why
    rigtools.catalogue()                                      # the kinds and their causes
    rigtools.estimate_tone(signal, sample_rate_hz)            # one tone's frequency and amplitude
    rigtools.style()                                          # the house style of the figures
    rigtools.config.defaults                                  # every tunable number, by name

and the subpackages, in layers (ARCHITECTURE.md): :mod:`~rigtools.physics`,
:mod:`~rigtools.rigs`, :mod:`~rigtools.identification`, :mod:`~rigtools.design`,
:mod:`~rigtools.virtual_rig`, :mod:`~rigtools.diagnosis`, :mod:`~rigtools.figures`,
:mod:`~rigtools.chapters`.  Names are resolved when first used, so that the command line
and the diagnosis load without matplotlib.
"""
from __future__ import annotations

import importlib

__all__ = ["load_record", "save_record", "make_record", "Record", "RecordError", "diagnose", "catalogue",
           "Diagnosis", "estimate_tone", "style", "config",
           "records", "spectra", "physics", "rigs", "identification", "design", "virtual_rig", "diagnosis",
           "figures", "chapters", "widgets"]

#: Where each public name lives.
_WHERE = {
    "load_record": "rigtools.records", "save_record": "rigtools.records", "make_record": "rigtools.records",
    "Record": "rigtools.records", "RecordError": "rigtools.records",
    "diagnose": "rigtools.diagnosis", "catalogue": "rigtools.diagnosis", "Diagnosis": "rigtools.diagnosis",
    "estimate_tone": "rigtools.spectra", "style": "rigtools.figures.style",
}
_SUBMODULES = {"config", "records", "spectra", "physics", "rigs", "identification", "design", "virtual_rig",
               "diagnosis", "figures", "chapters", "widgets"}


def __getattr__(name: str):
    if name in _WHERE:
        value = getattr(importlib.import_module(_WHERE[name]), name)
    elif name in _SUBMODULES:
        value = importlib.import_module(f"rigtools.{name}")
    else:
        raise AttributeError(f"module 'rigtools' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(__all__))
