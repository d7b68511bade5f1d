"""The house style, the composable plots and the widgets (Agg backend, no display)."""
import matplotlib

matplotlib.use("Agg")

import matplotlib as mpl  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.figures import style as plotting
from rigtools import widgets
from rigtools.figures.style import COLORS, PlotHandle
from rigtools.physics.linkage import TABLE_6_1, frame_position_exact

UNIT = plotting._UNIT


@pytest.fixture(autouse=True)
def _close_figures():
    saved = dict(mpl.rcParams.copy())
    yield
    plt.close("all")
    dict.update(mpl.rcParams, saved)


def _has_units(ax):
    return bool(UNIT.search(ax.get_xlabel())) and bool(UNIT.search(ax.get_ylabel()))


def _annotation(handle, name):
    (text,) = [t for t in handle.texts if t.get_text() == name]
    return np.asarray(text.xy, dtype=float)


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


# --- the linkage ------------------------------------------------------------------------

@pytest.mark.parametrize("geometry", [TABLE_6_1, TABLE_6_1.in_line])
@pytest.mark.parametrize("x_mm, theta", [(5.0, 0.3), (50.0, 2.0), (105.0, 4.5)])
def test_plot_linkage_puts_the_joints_where_the_geometry_says(geometry, x_mm, theta):
    g = geometry
    h = plotting.plot_linkage(x_mm, theta, g)
    assert isinstance(h, PlotHandle)
    assert len(h.lines) == 7  # six bars and the joints
    assert [t.get_text() for t in h.texts] == list("OABCDEFG")
    assert h.ax.get_aspect() == 1.0
    assert _has_units(h.ax) and "[mm]" in h.ax.get_xlabel() and "[mm]" in h.ax.get_ylabel()

    o, a, e = (_annotation(h, k) for k in "OAE")
    np.testing.assert_allclose(o, [0.0, 0.0], atol=1e-12)
    assert np.hypot(*a) == pytest.approx(g.r_A, abs=1e-9)
    assert e[0] == pytest.approx(g.x_E, abs=1e-12)
    # the plotted markers sit on the labelled joints, in the order O..G
    joints = h.lines[-1].get_xydata()
    np.testing.assert_allclose(joints[1], a, atol=1e-12)
    np.testing.assert_allclose(joints[5], e, atol=1e-12)
    # the bars have their lengths: shank C-A, bar D-E, actuator F-G = r_a of (5.27)
    c, d, f, gj = (_annotation(h, k) for k in "CDFG")
    assert np.hypot(*(c - a)) == pytest.approx(g.r_CA, abs=1e-9)
    assert np.hypot(*(e - d)) == pytest.approx(g.r_ED, abs=1e-9)
    assert np.hypot(*(gj - f)) == pytest.approx(x_mm - g.b - g.x_F, abs=1e-9)
    np.testing.assert_allclose(f, [g.x_F, -g.h], atol=1e-12)


def test_plot_linkage_at_rest_in_line_has_d_at_x():
    h = plotting.plot_linkage(50.0, 0.0, TABLE_6_1.in_line)
    d = _annotation(h, "D")
    np.testing.assert_allclose(d, [50.0, 0.0], atol=1e-9)  # (5.18): x = r_x at alpha = 0
    e = _annotation(h, "E")
    assert e[1] == pytest.approx(float(frame_position_exact(50.0, 0.0)), abs=1e-12)


def test_plot_linkage_refuses_bad_input():
    with pytest.raises(ValueError, match="x_mm"):
        plotting.plot_linkage(np.nan, 0.0)
    with pytest.raises(ValueError, match="theta_rad"):
        plotting.plot_linkage(50.0, [0.0, 1.0])


def test_plot_linkage_draws_into_a_given_axes():
    fig, ax = plt.subplots()
    h = plotting.plot_linkage(30.0, 1.0, ax=ax)
    assert h.ax is ax and h.figure is fig


# --- frame motion -----------------------------------------------------------------------

def test_plot_frame_motion_draws_three_models_by_default():
    h = plotting.plot_frame_motion(50.0)
    assert len(h.lines) == 3
    colors = [mpl.colors.to_hex(line.get_color()) for line in h.lines]
    assert colors == [COLORS["exact"].lower(), COLORS["extended"].lower(), COLORS["approximate"].lower()]
    assert "[mm]" in h.ax.get_ylabel() and "[°]" in h.ax.get_xlabel()
    assert len(h.ax.get_legend().get_texts()) == 3


def test_plot_frame_motion_in_line_and_several_x():
    h = plotting.plot_frame_motion([5.0, 55.0, 105.0], TABLE_6_1.in_line)
    assert len(h.lines) == 3 * 2          # no mounted curve when h = 0
    assert len(h.texts) == 3              # one x label per x
    assert len(h.ax.get_legend().get_texts()) == 2
    # the approximate curve is A(x) sin(theta): peak x r_d / r_A at 90 degrees
    approx = h.lines[-1]
    xdata, ydata = approx.get_xdata(), approx.get_ydata()
    assert xdata[0] == 0.0 and xdata[-1] == 360.0
    assert ydata[np.argmin(abs(xdata - 90.0))] == pytest.approx(105.0 * 9.0 / 207.0, rel=1e-12)
    # the exact curve is about its mean, and close to the approximation
    exact = h.lines[-2].get_ydata()
    assert abs(exact[:-1].mean()) < 1e-12
    assert np.max(abs(exact - ydata)) < 0.1


def test_plot_frame_motion_refuses_unknown_model():
    with pytest.raises(ValueError, match="models"):
        plotting.plot_frame_motion(50.0, models=("exact", "wrong"))


def test_plot_shaker_state_has_two_labelled_axes():
    h = plotting.plot_shaker_state(20.0, 120.0)
    assert len(h.axes) == 2
    assert all(_has_units(ax) for ax in h.axes)
    assert len(h.lines) == 7 + 3
    assert repr(h) == "PlotHandle(2 axes, 10 lines, 8 texts)"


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


# --- widgets ----------------------------------------------------------------------------

def test_linkage_explorer_builds_and_redraws():
    ipywidgets = pytest.importorskip("ipywidgets")
    w = widgets.linkage_explorer()
    assert isinstance(w, ipywidgets.interactive)
    sliders = [c for c in w.children if isinstance(c, ipywidgets.FloatSlider)]
    assert [(s.min, s.max) for s in sliders] == [(5.0, 105.0), (0.0, 360.0)]
    assert isinstance(w.result, PlotHandle) and len(w.result.axes) == 2
    sliders[0].value = 10.0
    assert w.result.axes[1].get_title() == "frame motion at x = 10 mm"


def test_explore_makes_sliders_from_ranges_at_the_defaults():
    ipywidgets = pytest.importorskip("ipywidgets")

    def draw(x_mm: float = 30.0, n: int = 3, geometry=TABLE_6_1):
        return plotting.plot_frame_motion(x_mm, geometry)

    w = widgets.explore(draw, x_mm=(5.0, 105.0), n=(1, 5))
    x_slider, n_slider = w.children[:2]
    assert isinstance(x_slider, ipywidgets.FloatSlider) and x_slider.value == 30.0
    assert isinstance(n_slider, ipywidgets.IntSlider) and n_slider.value == 3
    assert not x_slider.continuous_update
    assert isinstance(w.result, PlotHandle)
    with pytest.raises(TypeError, match="no argument"):
        widgets.explore(draw, y_mm=(0.0, 1.0))
    with pytest.raises(ValueError, match="min < max"):
        widgets.explore(draw, x_mm=(5.0, 5.0))
