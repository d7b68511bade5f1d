"""Figures of the chapter "Friction compensation and position control" (paper Sections V.B,
V.C and Fig. 10).

The closed forms they draw (the placed poles of the position loop and what its filters
make of them, the position loop's own transmissibility, the virtual mass of the
acceleration loop, the belt mode's damping under the viscous compensation, the describing
function of an over-compensated axis) are the design's, :mod:`rigtools.design.vibration`;
the virtual platform's runs are the chapter's (:mod:`rigtools.chapters.ch13_friction_compensation_position`)
and arrive here as arguments.  House style of :mod:`rigtools.figures.style`: the design model is the
nominal model (``COLORS["nominal"]``), a closed form or an approximation of it
``COLORS["approximate"]`` (dashed), the virtual platform's runs "measured"
(black) or, several of them, the colour cycle.

Units: SI inside; travel in mm and torque in N m on the figures.
"""
from __future__ import annotations

import math
from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import FancyArrowPatch, FancyBboxPatch
from matplotlib.ticker import FuncFormatter, NullFormatter

from rigtools.design.compensation import compensation_torque
from rigtools.design.vibration import _check_design, _frequencies  # the design's own argument checks
from rigtools.design.vibration import (LimitCycle, VibrationDesign, belt_mode, belt_mode_damping, closed_loop,
                                       paper_design, placed_poles, position_loop_transmissibility,
                                       rigid_loop_polynomial, setpoint_response, speed_filter, virtual_mass_poles)
from rigtools.figures.platform import frequency_response
from rigtools.figures.style import COLORS, LINESTYLES, PlotHandle
from rigtools.physics.axis import AxisParameters
from rigtools.physics.friction import Friction, friction_torque
from rigtools.rigs.platform import AXES
from rigtools.virtual_rig.campaign import compensation_for, tracking_error_m

__all__ = [
    "plot_speed_filter",
    "plot_compensation_near_zero",
    "plot_belt_damping",
    "plot_position_transmissibility",
    "plot_position_poles",
    "plot_setpoint_response",
    "plot_slow_move",
    "plot_limit_cycle",
    "plot_block_diagram",
    "plot_circle",
    "plot_position_loop",
]

TAU = 2 * math.pi
_GUIDE = dict(color="#808080", lw=0.8, ls=":")
_CYCLE = ["#0072B2", "#D55E00", "#009E73", "#E69F00", "#CC79A7", "#56B4E9"]




def _log_frequency(ax, f_range):
    ax.set_xscale("log")
    ax.set_xlim(*f_range)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _band(ax, lo=3.0, hi=10.0, label=None):
    ax.axvspan(lo, hi, color="#eeeeee", zorder=0, lw=0, label=label)


# --- figures ---------------------------------------------------------------------------------

def plot_speed_filter(f_v_Hz=(5.0, 10.0, 20.0), axes=None, f_range=(0.3, 100.0)) -> PlotHandle:
    """What the low-pass on the encoder speed costs: its phase lag (left) and the share of the
    viscous torque the compensation leaves uncompensated, |1 - H_v| = |s/(s + w_v)| (right),
    for each corner in ``f_v_Hz``; the vibration band 3-10 Hz shaded.

    Returns a PlotHandle with ``lines`` = the lag lines, then the residual lines.

    Parameters
    ----------
    f_v_Hz : float, optional
        The compensation filter's corner [Hz] (default the design's).
    axes : sequence of matplotlib Axes, optional
        Where to draw (default: a new figure).
    f_range : (float, float)
        The frequency axis's range [Hz].

    Returns
    -------
    PlotHandle
    """
    fv = np.atleast_1d(np.asarray(f_v_Hz, dtype=float))
    if fv.size == 0 or np.any(~np.isfinite(fv)) or np.any(fv <= 0):
        raise ValueError("plot_speed_filter: the corners must be positive")
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.8))
    fig = axes[0].figure
    f = np.geomspace(*f_range, 600)
    lags, res = [], []
    for i, c in enumerate(fv):
        h = speed_filter(f, c)
        kw = dict(color=COLORS["nominal"], lw=2.2) if c == 10.0 else dict(color=_CYCLE[(i + 2) % 6], lw=1.4)
        lags += axes[0].plot(f, -np.degrees(np.angle(h)), label=f"f_v = {c:g} Hz", **kw)
        res += axes[1].plot(f, 100 * np.abs(1 - h), label=f"f_v = {c:g} Hz", **kw)
    for ax in axes:
        _band(ax)
        _log_frequency(ax, f_range)
        ax.set_xlabel("frequency f [Hz]")
    axes[0].set_ylabel("phase lag of the speed [°]")
    axes[0].set_ylim(0, 90)
    axes[0].yaxis.set_major_locator(plt.MultipleLocator(15))
    axes[1].set_ylabel("viscous torque left [%]")
    axes[1].set_ylim(0, 100)
    axes[0].legend(loc="upper left")
    axes[0].set_title("lag of the filtered encoder speed")
    axes[1].set_title("|1 - H_v|: what the compensation misses")
    return PlotHandle(fig, tuple(axes), tuple(lags + res))


