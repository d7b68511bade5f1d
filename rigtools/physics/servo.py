"""The carriage servo (thesis Section 5.4): control voltage u to carriage position x.

The ideal servo makes the static velocity proportional to the control signal,
v = k u (5.33), with a first-order lag of time constant tau (5.34); the
position integrates the velocity (5.35).  With the state (x, v):

    d/dt (x, v) = [[0, 1], [0, -1/tau]] (x, v) + [0, k/tau] u     (5.37a)
    y = x                                                            (5.37b)
    G(s) = k / (s (tau s + 1))                                       (5.38)

The thesis's identified values (its Section 6.5) are not in the source text;
the book's choice, :data:`SERVO_NOMINAL`, is k = 8.0 mm/(V s) and tau = 0.07 s
(an LA12 on a 24 V servo: 80 mm/s at 10 V before the actuator's own limit),
sampled by the DAQ at 100 Hz.

Also here: the model sampled by a zero-order hold in closed form and simulated
with :func:`scipy.signal.lfilter`; the static-velocity analysis of 6.5.1
(constant-command holds, their velocities, the dead zone by linear
regression); the dead-zone compensation of 6.5.3; the gray-box structures of
the thesis's Examples 4.1 and 4.2 and :func:`identify_servo`; and the figures
of the servo chapter.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np
from scipy import signal, stats

from rigtools.identification.graybox import GrayBoxFit, GrayBoxModel, IdentificationError, fit_graybox
from rigtools.identification.regression import linear_regression

__all__ = ["ServoModel", "SERVO_NOMINAL", "DAQ_RATE_HZ", "U_MAX_V"]

#: Sampling rate of the carriage servo loop on the PCI-6221 (the book's choice).
DAQ_RATE_HZ = 100.0
#: The analogue output range of the DAQ card, +-10 V.
U_MAX_V = 10.0


@dataclass(frozen=True)
class ServoModel:
    """The linear servo model (5.37): gain ``k_mm_per_Vs`` (mm/(V s)) and time constant ``tau_s`` (s)."""

    k_mm_per_Vs: float = 8.0
    tau_s: float = 0.07

    def __post_init__(self):
        if not (np.isfinite(self.k_mm_per_Vs) and self.k_mm_per_Vs > 0):
            raise ValueError(f"ServoModel.k_mm_per_Vs must be positive, got {self.k_mm_per_Vs!r}")
        if not (np.isfinite(self.tau_s) and self.tau_s > 0):
            raise ValueError(f"ServoModel.tau_s must be positive, got {self.tau_s!r}")

    def state_space(self) -> ct.StateSpace:
        """(5.37): states carriage position x [mm] and velocity v [mm/s], input u [V], output x."""
        a = np.array([[0.0, 1.0], [0.0, -1.0 / self.tau_s]])
        b = np.array([[0.0], [self.k_mm_per_Vs / self.tau_s]])
        c = np.array([[1.0, 0.0]])
        return ct.ss(a, b, c, 0.0, name="servo", inputs="u", outputs="x", states=["x", "v"])

    def transfer_function(self) -> ct.TransferFunction:
        """(5.38): G(s) = k / (s (tau s + 1))."""
        return ct.tf([self.k_mm_per_Vs], [self.tau_s, 1.0, 0.0], name="servo", inputs="u", outputs="x")

    def discrete(self, dt: float):
        """The zero-order-hold sampling (4.8)-(4.9) of (5.37) in closed form, (Phi, Gamma).

        With a = exp(-T / tau):  Phi = [[1, tau (1 - a)], [0, a]],
        Gamma = k [T - tau (1 - a), 1 - a]^T.
        """
        if not (np.isfinite(dt) and dt > 0):
            raise ValueError(f"ServoModel.discrete: dt must be positive, got {dt!r}")
        k, tau = self.k_mm_per_Vs, self.tau_s
        a = np.exp(-dt / tau)
        phi = np.array([[1.0, tau * (1.0 - a)], [0.0, a]])
        gamma = np.array([[k * (dt - tau * (1.0 - a))], [k * (1.0 - a)]])
        return phi, gamma

    def simulate(self, u, dt: float, x0_mm: float = 0.0, v0_mm_per_s: float = 0.0) -> np.ndarray:
        """Carriage position x[n] [mm] for the command u[n] [V] held between samples.

        The sampled model is x[n] = x0 + v0 tau (1 - a^n) + H(q) u with
        H(z) = (g1 z + tau (1 - a) g2 - a g1) / ((z - 1)(z - a)), run by lfilter.
        """
        u = _vector(u, "u", "ServoModel.simulate")
        phi, gamma = self.discrete(dt)
        a, g1, g2 = phi[1, 1], gamma[0, 0], gamma[1, 0]
        num = [0.0, g1, self.tau_s * (1.0 - a) * g2 - a * g1]
        x = signal.lfilter(num, [1.0, -(1.0 + a), a], u)
        n = np.arange(u.size)
        return x + x0_mm + v0_mm_per_s * self.tau_s * (1.0 - a**n)


#: The book's nominal servo (see the module docstring for the choice).
SERVO_NOMINAL = ServoModel()


def dead_zone(u, u0_V: float):
    """The servo's dead zone: no motion for |u| <= u0, and u - sign(u) u0 beyond (Section 6.5.1)."""
    u = np.asarray(u, dtype=float)
    if u0_V < 0:
        raise ValueError(f"dead_zone: u0_V must be non-negative, got {u0_V!r}")
    return np.sign(u) * np.maximum(np.abs(u) - u0_V, 0.0)


