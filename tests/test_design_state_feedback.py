"""Observer-based state feedback by pole placement (thesis 4.50-4.61): closed forms and refusals."""
import control as ct
import numpy as np
import pytest

from rigtools.design.sensitivity import HALF_POWER_DB, half_power_bandwidth
from rigtools.design.state_feedback import (PolePlacementError, bisector_poles, design_observer_state_feedback,
                                            observer_gain, pole_pair, reference_gain, require_controllable,
                                            state_feedback_gain, uncontrollable_modes, unobservable_modes)
from rigtools.rigs.servo import SERVO_NOMINAL

K_SERVO, TAU = SERVO_NOMINAL.k_mm_per_Vs, SERVO_NOMINAL.tau_s


def _servo():
    return SERVO_NOMINAL.state_space()


def _third_order():
    """The servo with a current lag of 5 ms in front of it: k / (s (tau s + 1) (0.005 s + 1))."""
    return ct.ss(ct.tf([K_SERVO], np.polymul([TAU, 1.0, 0.0], [0.005, 1.0])))


def _sorted(p):
    p = np.asarray(p, dtype=complex)
    return p[np.lexsort((p.imag, p.real))]


@pytest.mark.parametrize("plant, cpoles, opoles", [
    (_servo(), bisector_poles(15.0), 3.0 * bisector_poles(15.0)),
    (_servo(), [-8.0, -20.0], [-40.0, -55.0]),
    (_third_order(), bisector_poles(12.0, 3), bisector_poles(40.0, 3)),
])
def test_placed_poles_are_the_requested_ones(plant, cpoles, opoles):
    design = design_observer_state_feedback(plant, cpoles, opoles)
    a, b, c = (np.asarray(m, float) for m in (plant.A, plant.B, plant.C))
    np.testing.assert_allclose(_sorted(np.linalg.eigvals(a - b @ design.L)), _sorted(cpoles), rtol=1e-9)
    np.testing.assert_allclose(_sorted(np.linalg.eigvals(a - design.K @ c)), _sorted(opoles), rtol=1e-9)
    # The closed loop has both sets (separation), and unit static gain (4.55).
    np.testing.assert_allclose(_sorted(design.closed_loop().poles()), _sorted(np.r_[cpoles, opoles]),
                               rtol=1e-8)
    assert ct.dcgain(design.reference_response()) == pytest.approx(1.0, abs=1e-12)
    assert ct.dcgain(design.closed_loop())[0] == pytest.approx(1.0, abs=1e-10)


def test_servo_gains_in_closed_form():
    # det(sI - A + BL) = s^2 + (1 + k l2)/tau s + k l1 / tau = s^2 + sqrt(2) w s + w^2 on the bisector.
    w = 15.0
    design = design_observer_state_feedback(_servo(), bisector_poles(w), 3 * bisector_poles(w))
    l1, l2 = w**2 * TAU / K_SERVO, (np.sqrt(2) * w * TAU - 1.0) / K_SERVO
    np.testing.assert_allclose(design.L, [[l1, l2]], rtol=1e-12)
    assert design.Lr == pytest.approx(l1, rel=1e-12)  # an integrating plant: L_r = l1
    # det(sI - A + KC) = s^2 + (k1 + 1/tau) s + (k1/tau + k2) = s^2 + sqrt(2) w_o s + w_o^2.
    wo = 3 * w
    k1 = np.sqrt(2) * wo - 1 / TAU
    np.testing.assert_allclose(design.K.ravel(), [k1, wo**2 - k1 / TAU], rtol=1e-12)


@pytest.mark.parametrize("w_b, n", [(15.0, 2), (7.0, 2), (12.0, 3)])
def test_bisector_poles_give_the_bandwidth(w_b, n):
    poles = bisector_poles(w_b, n)
    assert np.allclose(np.abs(poles), w_b, rtol=1e-15)
    if n == 2:
        np.testing.assert_allclose(np.degrees(np.angle(-poles)) % 360, [315.0, 45.0], atol=1e-12)
    # An all-pole closed loop with these poles: |Gc|^2 = 1/(1 + (w/w_b)^(2n)), bandwidth w_b exactly.
    plant = _servo() if n == 2 else _third_order()
    design = design_observer_state_feedback(plant, poles, 4 * poles)
    assert half_power_bandwidth(design.reference_response()) == pytest.approx(w_b, rel=1e-9)
    assert ct.bandwidth(design.reference_response(), dbdrop=HALF_POWER_DB) == pytest.approx(w_b, rel=1e-6)


