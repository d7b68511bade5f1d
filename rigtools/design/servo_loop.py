"""The sampled servo loop with the actuator's nonlinearities (thesis Sections 6.5 and 7.3).

Each DAQ sample k the loop

1. reads the carriage position y[k] (the potentiometer, with noise if asked),
2. computes u[k] = L_r r[k] - L x_hat[k] (:class:`~rigtools.design.discrete.DifferenceEquations`),
3. adds the dead-zone compensation sign(u) u0_hat if asked (Section 6.5.3), clips to the
   card's +-10 V and holds the voltage for one period,
4. updates the observer with the voltage the servo receives as far as the controller knows
   (the written voltage, with the compensation undone),
5. moves the servo (5.37) through its dead zone: between two samples the voltage after the
   dead zone is constant, so the zero-order-hold sampling of (5.37) moves it exactly
   (:class:`rigtools.physics.servo.SampledServo`, the chapter's model).

Without saturation, dead zone and noise this loop is linear and equals the closed loop
of :meth:`~rigtools.design.state_feedback.ObserverStateFeedback.closed_loop` on the
sampled design, which the tests check.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np

from rigtools.design.discrete import DifferenceEquations, discretise_design
from rigtools.design.sensitivity import feedback_compensator
from rigtools.design.state_feedback import ObserverStateFeedback, design_observer_state_feedback, pole_pair
from rigtools.physics.servo import SampledServo, ServoModel, compensate_dead_zone, dead_zone
from rigtools.records import Record, make_record
from rigtools.rigs.servo import DAQ_RATE_HZ, SERVO_NOMINAL, U_MAX_V

__all__ = [
    "setpoint_steps", "SampledController",
    "ServoLoopResponse",
    "simulate_servo_loop",
    "step_metrics",
    "dead_band_mm",
    "DesignStep",
    "design_step",
]


def setpoint_steps(duration_s: float, levels: Sequence[tuple[float, float]],
                   T_s: float = 1.0 / DAQ_RATE_HZ) -> tuple[np.ndarray, np.ndarray]:
    """Sample times and a piecewise-constant carriage set point.

    Parameters
    ----------
    duration_s : float
        The length of the run.
    levels : sequence of (float, float)
        ``(time_s, position_mm)``, the first at time 0, the times increasing: the set
        point is ``position_mm`` from ``time_s`` on.
    T_s : float
        The sample period (default: the DAQ's).

    Returns
    -------
    t_s, r_mm : ndarray
        The grid k T_s, k = 0 .. round(duration_s / T_s), and the set point on it.
    """
    caller = "setpoint_steps"
    if not (np.ndim(duration_s) == 0 and np.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"{caller}: duration_s must be a positive number, got {duration_s!r}")
    if not (np.ndim(T_s) == 0 and np.isfinite(T_s) and 0 < T_s < duration_s):
        raise ValueError(f"{caller}: T_s must be positive and shorter than the duration, got {T_s!r}")
    steps = np.asarray(levels, dtype=float)
    if steps.ndim != 2 or steps.shape[1] != 2 or steps.shape[0] < 1:
        raise ValueError(f"{caller}: give levels as [(time_s, position_mm), ...], got shape {steps.shape}")
    if not np.all(np.isfinite(steps)):
        raise ValueError(f"{caller}: the levels must be finite numbers")
    if steps[0, 0] != 0.0 or np.any(np.diff(steps[:, 0]) <= 0):
        raise ValueError(f"{caller}: the first level starts at time 0 and the times increase, got "
                         f"{steps[:, 0].tolist()}")
    n = int(round(duration_s / T_s)) + 1
    t = np.arange(n) * T_s
    # A level applies from its time on; the grid tolerance keeps 1.0 s from landing one sample late.
    index = np.searchsorted(steps[:, 0], t + 1e-9 * T_s, side="right") - 1
    return t, steps[index, 1]


@dataclass(frozen=True, eq=False)
class ServoLoopResponse:
    """The sampled loop, sample by sample (all arrays of length N, at t = k T_s).

    Attributes
    ----------
    time_s, reference_mm : ndarray
        The sample times and the set point.
    position_mm, velocity_mm_per_s : ndarray
        The servo's true state at the samples.
    measured_mm : ndarray
        The potentiometer reading the controller used (position plus noise).
    command_V : ndarray
        The controller's u[k] = L_r r - L x_hat.
    output_V : ndarray
        The voltage the DAQ wrote (compensated and clipped to +-10 V).
    effective_V : ndarray
        What moved the servo, ``dead_zone(output_V, u0)``.
    estimate : ndarray, shape (N, n)
        The observer's state x_hat[k].
    """

    time_s: np.ndarray
    reference_mm: np.ndarray
    position_mm: np.ndarray
    velocity_mm_per_s: np.ndarray
    measured_mm: np.ndarray
    command_V: np.ndarray
    output_V: np.ndarray
    effective_V: np.ndarray
    estimate: np.ndarray

    def error_mm(self) -> np.ndarray:
        """r - x, the set point minus the true position.

        Returns
        -------
        ndarray
        """
        return self.reference_mm - self.position_mm

    def final_error_mm(self, last_s: float = 0.5) -> float:
        """The mean of r - x over the last ``last_s`` seconds.

        Parameters
        ----------
        last_s : float

        Returns
        -------
        float
        """
        m = self.time_s >= self.time_s[-1] - last_s
        return float(np.mean(self.error_mm()[m]))

    def to_record(self, **metadata) -> Record:
        """The loop as a ``servo`` record (DESIGN section 4): time, the DAQ's u and the measured x.

        Parameters
        ----------
        **metadata
            Further metadata of the record (title, source...).

        Returns
        -------
        Record
        """
        return make_record("servo", {"time [s]": self.time_s, "u [V]": self.output_V,
                                     "x [mm]": self.measured_mm},
                           sample_rate_hz=f"{1.0 / (self.time_s[1] - self.time_s[0]):g}", **metadata)


def _vector(values, name: str, caller: str) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if v.ndim != 1:
        raise ValueError(f"{caller}: {name} must be one-dimensional, got shape {v.shape}")
    if v.size < 2:
        raise ValueError(f"{caller}: {name} needs at least two samples, got {v.size}")
    if not np.all(np.isfinite(v)):
        raise ValueError(f"{caller}: {name} has non-finite values (at sample {int(np.argmin(np.isfinite(v)))})")
    return v


class SampledController:
    """The sampled controller as the DAQ runs it: ``u[n] = controller(n, t, x_measured)``.

    Wraps :class:`DifferenceEquations` with the set point ``setpoint(t)`` [mm], the output
    limit and the optional dead-zone compensation (6.5.3); the observer is fed the voltage
    the controller believes the servo receives.  The same object drives
    :func:`simulate_servo_loop` and the virtual rig (``VirtualServo.run``).

    Parameters
    ----------
    controller : DifferenceEquations
        The sampled control law and observer.
    setpoint : callable
        ``setpoint(t_s) -> r_mm``.
    u_max_V : float
        The output limit (the DAQ's +-10 V).
    compensation_V : float or None
        The u0 the dead-zone compensation adds (None: none).
    """

    def __init__(self, controller: DifferenceEquations, setpoint, u_max_V: float = U_MAX_V,
                 compensation_V: float | None = None):
        if not isinstance(controller, DifferenceEquations):
            raise TypeError(f"SampledController: expected DifferenceEquations, got {type(controller).__name__}")
        self.controller, self.setpoint = controller, setpoint
        self.u_max_V, self.compensation_V = float(u_max_V), compensation_V
        self.x_hat = None
        self.last_command = float("nan")
        self.last_estimate = None

    def __call__(self, n: int, t: float, x_mm: float) -> float:
        c = self.controller
        if self.x_hat is None:
            self.x_hat = c.initial_estimate(x_mm)
        self.last_estimate = self.x_hat
        command = c.control_signal(self.x_hat, float(self.setpoint(t)))
        if self.compensation_V is None:
            output = float(np.clip(command, -self.u_max_V, self.u_max_V))
            believed = output
        else:
            output = float(compensate_dead_zone(command, self.compensation_V, self.u_max_V))
            believed = float(dead_zone(output, self.compensation_V))
        self.last_command = command
        self.x_hat = c.observer_update(self.x_hat, believed, x_mm)
        return output


def simulate_servo_loop(controller: DifferenceEquations, reference_mm, servo: ServoModel, *,
                        u_max_V: float | None = U_MAX_V, dead_zone_V: float = 0.0,
                        compensation_V: float | None = None, noise_std_mm: float = 0.0,
                        seed: int | None = None, x0_mm: float | None = None) -> ServoLoopResponse:
    """Run the sampled loop over the set point ``reference_mm`` (one value per sample).

    Parameters
    ----------
    controller : DifferenceEquations
        The sampled controller (its design need not be for ``servo``: a model error is a
        different ``servo`` here).
    reference_mm : array_like
        The set point at the samples.
    servo : ServoModel
        The servo that moves, (5.37), stepped by :class:`~rigtools.physics.servo.SampledServo`;
        it starts at rest at ``x0_mm`` (default: the first set point).
    u_max_V : float or None
        The DAQ's output limit (None: no limit).
    dead_zone_V : float
        The servo's dead zone u0 (Section 6.5.1).
    compensation_V : float or None
        The controller's estimate of u0 added as sign(u) u0 (Section 6.5.3); None: none.
    noise_std_mm : float
        White noise on the potentiometer reading ...
    seed : int or None
        ... from a generator seeded so.
    x0_mm : float or None
        The start position.

    Returns
    -------
    ServoLoopResponse
    """
    caller = "simulate_servo_loop"
    if not isinstance(controller, DifferenceEquations):
        raise TypeError(f"{caller}: controller must be DifferenceEquations, got {type(controller).__name__}")
    if not isinstance(servo, ServoModel):
        raise TypeError(f"{caller}: servo must be a ServoModel, got {type(servo).__name__}")
    r = _vector(reference_mm, "reference_mm", caller)
    for name, value in (("dead_zone_V", dead_zone_V), ("noise_std_mm", noise_std_mm)):
        if not (np.ndim(value) == 0 and np.isfinite(value) and value >= 0):
            raise ValueError(f"{caller}: {name} must be a non-negative number, got {value!r}")
    if compensation_V is not None and not (np.isfinite(compensation_V) and compensation_V >= 0):
        raise ValueError(f"{caller}: compensation_V must be None or a non-negative number, got {compensation_V!r}")
    u_limit = np.inf if u_max_V is None else float(u_max_V)
    if not u_limit > 0:
        raise ValueError(f"{caller}: u_max_V must be positive or None, got {u_max_V!r}")

    T = controller.T_s
    plant = SampledServo(servo, T, dead_zone_V)
    n = r.size
    rng = np.random.default_rng(seed)
    noise = noise_std_mm * rng.standard_normal(n) if noise_std_mm > 0 else np.zeros(n)

    x = np.array([r[0] if x0_mm is None else float(x0_mm), 0.0])
    states = np.empty((n, 2))
    measured, command, output, effective = (np.empty(n) for _ in range(4))
    estimates = np.empty((n, controller.design.plant.nstates))
    daq = SampledController(controller, lambda t, rr=r, dt=T: rr[min(int(round(t / dt)), rr.size - 1)],
                            u_max_V=u_limit, compensation_V=compensation_V)
    for k in range(n):
        states[k] = x
        measured[k] = x[0] + noise[k]
        output[k] = daq(k, k * T, measured[k])
        command[k], estimates[k] = daq.last_command, daq.last_estimate
        x, effective[k] = plant.step(x, output[k])
    return ServoLoopResponse(np.arange(n) * T, r, states[:, 0], states[:, 1], measured, command,
                             output, effective, estimates)


def step_metrics(time_s, position_mm, start_mm: float, target_mm: float, t_step_s: float = 0.0) -> dict:
    """Rise time (10-90 %), overshoot (% of the step) and 2 % settling time of one set-point step.

    ``ct.step_info`` on the response after ``t_step_s``, measured from ``start_mm`` toward
    ``target_mm``; times are counted from the step.

    Parameters
    ----------
    time_s, position_mm : array_like
        The response.
    start_mm, target_mm : float
        The set point before and after the step.
    t_step_s : float
        When the step is.

    Returns
    -------
    dict
        ``rise_time_s``, ``overshoot_percent``, ``settling_time_s``.
    """
    caller = "step_metrics"
    t = _vector(time_s, "time_s", caller)
    y = _vector(position_mm, "position_mm", caller)
    if y.size != t.size:
        raise ValueError(f"{caller}: time_s and position_mm differ in length ({t.size}, {y.size})")
    step = float(target_mm) - float(start_mm)
    if step == 0.0:
        raise ValueError(f"{caller}: the step from {start_mm} to {target_mm} mm has no size")
    m = t >= t_step_s - 1e-12
    info = ct.step_info((y[m] - start_mm) / step, t[m] - t[m][0], final_output=1.0)
    return {"rise_time_s": float(info["RiseTime"]), "overshoot_percent": float(info["Overshoot"]),
            "settling_time_s": float(info["SettlingTime"])}


def dead_band_mm(controller: DifferenceEquations, dead_zone_V: float) -> float:
    """Half-width of the positions where the servo can stop short of the set point: u0 / F_y(1).

    With the carriage at rest at y the controller settles to u = F_r(1) r - F_y(1) y, and
    F_r(1) = F_y(1) because the servo integrates (Gc(1) = 1); the dead zone keeps the carriage
    where it is while |F_y(1) (r - y)| <= u0.

    Parameters
    ----------
    controller : DifferenceEquations
        The sampled controller.
    dead_zone_V : float
        The servo's dead zone u0.

    Returns
    -------
    float
        The half-width [mm].
    """
    if not (np.ndim(dead_zone_V) == 0 and np.isfinite(dead_zone_V) and dead_zone_V >= 0):
        raise ValueError(f"dead_band_mm: dead_zone_V must be a non-negative number, got {dead_zone_V!r}")
    fy1 = float(np.real(np.ravel(feedback_compensator(controller.design)(1.0))[0]))
    return float(dead_zone_V) / fy1


@dataclass(frozen=True, eq=False)
class DesignStep:
    """An observer-based design and one set-point step of its sampled loop (:func:`design_step`).

    Attributes
    ----------
    continuous : ObserverStateFeedback
        The design on (5.37).
    sampled : ObserverStateFeedback
        The same design on the sampled plant (:func:`~rigtools.design.discrete.discretise_design`).
    linear, limited : ServoLoopResponse
        The step of the sampled loop without an output limit, and with the DAQ's +-10 V.
    """

    continuous: ObserverStateFeedback
    sampled: ObserverStateFeedback
    linear: ServoLoopResponse
    limited: ServoLoopResponse


def design_step(radius_rad_s: float = 15.0, angle_deg: float = 45.0, observer_factor: float = 3.0,
                step_from_mm: float = 20.0, step_to_mm: float = 60.0, servo: ServoModel = SERVO_NOMINAL,
                duration_s: float = 1.5, step_s: float = 0.1) -> DesignStep:
    """Design by pole placement, sample at the DAQ rate and run one set-point step.

    The controller poles are :func:`~rigtools.design.state_feedback.pole_pair` (radius,
    angle), the observer poles the same pair ``observer_factor`` times farther out.

    Parameters
    ----------
    radius_rad_s, angle_deg : float
        The controller's pole pair.
    observer_factor : float
        How much faster the observer is.
    step_from_mm, step_to_mm : float
        The set point before and after the step.
    servo : ServoModel
        The design model, which is also the servo that moves.
    duration_s, step_s : float
        The run's length and the time of the step.

    Returns
    -------
    DesignStep
    """
    poles = pole_pair(radius_rad_s, angle_deg)
    design = design_observer_state_feedback(servo.state_space(), poles, observer_factor * poles)
    sampled = discretise_design(design, 1.0 / DAQ_RATE_HZ)
    controller = DifferenceEquations(sampled)
    _, r = setpoint_steps(duration_s, [(0.0, step_from_mm), (step_s, step_to_mm)])
    return DesignStep(design, sampled, simulate_servo_loop(controller, r, servo, u_max_V=None),
                      simulate_servo_loop(controller, r, servo))
