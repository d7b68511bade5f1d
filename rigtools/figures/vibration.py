"""Figures of the chapters "Vibration control" and "The experimental tests, simulated".

House style of :mod:`rigtools.figures.style`: the design model is the nominal model
(``COLORS["nominal"]``), a variant of it (no conditioning, no notch, the improved
design) the extended colour, the paper's published numbers the reference colour;
the virtual platform's records are "measured" (black).  Frequencies in Hz on a
logarithmic axis, magnitudes in dB.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from scipy import signal

from rigtools.figures.style import COLORS, PlotHandle
from rigtools.physics.axis import open_loop_transmissibility
from rigtools.virtual_rig.campaign import PAPER_RESULTS, TestResult, tracking_error_m
from rigtools.rigs.platform import axis
from rigtools.design.vibration import VibrationDesign, closed_loop, freqresp, loop_gain, paper_design, regulator, sensitivity, transmissibility

__all__ = ["plot_regulator", "plot_sensitivity", "plot_transmissibility", "sensitivity_explorer",
           "notch_explorer", "plot_position_tracking", "plot_acceleration_spectra", "plot_dwell_isolation",
           "plot_run"]

F = np.logspace(-1, math.log10(300.0), 700)


def _db(x):
    return 20 * np.log10(np.abs(x))


def _logf(ax, ylabel):
    ax.set_xscale("log")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(ylabel)


def _band(ax, lo=1.0, hi=10.0):
    ax.axvspan(lo, hi, color="#eeeeee", zorder=0, lw=0)


def plot_regulator(design: VibrationDesign | None = None, ax=None) -> PlotHandle:
    """Bode magnitude and phase of R(s) (12), with its pole and zero marked.

    Parameters
    ----------
    design : VibrationDesign
        The design.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    PlotHandle
    """
    d = design or paper_design("y")
    if ax is None:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(7.0, 4.6))
    else:
        axes = ax
        fig = axes[0].figure
    R = regulator(d)
    r = np.array([R(1j * 2 * np.pi * f) for f in F])
    l1, = axes[0].plot(F, _db(r), color=COLORS["nominal"], label="R(s), eq. (12)")
    l2, = axes[1].plot(F, np.degrees(np.angle(r)), color=COLORS["nominal"])
    for a in axes:
        for f, name in ((d.pole_Hz, "pole"), (d.zero_Hz, "zero")):
            a.axvline(f, color="#808080", lw=0.8, ls=":")
    axes[0].text(d.pole_Hz, _db(r).max(), f" pole {d.pole_Hz:g} Hz", va="top", fontsize=9)
    axes[0].text(d.zero_Hz, _db(r).min(), f" zero {d.zero_Hz:g} Hz", va="bottom", fontsize=9)
    axes[0].set_ylabel("|R| [dB re 1 N m/(m/s²)]")
    axes[1].set_ylabel("phase [deg]")
    axes[1].set_xscale("log")
    axes[1].set_xlabel("frequency [Hz]")
    return PlotHandle(fig, tuple(axes), (l1, l2))


def plot_sensitivity(design: VibrationDesign | None = None, ax=None, *, compare_conditioning: bool = True,
                     f_Hz=F) -> PlotHandle:
    """|S| = |1/(1 + L)| of the acceleration loop, with and without the signal
    conditioning (paper Fig. 11), and the vibration band shaded.

    Parameters
    ----------
    design : VibrationDesign
        The design.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    compare_conditioning : bool
        Also draw |S| without the conditioning.
    f_Hz : array_like
        Frequencies [Hz].

    Returns
    -------
    PlotHandle
    """
    d = design or paper_design("y")
    fig, ax = (plt.subplots() if ax is None else (ax.figure, ax))
    _band(ax)
    lines = []
    l, = ax.plot(f_Hz, _db(sensitivity(d, f_Hz)), color=COLORS["nominal"], label="with signal conditioning")
    lines.append(l)
    if compare_conditioning:
        l, = ax.plot(f_Hz, _db(sensitivity(d, f_Hz, with_conditioning=False)), color=COLORS["extended"],
                     ls="--", label="without")
        lines.append(l)
    ax.axhline(0, color="#808080", lw=0.8)
    _logf(ax, "|S| [dB]")
    ax.set_title(f"disturbance sensitivity, axis {d.axis.name}, pole {d.pole_Hz:g} Hz, zero {d.zero_Hz:g} Hz")
    ax.legend(loc="lower right")
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_transmissibility(designs: dict[str, VibrationDesign] | None = None, ax=None, *,
                          open_loop: bool = True, f_Hz=F, delay_s: float = 1.5e-3) -> PlotHandle:
    """Closed-loop |a_top / a_b| of each design (paper Fig. 12), the drive-off axis dashed.

    Parameters
    ----------
    designs : mapping of str to VibrationDesign
        The designs by label.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    open_loop : bool
        Also draw the drive-off axis.
    f_Hz : array_like
        Frequencies [Hz].
    delay_s : float
        A latency added as a Pade(3) delay [s].

    Returns
    -------
    PlotHandle
    """
    designs = designs or {"paper design": paper_design("y")}
    fig, ax = (plt.subplots() if ax is None else (ax.figure, ax))
    _band(ax)
    lines = []
    colors = [COLORS["nominal"], COLORS["extended"], COLORS["exact"], COLORS["approximate"]]
    for (label, d), c in zip(designs.items(), colors):
        l, = ax.plot(f_Hz, _db(transmissibility(d, f_Hz, delay_s=delay_s)), color=c, label=label)
        lines.append(l)
    if open_loop:
        d0 = next(iter(designs.values()))
        T0 = open_loop_transmissibility(d0.axis)
        l, = ax.plot(f_Hz, _db(freqresp(T0, f_Hz) if hasattr(T0, "A") else
                               np.array([T0(1j * 2 * np.pi * f) for f in f_Hz])),
                     color="#808080", ls="--", lw=1.2, label="drive off")
        lines.append(l)
    ax.axhline(-20, color=COLORS["reference"], ls=":", lw=1.0, label="10x (-20 dB)")
    ax.axhline(0, color="#808080", lw=0.8)
    _logf(ax, "|a_top / a_b| [dB]")
    ax.legend(loc="lower left")
    return PlotHandle(fig, (ax,), tuple(lines))


def sensitivity_explorer(pole_Hz: float = 2.0, zero_Hz: float = 20.0, mu_Nm_per_m_s2: float = 0.28,
                         axis_name: str = "y") -> PlotHandle:
    """The widget's function: regulator pole, zero and gain -> sensitivity and transmissibility.

    Parameters
    ----------
    pole_Hz : float
        The regulator's pole [Hz].
    zero_Hz : float
        The regulator's zero [Hz].
    mu_Nm_per_m_s2 : float
        The regulator gain [N m per m/s^2].
    axis_name : str
        The axis ('x', 'y' or 'z').

    Returns
    -------
    PlotHandle
    """
    d = paper_design(axis_name).with_(pole_Hz=pole_Hz, zero_Hz=zero_Hz, mu_Nm_per_m_s2=mu_Nm_per_m_s2)
    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.8))
    plot_sensitivity(d, ax=axes[0])
    stable = bool(np.all(closed_loop(d, delay_s=1.5e-3).poles().real < 0))
    axes[0].set_title(f"|S|: pole {pole_Hz:.1f} Hz, zero {zero_Hz:.0f} Hz, mu {mu_Nm_per_m_s2:.2f}"
                      + ("" if stable else "  UNSTABLE"), fontsize=9.5)
    plot_transmissibility({"design": d}, ax=axes[1])
    axes[1].set_title("transmissibility (1.5 ms latency)", fontsize=9.5)
    return PlotHandle(fig, tuple(axes), ())


def notch_explorer(notch_Hz: float = 45.0, depth: float = 0.05, width: float = 0.5,
                   axis_name: str = "y") -> PlotHandle:
    """The widget's function: the notch's frequency, depth and width -> transmissibility.

    Parameters
    ----------
    notch_Hz : float
        The notch's frequency [Hz].
    depth : float
        Damping ratio of the notch's zeros.
    width : float
        Damping ratio of the notch's poles.
    axis_name : str
        The axis ('x', 'y' or 'z').

    Returns
    -------
    PlotHandle
    """
    d = paper_design(axis_name)
    dn = d.with_(notch_Hz=notch_Hz, notch_depth=depth, notch_width=width)
    fig, ax = plt.subplots()
    stable = bool(np.all(closed_loop(dn, delay_s=1.5e-3).poles().real < 0))
    f = np.logspace(0, math.log10(200.0), 500)
    _band(ax)
    ax.plot(f, _db(transmissibility(d, f, delay_s=1.5e-3)), color=COLORS["nominal"],
            label=f"paper's notch at the belt mode ({d.axis.belt_frequency_Hz:g} Hz)")
    ax.plot(f, _db(transmissibility(dn, f, delay_s=1.5e-3)), color=COLORS["extended"],
            label=f"notch {notch_Hz:.0f} Hz, depth {depth:.2f}, width {width:.2f}" + ("" if stable else ": UNSTABLE"))
    ax.axvline(d.axis.belt_frequency_Hz, color="#808080", lw=0.8, ls=":")
    ax.axhline(0, color="#808080", lw=0.8)
    ax.set_ylim(-30, 25)
    _logf(ax, "|a_top / a_b| [dB]")
    ax.legend(loc="lower left")
    return PlotHandle(fig, (ax,), tuple(ax.lines))


def plot_run(run, ax=None, *, t0: float = 3.0, t1: float = 4.0) -> PlotHandle:
    """Lower- and upper-base acceleration (measured) over a window of a run.

    Parameters
    ----------
    run : PlatformRun
        A virtual-platform run.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    t0 : float
        Start of the settled part [s].
    t1 : float
        End of the window [s].

    Returns
    -------
    PlotHandle
    """
    fig, ax = (plt.subplots(figsize=(7.0, 3.2)) if ax is None else (ax.figure, ax))
    m = (run.time >= t0) & (run.time <= t1)
    l1, = ax.plot(run.time[m], run.base[m], color="#808080", lw=1.2, label="lower base")
    l2, = ax.plot(run.time[m], run.top[m], color=COLORS["measured"], lw=1.4, label="upper base")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("acceleration [m/s²]")
    ax.legend(loc="upper right", ncol=2)
    return PlotHandle(fig, (ax,), (l1, l2))


def plot_position_tracking(result: TestResult, ax=None) -> PlotHandle:
    """Actual (encoder) and set-point position of the excited axis (paper Figs. 13, 15, 17);
    for the circle, the xz path.

    Parameters
    ----------
    result : TestResult
        A test of the campaign.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).

    Returns
    -------
    PlotHandle
    """
    r = result
    if r.spec.circle:
        fig, axes = plt.subplots(1, 2, figsize=(9.0, 4.0)) if ax is None else (ax[0].figure, ax)
        x, z = r.runs["x"], r.runs["z"]
        axes[0].plot(1e3 * x.x_ref, 1e3 * z.x_ref, color=COLORS["reference"], ls=":", lw=2, label="set-point")
        axes[0].plot(1e3 * x.x_encoder, 1e3 * z.x_encoder, color=COLORS["measured"], lw=0.8, label="actual (encoders)")
        axes[0].set_aspect("equal")
        axes[0].set_xlabel("x [mm]")
        axes[0].set_ylabel("z [mm]")
        axes[0].legend(loc="upper right", fontsize=8.5)
        ex, ez = tracking_error_m(x), tracking_error_m(z)
        axes[1].plot(x.time, 1e3 * ex, color=COLORS["nominal"], label="x")
        axes[1].plot(z.time, 1e3 * ez, color=COLORS["extended"], label="z")
        axes[1].set_xlabel("time [s]")
        axes[1].set_ylabel("error below 2 Hz [mm]")
        axes[1].legend()
        return PlotHandle(fig, tuple(axes), tuple(axes[0].lines) + tuple(axes[1].lines))
    fig, ax = (plt.subplots(figsize=(7.0, 3.4)) if ax is None else (ax.figure, ax))
    run = r.run
    ax.plot(run.time, 1e3 * run.x_ref, color=COLORS["reference"], ls=":", lw=2, label="set-point")
    ax.plot(run.time, 1e3 * run.x_encoder, color=COLORS["measured"], lw=0.7, label="actual (encoder)")
    ax.plot(run.time, 1e3 * (run.x_ref + tracking_error_m(run)), color=COLORS["nominal"], lw=1.6,
            label="actual below 2 Hz")
    ax.set_xlabel("time [s]")
    ax.set_ylabel(f"{r.spec.axis} [mm]")
    ax.set_title(f"test {r.spec.number}: {r.spec.title}", fontsize=10)
    ax.legend(loc="lower left", ncol=3, fontsize=8.5)
    return PlotHandle(fig, (ax,), tuple(ax.lines))


def plot_acceleration_spectra(result: TestResult, ax=None, *, f_max: float = 30.0) -> PlotHandle:
    """Amplitude spectra of the lower- and upper-base acceleration over the settled part
    (paper Figs. 14, 16, 18, 19).

    Parameters
    ----------
    result : TestResult
        A test of the campaign.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    f_max : float
        The largest frequency drawn [Hz].

    Returns
    -------
    PlotHandle
    """
    r = result
    run = r.run
    fig, ax = (plt.subplots(figsize=(7.0, 3.4)) if ax is None else (ax.figure, ax))
    m = run.time >= (1.0 if r.spec.kind == "sweep" else 3.0)
    n = int(np.sum(m))
    w = signal.windows.hann(n)
    scale = 2.0 / np.sum(w)
    f = np.fft.rfftfreq(n, run.time[1] - run.time[0])
    B = scale * np.abs(np.fft.rfft(run.base[m] * w))
    T = scale * np.abs(np.fft.rfft(run.top[m] * w))
    k = f <= f_max
    l1, = ax.plot(f[k], B[k], color="#808080", lw=1.2, label="lower base")
    l2, = ax.plot(f[k], T[k], color=COLORS["measured"], lw=1.4, label="upper base")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("amplitude [m/s²]")
    ax.set_title(f"test {r.spec.number}: {r.spec.title}; isolation {r.isolation:.1f}x", fontsize=10)
    ax.legend()
    return PlotHandle(fig, (ax,), (l1, l2))


def plot_dwell_isolation(results: dict[str, tuple], ax=None, *, paper: bool = True) -> PlotHandle:
    """Isolation ratio against frequency for each design, ``{label: (f, ratio)}``, with the
    paper's two numbers and the 10x goal.

    Parameters
    ----------
    results : mapping
        (f, ratio) by label.
    ax : matplotlib Axes, optional
        Where to draw (default: a new figure).
    paper : bool
        Mark the paper's two numbers.

    Returns
    -------
    PlotHandle
    """
    fig, ax = (plt.subplots() if ax is None else (ax.figure, ax))
    colors = [COLORS["nominal"], COLORS["extended"], COLORS["exact"]]
    lines = []
    for (label, (f, ratio)), c in zip(results.items(), colors):
        l, = ax.plot(f, ratio, "o-", color=c, label=label)
        lines.append(l)
    if paper:
        ax.plot([5.0, 10.0], [PAPER_RESULTS["test3_x_5Hz"], PAPER_RESULTS["test4_at_10Hz"]], "s",
                color=COLORS["reference"], ms=8, label="paper (tests 3 and 4)")
    ax.axhline(10.0, color=COLORS["reference"], ls=":", lw=1.0, label="goal 10x")
    ax.set_yscale("log")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("isolation a_b / a_top [-]")
    ax.legend(fontsize=8.5)
    return PlotHandle(fig, (ax,), tuple(lines))
