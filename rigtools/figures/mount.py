"""Figures of the mount chapter, in the house style of :mod:`rigtools.figures.style`.

Transmissibility is drawn in decibels against frequency on a logarithmic axis.
Base levels are told apart by a sequential colour (light: low level, dark: high);
a record is drawn as markers, models as lines, as elsewhere in the book.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.ticker import FuncFormatter, NullFormatter

from rigtools.figures.style import COLORS, PlotHandle
from rigtools.identification.mount import level_groups
from rigtools.physics.mount import equivalent_damping_ratio, harmonic_balance, transmissibility_db

__all__ = [
    "level_colors",
    "plot_transmissibility_family",
    "plot_record_levels",
    "plot_roll_damper",
    "plot_nls_paths",
    "plot_mount_diagnosis",
]


def _axes(ax, figsize=(7.0, 4.0)):
    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
    return ax.figure, ax


def _log_frequency(ax, f_lo, f_hi):
    ax.set_xscale("log")
    ax.set_xlim(f_lo, f_hi)
    ticks = [t for t in (2, 3, 4, 5, 6, 8, 10, 15, 20, 30, 40) if f_lo <= t <= f_hi]
    ax.set_xticks(ticks)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("transmissibility top/base [dB]")


def level_colors(n: int):
    """``n`` colours from light to dark for base levels (the viridis map, its pale end left out).

    Parameters
    ----------
    n : int
        The number of levels.

    Returns
    -------
    list
        RGBA tuples (one named colour for a single level).
    """
    return [plt.get_cmap("viridis")(v) for v in np.linspace(0.75, 0.05, n)] if n > 1 else ["#31688e"]


def _groups(base):
    labels = level_groups(base)
    return [np.flatnonzero(labels == g) for g in np.unique(labels)]


def plot_transmissibility_family(fn_Hz: float = 8.0, zetas=(0.02, 0.05, 0.1, 0.2, 0.5), ax=None,
                                 f_range=(2.0, 40.0)) -> PlotHandle:
    """|T| of the linear mount (M2) in dB for several damping ratios, with the crossover at sqrt(2) fn.

    Returns
    -------
    PlotHandle with ``lines`` = one curve per zeta, then the 0 dB line.
    """
    fig, ax = _axes(ax)
    f = np.geomspace(*f_range, 600)
    colors = level_colors(len(zetas))
    lines = [ax.plot(f, transmissibility_db(f, fn_Hz, z), color=c, label=f"ζ = {z:g}")[0]
             for z, c in zip(zetas, colors)]
    lines.append(ax.axhline(0.0, color="0.4", lw=0.8))
    cross = np.sqrt(2) * fn_Hz
    ax.axvline(cross, color="0.5", lw=0.8, ls=":")
    text = ax.annotate(f"√2 fn = {cross:.1f} Hz", xy=(cross, 0.0), xytext=(4, 6), textcoords="offset points",
                       fontsize=9, color="0.3")
    _log_frequency(ax, *f_range)
    ax.set_title(f"linear mount, fn = {fn_Hz:g} Hz")
    ax.legend()
    return PlotHandle(fig, (ax,), tuple(lines), (text,))


def plot_record_levels(record, ax=None, models=None, title=None) -> PlotHandle:
    """A ``mount`` record's transmissibility at each base level, with optional model curves.

    ``models`` is a callable ``(f_Hz, base_m_per_s2) -> transmissibility [dB]`` drawn at each
    level's median base amplitude on a fine grid, or None.

    Returns
    -------
    PlotHandle with ``lines`` = for each level its markers, then its model curve (if any).
    """
    fig, ax = _axes(ax)
    f, base, top = (np.asarray(record[k], float) for k in ("f", "base", "top"))
    y = 20 * np.log10(top / base)
    groups = _groups(base)
    colors = level_colors(len(groups))
    grid = np.geomspace(f.min(), f.max(), 400)
    lines = []
    for rows, c in zip(groups, colors):
        level = float(np.median(base[rows]))
        lines += ax.plot(f[rows], y[rows], "o", ms=4, mfc="none", mec=c, mew=1.2, label=f"{level:.2g} m/s²")
        if models is not None:
            lines += ax.plot(grid, models(grid, np.full_like(grid, level)), color=c, lw=1.4)
    _log_frequency(ax, 0.95 * f.min(), 1.05 * f.max())
    ax.legend(title="base level", loc="lower left")
    if title:
        ax.set_title(title)
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_roll_damper(fn_Hz: float = 8.0, zeta: float = 0.05, mu_m_per_s2: float = 0.4,
                     levels=(0.25, 0.5, 1.0, 2.0), ax=None, f_range=(2.0, 40.0)) -> PlotHandle:
    """Transmissibility of a roll-damper mount at several base levels (describing function, M3),
    and of the dashpot that matches it at the highest level's resonance (dashed).

    This is the figure of the chapter's widget.

    Returns
    -------
    PlotHandle with ``lines`` = one curve per level, then the dashpot's.
    """
    fig, ax = _axes(ax)
    f = np.geomspace(*f_range, 500)
    colors = level_colors(len(levels))
    lines = []
    for a, c in zip(levels, colors):
        t = harmonic_balance(f, a, fn_Hz, zeta, mu_m_per_s2=mu_m_per_s2).transmissibility
        lines += ax.plot(f, 20 * np.log10(t), color=c, label=f"{a:g} m/s²")
    # the dashpot whose damping equals the roll damper's at resonance at the highest level
    top = harmonic_balance(fn_Hz, levels[-1], fn_Hz, zeta, mu_m_per_s2=mu_m_per_s2)
    z_res = float(top.relative_m)
    zeta_eq = float(equivalent_damping_ratio(fn_Hz, z_res, fn_Hz, zeta, mu_m_per_s2)) if z_res > 0 else 1.0
    lines += ax.plot(f, transmissibility_db(f, fn_Hz, zeta_eq), color="0.3", ls="--", lw=1.2,
                     label=f"dashpot, ζ = {zeta_eq:.2f} (any level)")
    ax.axhline(0.0, color="0.4", lw=0.8)
    _log_frequency(ax, *f_range)
    ax.set_ylim(-30.0, 30.0)
    ax.set_title(f"roll damper: fn = {fn_Hz:g} Hz, ζ = {zeta:g}, μ = {mu_m_per_s2:g} m/s²")
    ax.legend(title="base level", loc="lower left", ncol=1)
    return PlotHandle(fig, (ax,), tuple(lines))


def plot_nls_paths(cost, paths: dict, fn_range=(4.0, 20.0), zeta_range=(0.005, 0.6), truth=None,
                   notes: dict | None = None, ax=None) -> PlotHandle:
    """Iterates of NLS methods on the contours of the cost ``cost(fn_Hz, zeta)`` (log axes).

    ``paths`` maps a label to an array of iterates (k, 2), drawn in order (the first dashed and
    wide, so that a later path on top of it leaves it visible); ``notes`` maps a label to a text
    placed at that path's last iterate (e.g. why it stopped).

    Returns
    -------
    PlotHandle with ``lines`` = one line per path and ``texts`` = the notes.
    """
    fig, ax = _axes(ax, figsize=(7.0, 4.6))
    fn = np.geomspace(*fn_range, 160)
    zz = np.geomspace(*zeta_range, 140)
    grid = np.array([[cost(a, b) for a in fn] for b in zz])
    levels = np.geomspace(max(grid.min(), 1e-6), grid.max(), 18)
    ax.contour(fn, zz, grid, levels=levels, colors="0.78", linewidths=0.7)
    styles = [dict(color=COLORS["nominal"], ls="--", lw=3.0, marker="o", ms=7, alpha=0.8),
              dict(color=COLORS["extended"], ls="-", lw=1.5, marker="s", ms=4),
              dict(color=COLORS["approximate"], ls="-", lw=1.5, marker="^", ms=4)]
    lines, texts = [], []
    for i, (label, path) in enumerate(paths.items()):
        p = np.abs(np.asarray(path, float))  # |zeta|: the transmissibility depends on zeta^2 only
        lines += ax.plot(p[:, 0], p[:, 1], label=label, **styles[i % len(styles)])
        if notes and label in notes:
            texts.append(ax.annotate(notes[label], xy=tuple(p[-1]), xytext=(8, 0), textcoords="offset points",
                                     fontsize=9, va="center", color=styles[i % len(styles)]["color"]))
    ax.plot(*np.abs(np.asarray(next(iter(paths.values())), float)[0]), marker="o", ms=9, mfc="white",
            mec="black", ls="none", label="start", zorder=5)
    if truth is not None:
        ax.plot(*truth, marker="*", ms=13, color=COLORS["reference"], ls="none", label="the planted mount",
                zorder=6)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(*fn_range)
    ax.set_ylim(*zeta_range)
    ax.set_xticks([t for t in (3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30) if fn_range[0] <= t <= fn_range[1]])
    ax.set_yticks([t for t in (0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0) if zeta_range[0] <= t <= zeta_range[1]])
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("natural frequency fn [Hz]")
    ax.set_ylabel("damping ratio ζ [-]")
    ax.legend(loc="lower left", frameon=True, facecolor="white", edgecolor="none", framealpha=0.9)
    ax.grid(False)
    return PlotHandle(fig, (ax,), tuple(lines), tuple(texts))


def plot_mount_diagnosis(diagnosis, ncols: int = 2) -> PlotHandle:
    """A ``mount`` diagnosis level by level: the record, the nominal and the extended model.

    Returns
    -------
    PlotHandle with one Axes per base level and ``lines`` = per level the markers, the nominal
    curve and (if a cause was found) the extended curve.
    """
    d = diagnosis.data
    groups = _groups(d["base"])
    nrows = int(np.ceil(len(groups) / ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(9.0, 3.0 * nrows + 0.4), sharex=True, sharey=True,
                             squeeze=False)
    grid = np.geomspace(d["f"].min(), d["f"].max(), 300)
    lines = []
    for k, (ax, rows) in enumerate(zip(axes.flat, groups)):
        level = float(np.median(d["base"][rows]))
        at = {"f": grid, "base": np.full_like(grid, level)}
        lines += ax.plot(d["f"][rows], d["y"][rows], "o", ms=4, mfc="none", mec=COLORS["measured"], mew=1.1,
                         label="record")
        lines += ax.plot(grid, diagnosis.nominal_model.predict(at), color=COLORS["nominal"], label="linear mount")
        if diagnosis.findings:
            lines += ax.plot(grid, diagnosis.extended_model.predict(at), color=COLORS["extended"],
                             label="extended: " + " + ".join(diagnosis.extended_causes))
        ax.axhline(0.0, color="0.4", lw=0.8)
        _log_frequency(ax, 0.95 * d["f"].min(), 1.05 * d["f"].max())
        ax.set_title(f"base level {level:.2g} m/s²")
        if k % ncols:
            ax.set_ylabel("")
        if k < len(groups) - ncols:
            ax.set_xlabel("")
    for ax in list(axes.flat)[len(groups):]:
        ax.set_visible(False)
    axes.flat[0].legend(loc="lower left")
    return PlotHandle(fig, tuple(axes.flat[:len(groups)]), tuple(lines))
