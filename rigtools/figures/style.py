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

Typical use in a notebook::

    %matplotlib inline
    import matplotlib.pyplot as plt
    from rigtools import plotting
    plotting.style()                      # once, after %matplotlib inline
    plotting.plot_linkage(50.0, 1.0)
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

from rigtools.physics.linkage import TABLE_6_1, ShakerGeometry, carriage_distance, frame_displacement_approximate, frame_position_exact, frame_position_mounted, rocker_angle

__all__ = [
    "COLORS",
    "LINESTYLES",
    "RC_PARAMS",
    "PlotHandle",
    "style",
    "linkage_joints",
    "plot_linkage",
    "plot_frame_motion",
    "plot_shaker_state",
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


def _new_axes(ax, figsize=None):
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
    return ax.figure, ax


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


# --- the shaker linkage -------------------------------------------------------------------

JOINTS = ("O", "A", "B", "C", "D", "E", "F", "G")

# Bars of Figs. 5.1-5.3 as (name, joints along the bar); the carriage is the bracket D -> P -> G
# where P = (r_x - b) along the rocker (P = G when h = 0).
_BARS = (
    ("rocker O–A", ("O", "A")),
    ("eccentric B–C", ("B", "C")),
    ("shank C–A", ("C", "A")),
    ("bar D–E", ("D", "E")),
    ("carriage D–G", ("D", "P", "G")),
    ("actuator F–G", ("F", "G")),
)
_BAR_STYLE = {
    "rocker O–A": dict(color="#404040", lw=4.0, solid_capstyle="round"),
    "eccentric B–C": dict(color="#0072B2", lw=3.0),
    "shank C–A": dict(color="#0072B2", lw=2.0),
    "bar D–E": dict(color="#009E73", lw=2.0),
    "carriage D–G": dict(color="#D55E00", lw=2.5),
    "actuator F–G": dict(color="#CC79A7", lw=3.0),
}
# Label offsets in points (B's and C's are set from the crank angle in plot_linkage).
_LABEL_OFFSET = {
    "O": (-11, 5), "A": (5, -13), "B": (-13, 4), "C": (6, 3),
    "D": (4, 5), "E": (-13, 2), "F": (-4, -15), "G": (-4, -15),
}


def linkage_joints(x_mm, theta_rad, geometry: ShakerGeometry = TABLE_6_1) -> dict[str, np.ndarray]:
    """Positions (mm, seen from O) of the joints O, A, ..., G at carriage position ``x_mm``
    and crank angle ``theta_rad`` (Figs. 5.1-5.3, eqs. 5.1 and 5.23-5.26).

    Also returns ``"P"``, the corner of the carriage bracket at distance ``r_x - b`` along
    the rocker (G lies ``h`` below it, across the rocker).
    """
    caller = "linkage_joints"
    x = _finite_scalar(x_mm, "x_mm", caller)
    theta = _finite_scalar(theta_rad, "theta_rad", caller)
    g = geometry
    alpha = float(rocker_angle(theta, g))
    ca, sa = np.cos(alpha), np.sin(alpha)
    r_x = float(carriage_distance(x, alpha, g))
    rho = r_x - g.b
    b_joint = np.array([g.r_A, np.sqrt(g.r_CA**2 - g.r_d**2)])
    return {
        "O": np.array([0.0, 0.0]),
        "A": g.r_A * np.array([ca, sa]),
        "B": b_joint,
        "C": b_joint + g.r_d * np.array([np.cos(theta), np.sin(theta)]),
        "D": r_x * np.array([ca, sa]),
        "E": np.array([g.x_E, float(frame_position_mounted(x, theta, g))]),
        "F": np.array([g.x_F, -g.h]),
        "G": np.array([rho * ca + g.h * sa, rho * sa - g.h * ca]),
        "P": rho * np.array([ca, sa]),
    }


def _crank_inset(ax, joints, g: ShakerGeometry) -> None:
    """A magnified view of the crank: the eccentric B-C on its circle and the start of the shank."""
    inset = ax.inset_axes([0.03, 0.42, 0.24, 0.56])
    b, c, a = joints["B"], joints["C"], joints["A"]
    half = 1.9 * g.r_d
    circle = np.linspace(0.0, 2.0 * np.pi, 181)
    inset.plot(b[0] + g.r_d * np.cos(circle), b[1] + g.r_d * np.sin(circle), color="#808080",
               lw=0.8, ls="--")
    toward_a = c + (a - c) / np.linalg.norm(a - c) * 3.0 * half
    inset.plot([c[0], toward_a[0]], [c[1], toward_a[1]], **_BAR_STYLE["shank C–A"])
    inset.plot([b[0], c[0]], [b[1], c[1]], **_BAR_STYLE["eccentric B–C"])
    inset.plot([b[0]], [b[1]], ls="none", marker="s", ms=12, color="#c8c8c8")
    inset.plot([b[0], c[0]], [b[1], c[1]], ls="none", marker="o", ms=6, mfc="white", mec="black",
               mew=1.2)
    for name, point in (("B", b), ("C", c)):
        away = (point - b) if name == "C" else (b - c)
        away = away / (np.linalg.norm(away) or 1.0)
        inset.annotate(name, xy=tuple(point), xytext=tuple(11.0 * away), textcoords="offset points",
                       fontsize=9, fontweight="bold", ha="center", va="center")
    inset.set_xlim(b[0] - half, b[0] + half)
    inset.set_ylim(b[1] - half, b[1] + half)
    inset.set_aspect("equal", adjustable="box")
    inset.set_xticks([])
    inset.set_yticks([])
    inset.grid(False)
    for spine in inset.spines.values():
        spine.set_visible(True)
        spine.set_color("#a0a0a0")
    inset.set_title(f"crank, magnified", fontsize=8.5, pad=3)


def plot_linkage(x_mm, theta_rad, geometry: ShakerGeometry = TABLE_6_1, ax=None,
                 title: str | None = "default") -> PlotHandle:
    """Draw the joints and bars of the shaker (thesis Figs. 5.1-5.3) at one crank angle.

    The joints come from :func:`linkage_joints` (closed-form rocker angle and carriage
    distance); the actuator is mounted ``geometry.h`` off the rocker line (use
    ``geometry.in_line`` for the ideal linkage of Fig. 5.1). Drawn to scale, equal aspect.

    Returns
    -------
    PlotHandle with ``lines`` = the six bars (rocker O–A, eccentric B–C, shank C–A,
    bar D–E, carriage D–G, actuator F–G), then one line of markers at the joints
    O, A, ..., G in that order; ``texts`` = the eight joint labels (annotations whose
    ``xy`` is the joint).
    """
    g = geometry
    joints = linkage_joints(x_mm, theta_rad, g)
    fig, ax = _new_axes(ax, figsize=(8.0, 4.3))

    # Fixed parts: the vertical guide of the frame, the circle of the crank pin, the bearings.
    y_e = joints["E"][1]
    ax.plot([g.x_E, g.x_E], [y_e - 25.0, y_e + 25.0], color="#808080", lw=6.0, alpha=0.3,
            solid_capstyle="butt")
    ax.annotate("frame guide", xy=(g.x_E, y_e + 25.0), xytext=(0, 3), textcoords="offset points",
                ha="center", va="bottom", fontsize=8.5, color="#606060")
    circle = np.linspace(0.0, 2.0 * np.pi, 181)
    ax.plot(joints["B"][0] + g.r_d * np.cos(circle), joints["B"][1] + g.r_d * np.sin(circle),
            color="#808080", lw=0.8, ls="--")
    fixed = np.array([joints[k] for k in ("O", "B", "F")])
    ax.plot(fixed[:, 0], fixed[:, 1], ls="none", marker="s", ms=12, color="#c8c8c8", zorder=4)

    bars = []
    for name, path in _BARS:
        points = np.array([joints[k] for k in path])
        (line,) = ax.plot(points[:, 0], points[:, 1], label=name, **_BAR_STYLE[name])
        bars.append(line)
    points = np.array([joints[k] for k in JOINTS])
    (marks,) = ax.plot(points[:, 0], points[:, 1], ls="none", marker="o", ms=6, mfc="white",
                       mec="black", mew=1.2, label="_joints", zorder=5)
    ax.legend(handles=bars, loc="upper left", bbox_to_anchor=(0.285, 1.0), fontsize=8.5,
              handlelength=1.6)
    _crank_inset(ax, joints, g)

    # B and C are a few mm apart: put C's label beyond C as seen from B, and B's opposite.
    offsets = dict(_LABEL_OFFSET)
    away = (joints["C"] - joints["B"]) / g.r_d
    offsets["C"] = tuple(11.0 * away)
    offsets["B"] = tuple(-11.0 * away)
    texts = []
    for name in JOINTS:
        texts.append(ax.annotate(
            name, xy=tuple(joints[name]), xytext=offsets[name], textcoords="offset points",
            fontsize=10, fontweight="bold", ha="center", va="center", zorder=6,
            bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.8)))

    # Fixed limits (from the geometry, not the pose) keep the view still while a slider moves.
    ax.set_xlim(min(g.x_F, 0.0) - 30.0, g.r_A + g.r_d + 30.0)
    ax.set_ylim(min(-abs(g.h), 0.0) - 35.0, max(joints["B"][1], g.r_ED) + g.r_d + 40.0)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("horizontal position [mm]")
    ax.set_ylabel("vertical position [mm]")
    if title == "default":
        mount = f"actuator offset h = {g.h:g} mm" if g.h else "actuator in line"
        title = (f"x = {float(x_mm):g} mm, crank angle ωt = {np.degrees(float(theta_rad)):.0f}°, "
                 f"{mount}")
    if title:
        ax.set_title(title)
    return PlotHandle(fig, (ax,), tuple(bars) + (marks,), tuple(texts))