def compensate_dead_zone(u, u0_V: float, u_max_V: float = U_MAX_V):
    """The modified control-signal transformation (Section 6.5.3): add sign(u) u0 to a nonzero command.

    ``dead_zone(compensate_dead_zone(u, u0), u0) == u`` wherever the result stays within
    +-u_max_V; the output is clipped to the DAQ range.
    """
    u = np.asarray(u, dtype=float)
    if u0_V < 0:
        raise ValueError(f"compensate_dead_zone: u0_V must be non-negative, got {u0_V!r}")
    return np.clip(u + np.sign(u) * u0_V, -u_max_V, u_max_V)


__all__ += ["dead_zone", "compensate_dead_zone"]


def _vector(values, name: str, caller: str, min_size: int = 2) -> np.ndarray:
    array = np.asarray(values, dtype=float)
    if array.ndim != 1:
        raise ValueError(f"{caller}: {name} must be one-dimensional, got shape {array.shape}")
    if array.size < min_size:
        raise ValueError(f"{caller}: {name} has {array.size} values, at least {min_size} are needed")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{caller}: {name} contains NaN or infinite values")
    return array


def _time_series(time, u, x, caller: str):
    t = _vector(time, "time", caller, 3)
    u = _vector(u, "u", caller, 3)
    x = _vector(x, "x", caller, 3)
    if not (t.size == u.size == x.size):
        raise ValueError(f"{caller}: time, u and x have {t.size}, {u.size} and {x.size} values")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise ValueError(f"{caller}: time must increase strictly")
    return t, u, x


# --- the static velocity (thesis 6.5.1) -------------------------------------------------------

def command_holds(u, min_samples: int = 2) -> list[tuple[int, int]]:
    """Runs of a constant command: ``(start, stop)`` index pairs (stop exclusive) of at least
    ``min_samples`` equal consecutive values of ``u``."""
    u = _vector(u, "u", "command_holds", 1)
    edges = np.flatnonzero(np.diff(u) != 0) + 1
    starts = np.r_[0, edges]
    stops = np.r_[edges, u.size]
    return [(int(a), int(b)) for a, b in zip(starts, stops) if b - a >= min_samples]


@dataclass(frozen=True)
class StaticVelocity:
    """Static velocities of constant-command holds: command, velocity and its standard error."""

    u_V: np.ndarray
    v_mm_per_s: np.ndarray
    std_errors_mm_per_s: np.ndarray
    holds: tuple[tuple[int, int], ...]