def plot_compensation_near_zero(friction: Friction, v_band_rad_per_s: float = 0.5,
                                dead_band_rad_per_s: float = 0.25, v_max: float = 3.0, ax=None) -> PlotHandle:
    """The friction law near zero speed and two compensations of it: the ramp through zero of
    :func:`rigtools.identification.friction.compensation_torque` (no dead band, band +-``v_band``) and the dead band
    of :func:`rigtools.virtual_rig.campaign.compensation_for` (zero below ``dead_band``, full from
    twice it).

    Returns a PlotHandle with ``lines`` = (law positive, law negative, ramp, dead band).

    Parameters
    ----------
    friction : Friction
        The friction law (default the axis's).
    v_band_rad_per_s : float
        The ramp's band [rad/s].
    dead_band_rad_per_s : float
        The dead band [rad/s].
    v_max : float
        The speed axis's extent [rad/s].
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    PlotHandle
    """
    if not (v_band_rad_per_s > 0 and dead_band_rad_per_s > 0 and v_max > 2 * dead_band_rad_per_s):
        raise ValueError("plot_compensation_near_zero: the bands must be positive and below v_max / 2")
    fig, ax = _new(ax)
    lines = []
    for sign in (1, -1):
        vv = sign * np.concatenate([[1e-9], np.linspace(1e-3, v_max, 300)])
        lines += ax.plot(vv, friction_torque(vv, friction), color=COLORS["extended"], lw=2.4,
                         label="friction law (Ch. 10)" if sign > 0 else "_nolegend_")
    vv = np.linspace(-v_max, v_max, 1201)
    # one speed at a time, as the 1 kHz controller calls it (the scalar path of compensation_torque)
    ramp = [compensation_torque(float(v), friction, v_band_rad_per_s=v_band_rad_per_s, dead_band_rad_per_s=0.0)
            for v in vv]
    lines += ax.plot(vv, ramp,
                     color=COLORS["approximate"], ls="--", label=f"ramp through zero, ±{v_band_rad_per_s:g} rad/s")
    name = next((k for k, q in _axes_by_friction().items() if q == friction), None)
    if name is None:
        raise ValueError("plot_compensation_near_zero: the dead band is drawn for an axis's own friction law")
    comp = compensation_for(name, dead_band_rad_per_s=dead_band_rad_per_s)
    lines += ax.plot(vv, [comp(v) for v in vv], color=COLORS["nominal"],
                     label=f"dead band ±{dead_band_rad_per_s:g} rad/s (used)")
    ax.axhline(0.0, color="#808080", lw=0.8)
    ax.axvline(0.0, color="#808080", lw=0.8)
    ax.set_xlim(-v_max, v_max)
    ax.set_xlabel("speed the compensation reads [rad/s]")
    ax.set_ylabel("torque [N m]")
    ax.legend(loc="upper left")
    return PlotHandle(fig, (ax,), tuple(lines))


def _axes_by_friction():
    return {k: q.friction for k, q in AXES.items()}


