"""Figures of the carriage-servo chapter, in the house style of :mod:`rigtools.figures.style`.

A record (command above position), the static velocity against the command with
the dead-zone model of 6.5.1, model outputs against a record with their errors, and
closed-loop runs to the same set points.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rigtools.figures.style import COLORS, PlotHandle, _new_axes, _quantity_of
from rigtools.identification.servo import _time_series, _vector
from rigtools.physics.servo import dead_zone
from rigtools.rigs.servo import DEAD_ZONE_V, SERVO_NOMINAL

__all__ = ["plot_servo_record", "plot_static_velocity", "plot_servo_fit", "plot_setpoint_runs"]


def _model_style(label: str, colors: dict) -> dict:
    """The line keywords of a model: its colour from ``colors`` or its label's first word."""
    key = colors.get(label) or _quantity_of(label)
    return {"color": COLORS.get(key, key)} if key else {}


def plot_servo_record(time, u, x, axes=None, title: str | None = None) -> PlotHandle:
    """A servo record: the command u [V] above the carriage position x [mm], against time.

    Parameters
    ----------
    time, u, x : array_like
        The record's columns [s], [V], [mm].
    axes : (Axes, Axes), optional
        Command and position axes (default: a new figure).
    title : str, optional
        The title over the command.

    Returns
    -------
    PlotHandle
        ``axes`` = (command, position), ``lines`` = (u, x).
    """
    t, u, x = _time_series(time, u, x, "plot_servo_record")
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(8.0, 4.6), sharex=True, gridspec_kw=dict(height_ratios=[1, 1.6]))
    ax_u, ax_x = axes
    (lu,) = ax_u.step(t, u, where="post", color=COLORS["nominal"], lw=1.2)
    (lx,) = ax_x.plot(t, x, color=COLORS["measured"], lw=1.2)
    ax_u.set_ylabel("command u [V]")
    ax_x.set_ylabel("carriage x [mm]")
    ax_x.set_xlabel("time t [s]")
    ax_x.set_xlim(t[0], t[-1])
    if title:
        ax_u.set_title(title)
    return PlotHandle(ax_u.figure, (ax_u, ax_x), (lu, lx))