def static_velocities(time, u, x, settle_s: float = 0.5, min_fit_s: float = 0.3) -> StaticVelocity:
    """The velocity of each hold of a constant command, after the lag has settled (6.5.1).

    For every run of constant u the first ``settle_s`` (several time constants) are dropped
    and the slope of x over the rest is estimated by linear regression (4.28)-(4.36) with
    its standard error; holds with less than ``min_fit_s`` left are skipped.
    """
    caller = "static_velocities"
    t, u, x = _time_series(time, u, x, caller)
    dt = float(np.median(np.diff(t)))
    skip = int(round(settle_s / dt))
    need = max(3, int(round(min_fit_s / dt)))
    levels, slopes, errors, holds = [], [], [], []
    for a, b in command_holds(u, skip + need):
        # the regression (4.36) of x on (t - mean t, 1): the columns are orthogonal, so the
        # slope and its standard error have closed forms
        tt, xx = t[a + skip:b], x[a + skip:b]
        tc = tt - tt.mean()
        sxx = float(tc @ tc)
        slope = float(tc @ (xx - xx.mean())) / sxx
        resid = xx - xx.mean() - slope * tc
        levels.append(u[a])
        slopes.append(slope)
        errors.append(float(np.sqrt((resid @ resid) / (tt.size - 2) / sxx)))
        holds.append((a, b))
    if len(levels) < 2:
        raise ValueError(f"{caller}: the record holds {len(levels)} constant command(s) long enough "
                         f"({settle_s + min_fit_s:g} s); at least two are needed")
    return StaticVelocity(np.array(levels), np.array(slopes), np.array(errors), tuple(holds))


@dataclass(frozen=True)
class DeadZoneFit:
    """The static velocity beyond the dead zone, v = k (u - sign(u) u0) (6.5.1).

    ``k_mm_per_Vs`` and ``u0_V`` come from one regression over both directions with their
    standard errors; ``sides`` holds (k, u0) of each direction fitted alone (None where a
    direction has fewer than two moving holds); ``moving`` marks the holds used.
    """

    k_mm_per_Vs: float
    u0_V: float
    k_std: float
    u0_std: float
    moving: np.ndarray
    sides: dict
    fit_percent: float

    def velocity(self, u) -> np.ndarray:
        """The static velocity of the fitted dead-zone model at commands ``u``."""
        return self.k_mm_per_Vs * dead_zone(u, self.u0_V)


def fit_dead_zone(u_V, v_mm_per_s, moving_mm_per_s: float | None = None) -> DeadZoneFit:
    """Dead zone and slope by linear regression on the moving holds (6.5.1).

    The model v = k u - (k u0) sign(u) is linear in (k, k u0): phi = (u, -sign(u)).  A hold
    counts as moving when |v| exceeds ``moving_mm_per_s`` (default: 10 % of the largest
    |v|), which leaves out the creep near the breakaway.  u0 and its standard error follow
    from the ratio of the two coefficients (delta method).
    """
    caller = "fit_dead_zone"
    u = _vector(u_V, "u_V", caller, 3)
    v = _vector(v_mm_per_s, "v_mm_per_s", caller, 3)
    if u.size != v.size:
        raise ValueError(f"{caller}: u_V has {u.size} values but v_mm_per_s has {v.size}")
    threshold = 0.1 * np.max(np.abs(v)) if moving_mm_per_s is None else float(moving_mm_per_s)
    moving = (np.abs(v) > threshold) & (u != 0)
    if np.unique(u[moving]).size < 3:
        raise ValueError(f"{caller}: {int(moving.sum())} moving hold(s) at {np.unique(u[moving]).size} distinct "
                         "command(s); the slope k and the dead zone u0 need at least three")
    phi = np.column_stack([u[moving], -np.sign(u[moving])])
    reg = linear_regression(phi, v[moving], ("k", "k_u0"))
    k, c = reg.theta
    grad = np.array([-c / k**2, 1.0 / k])
    u0_std = float(np.sqrt(grad @ reg.covariance @ grad))
    sides = {}
    for name, mask in (("positive", moving & (u > 0)), ("negative", moving & (u < 0))):
        if np.unique(u[mask]).size >= 2:
            r = linear_regression(np.column_stack([u[mask], np.ones(mask.sum())]), v[mask], ("k", "c"))
            ks, cs = r.theta  # v = ks (u - u0) beyond +u0, v = ks (u + u0) beyond -u0
            sides[name] = (float(ks), float(-cs / ks if name == "positive" else cs / ks))
        else:
            sides[name] = None
    return DeadZoneFit(float(k), float(c / k), reg.std_error("k"), u0_std, moving, sides, reg.fit_percent)


