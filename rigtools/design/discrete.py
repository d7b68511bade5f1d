"""The servo controller at the DAQ rate (thesis Sections 4.1 and 7.3.4).

The DAQ holds each output voltage for one sample period T, so the plant seen from the
controller is its zero-order-hold sampling (4.8)-(4.9),

    x[k+1] = F x[k] + G u[k],   F = e^(AT),   G = int_0^T e^(At) dt B,

exact at the sampling instants for any input held constant between them. The design is
repeated on (F, G, C) with every continuous pole p moved to z = e^(pT), which keeps its
time constant and damping; the observer runs in the predictor form of (4.8),

    u[k]       = L_r r[k] - L x_hat[k]
    x_hat[k+1] = F x_hat[k] + G u[k] + K (y[k] - C x_hat[k]),

so that u[k] needs only the measurements up to y[k-1] and the whole sample period is
left for the computation and the output. :class:`DifferenceEquations` is that pair of
equations, one sample at a time, as the DAQ program runs them.

The thesis's (4.9) also gives K_tilde ~ int_0^T e^(At) dt K for the sampled observer gain,
"good for small T"; :func:`approximate_observer_gain` computes it so that its poles can be
compared with the exact placement.
"""
from __future__ import annotations

from dataclasses import dataclass

import control as ct
import numpy as np

from rigtools.design.state_feedback import ObserverStateFeedback, PolePlacementError, design_observer_state_feedback

__all__ = [
    "sample_plant",
    "sampled_poles",
    "discretise_design",
    "approximate_observer_gain",
    "DifferenceEquations",
]


def _sample_time(T_s, caller: str) -> float:
    if np.ndim(T_s) != 0 or not np.isfinite(T_s) or T_s <= 0:
        raise ValueError(f"{caller}: the sample time T_s must be one positive number of seconds, got {T_s!r}")
    return float(T_s)


def _continuous(system, caller: str) -> None:
    if not isinstance(system, ct.StateSpace):
        raise TypeError(f"{caller}: expected a python-control StateSpace, got {type(system).__name__}")
    if system.isdtime(strict=True):
        raise ValueError(f"{caller}: the system is already sampled (dt = {system.dt} s)")


def sample_plant(plant: ct.StateSpace, T_s: float) -> ct.StateSpace:
    """The zero-order-hold sampling (4.8)-(4.9) of a continuous plant: ``ct.c2d(plant, T_s, 'zoh')``.

    Parameters
    ----------
    plant : control.StateSpace
        A continuous plant.
    T_s : float
        The sample period [s].

    Returns
    -------
    control.StateSpace
        Sampled, with ``dt = T_s``.
    """
    caller = "sample_plant"
    _continuous(plant, caller)
    return ct.c2d(plant, _sample_time(T_s, caller), method="zoh")


def sampled_poles(poles, T_s: float) -> np.ndarray:
    """z = e^(pT): where the sampling puts each continuous pole p.

    Parameters
    ----------
    poles : array_like
        Continuous poles [rad/s].
    T_s : float
        The sample period [s].

    Returns
    -------
    ndarray
    """
    p = np.asarray(poles, dtype=complex)
    if not np.all(np.isfinite(p)):
        raise ValueError(f"sampled_poles: the poles must be finite, got {p.tolist()}")
    return np.exp(p * _sample_time(T_s, "sampled_poles"))


