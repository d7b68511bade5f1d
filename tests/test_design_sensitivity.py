"""The observer-based controller as a feedback loop (thesis 4.62-4.64): F_y by hand, S + T = 1, margins
of known loops, the chapter's margins, and the noise gain."""
import control as ct
import numpy as np
import pytest

from rigtools.design.sensitivity import (complementary_sensitivity, feedback_compensator, loop_gain, loop_margins,
                                         peak_gain, plant_of, prefilter, sensitivity, stability_margins_of)
from rigtools.design.state_feedback import bisector_poles, design_observer_state_feedback, pole_pair
from rigtools.physics.servo import ServoModel
from rigtools.rigs.servo import SERVO_NOMINAL

K_SERVO, TAU = SERVO_NOMINAL.k_mm_per_Vs, SERVO_NOMINAL.tau_s
W = np.logspace(-1, 3, 60)


def _servo():
    return SERVO_NOMINAL.state_space()


def test_feedback_compensator_by_hand():
    # For A = [[0, 1], [0, -a]], B = [0, b], C = [1, 0] the inverse of the 2x2 (sI - A + BL + KC) gives
    # F_y = ((l1 k1 + l2 k2) s + l1 (a k1 + k2)) / (s^2 + (k1 + a + b l2) s + k1 (a + b l2) + b l1 + k2).
    design = design_observer_state_feedback(_servo(), pole_pair(12.0, 30.0), [-30.0, -50.0])
    (l1, l2), (k1, k2) = design.L.ravel(), design.K.ravel()
    a, b = 1.0 / TAU, K_SERVO / TAU
    by_hand = ct.tf([l1 * k1 + l2 * k2, l1 * (a * k1 + k2)],
                    [1.0, k1 + a + b * l2, k1 * (a + b * l2) + b * l1 + k2])
    np.testing.assert_allclose(feedback_compensator(design)(1j * W), by_hand(1j * W), rtol=1e-10)


def test_sensitivities_and_two_degree_of_freedom_form():
    design = design_observer_state_feedback(_servo(), bisector_poles(15.0), 3 * bisector_poles(15.0))
    s, t = sensitivity(design)(1j * W), complementary_sensitivity(design)(1j * W)
    np.testing.assert_allclose(s + t, 1.0, atol=1e-12)
    loop = loop_gain(design)(1j * W)
    np.testing.assert_allclose(s, 1.0 / (1.0 + loop), rtol=1e-10)
    # The prefilter and the feedback give the reference response (4.55): F_r G S = Gc.
    via_2dof = prefilter(design)(1j * W) * plant_of(design)(1j * W) * s
    np.testing.assert_allclose(via_2dof, design.reference_response()(1j * W), rtol=1e-9)


def test_margins_of_known_loops():
    # 2 / (s + 1)^3: phase -180 deg at w = sqrt(3), where |L| = 2 / 8: gain margin 4.
    gm, pm, sm, wpc, wgc = stability_margins_of(ct.tf(2.0, [1.0, 3.0, 3.0, 1.0]))
    assert gm == pytest.approx(4.0, rel=1e-9)
    assert wpc == pytest.approx(np.sqrt(3.0), rel=1e-9)
    assert wgc == pytest.approx(np.sqrt(2.0**(2 / 3) - 1.0), rel=1e-9)
    assert pm == pytest.approx(180.0 - 3 * np.degrees(np.arctan(wgc)), abs=1e-7)
    # The servo under P control, k l / (s (tau s + 1)): crossover where tau^2 w^4 + w^2 = (k l)^2.
    kl = K_SERVO * 2.0
    wc = np.sqrt((-1.0 + np.sqrt(1.0 + 4 * TAU**2 * kl**2)) / (2 * TAU**2))
    gm, pm, _, _, wgc = stability_margins_of(ct.tf([kl], [TAU, 1.0, 0.0]))
    assert wgc == pytest.approx(wc, rel=1e-9)
    assert pm == pytest.approx(90.0 - np.degrees(np.arctan(TAU * wc)), abs=1e-7)
    assert gm == np.inf


def test_loop_margins_agree_with_a_dense_frequency_sweep():
    design = design_observer_state_feedback(_servo(), bisector_poles(15.0), 3 * bisector_poles(15.0))
    m = loop_margins(design)
    w = np.logspace(-1, 3, 400001)
    loop = ct.tf(loop_gain(design))(1j * w)  # polynomials: fast on a dense grid
    i = np.argmin(np.abs(np.abs(loop) - 1.0))
    assert m.gain_crossover_rad_s == pytest.approx(w[i], rel=1e-4)
    assert m.phase_margin_deg == pytest.approx(180.0 + np.degrees(np.angle(loop[i])), abs=1e-3)
    assert m.Ms == pytest.approx(np.max(np.abs(1.0 / (1.0 + loop))), rel=1e-6)
    assert m.Mt == pytest.approx(np.max(np.abs(loop / (1.0 + loop))), rel=1e-6)
    assert peak_gain(sensitivity(design))[0] == pytest.approx(m.Ms, rel=1e-9)
    # This design's book values (printed in the chapter).
    assert m.phase_margin_deg == pytest.approx(61.26, abs=0.01)
    assert m.gain_margin == pytest.approx(6.93, abs=0.01)


def test_a_slower_servo_than_designed_for_loses_margin():
    # The design model is (5.37) with the book's values; a servo twice as slow has less phase margin.
    design = design_observer_state_feedback(_servo(), bisector_poles(15.0), 3 * bisector_poles(15.0))
    slow = ServoModel(K_SERVO, 2 * TAU).state_space()
    nominal, slower = loop_margins(design), loop_margins(design, plant=slow)
    assert slower.phase_margin_deg < nominal.phase_margin_deg - 10.0
    assert slower.Ms > nominal.Ms
