"""Figures of the stroke chapters, in the house style of :mod:`rigtools.figures.style`.

* :func:`plot_stroke_fit`, :func:`plot_stroke_residuals`: a ``shaker-stroke`` diagnosis;
* :func:`plot_acceleration_error`, :func:`plot_error_map`: the set-point rules' errors
  (:func:`rigtools.design.stroke.setpoint_errors`).
"""
from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np

from rigtools.figures.style import COLORS, PlotHandle, new_axes

__all__ = ["plot_stroke_fit", "plot_stroke_residuals", "plot_acceleration_error", "plot_error_map"]

_FIGSIZE = (7.0, 4.0)
#: the speed (rad/s) at which :func:`plot_stroke_fit` draws the models' curves
_CURVE_OMEGA_RAD_S = 60.0


def _axes(ax, figsize=_FIGSIZE):
    return new_axes(ax, figsize)


def plot_stroke_fit(diagnosis, ax=None) -> PlotHandle:
    """Displacement amplitude 1000 a / omega^2 against carriage position: record, nominal, extended.

    Parameters
    ----------
    diagnosis : Diagnosis
        A ``shaker-stroke`` diagnosis.
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).

    Returns
    -------
    PlotHandle
        ``lines`` = (record, nominal[, extended]).
    """
    fig, ax = _axes(ax)
    x, y = diagnosis.record_x, diagnosis.record_y
    grid = {"x": np.linspace(x.min(), x.max(), 300)}
    grid["omega"] = np.full_like(grid["x"], _CURVE_OMEGA_RAD_S)
    lines = [ax.plot(x, y, "o", ms=3.5, mfc="none", color=COLORS["measured"], label="record")[0]]
    lines += ax.plot(grid["x"], diagnosis.nominal_model.predict(grid), color=COLORS["nominal"],
                     label="approximate linkage, calibrated (5.49)")
    if diagnosis.findings:
        lines += ax.plot(grid["x"], diagnosis.extended_model.predict(grid), color=COLORS["extended"],
                         label="extended: " + " + ".join(diagnosis.extended_causes))
    ax.set_xlabel("carriage position x [mm]")
    ax.set_ylabel(r"$a/\omega^2$ [mm]")
    ax.legend()
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_stroke_residuals(diagnosis, ax=None) -> PlotHandle:
    """Held-out residuals of the nominal and the extended model against carriage position.

    Parameters
    ----------
    diagnosis : Diagnosis
        A ``shaker-stroke`` diagnosis.
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).

    Returns
    -------
    PlotHandle
        ``lines`` = (nominal[, extended]) residuals in µm.
    """
    fig, ax = _axes(ax)
    x = diagnosis.record_x
    lines = [ax.plot(x, diagnosis.nominal_validation.error * 1e3, "o", ms=3.5, color=COLORS["nominal"],
                     label="approximate linkage (5.49)")[0]]
    if diagnosis.findings:
        lines += ax.plot(x, diagnosis.extended_validation.error * 1e3, "s", ms=3.0, color=COLORS["extended"],
                         label="extended: " + " + ".join(diagnosis.extended_causes))
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xlabel("carriage position x [mm]")
    ax.set_ylabel(r"held-out residual of $a/\omega^2$ [µm]")
    ax.legend()
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_acceleration_error(x_mm, errors: dict, ax=None, goal_pct: float | None = 2.0) -> PlotHandle:
    """Worst relative acceleration error over speed against the wanted carriage position.

    Parameters
    ----------
    x_mm : array_like
        The carriage positions of the errors' rows.
    errors : dict
        A label to an array (len(x), len(omega)) of errors in %.
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).
    goal_pct : float or None
        A horizontal line at this error.

    Returns
    -------
    PlotHandle
        ``lines`` = one per label, then the goal.
    """
    fig, ax = _axes(ax)
    colors = {0: COLORS["nominal"], 1: COLORS["extended"]}
    lines = []
    for i, (label, err) in enumerate(errors.items()):
        lines += ax.semilogy(x_mm, np.max(np.abs(err), axis=1), "o-", ms=3.5, color=colors.get(i),
                             label=label)
    if goal_pct is not None:
        lines.append(ax.axhline(goal_pct, color=COLORS["reference"], ls=":", label=f"goal {goal_pct:g} %"))
    ax.set_xlabel("carriage position for the wanted acceleration x [mm]")
    ax.set_ylabel("worst acceleration error over ω [%]")
    ax.legend()
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_error_map(x_mm, omega_rad_s, errors_pct, ax=None, title: str | None = None,
                   levels=(0.1, 0.5, 1, 2, 5, 10, 50)) -> PlotHandle:
    """Map of |acceleration error| (%) over carriage position and speed, log-spaced contours.

    Parameters
    ----------
    x_mm, omega_rad_s : array_like
        The grid.
    errors_pct : array_like
        Errors in %, shape (len(x_mm), len(omega_rad_s)).
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).
    title : str, optional
        The title.
    levels : sequence of float
        The contours, in %.

    Returns
    -------
    PlotHandle
        ``lines`` = (the colour mesh,).
    """
    fig, ax = _axes(ax, figsize=(6.0, 4.2))
    err = np.maximum(np.abs(np.asarray(errors_pct, float)), 1e-3)
    mesh = ax.pcolormesh(np.asarray(x_mm), np.asarray(omega_rad_s), err.T, shading="nearest",
                         norm=mcolors.LogNorm(vmin=1e-2, vmax=1e2), cmap="viridis")
    cs = ax.contour(np.asarray(x_mm), np.asarray(omega_rad_s), err.T, levels=list(levels), colors="white",
                    linewidths=0.8)
    ax.clabel(cs, fmt=lambda v: f"{v:g} %", fontsize=8)
    fig.colorbar(mesh, ax=ax, label="|acceleration error| [%]")
    ax.set_xlabel("carriage position for the wanted acceleration x [mm]")
    ax.set_ylabel("speed ω [rad/s]")
    ax.grid(False)
    if title:
        ax.set_title(title)
    return PlotHandle(fig, (ax,), (mesh,))