def test_pole_pair_damping_and_repeated_poles():
    p = pole_pair(20.0, 60.0)
    assert -p[0].real / abs(p[0]) == pytest.approx(0.5, rel=1e-12)  # damping cos 60 deg
    # angle 0: a double pole at -radius, placed by Ackermann's formula (scipy's place refuses it).
    L = state_feedback_gain(_servo(), pole_pair(15.0, 0.0))
    np.testing.assert_allclose(L, [[15.0**2 * TAU / K_SERVO, (30.0 * TAU - 1) / K_SERVO]], rtol=1e-12)


def test_uncontrollable_and_unobservable_requests_are_refused():
    # The second state is not driven by u: the mode at -2 cannot be moved.
    uncontrollable = ct.ss([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [0.0]], [[1.0, 1.0]], 0.0)
    np.testing.assert_allclose(uncontrollable_modes(uncontrollable), [-2.0])
    with pytest.raises(PolePlacementError, match=r"not controllable.*rank 1 < 2.*-2"):
        design_observer_state_feedback(uncontrollable, [-3.0, -4.0], [-5.0, -6.0])
    with pytest.raises(PolePlacementError, match="not controllable"):
        require_controllable(uncontrollable)
    unobservable = ct.ss([[-1.0, 0.0], [0.0, -2.0]], [[1.0], [1.0]], [[1.0, 0.0]], 0.0)
    np.testing.assert_allclose(unobservable_modes(unobservable), [-2.0])
    with pytest.raises(PolePlacementError, match=r"not observable.*rank 1 < 2"):
        observer_gain(unobservable, [-5.0, -6.0])
    assert uncontrollable_modes(_servo()).size == 0 and unobservable_modes(_servo()).size == 0


@pytest.mark.parametrize("poles, match", [
    ([-10.0], "give 2 controller poles"),
    ([-10.0 + 5j, -10.0 + 5j], "no complex conjugate"),
    ([-10.0, 3.0], "open left half-plane"),
    ([-10.0, np.nan], "finite"),
])
def test_bad_pole_requests_are_refused(poles, match):
    with pytest.raises(PolePlacementError, match=match):
        state_feedback_gain(_servo(), poles)


def test_bad_plants_are_refused():
    with pytest.raises(TypeError, match="StateSpace"):
        state_feedback_gain(SERVO_NOMINAL.transfer_function(), [-1.0, -2.0])
    with pytest.raises(PolePlacementError, match="strictly proper"):
        state_feedback_gain(ct.ss([[-1.0]], [[1.0]], [[1.0]], [[0.5]]), [-2.0])
    with pytest.raises(PolePlacementError, match="one input and one output"):
        state_feedback_gain(ct.ss(np.diag([-1.0, -2.0]), np.eye(2), np.eye(2), np.zeros((2, 2))), [-3, -4])
    with pytest.raises(PolePlacementError, match="non-finite"):
        state_feedback_gain(ct.ss([[np.nan, 1.0], [0.0, -1.0]], [[0.0], [1.0]], [[1.0, 0.0]], 0.0), [-3, -4])
    # A zero at the origin, G = s / ((s + 1)(s + 2)): no L_r makes Gc(0) = 1.
    derivative = ct.ss(ct.tf([1.0, 0.0], [1.0, 3.0, 2.0]))
    L = state_feedback_gain(derivative, [-3.0, -4.0])
    with pytest.raises(PolePlacementError, match="no L_r"):
        reference_gain(derivative, L)
    with pytest.raises(PolePlacementError, match="bandwidth_rad_s must be positive"):
        bisector_poles(-1.0)
    with pytest.raises(PolePlacementError, match=r"angle_deg must be in \[0, 90\)"):
        pole_pair(10.0, 90.0)


