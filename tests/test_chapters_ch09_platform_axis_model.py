"""The chapter module of "The platform and its axis model": the explorer's view and sliders."""
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from rigtools.chapters.ch09_platform_axis_model import axis_bode_explorer, axis_bode_view  # noqa: E402
from rigtools.rigs.platform import AXES  # noqa: E402


def test_the_view_draws_the_axis_with_a_new_mass_and_belt():
    view = axis_bode_view("y")
    h = view(moving_mass_kg=2 * AXES["y"].moving_mass_kg)
    assert len(h.axes) == 4 and len(h.lines) == 10
    assert "15 kg" in h.figure._suptitle.get_text()
    plt.close("all")


def test_explorer_parts():
    pytest.importorskip("ipywidgets")
    view, sliders = axis_bode_explorer("y")
    assert [w.description for w in sliders.values()] == ["moving mass M [kg]", "belt stiffness k_t [N m/rad]"]
    assert sliders["moving_mass_kg"].value == AXES["y"].moving_mass_kg
    assert sliders["k_belt_Nm_per_rad"].value == pytest.approx(AXES["y"].k_belt_Nm_per_rad, abs=0.005)