def plot_belt_damping(designs: Mapping[str, VibrationDesign], f_v_Hz=None, ax=None) -> PlotHandle:
    """Damping ratio of the belt mode against the corner of the compensation's speed filter,
    for each design (position loop closed, acceleration loop open): the closed loop's pole
    (solid) and the modal estimate :func:`belt_mode_damping` (dashed). Below zero the belt mode
    is unstable.

    Returns a PlotHandle with ``lines`` = (pole line, estimate line) per design.

    Parameters
    ----------
    designs : mapping of str to VibrationDesign
        The designs by label.
    f_v_Hz : float, optional
        The compensation filter's corner [Hz] (default the design's).
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    PlotHandle
    """
    fv = np.geomspace(2.0, 2000.0, 40) if f_v_Hz is None else _frequencies(f_v_Hz, "plot_belt_damping")
    fig, ax = _new(ax)
    lines = []
    for i, (label, d) in enumerate(designs.items()):
        d = _check_design(d, "plot_belt_damping")
        col = _CYCLE[i % len(_CYCLE)]
        z_pole, z_est = [], []
        for f in fv:
            dd = d.with_(compensation_filter_Hz=float(f))
            s = belt_mode(closed_loop(dd, acceleration_loop=False), d.axis)
            z_pole.append(-s.real / abs(s))
            z_est.append(belt_mode_damping(dd)["zeta"])
        lines += ax.plot(fv, 100 * np.array(z_pole), color=col, label=label)
        lines += ax.plot(fv, 100 * np.array(z_est), color=col, ls="--", lw=1.2)
    ax.axhline(0.0, color="black", lw=0.9)
    ax.plot([], [], color="#606060", ls="--", lw=1.2, label="modal estimate")
    _log_frequency(ax, (fv[0], fv[-1]))
    ax.set_xlabel("corner of the speed filter f_v [Hz]")
    ax.set_ylabel("belt-mode damping ratio [%]")
    ax.legend(loc="best")
    return PlotHandle(fig, (ax,), tuple(lines))


def _new(ax, figsize=None):
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
    return ax.figure, ax


