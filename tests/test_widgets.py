"""The widgets: one plotting function, a static figure and a live one (Agg backend, no display)."""
import matplotlib

matplotlib.use("Agg")

import matplotlib as mpl  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from rigtools import widgets  # noqa: E402
from rigtools.figures import linkage as plotting  # noqa: E402
from rigtools.figures.style import PlotHandle  # noqa: E402
from rigtools.rigs.shaker import TABLE_6_1  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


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
