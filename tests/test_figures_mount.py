"""The mount chapter's figures (rigtools.figures.mount) draw what they document."""
import numpy as np
import pytest

from rigtools.diagnosis import diagnose
from rigtools.figures.mount import (level_colors, plot_mount_diagnosis, plot_nls_paths, plot_record_levels,
                                    plot_roll_damper, plot_transmissibility_family)
from rigtools.virtual_rig.mount import VirtualMount


@pytest.fixture
def agg():
    import matplotlib
    import matplotlib.pyplot as plt

    backend = matplotlib.get_backend()
    plt.switch_backend("Agg")
    yield plt
    plt.close("all")
    plt.switch_backend(backend)


def _units(ax):
    return "[" in ax.get_xlabel() and "]" in ax.get_xlabel() and "[" in ax.get_ylabel()


def test_figures_draw_what_they_document(agg):
    h = plot_transmissibility_family(8.0, zetas=(0.05, 0.2))
    assert len(h.lines) == 3 and _units(h.ax)
    peak = h.lines[0].get_ydata().max()
    assert peak == pytest.approx(20 * np.log10(np.sqrt(1 + 4 * 0.05**2) / 0.1), abs=0.05)

    h = plot_roll_damper(8.0, 0.05, 0.4, levels=(0.25, 2.0))
    assert len(h.lines) == 3 and _units(h.ax)
    np.testing.assert_allclose(h.lines[0].get_ydata(), 0.0)  # stuck at 0.25 m/s^2

    rec = VirtualMount(fn_Hz=8.0, zeta=0.03, mu_m_per_s2=0.3, seed=1).stepped_sine(
        np.geomspace(4.0, 20.0, 12), (0.5, 2.0))
    h = plot_record_levels(rec, models=lambda f, a: 0 * f)
    assert len(h.lines) == 4 and _units(h.ax)

    result = diagnose(rec)
    h = plot_mount_diagnosis(result)
    assert len(h.axes) == 2 and len(h.lines) == 2 * (2 + bool(result.findings))

    h = plot_nls_paths(lambda a, b: (a - 8) ** 2 + (b - 0.05) ** 2, {"a": [[16, 0.01], [8, 0.05]]},
                       notes={"a": "here"})
    assert len(h.lines) == 1 and len(h.texts) == 1 and _units(h.ax)


def test_level_colors_run_from_light_to_dark(agg):
    colors = level_colors(4)
    assert len(colors) == 4 and level_colors(1) == ["#31688e"]
    luminance = [0.2126 * r + 0.7152 * g + 0.0722 * b for r, g, b, _ in colors]
    assert all(a > b for a, b in zip(luminance, luminance[1:]))
