"""Figures: the house style (:mod:`.style`) and every plot function of the book, by subject.

Result objects plot themselves by delegating here (``Diagnosis.plot()`` ->
:func:`.diagnosis.plot_diagnosis`).  Figures draw; they compute nothing a chapter reports.
"""
from rigtools.figures import control, diagnosis, friction, hammer, linkage, mount, platform, \
    position, servo, spectra, stroke, style, vibration  # noqa: F401  (the subpackage's modules, as attributes)