# --- gray-box identification (thesis Examples 4.1 and 4.2, Section 6.5.2) -------------------------

def _servo_matrices(theta):
    return (np.array([[0.0, 1.0], [0.0, theta[0]]]), np.array([[0.0], [theta[1]]]),
            np.array([[1.0, 0.0]]), np.array([[0.0]]))


#: Example 4.1 (4.26): theta1 = -1/tau, theta2 = k/tau, theta3 = x(0); no process noise.
SERVO_OUTPUT_ERROR = GrayBoxModel(_servo_matrices, ("theta1", "theta2", "theta3"),
                                  initial_state=lambda th: [th[2], 0.0])
#: Example 4.2 (4.27): as 4.1 with process noise of intensity R1 = diag(theta4, theta5) on (x, v).
SERVO_INNOVATIONS = GrayBoxModel(_servo_matrices, ("theta1", "theta2", "theta3", "theta4", "theta5"),
                                 initial_state=lambda th: [th[2], 0.0],
                                 process_noise=lambda th: np.diag([th[3], th[4]]),
                                 positive=("theta4", "theta5"))


def measurement_noise_variance(x) -> float:
    """An estimate of the white measurement-noise variance of a smooth position record [mm^2].

    The second difference of white noise has variance 6 sigma^2; the median absolute
    deviation keeps the few samples where the carriage accelerates from counting.
    """
    x = _vector(x, "x", "measurement_noise_variance", 10)
    d2 = np.diff(x, 2)
    mad = np.median(np.abs(d2 - np.median(d2))) / 0.6745
    return float(max(mad, 1e-12) ** 2 / 6.0)


@dataclass(frozen=True)
class ServoIdentification:
    """k and tau of (5.37) from a gray-box fit, with their standard errors (delta method)."""

    fit: GrayBoxFit
    k_mm_per_Vs: float
    tau_s: float
    k_std: float
    tau_std: float
    covariance: np.ndarray  # of (k, tau)
    input_dead_zone_V: float = 0.0

    @property
    def model(self) -> ServoModel:
        return ServoModel(self.k_mm_per_Vs, self.tau_s)

    def confidence_intervals(self, level: float = 0.95) -> dict[str, tuple[float, float]]:
        """Intervals for k and tau from Student's t with N - p degrees of freedom."""
        if not 0.0 < level < 1.0:
            raise ValueError(f"confidence_intervals: level must lie in (0, 1), got {level!r}")
        dof = max(self.fit.residual.size - self.fit.theta.size, 1)
        t = float(stats.t.ppf(0.5 + level / 2.0, dof))
        return {"k_mm_per_Vs": (self.k_mm_per_Vs - t * self.k_std, self.k_mm_per_Vs + t * self.k_std),
                "tau_s": (self.tau_s - t * self.tau_std, self.tau_s + t * self.tau_std)}


