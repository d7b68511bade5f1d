"""Drawings of the shaker's linkage (thesis Figs. 5.1-5.3) and of its frame motion.

* :func:`linkage_joints`: the joints' positions at a carriage position and crank angle;
* :func:`plot_linkage`: the bars and joints, to scale;
* :func:`plot_frame_motion`: the frame displacement over one revolution by the exact,
  mounted and approximate models;
* :func:`plot_shaker_state`: both, stacked (the figure of
  :func:`rigtools.widgets.linkage_explorer`).

House style of :mod:`rigtools.figures.style`.
"""
from __future__ import annotations

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np

from rigtools.figures.style import COLORS, LINESTYLES, PlotHandle, _finite_scalar, _vector, new_axes
from rigtools.physics.linkage import (ShakerGeometry, carriage_distance, frame_displacement_approximate,
                                      frame_position_exact, frame_position_mounted, rocker_angle)
from rigtools.rigs.shaker import TABLE_6_1

__all__ = ["JOINTS", "linkage_joints", "plot_linkage", "plot_frame_motion", "plot_shaker_state"]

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

    Parameters
    ----------
    x_mm : float
        Carriage position in mm.
    theta_rad : float
        Crank angle in rad.
    geometry : ShakerGeometry
        The linkage.

    Returns
    -------
    dict of ndarray
        (x, y) by joint name, and ``"P"``, the corner of the carriage bracket at distance
        ``r_x - b`` along the rocker (G lies ``h`` below it, across the rocker).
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

    Parameters
    ----------
    x_mm : float
        Carriage position in mm.
    theta_rad : float
        Crank angle in rad.
    geometry : ShakerGeometry
        The linkage.
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).
    title : str or None
        The title; ``"default"`` names x, the angle and the mounting.

    Returns
    -------
    PlotHandle with ``lines`` = the six bars (rocker O–A, eccentric B–C, shank C–A,
    bar D–E, carriage D–G, actuator F–G), then one line of markers at the joints
    O, A, ..., G in that order; ``texts`` = the eight joint labels (annotations whose
    ``xy`` is the joint).
    """
    g = geometry
    joints = linkage_joints(x_mm, theta_rad, g)
    fig, ax = new_axes(ax, figsize=(8.0, 4.3))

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

    fig, ax = new_axes(ax)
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

    Parameters
    ----------
    x_mm : float
        Carriage position in mm.
    theta_deg : float
        Crank angle in degrees.
    geometry : ShakerGeometry
        The linkage.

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