def plot_position_transmissibility(p: AxisParameters, designs: Mapping[str, VibrationDesign] | None = None,
                                   ax=None, f_range=(0.3, 100.0)) -> PlotHandle:
    """|a_top/a_b| of the position loop alone (no acceleration loop): the closed form
    :func:`position_loop_transmissibility` of the rigid axis (dashed) and the design model with
    the belt and the filters (solid) for each design, with the drive-off plateau J_rot/J_tot.

    Returns a PlotHandle with ``lines`` = (closed form, design model) per design, then the plateau.

    Parameters
    ----------
    p : AxisParameters
        The axis.
    designs : mapping of str to VibrationDesign
        The designs by label.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    f_range : (float, float)
        The frequency axis's range [Hz].

    Returns
    -------
    PlotHandle
    """
    if designs is None:
        base = paper_design(p.name)
        designs = {"2 Hz, damping 1.1 (paper)": base,
                   "0.5 Hz, damping 1.0": base.with_(position_Hz=0.5, position_damping=1.0)}
    fig, ax = _new(ax)
    f = np.geomspace(*f_range, 600)
    lines = []
    for i, (label, d) in enumerate(designs.items()):
        col = COLORS["nominal"] if i == 0 else _CYCLE[(i + 1) % 6]
        t_cf = position_loop_transmissibility(p, f, d.position_Hz, d.position_damping)
        cl = closed_loop(d, acceleration_loop=False)
        t_m = np.abs(frequency_response(cl, "a_top", "a_b", f))
        lines += ax.plot(f, 20 * np.log10(t_cf), color=col, ls="--", lw=1.3)
        lines += ax.plot(f, 20 * np.log10(t_m), color=col, label=label)
    rho = (p.J_screw_kgm2 + p.J_motor_star_kgm2) / p.J_total_kgm2
    lines += ax.plot(f, np.full_like(f, 20 * math.log10(rho)), color=COLORS["approximate"],
                     ls=LINESTYLES["approximate"], label="drive off, J_rot/J_tot")
    ax.plot([], [], color="#606060", ls="--", lw=1.3, label="closed form, rigid axis")
    _band(ax)
    _log_frequency(ax, f_range)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("|a_top / a_b| [dB]")
    ax.legend(loc="lower left")
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_position_poles(d: VibrationDesign, ax=None, f_max_Hz: float = 5.0) -> PlotHandle:
    """The s-plane near the origin: the placed poles, the rigid axis's closed-loop poles with
    the design's filters, the virtual-mass estimate and the full design model's poles (both
    loops, belt and conditioning), all in Hz (s / 2 pi).

    Returns a PlotHandle with ``lines`` = (placed, rigid with filters, virtual mass, full model).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    f_max_Hz : float
        The largest frequency drawn [Hz].

    Returns
    -------
    PlotHandle
    """
    d = _check_design(d, "plot_position_poles")
    fig, ax = _new(ax, figsize=(7.0, 4.2))
    sets = [
        ("placed (pole placement)", placed_poles(d), dict(marker="o", mfc="none", ms=11, mew=1.6,
                                                          color=COLORS["reference"])),
        ("rigid axis, filters of the design", np.roots(rigid_loop_polynomial(d)),
         dict(marker="x", ms=9, mew=1.8, color=COLORS["nominal"])),
        ("virtual mass m + mu (estimate)", virtual_mass_poles(d), dict(marker="s", mfc="none", ms=9, mew=1.4,
                                                                       color=COLORS["approximate"])),
        ("design model, both loops", closed_loop(d).poles(), dict(marker="+", ms=12, mew=1.8,
                                                                  color=COLORS["extended"])),
    ]
    lines = []
    for label, poles, kw in sets:
        q = np.asarray(poles, dtype=complex) / TAU
        q = q[np.abs(q) <= f_max_Hz]
        (ln,) = ax.plot(q.real, q.imag, ls="none", label=label, **kw)
        lines.append(ln)
    ax.axvline(0.0, color="black", lw=0.9)
    ax.axhline(0.0, color="#808080", lw=0.8)
    ax.set_xlim(-f_max_Hz, 0.3)
    ax.set_xlabel("Re s / 2π [Hz]")
    ax.set_ylabel("Im s / 2π [Hz]")
    ax.legend(loc="upper left")
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_setpoint_response(d: VibrationDesign, ax=None, f_range=(0.05, 20.0)) -> PlotHandle:
    """|x / x_ref| of the design model with both loops closed (:func:`setpoint_response`): the
    set-point through the position loop only, with its acceleration fed forward through the
    inertia, and also taken out of the acceleration loop (as the virtual platform does).

    Returns a PlotHandle with ``lines`` = (none, inertia, full).

    Parameters
    ----------
    d : VibrationDesign
        The design.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    f_range : (float, float)
        The frequency axis's range [Hz].

    Returns
    -------
    PlotHandle
    """
    d = _check_design(d, "plot_setpoint_response")
    fig, ax = _new(ax)
    f = np.geomspace(*f_range, 500)
    lines = []
    for mode, label, kw in (("none", "position loop only", dict(color=COLORS["approximate"], ls="--")),
                            ("inertia", "+ m s² x_ref fed forward", dict(color=COLORS["extended"], ls="-.")),
                            ("full", "+ set-point acceleration out of the acceleration loop",
                             dict(color=COLORS["nominal"]))):
        lines += ax.plot(f, 20 * np.log10(np.abs(setpoint_response(d, f, mode))), label=label, **kw)
    _band(ax)
    _log_frequency(ax, f_range)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("|x / x_ref| [dB]")
    ax.legend(loc="lower left")
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_slow_move(runs: Mapping[str, object], axes=None, t_range=None,
                   predicted: Mapping[str, np.ndarray] | None = None) -> PlotHandle:
    """The slow position move on the virtual platform, one run per label: the tracking error
    (encoder less set-point, top) and the friction torque at the screw (bottom) against time;
    ``predicted`` maps labels to a model's error [m] at the runs' times (e.g.
    :func:`friction_disturbance_error`), drawn dashed in the run's colour.

    Returns a PlotHandle with ``axes`` = (error, friction) and ``lines`` = the error lines,
    the friction lines, then the predicted lines.

    Parameters
    ----------
    runs : mapping
        Runs by label.
    axes : sequence of matplotlib Axes, optional
        Where to draw (default: a new figure).
    t_range : (float, float), optional
        The time axis's range [s].
    predicted : mapping, optional
        Predicted errors [m] by label.

    Returns
    -------
    PlotHandle
    """
    if not runs:
        raise ValueError("plot_slow_move: no runs to draw")
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(9.0, 6.4), sharex=True,
                                 gridspec_kw=dict(height_ratios=[1.3, 1.0]))
    fig = axes[0].figure
    el, fl = [], []
    for i, (label, run) in enumerate(runs.items()):
        col = _CYCLE[i % len(_CYCLE)]
        el += axes[0].plot(run.time, 1e3 * (run.x_encoder - run.x_ref), color=col, lw=1.3, label=label)
        fl += axes[1].plot(run.time, run.friction, color=col, lw=0.9)
    ql = []
    for label, e in (predicted or {}).items():
        col = _CYCLE[list(runs).index(label) % len(_CYCLE)]
        run = runs[label]
        ql += axes[0].plot(run.time, 1e3 * np.asarray(e), color=col, ls="--", lw=1.0)
    axes[0].axhline(0.0, color="#808080", lw=0.8)
    axes[1].axhline(0.0, color="#808080", lw=0.8)
    axes[0].set_ylabel("error x_m - x_ref [mm]")
    axes[1].set_ylabel("friction at the screw [N m]")
    axes[1].set_xlabel("time t [s]")
    if t_range is not None:
        axes[1].set_xlim(*t_range)
    axes[0].legend(loc="upper right", ncol=len(runs) if len(runs) <= 4 else 2)
    return PlotHandle(fig, tuple(axes), tuple(el + fl + ql))


