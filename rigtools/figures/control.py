"""Figures of the servo-controller chapter, in the house style of :mod:`rigtools.figures.style`.

Colours: the linear design model is ``COLORS["nominal"]``, the sampled loop with the
actuator's limits (the stand-in for the rig) ``COLORS["measured"]``, the loop with the
dead zone compensated ``COLORS["extended"]``; set points are grey and dashed.
"""
from __future__ import annotations

from collections.abc import Mapping

import matplotlib.pyplot as plt
import numpy as np

from rigtools.design.sensitivity import complementary_sensitivity, loop_gain, loop_margins, sensitivity
from rigtools.design.servo_loop import ServoLoopResponse, design_step
from rigtools.design.state_feedback import ObserverStateFeedback
from rigtools.figures.style import COLORS, PlotHandle, _new_axes
from rigtools.physics.servo import ServoModel
from rigtools.rigs.servo import SERVO_NOMINAL, U_MAX_V

__all__ = [
    "SETPOINT_STYLE",
    "plot_pole_map",
    "plot_step_responses",
    "plot_loop_bode",
    "plot_sensitivities",
    "plot_servo_design",
    "plot_model_residual",
]

#: How a set point is drawn.
SETPOINT_STYLE = dict(color="#808080", ls="--", lw=1.1)


def _axes(ax, figsize=(7.0, 4.0)):
    return _new_axes(ax, figsize)


def _response(system, w):
    """Complex frequency response of a SISO system at w (rad/s), continuous or sampled."""
    s = np.exp(1j * w * system.dt) if system.isdtime(strict=True) else 1j * w
    return np.ravel(system(s))


def _frequency_grid(design, w_min=0.1, n=600):
    top = 0.999 * np.pi / design.dt if design.dt else 2e3
    return np.logspace(np.log10(w_min), np.log10(top), n)


