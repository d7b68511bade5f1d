"""The platform's design model (rigtools.design.vibration): the regulator (12), the notch, the position loop and
its closed forms (placed poles, the filters' poles, the transmissibility of the position loop, the virtual mass,
the belt mode's damping, the describing function of an over-compensation), the designs and their margins."""
import math

import numpy as np
import pytest

from rigtools.design.vibration import (PAPER_MU, belt_mode, belt_mode_damping, closed_loop, controller_blocks,
                                       describing_gain, digital_loop, improved_design, isolation_ratio,
                                       limit_cycle_prediction, mu_for_isolation, notch, paper_design, placed_poles,
                                       position_gains, position_loop_transmissibility, regulator, rigid_loop_polynomial,
                                       sensitivity, setpoint_response, speed_filter, stability_margins,
                                       virtual_mass_poles)
from rigtools.figures.platform import frequency_response
from rigtools.physics.axis import open_loop_transmissibility
from rigtools.physics.conditioning import Conditioning, conditioning
from rigtools.physics.friction import symmetric_friction
from rigtools.rigs.platform import axis

TAU = 2 * math.pi


def test_regulator_is_eq_12():
    d = paper_design("y")
    R = regulator(d)
    s = 1j * TAU * 5.0
    expected = d.mu_Nm_per_m_s2 * (1 + s / (TAU * 20)) / (1 + s / (TAU * 2))
    assert abs(R(s) - expected) < 1e-12
    assert abs(R(0) - d.mu_Nm_per_m_s2) < 1e-12
    # high-frequency gain mu * f_p / f_z
    assert abs(abs(R(1j * 1e7)) - d.mu_Nm_per_m_s2 * 0.1) < 1e-6


def test_notch_depth_at_its_frequency_and_unity_away():
    N = notch(48.0, depth=0.05, width=0.5)
    assert abs(abs(N(1j * TAU * 48.0)) - 0.1) < 1e-9
    assert abs(abs(N(1j * TAU * 1.0)) - 1) < 2e-3 and abs(abs(N(1j * TAU * 5000.0)) - 1) < 2e-3


def test_conditioning_band():
    H = conditioning(Conditioning(0.2, 60.0))
    assert abs(abs(H(1j * TAU * 60.0)) - 1 / math.sqrt(2)) < 0.02     # Butterworth corner (with the HP ~1)
    assert abs(abs(H(1j * TAU * 5.0)) - 1) < 0.01
    assert abs(abs(H(1j * TAU * 0.2)) - 1 / math.sqrt(2)) < 0.01


def test_position_gains_place_the_rigid_poles():
    for name, f in (("x", 2.0), ("z", 1.0)):
        d = paper_design(name).with_(viscous_compensation=0.0)
        p = axis(name)
        kp, kd = position_gains(d)
        m = p.J_total_kgm2 / p.r_m_per_rad
        k_total = kp + p.balance_stiffness_N_per_m * p.r_m_per_rad
        wn = math.sqrt(k_total / m)
        assert abs(wn / TAU - f) < 1e-9
        assert abs(kd / (2 * m * wn) - 1.1) < 1e-9


def test_design_model_without_control_is_the_open_loop():
    d = paper_design("y").with_(mu_Nm_per_m_s2=0.0, viscous_compensation=0.0)
    cl = closed_loop(d, acceleration_loop=False)
    # with the position loop open too (kp = kd = 0) the closed loop is the drive-off axis
    d0 = d.with_(position_Hz=1e-9, position_damping=0.0)
    T0 = open_loop_transmissibility(axis("y"))
    for f in (2.0, 7.0, 30.0):
        assert abs(isolation_ratio(d0, f, acceleration_loop=False)[0] - 1 / abs(T0(1j * TAU * f))) < 1e-3 * (
            1 / abs(T0(1j * TAU * f)))
    assert np.all(cl.poles().real < 0)


def test_mu_for_isolation_gives_four_at_5Hz_in_the_design_model():
    mu = mu_for_isolation("x")
    assert 0.2 < mu < PAPER_MU
    assert abs(isolation_ratio(paper_design("x", mu=mu), 5.0)[0] - 4.0) < 1e-4


