"""The observer-based controller seen as a feedback loop (thesis Section 4.5.4).

Eliminating the observer state from u = -L x_hat + L_r r and (4.56) writes the controller
as a two-degree-of-freedom compensator,

    U = F_r R - F_y Y,
    F_y = L (sI - A + BL + KC)^-1 K                       (4.62)
    F_r = L_r (1 - L (sI - A + BL + KC)^-1 B)             (the prefilter)

so that the loop gain is G F_y, the sensitivity S = (1 + G F_y)^-1 (4.63), the
complementary sensitivity T = 1 - S (4.64), and r reaches y through F_r G S = Gc (4.55).
F_r carries the observer poles as zeros that cancel the same poles in S: the reference
response is set by the controller poles alone, the disturbance and noise responses (S, T)
by both. With z for s the same holds for a design on the sampled plant.
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import control as ct
import numpy as np
from scipy.linalg import solve_discrete_lyapunov
from scipy.optimize import brentq, minimize_scalar
from scipy.signal import BadCoefficients

from rigtools.design.state_feedback import ObserverStateFeedback

__all__ = [
    "HALF_POWER_DB",
    "feedback_compensator",
    "prefilter",
    "plant_of",
    "loop_gain",
    "sensitivity",
    "complementary_sensitivity",
    "LoopMargins",
    "loop_margins",
    "stability_margins_of",
    "peak_gain",
    "half_power_bandwidth",
    "noise_to_control_gain",
]

#: The -3 dB of a bandwidth, exactly: |T| = 1/sqrt(2) of the static gain (half power).
HALF_POWER_DB = -10.0 * np.log10(2.0)


def _check(design, caller: str) -> None:
    if not isinstance(design, ObserverStateFeedback):
        raise TypeError(f"{caller}: expected an ObserverStateFeedback (design_observer_state_feedback), "
                        f"got {type(design).__name__}")


def _observer_matrix(design):
    a, b, c = design._matrices()
    return a - b @ design.L - design.K @ c, b


def feedback_compensator(design: ObserverStateFeedback) -> ct.StateSpace:
    """F_y = L (sI - A + BL + KC)^-1 K (4.62), from y to -u.

    Parameters
    ----------
    design : ObserverStateFeedback
        The design.

    Returns
    -------
    control.StateSpace
    """
    _check(design, "feedback_compensator")
    m, _ = _observer_matrix(design)
    return ct.ss(m, design.K, design.L, 0.0, design.dt, name="Fy", inputs=["y"], outputs=["uy"])


def prefilter(design: ObserverStateFeedback) -> ct.StateSpace:
    """F_r = L_r (1 - L (sI - A + BL + KC)^-1 B): the prefilter of the two-degree-of-freedom form.

    Parameters
    ----------
    design : ObserverStateFeedback
        The design.

    Returns
    -------
    control.StateSpace
    """
    _check(design, "prefilter")
    m, b = _observer_matrix(design)
    return ct.ss(m, b * design.Lr, -design.L, design.Lr, design.dt, name="Fr", inputs=["r"],
                 outputs=["ur"])


def plant_of(design: ObserverStateFeedback) -> ct.StateSpace:
    """The plant the design was made for, as a StateSpace from u to y.

    Parameters
    ----------
    design : ObserverStateFeedback
        The design.

    Returns
    -------
    control.StateSpace
    """
    _check(design, "plant_of")
    a, b, c = design._matrices()
    return ct.ss(a, b, c, 0.0, design.dt, name="G", inputs=["u"], outputs=["y"])


def loop_gain(design: ObserverStateFeedback, plant=None) -> ct.StateSpace:
    """G F_y, the loop broken at the plant output; ``plant`` defaults to the design model.

    Parameters
    ----------
    design : ObserverStateFeedback
        The design.
    plant : control.StateSpace, optional
        The plant in the loop (default: the design model).

    Returns
    -------
    control.StateSpace
    """
    _check(design, "loop_gain")
    g = plant_of(design) if plant is None else plant
    return ct.series(feedback_compensator(design), g, name="GFy")


def sensitivity(design: ObserverStateFeedback, plant=None) -> ct.StateSpace:
    """S = (1 + G F_y)^-1 (4.63): from an output disturbance to y.

    Parameters
    ----------
    design : ObserverStateFeedback
        The design.
    plant : control.StateSpace, optional
        The plant in the loop (default: the design model).

    Returns
    -------
    control.StateSpace
    """
    return ct.feedback(ct.ss([], [], [], 1.0, design.dt), loop_gain(design, plant), name="S")


def complementary_sensitivity(design: ObserverStateFeedback, plant=None) -> ct.StateSpace:
    """T = 1 - S = G F_y (1 + G F_y)^-1 (4.64): from measurement noise to -y.

    Parameters
    ----------
    design : ObserverStateFeedback
        The design.
    plant : control.StateSpace, optional
        The plant in the loop (default: the design model).

    Returns
    -------
    control.StateSpace
    """
    return ct.feedback(loop_gain(design, plant), 1.0, name="T")


def _frequency_point(system, w):
    """The argument at which to evaluate ``system`` for the frequency w (rad/s): jw, or e^(jwT)."""
    return np.exp(1j * np.asarray(w) * system.dt) if system.isdtime(strict=True) else 1j * np.asarray(w)


def _gain(system, w):
    return np.abs(np.ravel(system(_frequency_point(system, w))))


def _polynomial(system) -> ct.TransferFunction:
    """The SISO transfer function of a low-order system, without the conversion's round-off.

    The state-space-to-polynomial conversion leaves numerator coefficients of 1e-16 relative
    size where the true ones are zero; scipy warns about them (BadCoefficients) and
    ``ct.stability_margins`` would distrust its polynomial method. They are dropped here
    (below 1e-10 of the largest). Polynomials also evaluate a frequency grid 100 times faster.
    """
    if isinstance(system, ct.StateSpace):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", BadCoefficients)
            system = ct.tf(system)
    num = np.array(system.num[0][0], dtype=float)
    den = np.array(system.den[0][0], dtype=float)
    num[np.abs(num) < 1e-10 * np.abs(num).max()] = 0.0
    return ct.tf(np.trim_zeros(num, "f"), den, system.dt)


def _upper_frequency(system) -> float:
    """Just below the Nyquist frequency of a sampled system; far above its poles if continuous."""
    if system.isdtime(strict=True):
        return 0.999 * np.pi / system.dt
    poles = np.asarray(system.poles())
    return 1e3 * max(1.0, float(np.max(np.abs(poles))) if poles.size else 1.0)


def peak_gain(system) -> tuple[float, float]:
    """max |system| over frequency and where it is (rad/s): a dense log grid, then a bounded refinement.

    Parameters
    ----------
    system : control.StateSpace or control.TransferFunction

    Returns
    -------
    peak : float
    frequency_rad_s : float
    """
    system = _polynomial(system)
    w = np.logspace(-3, np.log10(_upper_frequency(system)), 4000)
    mag = _gain(system, w)
    i = int(np.argmax(mag))
    lo, hi = w[max(i - 1, 0)], w[min(i + 1, w.size - 1)]
    best = minimize_scalar(lambda x: -_gain(system, x)[0], bounds=(lo, hi), method="bounded",
                           options={"xatol": 1e-10 * hi})
    if -best.fun > mag[i]:
        return float(-best.fun), float(best.x)
    return float(mag[i]), float(w[i])


def _first_crossing(system, level: float, rising: bool) -> float:
    """The lowest frequency where |system| crosses ``level`` (upward if ``rising``), nan if none."""
    system = _polynomial(system)
    w = np.logspace(-4, np.log10(_upper_frequency(system)), 6000)
    mag = _gain(system, w)
    beyond = np.nonzero(mag >= level if rising else mag <= level)[0]
    if not beyond.size or beyond[0] == 0:
        return float("nan")
    k = beyond[0]
    return float(brentq(lambda x: _gain(system, x)[0] - level, w[k - 1], w[k], xtol=1e-13, rtol=1e-13))


def half_power_bandwidth(system) -> float:
    """The first frequency (rad/s) where |system| falls to 1/sqrt(2) of its static gain.

    ``ct.bandwidth`` with ``dbdrop=HALF_POWER_DB`` does the same for continuous systems; this
    one also takes a sampled system (its search stays below the Nyquist frequency).

    Parameters
    ----------
    system : control.StateSpace or control.TransferFunction

    Returns
    -------
    float
        rad/s (nan if |system| never falls so far).
    """
    system = _polynomial(system)
    static = abs(complex(np.ravel(system(1.0 if system.isdtime(strict=True) else 0.0))[0]))
    if not np.isfinite(static) or static == 0.0:
        raise ValueError("half_power_bandwidth: the system has no finite, nonzero static gain")
    return _first_crossing(system, static / np.sqrt(2.0), rising=False)


@dataclass(frozen=True)
class LoopMargins:
    """Robustness numbers of a loop: margins of G F_y, peaks of S and T, bandwidths (rad/s).

    ``gain_margin`` is a factor (inf if the phase never crosses -180 deg), ``phase_margin_deg``
    in degrees; ``Ms`` = max |S| = 1 / (distance of the Nyquist curve to -1), ``Mt`` = max |T|;
    ``bandwidth_T_rad_s`` where |T| falls to 1/sqrt(2), ``bandwidth_S_rad_s`` where |S| first
    rises to 1/sqrt(2) (below it, disturbances are attenuated).

    Attributes
    ----------
    gain_margin, phase_margin_deg : float
    gain_crossover_rad_s, phase_crossover_rad_s : float
    Ms, Mt, Mt_frequency_rad_s : float
    bandwidth_T_rad_s, bandwidth_S_rad_s : float
    """

    gain_margin: float
    phase_margin_deg: float
    gain_crossover_rad_s: float
    phase_crossover_rad_s: float
    Ms: float
    Mt: float
    Mt_frequency_rad_s: float
    bandwidth_T_rad_s: float
    bandwidth_S_rad_s: float

    @property
    def gain_margin_dB(self) -> float:
        return float(20.0 * np.log10(self.gain_margin)) if np.isfinite(self.gain_margin) else float("inf")


def stability_margins_of(loop) -> tuple[float, float, float, float, float]:
    """(gain margin, phase margin [deg], stability margin, phase and gain crossover [rad/s]) of a SISO loop.

    ``ct.stability_margins`` by its polynomial method on the loop's transfer function, freed
    of the conversion's round-off (which would make it fall back to a coarse grid).

    Parameters
    ----------
    loop : control.StateSpace or control.TransferFunction
        A SISO loop gain.

    Returns
    -------
    tuple of float
    """
    gm, pm, sm, wpc, wgc, _ = ct.stability_margins(_polynomial(loop), method="poly")
    return float(gm), float(pm), float(sm), float(wpc), float(wgc)


def loop_margins(design: ObserverStateFeedback, plant=None) -> LoopMargins:
    """Margins of G F_y, the peaks of S and T and the bandwidths of T (4.64) and S (4.63).

    Parameters
    ----------
    design : ObserverStateFeedback
        The design.
    plant : control.StateSpace, optional
        The plant in the loop (default: the design model).

    Returns
    -------
    LoopMargins
    """
    gm, pm, sm, wpc, wgc = stability_margins_of(loop_gain(design, plant))
    s_sys = sensitivity(design, plant)
    t_sys = complementary_sensitivity(design, plant)
    mt, w_mt = peak_gain(t_sys)
    return LoopMargins(
        gain_margin=gm, phase_margin_deg=pm, gain_crossover_rad_s=wgc, phase_crossover_rad_s=wpc,
        Ms=1.0 / sm if sm > 0 else float("inf"), Mt=mt, Mt_frequency_rad_s=w_mt,
        bandwidth_T_rad_s=half_power_bandwidth(t_sys),
        bandwidth_S_rad_s=_first_crossing(s_sys, 1.0 / np.sqrt(2.0), rising=True))


def noise_to_control_gain(design: ObserverStateFeedback, plant=None) -> float:
    """rms of u per rms of white measurement noise on y, for a sampled design (V/mm for the servo).

    Noise n on the measurement reaches the control signal as u = -F_y S n; for white n of
    variance sigma^2 the variance of u is sigma^2 (C P C^T + D^2) with P the solution of the
    discrete Lyapunov equation P = A P A^T + B B^T of that system (its squared H2 norm).

    Parameters
    ----------
    design : ObserverStateFeedback
        A sampled design.
    plant : control.StateSpace, optional
        The plant in the loop (default: the design model).

    Returns
    -------
    float
    """
    _check(design, "noise_to_control_gain")
    if not design.dt:
        raise ValueError("noise_to_control_gain: white measurement noise needs a sampled design "
                         "(discretise_design); in continuous time its variance is infinite")
    path = ct.series(sensitivity(design, plant), feedback_compensator(design))
    a, b, c, d = (np.asarray(m, dtype=float) for m in (path.A, path.B, path.C, path.D))
    p = solve_discrete_lyapunov(a, b @ b.T)
    return float(np.sqrt((c @ p @ c.T + d @ d.T)[0, 0]))