def plot_limit_cycle(runs: Mapping[str, object], predictions: Mapping[str, LimitCycle] | None = None,
                     ax=None) -> PlotHandle:
    """Travel error against time for a move and hold, one run per label, with the describing-
    function amplitude of each predicted limit cycle as a dotted band +-X.

    Returns a PlotHandle with ``lines`` = the runs' lines, then the predicted bounds.

    Parameters
    ----------
    runs : mapping
        Runs by label.
    predictions : mapping, optional
        Describing-function predictions by label.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    PlotHandle
    """
    fig, ax = _new(ax, figsize=(9.0, 3.8))
    lines = []
    for i, (label, run) in enumerate(runs.items()):
        lines += ax.plot(run.time, 1e3 * (run.x_encoder - run.x_ref), color=_CYCLE[i % len(_CYCLE)], lw=1.2,
                         label=label)
    t_end = max(float(run.time[-1]) for run in runs.values()) if runs else 1.0
    for i, (label, lc) in enumerate((predictions or {}).items()):
        col = _CYCLE[(list(runs).index(label) if label in runs else i) % len(_CYCLE)]
        for sign in (1, -1):
            lines += ax.plot([0.0, t_end], [sign * 1e3 * lc.amplitude_m] * 2, color=col, ls=":", lw=1.4,
                             label=(f"describing function, share {lc.share:g}: ±{1e3 * lc.amplitude_m:.1f} mm"
                                    if sign > 0 else "_nolegend_"))
    ax.axhline(0.0, color="#808080", lw=0.8)
    ax.set_xlim(0.0, t_end)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("error x_m - x_ref [mm]")
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, fontsize=8.5)
    return PlotHandle(fig, (ax,), tuple(lines))


def _box(ax, xy, w, h, text, color="#ffffff", edge="#404040", fs=9.0):
    x, y = xy
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02,rounding_size=0.08",
                                fc=color, ec=edge, lw=1.2))
    return ax.text(x, y, text, ha="center", va="center", fontsize=fs, linespacing=1.35)