def plot_pole_map(design: ObserverStateFeedback, ax=None) -> PlotHandle:
    """The s-plane: the servo's poles, the controller's (eig A - BL), the observer's (eig A - KC), the bisector.

    Returns
    -------
    PlotHandle with ``lines`` = (plant poles, controller poles, observer poles, bisector).
    """
    if design.dt:
        raise ValueError("plot_pole_map: draws the s-plane of a continuous design")
    fig, ax = _axes(ax, (7.0, 4.6))
    plant = np.linalg.eigvals(np.asarray(design.plant.A, float))
    cp, op = design.controller_poles, design.observer_poles
    radius = 1.15 * max(np.max(np.abs(op)), np.max(np.abs(cp)), np.max(np.abs(plant)))
    lines = [ax.plot(plant.real, plant.imag, "x", ms=9, mew=2, color=COLORS["measured"],
                     label="servo (5.37)")[0],
             ax.plot(cp.real, cp.imag, "o", ms=8, color=COLORS["nominal"],
                     label="controller, eig(A − BL)")[0],
             ax.plot(op.real, op.imag, "s", ms=7, color=COLORS["extended"],
                     label="observer, eig(A − KC)")[0]]
    ray = np.array([0.0, radius])
    lines += ax.plot(-ray / np.sqrt(2), ray / np.sqrt(2), color="#808080", ls=":", lw=1.0, label="bisector")
    ax.plot(-ray / np.sqrt(2), -ray / np.sqrt(2), color="#808080", ls=":", lw=1.0)
    for p, color in ((cp, COLORS["nominal"]), (op, COLORS["extended"])):
        arc = np.linspace(np.pi / 2, 3 * np.pi / 2, 100)
        ax.plot(np.abs(p[0]) * np.cos(arc), np.abs(p[0]) * np.sin(arc), color=color, lw=0.7, alpha=0.5)
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.axvline(0.0, color="0.4", lw=0.8)
    ax.set_xlim(-radius, 0.12 * radius)
    ax.set_ylim(-0.8 * radius, 0.8 * radius)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("Re s [rad/s]")
    ax.set_ylabel("Im s [rad/s]")
    ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize=8.5)
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_step_responses(responses: Mapping[str, object], axes=None, colors: Mapping[str, str] | None = None,
                        t_window_s: tuple[float, float] | None = None) -> PlotHandle:
    """Carriage position (top) and servo voltage (bottom) of set-point changes.

    ``responses`` maps a legend label to a :class:`ServoLoopResponse` (drawn: the true
    position, and the DAQ's output voltage as a staircase) or to a tuple
    ``(t_s, x_mm, u_V)`` of a continuous-time response. The set point of the first
    sampled response is drawn dashed grey. ``colors`` maps labels to :data:`COLORS` keys or
    colours; by default the first is the nominal model's, the next ones the cycle's.

    Returns
    -------
    PlotHandle with ``axes`` = (position, voltage) and ``lines`` = position lines, then
    voltage lines, in the order of ``responses``.
    """
    if not responses:
        raise ValueError("plot_step_responses: give at least one response")
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.4), sharex=True,
                                 gridspec_kw=dict(height_ratios=[1.6, 1.0]))
    ax_x, ax_u = axes
    fig = ax_x.figure
    colors = dict(colors or {})
    cycle = [COLORS["nominal"], COLORS["measured"], COLORS["extended"], COLORS["approximate"],
             COLORS["exact"], COLORS["reference"]]
    x_lines, u_lines = [], []
    setpoint_drawn = False
    for i, (label, resp) in enumerate(responses.items()):
        color = COLORS.get(colors.get(label), colors.get(label)) or cycle[i % len(cycle)]
        if isinstance(resp, ServoLoopResponse):
            if not setpoint_drawn:
                ax_x.step(resp.time_s, resp.reference_mm, where="post", label="set point", **SETPOINT_STYLE)
                setpoint_drawn = True
            x_lines += ax_x.plot(resp.time_s, resp.position_mm, color=color, label=label)
            u_lines += ax_u.step(resp.time_s, resp.output_V, where="post", color=color, lw=1.3, label=label)
        else:
            t, x, u = (np.asarray(v, dtype=float) for v in resp)
            # Dashed and on top: a continuous response often lies on a sampled one.
            x_lines += ax_x.plot(t, x, color=color, label=label, ls="--", zorder=3)
            u_lines += ax_u.plot(t, u, color=color, lw=1.3, label=label, ls="--", zorder=3)
    for level in (-U_MAX_V, U_MAX_V):
        ax_u.axhline(level, color=COLORS["reference"], ls=":", lw=1.0)
    ax_x.set_ylabel("carriage position x [mm]")
    ax_u.set_ylabel("servo voltage u [V]")
    ax_u.set_xlabel("time [s]")
    if t_window_s is not None:
        ax_u.set_xlim(*t_window_s)
    ax_x.legend(loc="best")
    return PlotHandle(fig, (ax_x, ax_u), tuple(x_lines + u_lines))