def test_paper_and_improved_designs_are_stable_with_latency():
    for name in "xyz":
        for d in (paper_design(name), improved_design(name)):
            m = stability_margins(d, delay_s=1.5e-3)
            assert m["stable"], (name, d.name, m)
            assert m["gain_margin_dB"] > 2.0
    # and without the notch the paper's gain puts the belt mode out of reach of stability
    assert not stability_margins(paper_design("y", notch_on=False), delay_s=1.5e-3)["stable"]


def test_sensitivity_is_one_over_one_plus_L_and_small_in_band():
    d = paper_design("y")
    S = sensitivity(d, [5.0, 500.0])
    assert S[0] < 0.5
    assert abs(S[1] - 1) < 0.05


def _real_sorted(poles):
    return np.sort_complex(np.asarray(poles, dtype=complex))



@pytest.mark.parametrize("name", ["x", "y", "z"])
def test_placed_poles_are_the_roots_the_gains_give(name):
    d = paper_design(name)
    p = d.axis
    kp, kd = position_gains(d)
    m = p.J_total_kgm2 / p.r_m_per_rad
    roots = np.roots([m, kd, kp + p.balance_stiffness_N_per_m * p.r_m_per_rad])
    np.testing.assert_allclose(_real_sorted(roots), placed_poles(d), rtol=1e-12)
    w = TAU * (1.0 if name == "z" else 2.0)
    expected = -w * (1.1 + np.array([1, -1]) * math.sqrt(1.1 ** 2 - 1))   # zeta 1.1: two real poles
    np.testing.assert_allclose(np.sort(placed_poles(d).real), np.sort(expected), rtol=1e-12)



@pytest.mark.parametrize("name", ["x", "y", "z"])
@pytest.mark.parametrize("changes", [{}, {"viscous_compensation": 0.0}, {"viscous_compensation": 0.5},
                                     {"compensation_filter_Hz": 3.0, "derivative_filter_Hz": 40.0},
                                     {"position_Hz": 0.5, "position_damping": 1.0}])
def test_rigid_loop_poles_are_the_roots_of_the_derived_polynomial(name, changes):
    d = paper_design(name).with_(**changes)
    cl = closed_loop(d, rigid=True, acceleration_loop=False)
    np.testing.assert_allclose(_real_sorted(cl.poles()), _real_sorted(np.roots(rigid_loop_polynomial(d))),
                               rtol=1e-6)



def test_the_design_filters_move_the_placed_poles():
    # what the paper's design gives: 1.59 Hz and 2.02 Hz, not the placed 1.28 Hz and 3.12 Hz
    d = paper_design("x")
    got = np.sort(np.abs(np.roots(rigid_loop_polynomial(d)))[:0:-1])[:2] / TAU
    np.testing.assert_allclose(got, [1.5918, 2.0218], atol=5e-4)
    # mostly the compensation filter: below f_v the residual c s^2/(s + w_v) is an inertia c/w_v
    p = d.axis
    kp, kd = position_gains(d)
    r = p.r_m_per_rad
    J = p.J_total_kgm2 + p.c_Nms / (TAU * d.compensation_filter_Hz)
    approx = np.sort(np.abs(np.roots([J, r * kd, r * kp]))) / TAU
    np.testing.assert_allclose(got, approx, rtol=0.03)



@pytest.mark.parametrize("name", ["x", "z"])
def test_without_filters_the_rigid_loop_converges_to_the_placed_poles(name):
    d = paper_design(name)
    # filters at 1e3..1e5 Hz: at 1e6 Hz the slow poles sit 1e6 times below the filters' and the
    # eigenvalue solver's relative error (about 2e-7 there) is as large as the first-order term
    errors = []
    for f in (1e3, 1e4, 1e5):
        dd = d.with_(compensation_filter_Hz=f, derivative_filter_Hz=f)
        poles = _real_sorted(closed_loop(dd, rigid=True, acceleration_loop=False).poles())
        slow = np.sort(poles[np.abs(poles) < 1e3].real)
        errors.append(np.max(np.abs(slow - np.sort(placed_poles(d).real)) / np.abs(np.sort(placed_poles(d).real))))
    assert errors[-1] < 1e-4                                               # at 1e5 Hz
    assert errors[0] / errors[1] > 8 and errors[1] / errors[2] > 8       # first order in 1/f



