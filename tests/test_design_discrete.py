"""The servo controller at the DAQ rate (thesis 4.8-4.9, 7.3.4): the zero-order hold of (5.37) in closed form,
the sampled design's poles at e^(pT), the (4.9) shortcut, the difference equations."""
import control as ct
import numpy as np
import pytest

from rigtools.design.discrete import (DifferenceEquations, approximate_observer_gain, discretise_design,
                                      sample_plant, sampled_poles)
from rigtools.design.sensitivity import loop_margins
from rigtools.design.state_feedback import bisector_poles, design_observer_state_feedback
from rigtools.rigs.servo import DAQ_RATE_HZ, SERVO_NOMINAL

T = 1.0 / DAQ_RATE_HZ
K_SERVO, TAU = SERVO_NOMINAL.k_mm_per_Vs, SERVO_NOMINAL.tau_s


def _design(w=15.0, factor=3.0):
    return design_observer_state_feedback(SERVO_NOMINAL.state_space(), bisector_poles(w),
                                          factor * bisector_poles(w))


@pytest.fixture(scope="module")
def controller():
    return DifferenceEquations(discretise_design(_design(), T))


def _sorted(p):
    p = np.asarray(p, dtype=complex)
    return p[np.lexsort((p.imag, p.real))]


def test_zero_order_hold_of_the_servo_in_closed_form():
    # e^(AT) and int_0^T e^(At) dt B for A = [[0, 1], [0, -1/tau]], B = [0, k/tau].
    e = np.exp(-T / TAU)
    plant = sample_plant(SERVO_NOMINAL.state_space(), T)
    np.testing.assert_allclose(plant.A, [[1.0, TAU * (1 - e)], [0.0, e]], rtol=1e-12)
    np.testing.assert_allclose(plant.B.ravel(), [K_SERVO * (T - TAU * (1 - e)), K_SERVO * (1 - e)], rtol=1e-10)
    np.testing.assert_allclose(_sorted(plant.poles()), _sorted([1.0, e]), rtol=1e-12)


def test_discrete_design_poles_are_exp_pT(controller):
    design = _design()
    sampled = controller.design
    f, g, c = (np.asarray(m, float) for m in (sampled.plant.A, sampled.plant.B, sampled.plant.C))
    np.testing.assert_allclose(_sorted(np.linalg.eigvals(f - g @ sampled.L)),
                               _sorted(np.exp(design.controller_poles * T)), rtol=1e-9)
    np.testing.assert_allclose(_sorted(np.linalg.eigvals(f - sampled.K @ c)),
                               _sorted(np.exp(design.observer_poles * T)), rtol=1e-9)
    np.testing.assert_allclose(sampled_poles([-10.0], 0.1), [np.exp(-1.0)], rtol=1e-15)
    assert ct.dcgain(sampled.reference_response()) == pytest.approx(1.0, abs=1e-12)  # Gc(1) = 1
    # Sampling costs phase: the sampled loop has less margin than the continuous one.
    assert loop_margins(sampled).phase_margin_deg < loop_margins(design).phase_margin_deg


def test_approximate_observer_gain_of_4_9():
    design = _design()
    e = np.exp(-T / TAU)
    integral = np.array([[T, TAU * (T - TAU * (1 - e))], [0.0, TAU * (1 - e)]])  # int_0^T e^(At) dt
    np.testing.assert_allclose(approximate_observer_gain(design, T), integral @ design.K, rtol=1e-10)

    # "good for small T": the observer poles it gives approach e^(p T) in proportion to T.
    def pole_error(ts):
        f, c = sample_plant(design.plant, ts).A, design.plant.C
        z = np.linalg.eigvals(f - approximate_observer_gain(design, ts) @ c)
        return np.max(np.abs(_sorted(np.log(z) / ts) - _sorted(design.observer_poles)))

    ratio = pole_error(T) / pole_error(T / 4)
    assert 3.5 < ratio < 5.5


def test_difference_equations_equal_the_controller_state_space(controller):
    rng = np.random.default_rng(3)
    n = 200
    r, y = rng.normal(40.0, 5.0, n), rng.normal(40.0, 5.0, n)
    x_hat, u = np.zeros(2), np.empty(n)
    for k in range(n):
        u[k] = controller.control_signal(x_hat, r[k])
        x_hat = controller.observer_update(x_hat, u[k], y[k])
    response = ct.forced_response(controller.design.controller(), np.arange(n) * T, np.vstack([r, y]))
    np.testing.assert_allclose(u, np.ravel(response.outputs), rtol=1e-10, atol=1e-10)