def plot_loop_bode(designs: Mapping[str, ObserverStateFeedback], axes=None) -> PlotHandle:
    """Bode plot of the loop gain G F_y (4.62) of each design, with its gain crossover and phase margin.

    Returns
    -------
    PlotHandle with ``axes`` = (magnitude, phase) and ``lines`` = the magnitude lines, then
    the phase lines, in the order of ``designs``; ``texts`` = the margin labels.
    """
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 5.6), sharex=True)
    ax_m, ax_p = axes
    fig = ax_m.figure
    palette = [COLORS["nominal"], COLORS["measured"], COLORS["extended"]]
    mags, phases, texts = [], [], []
    for i, (label, design) in enumerate(designs.items()):
        w = _frequency_grid(design)
        resp = _response(loop_gain(design), w)
        color = palette[i % len(palette)]
        mags += ax_m.semilogx(w, 20 * np.log10(np.abs(resp)), color=color, label=label,
                              ls="-" if i == 0 else "--")
        phases += ax_p.semilogx(w, np.degrees(np.unwrap(np.angle(resp))), color=color, label=label,
                                ls="-" if i == 0 else "--")
        m = loop_margins(design)
        ax_p.plot([m.gain_crossover_rad_s] * 2, [-180.0, -180.0 + m.phase_margin_deg], color=color, lw=2.5)
        texts.append(ax_p.annotate(f"PM {m.phase_margin_deg:.0f}°", (m.gain_crossover_rad_s,
                                   -180.0 + m.phase_margin_deg / 2), xytext=(-62, 8 - 14 * i),
                                   textcoords="offset points", color=color, fontsize=9))
    ax_m.axhline(0.0, color="0.4", lw=0.8)
    ax_p.axhline(-180.0, color="0.4", lw=0.8)
    ax_m.set_ylabel(r"$|G F_y|$ [dB]")
    ax_p.set_ylabel(r"arg $G F_y$ [°]")
    ax_p.set_xlabel("angular frequency ω [rad/s]")
    ax_p.set_ylim(-300, -60)
    ax_p.set_yticks([-270, -225, -180, -135, -90])
    ax_m.legend(loc="lower left")
    return PlotHandle(fig, (ax_m, ax_p), tuple(mags + phases), tuple(texts))


def plot_sensitivities(designs: Mapping[str, ObserverStateFeedback], ax=None, plant=None) -> PlotHandle:
    """|S| (4.63) and |T| (4.64) in dB of each design; solid S, dashed T.

    Returns
    -------
    PlotHandle with ``lines`` = (S, T) of the first design, then of the next ones.
    """
    fig, ax = _axes(ax)
    palette = [COLORS["nominal"], COLORS["measured"], COLORS["extended"]]
    lines = []
    for i, (label, design) in enumerate(designs.items()):
        w = _frequency_grid(design, 0.1)
        color = palette[i % len(palette)]
        s = _response(sensitivity(design, plant), w)
        t = _response(complementary_sensitivity(design, plant), w)
        lines += ax.semilogx(w, 20 * np.log10(np.abs(s)), color=color, label=f"S, {label}")
        lines += ax.semilogx(w, 20 * np.log10(np.abs(t)), color=color, ls="--", label=f"T, {label}")
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.axhline(-3.0103, color="#808080", lw=0.8, ls=":")
    ax.set_ylim(-40, 10)
    ax.set_xlabel("angular frequency ω [rad/s]")
    ax.set_ylabel("gain [dB]")
    # Between the 0 dB of T and the rising S at low frequency the axes are empty.
    ax.legend(loc="center left", bbox_to_anchor=(0.0, 0.6), ncol=1, fontsize=8.5)
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_servo_design(radius_rad_s: float = 15.0, angle_deg: float = 45.0, observer_factor: float = 3.0,
                      step_from_mm: float = 20.0, step_to_mm: float = 60.0,
                      servo: ServoModel = SERVO_NOMINAL) -> PlotHandle:
    """The design at a glance: a set-point step above its servo voltage, and |S|, |T| of the sampled loop.

    The step is :func:`~rigtools.design.servo_loop.design_step`'s (the linear sampled loop
    and the one with the +-10 V limit); the figure of the chapter's widget.

    Parameters
    ----------
    radius_rad_s, angle_deg : float
        The controller's pole pair (:func:`~rigtools.design.state_feedback.pole_pair`).
    observer_factor : float
        The observer poles are the same pair this many times farther out.
    step_from_mm, step_to_mm : float
        The set-point step.
    servo : ServoModel
        The design model.

    Returns
    -------
    PlotHandle
        ``axes`` = (position, voltage, sensitivities) and the lines of
        :func:`plot_step_responses` followed by those of :func:`plot_sensitivities`.
    """
    run = design_step(radius_rad_s, angle_deg, observer_factor, step_from_mm, step_to_mm, servo)
    linear, limited, sampled = run.linear, run.limited, run.sampled
    fig = plt.figure(figsize=(10.5, 4.8))
    grid = fig.add_gridspec(2, 2, height_ratios=[1.6, 1.0], width_ratios=[1.15, 1.0])
    ax_x = fig.add_subplot(grid[0, 0])
    ax_u = fig.add_subplot(grid[1, 0], sharex=ax_x)
    ax_s = fig.add_subplot(grid[:, 1])
    steps = plot_step_responses({"linear": linear, "±10 V": limited}, axes=(ax_x, ax_u),
                                colors={"linear": "nominal", "±10 V": "measured"})
    span = abs(step_to_mm - step_from_mm)
    ax_u.set_ylim(min(-1.15 * U_MAX_V, 1.08 * float(np.min(linear.output_V))),
                  max(1.15 * U_MAX_V, 1.08 * float(np.max(linear.output_V))))
    ax_x.set_ylim(min(step_from_mm, step_to_mm) - 0.1 * span, max(step_from_mm, step_to_mm) + 0.25 * span)
    sens = plot_sensitivities({"sampled": sampled}, ax=ax_s)
    m = loop_margins(sampled)
    ax_x.set_title(f"poles {radius_rad_s:g} rad/s at {angle_deg:g}°, observer ×{observer_factor:g}",
                   fontsize=10)
    ax_s.set_title(f"PM {m.phase_margin_deg:.0f}°, GM {m.gain_margin_dB:.1f} dB, "
                   f"Ms {m.Ms:.2f}, Mt {m.Mt:.2f}", fontsize=10)
    return PlotHandle(fig, (ax_x, ax_u, ax_s), steps.lines + sens.lines)