def test_position_loop_transmissibility_closed_form():
    p = axis("x")
    rho = (p.J_screw_kgm2 + p.J_motor_star_kgm2) / p.J_total_kgm2
    w = TAU * 2.0
    s = 1j * TAU * 5.0
    by_hand = abs((rho * s * s + 2.2 * w * s + w * w) / (s * s + 2.2 * w * s + w * w))
    assert position_loop_transmissibility(p, [5.0])[0] == pytest.approx(by_hand, rel=1e-12)
    assert position_loop_transmissibility(p, [5.0])[0] == pytest.approx(0.7345, abs=5e-4)
    assert position_loop_transmissibility(p, [1e4])[0] == pytest.approx(rho, rel=1e-3)
    assert position_loop_transmissibility(p, [1e-4])[0] == pytest.approx(1.0, rel=1e-3)
    np.testing.assert_allclose(position_loop_transmissibility(p, [3.0, 5.0], position_Hz=0.0), rho, rtol=1e-12)
    # python-control's rigid closed loop with the filters pushed out of the way
    d = paper_design("x").with_(compensation_filter_Hz=1e5, derivative_filter_Hz=1e5)
    f = np.array([0.5, 2.0, 5.0, 10.0])
    cl = closed_loop(d, rigid=True, acceleration_loop=False)
    np.testing.assert_allclose(np.abs(frequency_response(cl, "a_top", "a_b", f)),
                               position_loop_transmissibility(p, f), rtol=1e-3)



def test_a_slower_position_loop_passes_less_vibration():
    p = axis("x")
    f = np.array([3.0, 5.0, 10.0])
    fast = position_loop_transmissibility(p, f, 2.0, 1.1)
    slow = position_loop_transmissibility(p, f, 0.5, 1.0)
    assert np.all(slow < fast)
    assert np.all(fast > 0.45)          # the paper's loop lets half of the base's acceleration through



@pytest.mark.parametrize("name", ["x", "z"])
def test_virtual_mass_slows_the_position_poles(name):
    d = paper_design(name)
    p = d.axis
    m = p.J_total_kgm2 / p.r_m_per_rad
    est = virtual_mass_poles(d)
    wn = TAU * d.position_Hz
    k = math.sqrt(m / (m + d.mu_Nm_per_m_s2))
    np.testing.assert_allclose(np.abs(est), wn * k, rtol=1e-10)
    np.testing.assert_allclose(-est.real / np.abs(est), d.position_damping * k, rtol=1e-10)
    # the design model with both loops: its slow complex pair is the estimate within 10 %
    poles = np.asarray(closed_loop(d, rigid=True).poles())
    pair = poles[(poles.imag > 0) & (np.abs(poles) < 2 * wn)]
    assert pair.size == 1
    assert abs(pair[0]) == pytest.approx(abs(est[0]), rel=0.10)
    zeta, zeta_est = -pair[0].real / abs(pair[0]), -est[0].real / abs(est[0])
    # the accelerometer's 0.2 Hz AC coupling takes damping away, the closer the pair is to it the more
    assert zeta < zeta_est
    if name == "x":
        assert zeta == pytest.approx(zeta_est, rel=0.10)
    assert abs(pair[0]) < 0.4 * wn       # the acceleration loop makes the position loop three times slower



def test_setpoint_feedforward_makes_the_rigid_axis_follow_exactly():
    d = paper_design("x").with_(compensation_filter_Hz=1e5, derivative_filter_Hz=1e5)
    f = np.array([0.1, 0.5, 2.0, 5.0, 10.0])
    np.testing.assert_allclose(setpoint_response(d, f, "full", rigid=True), 1.0, atol=1e-4)
    # the inertia alone: the acceleration loop fights the motion, |x/x_ref| -> m / (m + mu |C_a|)
    assert abs(setpoint_response(d, [5.0], "inertia", rigid=True)[0]) < 0.35
    # the position loop alone lags far behind at 2 Hz
    assert abs(setpoint_response(d, [2.0], "none", rigid=True)[0]) < 0.4
    with pytest.raises(ValueError, match="feedforward"):
        setpoint_response(d, f, "half")



