"""Figures of the chapter "Friction" (paper Figs. 4-6 and the compensation of Section V.B).

The measured points are drawn as open circles in ``COLORS["measured"]``, a fitted line in
``COLORS["nominal"]``, the Stribeck curve in ``COLORS["extended"]`` with its 95 % band, and
the virtual rig's own law dotted in ``COLORS["reference"]``.  The identification they draw
is :mod:`rigtools.identification.friction`, the law :mod:`rigtools.physics.friction`, the
compensation :mod:`rigtools.design.compensation`.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rigtools.design.compensation import DEAD_BAND_RAD_PER_S, V_BAND_RAD_PER_S, compensation_torque
from rigtools.figures.style import COLORS, PlotHandle
from rigtools.identification.friction import StribeckFit, ViscousFit
from rigtools.physics.friction import DELTA, Friction, friction_torque
from rigtools.rigs.platform import AXES

__all__ = ["plot_constant_velocity", "plot_breakaway", "plot_stribeck_curve", "plot_compensation",
           "plot_stribeck_explorer"]

#: The colours of successive breakaway runs.
_CYCLE = ("#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9")


def _new_axes(ax):
    if ax is None:
        _, ax = plt.subplots()
    return ax.figure, ax


def _table(v, T, caller):
    v = np.asarray(v, dtype=float).ravel()
    T = np.asarray(T, dtype=float).ravel()
    if v.shape != T.shape:
        raise ValueError(f"{caller}: {v.size} speeds but {T.size} torques")
    if not (np.all(np.isfinite(v)) and np.all(np.isfinite(T))):
        raise ValueError(f"{caller}: the speeds and torques must be finite")
    return v, T


def plot_constant_velocity(v, T, fit: ViscousFit | None = None, ax=None) -> PlotHandle:
    """Fig. 5: steady torque against constant speed, with the line of each direction.

    Parameters
    ----------
    v, T : array_like
        Constant-velocity tests: speed [rad/s] and steady torque [N m].
    fit : ViscousFit, optional
        The lines to draw (:func:`rigtools.identification.friction.fit_viscous`).
    ax : Axes, optional
        Where to draw.

    Returns
    -------
    PlotHandle
        ``lines`` = (measured points, then the line of each fitted direction).
    """
    v, T = _table(v, T, "plot_constant_velocity")
    fig, ax = _new_axes(ax)
    lines = []
    (m,) = ax.plot(v, T, ls="none", marker="o", mfc="none", mec=COLORS["measured"], mew=1.2,
                   label="measured (steady mean)", zorder=3)
    lines.append(m)
    if fit is not None:
        for d in fit.lines:
            vv = np.linspace(d.direction * fit.v_min_rad_per_s, d.direction * np.max(np.abs(v)), 50)
            if d.direction > 0 and fit.v_min_rad_per_s > 0:
                vv = np.linspace(0.0, np.max(v), 50)
            elif fit.v_min_rad_per_s > 0:
                vv = np.linspace(np.min(v), 0.0, 50)
            name = "positive" if d.direction > 0 else "negative"
            (ln,) = ax.plot(vv, d.torque(vv), color=COLORS["nominal"], ls="-" if d.direction > 0 else "--",
                            label=f"{name}: Tc = {d.Tc_Nm:.3f} N m, c = {1e3 * d.c_Nms:.2f}e-3 N m s")
            lines.append(ln)
        ax.axvspan(-fit.v_min_rad_per_s, fit.v_min_rad_per_s, color="#e8e8e8", zorder=0,
                   label="left out (Stribeck region)")
    ax.axhline(0.0, color="#808080", lw=0.8)
    ax.axvline(0.0, color="#808080", lw=0.8)
    ax.set_xlabel("screw speed v [rad/s]")
    ax.set_ylabel("steady motor torque T [N m]")
    ax.legend(loc="upper left")
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_breakaway(runs, breakaways=None, labels=None, axes=None, window_s: float = 0.01,
                   threshold_rad_per_s: float | None = 1.0) -> PlotHandle:
    """Fig. 4: breakaway tests -- the ramped torque (top) and the motor encoder's speed over
    ``window_s`` (bottom) against time, the detection threshold dashed.

    Magnitudes are drawn, so both directions share the axes.

    Parameters
    ----------
    runs : iterable
        Objects with ``time_s``, ``torque_Nm`` and ``motor_angle_rad`` arrays (e.g. the
        virtual rig's breakaway runs).
    breakaways : sequence of Breakaway, optional
        The breakaway found in each run, marked.
    labels : sequence of str, optional
        A legend label for each run.
    axes : pair of Axes, optional
        Where to draw (torque, speed).
    window_s : float
        The window of the encoder speed.
    threshold_rad_per_s : float or None
        The detection threshold, dashed (None: not drawn).

    Returns
    -------
    PlotHandle
        ``axes`` = (torque, speed) and ``lines`` = the torque lines, then the speed lines.
    """
    runs = list(runs)
    if not runs:
        raise ValueError("plot_breakaway: no runs to draw")
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=True, gridspec_kw=dict(height_ratios=[1.3, 1.0]))
    fig = axes[0].figure
    labels = list(labels) if labels is not None else [None] * len(runs)
    cycle = _CYCLE
    tlines, slines = [], []
    top = 0.0
    for i, run in enumerate(runs):
        col = cycle[i % len(cycle)]
        t = np.asarray(run.time_s, dtype=float)
        th = np.asarray(run.motor_angle_rad, dtype=float)
        h = float(np.median(np.diff(t)))
        n = max(1, int(round(window_s / h)))
        speed = np.abs(th[n:] - th[:-n]) / (n * h)
        (lt,) = axes[0].plot(t, np.abs(run.torque_Nm), color=col, lw=1.1, label=labels[i])
        (ls,) = axes[1].plot(t[n:], speed, color=col, lw=1.1)
        tlines.append(lt)
        slines.append(ls)
        if breakaways is not None and breakaways[i] is not None:
            b = breakaways[i]
            axes[0].plot([b.time_s], [abs(b.torque_Nm)], ls="none", marker="v", ms=8, color=col, mec="black",
                         zorder=4)
            axes[1].axvline(b.time_s, color=col, lw=0.8, ls=":")
        top = max(top, float(np.max(np.abs(run.torque_Nm))))
    if threshold_rad_per_s is not None:
        axes[1].axhline(threshold_rad_per_s, color=COLORS["reference"], ls="--", lw=1.2,
                        label=f"threshold {threshold_rad_per_s:g} rad/s")
        axes[1].set_ylim(0.0, 4.0 * threshold_rad_per_s)
        axes[1].legend(loc="upper left")
    axes[0].set_ylim(0.0, 1.15 * top)
    axes[0].set_ylabel("|motor torque| [N m]")
    axes[1].set_ylabel("|encoder speed| [rad/s]")
    axes[1].set_xlabel("time [s]")
    if any(lab is not None for lab in labels):
        axes[0].legend(loc="upper left")
    return PlotHandle(fig, tuple(axes), tuple(tlines + slines))


def plot_stribeck_curve(friction: Friction | None = None, *, measured=None, breakaway_Nm=None,
                        fit: StribeckFit | None = None, truth: Friction | None = None, delta: float = DELTA,
                        v_max: float = 150.0, ax=None, legend: bool = True) -> PlotHandle:
    """Fig. 6: the Stribeck curve of both directions, with the measurements it was fitted to.

    Parameters
    ----------
    friction : Friction, optional
        The curve to draw (``fit.friction`` if ``fit`` is given and this is None).
    measured : (array_like, array_like), optional
        ``(v, T)`` of constant-velocity tests, drawn as open circles.
    breakaway_Nm : array_like, optional
        Signed breakaway torques, drawn at v = 0 as triangles.
    fit : StribeckFit, optional
        A fit whose 95 % band is shaded.
    truth : Friction, optional
        A law to draw dotted for comparison (the virtual rig's).
    delta : float
        The Stribeck exponent.
    v_max : float
        The speed range drawn, +-v_max.
    ax : Axes, optional
        Where to draw.
    legend : bool
        Draw the legend.

    Returns
    -------
    PlotHandle
        ``lines`` = (positive branch, negative branch, then the measured points, the
        breakaway points and the truth's two branches, each if drawn).
    """
    if friction is None:
        if fit is None:
            raise ValueError("plot_stribeck_curve: give a friction law or a fit")
        friction = fit.friction
    if not v_max > 0:
        raise ValueError("plot_stribeck_curve: v_max must be positive")
    fig, ax = _new_axes(ax)
    lines = []
    for sign in (1, -1):
        vv = sign * np.geomspace(1e-3 * v_max, v_max, 400)
        vv = np.concatenate([[sign * 1e-9], vv])
        label = "Stribeck curve" if sign > 0 else "_nolegend_"
        (ln,) = ax.plot(vv, friction_torque(vv, friction, delta=delta), color=COLORS["extended"], label=label)
        lines.append(ln)
        if fit is not None:
            _, lo, hi = fit.band(vv)
            ax.fill_between(vv, lo, hi, color=COLORS["extended"], alpha=0.2, lw=0,
                            label="95 % band" if sign > 0 else "_nolegend_")
    if measured is not None:
        mv, mt = _table(measured[0], measured[1], "plot_stribeck_curve")
        keep = np.abs(mv) <= v_max
        (m,) = ax.plot(mv[keep], mt[keep], ls="none", marker="o", mfc="none", mec=COLORS["measured"], mew=1.1,
                       label="constant-velocity tests", zorder=3)
        lines.append(m)
    if breakaway_Nm is not None:
        b = np.asarray(breakaway_Nm, dtype=float).ravel()
        (mb,) = ax.plot(np.zeros_like(b), b, ls="none", marker="^", color=COLORS["measured"], ms=6,
                        label="breakaway tests", zorder=4)
        lines.append(mb)
    if truth is not None:
        for sign in (1, -1):
            vv = sign * np.concatenate([[1e-9], np.geomspace(1e-3 * v_max, v_max, 400)])
            (lt,) = ax.plot(vv, friction_torque(vv, truth, delta=delta), color=COLORS["reference"], ls=":",
                            lw=1.6, label="virtual rig's law" if sign > 0 else "_nolegend_")
            lines.append(lt)
    ax.axhline(0.0, color="#808080", lw=0.8)
    ax.axvline(0.0, color="#808080", lw=0.8)
    ax.set_xlim(-v_max, v_max)
    ax.set_xlabel("screw speed v [rad/s]")
    ax.set_ylabel("friction torque T [N m]")
    if legend:
        ax.legend(loc="upper left")
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_compensation(friction: Friction, v_band_rad_per_s: float = V_BAND_RAD_PER_S,
                      dead_band_rad_per_s: float = DEAD_BAND_RAD_PER_S, v_max: float = 10.0,
                      delta: float = DELTA, ax=None) -> PlotHandle:
    """The compensation torque near zero speed against the friction law it compensates.

    The band where it is not the full law is shaded.

    Parameters
    ----------
    friction : Friction
        The law compensated.
    v_band_rad_per_s, dead_band_rad_per_s : float
        The compensation's ramp and dead band
        (:func:`rigtools.design.compensation.compensation_torque`).
    v_max : float
        The speed range drawn, +-v_max.
    delta : float
        The Stribeck exponent.
    ax : Axes, optional
        Where to draw.

    Returns
    -------
    PlotHandle
        ``lines`` = (friction law positive, negative, compensation).
    """
    fig, ax = _new_axes(ax)
    lines = []
    for sign in (1, -1):
        vv = sign * np.concatenate([[1e-9], np.linspace(1e-3, v_max, 300)])
        (ln,) = ax.plot(vv, friction_torque(vv, friction, delta=delta), color=COLORS["extended"],
                        label="friction law" if sign > 0 else "_nolegend_")
        lines.append(ln)
    vv = np.linspace(-v_max, v_max, 2001)
    (lc,) = ax.plot(vv, compensation_torque(vv, friction, v_band_rad_per_s=v_band_rad_per_s,
                                            dead_band_rad_per_s=dead_band_rad_per_s, delta=delta),
                    color=COLORS["nominal"], ls="--",
                    label=f"compensation (dead band {dead_band_rad_per_s:g}, ramp {v_band_rad_per_s:g} rad/s)")
    lines.append(lc)
    edge = dead_band_rad_per_s + v_band_rad_per_s
    ax.axvspan(-edge, edge, color="#e8e8e8", zorder=0)
    ax.axhline(0.0, color="#808080", lw=0.8)
    ax.set_xlim(-v_max, v_max)
    ax.set_xlabel("filtered encoder speed v [rad/s]")
    ax.set_ylabel("torque [N m]")
    ax.legend(loc="upper left")
    return PlotHandle(fig, (ax,), tuple(lines))


_X = AXES["x"].friction


def plot_stribeck_explorer(Tc_pos_Nm: float = _X.Tc_pos_Nm, Ts_pos_Nm: float = _X.Ts_pos_Nm,
                           c_pos_Nms: float = _X.c_pos_Nms, Tc_neg_Nm: float = _X.Tc_neg_Nm,
                           Ts_neg_Nm: float = _X.Ts_neg_Nm, c_neg_Nms: float = _X.c_neg_Nms,
                           vs_rad_per_s: float = _X.vs_rad_per_s, delta: float = DELTA,
                           v_band_rad_per_s: float = V_BAND_RAD_PER_S,
                           dead_band_rad_per_s: float = DEAD_BAND_RAD_PER_S) -> PlotHandle:
    """The figure of the chapter's widget: a Stribeck curve over +-150 rad/s (left) and near
    zero with its compensation torque (right), from the friction parameters as numbers.

    Parameters
    ----------
    Tc_pos_Nm, Ts_pos_Nm, c_pos_Nms, Tc_neg_Nm, Ts_neg_Nm, c_neg_Nms, vs_rad_per_s : float
        The friction law's parameters (:class:`rigtools.physics.friction.Friction`); the
        defaults are the x axis's (:data:`rigtools.rigs.platform.AXES`).
    delta : float
        The Stribeck exponent.
    v_band_rad_per_s, dead_band_rad_per_s : float
        The compensation's ramp and dead band.

    Returns
    -------
    PlotHandle
        ``axes`` = (test range, near zero), ``lines`` those of :func:`plot_stribeck_curve`
        then of :func:`plot_compensation`.
    """
    f = Friction(Tc_pos_Nm, max(Ts_pos_Nm, 0.0), c_pos_Nms, Tc_neg_Nm, max(Ts_neg_Nm, 0.0), c_neg_Nms,
                 max(vs_rad_per_s, 1e-3))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.0, 4.0))
    h1 = plot_stribeck_curve(f, delta=delta, ax=a1, v_max=150.0)
    h2 = plot_compensation(f, v_band_rad_per_s=v_band_rad_per_s, dead_band_rad_per_s=dead_band_rad_per_s,
                           v_max=max(5.0, 3 * vs_rad_per_s), delta=delta,
                           ax=a2)
    a1.set_title("over the test range")
    a2.set_title("near zero speed")
    return PlotHandle(fig, (a1, a2), h1.lines + h2.lines)
