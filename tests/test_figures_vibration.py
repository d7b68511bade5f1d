"""The figures of Chapters 12 and 14 (rigtools.figures.vibration): each draws the design model's curve it names."""
import math
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from rigtools.design.vibration import paper_design, regulator, sensitivity, transmissibility
from rigtools.figures.vibration import (F, notch_explorer, plot_dwell_isolation, plot_regulator, plot_run,
                                        plot_sensitivity, plot_transmissibility, sensitivity_explorer)

TAU = 2 * math.pi


def test_regulator_sensitivity_and_transmissibility_are_the_design_models():
    d = paper_design("y")
    h = plot_regulator(d)
    r = np.array([regulator(d)(1j * TAU * f) for f in F])
    np.testing.assert_allclose(h.lines[0].get_ydata(), 20 * np.log10(np.abs(r)), rtol=1e-12)
    h = plot_sensitivity(d)
    assert len(h.lines) == 2
    np.testing.assert_allclose(h.lines[0].get_ydata(), 20 * np.log10(sensitivity(d, F)), rtol=1e-12)
    h = plot_transmissibility({"paper": d})
    assert len(h.lines) == 2           # the design and the drive-off axis
    np.testing.assert_allclose(h.lines[0].get_ydata(), 20 * np.log10(transmissibility(d, F, delay_s=1.5e-3)),
                               rtol=1e-12)
    plt.close("all")


def test_explorers_runs_and_dwells_draw():
    assert len(sensitivity_explorer().axes) == 2
    assert len(notch_explorer().lines) >= 2
    t = np.arange(5000) * 1e-3
    run = SimpleNamespace(time=t, base=np.sin(TAU * 5 * t), top=0.25 * np.sin(TAU * 5 * t))
    h = plot_run(run)
    assert h.lines[0].get_xdata().min() >= 3.0 and h.lines[0].get_xdata().max() <= 4.0
    h = plot_dwell_isolation({"a": (np.arange(1, 11), np.full(10, 12.0))})
    np.testing.assert_allclose(h.lines[0].get_ydata(), 12.0)
    plt.close("all")
