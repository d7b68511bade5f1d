"""House style of the book's figures, and small plotting functions that compose.

The style is one set of rcParams (:data:`RC_PARAMS`), applied by :func:`style`,
and one dict of colours (:data:`COLORS`) so that the same quantity has the same
colour on every page: a measurement, the nominal model, the extended model, the
seed's published value, the approximate and the exact linkage.

Every plotting function takes ``ax=None`` (draw into a new figure) or an
existing Axes, and returns a :class:`PlotHandle` holding the figure, the axes,
the data lines and the text labels it drew, as python-control's ``ControlPlot``
does. Axis labels carry their unit in brackets (``"x [mm]"``, ``"fit [%]"``,
``"ratio [-]"``); the generic functions refuse a label without one.

The figures of each subject are in the modules beside this one
(:mod:`rigtools.figures.linkage`, :mod:`rigtools.figures.stroke`,
:mod:`rigtools.figures.spectra`, ...), drawn with :func:`new_axes` in these colours.

Typical use in a notebook::

    %matplotlib inline
    import matplotlib.pyplot as plt
    from rigtools.figures.style import style
    from rigtools.figures.linkage import plot_linkage
    style()                               # once, after %matplotlib inline
    plot_linkage(50.0, 1.0)
    plt.show()
"""
from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
from cycler import cycler


__all__ = [
    "COLORS",
    "LINESTYLES",
    "RC_PARAMS",
    "PlotHandle",
    "style",
    "new_axes",
    "plot_residuals",
    "plot_measured_vs_models",
]

# Okabe-Ito colours: distinguishable with the common colour-vision deficiencies and in grey print.
COLORS: dict[str, str] = {
    "measured": "#000000",     # a record from data/ (black markers)
    "nominal": "#0072B2",      # the nominal model of an experiment kind (blue)
    "extended": "#D55E00",     # the nominal model extended by a diagnosed cause (vermillion)
    "reference": "#CC79A7",    # the value the seed publishes (reddish purple)
    "approximate": "#E69F00",  # an approximate solution, e.g. the linkage (5.20) (orange)
    "exact": "#009E73",        # the exact solution, e.g. the linkage (5.8) (bluish green)
}
"""The fixed colour of each quantity, the same on every page of the book."""

LINESTYLES: dict[str, str] = {
    "measured": "none",
    "nominal": "-",
    "extended": "-",
    "reference": ":",
    "approximate": "--",
    "exact": "-",
}
"""Line style of each quantity; approximations are dashed so that they stay visible on top."""

_CYCLE = ["#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9", "#F0E442", "#000000"]

RC_PARAMS: dict[str, object] = {
    "figure.figsize": (7.0, 4.0),
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "figure.constrained_layout.use": True,
    "font.size": 11,
    "axes.titlesize": 11,
    "axes.labelsize": 11,
    "xtick.labelsize": 10,
    "ytick.labelsize": 10,
    "legend.fontsize": 9.5,
    "legend.frameon": False,
    "axes.grid": True,
    "grid.color": "#d9d9d9",
    "grid.linewidth": 0.6,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "axes.prop_cycle": cycler(color=_CYCLE),
    "axes.formatter.use_mathtext": True,
    "lines.linewidth": 1.8,
    "lines.markersize": 5.0,
}
"""The house rcParams; :func:`style` applies them."""


class _Style:
    """Applies the house rcParams on creation; as a context manager, restores the old ones on exit."""

    def __init__(self, overrides: Mapping[str, object]):
        self._saved = dict(mpl.rcParams.copy())
        mpl.rcParams.update({**RC_PARAMS, **overrides})

    def __enter__(self) -> "_Style":
        return self

    def __exit__(self, *exc_info) -> None:
        # dict.update bypasses re-validation (and deprecation warnings) of the saved values,
        # as matplotlib's own rc_context does.
        dict.update(mpl.rcParams, self._saved)