def identify_servo(u, x, dt: float, form: str = "oe", measurement_noise_mm2: float | None = None,
                   input_dead_zone_V: float = 0.0, theta0=None) -> ServoIdentification:
    """Gray-box prediction-error fit of k and tau (thesis 6.5.2) from a servo record.

    Parameters
    ----------
    u, x : the command [V] and the carriage position [mm] at the DAQ samples.
    dt : the sample period [s].
    form : ``"oe"`` (Example 4.1, simulation errors) or ``"innovations"`` (Example 4.2,
        one-step prediction errors of the Kalman predictor).
    measurement_noise_mm2 : R2 for the innovations form (default:
        :func:`measurement_noise_variance` of x).
    input_dead_zone_V : if positive, the model is driven by ``dead_zone(u, input_dead_zone_V)``,
        the command after a dead zone known from the static test.
    theta0 : a start for theta (default: the nominal servo; the innovations form starts
        from the output-error estimate).
    """
    caller = "identify_servo"
    u = _vector(u, "u", caller, 20)
    x = _vector(x, "x", caller, 20)
    if u.size != x.size:
        raise ValueError(f"{caller}: u has {u.size} values but x has {x.size}")
    if np.ptp(u) == 0:
        raise IdentificationError(f"{caller}: the command u is constant ({u[0]:g} V): the record cannot "
                                  "identify the time constant tau (theta1) nor, with it, the gain k (theta2)")
    w = dead_zone(u, input_dead_zone_V) if input_dead_zone_V > 0 else u
    if np.ptp(w) == 0:
        raise IdentificationError(f"{caller}: the command stays inside the dead zone of {input_dead_zone_V:g} V: "
                                  "k and tau cannot be identified")
    if np.ptp(x) < 10 * np.sqrt(measurement_noise_variance(x)) + 1e-9:
        raise IdentificationError(f"{caller}: the carriage does not move (x spans {np.ptp(x):.3g} mm): "
                                  "k (theta2) cannot be identified")
    if theta0 is None:
        theta0 = [-1.0 / SERVO_NOMINAL.tau_s, SERVO_NOMINAL.k_mm_per_Vs / SERVO_NOMINAL.tau_s, float(x[0])]
    bounds = ([-1.0 / (0.2 * dt), -np.inf, -np.inf], [-1.0 / 100.0, np.inf, np.inf])
    if form == "oe":
        fit = fit_graybox(SERVO_OUTPUT_ERROR, w, x, dt, theta0, form="oe", bounds=bounds)
    elif form == "innovations":
        start = list(theta0)
        if len(start) == 3:
            oe = fit_graybox(SERVO_OUTPUT_ERROR, w, x, dt, start, form="oe", bounds=bounds)
            r2 = measurement_noise_variance(x) if measurement_noise_mm2 is None else measurement_noise_mm2
            start = list(oe.theta) + [r2, r2 * 1e4]
        r2 = measurement_noise_variance(x) if measurement_noise_mm2 is None else float(measurement_noise_mm2)
        fit = fit_graybox(SERVO_INNOVATIONS, w, x, dt, start, form="innovations", measurement_noise=r2,
                          bounds=(bounds[0] + [0.0, 0.0], bounds[1] + [np.inf, np.inf]))
    else:
        raise ValueError(f"{caller}: form must be 'oe' or 'innovations', got {form!r}")
    th1, th2 = fit.theta[0], fit.theta[1]
    k, tau = -th2 / th1, -1.0 / th1
    jac = np.array([[th2 / th1**2, -1.0 / th1], [1.0 / th1**2, 0.0]])  # d(k, tau)/d(theta1, theta2)
    cov = jac @ fit.covariance[:2, :2] @ jac.T
    return ServoIdentification(fit, float(k), float(tau), float(np.sqrt(cov[0, 0])), float(np.sqrt(cov[1, 1])),
                               cov, float(input_dead_zone_V))


__all__ += ["command_holds", "StaticVelocity", "static_velocities", "DeadZoneFit", "fit_dead_zone",
            "SERVO_OUTPUT_ERROR", "SERVO_INNOVATIONS", "measurement_noise_variance", "ServoIdentification",
            "identify_servo"]


# --- figures of the servo chapter (house style of rigtools.figures.style) -----------------------------

def _axes(ax, figsize=(7.0, 4.0)):
    import matplotlib.pyplot as plt

    if ax is None:
        fig, ax = plt.subplots(figsize=figsize)
    return ax.figure, ax