def _sum(ax, xy, r=0.17):
    ax.add_patch(plt.Circle(xy, r, fc="white", ec="#404040", lw=1.2, zorder=3))
    return ax.text(xy[0], xy[1], "Σ", ha="center", va="center", fontsize=9.5, zorder=4)


def _wire(ax, pts, arrow=True, color="#404040"):
    """A polyline through ``pts``, with an arrow head on its last segment."""
    pts = np.asarray(pts, dtype=float)
    stop = len(pts) - 1 if arrow else len(pts)
    ax.plot(pts[:stop, 0], pts[:stop, 1], color=color, lw=1.1, solid_capstyle="butt")
    if arrow:
        ax.add_patch(FancyArrowPatch(tuple(pts[-2]), tuple(pts[-1]), arrowstyle="-|>", mutation_scale=10,
                                     color=color, lw=1.1, shrinkA=0, shrinkB=0))


def _label(ax, xy, text, ha="center", va="bottom", fs=8.5, **kw):
    return ax.text(xy[0], xy[1], text, ha=ha, va=va, fontsize=fs, color="#202020", **kw)


def plot_block_diagram(ax=None) -> PlotHandle:
    """The combined controller of one axis (paper Fig. 10, redrawn from Sections V.A-V.C and
    the virtual platform's controller): the acceleration loop (regulator (12) and notch, on the
    conditioned top acceleration less the set-point's acceleration as the accelerometer would
    see it), the set-point's feedforward m s^2 x_ref, the position PD on the motor encoder, and
    the friction compensation on the filtered encoder speed, summed into the motor torque.

    Returns a PlotHandle with ``texts`` = the block and signal labels.

    Parameters
    ----------
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    PlotHandle
    """
    if ax is None:
        fig, ax = plt.subplots(figsize=(11.0, 5.9))
    fig = ax.figure
    ax.set_xlim(0.0, 12.6)
    ax.set_ylim(0.0, 6.9)
    ax.set_aspect("equal")
    ax.axis("off")
    blue, orange, green, purple, grey = "#dbe9f6", "#fbe3d3", "#d9f0e6", "#f0e3ee", "#ececec"
    T = []
    xc, w = 6.4, 2.7                                   # the column of the four actions
    rows = {"a": 5.3, "ff": 4.1, "p": 2.9, "c": 1.6}
    T.append(_box(ax, (11.0, 3.5), 2.0, 1.7, "axis\nmotor, belt, screw\nfriction $T_f$", color=grey, fs=9.5))
    ax.add_patch(FancyBboxPatch((8.75, 1.25), 0.5, 4.4, boxstyle="round,pad=0.02,rounding_size=0.2",
                                fc="white", ec="#404040", lw=1.2))
    T.append(ax.text(9.0, 3.5, "Σ", ha="center", va="center", fontsize=12))
    T.append(_box(ax, (xc, rows["a"]), w, 0.85, r"vibration control (V.A)" "\n" r"$-R(s)\,N(s)$: regulator (12), notch",
                  color=blue))
    T.append(_box(ax, (xc, rows["ff"]), w, 0.85, "set-point feedforward\n" r"$m\,s^2 x_{ref}\;(+\,k_{pn} r\, x_{ref}$ on z)",
                  color=purple))
    T.append(_box(ax, (xc, rows["p"]), w, 0.85, "position control (V.C)\n" r"$K_p + K_d\,s$, pole placement",
                  color=green))
    T.append(_box(ax, (xc, rows["c"]), w, 0.85, "friction compensation (V.B)\n$T_c(\\omega, x)$, Stribeck curve",
                  color=orange))
    for key, name in (("a", "$u_a$"), ("ff", "$u_{ff}$"), ("p", "$u_p$"), ("c", "$u_c$")):
        y = rows[key]
        _wire(ax, [(xc + w / 2, y), (8.75, y)])
        T.append(_label(ax, (8.2, y + 0.04), name))
    _wire(ax, [(9.25, 3.5), (10.0, 3.5)])
    T.append(_label(ax, (9.62, 3.54), "$T_m$"))
    # the acceleration loop: top accelerometer, conditioning, less the set-point's acceleration
    T.append(_box(ax, (7.9, 6.45), 1.9, 0.6, "$H_c(s)$ conditioning", color=blue))
    _wire(ax, [(11.0, 4.35), (11.0, 6.45), (8.85, 6.45)])
    T.append(_label(ax, (11.08, 5.2), "$a_{top}$", ha="left", va="center"))
    _wire(ax, [(6.95, 6.45), (4.0, 6.45), (4.0, rows["a"] + 0.17)])
    T.append(_sum(ax, (4.0, rows["a"])))
    _wire(ax, [(4.17, rows["a"]), (xc - w / 2, rows["a"])])
    T.append(_box(ax, (2.3, rows["a"]), 1.7, 0.7, "$H_c(s)\\,s^2$", color=purple, fs=9.5))
    _wire(ax, [(3.15, rows["a"]), (3.83, rows["a"])])
    T.append(_label(ax, (3.7, rows["a"] - 0.34), "−", fs=11))
    T.append(_label(ax, (4.08, rows["a"] + 0.22), "+", ha="left", fs=9))
    # the set-point and its branches
    _wire(ax, [(0.15, rows["p"]), (1.23, rows["p"])])
    T.append(_label(ax, (0.2, rows["p"] + 0.05), "$x_{ref}$", ha="left"))
    _wire(ax, [(0.6, rows["p"]), (0.6, rows["a"]), (1.45, rows["a"])])
    _wire(ax, [(0.6, rows["ff"]), (xc - w / 2, rows["ff"])])
    ax.plot([0.6], [rows["p"]], marker="o", ms=3.5, color="#404040")
    ax.plot([0.6], [rows["ff"]], marker="o", ms=3.5, color="#404040")
    T.append(_sum(ax, (1.4, rows["p"])))
    _wire(ax, [(1.57, rows["p"]), (xc - w / 2, rows["p"])])
    T.append(_label(ax, (3.2, rows["p"] + 0.04), "$e$"))
    # the motor encoder: position loop and speed
    _wire(ax, [(12.0, 3.5), (12.35, 3.5), (12.35, 0.45), (1.4, 0.45), (1.4, rows["p"] - 0.17)])
    T.append(_label(ax, (12.4, 2.0), "$x_m$\nmotor\nencoder", ha="left", va="center"))
    T.append(_label(ax, (1.5, rows["p"] - 0.45), "−", ha="left", fs=11))
    ax.plot([3.1], [0.45], marker="o", ms=3.5, color="#404040")
    T.append(_box(ax, (3.1, rows["c"]), 2.0, 0.75, "difference, low-pass\n$\\omega_v / (s + \\omega_v)$",
                  color=orange))
    _wire(ax, [(3.1, 0.45), (3.1, rows["c"] - 0.375)])
    _wire(ax, [(4.1, rows["c"]), (xc - w / 2, rows["c"])])
    T.append(_label(ax, (4.58, rows["c"] + 0.04), "$\\omega_f$"))
    T.append(_label(ax, (xc, rows["c"] - 0.75), "(below 0.5 rad/s the set-point's speed)", fs=8, style="italic"))
    # the lower base
    _wire(ax, [(11.0, 1.55), (11.0, 2.65)])
    T.append(_label(ax, (11.0, 1.5), "$a_b$, lower base", va="top"))
    return PlotHandle(fig, (ax,), (), tuple(T))