def style(**overrides) -> _Style:
    """Apply the house style (:data:`RC_PARAMS`, updated by ``overrides``).

    Called as a function it sets the style for the rest of the session (call it after
    ``%matplotlib inline``, which sets rcParams of its own); used as ``with style():`` it
    restores the previous rcParams when the block ends.

    Parameters
    ----------
    **overrides
        rcParams that differ from :data:`RC_PARAMS`.

    Returns
    -------
    context manager
        Restores the previous rcParams on exit.
    """
    unknown = [key for key in overrides if key not in mpl.rcParams]
    if unknown:
        raise KeyError(f"style: unknown rcParams {unknown}")
    return _Style(overrides)


@dataclass(frozen=True, eq=False, repr=False)
class PlotHandle:
    """What a plotting function drew.

    Attributes
    ----------
    figure : the matplotlib Figure.
    axes : tuple of the Axes drawn into (one for a single plot).
    lines : tuple of the Line2D data lines, in the order the function documents.
    texts : tuple of the Text/Annotation labels the function placed (may be empty).
    """

    figure: object
    axes: tuple
    lines: tuple
    texts: tuple = ()

    @property
    def ax(self):
        """The first (for a single plot: the only) Axes."""
        return self.axes[0]

    def __repr__(self) -> str:
        # No memory addresses: a handle left as a cell's value stays comparable under nbval.
        return (f"PlotHandle({len(self.axes)} axes, {len(self.lines)} lines, "
                f"{len(self.texts)} texts)")


# --- helpers ------------------------------------------------------------------------------

_UNIT = re.compile(r"\[[^\]]+\]")