_MOTION_MODELS = ("exact", "mounted", "approximate")


def _frame_displacement(model: str, x: float, theta: np.ndarray, g: ShakerGeometry,
                        at=None):
    """Frame displacement over the revolution ``theta`` (last point = first), about its mean
    for the exact models; with ``at``, also the displacement at the crank angle ``at``."""
    if model == "approximate":
        s = frame_displacement_approximate(x, theta, g)
        return s, (None if at is None else float(frame_displacement_approximate(x, at, g)))
    position = frame_position_exact if model == "exact" else frame_position_mounted
    y = position(x, theta, g)
    mean = y[:-1].mean()
    return y - mean, (None if at is None else float(position(x, at, g)) - mean)


def plot_frame_motion(x_mm, geometry: ShakerGeometry = TABLE_6_1, ax=None, *,
                      models: Sequence[str] | None = None, theta_rad=None,
                      n_points: int = 361) -> PlotHandle:
    """Frame displacement over one crank revolution, in mm against crank angle in degrees.

    Parameters
    ----------
    x_mm : carriage position (5.27) in mm, one value or several (one set of curves each).
    models : any of ``"exact"`` (in-line linkage 5.8), ``"mounted"`` (the linkage with the
        actuator mounting offset, 5.26) and ``"approximate"`` (5.20); by default all three,
        without ``"mounted"`` when ``geometry.h == 0``.
    theta_rad : if given, a cursor and markers at this crank angle.

    The exact displacements are taken about their mean over the revolution. Colours:
    ``COLORS["exact"]``, ``COLORS["extended"]`` (the mounting offset is the extension of
    the model that Chapter 2 diagnoses) and ``COLORS["approximate"]``.

    Returns
    -------
    PlotHandle with ``lines`` = one line per (x, model), x outermost; ``texts`` = one
    "x = ... mm" label per x when several x are drawn.
    """
    caller = "plot_frame_motion"
    g = geometry
    xs = _vector(np.atleast_1d(np.asarray(x_mm, dtype=float)), "x_mm", caller)
    if not np.all(np.isfinite(xs)):
        raise ValueError(f"{caller}: x_mm must be finite")
    if models is None:
        models = ("exact", "mounted", "approximate") if g.h else ("exact", "approximate")
    unknown = [m for m in models if m not in _MOTION_MODELS]
    if unknown or not models:
        raise ValueError(f"{caller}: models must be taken from {_MOTION_MODELS}, got {tuple(models)}")
    if n_points < 9:
        raise ValueError(f"{caller}: n_points must be at least 9")
    labels = {
        "exact": "exact, in line (5.8)",
        "mounted": f"exact, offset h = {g.h:g} mm (5.26)",
        "approximate": "approximate (5.20)",
    }
    color_key = {"exact": "exact", "mounted": "extended", "approximate": "approximate"}

    fig, ax = _new_axes(ax)
    theta = np.linspace(0.0, 2.0 * np.pi, n_points)
    degrees = np.degrees(theta)
    lines, texts = [], []
    at = None
    if theta_rad is not None:
        at = _finite_scalar(theta_rad, "theta_rad", caller) % (2.0 * np.pi)
        ax.axvline(np.degrees(at), color="#808080", lw=1.0, ls=":")
    for i, x in enumerate(xs):
        top = -np.inf
        for model in models:
            s, s_at = _frame_displacement(model, x, theta, g, at)
            key = color_key[model]
            (line,) = ax.plot(degrees, s, color=COLORS[key], ls=LINESTYLES[key],
                              label=labels[model] if i == 0 else "_nolegend_")
            lines.append(line)
            if s_at is not None:
                ax.plot(np.degrees(at), s_at, ls="none", marker="o", ms=6, color=COLORS[key])
            top = max(top, s.max())
        if xs.size > 1:
            texts.append(ax.annotate(f"x = {x:g} mm", xy=(90.0, top), xytext=(0, 4),
                                     textcoords="offset points", ha="center", va="bottom",
                                     fontsize=9))
    if len(models) > 1:
        # A band below the curves for the legend, so that it hides none of them.
        low = min(line.get_ydata().min() for line in lines)
        high = max(line.get_ydata().max() for line in lines)
        span = (high - low) or 1.0
        ax.set_ylim(low - (0.16 + 0.09 * len(models)) * span, high + 0.12 * span)
    ax.set_xlim(0.0, 360.0)
    ax.set_xticks(np.arange(0, 361, 90))
    ax.set_xlabel(r"crank angle $\omega t$ [°]")
    ax.set_ylabel("frame displacement $s$ [mm]")
    if xs.size == 1:
        ax.set_title(f"x = {xs[0]:g} mm")
    if len(models) > 1:
        ax.legend(loc="lower center", ncol=1, fontsize=8.5, frameon=True, facecolor="white",
                  edgecolor="none", framealpha=0.85, borderaxespad=0.2)
    return PlotHandle(fig, (ax,), tuple(lines), tuple(texts))