def plot_static_velocity(u0_V: float = DEAD_ZONE_V, k_mm_per_Vs: float = SERVO_NOMINAL.k_mm_per_Vs, u_V=None,
                         v_mm_per_s=None, moving=None, ax=None, u_range_V: float = 4.0) -> PlotHandle:
    """Static velocity against the command (thesis 6.5.1): the dead-zone model over measured holds.

    The model v = k (u - sign(u) u0) is drawn with the dead zone shaded.

    Parameters
    ----------
    u0_V, k_mm_per_Vs : float
        The model's dead zone [V] and slope [mm/(V s)].
    u_V, v_mm_per_s : array_like, optional
        Measured holds: command and static velocity.
    moving : array_like of bool, optional
        The holds the regression used (filled markers); the others are open.
    ax : Axes, optional
    u_range_V : float
        The half-width of the command axis (widened to the holds).

    Returns
    -------
    PlotHandle
        ``lines`` = (model, [moving holds, other holds]).
    """
    if not (np.isfinite(u0_V) and u0_V >= 0):
        raise ValueError(f"plot_static_velocity: u0_V must be non-negative, got {u0_V!r}")
    fig, ax = _new_axes(ax, (7.0, 4.0))
    if u_V is not None:
        u_range_V = max(u_range_V, 1.05 * float(np.max(np.abs(u_V))))
    grid = np.linspace(-u_range_V, u_range_V, 801)
    ax.axvspan(-u0_V, u0_V, color=COLORS["reference"], alpha=0.12, lw=0)
    (model,) = ax.plot(grid, k_mm_per_Vs * dead_zone(grid, u0_V), color=COLORS["extended"],
                       label=f"v = k (u - sign(u) u0), k = {k_mm_per_Vs:.3g} mm/(V s), u0 = {u0_V:.3g} V")
    lines = [model]
    if u_V is not None:
        u = _vector(u_V, "u_V", "plot_static_velocity")
        v = _vector(v_mm_per_s, "v_mm_per_s", "plot_static_velocity")
        used = np.ones(u.size, bool) if moving is None else np.asarray(moving, bool)
        lines += ax.plot(u[used], v[used], "o", color=COLORS["measured"], ms=5, label="holds used in the fit")
        if (~used).any():
            lines += ax.plot(u[~used], v[~used], "o", mfc="none", mec=COLORS["measured"], ms=5,
                             label="holds left out (creep near the breakaway)")
    ax.axhline(0.0, color="#808080", lw=0.8)
    ax.set_xlabel("command u [V]")
    ax.set_ylabel("static velocity v [mm/s]")
    ax.set_xlim(-u_range_V, u_range_V)
    ax.legend(loc="upper left")
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_servo_fit(time, x, models: dict, axes=None, start_s: float | None = None, stop_s: float | None = None,
                   colors: dict | None = None, legend: str = "best") -> PlotHandle:
    """Measured position and model outputs above their errors x - x_hat.

    A model's colour is ``colors[label]`` (a :data:`rigtools.figures.style.COLORS` key or
    any colour), else the COLORS entry its label's first word names ("nominal ...",
    "extended ..."), else the cycle's.

    Parameters
    ----------
    time, x : array_like
        The record's time [s] and position [mm].
    models : dict
        ``{label: x_hat}``, each as long as the record.
    axes : (Axes, Axes), optional
    start_s, stop_s : float, optional
        The window drawn.
    colors : dict, optional
    legend : str
        A matplotlib legend location, or ``"above"``: above the axes, in two columns,
        where it hides no curve.

    Returns
    -------
    PlotHandle
        ``axes`` = (position, error), ``lines`` = (measured, models..., errors...).
    """
    t = _vector(time, "time", "plot_servo_fit")
    x = _vector(x, "x", "plot_servo_fit")
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.0), sharex=True, gridspec_kw=dict(height_ratios=[1.5, 1]))
    ax_x, ax_e = axes
    window = np.ones(t.size, bool)
    if start_s is not None:
        window &= t >= start_s
    if stop_s is not None:
        window &= t <= stop_s
    lines = ax_x.plot(t[window], x[window], color=COLORS["measured"], lw=2.4, alpha=0.35, label="record")
    errors = []
    colors = dict(colors or {})
    for label, xh in models.items():
        xh = _vector(xh, f"model {label!r}", "plot_servo_fit")
        if xh.size != t.size:
            raise ValueError(f"plot_servo_fit: model {label!r} has {xh.size} values, the record {t.size}")
        kw = _model_style(label, colors)
        lines += ax_x.plot(t[window], xh[window], lw=1.2, label=label, **kw)
        errors += ax_e.plot(t[window], (x - xh)[window], lw=1.0, label=label, **kw)
    ax_e.axhline(0.0, color="#808080", lw=0.8)
    ax_x.set_ylabel("carriage x [mm]")
    ax_e.set_ylabel("x - model [mm]")
    ax_e.set_xlabel("time t [s]")
    if legend == "above":
        ax_x.legend(loc="lower left", bbox_to_anchor=(0.0, 1.01), ncol=2, borderaxespad=0.0)
    else:
        ax_x.legend(loc=legend, framealpha=0.85, frameon=True, facecolor="white", edgecolor="none")
    return PlotHandle(ax_x.figure, (ax_x, ax_e), tuple(lines) + tuple(errors))


def plot_setpoint_runs(time, setpoint, runs: dict, axes=None, colors: dict | None = None) -> PlotHandle:
    """Closed-loop runs to the same set points: position against the set point, and the command.

    Parameters
    ----------
    time, setpoint : array_like
        Time [s] and set point [mm].
    runs : dict
        ``{label: (x, u)}``; colours as in :func:`plot_servo_fit`.
    axes : (Axes, Axes), optional
    colors : dict, optional

    Returns
    -------
    PlotHandle
        ``axes`` = (position, command), ``lines`` = (set point, one position per run,
        one command per run).
    """
    t = _vector(time, "time", "plot_setpoint_runs")
    r = _vector(setpoint, "setpoint", "plot_setpoint_runs")
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.2), sharex=True, gridspec_kw=dict(height_ratios=[1.6, 1]))
    ax_x, ax_u = axes
    lines = ax_x.step(t, r, where="post", color=COLORS["reference"], ls=":", lw=1.6, label="set point")
    commands = []
    colors = dict(colors or {})
    for label, (x, u) in runs.items():
        kw = _model_style(label, colors)
        lines += ax_x.plot(t, _vector(x, "x", "plot_setpoint_runs"), lw=1.3, label=label, **kw)
        commands += ax_u.plot(t, _vector(u, "u", "plot_setpoint_runs"), lw=0.9, label=label, **kw)
    ax_x.set_ylabel("carriage x [mm]")
    ax_u.set_ylabel("command u [V]")
    ax_u.set_xlabel("time t [s]")
    ax_x.legend(loc="best")
    return PlotHandle(ax_x.figure, (ax_x, ax_u), tuple(lines) + tuple(commands))
