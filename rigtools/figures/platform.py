"""Figures of the chapter "The platform and its axis model", in the house style of
:mod:`rigtools.figures.style`, and the held-out force of an ``axis-dynamics`` diagnosis
(Chapter "Natural frequencies").

The two-inertia model of eq. (5)-(10) is drawn as the nominal model
(``COLORS["nominal"]``, solid), the rigid axis as its approximation
(``COLORS["approximate"]``, dashed); frequencies are in Hz on a logarithmic axis.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import scipy.linalg
from matplotlib.ticker import FuncFormatter, NullFormatter

from rigtools.diagnosis.kinds.axis_dynamics import AxisDynamics
from rigtools.figures.style import COLORS, LINESTYLES, PlotHandle
from rigtools.physics.axis import AxisParameters, base_excited_plant, belt_modes, matrices, rigid_plant
from rigtools.physics.pneumatic import ISOTHERMAL_EXPONENT, PneumaticBalance
from rigtools.rigs.platform import axis

__all__ = [
    "frequency_response",
    "transmissibility_limits",
    "mode_shapes",
    "plot_axis_bode",
    "plot_open_loop_transmissibility",
    "plot_mode_shapes",
    "plot_pneumatic_balance",
    "with_belt_stiffness",
    "plot_held_out_force",
]

#: How the two-inertia motor-encoder response is drawn beside the upper base's.
_ENCODER_STYLE = dict(color=COLORS["nominal"], ls="-.", lw=1.4)
_GUIDE = dict(color="#808080", lw=0.8, ls=":")


def _parameters(p) -> AxisParameters:
    return axis(p) if isinstance(p, str) else p


def frequency_response(system, output: str, input: str, f_Hz) -> np.ndarray:
    """Complex response of ``system`` from ``input`` to ``output`` (signal names) at ``f_Hz``.

    Parameters
    ----------
    system : control.StateSpace
        A system with named signals.
    output, input : str
        The signal names.
    f_Hz : array_like
        Frequencies.

    Returns
    -------
    ndarray
        The complex response.
    """
    i = system.input_labels.index(input)
    o = system.output_labels.index(output)
    f = np.asarray(f_Hz, dtype=float)
    return np.ravel(system[o, i](2j * np.pi * f))


def transmissibility_limits(p: AxisParameters) -> dict[str, float]:
    """The plateaus of the open-loop transmissibility a_top / a_b (drive off).

    ``low``: 1, the viscous coupling drags the upper base along (and the balance
    spring, on z); ``rigid``: (J_screw + J_motor) / J_tot, the rotors' share of the
    inertia, above the viscous corner c / J_tot and below the belt mode; ``high``:
    J_screw / J*, above the belt mode, where the motor no longer follows the screw;
    ``corner_Hz``: the viscous corner c / (2 pi J_tot).

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    dict
        ``low``, ``rigid``, ``high`` and ``corner_Hz``.
    """
    j_rot = p.J_screw_kgm2 + p.J_motor_star_kgm2
    return {"low": 1.0, "rigid": j_rot / p.J_total_kgm2, "high": p.J_screw_kgm2 / p.J_star_kgm2,
            "corner_Hz": p.c_Nms / p.J_total_kgm2 / (2 * math.pi)}


def mode_shapes(p: AxisParameters) -> tuple[np.ndarray, np.ndarray]:
    """Undamped modes of eq. (8), from the eigenproblem K phi = w^2 M phi.

    Parameters
    ----------
    p : AxisParameters
        The axis.

    Returns
    -------
    f_Hz : ndarray
        The frequencies, rigid-body mode first.
    phi : ndarray
        The shapes as columns [theta, theta_m], the larger entry of each +1.
    """
    M, _, K = matrices(p)
    w2, phi = scipy.linalg.eigh(K, M)
    w2 = np.clip(w2, 0.0, None)  # the rigid-body mode's eigenvalue is zero up to rounding
    phi = phi / phi[np.argmax(np.abs(phi), axis=0), np.arange(phi.shape[1])]
    return np.sqrt(w2) / (2 * math.pi), phi


def _log_frequency(ax, f_range):
    ax.set_xscale("log")
    ax.set_xlim(*f_range)
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax.xaxis.set_minor_formatter(NullFormatter())


def _db(h):
    return 20 * np.log10(np.abs(h))


def _phase_deg(h):
    return np.degrees(np.unwrap(np.angle(h)))


def plot_axis_bode(p="x", axes=None, f_range=(0.5, 300.0), title: str | None = "default") -> PlotHandle:
    """Open-loop Bode diagram of one axis (the paper's Fig. 9): motor torque to the upper
    base's absolute acceleration (left) and to the travel (right), the two-inertia model of
    eq. (10) against the rigid axis. The travel is read at the upper base (x = r theta) and at
    the motor encoder (x_m = r theta_m).

    Parameters
    ----------
    p : str or AxisParameters
        The axis (a name of :data:`rigtools.rigs.platform.AXES`).
    axes : sequence of four Axes, optional
        Where to draw.
    f_range : (float, float)
        The frequency range [Hz].
    title : str or None
        The title (``"default"``: the axis's mass and belt mode).

    Returns
    -------
    PlotHandle with ``axes`` = (|a/T|, |x/T|, arg a/T, arg x/T) and ``lines`` = the
    magnitudes (a_top two-inertia, a_top rigid, x two-inertia, x_m two-inertia, x rigid),
    then the phases in the same order; ``texts`` = the belt-mode labels.
    """
    p = _parameters(p)
    if axes is None:
        fig, grid = plt.subplots(2, 2, figsize=(10.0, 5.8), sharex=True,
                                 gridspec_kw=dict(height_ratios=[1.5, 1.0]))
        axes = (grid[0, 0], grid[0, 1], grid[1, 0], grid[1, 1])
    ax_am, ax_xm, ax_ap, ax_xp = axes
    fig = ax_am.figure
    f = np.geomspace(f_range[0], f_range[1], 1200)
    two, rigid = base_excited_plant(p), rigid_plant(p)
    curves = [
        (ax_am, ax_ap, frequency_response(two, "a_top", "T_m", f), "two-inertia axis",
         dict(color=COLORS["nominal"], ls=LINESTYLES["nominal"])),
        (ax_am, ax_ap, frequency_response(rigid, "a_top", "T_m", f), "rigid axis",
         dict(color=COLORS["approximate"], ls=LINESTYLES["approximate"])),
        (ax_xm, ax_xp, frequency_response(two, "x", "T_m", f), "two-inertia, upper base x",
         dict(color=COLORS["nominal"], ls=LINESTYLES["nominal"])),
        (ax_xm, ax_xp, frequency_response(two, "x_m", "T_m", f), "two-inertia, motor encoder x_m",
         _ENCODER_STYLE),
        (ax_xm, ax_xp, frequency_response(rigid, "x", "T_m", f), "rigid axis",
         dict(color=COLORS["approximate"], ls=LINESTYLES["approximate"])),
    ]
    mags, phases = [], []
    for ax_m, ax_p, h, label, kw in curves:
        mags += ax_m.plot(f, _db(h), label=label, **kw)
        phases += ax_p.plot(f, _phase_deg(h), label=label, **kw)
    modes = belt_modes(p)
    texts = []
    for ax in axes:
        ax.axvline(modes["free_Hz"], **_GUIDE)
    for ax in (ax_xm, ax_xp):
        ax.axvline(modes["locked_motor_Hz"], **_GUIDE)
    texts.append(ax_am.annotate(f"belt mode {modes['free_Hz']:.1f} Hz", xy=(modes["free_Hz"], 1.0),
                                xycoords=("data", "axes fraction"), xytext=(-4, -4),
                                textcoords="offset points", ha="right", va="top", fontsize=9, color="0.3"))
    texts.append(ax_xm.annotate(f"anti-resonance of x_m\n{modes['locked_motor_Hz']:.1f} Hz",
                                xy=(modes["locked_motor_Hz"], 1.0), xycoords=("data", "axes fraction"),
                                xytext=(-4, -4), textcoords="offset points", ha="right", va="top",
                                fontsize=9, color="0.3"))
    for ax in axes:
        _log_frequency(ax, f_range)
    ax_am.set_ylabel("|a_top / T_m| [dB re 1 (m/s²)/(N m)]")
    ax_xm.set_ylabel("|x / T_m| [dB re 1 m/(N m)]")
    ax_ap.set_ylabel("arg a_top / T_m [°]")
    ax_xp.set_ylabel("arg x / T_m [°]")
    for ax in (ax_ap, ax_xp):
        ax.set_xlabel("frequency f [Hz]")
        ax.yaxis.set_major_locator(plt.MultipleLocator(90))
    ax_am.legend(loc="lower center")
    ax_xm.legend(loc="lower left")
    if title == "default":
        title = (f"axis {p.name}: moving mass {p.moving_mass_kg:g} kg, belt mode "
                 f"{modes['free_Hz']:.1f} Hz (ζ = {p.belt_damping:g})")
    if title:
        fig.suptitle(title, fontsize=11)
    return PlotHandle(fig, tuple(axes), tuple(mags + phases), tuple(texts))


def plot_open_loop_transmissibility(p="x", ax=None, f_range=(0.1, 300.0),
                                    title: str | None = "default") -> PlotHandle:
    """|a_top / a_b| of one axis with its drive off (T_m = 0), two-inertia against rigid, and
    the plateaus of :func:`transmissibility_limits` (dotted).

    Parameters
    ----------
    p : str or AxisParameters
        The axis.
    ax : Axes, optional
        Where to draw.
    f_range : (float, float)
        The frequency range [Hz].
    title : str or None
        The title (``"default"``: the axis and its balance).

    Returns
    -------
    PlotHandle with ``lines`` = (two-inertia, rigid, plateau J_rot/J_tot, plateau J_screw/J*);
    ``texts`` = the plateau labels.
    """
    p = _parameters(p)
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 4.0))
    fig = ax.figure
    f = np.geomspace(f_range[0], f_range[1], 1200)
    lines = ax.plot(f, _db(frequency_response(base_excited_plant(p), "a_top", "a_b", f)),
                    color=COLORS["nominal"], label="two-inertia axis")
    lines += ax.plot(f, _db(frequency_response(rigid_plant(p), "a_top", "a_b", f)),
                     color=COLORS["approximate"], ls=LINESTYLES["approximate"], label="rigid axis")
    lim = transmissibility_limits(p)
    texts = []
    for key, label in (("rigid", "(J_screw + J_m) / J_tot"), ("high", "J_screw / J*")):
        db = 20 * math.log10(lim[key])
        lines += ax.plot(f_range, [db, db], **_GUIDE)
        texts.append(ax.annotate(f"{label} = {lim[key]:.3f} ({db:.1f} dB)", xy=(0.01, db),
                                 xycoords=("axes fraction", "data"), xytext=(0, 2),
                                 textcoords="offset points", ha="left", va="bottom", fontsize=9,
                                 color="0.3"))
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.axvline(lim["corner_Hz"], **_GUIDE)
    texts.append(ax.annotate(f"c / J_tot: {lim['corner_Hz']:.2f} Hz", xy=(lim["corner_Hz"], 0.0),
                             xytext=(4, 4), textcoords="offset points", fontsize=9, color="0.3"))
    _log_frequency(ax, f_range)
    ax.set_ylim(-30.0, 12.0)
    ax.set_xlabel("frequency f [Hz]")
    ax.set_ylabel("|a_top / a_b| [dB]")
    ax.legend(loc="lower left")
    if title == "default":
        extra = f", balance {p.balance_stiffness_N_per_m:g} N/m" if p.balance_stiffness_N_per_m else ""
        title = f"axis {p.name}, drive off{extra}"
    if title:
        ax.set_title(title)
    return PlotHandle(fig, (ax,), tuple(lines), tuple(texts))


def plot_mode_shapes(p="x", ax=None, locked_motor: bool = True) -> PlotHandle:
    """The modes of one axis along its drive train: the screw (with the moving mass) at the
    left, the motor at the right, the belt between, the rotation varying linearly along it.
    Amplitudes are travel-equivalent (r theta, r theta_m), normalised to 1 at the larger end.

    Parameters
    ----------
    p : str or AxisParameters
        The axis.
    ax : Axes, optional
        Where to draw.
    locked_motor : bool
        Draw the mode with the motor held still too.

    Returns
    -------
    PlotHandle with ``lines`` = (rigid-body mode, belt mode[, locked-motor mode]);
    ``texts`` = the node label of the belt mode.
    """
    p = _parameters(p)
    if ax is None:
        fig, ax = plt.subplots(figsize=(7.0, 3.8))
    fig = ax.figure
    f_modes, phi = mode_shapes(p)
    ends = np.array([0.0, 1.0])
    lines = ax.plot(ends, phi[:, 0], marker="o", ms=9, color=COLORS["approximate"],
                    label=f"rigid-body mode, {f_modes[0]:.0f} Hz")
    lines += ax.plot(ends, phi[:, 1], marker="o", ms=9, color=COLORS["nominal"],
                     label=f"belt mode, {f_modes[1]:.1f} Hz (drive off)")
    if locked_motor:
        locked = belt_modes(p)["locked_motor_Hz"]
        lines += ax.plot(ends, [1.0, 0.0], marker="o", ms=9, color=COLORS["nominal"], ls="--",
                         mfc="white", label=f"motor held still, {locked:.1f} Hz")
    s_node = phi[0, 1] / (phi[0, 1] - phi[1, 1])
    texts = [ax.annotate(f"node, {100 * s_node:.0f} % along the belt", xy=(s_node, 0.0),
                         xytext=(12, -28), textcoords="offset points", fontsize=9, color="0.3",
                         arrowprops=dict(arrowstyle="->", color="0.4", lw=0.8))]
    ax.axhline(0.0, color="0.4", lw=0.8)
    ax.set_xticks([0.0, 1.0])
    ax.set_xticklabels([f"screw + moving mass\nJ* = {1e5 * p.J_star_kgm2:.2f}e-5 kg m²",
                        f"motor\nJ_m* = {1e5 * p.J_motor_star_kgm2:.2f}e-5 kg m²"])
    ax.set_xlim(-0.15, 1.15)
    ax.set_ylim(-0.45, 1.2)
    ax.set_ylabel("modal travel r θ [-]")
    ax.set_title(f"axis {p.name}: modes along the drive train")
    ax.legend(loc="lower right")
    return PlotHandle(fig, (ax,), tuple(lines), tuple(texts))


def plot_pneumatic_balance(balance: PneumaticBalance, axes=None) -> PlotHandle:
    """Residual force (gas force less weight) and gauge pressure over the stroke: adiabatic
    (the balance's own exponent), isothermal, and the linear spring -k x of (B3).

    Parameters
    ----------
    balance : PneumaticBalance
        The balance (:func:`rigtools.rigs.platform.balance`).
    axes : pair of Axes, optional
        Where to draw.

    Returns
    -------
    PlotHandle with ``axes`` = (residual force, pressure) and ``lines`` = (force adiabatic,
    force isothermal, force linear, pressure adiabatic, pressure isothermal).
    """
    if axes is None:
        fig, axes = plt.subplots(1, 2, figsize=(10.0, 3.9))
    ax_f, ax_p = axes
    fig = ax_f.figure
    b = balance
    x = np.linspace(-b.stroke_m, b.stroke_m, 201)
    k = b.stiffness_N_per_m()
    n_label = f"adiabatic, n = {b.n:g}"
    i_label = f"isothermal, n = {ISOTHERMAL_EXPONENT:g}"
    lines = ax_f.plot(1e3 * x, b.residual_force_N(x), color=COLORS["nominal"], label=n_label)
    lines += ax_f.plot(1e3 * x, b.residual_force_N(x, ISOTHERMAL_EXPONENT), color=COLORS["exact"],
                       label=i_label)
    lines += ax_f.plot(1e3 * x, -k * x, color=COLORS["approximate"], ls=LINESTYLES["approximate"],
                       label=f"linear, k = {k:.0f} N/m")
    lines += ax_p.plot(1e3 * x, 1e-5 * (b.pressure_Pa(x) - b.p_atm_Pa), color=COLORS["nominal"],
                       label=n_label)
    lines += ax_p.plot(1e3 * x, 1e-5 * (b.pressure_Pa(x, ISOTHERMAL_EXPONENT) - b.p_atm_Pa),
                       color=COLORS["exact"], label=i_label)
    ax_f.axhline(0.0, color="0.4", lw=0.8)
    ax_f.set_xlabel("travel x [mm]")
    ax_f.set_ylabel("gas force − weight [N]")
    ax_f.set_title(f"residual force, weight {b.weight_N:.1f} N")
    ax_f.legend(loc="upper right")
    ax_p.set_xlabel("travel x [mm]")
    ax_p.set_ylabel("gauge pressure [bar]")
    ax_p.set_title(f"tank {1e3 * b.tank_volume_m3:.2f} L, pistons {1e4 * b.area_m2:.1f} cm²")
    ax_p.legend(loc="upper right")
    return PlotHandle(fig, (ax_f, ax_p), tuple(lines))


def with_belt_stiffness(p: AxisParameters, k_belt_Nm_per_rad: float,
                        moving_mass_kg: float | None = None) -> AxisParameters:
    """Axis ``p`` with a belt of the given torsional stiffness (and moving mass).

    The belt frequency that stiffness gives, f = sqrt(k (1/J* + 1/J_m*)) / 2 pi.

    Parameters
    ----------
    p : AxisParameters
        The axis.
    k_belt_Nm_per_rad : float
        The belt's torsional stiffness.
    moving_mass_kg : float, optional
        A new moving mass.

    Returns
    -------
    AxisParameters
    """
    if not (np.isfinite(k_belt_Nm_per_rad) and k_belt_Nm_per_rad > 0):
        raise ValueError(f"with_belt_stiffness: k_belt_Nm_per_rad must be positive, got {k_belt_Nm_per_rad!r}")
    q = p if moving_mass_kg is None else p.with_(moving_mass_kg=float(moving_mass_kg))
    if not q.moving_mass_kg >= 0:
        raise ValueError(f"with_belt_stiffness: moving_mass_kg must be >= 0, got {moving_mass_kg!r}")
    f = math.sqrt(k_belt_Nm_per_rad * (1 / q.J_star_kgm2 + 1 / q.J_motor_star_kgm2)) / (2 * math.pi)
    return q.with_(belt_frequency_Hz=f)


def plot_held_out_force(result, ax=None, window_s: float | None = 1.0) -> PlotHandle:
    """The held-out force of an ``axis-dynamics`` diagnosis against its models' predictions.

    The filtered force on the held-out part (the judged output), the nominal and the
    extended model's predictions, over the first ``window_s`` of it; the samples the kind
    leaves out (at rest, at reversals) are gaps.

    Parameters
    ----------
    result : Diagnosis
        A diagnosis of an ``axis-dynamics`` record.
    ax : Axes, optional
        Where to draw.
    window_s : float or None
        The time drawn from the start of the held-out part (None: all of it).

    Returns
    -------
    PlotHandle
        ``lines`` = (measured, nominal[, extended]).
    """
    data = result.data
    if ax is None:
        _, ax = plt.subplots(figsize=(7.0, 3.6))
    test = AxisDynamics().held_out(data)
    t = data["t"][data["keep"][test]]
    keep = np.ones(t.size, dtype=bool) if window_s is None else t <= t[0] + window_s
    t = t[keep]
    gap = np.r_[False, np.diff(t) > 1.5 * np.median(np.diff(t))]

    def broken(y):
        return np.where(gap, np.nan, y[keep])

    lines = [ax.plot(t, result.nominal_validation.y[keep], ls="none", marker=".", ms=3,
                     color=COLORS["measured"], label="measured (filtered)")[0],
             ax.plot(t, broken(result.nominal_validation.y_hat), color=COLORS["nominal"], lw=1.2,
                     label=f"nominal, fit {result.nominal_fit_percent:.1f} %")[0]]
    if result.findings:
        lines.append(ax.plot(t, broken(result.extended_validation.y_hat), color=COLORS["extended"], lw=1.2,
                             label=f"extended ({' + '.join(result.extended_causes)}), fit "
                                   f"{result.extended_fit_percent:.1f} %")[0])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force [N]")
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=2, fontsize=8.5)
    return PlotHandle(ax.figure, (ax,), tuple(lines))