def plot_model_residual(time_s, measured_mm, model_mm, voltage_V, dead_zone_V: float | None = None,
                        axes=None, model_label: str = "nominal (5.37), simulated from u") -> PlotHandle:
    """A record against a model simulated from its voltage: positions, the residual, and the voltage.

    Returns
    -------
    PlotHandle with ``axes`` = (positions, residual, voltage) and ``lines`` = (measured, model,
    residual, voltage).
    """
    t = np.asarray(time_s, dtype=float)
    y, yhat, u = (np.asarray(v, dtype=float) for v in (measured_mm, model_mm, voltage_V))
    if not (t.shape == y.shape == yhat.shape == u.shape and t.ndim == 1):
        raise ValueError("plot_model_residual: time, measured, model and voltage must be 1-D of one length")
    if axes is None:
        fig, axes = plt.subplots(3, 1, figsize=(7.5, 6.6), sharex=True,
                                 gridspec_kw=dict(height_ratios=[1.4, 1.0, 0.9]))
    ax_x, ax_e, ax_u = axes
    fig = ax_x.figure
    lines = [ax_x.plot(t, y, ".", ms=2.0, color=COLORS["measured"], label="record")[0],
             ax_x.plot(t, yhat, color=COLORS["nominal"], label=model_label)[0]]
    lines += ax_e.plot(t, y - yhat, color=COLORS["nominal"], lw=1.2)
    ax_e.axhline(0.0, color="0.4", lw=0.8)
    lines += ax_u.step(t, u, where="post", color=COLORS["measured"], lw=1.0)
    if dead_zone_V:
        ax_u.axhspan(-dead_zone_V, dead_zone_V, color=COLORS["extended"], alpha=0.2, lw=0,
                     label=f"dead zone ±{dead_zone_V:g} V")
        ax_u.legend(loc="upper right")
    ax_x.set_ylabel("x [mm]")
    ax_e.set_ylabel("record − model [mm]")
    ax_u.set_ylabel("u [V]")
    ax_u.set_xlabel("time [s]")
    ax_x.legend(loc="best")
    return PlotHandle(fig, (ax_x, ax_e, ax_u), tuple(lines))