def plot_circle(runs: Mapping[str, tuple], axes=None, t0: float = 3.0) -> PlotHandle:
    """The circle in the xz plane: for each case (label -> (run_x, run_z)) the path after
    ``t0`` with the set-point (left) and the radial error below 2 Hz against time (right).

    Returns a PlotHandle with ``axes`` = (path, error) and ``lines`` = (set-point, then each
    case's path), then each case's error line.

    Parameters
    ----------
    runs : mapping
        Runs by label.
    axes : sequence of matplotlib Axes, optional
        Where to draw (default: a new figure).
    t0 : float
        Start of the settled part [s].

    Returns
    -------
    PlotHandle
    """
    if not runs:
        raise ValueError("plot_circle: no runs to draw")
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(11.0, 4.6), gridspec_kw=dict(width_ratios=[1.0, 1.5]))
    fig = axes[0].figure
    first = next(iter(runs.values()))
    m = first[0].time >= t0
    lines = axes[0].plot(1e3 * first[0].x_ref[m], 1e3 * first[1].x_ref[m], color=COLORS["reference"],
                         ls=":", lw=2.0, label="set-point")
    err_lines = []
    for i, (label, (rx, rz)) in enumerate(runs.items()):
        col = [COLORS["nominal"], COLORS["extended"], "#009E73", "#E69F00"][i % 4]
        mm = rx.time >= t0
        lines += axes[0].plot(1e3 * rx.x_encoder[mm], 1e3 * rz.x_encoder[mm], color=col, lw=1.0, label=label)
        ex, ez = tracking_error_m(rx), tracking_error_m(rz)
        err_lines += axes[1].plot(rx.time, 1e3 * np.hypot(ex, ez), color=col, lw=1.3, label=label)
    axes[0].set_aspect("equal")
    axes[0].set_xlabel("x [mm]")
    axes[0].set_ylabel("z [mm]")
    axes[0].legend(loc="center", fontsize=8.5)
    axes[1].axvspan(0, t0, color="#eeeeee", lw=0, zorder=0)
    axes[1].set_xlabel("time t [s]")
    axes[1].set_ylabel("error below 2 Hz, |(e_x, e_z)| [mm]")
    axes[1].set_xlim(0, first[0].time[-1])
    axes[1].set_ylim(bottom=0)
    axes[1].legend(loc="upper right")
    return PlotHandle(fig, tuple(axes), tuple(lines + err_lines))


