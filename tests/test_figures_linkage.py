"""The drawings of the shaker linkage and its frame motion (Agg backend, no display)."""
import matplotlib

matplotlib.use("Agg")

import matplotlib as mpl  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools.figures import linkage as plotting  # noqa: E402
from rigtools.figures.style import _UNIT as UNIT, COLORS, PlotHandle  # noqa: E402
from rigtools.physics.linkage import frame_position_exact  # noqa: E402
from rigtools.rigs.shaker import TABLE_6_1  # noqa: E402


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
    assert e[1] == pytest.approx(float(frame_position_exact(50.0, 0.0, TABLE_6_1)), abs=1e-12)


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
