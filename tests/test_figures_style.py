"""The house style and the generic composable plots (Agg backend, no display)."""
import matplotlib

matplotlib.use("Agg")

import matplotlib as mpl  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.figures import style as plotting  # noqa: E402
from rigtools.figures.style import COLORS, PlotHandle, new_axes  # noqa: E402

UNIT = plotting._UNIT


@pytest.fixture(autouse=True)
def _close_figures():
    saved = dict(mpl.rcParams.copy())
    yield
    plt.close("all")
    dict.update(mpl.rcParams, saved)


def _has_units(ax):
    return bool(UNIT.search(ax.get_xlabel())) and bool(UNIT.search(ax.get_ylabel()))


# --- style and colours ------------------------------------------------------------------

def test_colors_cover_the_quantities_of_the_book():
    for key in ("measured", "nominal", "extended", "reference", "approximate", "exact"):
        assert mpl.colors.is_color_like(COLORS[key])
    assert len(set(COLORS.values())) == len(COLORS)


def test_style_applies_and_the_context_restores():
    before = mpl.rcParams["axes.spines.top"]
    with plotting.style(**{"font.size": 13.0}):
        assert mpl.rcParams["axes.spines.top"] is False
        assert mpl.rcParams["axes.spines.right"] is False
        assert mpl.rcParams["axes.grid"] is True
        assert mpl.rcParams["figure.constrained_layout.use"] is True
        assert mpl.rcParams["font.size"] == 13.0
    assert mpl.rcParams["axes.spines.top"] == before


def test_style_refuses_an_unknown_rcparam():
    with pytest.raises(KeyError, match="unknown rcParams"):
        plotting.style(**{"axes.not_a_param": 1})


# --- generic plots ----------------------------------------------------------------------

def test_plot_residuals_composes_and_needs_units():
    x = np.linspace(5.0, 105.0, 11)
    h1 = plotting.plot_residuals(x, 0.01 * x, label="exact", xlabel="x [mm]", ylabel="error [%]")
    h2 = plotting.plot_residuals(x, -0.01 * x, ax=h1.ax, label="extended")
    assert h2.ax is h1.ax and len(h1.lines) == len(h2.lines) == 1
    assert mpl.colors.to_hex(h1.lines[0].get_color()) == COLORS["exact"].lower()
    assert mpl.colors.to_hex(h2.lines[0].get_color()) == COLORS["extended"].lower()
    zero_lines = [line for line in h1.ax.lines if line.get_gid() == "rigtools-zero"]
    assert len(zero_lines) == 1
    assert len(h1.ax.get_legend().get_texts()) == 2
    with pytest.raises(ValueError, match="no unit"):
        plotting.plot_residuals(x, x, xlabel="x", ylabel="error [%]")
    with pytest.raises(ValueError, match="give xlabel"):
        plotting.plot_residuals(x, x)
    with pytest.raises(ValueError, match="has 3 values"):
        plotting.plot_residuals(x, [1.0, 2.0, 3.0], xlabel="x [mm]", ylabel="e [mm]")


def test_plot_measured_vs_models_uses_the_house_colours():
    x = np.array([10.0, 40.0, 70.0, 100.0])
    grid = np.linspace(0.0, 110.0, 50)
    h = plotting.plot_measured_vs_models(
        x, 2.0 * x + 1.0,
        {"nominal (5.49)": 2.0 * x, "extended: mounting-offset": (grid, 2.0 * grid + 1.0),
         "someone else's model": x},
        xlabel="carriage position x [mm]", ylabel="peak acceleration a [m/s$^2$]")
    assert len(h.lines) == 4
    assert h.lines[0].get_linestyle() == "None"
    hexes = [mpl.colors.to_hex(line.get_color()) for line in h.lines[1:3]]
    assert hexes == [COLORS["nominal"].lower(), COLORS["extended"].lower()]
    assert mpl.colors.to_hex(h.lines[0].get_markeredgecolor()) == COLORS["measured"].lower()
    assert len(h.lines[2].get_xdata()) == 50
    assert [t.get_text() for t in h.ax.get_legend().get_texts()][0] == "measured"
    assert _has_units(h.ax)


def test_plot_measured_vs_models_without_measurements_and_explicit_colours():
    x = np.linspace(5.0, 105.0, 5)
    h = plotting.plot_measured_vs_models(x, None, {"A(x)": x / 23.0}, colors={"A(x)": "approximate"},
                                         xlabel="x [mm]", ylabel="A [mm]")
    assert len(h.lines) == 1
    assert mpl.colors.to_hex(h.lines[0].get_color()) == COLORS["approximate"].lower()
    assert h.lines[0].get_linestyle() == "--"


def test_plot_measured_vs_models_refuses_mismatched_data():
    with pytest.raises(ValueError, match="measured has 2 values"):
        plotting.plot_measured_vs_models([1.0, 2.0, 3.0], [1.0, 2.0], {}, xlabel="x [mm]",
                                         ylabel="y [mm]")
    with pytest.raises(ValueError, match="one-dimensional"):
        plotting.plot_measured_vs_models(np.ones((2, 2)), None, {}, xlabel="x [mm]", ylabel="y [mm]")


def test_new_axes_makes_or_reuses():
    fig, ax = new_axes(figsize=(3.0, 2.0))
    assert tuple(fig.get_size_inches()) == (3.0, 2.0)
    fig2, ax2 = new_axes(ax)
    assert fig2 is fig and ax2 is ax


def test_plot_handle_repr_has_no_addresses():
    fig, ax = new_axes()
    (line,) = ax.plot([0, 1], [0, 1])
    h = PlotHandle(fig, (ax,), (line,))
    assert h.ax is ax and repr(h) == "PlotHandle(1 axes, 1 lines, 0 texts)"
