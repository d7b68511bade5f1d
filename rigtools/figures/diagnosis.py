"""The figure of a diagnosis: the held-out output, the nominal and the extended model, and their residuals.

:meth:`rigtools.diagnosis.Diagnosis.plot` delegates here (python-control's pattern: the
result carries the data, the figures layer draws it).  The upper axes show the output the
fit (4.19) is judged on, on the held-out data only -- the record's last part for a time
series, every row predicted by the fold that did not see it for a table -- with the nominal
model's and the extended model's predictions; the lower axes their residuals.  A time
series is drawn against time, a table against its first column (sorted), else against the
row number.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from rigtools.figures.style import COLORS, PlotHandle

__all__ = ["plot_diagnosis"]


def _abscissa(diagnosis, n: int):
    data = diagnosis.data or {}
    t = data.get("t")
    if isinstance(t, np.ndarray) and t.ndim == 1 and t.size >= n and t.size != n:
        return t[-n:], "time [s]", None
    if isinstance(t, np.ndarray) and t.ndim == 1 and t.size == n:
        return t, "time [s]", None
    x = data.get("x")
    if isinstance(x, np.ndarray) and x.ndim == 1 and x.size == n:
        order = np.argsort(x, kind="stable")
        return x[order], diagnosis.abscissa_label, order
    return np.arange(n), "held-out row [-]", None


def plot_diagnosis(diagnosis, axes=None, *, show_nominal: bool = True) -> PlotHandle:
    """Draw a diagnosis: held-out output with the nominal and extended predictions, and residuals.

    Parameters
    ----------
    diagnosis : Diagnosis
        The result of :func:`rigtools.diagnose`.
    axes : sequence of two Axes, optional
        Where to draw (upper: the output, lower: the residuals); default a new figure.
    show_nominal : bool
        Draw the nominal model too (default True).

    Returns
    -------
    PlotHandle
        The figure, the two axes and the lines drawn (measured, nominal, extended, then the
        residuals).
    """
    nominal, extended = diagnosis.nominal_validation, diagnosis.extended_validation
    if nominal is None or extended is None:
        raise ValueError("plot_diagnosis: the diagnosis carries no held-out predictions to draw")
    if axes is None:
        fig, axes = plt.subplots(2, 1, sharex=True, figsize=(6.4, 4.8), height_ratios=(2, 1))
    else:
        axes = tuple(axes)
        if len(axes) != 2:
            raise ValueError(f"plot_diagnosis: axes must be two Axes, got {len(axes)}")
        fig = axes[0].figure
    n = nominal.y.size
    x, xlabel, order = _abscissa(diagnosis, n)
    sel = order if order is not None else slice(None)
    series = order is None and xlabel == "time [s]"
    measured_style = dict(color=COLORS["measured"], lw=0.8) if series else dict(
        color=COLORS["measured"], ls="none", marker="o", ms=3, mfc="none")
    lines = []
    (m,) = axes[0].plot(x, nominal.y[sel], label="measured (held out)", **measured_style)
    lines.append(m)
    if show_nominal:
        (ln,) = axes[0].plot(x, nominal.y_hat[sel], color=COLORS["nominal"], lw=1.0,
                             label=f"nominal model, fit {diagnosis.nominal_fit_percent:.1f} %")
        lines.append(ln)
    label = (" + ".join(diagnosis.extended_causes) if diagnosis.extended_causes else "no cause found")
    (le,) = axes[0].plot(x, extended.y_hat[sel], color=COLORS["extended"], lw=1.0, ls="--",
                         label=f"extended: {label}, fit {diagnosis.extended_fit_percent:.1f} %")
    lines.append(le)
    if show_nominal:
        (rn,) = axes[1].plot(x, nominal.error[sel], color=COLORS["nominal"], lw=0.8)
        lines.append(rn)
    (re_,) = axes[1].plot(x, extended.error[sel], color=COLORS["extended"], lw=0.8, ls="--")
    lines.append(re_)
    axes[1].axhline(0.0, color="#808080", lw=0.6)
    axes[0].set_ylabel(diagnosis.output_label)
    axes[1].set_ylabel("residual")
    axes[1].set_xlabel(xlabel)
    axes[0].legend(loc="best", fontsize="small")
    axes[0].set_title(f"{diagnosis.experiment}: {diagnosis.record}", fontsize="medium")
    return PlotHandle(fig, tuple(axes), tuple(lines))
