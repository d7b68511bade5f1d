"""Interactive exploration: one plotting function, a static figure in the book and a live one in Jupyter.

The pattern every chapter copies::

    from rigtools.figures.linkage import plot_shaker_state
    plot_shaker_state(x_mm=50.0, theta_deg=60.0)            # the static figure
    plt.show()
    widgets.explore(plot_shaker_state,                       # the live extra (tag the cell
                    x_mm=(5.0, 105.0, 1.0),                   # nbval-ignore-output)
                    theta_deg=(0.0, 360.0, 5.0))

Because the same function draws both, the book never shows a dead widget box where a figure
should be. ipywidgets is imported only when a widget is built.
"""
from __future__ import annotations

import functools
import inspect
from numbers import Real

import matplotlib.pyplot as plt

from rigtools.figures.linkage import plot_shaker_state
from rigtools.physics.linkage import ShakerGeometry
from rigtools.rigs.shaker import TABLE_6_1

__all__ = ["explore", "linkage_explorer"]


def _slider(name: str, spec, default):
    """A FloatSlider/IntSlider for a ``(min, max[, step])`` tuple; anything else unchanged."""
    import ipywidgets as widgets

    if not (isinstance(spec, tuple) and len(spec) in (2, 3)
            and all(isinstance(v, Real) and not isinstance(v, bool) for v in spec)):
        return spec
    low, high = spec[0], spec[1]
    if not low < high:
        raise ValueError(f"explore: the slider {name!r} needs min < max, got {spec}")
    integer = all(isinstance(v, int) for v in spec)
    step = spec[2] if len(spec) == 3 else (1 if integer else (high - low) / 100.0)
    value = default if isinstance(default, Real) and low <= default <= high else low
    cls = widgets.IntSlider if integer else widgets.FloatSlider
    # Redraw on release: a figure takes a tenth of a second, a drag would queue dozens.
    return cls(value=value, min=low, max=high, step=step, description=name,
               continuous_update=False, style={"description_width": "initial"})


def explore(plot_function, /, **sliders):
    """An ``ipywidgets.interactive`` that redraws ``plot_function`` as its sliders move.

    Parameters
    ----------
    plot_function : callable
        A function of keyword arguments that draws one figure (and may return a
        :class:`~rigtools.figures.style.PlotHandle`, kept as ``.result``, not displayed).
    **sliders
        For each argument to explore, a widget, or ``(min, max[, step])`` for a
        slider starting at the function's default, or any abbreviation ``interactive``
        accepts (a list for a drop-down, ``ipywidgets.fixed(value)``). Arguments not named
        keep their defaults and get no control.

    Returns
    -------
    ipywidgets.interactive
    """
    import ipywidgets as widgets

    signature = inspect.signature(plot_function)
    accepts_any = any(p.kind is p.VAR_KEYWORD for p in signature.parameters.values())
    unknown = [name for name in sliders if name not in signature.parameters and not accepts_any]
    if unknown:
        raise TypeError(f"explore: {plot_function.__name__} has no argument(s) {unknown}; "
                        f"it takes {list(signature.parameters)}")
    if not sliders:
        raise TypeError("explore: name at least one argument to put on a slider")
    controls = {}
    parameters = []
    for name, spec in sliders.items():
        default = signature.parameters[name].default if name in signature.parameters else None
        controls[name] = _slider(name, spec, default)
        parameters.append(inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY))

    @functools.wraps(plot_function)
    def draw(**kwargs):
        result = plot_function(**kwargs)
        # Show the figure while interactive's Output widget is capturing. ipywidgets flushes
        # inline figures itself only if matplotlib names the backend by its module path,
        # and matplotlib >= 3.9 calls it "inline"; plt.show() works under either name (and
        # does nothing under Agg).
        plt.show()
        return result

    # interactive builds a control for every argument it sees: show it only the explored ones.
    draw.__signature__ = inspect.Signature(parameters)
    del draw.__wrapped__
    return widgets.interactive(draw, **controls)


def linkage_explorer(geometry: ShakerGeometry = TABLE_6_1):
    """The shaker linkage and its frame motion, with sliders for the carriage position x
    (5-105 mm, the actuator's stroke range by (5.30)) and the crank angle (0-360 degrees).

    Draws :func:`rigtools.figures.linkage.plot_shaker_state`.

    Parameters
    ----------
    geometry : ShakerGeometry
        The linkage drawn.

    Returns
    -------
    ipywidgets.interactive
    """
    import ipywidgets as widgets

    def view(x_mm: float = 50.0, theta_deg: float = 60.0):
        return plot_shaker_state(x_mm, theta_deg, geometry)

    style = {"description_width": "initial"}
    layout = widgets.Layout(width="420px")
    x_slider = widgets.FloatSlider(value=50.0, min=5.0, max=105.0, step=1.0,
                                   description="carriage position x [mm]", style=style,
                                   layout=layout, continuous_update=False)
    theta_slider = widgets.FloatSlider(value=60.0, min=0.0, max=360.0, step=5.0,
                                       description="crank angle ωt [°]", style=style,
                                       layout=layout, continuous_update=False)
    return explore(view, x_mm=x_slider, theta_deg=theta_slider)