def discretise_design(design: ObserverStateFeedback, T_s: float) -> ObserverStateFeedback:
    """The same design on the ZOH-sampled plant: controller and observer poles at e^(pT), L_r for Gc(1) = 1.

    Parameters
    ----------
    design : ObserverStateFeedback
        A continuous design.
    T_s : float
        The sample period [s].

    Returns
    -------
    ObserverStateFeedback
        On the sampled plant.
    """
    caller = "discretise_design"
    if not isinstance(design, ObserverStateFeedback):
        raise TypeError(f"{caller}: expected an ObserverStateFeedback, got {type(design).__name__}")
    _continuous(design.plant, caller)
    T = _sample_time(T_s, caller)
    fastest = float(np.max(np.abs(np.concatenate([design.controller_poles, design.observer_poles]))))
    if fastest * T > np.pi:
        raise PolePlacementError(f"{caller}: a pole of magnitude {fastest:.4g} rad/s is beyond the Nyquist "
                                 f"frequency pi/T = {np.pi / T:.4g} rad/s of T = {T:g} s; sample faster "
                                 "or place slower poles")
    return design_observer_state_feedback(sample_plant(design.plant, T),
                                          sampled_poles(design.controller_poles, T),
                                          sampled_poles(design.observer_poles, T))


def approximate_observer_gain(design: ObserverStateFeedback, T_s: float) -> np.ndarray:
    """K_tilde = int_0^T e^(At) dt K (4.9): the continuous observer gain carried to the sampled plant.

    It is the input matrix of the ZOH sampling of (A, K), which python-control computes.

    Parameters
    ----------
    design : ObserverStateFeedback
        A continuous design.
    T_s : float
        The sample period [s].

    Returns
    -------
    ndarray, shape (n, 1)
    """
    caller = "approximate_observer_gain"
    if not isinstance(design, ObserverStateFeedback):
        raise TypeError(f"{caller}: expected an ObserverStateFeedback, got {type(design).__name__}")
    _continuous(design.plant, caller)
    a, _, c = design._matrices()
    return np.asarray(ct.c2d(ct.ss(a, design.K, c, 0.0), _sample_time(T_s, caller)).B, dtype=float)


@dataclass(frozen=True, eq=False)
class DifferenceEquations:
    """The sampled controller as it runs on the DAQ: the control law and the observer update.

    Built from a design on a sampled plant (:func:`discretise_design`). The observer is to be
    fed the voltage the servo receives as far as the controller knows it (after the output
    limits, with a dead-zone compensation undone), the input of the model it runs, so that
    a saturated command does not mislead it.

    Parameters
    ----------
    design : ObserverStateFeedback
        A design on a sampled plant.
    """

    design: ObserverStateFeedback

    def __post_init__(self):
        if not isinstance(self.design, ObserverStateFeedback):
            raise TypeError("DifferenceEquations: expected an ObserverStateFeedback, "
                            f"got {type(self.design).__name__}")
        if not self.design.plant.isdtime(strict=True):
            raise ValueError("DifferenceEquations: the design is continuous; discretise it first "
                             "(discretise_design(design, T_s))")
        # Plain vectors once, so that one sample costs a few dot products.
        plant = self.design.plant
        object.__setattr__(self, "_f", np.asarray(plant.A, dtype=float))
        object.__setattr__(self, "_g", np.asarray(plant.B, dtype=float).ravel())
        object.__setattr__(self, "_c", np.asarray(plant.C, dtype=float).ravel())
        object.__setattr__(self, "_l", np.asarray(self.design.L, dtype=float).ravel())
        object.__setattr__(self, "_k", np.asarray(self.design.K, dtype=float).ravel())

    @property
    def T_s(self) -> float:
        return float(self.design.dt)

    def initial_estimate(self, y0: float) -> np.ndarray:
        """The observer's start: the state of least norm that reproduces the first measurement."""
        c = np.asarray(self.design.plant.C, dtype=float)
        return (np.linalg.pinv(c) * float(y0)).ravel()

    def control_signal(self, x_hat: np.ndarray, r: float) -> float:
        """u[k] = L_r r[k] - L x_hat[k] (4.52 with the estimate)."""
        return float(self.design.Lr * r - self._l @ x_hat)

    def observer_update(self, x_hat: np.ndarray, u_applied: float, y: float) -> np.ndarray:
        """x_hat[k+1] = F x_hat[k] + G u[k] + K (y[k] - C x_hat[k]) (the predictor form of 4.8)."""
        return self._f @ x_hat + self._g * u_applied + self._k * (y - self._c @ x_hat)