def plot_servo_record(time, u, x, axes=None, title: str | None = None):
    """A servo record: the command u [V] above the carriage position x [mm], against time.

    Returns a :class:`~rigtools.figures.style.PlotHandle` with ``axes`` = (command, position) and
    ``lines`` = (u, x).
    """
    import matplotlib.pyplot as plt

    from rigtools.figures.style import COLORS, PlotHandle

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


def plot_static_velocity(u0_V: float = 0.6, k_mm_per_Vs: float = SERVO_NOMINAL.k_mm_per_Vs, u_V=None,
                         v_mm_per_s=None, moving=None, ax=None, u_range_V: float = 4.0):
    """Static velocity against the command (thesis 6.5.1): the dead-zone model
    v = k (u - sign(u) u0), with the dead zone shaded, over measured holds if given.

    ``moving`` marks the holds the regression used (filled markers); the others are open.
    Returns a PlotHandle with ``lines`` = (model, [moving holds, other holds]).
    """
    from rigtools.figures.style import COLORS, PlotHandle

    if not (np.isfinite(u0_V) and u0_V >= 0):
        raise ValueError(f"plot_static_velocity: u0_V must be non-negative, got {u0_V!r}")
    fig, ax = _axes(ax)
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
                   colors: dict | None = None, legend: str = "best"):
    """Measured position and model outputs (``{label: x_hat}``) above their errors x - x_hat.

    A model's colour is ``colors[label]`` (a :data:`rigtools.figures.style.COLORS` key or any
    colour), else the COLORS entry its label's first word names ("nominal ...",
    "extended ..."), else the cycle's. Returns a PlotHandle with ``axes`` = (position, error)
    and ``lines`` = (measured, models..., errors...). ``legend="above"`` puts the legend above
    the axes, in two columns, where it hides no curve.
    """
    import matplotlib.pyplot as plt

    from rigtools.figures.style import COLORS, PlotHandle, _quantity_of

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
        key = colors.get(label) or _quantity_of(label)
        kw = {"color": COLORS.get(key, key)} if key else {}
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


def plot_setpoint_runs(time, setpoint, runs: dict, axes=None, colors: dict | None = None):
    """Closed-loop runs to the same set points: position against the set point, and the command.

    ``runs`` maps a label to ``(x, u)``; colours as in :func:`plot_servo_fit`. Returns a
    PlotHandle with ``axes`` = (position, command) and ``lines`` = (set point, one position per
    run, one command per run).
    """
    import matplotlib.pyplot as plt

    from rigtools.figures.style import COLORS, PlotHandle, _quantity_of

    t = _vector(time, "time", "plot_setpoint_runs")
    r = _vector(setpoint, "setpoint", "plot_setpoint_runs")
    if axes is None:
        fig, axes = plt.subplots(2, 1, figsize=(8.0, 5.2), sharex=True, gridspec_kw=dict(height_ratios=[1.6, 1]))
    ax_x, ax_u = axes
    lines = ax_x.step(t, r, where="post", color=COLORS["reference"], ls=":", lw=1.6, label="set point")
    commands = []
    colors = dict(colors or {})
    for label, (x, u) in runs.items():
        key = colors.get(label) or _quantity_of(label)
        kw = {"color": COLORS.get(key, key)} if key else {}
        lines += ax_x.plot(t, _vector(x, "x", "plot_setpoint_runs"), lw=1.3, label=label, **kw)
        commands += ax_u.plot(t, _vector(u, "u", "plot_setpoint_runs"), lw=0.9, label=label, **kw)
    ax_x.set_ylabel("carriage x [mm]")
    ax_u.set_ylabel("command u [V]")
    ax_u.set_xlabel("time t [s]")
    ax_x.legend(loc="best")
    return PlotHandle(ax_x.figure, (ax_x, ax_u), tuple(lines) + tuple(commands))


__all__ += ["plot_servo_record", "plot_static_velocity", "plot_servo_fit", "plot_setpoint_runs"]