def new_axes(ax=None, figsize=None):
    """The figure and Axes to draw into: ``ax`` and its figure, or a new figure.

    Parameters
    ----------
    ax : matplotlib Axes, optional
        Draw into it; None for a new figure.
    figsize : (float, float), optional
        The new figure's size in inches (default: the house rcParams').

    Returns
    -------
    (Figure, Axes)
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
    return ax.figure, ax


_new_axes = new_axes


def _set_labels(ax, xlabel, ylabel, caller: str) -> None:
    """Set axis labels, insisting on a unit in brackets; None keeps an existing label."""
    for which, label in (("x", xlabel), ("y", ylabel)):
        current = ax.get_xlabel() if which == "x" else ax.get_ylabel()
        if label is None:
            if not current:
                raise ValueError(f"{caller}: give {which}label, with its unit in brackets, e.g. 'x [mm]'")
            continue
        if not _UNIT.search(label):
            raise ValueError(f"{caller}: the {which}label {label!r} has no unit in brackets, "
                             "e.g. 'x [mm]' ('[-]' for a pure number)")
        (ax.set_xlabel if which == "x" else ax.set_ylabel)(label)


def _color(spec):
    """A COLORS key or any matplotlib colour."""
    return COLORS.get(spec, spec)


def _quantity_of(label: str):
    """The COLORS key a legend label names: the label itself, or its first word."""
    key = label.strip().lower()
    if key in COLORS:
        return key
    first = re.split(r"[\s,:;(]+", key, maxsplit=1)[0]
    return first if first in COLORS else None


def _vector(values, name: str, caller: str, length: int | None = None) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"{caller}: {name} must be one-dimensional, got shape {array.shape}")
    if length is not None and array.size != length:
        raise ValueError(f"{caller}: {name} has {array.size} values but the x values have {length}")
    return array


def _finite_scalar(value, name: str, caller: str) -> float:
    if np.ndim(value) != 0 or not np.isfinite(value):
        raise ValueError(f"{caller}: {name} must be one finite number, got {value!r}")
    return float(value)


# --- generic plots of data against models -------------------------------------------------

def plot_residuals(x, residual, ax=None, label: str | None = None, *, xlabel: str | None = None,
                   ylabel: str | None = None, color=None, marker: str | None = None) -> PlotHandle:
    """Residual (data minus model, or one model minus another) against ``x``, with a zero line.

    Call it several times on one Axes to compare residuals; ``xlabel``/``ylabel`` (with their
    units in brackets) are needed on the first call only. ``color`` is a :data:`COLORS` key
    or any matplotlib colour; by default the colour of the quantity ``label`` names (see
    :func:`plot_measured_vs_models`), else the next colour of the cycle.

    Returns
    -------
    PlotHandle with ``lines`` = (the residual line,).
    """
    caller = "plot_residuals"
    xv = _vector(x, "x", caller)
    rv = _vector(residual, "residual", caller, len(xv))
    fig, ax = _new_axes(ax)
    _set_labels(ax, xlabel, ylabel, caller)
    if color is None and label is not None and _quantity_of(label):
        color = _quantity_of(label)
    kwargs = {} if color is None else {"color": _color(color)}
    if not any(line.get_gid() == "rigtools-zero" for line in ax.lines):
        ax.axhline(0.0, color="#808080", lw=0.9, gid="rigtools-zero")
    (line,) = ax.plot(xv, rv, label=label if label is not None else "_nolegend_",
                      marker=marker, **kwargs)
    if label is not None:
        ax.legend()
    return PlotHandle(fig, (ax,), (line,))


def plot_measured_vs_models(xvals, measured, models: Mapping[str, object], ax=None, *,
                            xlabel: str | None = None, ylabel: str | None = None,
                            measured_label: str = "measured",
                            colors: Mapping[str, str] | None = None,
                            yscale: str = "linear") -> PlotHandle:
    """Measured points and model curves against a common x, in the house colours.

    Parameters
    ----------
    xvals : the x of the measurements (1-D).
    measured : the measurements at ``xvals`` (markers in ``COLORS["measured"]``), or None.
    models : ``{legend label: y}`` with y either at ``xvals`` or a tuple ``(x, y)`` on a grid
        of its own (a smooth curve). A label's colour is ``colors[label]`` if given (a
        :data:`COLORS` key or a colour), else the :data:`COLORS` entry the label names by
        itself or by its first word ("nominal (5.49)", "extended: mounting-offset",
        "reference, Table 6.4"), else the next colour of the cycle.
    xlabel, ylabel : axis labels with their units in brackets (needed unless ``ax`` has them).
    yscale : ``"linear"`` or ``"log"`` (ticks then read as plain numbers: 0.1, 1, 10).

    Returns
    -------
    PlotHandle with ``lines`` = the measured markers (if any), then one line per model in
    the order of ``models``.
    """
    caller = "plot_measured_vs_models"
    xv = _vector(xvals, "xvals", caller)
    if not np.all(np.isfinite(xv)):
        raise ValueError(f"{caller}: xvals must be finite")
    colors = dict(colors or {})
    fig, ax = _new_axes(ax)
    _set_labels(ax, xlabel, ylabel, caller)
    lines = []
    if measured is not None:
        yv = _vector(measured, "measured", caller, len(xv))
        (line,) = ax.plot(xv, yv, ls="none", marker="o", mfc="none", mec=COLORS["measured"],
                          mew=1.2, label=measured_label, zorder=3)
        lines.append(line)
    for label, values in models.items():
        if isinstance(values, tuple) and len(values) == 2:
            xm = _vector(values[0], f"the x of model {label!r}", caller)
            ym = _vector(values[1], f"model {label!r}", caller, len(xm))
        else:
            xm, ym = xv, _vector(values, f"model {label!r}", caller, len(xv))
        key = colors.get(label) or _quantity_of(label)
        style_kwargs = {}
        if key is not None:
            style_kwargs["color"] = _color(key)
            if key in LINESTYLES and key != "measured":
                style_kwargs["ls"] = LINESTYLES[key]
        (line,) = ax.plot(xm, ym, label=label, **style_kwargs)
        lines.append(line)
    if yscale == "log":
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(mpl.ticker.FuncFormatter(lambda value, _: f"{value:g}"))
        ax.yaxis.set_minor_formatter(mpl.ticker.NullFormatter())
    elif yscale != "linear":
        raise ValueError(f"{caller}: yscale must be 'linear' or 'log', got {yscale!r}")
    if lines:
        ax.legend()
    return PlotHandle(fig, (ax,), tuple(lines))
