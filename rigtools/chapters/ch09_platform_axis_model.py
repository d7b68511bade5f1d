"""Chapter "The platform and its axis model": the explorer of the axis's Bode diagram.

The widget itself is built in the notebook with :func:`rigtools.widgets.explore` (widgets
lie above the chapter modules); this module gives it the function it redraws and its
sliders::

    view, sliders = axis_bode_explorer("x")
    explore(view, **sliders)
"""
from __future__ import annotations

from rigtools.figures.platform import plot_axis_bode, with_belt_stiffness
from rigtools.rigs.platform import axis

__all__ = ["MASS_RANGE_KG", "BELT_RANGE_NM_PER_RAD", "axis_bode_view", "axis_bode_explorer"]

#: The moving mass's slider: (min, max, step) [kg].
MASS_RANGE_KG = (1.0, 30.0, 0.5)
#: The belt stiffness's slider: (min, max, step) [N m/rad].
BELT_RANGE_NM_PER_RAD = (0.1, 10.0, 0.05)
_SLIDER_WIDTH = "420px"


def axis_bode_view(name: str = "x"):
    """The function the explorer redraws: :func:`plot_axis_bode` of an axis with a new mass and belt.

    Parameters
    ----------
    name : str
        The axis (``'x'``, ``'y'`` or ``'z'``).

    Returns
    -------
    callable
        ``view(moving_mass_kg, k_belt_Nm_per_rad) -> PlotHandle``, its defaults the axis's own.
    """
    p = axis(name)

    def view(moving_mass_kg: float = p.moving_mass_kg, k_belt_Nm_per_rad: float = p.k_belt_Nm_per_rad):
        return plot_axis_bode(with_belt_stiffness(p, k_belt_Nm_per_rad, moving_mass_kg))

    return view


def axis_bode_explorer(name: str = "x"):
    """The view and the sliders of the explorer: the moving mass and the belt's torsional stiffness.

    A heavier payload on the same belt lowers the belt mode.  ipywidgets is imported here,
    when the sliders are built.

    Parameters
    ----------
    name : str
        The axis.

    Returns
    -------
    view : callable
        :func:`axis_bode_view` of the axis.
    sliders : dict
        ``ipywidgets.FloatSlider`` s by argument name, for :func:`rigtools.widgets.explore`.
    """
    import ipywidgets as widgets

    p = axis(name)
    style = {"description_width": "initial"}
    layout = widgets.Layout(width=_SLIDER_WIDTH)
    lo, hi, step = MASS_RANGE_KG
    mass = widgets.FloatSlider(value=p.moving_mass_kg, min=lo, max=hi, step=step,
                               description="moving mass M [kg]", style=style, layout=layout,
                               continuous_update=False)
    lo, hi, step = BELT_RANGE_NM_PER_RAD
    belt = widgets.FloatSlider(value=round(p.k_belt_Nm_per_rad, 2), min=lo, max=hi, step=step,
                               description="belt stiffness k_t [N m/rad]", style=style, layout=layout,
                               continuous_update=False)
    return axis_bode_view(name), {"moving_mass_kg": mass, "k_belt_Nm_per_rad": belt}