def test_speed_filter_lag_at_5_and_10_Hz():
    h = speed_filter([5.0, 10.0], 10.0)
    np.testing.assert_allclose(np.degrees(-np.angle(h)), [math.degrees(math.atan(0.5)), 45.0], rtol=1e-12)
    np.testing.assert_allclose(np.abs(1 - h), [1 / math.sqrt(5), 1 / math.sqrt(2)], rtol=1e-12)



def test_unfiltered_compensation_is_negative_damping_on_the_motor():
    d = paper_design("x")
    p = d.axis
    b = belt_mode_damping(d, math.inf)
    assert b["compensation"] == pytest.approx(-p.c_Nms, rel=1e-12)
    assert -b["compensation"] > 5 * p.c_belt_Nms_per_rad        # far more than the belt's own damping
    assert b["belt"] + b["screw"] + b["compensation"] < 0       # without the position loop: unstable



@pytest.mark.parametrize("f_v, stable", [(1e5, False), (10.0, True)])
def test_a_slow_position_loop_needs_the_filtered_speed(f_v, stable):
    d = paper_design("x").with_(position_Hz=0.5, position_damping=1.0, compensation_filter_Hz=f_v)
    s = belt_mode(closed_loop(d, acceleration_loop=False), d.axis)
    assert (s.real < 0) == stable
    zeta = -s.real / abs(s)
    assert belt_mode_damping(d)["zeta"] == pytest.approx(zeta, abs=0.01)



def test_paper_position_loop_damps_the_belt_even_unfiltered():
    d = paper_design("x").with_(compensation_filter_Hz=1e5)
    s = belt_mode(closed_loop(d, acceleration_loop=False), d.axis)
    assert -s.real / abs(s) == pytest.approx(belt_mode_damping(d)["zeta"], abs=0.01)
    assert s.real < 0



def test_describing_gain_of_coulomb_and_viscous():
    f = symmetric_friction(0.06, 1.5e-3)
    V = np.array([0.5, 5.0, 50.0])
    np.testing.assert_allclose(describing_gain(f, V), 4 * 0.06 / (math.pi * V) + 1.5e-3, rtol=1e-5)
    with pytest.raises(ValueError):
        describing_gain(f, [0.0])



def test_limit_cycle_prediction_balances_the_derivative_term():
    d = paper_design("x")
    lc = limit_cycle_prediction(d, 1.5)
    kp, kd = position_gains(d)
    r = d.axis.r_m_per_rad
    assert 0.5 * describing_gain(d.axis.friction, [lc.speed_rad_per_s])[0] == pytest.approx(kd * r, rel=2e-3)
    assert lc.f_Hz == pytest.approx(math.sqrt(kp / (kp / (TAU * 2.0) ** 2 + d.mu_Nm_per_m_s2)) / TAU, rel=1e-9)
    assert lc.amplitude_m == pytest.approx(lc.speed_rad_per_s * r / (TAU * lc.f_Hz), rel=1e-12)
    # more over-compensation, a larger cycle
    assert limit_cycle_prediction(d, 2.0).amplitude_m > lc.amplitude_m > limit_cycle_prediction(d, 1.25).amplitude_m
    with pytest.raises(ValueError, match="share > 1"):
        limit_cycle_prediction(d, 1.0)



def test_the_digital_loop_is_built_once_and_has_the_designs_blocks():
    d = paper_design("y")
    assert digital_loop(d, 1e-3) is digital_loop(d, 1e-3)
    roles = [b.role for b in controller_blocks(d, 1e-3)]
    assert roles == ["loop", "", "", "speed"]
    # the improved design feeds the base forward and predicts the speed: two more blocks on the base reading
    blocks = controller_blocks(improved_design("y"), 1e-3)
    assert [b.source for b in blocks].count("base") == 2
    # the regulator block is the discrete controller of the design at its own rate
    reg = blocks[0].ss
    assert reg[0].shape[0] == 3