def plot_position_loop(position_Hz: float = 2.0, damping: float = 1.1, mu_Nm_per_m_s2: float = 0.28,
                       name: str = "x") -> PlotHandle:
    """The figure of the chapter's widget: for a position loop at ``position_Hz`` with
    ``damping`` and the regulator gain ``mu``, the transmissibility of the design model with
    the position loop alone and with both loops (left), and the poles near the origin (right).

    Parameters
    ----------
    position_Hz : float
        The position loop's natural frequency [Hz].
    damping : float
        Its damping ratio.
    mu_Nm_per_m_s2 : float
        The regulator gain [N m per m/s^2].
    name : str
        The axis ('x', 'y' or 'z').

    Returns
    -------
    PlotHandle
    """
    base = paper_design(name)
    d = base.with_(position_Hz=max(float(position_Hz), 0.05), position_damping=max(float(damping), 0.05),
                   mu_Nm_per_m_s2=max(float(mu_Nm_per_m_s2), 0.0))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11.0, 4.2))
    f = np.geomspace(0.3, 100.0, 500)
    lines = []
    for label, dd, col, ls in (("paper's design, both loops", base, COLORS["reference"], ":"),
                               ("position loop alone", d, COLORS["approximate"], "--"),
                               ("both loops", d, COLORS["nominal"], "-")):
        cl = closed_loop(dd, acceleration_loop=(label != "position loop alone"))
        lines += a1.plot(f, 20 * np.log10(np.abs(frequency_response(cl, "a_top", "a_b", f))), color=col, ls=ls,
                         label=label)
    _band(a1)
    _log_frequency(a1, (0.3, 100.0))
    a1.set_xlabel("frequency f [Hz]")
    a1.set_ylabel("|a_top / a_b| [dB]")
    a1.legend(loc="lower left")
    a1.set_title(f"position loop {d.position_Hz:g} Hz, damping {d.position_damping:g}, mu {d.mu_Nm_per_m_s2:g}")
    h = plot_position_poles(d, ax=a2, f_max_Hz=max(5.0, 2.5 * d.position_Hz))
    return PlotHandle(fig, (a1, a2), tuple(lines) + h.lines)