def plot_shaker_state(x_mm: float = 50.0, theta_deg: float = 60.0,
                      geometry: ShakerGeometry = TABLE_6_1) -> PlotHandle:
    """The linkage at one crank angle above the frame motion over the revolution, with a
    cursor at that angle: the figure of :func:`rigtools.widgets.linkage_explorer`.

    Returns
    -------
    PlotHandle with ``axes`` = (linkage, frame motion) and the lines and texts of
    :func:`plot_linkage` followed by those of :func:`plot_frame_motion`.
    """
    theta = np.radians(_finite_scalar(theta_deg, "theta_deg", "plot_shaker_state"))
    # Stacked, so that the figure keeps legible type at the width of a book page.
    fig, (ax_linkage, ax_motion) = plt.subplots(
        2, 1, figsize=(8.0, 7.6), gridspec_kw=dict(height_ratios=[1.1, 1.0]))
    linkage = plot_linkage(x_mm, theta, geometry, ax=ax_linkage, title=None)
    motion = plot_frame_motion(x_mm, geometry, ax=ax_motion, theta_rad=theta)
    mount = f"actuator offset h = {geometry.h:g} mm" if geometry.h else "actuator in line"
    ax_linkage.set_title(f"linkage at ωt = {float(theta_deg):.0f}°, {mount}")
    ax_motion.set_title(f"frame motion at x = {float(x_mm):g} mm")
    return PlotHandle(fig, (ax_linkage, ax_motion), linkage.lines + motion.lines,
                      linkage.texts + motion.texts)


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
